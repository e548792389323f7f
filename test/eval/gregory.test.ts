/**
 * OpenSubdiv's Gregory basis (src/eval/gregory.ts) by exact values, independent of its
 * tables: the 20 points are laid out from their meaning (corner c's P, Ep toward corner c + 1,
 * Em toward c − 1, the face points beside it; corners counter-clockwise from (0, 0)) on a
 * bicubic Bézier grid, and the patch is compared with the Bernstein sum written out here —
 * with coinciding face-point pairs (the plain Bézier patch), with distinct pairs (each
 * interior point the blend that takes Fp on corner c's Ep edge and Fm on its Em edge, in
 * proportion to the distances to the other edge; the derivatives those of the Bézier patch of
 * the blended points, OpenSubdiv's default), at the corners and edges, scaled, flat. The end
 * cap of a cell whose corners are all regular is the cell's bicubic B-spline patch, so on the
 * all-valence-4 torus `gregoryPatchPoints` must give the limit surface to rounding.
 */
import { describe, expect, it } from 'vitest';
import { cornerAt, evaluateGregory, gregoryPatchPoints } from '../../src/eval/gregory.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import { buildPlan } from '../../src/plan/plan.js';
import { buildTopology } from '../../src/topology/build.js';

type V3 = [number, number, number];

/** A seeded linear congruential generator in [−1, 1). */
function random(seed: number): () => number {
  let x = seed >>> 0;
  return () => {
    x = (Math.imul(x, 1664525) + 1013904223) >>> 0;
    return x / 2 ** 31 - 1;
  };
}

/** Corner c of the 4 × 4 grid, as (column, row): counter-clockwise from (0, 0). */
const CORNER: [number, number][] = [
  [0, 0],
  [3, 0],
  [3, 3],
  [0, 3],
];

/** The grid cells of corner c's five points P, Ep, Em, Fp, Fm (Fp and Fm share the interior cell). */
function cells(c: number): [number, number][] {
  const [x, y] = CORNER[c]!;
  const [xn, yn] = CORNER[(c + 1) & 3]!;
  const [xp, yp] = CORNER[(c + 3) & 3]!;
  const ep: [number, number] = [x + (xn - x) / 3, y + (yn - y) / 3];
  const em: [number, number] = [x + (xp - x) / 3, y + (yp - y) / 3];
  const f: [number, number] = [ep[0] + em[0] - x, ep[1] + em[1] - y];
  return [[x, y], ep, em, f, f];
}

/** A Bézier grid (grid[row][col]) as Gregory points, with Fm = Fp + offset[c] at corner c. */
function gregoryFrom(grid: V3[][], offset: V3[] = [0, 1, 2, 3].map(() => [0, 0, 0])): Float64Array {
  const G = new Float64Array(60);
  for (let c = 0; c < 4; c++) {
    cells(c).forEach(([col, row], i) => {
      for (let x = 0; x < 3; x++) G[15 * c + 3 * i + x] = grid[row]![col]![x]! + (i === 4 ? offset[c]![x]! : 0);
    });
  }
  return G;
}

const binomial = [1, 3, 3, 1];
const bern = (i: number, x: number) => binomial[i]! * x ** i * (1 - x) ** (3 - i);
const bern2 = (i: number, x: number) => [1, 2, 1][i]! * x ** i * (1 - x) ** (2 - i);

/** Position, ∂s, ∂t of the bicubic Bézier patch grid[row][col] at (s, t). */
function bezier(grid: V3[][], s: number, t: number): { p: V3; ds: V3; dt: V3 } {
  const p: V3 = [0, 0, 0];
  const ds: V3 = [0, 0, 0];
  const dt: V3 = [0, 0, 0];
  for (let j = 0; j < 4; j++) {
    for (let i = 0; i < 4; i++) {
      for (let x = 0; x < 3; x++) {
        p[x] += bern(i, s) * bern(j, t) * grid[j]![i]![x]!;
        if (i < 3) ds[x] += 3 * bern2(i, s) * bern(j, t) * (grid[j]![i + 1]![x]! - grid[j]![i]![x]!);
        if (j < 3) dt[x] += 3 * bern(i, s) * bern2(j, t) * (grid[j + 1]![i]![x]! - grid[j]![i]![x]!);
      }
    }
  }
  return { p, ds, dt };
}

function randomGrid(seed: number): V3[][] {
  const r = random(seed);
  // A wavy sheet over [0, 3]²: a patch with a well-defined normal everywhere.
  return [0, 1, 2, 3].map((row) => [0, 1, 2, 3].map((col): V3 => [col + 0.3 * r(), row + 0.3 * r(), r()]));
}

const cross = (a: V3, b: V3): V3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a: V3): V3 => {
  const l = Math.hypot(...a);
  return [a[0] / l, a[1] / l, a[2] / l];
};

