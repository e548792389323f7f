/**
 * 1D B-spline and crease-curve weights (src/eval/bspline.ts): partition of unity, the
 * infinitely sharp end (phantom point), and the semisharp cases against brute force — a 1D
 * control polygon subdivided by the 1D rules until its sharpness has decayed, then
 * evaluated as the uniform B-spline it has become.
 */
import { describe, expect, it } from 'vitest';
import { bsplineWeights, curveWeights } from '../../src/eval/bspline.js';

const sweep = Array.from({ length: 41 }, (_, i) => i / 40).concat([1e-9, 0.123456, 0.4999999, 0.5000001, 1 - 1e-9]);
const sum = (a: ArrayLike<number>) => Array.from(a).reduce((s, x) => s + x, 0);

function weights(t: number, s1: number, s2: number): { w: number[]; dw: number[] } {
  const w = new Float64Array(4);
  const dw = new Float64Array(4);
  curveWeights(t, s1, s2, w, dw);
  return { w: Array.from(w), dw: Array.from(dw) };
}

function expectClose(a: ArrayLike<number>, b: ArrayLike<number>, tol: number): void {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]! - b[i]!));
  expect(m).toBeLessThanOrEqual(tol);
}

describe('bsplineWeights', () => {
  it.each(sweep)('t = %s: weights sum to 1, derivative weights to 0', (t) => {
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    bsplineWeights(t, w, dw);
    expect(sum(w)).toBeCloseTo(1, 14);
    expect(sum(dw)).toBeCloseTo(0, 14);
    for (const x of w) expect(x).toBeGreaterThanOrEqual(0);
  });

  it('at the ends: the limit masks (1, 4, 1)/6 and (−1, 0, 1)/2', () => {
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    bsplineWeights(0, w, dw);
    expectClose(w, [1 / 6, 4 / 6, 1 / 6, 0], 1e-15);
    expectClose(dw, [-0.5, 0, 0.5, 0], 1e-15);
    bsplineWeights(1, w, dw);
    expectClose(w, [0, 1 / 6, 4 / 6, 1 / 6], 1e-15);
    expectClose(dw, [0, -0.5, 0, 0.5], 1e-15);
    bsplineWeights(0.5, w, dw);
    expectClose(w, [1 / 48, 23 / 48, 23 / 48, 1 / 48], 1e-15);
  });

  it('reproduces linear functions: Σ w_i·i = 1 + t and Σ dw_i·i = 1', () => {
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    for (const t of sweep) {
      bsplineWeights(t, w, dw);
      expect(w[1]! + 2 * w[2]! + 3 * w[3]!).toBeCloseTo(1 + t, 14);
      expect(dw[1]! + 2 * dw[2]! + 3 * dw[3]!).toBeCloseTo(1, 14);
    }
  });
});

