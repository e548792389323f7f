/**
 * Displacement (src/eval/displacement.ts) by exact values, on stand-in surfaces whose every
 * number is known: the bilinear lookup between texel centres with wrapping, the bound, the
 * scalar and tangent-space displaced point over a given frame (T from ∂P/∂U by the inverse of
 * the UV Jacobian, made orthogonal to N; B = N × T), the displaced derivatives' central and
 * one-sided differences with their two steps, and the map readers (PFM both byte orders, decoded
 * images, RGBA) with their errors word for word. test/eval/displacement.test.ts holds the same
 * code against a real limit surface.
 */
import { describe, expect, it } from 'vitest';
import {
  DisplacedEvaluator,
  type DisplacementMap,
  displacementBound,
  encodePfm,
  mapFromRgba,
  mapFromSamples,
  maxDisplacementValue,
  parsePfm,
  sampleMap,
  validateDisplacementMap,
} from '../../src/eval/displacement.js';
import { thrown } from '../helpers.js';

type V3 = [number, number, number];
const sub = (a: V3, b: V3): V3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const scale3 = (a: V3, s: number): V3 => [a[0] * s, a[1] * s, a[2] * s];
const add3 = (...v: V3[]): V3 => v.reduce((s, x) => [s[0] + x[0], s[1] + x[1], s[2] + x[2]], [0, 0, 0]);
const dot = (a: V3, b: V3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: V3, b: V3): V3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a: V3): V3 => scale3(a, 1 / Math.hypot(...a));

function expectNear(got: ArrayLike<number>, want: ArrayLike<number>, tol: number): void {
  expect(got.length).toBe(want.length);
  let worst = 0;
  for (let i = 0; i < want.length; i++) worst = Math.max(worst, Math.abs(got[i]! - want[i]!));
  expect(worst).toBeLessThanOrEqual(tol);
}

/** A stand-in position evaluator: P(u, v), its derivatives and a fixed unit normal N; false on `hole`. */
function surface(P: (u: number, v: number) => V3, Pu: (u: number, v: number) => V3, Pv: (u: number, v: number) => V3, N: V3, hole = -1) {
  return {
    calls: 0,
    evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
      this.calls++;
      if (ptex === hole) return false;
      out.set([...P(u, v), ...Pu(u, v), ...Pv(u, v), ...N]);
      return true;
    },
  };
}

/** A stand-in UV evaluator: (U, V) = (a·u + b·v + U0, c·u + d·v + V0), derivatives constant. */
function linearUVs(a: number, b: number, c: number, d: number, U0 = 0.1, V0 = 0.2) {
  return {
    evaluate(_ptex: number, u: number, v: number, out: Float64Array): boolean {
      out.set([a * u + b * v + U0, c * u + d * v + V0, a, c, b, d]);
      return true;
    },
  };
}

const constant = (...value: number[]): DisplacementMap => ({
  width: 1,
  height: 1,
  channels: value.length,
  data: Float32Array.from(value),
});