function expectNear(got: ArrayLike<number>, want: ArrayLike<number>, tol: number): void {
  expect(got.length).toBe(want.length);
  let worst = 0;
  for (let i = 0; i < want.length; i++) worst = Math.max(worst, Math.abs(got[i]! - want[i]!));
  expect(worst).toBeLessThanOrEqual(tol);
}

function gregory(G: Float64Array, s: number, t: number, scale = 1, vanishing = 0): { out: Float64Array; onVanishing: boolean } {
  const out = new Float64Array(12).fill(123);
  const onVanishing = evaluateGregory(G, s, t, scale, out, vanishing);
  return { out, onVanishing };
}

const SITES: [number, number][] = [
  [0, 0],
  [1, 0],
  [1, 1],
  [0, 1],
  [0.5, 0.5],
  [0.25, 0.7],
  [0.9, 0.15],
  [0.6, 0],
  [1, 0.35],
  [0.2, 1],
  [0, 0.8],
  [1e-7, 3e-7],
  [1 - 1e-6, 0.999],
];

describe('evaluateGregory: coinciding face-point pairs are the bicubic Bézier patch', () => {
  const grid = randomGrid(7);
  const G = gregoryFrom(grid);
  it.each(SITES)('at (%s, %s): position, ∂s, ∂t and the unit normal ∂s × ∂t', (s, t) => {
    const { out } = gregory(G, s, t);
    const want = bezier(grid, s, t);
    expectNear(out.subarray(0, 3), want.p, 1e-14);
    expectNear(out.subarray(3, 6), want.ds, 1e-13);
    expectNear(out.subarray(6, 9), want.dt, 1e-13);
    expectNear(out.subarray(9, 12), unit(cross(want.ds, want.dt)), 1e-12);
  });

  it('at a corner: the corner point, and three times the chords to its edge points', () => {
    for (let c = 0; c < 4; c++) {
      const [s, t] = [CORNER[c]![0] / 3, CORNER[c]![1] / 3];
      const { out } = gregory(G, s, t);
      const [[x, y]] = cells(c);
      expectNear(out.subarray(0, 3), grid[y!]![x!]!, 1e-15);
      // ∂s at the corner: 3·(the next point along the row − the corner), pointing toward +s.
      const xs = x === 0 ? 1 : 2;
      const ds = [0, 1, 2].map((k) => 3 * (x === 0 ? grid[y!]![xs]![k]! - grid[y!]![x!]![k]! : grid[y!]![x!]![k]! - grid[y!]![xs]![k]!));
      expectNear(out.subarray(3, 6), ds, 1e-13);
    }
  });
});

describe('evaluateGregory: distinct face-point pairs blend rationally', () => {
  const grid = randomGrid(11);
  const r = random(5);
  const offset = [0, 1, 2, 3].map((): V3 => [r(), r(), r()]);
  const G = gregoryFrom(grid, offset);

  /** The Bézier grid at (s, t): corner c's interior point Fp·dm/(dp + dm) + Fm·dp/(dp + dm). */
  function blended(s: number, t: number): V3[][] {
    const g = grid.map((row) => row.map((p): V3 => [...p]));
    // Distances from (s, t) to the lines of corner c's Ep edge (toward c + 1) and Em edge.
    const toEp = [t, 1 - s, 1 - t, s];
    const toEm = [s, t, 1 - s, 1 - t];
    for (let c = 0; c < 4; c++) {
      const [col, row] = cells(c)[3]!;
      const d = toEp[c]! + toEm[c]!;
      const wm = d > 0 ? toEp[c]! / d : 1; // on corner c itself its interior point has weight 0 anyway
      for (let x = 0; x < 3; x++) g[row]![col]![x] += wm * offset[c]![x]!;
    }
    return g;
  }

  it.each(SITES)('at (%s, %s): the Bézier patch of the blended points, its derivatives with the blend held', (s, t) => {
    const { out } = gregory(G, s, t);
    const want = bezier(blended(s, t), s, t);
    expectNear(out.subarray(0, 3), want.p, 1e-13);
    expectNear(out.subarray(3, 6), want.ds, 1e-12);
    expectNear(out.subarray(6, 9), want.dt, 1e-12);
    expectNear(out.subarray(9, 12), unit(cross(want.ds, want.dt)), 1e-11);
  });

  it('on its Ep edge a corner takes Fp alone, on its Em edge Fm alone (changing the other changes nothing)', () => {
    // Corner 0: Ep edge t = 0 (toward corner 1), Em edge s = 0. Moving Fm of corner 0 keeps t = 0 fixed.
    const H = G.slice();
    for (let x = 0; x < 3; x++) H[12 + x]! += 5; // corner 0's Fm
    for (const s of [0.2, 0.5, 0.8]) expectNear(gregory(H, s, 0).out.subarray(0, 9), gregory(G, s, 0).out.subarray(0, 9), 1e-12);
    const t = 0.4;
    expect(Math.abs(gregory(H, 0.3, t).out[0]! - gregory(G, 0.3, t).out[0]!)).toBeGreaterThan(0.1);
  });

  it('beside a corner (s + t subnormal) and on it: finite, at the corner point', () => {
    for (const [s, t] of [
      [0, 0],
      [5e-324, 5e-324],
      [1e-310, 0],
      [0, 1e-310],
    ] as const) {
      const { out } = gregory(G, s, t);
      for (const x of out) expect(Number.isFinite(x)).toBe(true);
      expectNear(out.subarray(0, 3), grid[0]![0]!, 1e-14);
    }
    for (const [s, t] of [
      [1, 0],
      [1, 1],
      [0, 1],
    ] as const) {
      const { out } = gregory(G, s, t);
      for (const x of out) expect(Number.isFinite(x)).toBe(true);
    }
  });
});

