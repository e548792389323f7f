/**
 * LimitEvaluator's interpolated innermost cell (eval/limit.ts evalInnermost where
 * gregoryPatchPoints fails: a corner whose faces are not all quads). No plan reaches it: every
 * local mesh is at level 1 or deeper (a cage's non-quad faces and their neighbours are never
 * level-0 regions, plan.ts), where all faces are quads and the Gregory patch always exists — so
 * it is called here directly, on a level-0 node holding triangles, and checked against its
 * definition with values from the public evaluator: the position bilinear between the corners'
 * exact limit points (the plan's own exact corner samples), du and dv the cell's chords times
 * its scale, projected onto the tangent plane of the blended normal, which is the normalised
 * bilinear blend of the corners' one-sided limit normals (those without one left out, and the
 * sample flagged near-degenerate).
 *
 * Also here: the near-degenerate flag on a flat cage (unit normals with zero components).
 */
import { describe, expect, it } from 'vitest';
import { DescentEvaluator, VANISHING_STEP, blendNormals, normalFromDerivatives } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { cubeCage, gridCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { buildTopology } from '../../src/topology/build.js';

type Innermost = (node: object, face: number, s: number, t: number, scale: number, out: Float64Array) => void;

/** Calls the private evalInnermost on face 0 of the cage's own level 0. */
function innermost(ev: LimitEvaluator, cage: Cage, s: number, t: number, scale: number, out: Float64Array): void {
  const node = { level: buildTopology(cage).level, positions: cage.positions, absLevel: 0, finest: 0, anchor: -1, children: new Map() };
  (ev as unknown as { evalInnermost: Innermost }).evalInnermost(node, 0, s, t, scale, out);
}

const CORNERS = [
  [0, 0],
  [1, 0],
  [1, 1],
  [0, 1],
] as const;

/**
 * The expected sample on quad face 0 (its ptex face 0) at (s, t): corner limit points and
 * normals from the evaluator's own exact samples at the ptex corners (zero where `noNormal`).
 */
function expected(ev: LimitEvaluator, s: number, t: number, scale: number, noNormal: number[]): Float64Array {
  const L = new Float64Array(12);
  const N = new Float64Array(12);
  const o = new Float64Array(12);
  CORNERS.forEach(([u, v], k) => {
    expect(ev.evaluate(0, u, v, o)).toBe(true);
    L.set(o.subarray(0, 3), 3 * k);
    if (!noNormal.includes(k)) N.set(o.subarray(9, 12), 3 * k);
  });
  const w = [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t];
  const want = new Float64Array(12);
  for (let c = 0; c < 3; c++) {
    want[c] = w[0]! * L[c]! + w[1]! * L[3 + c]! + w[2]! * L[6 + c]! + w[3]! * L[9 + c]!;
    want[3 + c] = scale * ((1 - t) * (L[3 + c]! - L[c]!) + t * (L[6 + c]! - L[9 + c]!));
    want[6 + c] = scale * ((1 - s) * (L[9 + c]! - L[c]!) + s * (L[6 + c]! - L[3 + c]!));
  }
  blendNormals(N, w, want);
  return want;
}

const SITES = [
  [0, 0],
  [0.3, 0.7],
  [1, 0.25],
  [0.6, 1],
  [1, 1],
  [0.5, 0.5],
  [0.9, 0.05],
] as const;

describe('the interpolated innermost cell (no Gregory patch: a triangle at a corner)', () => {
  // At level 0 a corner with a triangle among its faces has no one-sided limit normal either
  // (oneSidedTangentWeights needs quads), so the blend is over the others.
  // Not tested: a smooth interior corner beside a triangle (the pyramid's base) — its limit
  // mask (limitPositionWeights) is the quad one, whose face weights read a triangle's
  // "opposite corner" out of range: NaN. Unreachable like the whole fallback (no plan has a
  // level-0 local mesh); noted in docs/robustness.md.
  it('a quad of a 2 × 2 grid with a triangle on its outer edge: the blend of its other two corners’ normals', () => {
    // gridCage(2)'s face 0 is 0 3 4 1; the triangle 0 1 9 on its boundary edge takes the
    // normals of corners 0 (vertex 0) and 3 (vertex 1); corners 1 (vertex 3, boundary, two
    // quads) and 2 (vertex 4, interior) keep theirs. Bent, so that no normal is axis-aligned.
    const p: number[] = [];
    for (let i = 0; i <= 2; i++) for (let j = 0; j <= 2; j++) p.push(j / 2 - 0.5, 0.15 * Math.sin(3 * i + j) + 0.1 * i * j, i / 2 - 0.5);
    p.push(-0.25, 0.1, -0.9);
    const faces = [
      [0, 3, 4, 1],
      [1, 4, 5, 2],
      [3, 6, 7, 4],
      [4, 7, 8, 5],
      [0, 1, 9],
    ];
    const cage = makeCage(p, faces);
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const got = new Float64Array(12);
    // The corner normals' buffer is shared: an innermost cell of the cube first sets all four.
    const cube = cubeCage();
    const other = new LimitEvaluator(buildPlan(cube, { finestLevel: 3 }), cube.positions);
    for (const [s, t] of SITES) {
      const want = expected(ev, s, t, 2, [0, 3]);
      expect(other.evaluate(0, 2 ** -6, 2 ** -6, got)).toBe(true);
      expect(other.lastSampleKind).toBe(3);
      innermost(ev, cage, s, t, 2, got);
      expect(ev.lastSampleKind).toBe(3);
      expect(ev.lastSampleNearDegenerate).toBe(true);
      for (let k = 0; k < 12; k++) expect(got[k]!, `(${s}, ${t}) [${k}]`).toBeCloseTo(want[k]!, 9);
    }
  });
});

describe('lastSampleNearDegenerate on a flat cage', () => {
  it.each([0, 1, 2])('is clear in the innermost cells and on the corner of a flat valence-5 vertex (normal axis %i)', (axis) => {
    // A flat disk around a valence-5 vertex in the plane normal to coordinate `axis`: every
    // one-sided normal is ±(that axis), with two zero components — only a normal that is zero
    // as a whole marks a corner without one (the three planes hold each component's test).
    const n = 5;
    const p = [0, 0, 0];
    const faces: number[][] = [];
    for (let j = 0; j < 2 * n; j++) {
      const a = (Math.PI * j) / n;
      const r = j % 2 ? 1.2 : 1;
      const q = [0, 0, 0];
      q[(axis + 1) % 3] = r * Math.cos(a);
      q[(axis + 2) % 3] = r * Math.sin(a);
      p.push(...q);
    }
    for (let i = 0; i < n; i++) faces.push([0, 1 + 2 * i, 1 + ((2 * i + 1) % (2 * n)), 1 + ((2 * i + 2) % (2 * n))]);
    const cage = makeCage(p, faces);
    const ev = new LimitEvaluator(buildPlan(cage, { finestLevel: 3 }), cage.positions);
    const out = new Float64Array(12);
    let cells = 0;
    for (let f = 0; f < ev.numPtexFaces; f++) {
      ev.evaluate(f, 2 ** -8, 2 ** -8, out);
      if (ev.lastSampleKind !== 3) continue;
      cells++;
      expect(Math.abs(out[9 + axis]!)).toBeCloseTo(1, 12);
      expect(ev.lastSampleNearDegenerate).toBe(false);
    }
    expect(cells).toBe(n);
    // Exactly on the EV (the corner short cut, kind 2): its normal is a normal — with the EV as
    // each face's corner 0 and, the faces' corners turned, as corner 3.
    const turned = makeCage(
      p,
      faces.map(([a, b, c, d]) => [b!, c!, d!, a!]),
    );
    const evTurned = new LimitEvaluator(buildPlan(turned, { finestLevel: 3 }), turned.positions);
    for (const [e, u, v] of [
      [ev, 0, 0],
      [evTurned, 0, 1],
    ] as const) {
      for (let f = 0; f < e.numPtexFaces; f++) {
        e.evaluate(f, u, v, out);
        expect(e.lastSampleKind).toBe(2);
        expect(Math.abs(out[9 + axis]!)).toBeCloseTo(1, 12);
        expect(e.lastSampleNearDegenerate).toBe(false);
      }
    }
  });
});

describe('a corner whose tangents vanish, on a bent grid', () => {
  it('takes its normal from VANISHING_STEP inside the face (reference and descent mirror)', () => {
    // The 2 × 2 grid's four outer corners (one face each, smooth boundary: edge-only) have
    // parallel one-sided tangents: du × dv there is rounding noise. Bent, so that the noise's
    // direction is not the surface's (on the flat grid every normal is ±y, the noise's too).
    const grid = gridCage(2);
    const p = grid.positions;
    for (let i = 0; i < p.length; i += 3) p[i + 1] = 0.4 * p[i]! * p[i]! - 0.3 * p[i + 2]! + 0.2 * p[i]! * p[i + 2]!;
    const cage = makeCage(
      p,
      [0, 1, 2, 3].map((f) => Array.from(grid.faceVertices.subarray(4 * f, 4 * f + 4))),
      {
        options: { boundary: 'edge-only' },
      },
    );
    const plan = buildPlan(cage, { finestLevel: 4 });
    const ref = new LimitEvaluator(plan, cage.positions);
    const mirror = new DescentEvaluator(plan, compileDescent(plan), cage.positions);
    const corner = new Float64Array(12);
    const inside = new Float64Array(12);
    let vanishing = 0;
    for (const ev of [ref, mirror]) {
      for (let f = 0; f < 4; f++) {
        for (const [u, v] of CORNERS) {
          expect(ev.evaluate(f, u, v, corner)).toBe(true);
          expect(ev.evaluate(f, u + (0.5 - u) * VANISHING_STEP, v + (0.5 - v) * VANISHING_STEP, inside)).toBe(true);
          if (ev === ref && ref.lastSampleKind === 1) continue;
          const own = new Float64Array(12);
          own.set(corner.subarray(3, 9), 3);
          normalFromDerivatives(own);
          // du × dv at the grid's corner is noise: far from the normal inside.
          if (Math.abs(own[9]! * inside[9]! + own[10]! * inside[10]! + own[11]! * inside[11]!) > 0.999) continue;
          vanishing++;
          expect(Array.from(corner.subarray(9, 12))).toEqual(Array.from(inside.subarray(9, 12)));
        }
      }
    }
    // Both evaluators, each of the four grid corners.
    expect(vanishing).toBe(8);
  });
});
