/**
 * Limit evaluation (src/eval/limit.ts): exact values where they are known by hand (regular
 * vertex limit masks, the cube's corners, an infinitely sharp crease curve), continuity
 * across ptex faces, derivatives against finite differences, normals, translation
 * invariance, holes, argument checks, and the `evaluateLimit` convenience.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { bsplineWeights } from '../../src/eval/bspline.js';
import { LimitEvaluator, evaluateLimit } from '../../src/eval/limit.js';
import { BUILTIN_CAGES, creasedCubeCage, cubeCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import { thrown } from '../helpers.js';

const shared = (name: string): Cage =>
  parseObj(readFileSync(fileURLToPath(new URL(`../../../shared/meshes/opensubdiv/${name}`, import.meta.url)), 'utf8')).cage;

type V3 = [number, number, number];
const vec = (P: ArrayLike<number>, i: number): V3 => [P[3 * i]!, P[3 * i + 1]!, P[3 * i + 2]!];
const sub = (a: ArrayLike<number>, b: ArrayLike<number>): V3 => [a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!];
const dot = (a: ArrayLike<number>, b: ArrayLike<number>) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
const norm = (a: ArrayLike<number>) => Math.hypot(a[0]!, a[1]!, a[2]!);
const dist = (a: ArrayLike<number>, b: ArrayLike<number>) => norm(sub(a, b));

function evaluator(cage: Cage): LimitEvaluator {
  return new LimitEvaluator(buildPlan(cage), cage.positions);
}

function bboxDiagonal(P: Float64Array): number {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < P.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3]!, P[i]!);
    hi[i % 3] = Math.max(hi[i % 3]!, P[i]!);
  }
  return dist(lo, hi);
}

/** Evaluates and returns a copy of the 12 outputs (asserting there is a surface). */
function sample(ev: LimitEvaluator, p: number, u: number, v: number): Float64Array {
  const out = new Float64Array(12);
  expect(ev.evaluate(p, u, v, out)).toBe(true);
  return out;
}

describe('regular torus: ptex corners are vertex limit points', () => {
  const rings = 8;
  const segs = 6;
  const cage = torusCage(rings, segs);
  const ev = evaluator(cage);
  const idx = (i: number, j: number) => (((i % rings) + rings) % rings) * segs + (((j % segs) + segs) % segs);
  /** 4/9 v + 1/9 Σ edge neighbours + 1/36 Σ diagonal neighbours. */
  const limitOf = (i: number, j: number): V3 => {
    const out: V3 = [0, 0, 0];
    const add = (w: number, a: number, b: number) => {
      const p = vec(cage.positions, idx(a, b));
      for (let c = 0; c < 3; c++) out[c]! += w * p[c]!;
    };
    add(4 / 9, i, j);
    for (const [a, b] of [
      [1, 0],
      [-1, 0],
      [0, 1],
      [0, -1],
    ])
      add(1 / 9, i + a!, j + b!);
    for (const [a, b] of [
      [1, 1],
      [1, -1],
      [-1, 1],
      [-1, -1],
    ])
      add(1 / 36, i + a!, j + b!);
    return out;
  };

  it('at all four corners of all 48 faces, to 1e-12', () => {
    let worst = 0;
    for (let f = 0; f < rings * segs; f++) {
      const i = Math.floor(f / segs);
      const j = f % segs;
      // Face (i, j) is [idx(i, j), idx(i, j+1), idx(i+1, j+1), idx(i+1, j)] at (0,0), (1,0), (1,1), (0,1).
      const corners: [number, number, number, number][] = [
        [0, 0, i, j],
        [1, 0, i, j + 1],
        [1, 1, i + 1, j + 1],
        [0, 1, i + 1, j],
      ];
      for (const [u, v, a, b] of corners) {
        worst = Math.max(worst, dist(sample(ev, f, u, v), limitOf(a, b)));
        expect(ev.lastSampleKind).toBe(1); // a patch
      }
    }
    expect(worst).toBeLessThan(1e-12);
  });

  it('the derivative along a grid line at a corner is the tangent mask (Σ ±1/12 diagonals, ±1/3 edge)', () => {
    // ∂/∂u at vertex (i, j) of the uniform bicubic: (P(j+1) − P(j−1))·(4/6)/2 + diagonal rows (1/6)/2.
    for (let f = 0; f < rings * segs; f += 5) {
      const i = Math.floor(f / segs);
      const j = f % segs;
      const du: V3 = [0, 0, 0];
      for (const [di, w] of [
        [-1, 1 / 12],
        [0, 4 / 12],
        [1, 1 / 12],
      ] as const) {
        const d = sub(vec(cage.positions, idx(i + di, j + 1)), vec(cage.positions, idx(i + di, j - 1)));
        for (let c = 0; c < 3; c++) du[c]! += w * d[c]!;
      }
      const s = sample(ev, f, 0, 0);
      expect(dist(s.subarray(3, 6), du)).toBeLessThan(1e-12);
    }
  });
});