describe('evaluateGregory: scale, flat patches, the vanishing corners', () => {
  const grid = randomGrid(3);
  const G = gregoryFrom(grid);

  it('the derivatives times `scale`, the normal unchanged', () => {
    for (const scale of [2, 0.5, 16]) {
      const a = gregory(G, 0.3, 0.6).out;
      const b = gregory(G, 0.3, 0.6, scale).out;
      expectNear(b.subarray(0, 3), a.subarray(0, 3), 0);
      expectNear(
        b.subarray(3, 9),
        Array.from(a.subarray(3, 9), (x) => scale * x),
        1e-13,
      );
      expectNear(b.subarray(9, 12), a.subarray(9, 12), 1e-14);
    }
  });

  it('a patch collapsed to a point: zero derivatives and a zero normal, not NaN', () => {
    // At the origin, so that the derivative sums are exactly zero (elsewhere they are rounding noise).
    const P = new Float64Array(60);
    for (const [s, t] of SITES) {
      const { out } = gregory(P, s, t);
      expect(Array.from(out)).toEqual(new Array(12).fill(0));
    }
  });

  it('returns true only exactly on a corner whose bit is set', () => {
    const at: [number, number][] = [
      [0, 0],
      [1, 0],
      [1, 1],
      [0, 1],
    ];
    for (let q = 0; q < 4; q++) {
      for (let k = 0; k < 4; k++) {
        expect(gregory(G, at[k]![0], at[k]![1], 1, 1 << q).onVanishing).toBe(k === q);
        expect(gregory(G, at[k]![0], at[k]![1], 1, 15 ^ (1 << q)).onVanishing).toBe(k !== q);
      }
    }
    for (const [s, t] of [
      [0.5, 0.5],
      [0, 0.5],
      [0.5, 0],
      [1, 0.5],
      [0.5, 1],
      [1e-300, 0],
    ] as const)
      expect(gregory(G, s, t, 1, 15).onVanishing).toBe(false);
    expect(gregory(G, 0, 0, 1, 0).onVanishing).toBe(false);
  });
});

describe('cornerAt', () => {
  it('numbers the corners counter-clockwise from (0, 0); anything else is −1', () => {
    expect([cornerAt(0, 0), cornerAt(1, 0), cornerAt(1, 1), cornerAt(0, 1)]).toEqual([0, 1, 2, 3]);
    for (const [s, t] of [
      [0.5, 0],
      [0, 0.5],
      [1, 0.5],
      [0.5, 1],
      [0.5, 0.5],
      [1e-300, 0],
      [1, 1 - 1e-16],
    ] as const)
      expect(cornerAt(s, t)).toBe(-1);
  });
});

describe('gregoryPatchPoints', () => {
  it('on the all-regular torus: the end cap is the face’s bicubic B-spline patch (the limit surface)', () => {
    const cage = torusCage(8, 6);
    const lv = buildTopology(cage).level;
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const G = new Float64Array(60).fill(7); // stale contents must not leak into the sum
    const want = new Float64Array(12);
    let worst = 0;
    for (const face of [0, 5, 13, 29, 47]) {
      expect(gregoryPatchPoints(lv, cage.positions, face, G)).toBe(true);
      for (const [s, t] of SITES) {
        const { out } = gregory(G, s, t);
        expect(ev.evaluate(face, s, t, want)).toBe(true);
        expect(ev.lastSampleKind).toBe(1);
        for (let i = 0; i < 12; i++) worst = Math.max(worst, Math.abs(out[i]! - want[i]!));
      }
      G.fill(7);
    }
    expect(worst).toBeLessThan(1e-12);
  });

  it('false where a corner touches a triangle (the pyramid’s base), G untouched', () => {
    const cage = pyramidCage();
    const lv = buildTopology(cage).level;
    let quad = -1;
    for (let f = 0; f < lv.numFaces; f++) if (lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! === 4) quad = f;
    expect(quad).toBeGreaterThanOrEqual(0);
    const G = new Float64Array(60).fill(7);
    expect(gregoryPatchPoints(lv, cage.positions, quad, G)).toBe(false);
    expect(G.every((x) => x === 7)).toBe(true);
  });
});