describe('sampleMap', () => {
  // 3 × 2 texels, 2 channels; top row (V near 1): 1 2 4 / 10 20 40 (second channel × 10);
  // bottom row: 8 16 32 / 80 160 320. Texel centres at U = (i + ½)/3, V = 1 − (r + ½)/2.
  const top = [1, 2, 4];
  const bottom = [8, 16, 32];
  const map: DisplacementMap = {
    width: 3,
    height: 2,
    channels: 2,
    data: Float32Array.from([...top, ...bottom].flatMap((x) => [x, 10 * x])),
  };
  const at = (U: number, V: number, n = 2) => {
    const o = new Float64Array(2).fill(-1);
    sampleMap(map, U, V, o, n);
    return Array.from(o);
  };

  it('texel centres are the texels, both channels', () => {
    for (let i = 0; i < 3; i++) {
      expect(at((i + 0.5) / 3, 0.75)).toEqual([top[i]!, 10 * top[i]!]);
      expect(at((i + 0.5) / 3, 0.25)).toEqual([bottom[i]!, 10 * bottom[i]!]);
    }
  });

  it('between centres: linear in U and V separately, bilinear inside', () => {
    // A quarter of the way from column 0's centre to column 1's on the bottom row.
    expectNear(at(0.5 / 3 + 0.25 / 3, 0.25), [8 + 0.25 * 8, 10 * (8 + 0.25 * 8)], 1e-12);
    // Three quarters of the way from the bottom row's centre up to the top row's, column 2.
    expectNear(at(2.5 / 3, 0.25 + 0.75 * 0.5), [32 + 0.75 * (4 - 32), 10 * (32 + 0.75 * (4 - 32))], 1e-12);
    // Inside the cell of columns 1–2, rows bottom–top: fx = 0.2, fy (toward the bottom) = 0.4.
    const fx = 0.2;
    const fyDown = 0.4;
    const topValue = (1 - fx) * 2 + fx * 4;
    const bottomValue = (1 - fx) * 16 + fx * 32;
    const want = (1 - fyDown) * topValue + fyDown * bottomValue;
    expectNear(at((1.5 + fx) / 3, 0.75 - fyDown * 0.5), [want, 10 * want], 1e-12);
  });

  it('wraps: left of column 0 blends with column 2, above the top row with the bottom row', () => {
    expectNear(at(0, 0.25), [(32 + 8) / 2, (320 + 80) / 2], 1e-12);
    expectNear(at(1, 0.75), [(4 + 1) / 2, (40 + 10) / 2], 1e-12);
    expectNear(at(0.5 / 3, 1), [(1 + 8) / 2, (10 + 80) / 2], 1e-12);
    expectNear(at(0.5 / 3, 0), [(1 + 8) / 2, (10 + 80) / 2], 1e-12);
    expect(at(0.5 / 3 + 2, 0.75 - 3)).toEqual([1, 10]);
    expect(at(0.5 / 3 - 1, 0.25 + 1)).toEqual([8, 80]);
  });

  it('n channels only (default: all of them)', () => {
    expect(at(0.5 / 3, 0.75, 1)).toEqual([1, -1]);
    const o = new Float64Array(2);
    sampleMap(map, 1.5 / 3, 0.25, o);
    expect(Array.from(o)).toEqual([16, 160]);
  });
});

describe('validation and bounds', () => {
  it('refuses sizes that are not whole texels, data of the wrong length, vectors from fewer than 3 channels', () => {
    const e = (m: Partial<DisplacementMap>, vector = false) =>
      thrown(() => validateDisplacementMap({ width: 2, height: 2, channels: 1, data: new Float32Array(4), ...m }, vector));
    expect(e({ width: 1.5 }).message).toBe('displacement map size must be whole texels, got 1.5×2');
    expect(e({ height: 2.5 }).message).toBe('displacement map size must be whole texels, got 2×2.5');
    expect(e({ width: 0, data: new Float32Array(0) }).message).toBe('displacement map size must be whole texels, got 0×2');
    expect(e({ height: 0, data: new Float32Array(0) }).message).toBe('displacement map size must be whole texels, got 2×0');
    expect(e({ data: new Float32Array(5) }).message).toBe('displacement map: 5 values for 2×2×1');
    expect(e({ channels: 2, data: new Float32Array(8) }, true).message).toBe(
      'vector displacement needs a map with 3 channels (RGB), this one has 2',
    );
    for (const m of [{ width: 1.5 }, { data: new Float32Array(5) }]) expect(e(m).kind).toBe('option');
    expect(e({ channels: 2, data: new Float32Array(8) }, true).kind).toBe('option');
    // 1 × 1 and 3 channels for vectors are fine.
    validateDisplacementMap({ width: 1, height: 1, channels: 3, data: new Float32Array(3) }, true);
    validateDisplacementMap({ width: 1, height: 1, channels: 1, data: new Float32Array(1) }, false);
  });

  it('the bound: |scale| × the largest |value − mid| (scalar) or the longest vector', () => {
    const scalar: DisplacementMap = { width: 3, height: 1, channels: 1, data: Float32Array.of(0.25, 0.5, 0.875) };
    expect(displacementBound(scalar)).toBe(0.875);
    expect(displacementBound(scalar, { scale: -2 })).toBe(1.75);
    expect(displacementBound(scalar, { mid: 0.5 })).toBe(0.375);
    expect(displacementBound(scalar, { mid: 0.75, scale: 4 })).toBe(2);
    expect(maxDisplacementValue(scalar, false, 1)).toBe(0.75);
    const vector: DisplacementMap = { width: 2, height: 1, channels: 3, data: Float32Array.of(3, 4, 0, 0, -2, 2) };
    expect(displacementBound(vector, { vector: true })).toBe(5);
    expect(displacementBound(vector, { vector: true, scale: -0.5, mid: 100 })).toBe(2.5);
    expect(maxDisplacementValue(vector, true, 0)).toBe(5);
    // Read as scalar, the vector map's values are its first channel: 3 and 0.
    expect(maxDisplacementValue(vector, false, 0)).toBe(3);
    expect(maxDisplacementValue({ width: 1, height: 1, channels: 1, data: Float32Array.of(-3) }, false, 0)).toBe(3);
  });
});