describe('curveWeights: smooth and infinitely sharp ends', () => {
  it.each(sweep)('t = %s: (0, 0) is the uniform B-spline', (t) => {
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    bsplineWeights(t, w, dw);
    const c = weights(t, 0, 0);
    expectClose(c.w, w, 0);
    expectClose(c.dw, dw, 0);
  });

  it.each(sweep)('t = %s: s1 = 10 puts no weight on P0 (s2 = 10: none on P3); weights sum to 1', (t) => {
    for (const [s1, s2] of [
      [10, 0],
      [0, 10],
      [10, 10],
      [10, 2.5],
      [1.5, 10],
    ] as const) {
      const { w, dw } = weights(t, s1, s2);
      if (s1 >= 10) {
        expect(w[0]).toBe(0);
        expect(dw[0]).toBe(0);
      }
      if (s2 >= 10) {
        expect(w[3]).toBe(0);
        expect(dw[3]).toBe(0);
      }
      expect(sum(w)).toBeCloseTo(1, 13);
      expect(sum(dw)).toBeCloseTo(0, 12);
    }
  });

  it('s1 = 10 interpolates P1 at t = 0 with tangent P2 − P1; s2 = 10 interpolates P2 at t = 1', () => {
    let c = weights(0, 10, 0);
    expectClose(c.w, [0, 1, 0, 0], 1e-15);
    expectClose(c.dw, [0, -1, 1, 0], 1e-15);
    c = weights(1, 0, 10);
    expectClose(c.w, [0, 0, 1, 0], 1e-15);
    expectClose(c.dw, [0, -1, 1, 0], 1e-15);
    // Infinitely sharp at both ends: the segment is the straight line P1–P2.
    for (const t of sweep) {
      c = weights(t, 10, 10);
      expectClose(c.w, [0, 1 - t, t, 0], 1e-14);
      expectClose(c.dw, [0, -1, 1, 0], 1e-13);
    }
  });

  it('an infinitely sharp end is the phantom point 2·P1 − P2 of the uniform B-spline', () => {
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    for (const t of sweep) {
      bsplineWeights(t, w, dw);
      const c = weights(t, 10, 0);
      expectClose(c.w, [0, w[1]! + 2 * w[0]!, w[2]! - w[0]!, w[3]!], 1e-15);
      expectClose(c.dw, [0, dw[1]! + 2 * dw[0]!, dw[2]! - dw[0]!, dw[3]!], 1e-15);
    }
  });

  it('is symmetric: curveWeights(1 − t, b, a) is curveWeights(t, a, b) reversed (derivatives negated)', () => {
    for (const [a, b] of [
      [0.3, 0],
      [2.7, 0],
      [1, 4],
      [10, 1.5],
    ] as const) {
      for (const t of [0, 0.1, 0.3, 0.49, 0.7, 0.9, 1]) {
        const p = weights(t, a, b);
        const q = weights(1 - t, b, a);
        expectClose(p.w, q.w.slice().reverse(), 1e-14);
        expectClose(p.dw, q.dw.map((x) => -x).reverse(), 1e-12);
      }
    }
  });
});

/**
 * Brute force: rows of weights (on the 12 original points) of a 1D control polygon, refined
 * `levels` times with the 1D rules — edge points are midpoints; a vertex of sharpness s > 0
 * becomes w·P + (1 − w)·(P− + 6P + P+)/8 with w = min(s, 1), and its child has sharpness
 * s − 1 (float32, as src/rules/crease.ts); every other vertex is smooth. The polygon's two
 * end vertices have no vertex point: they become NaN rows, which spread inward a little per
 * level and must never reach the evaluated segment.
 */
const N = 12;
function refinePolygon(sharpness: number[], levels: number): { rows: Float64Array[]; sharp: number[] } {
  let rows: Float64Array[] = Array.from({ length: N }, (_, i) => {
    const r = new Float64Array(N);
    r[i] = 1;
    return r;
  });
  let sharp = sharpness.slice();
  const nanRow = () => new Float64Array(N).fill(NaN);
  const lin = (a: number, x: Float64Array, b: number, y: Float64Array, c = 0, z?: Float64Array) => {
    const r = new Float64Array(N);
    for (let k = 0; k < N; k++) r[k] = a * x[k]! + b * y[k]! + (z ? c * z[k]! : 0);
    return r;
  };
  for (let l = 0; l < levels; l++) {
    const n = rows.length;
    const next: Float64Array[] = [];
    const nextSharp: number[] = [];
    for (let i = 0; i < n; i++) {
      // Vertex point of i.
      if (i === 0 || i === n - 1) next.push(nanRow());
      else {
        const smooth = lin(1 / 8, rows[i - 1]!, 6 / 8, rows[i]!, 1 / 8, rows[i + 1]);
        const s = sharp[i]!;
        const w = s > 0 ? Math.min(s, 1) : 0;
        next.push(w > 0 ? lin(w, rows[i]!, 1 - w, smooth) : smooth);
      }
      nextSharp.push(sharp[i]! >= 10 ? 10 : sharp[i]! > 1 ? Math.fround(sharp[i]! - 1) : 0);
      // Edge point of (i, i + 1).
      if (i < n - 1) {
        next.push(lin(0.5, rows[i]!, 0.5, rows[i + 1]!));
        nextSharp.push(0);
      }
    }
    rows = next;
    sharp = nextSharp;
  }
  return { rows, sharp };
}

/**
 * Weights on the 12 points (and d/dt) of the segment P5–P6 at t, by brute force, or null
 * where t falls in a fine segment next to an infinitely sharp vertex (that one never becomes
 * a uniform B-spline; t = 0 and 1 there are checked separately above).
 */