describe('the cube: corners at the limit mask, sample kinds', () => {
  const cage = cubeCage();
  const ev = evaluator(cage);

  it('every ptex corner is (9v + 4 Σ neighbours + Σ diagonals)/24 = ±¼ (valence 3)', () => {
    for (let f = 0; f < 6; f++) {
      const fv = Array.from(cage.faceVertices.subarray(4 * f, 4 * f + 4));
      const uv = [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ] as const;
      for (let k = 0; k < 4; k++) {
        const s = sample(ev, f, uv[k]![0], uv[k]![1]);
        const want = vec(cage.positions, fv[k]!).map((x) => x / 2);
        expect(dist(s, want)).toBeLessThan(1e-14);
        expect(ev.lastSampleKind).toBe(2); // an irregular corner's exact limit point
        // The normal at a corner of the cube points along the diagonal.
        expect(
          dist(
            s.subarray(9, 12),
            want.map((x) => x / norm(want)),
          ),
        ).toBeLessThan(1e-12);
      }
    }
  });

  it('away from the corners the samples land on patches (kind 1)', () => {
    for (const [u, v] of [
      [0.5, 0],
      [0.5, 0.5],
      [0.25, 0.75],
      [0.01, 0.02],
    ]) {
      sample(ev, 2, u!, v!);
      expect(ev.lastSampleKind).toBe(1);
    }
  });

  it('the centre of a cube face lies on its axis, inside the cage, with the axis as normal', () => {
    // Face 1 is the top (z = +½): by symmetry its centre's limit lies on the z axis.
    const s = sample(ev, 1, 0.5, 0.5);
    expect(Math.abs(s[0]!)).toBeLessThan(1e-14);
    expect(Math.abs(s[1]!)).toBeLessThan(1e-14);
    expect(s[2]!).toBeGreaterThan(0.25);
    expect(s[2]!).toBeLessThan(0.5);
    expect(dist(s.subarray(9, 12), [0, 0, 1])).toBeLessThan(1e-12);
  });
});

/**
 * The sides of every ptex face as half-sides between "nodes" — cage vertices V, cage-edge
 * midpoints E and n-gon centres F — with their (u, v) at both ends. A quad's ptex face has
 * corners V(fv0..3) at (0,0), (1,0), (1,1), (0,1) and each side splits at its E; the ptex
 * face c of an n-gon has V(corner c) at (0,0), E(edge c) at (1,0), F at (1,1) and
 * E(edge c − 1) at (0,1). Two half-sides with the same two nodes trace the same curve.
 */