describe('DisplacedEvaluator.point: the displaced point over a known frame', () => {
  // N not orthogonal to Pu and Pv (a stand-in, as the exact corner normal beside the finest
  // level's derivatives is): T must be made orthogonal to it.
  const N = unit([1, 2, 3]);
  const P0: V3 = [0.5, -1, 2];
  const Pu: V3 = [2, 0, -1];
  const Pv: V3 = [0.5, 1, -1.25];
  const pos = surface(
    (u, v) => add3(P0, scale3(Pu, u), scale3(Pv, v)),
    () => Pu,
    () => Pv,
    N,
    7,
  );

  it('scalar: P + scale·(h − mid)·N', () => {
    const ev = new DisplacedEvaluator(pos, linearUVs(1, 0, 0, 1), constant(0.75), { scale: 2, mid: 0.5 });
    expect([ev.scale, ev.mid, ev.vector, ev.bound]).toEqual([2, 0.5, false, 0.5]);
    const p = new Float64Array(3);
    expect(ev.point(0, 0.25, 0.5, p)).toBe(true);
    expectNear(p, add3(P0, scale3(Pu, 0.25), scale3(Pv, 0.5), scale3(N, 2 * 0.25)), 1e-14);
    // Defaults: scale 1, mid 0.
    const plain = new DisplacedEvaluator(pos, linearUVs(1, 0, 0, 1), constant(0.75));
    expect([plain.scale, plain.mid, plain.vector, plain.bound]).toEqual([1, 0, false, 0.75]);
    plain.point(0, 0, 0, p);
    expectNear(p, add3(P0, scale3(N, 0.75)), 1e-14);
    expect(plain.point(7, 0.5, 0.5, p)).toBe(false);
  });

  // UV maps with positive and negative Jacobians (a mirrored UV layout).
  it.each([
    [1.5, 0.25, -0.5, 2],
    [0.5, 1, 2, 0.25],
    [-1, 0.5, 0.25, 1.5],
  ])('vector, UV Jacobian (%s, %s; %s, %s): P + s·(a·T + b·B + c·N)', (a, b, c, d) => {
    const m: V3 = [0.25, -0.625, 0.875]; // float32-exact
    const s = 0.5;
    const ev = new DisplacedEvaluator(pos, linearUVs(a, b, c, d), constant(...m), { scale: s, vector: true, mid: 7 });
    expect(ev.vector).toBe(true);
    expect(ev.bound).toBeCloseTo(s * Math.hypot(...m), 6);
    // ∂P/∂U from [Pu Pv] = [P_U P_V]·J, J = [[U_u, U_v], [V_u, V_v]] = [[a, b], [c, d]].
    const det = a * d - b * c;
    const PU = scale3(sub(scale3(Pu, d), scale3(Pv, c)), 1 / det);
    const T = unit(sub(PU, scale3(N, dot(PU, N))));
    const B = cross(N, T);
    const p = new Float64Array(3);
    expect(ev.point(0, 0.2, 0.6, p)).toBe(true);
    const P = add3(P0, scale3(Pu, 0.2), scale3(Pv, 0.6));
    expectNear(p, add3(P, scale3(T, s * m[0]), scale3(B, s * m[1]), scale3(N, s * m[2])), 1e-12);
  });

  it('vector, ∂P/∂U along N: T is zero, not NaN', () => {
    const flat = surface(
      () => [0, 0, 0],
      () => [0, 0, 1],
      () => [0, 0, 1],
      [0, 0, 1],
    );
    const ev = new DisplacedEvaluator(flat, linearUVs(1, 0, 0, 1), constant(1, 1, 1), { vector: true });
    const p = new Float64Array(3);
    ev.point(0, 0.5, 0.5, p);
    expect(Array.from(p)).toEqual([0, 0, 1]);
  });

  it('refuses a non-finite scale or mid-level, word for word', () => {
    const uvs = linearUVs(1, 0, 0, 1);
    expect(thrown(() => new DisplacedEvaluator(pos, uvs, constant(1), { mid: Number.NaN })).kind).toBe('option');
    expect(thrown(() => new DisplacedEvaluator(pos, uvs, constant(1), { scale: Infinity })).kind).toBe('option');
    expect(thrown(() => new DisplacedEvaluator(pos, uvs, constant(1), { mid: Infinity })).message).toBe(
      'displacement mid-level must be a finite number, got Infinity',
    );
    expect(thrown(() => new DisplacedEvaluator(pos, uvs, constant(1), { scale: NaN })).message).toBe(
      'displacement scale must be a finite number, got NaN',
    );
    expect(thrown(() => new DisplacedEvaluator(pos, uvs, constant(1), { vector: true })).message).toBe(
      'vector displacement needs a map with 3 channels (RGB), this one has 1',
    );
  });
});