function bruteForce(refined: { rows: Float64Array[]; sharp: number[] }, levels: number, t: number): { w: number[]; dw: number[] } | null {
  const { rows, sharp } = refined;
  const n = 1 << levels;
  const x = 5 * n + t * n;
  const j = Math.min(Math.floor(x), 6 * n - 1);
  for (let i = j - 1; i <= j + 2; i++) {
    if (sharp[i]! >= 10 && (i === j || i === j + 1)) return null;
    // All semisharpness near the segment has decayed: the polygon is a uniform B-spline there.
    expect(sharp[i]! === 0 || sharp[i]! >= 10).toBe(true);
  }
  const bw = new Float64Array(4);
  const bd = new Float64Array(4);
  bsplineWeights(x - j, bw, bd);
  const w = new Array<number>(N).fill(0);
  const dw = new Array<number>(N).fill(0);
  for (let a = 0; a < 4; a++) {
    const r = rows[j - 1 + a]!;
    for (let k = 0; k < N; k++) {
      w[k]! += bw[a]! * r[k]!;
      dw[k]! += n * bd[a]! * r[k]!;
    }
  }
  return { w, dw };
}

const tSweep = Array.from({ length: 33 }, (_, i) => i / 32).concat([0.005, 0.01, 0.013, 0.1, 0.3, 0.333, 0.77, 0.99, 0.996]);

describe('curveWeights: semisharp ends against brute-force subdivision', () => {
  const cases: [number, number][] = [];
  for (const s of [0.3, 1, 1.5, 2.7, 4, 10]) cases.push([s, 0], [0, s]);
  cases.push([1.5, 2.7], [0.3, 4], [4, 10], [10, 0.3]);

  it.each(cases)('sharpness %s at P5, %s at P6', (s1, t1) => {
    const sharpness = new Array<number>(N).fill(0);
    sharpness[5] = Math.fround(s1);
    sharpness[6] = Math.fround(t1);
    const levels = 8;
    const refined = refinePolygon(sharpness, levels);
    let compared = 0;
    for (const t of tSweep) {
      const bf = bruteForce(refined, levels, t);
      if (!bf) continue;
      compared++;
      const c = weights(t, Math.fround(s1), Math.fround(t1));
      // Only P4..P7 carry weight, and they are the curve's.
      for (let k = 0; k < N; k++) {
        if (k < 4 || k > 7) {
          expect(Math.abs(bf.w[k]!)).toBeLessThan(1e-15);
          expect(Math.abs(bf.dw[k]!)).toBeLessThan(1e-12);
        }
      }
      expectClose(c.w, bf.w.slice(4, 8), 1e-14);
      expectClose(c.dw, bf.dw.slice(4, 8), 1e-12);
    }
    expect(compared).toBeGreaterThanOrEqual(tSweep.length - 2);
  });

  it('a semisharp end pulls the curve toward P1 monotonically in s', () => {
    // At t = 0 the weight on P1 grows from 4/6 (smooth) to 1 (infinitely sharp).
    let last = weights(0, 0, 0).w[1]!;
    expect(last).toBeCloseTo(4 / 6, 15);
    for (const s of [0.3, 1, 1.5, 2.7, 4, 10]) {
      const w1 = weights(0, Math.fround(s), 0).w[1]!;
      expect(w1).toBeGreaterThan(last);
      last = w1;
    }
    expect(last).toBe(1);
  });
});

describe('curveWeights: derivative weights are d/dt of the weights', () => {
  const h = 1e-6;
  it.each([
    [0, 0],
    [0.3, 0],
    [1, 0],
    [1.5, 0],
    [2.7, 0],
    [4, 0],
    [10, 0],
    [0, 2.7],
    [1.5, 2.7],
    [10, 10],
  ])('sharpness (%s, %s): central differences', (s1, s2) => {
    const a = Math.fround(s1);
    const b = Math.fround(s2);
    for (let i = 1; i < 40; i++) {
      const t = i / 40 + 0.0031; // off the dyadic knots, inside (h, 1 − h)
      const { dw } = weights(t, a, b);
      const p = weights(t + h, a, b).w;
      const m = weights(t - h, a, b).w;
      const fd = p.map((x, k) => (x - m[k]!) / (2 * h));
      expectClose(dw, fd, 1e-7);
    }
  });
});