interface HalfSide {
  ptex: number;
  a: string;
  b: string;
  uvA: [number, number];
  uvB: [number, number];
}
function halfSides(cage: Cage, facePtexOffset: Uint32Array): HalfSide[] {
  const out: HalfSide[] = [];
  const nF = cage.faceOffsets.length - 1;
  const push = (ptex: number, a: string, uvA: [number, number], b: string, uvB: [number, number]) => {
    // Canonical direction: from the smaller node key.
    if (a < b) out.push({ ptex, a, b, uvA, uvB });
    else out.push({ ptex, a: b, b: a, uvA: uvB, uvB: uvA });
  };
  for (let f = 0; f < nF; f++) {
    const o = cage.faceOffsets[f]!;
    const n = cage.faceOffsets[f + 1]! - o;
    const V = (k: number) => `V${cage.faceVertices[o + (((k % n) + n) % n)]!}`;
    const E = (k: number) => {
      const x = cage.faceVertices[o + (((k % n) + n) % n)]!;
      const y = cage.faceVertices[o + ((((k + 1) % n) + n) % n)]!;
      return `E${Math.min(x, y)}-${Math.max(x, y)}`;
    };
    const p0 = facePtexOffset[f]!;
    if (n === 4) {
      const uv: [number, number][] = [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ];
      for (let k = 0; k < 4; k++) {
        const A = uv[k]!;
        const B = uv[(k + 1) % 4]!;
        const M: [number, number] = [(A[0] + B[0]) / 2, (A[1] + B[1]) / 2];
        push(p0, V(k), A, E(k), M);
        push(p0, E(k), M, V(k + 1), B);
      }
    } else {
      for (let c = 0; c < n; c++) {
        const F = `F${f}`;
        push(p0 + c, V(c), [0, 0], E(c), [1, 0]);
        push(p0 + c, E(c), [1, 0], F, [1, 1]);
        push(p0 + c, F, [1, 1], E(c - 1), [0, 1]);
        push(p0 + c, E(c - 1), [0, 1], V(c), [0, 0]);
      }
    }
  }
  return out;
}

const CONTINUITY: [string, () => Cage][] = [
  ...Object.entries(BUILTIN_CAGES),
  ['catmark_cube.obj', () => shared('catmark_cube.obj')],
  ['catmark_pyramid.obj', () => shared('catmark_pyramid.obj')],
  ['catmark_tent.obj', () => shared('catmark_tent.obj')],
];

describe.each(CONTINUITY)('%s: continuous across ptex faces', (_name, make) => {
  const cage = make();
  const plan = buildPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  const tol = 1e-9 * bboxDiagonal(cage.positions);

  it('both sides of every shared ptex boundary agree at matching parameters', () => {
    const groups = new Map<string, HalfSide[]>();
    for (const h of halfSides(cage, plan.facePtexOffset)) {
      const key = `${h.a}|${h.b}`;
      if (!groups.has(key)) groups.set(key, []);
      groups.get(key)!.push(h);
    }
    let shared = 0;
    let worst = 0;
    for (const g of groups.values()) {
      if (g.length < 2) continue;
      shared++;
      for (const t of [0, 0.1, 0.25, 0.37, 0.5, 0.81, 1]) {
        const at = (h: HalfSide) => {
          const u = h.uvA[0] + t * (h.uvB[0] - h.uvA[0]);
          const v = h.uvA[1] + t * (h.uvB[1] - h.uvA[1]);
          return sample(ev, h.ptex, u, v).slice(0, 3);
        };
        const ref = at(g[0]!);
        for (const h of g.slice(1)) worst = Math.max(worst, dist(at(h), ref));
      }
    }
    expect(shared).toBeGreaterThan(0);
    expect(worst).toBeLessThanOrEqual(tol);
  });
});