describe('DisplacedEvaluator.evaluate: derivatives by differences', () => {
  // P(u, v) = (u, v, u² + 3v²): central differences of a quadratic are exact; one-sided ones at
  // u = 0 are off by h (u² → h), which shows the step taken.
  const quad = surface(
    (u, v) => [u, v, u * u + 3 * v * v],
    (u) => [1, 0, 2 * u],
    (_u, v) => [0, 1, 6 * v],
    [0, 0, 1],
    3,
  );
  // Built per call: a throw in describe-level setup would fail the file's collection, which
  // Stryker's vitest runner (9.6) counts as survived (stryker-js issue 6150).
  const make = () => new DisplacedEvaluator(quad, linearUVs(1, 0, 0, 1), constant(0));
  const out = new Float64Array(12);
  const check = (u: number, v: number, du: V3, dv: V3) => {
    expect(make().evaluate(0, u, v, out)).toBe(true);
    expectNear(out.subarray(0, 3), [u, v, u * u + 3 * v * v], 1e-15);
    expectNear(out.subarray(3, 6), du, 1e-9);
    expectNear(out.subarray(6, 9), dv, 1e-9);
    expectNear(out.subarray(9, 12), unit(cross(du, dv)), 1e-9);
  };
  const h = DisplacedEvaluator.STEP;
  const H = DisplacedEvaluator.CORNER_STEP;

  it('inside: central differences with STEP (exact for the quadratic)', () => {
    expect(h).toBe(1e-4);
    check(0.5, 0.25, [1, 0, 1], [0, 1, 1.5]);
    check(0.3, 0.7, [1, 0, 0.6], [0, 1, 4.2]);
  });

  it('on an edge, not a corner: one-sided with STEP', () => {
    check(0, 0.5, [1, 0, h], [0, 1, 3]);
    check(1, 0.5, [1, 0, 2 - h], [0, 1, 3]);
    check(0.5, 0, [1, 0, 1], [0, 1, 3 * h]);
    check(0.5, 1, [1, 0, 1], [0, 1, 6 - 3 * h]);
  });

  it('at a corner: one-sided with CORNER_STEP', () => {
    expect(H).toBe(1e-2);
    check(0, 0, [1, 0, H], [0, 1, 3 * H]);
    check(1, 0, [1, 0, 2 - H], [0, 1, 3 * H]);
    check(1, 1, [1, 0, 2 - H], [0, 1, 6 - 3 * H]);
    check(0, 1, [1, 0, H], [0, 1, 6 - 3 * H]);
  });

  it('near a corner (within a step of it): central differences clamped to the domain', () => {
    // u = h/2: the lower point is clamped to 0, the difference spans [0, 3h/2].
    const u = h / 2;
    check(u, 0.5, [1, 0, ((u + h) ** 2 - 0) / (u + h)], [0, 1, 3]);
  });

  it('the displaced point moves the differences: a scalar map sloped in U', () => {
    // Height 0 at U = ¼ rising to 1 at U = ¾ (two texels): P' = P + h(U)·N, ∂h/∂U = 2 between the centres.
    const ramp: DisplacementMap = { width: 2, height: 1, channels: 1, data: Float32Array.of(0, 1) };
    const sloped = new DisplacedEvaluator(quad, linearUVs(1, 0, 0, 1, 0, 0.5), ramp, { scale: 0.5 });
    expect(sloped.evaluate(0, 0.5, 0.5, out)).toBe(true);
    expectNear(out.subarray(0, 3), [0.5, 0.5, 0.25 + 0.75 + 0.5 * 0.5], 1e-12);
    expectNear(out.subarray(3, 6), [1, 0, 1 + 0.5 * 2], 1e-9);
    expectNear(out.subarray(6, 9), [0, 1, 3], 1e-9);
  });

  it('no surface: false, all twelve NaN', () => {
    out.fill(0);
    expect(make().evaluate(3, 0.5, 0.5, out)).toBe(false);
    expect(Array.from(out).every(Number.isNaN)).toBe(true);
  });

  it('a degenerate displaced surface: a zero normal, not NaN', () => {
    const line = surface(
      (u) => [u, 0, 0],
      () => [1, 0, 0],
      () => [1, 0, 0],
      [0, 0, 1],
    );
    const d = new DisplacedEvaluator(line, linearUVs(1, 0, 0, 1), constant(0));
    expect(d.evaluate(0, 0.5, 0.5, out)).toBe(true);
    expect(Array.from(out.subarray(9, 12))).toEqual([0, 0, 0]);
  });
});