describe('derivatives are d/du and d/dv of the position', () => {
  const h = 1e-5;
  const cases: [string, Cage][] = [
    ['torus', torusCage()],
    ['cube', cubeCage()],
    ['creased cube', creasedCubeCage()],
    ['creased cube, sharpness 0.5', creasedCubeCage(0.5)],
  ];
  it.each(cases)('%s: central differences at interior samples (relative 1e-5)', (_name, cage) => {
    const ev = evaluator(cage);
    const params = [0.13, 0.37, 0.62, 0.88];
    let worst = 0;
    for (let p = 0; p < ev.numPtexFaces; p++) {
      for (const u of params) {
        for (const v of params) {
          const s = sample(ev, p, u, v);
          const fdu = sub(sample(ev, p, u + h, v), sample(ev, p, u - h, v)).map((x) => x / (2 * h));
          const fdv = sub(sample(ev, p, u, v + h), sample(ev, p, u, v - h)).map((x) => x / (2 * h));
          worst = Math.max(
            worst,
            dist(fdu, s.subarray(3, 6)) / norm(s.subarray(3, 6)),
            dist(fdv, s.subarray(6, 9)) / norm(s.subarray(6, 9)),
          );
        }
      }
    }
    expect(worst).toBeLessThan(1e-5);
  });
});

describe('normals', () => {
  const params = [0, 0.05, 0.3, 0.5, 0.77, 1];

  it('unit and outward on the cube: dot with position − centroid > 0', () => {
    const ev = evaluator(cubeCage());
    for (let p = 0; p < 6; p++) {
      for (const u of params) {
        for (const v of params) {
          const s = sample(ev, p, u, v);
          expect(norm(s.subarray(9, 12))).toBeCloseTo(1, 14);
          expect(dot(s.subarray(9, 12), s)).toBeGreaterThan(0.1); // the centroid is the origin
          // The normal is du × dv normalised.
          const du = s.subarray(3, 6);
          const dv = s.subarray(6, 9);
          const cr = [du[1]! * dv[2]! - du[2]! * dv[1]!, du[2]! * dv[0]! - du[0]! * dv[2]!, du[0]! * dv[1]! - du[1]! * dv[0]!];
          const l = norm(cr);
          if (ev.lastSampleKind === 1)
            expect(
              dist(
                cr.map((x) => x / l),
                s.subarray(9, 12),
              ),
            ).toBeLessThan(1e-12);
        }
      }
    }
  });

  it('unit and outward on the torus: dot with position − the tube centre > 0', () => {
    // The torus's centroid is inside the hole, so "outward" is away from the tube's core circle.
    const R = 1;
    const ev = evaluator(torusCage());
    for (let p = 0; p < ev.numPtexFaces; p++) {
      for (const u of params) {
        for (const v of params) {
          const s = sample(ev, p, u, v);
          expect(norm(s.subarray(9, 12))).toBeCloseTo(1, 14);
          const r = Math.hypot(s[0]!, s[2]!);
          const core = [(R * s[0]!) / r, 0, (R * s[2]!) / r];
          expect(dot(s.subarray(9, 12), sub(s, core))).toBeGreaterThan(0);
        }
      }
    }
  });
});

describe('translation invariance', () => {
  it('the cube moved by (10, −3, 5): positions move by exactly that, normals and derivatives stay', () => {
    const a = cubeCage();
    const b = cubeCage();
    const d: V3 = [10, -3, 5];
    for (let i = 0; i < b.positions.length; i++) b.positions[i]! += d[i % 3]!;
    const ea = evaluator(a);
    const eb = evaluator(b);
    let worstP = 0;
    let worstN = 0;
    let worstD = 0;
    for (let p = 0; p < 6; p++) {
      for (const u of [0, 0.2, 0.5, 0.9, 1]) {
        for (const v of [0, 0.35, 0.5, 1]) {
          const sa = sample(ea, p, u, v);
          const sb = sample(eb, p, u, v);
          worstP = Math.max(worstP, dist(sub(sb, sa), d));
          worstN = Math.max(worstN, dist(sa.subarray(9, 12), sb.subarray(9, 12)));
          worstD = Math.max(worstD, dist(sa.subarray(3, 6), sb.subarray(3, 6)), dist(sa.subarray(6, 9), sb.subarray(6, 9)));
        }
      }
    }
    expect(worstP).toBeLessThan(1e-9);
    expect(worstN).toBeLessThan(1e-9);
    expect(worstD).toBeLessThan(1e-9);
  });
});