/** A PFM file: header text, then float32 values in the given byte order. */
function pfm(header: string, values: number[], little: boolean): Uint8Array {
  const head = new TextEncoder().encode(header);
  const out = new Uint8Array(head.length + 4 * values.length);
  out.set(head);
  const view = new DataView(out.buffer, head.length);
  values.forEach((v, i) => view.setFloat32(4 * i, v, little));
  return out;
}

describe('PFM', () => {
  it('little-endian (negative scale) and big-endian (positive), rows bottom to top in the file', () => {
    for (const [scale, little] of [
      ['-1.0', true],
      ['1', false],
      ['0.5', false],
    ] as const) {
      const m = parsePfm(pfm(`Pf\n2 3\n${scale}\n`, [1, 2, 3, 4, 5, 6], little));
      expect([m.width, m.height, m.channels]).toEqual([2, 3, 1]);
      expect(Array.from(m.data)).toEqual([5, 6, 3, 4, 1, 2]);
    }
    const rgb = parsePfm(pfm('PF 1 2 -1\n', [1, 2, 3, 4, 5, 6], true));
    expect([rgb.width, rgb.height, rgb.channels]).toEqual([1, 2, 3]);
    expect(Array.from(rgb.data)).toEqual([4, 5, 6, 1, 2, 3]);
  });

  it('errors name the file and the problem, word for word', () => {
    const e = (bytes: Uint8Array) => thrown(() => parsePfm(bytes, 'm.pfm'));
    expect(e(new TextEncoder().encode('P6\n1 1\n255\n')).message).toBe(
      "m.pfm: not a PFM file (magic 'P6', expected PF or Pf) (PFM float map)",
    );
    expect(e(new TextEncoder().encode('P6aaaaaaaaaa 1 1')).message).toContain("magic 'P6aaaaaa'");
    expect(e(new TextEncoder().encode('P6')).kind).toBe('parse');
    // A bare header, without the whitespace byte before the data: no data, not −1 bytes of it.
    expect(e(new TextEncoder().encode('Pf\n1 1\n-1')).message).toBe('m.pfm: data is short: 0 bytes for 1×1×1 floats (PFM float map)');
    expect(e(pfm('Pf\n0 1\n-1\n', [], true)).message).toBe('m.pfm: bad size 0×1 (PFM float map)');
    expect(e(pfm('Pf\n1 0\n-1\n', [], true)).message).toBe('m.pfm: bad size 1×0 (PFM float map)');
    expect(e(pfm('Pf\n1.5 1\n-1\n', [0], true)).message).toBe('m.pfm: bad size 1.5×1 (PFM float map)');
    expect(e(pfm('Pf\n16385 1\n-1\n', [], true)).message).toBe('m.pfm: bad size 16385×1 (PFM float map)');
    expect(e(pfm('Pf\n1 16385\n-1\n', [], true)).message).toBe('m.pfm: bad size 1×16385 (PFM float map)');
    expect(e(pfm('Pf\n1 1\n0\n', [1], true)).message).toBe("m.pfm: bad scale '0' (PFM float map)");
    expect(e(pfm('Pf\n1 1\nx\n', [1], true)).message).toBe("m.pfm: bad scale 'NaN' (PFM float map)");
    expect(e(pfm('Pf\n2 2\n-1\n', [1, 2, 3], true)).message).toBe('m.pfm: data is short: 12 bytes for 2×2×1 floats (PFM float map)');
    expect(e(pfm('PF\n1 1\n-1\n', [1, 2], true)).message).toBe('m.pfm: data is short: 8 bytes for 1×1×3 floats (PFM float map)');
    // The texel as the file counts it: row 0 is the first in the file, the image's bottom row.
    expect(e(pfm('Pf\n2 2\n-1\n', [1, Infinity, 3, 4], true)).message).toBe(
      'm.pfm: value Infinity at texel (1, 0) is not finite (PFM float map)',
    );
    expect(e(pfm('Pf\n2 2\n-1\n', [1, 2, -Infinity, 4], true)).message).toBe(
      'm.pfm: value -Infinity at texel (0, 1) is not finite (PFM float map)',
    );
    expect(e(pfm('PF\n2 1\n-1\n', [1, 2, 3, 4, NaN, 6], true)).message).toBe(
      'm.pfm: value NaN at texel (1, 0) is not finite (PFM float map)',
    );
    expect(thrown(() => parsePfm(new Uint8Array(0))).message).toBe("map.pfm: not a PFM file (magic '', expected PF or Pf) (PFM float map)");
  });

  it('a 16384 × 1 map is the largest width; sizes 16384 pass', () => {
    const values = new Array(16384).fill(0.5);
    expect(parsePfm(pfm('Pf\n16384 1\n-1\n', values, true)).width).toBe(16384);
    expect(parsePfm(pfm('Pf\n1 16384\n-1\n', values, true)).height).toBe(16384);
  });

  it('encodePfm: the header and little-endian rows bottom to top; 1 or 3 channels only', () => {
    const m: DisplacementMap = { width: 2, height: 2, channels: 1, data: Float32Array.of(1, 2, 3, 4) };
    const bytes = encodePfm(m);
    const head = 'Pf\n2 2\n-1\n';
    expect(new TextDecoder().decode(bytes.subarray(0, head.length))).toBe(head);
    expect(bytes.length).toBe(head.length + 16);
    const view = new DataView(bytes.buffer, head.length);
    expect([0, 1, 2, 3].map((i) => view.getFloat32(4 * i, true))).toEqual([3, 4, 1, 2]);
    expect(new TextDecoder().decode(encodePfm(constant(1, 2, 3)).subarray(0, 9))).toBe('PF\n1 1\n-1');
    const two = thrown(() => encodePfm({ width: 1, height: 1, channels: 2, data: new Float32Array(2) }));
    expect([two.kind, two.message]).toEqual(['option', 'PFM holds 1 or 3 channels, not 2']);
  });
});