describe('holes', () => {
  it("a hole's ptex face: evaluate returns false, NaNs, lastSampleKind 0; its neighbours still evaluate", () => {
    const cage = cubeCage();
    cage.holes = Uint32Array.of(1);
    const ev = evaluator(cage);
    const out = new Float64Array(12);
    for (const [u, v] of [
      [0.5, 0.5],
      [0, 0],
      [1, 0.3],
    ]) {
      expect(ev.evaluate(0, 0.5, 0.5, out)).toBe(true);
      expect(ev.lastSampleKind).not.toBe(0);
      expect(ev.evaluate(1, u!, v!, out)).toBe(false);
      expect(Array.from(out).every(Number.isNaN)).toBe(true);
      expect(ev.lastSampleKind).toBe(0);
    }
    // Faces around the hole still have a surface, up to its border.
    for (const p of [0, 2, 3, 4, 5]) sample(ev, p, 0.5, 1);
  });

  it('a triangle hole: all its ptex faces have no surface', () => {
    const cage = pyramidCage();
    cage.holes = Uint32Array.of(3);
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const out = new Float64Array(12);
    for (let p = 0; p < ev.numPtexFaces; p++) {
      const hole = p >= plan.facePtexOffset[3]! && p < plan.facePtexOffset[4]!;
      expect(ev.evaluate(p, 0.25, 0.6, out)).toBe(!hole);
      expect(ev.lastSampleKind === 0).toBe(hole);
    }
  });
});

describe('invalid arguments', () => {
  const ev = evaluator(cubeCage());
  const out = new Float64Array(12);
  it.each([
    [-1, 0.5, 0.5],
    [6, 0.5, 0.5],
    [1.5, 0.5, 0.5],
    [NaN, 0.5, 0.5],
    [0, -0.01, 0.5],
    [0, 1.01, 0.5],
    [0, 0.5, -1e-12],
    [0, 0.5, 1 + 1e-12],
    [0, NaN, 0.5],
    [0, 0.5, NaN],
    [0, Infinity, 0.5],
  ])('evaluate(%s, %s, %s) throws an option error', (p, u, v) => {
    expect(thrown(() => ev.evaluate(p, u, v, out)).kind).toBe('option');
  });

  it('positions of the wrong length are an option error', () => {
    const plan = buildPlan(cubeCage());
    expect(thrown(() => new LimitEvaluator(plan, new Float64Array(21))).kind).toBe('option');
  });
});

describe('evaluateLimit', () => {
  it('returns the same numbers as LimitEvaluator, and null on a hole', () => {
    const cage = pyramidCage();
    cage.holes = Uint32Array.of(2);
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const out = new Float64Array(12);
    for (let p = 0; p < ev.numPtexFaces; p++) {
      for (const [u, v] of [
        [0, 0],
        [0.3, 0.7],
        [1, 0.5],
        [0.5, 0.5],
      ]) {
        const r = evaluateLimit(plan, cage.positions, p, u!, v!);
        if (!ev.evaluate(p, u!, v!, out)) {
          expect(r).toBeNull();
          continue;
        }
        expect(r).not.toBeNull();
        expect([...r!.position, ...r!.du, ...r!.dv, ...r!.normal]).toEqual(Array.from(out));
      }
    }
  });
});

const CORNER_UV: [number, number][] = [
  [0, 0],
  [1, 0],
  [1, 1],
  [0, 1],
];