describe('maps from decoded images', () => {
  const img = (channels: number, data: number[]) => ({ width: 2, height: 1, channels, data: Float32Array.from(data) });

  it('scalar: the first channel as it is (grey, grey + alpha, RGB, RGBA)', () => {
    expect(Array.from(mapFromSamples(img(1, [0.25, 0.5]), false).data)).toEqual([0.25, 0.5]);
    expect(Array.from(mapFromSamples(img(2, [0.25, 1, 0.5, 0]), false).data)).toEqual([0.25, 0.5]);
    const rgba = mapFromSamples(img(4, [0.25, 0.75, 1, 0.5, 0.5, 0, 0.25, 1]), false);
    expect([rgba.width, rgba.height, rgba.channels]).toEqual([2, 1, 1]);
    expect(Array.from(rgba.data)).toEqual([0.25, 0.5]);
  });

  it('every pixel of a taller-than-wide image, in order', () => {
    const tall = { width: 1, height: 3, channels: 2, data: Float32Array.of(0.25, 1, 0.5, 1, 0.75, 0) };
    const m = mapFromSamples(tall, false);
    expect([m.width, m.height, m.channels]).toEqual([1, 3, 1]);
    expect(Array.from(m.data)).toEqual([0.25, 0.5, 0.75]);
    const rgba = Uint8Array.of(255, 0, 0, 0, 51, 0, 0, 0, 0, 0, 0, 0);
    expect(Array.from(mapFromRgba(rgba, 1, 3, false).data)).toEqual([1, 0.2, 0].map(Math.fround));
  });

  it('vector: 2·value − 1 of RGB, alpha ignored; a grey image is refused, naming the file', () => {
    const m = mapFromSamples(img(4, [0.25, 0.75, 1, 0.5, 0.5, 0, 0.125, 1]), true);
    expect(m.channels).toBe(3);
    expect(Array.from(m.data)).toEqual([-0.5, 0.5, 1, 0, -1, -0.75]);
    const grey = thrown(() => mapFromSamples(img(1, [0, 0]), true, 'h.png'));
    expect(grey.message).toBe('h.png: vector displacement needs an RGB map; this image has grey samples');
    expect(grey.kind).toBe('option');
    expect(thrown(() => mapFromSamples(img(2, [0, 0, 0, 0]), true)).message).toBe(
      'image: vector displacement needs an RGB map; this image has grey + alpha samples',
    );
  });

  it('RGBA bytes: scalar red/255, vector 2·c/255 − 1; the length checked', () => {
    const rgba = Uint8Array.of(255, 0, 51, 9, 0, 255, 102, 200);
    expect(Array.from(mapFromRgba(rgba, 2, 1, false).data)).toEqual([1, 0]);
    const v = mapFromRgba(rgba, 1, 2, true);
    expect([v.width, v.height, v.channels]).toEqual([1, 2, 3]);
    expect(Array.from(v.data)).toEqual([1, -1, (2 * 51) / 255 - 1, -1, 1, (2 * 102) / 255 - 1].map(Math.fround));
    const short = thrown(() => mapFromRgba(rgba, 2, 2, false));
    expect([short.kind, short.message]).toEqual(['option', 'image: 8 bytes for 2×2 RGBA pixels']);
  });
});