describe('an infinitely sharp crease loop (creased cube, sharpness 10 on the top face)', () => {
  const cage = creasedCubeCage(10);
  const ev = evaluator(cage);
  const P = cage.positions;
  // The crease loop is 4 → 5 → 6 → 7 → 4 (the top face, face 1 = [4, 5, 6, 7]).
  const loop = [4, 5, 6, 7];
  const around = (v: number): [number, number] => {
    const i = loop.indexOf(v);
    return [loop[(i + 3) % 4]!, loop[(i + 1) % 4]!];
  };

  it('at every ptex corner on the crease: (P_prev + 4 P + P_next)/6 of the crease vertices', () => {
    const uv = [
      [0, 0],
      [1, 0],
      [1, 1],
      [0, 1],
    ] as const;
    let checked = 0;
    for (let f = 0; f < 6; f++) {
      for (let k = 0; k < 4; k++) {
        const v = cage.faceVertices[4 * f + k]!;
        if (!loop.includes(v)) continue;
        const [a, b] = around(v);
        const want = [0, 1, 2].map((c) => (P[3 * a + c]! + 4 * P[3 * v + c]! + P[3 * b + c]!) / 6);
        expect(dist(sample(ev, f, uv[k]![0], uv[k]![1]), want)).toBeLessThan(1e-12);
        checked++;
      }
    }
    expect(checked).toBe(12); // 4 vertices × 3 faces each
  });

  it('along each crease edge, away from its ends: the uniform B-spline of the loop, from both sides', () => {
    // Face 1's edge k runs from loop[k] to loop[k + 1]; the side face across it shares the curve.
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    const top = [
      [0, 0, 1, 0],
      [1, 0, 1, 1],
      [1, 1, 0, 1],
      [0, 1, 0, 0],
    ]; // (u, v) at the start and end of face 1's edge k
    for (let k = 0; k < 4; k++) {
      const ctrl = [loop[(k + 3) % 4]!, loop[k]!, loop[(k + 1) % 4]!, loop[(k + 2) % 4]!];
      for (const t of [0.1, 0.3, 0.5, 0.7, 0.9]) {
        bsplineWeights(t, w, dw);
        const want = [0, 1, 2].map((c) => ctrl.reduce((s, i, j) => s + w[j]! * P[3 * i + c]!, 0));
        const [u0, v0, u1, v1] = top[k]!;
        expect(dist(sample(ev, 1, u0! + t * (u1! - u0!), v0! + t * (v1! - v0!)), want)).toBeLessThan(1e-12);
        // The side face across the edge: from its corner at loop[k] to its corner at loop[k + 1].
        const g = [0, 2, 3, 4, 5].find((f) => [ctrl[1]!, ctrl[2]!].every((x) => cage.faceVertices.subarray(4 * f, 4 * f + 4).includes(x)))!;
        const ka = cage.faceVertices.subarray(4 * g, 4 * g + 4).indexOf(ctrl[1]!);
        const kb = cage.faceVertices.subarray(4 * g, 4 * g + 4).indexOf(ctrl[2]!);
        const a = CORNER_UV[ka]!;
        const b = CORNER_UV[kb]!;
        expect(dist(sample(ev, g, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])), want)).toBeLessThan(1e-12);
      }
    }
  });
});

describe('setCage', () => {
  it('a moved cage moves the surface (scaling the cage scales every sample)', () => {
    const cage = cubeCage();
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const a = new Float64Array(12);
    const b = new Float64Array(12);
    ev.evaluate(0, 0.3, 0.7, a);
    ev.evaluate(2, 0, 0, b); // an extraordinary corner (cached local mesh)
    const before = [Array.from(a), Array.from(b)];
    ev.setCage(cage.positions.map((x) => 2 * x));
    ev.evaluate(0, 0.3, 0.7, a);
    ev.evaluate(2, 0, 0, b);
    for (let c = 0; c < 3; c++) {
      expect(a[c]).toBeCloseTo(2 * before[0]![c]!, 12);
      expect(b[c]).toBeCloseTo(2 * before[1]![c]!, 12);
    }
    expect(() => ev.setCage(new Float64Array(3))).toThrow(/plan is for 8 vertices/);
  });
});
