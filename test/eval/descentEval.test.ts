/**
 * DescentEvaluator (src/eval/descentEval.ts), the f64 mirror of the GPU passes, on small cages
 * in a few seconds — the unit tests its mutation run uses (test/eval/descent.test.ts walks every
 * shared shape and model, minutes per mutant). Against LimitEvaluator (the reference, held to
 * OpenSubdiv by test/eval/limitOsd.test.ts): every output — position, ∂u, ∂v and normal, not
 * only P and N — on grids and on geometric sequences toward every ptex corner (2^-1 … 2^-12)
 * and the corners themselves, where the ring walk goes block by block to the Gregory cell and
 * the corner short cut runs. Then what the reference cannot see: the GPU's corner derivatives
 * (exactCornerDerivatives off), the ring steps a sample reads, the subdivision pass on new
 * positions and shared points, the tensor line form, the bilinear inner cell and the exported
 * helpers (unitCross, blendNormals, normalFromDerivatives) against their definitions.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import {
  DescentEvaluator,
  TANGENT_RATIO,
  TANGENT_SIN,
  VANISHING_STEP,
  blendNormals,
  normalFromDerivatives,
  unitCross,
} from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { CellKind, type Descent, RING_STRIDE, cellSize, compileDescent } from '../../src/plan/descent.js';
import { NO_LINES } from '../../src/plan/lineRegions.js';
import { type Plan, buildPlan } from '../../src/plan/plan.js';
import { bboxDiagonal, thrown } from '../helpers.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
const shape = (name: string) => (): Cage => {
  const file = join(shapes, name);
  return parseObj(readFileSync(file, 'utf8'), { file }).cage;
};

/**
 * A 3 × 3 grid plus (0.3, 0.7), then (d, d), (d, 0), (0, d) toward every corner for
 * d = 2^-1, 2^-2, 2^-3, 2^-5, 2^-12 (at finest level 3 the ring walk ends in the Gregory cell
 * from 2^-3 on), then the corners.
 */
const SAMPLES = samples();
function samples(): [number, number][] {
  const out: [number, number][] = [[0.3, 0.7]];
  for (let j = 0; j < 3; j++) for (let i = 0; i < 3; i++) out.push([i / 2, j / 2]);
  for (const [cx, cy] of [
    [0, 0],
    [1, 0],
    [1, 1],
    [0, 1],
  ]) {
    for (const k of [1, 2, 3, 5, 12]) {
      const d = 2 ** -k;
      for (const [x, y] of [
        [1, 1],
        [1, 0],
        [0, 1],
      ]) {
        out.push([cx ? 1 - x! * d : x! * d, cy ? 1 - y! * d : y! * d]);
      }
    }
    out.push([cx!, cy!]);
  }
  return out;
}

/** Neither derivative vanishes and |du × dv| is not negligible against |du|·|dv|: the normal is not rounding noise. */
function wellDefined(o: Float64Array, diag: number): boolean {
  const cx = o[4]! * o[8]! - o[5]! * o[7]!;
  const cy = o[5]! * o[6]! - o[3]! * o[8]!;
  const cz = o[3]! * o[7]! - o[4]! * o[6]!;
  const uv = Math.hypot(o[3]!, o[4]!, o[5]!) * Math.hypot(o[6]!, o[7]!, o[8]!);
  return uv > 1e-12 * diag * diag && Math.hypot(cx, cy, cz) > 1e-6 * uv;
}

const len3 = (a: ArrayLike<number>, at: number) => Math.hypot(a[at]!, a[at + 1]!, a[at + 2]!);
const dist3 = (a: ArrayLike<number>, b: ArrayLike<number>, at: number) =>
  Math.hypot(a[at]! - b[at]!, a[at + 1]! - b[at + 1]!, a[at + 2]! - b[at + 2]!);
/** Angle in degrees between a[at..] and b[at..]. */
function angle(a: ArrayLike<number>, b: ArrayLike<number>, at: number): number {
  const dot = a[at]! * b[at]! + a[at + 1]! * b[at + 1]! + a[at + 2]! * b[at + 2]!;
  return (Math.acos(Math.min(1, Math.max(-1, dot / (len3(a, at) * len3(b, at))))) * 180) / Math.PI;
}

interface Built {
  cage: Cage;
  plan: Plan;
  descent: Descent;
}
function build(make: () => Cage, finestLevel?: number, maxMeshPoints?: number): Built {
  const cage = make();
  const plan = buildPlan(cage, finestLevel === undefined ? {} : { finestLevel });
  const descent = compileDescent(plan, maxMeshPoints === undefined ? {} : { maxMeshPoints });
  return { cage, plan, descent };
}

/**
 * Mirror against reference at every sample of every ptex face: surface or none alike, position
 * (to the diagonal), du and dv (to their size, or the diagonal where they vanish), the normal
 * where it is defined (kind 2, the corner short cut, always: its normal is the exact one-sided
 * limit normal). Returns the largest errors and the sample kinds seen.
 */
function compareAll({ cage, plan, descent }: Built) {
  const ref = new LimitEvaluator(plan, cage.positions, { meshFinestLevel: descent.meshFinestLevel });
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const diag = bboxDiagonal(cage);
  const a = new Float64Array(12);
  const b = new Float64Array(12);
  const kinds = new Set<number>();
  let maxP = 0;
  let maxD = 0;
  let maxDeg = 0;
  let holes = 0;
  for (let p = 0; p < plan.ptexDepth.length; p++) {
    for (const [u, v] of SAMPLES) {
      const okA = ref.evaluate(p, u, v, a);
      const okB = mirror.evaluate(p, u, v, b);
      expect(okB, `ptex ${p} (${u}, ${v}) has surface`).toBe(okA);
      if (!okA) {
        holes++;
        expect(Array.from(b).every(Number.isNaN), 'no surface: NaNs').toBe(true);
        continue;
      }
      kinds.add(ref.lastSampleKind);
      maxP = Math.max(maxP, dist3(a, b, 0) / diag);
      for (const at of [3, 6]) maxD = Math.max(maxD, dist3(a, b, at) / Math.max(len3(a, at), diag));
      if (ref.lastSampleKind === 2 || wellDefined(a, diag)) maxDeg = Math.max(maxDeg, angle(a, b, 9));
      if (wellDefined(a, diag)) expect(Math.abs(len3(b, 9) - 1), `unit normal at ptex ${p} (${u}, ${v})`).toBeLessThan(1e-12);
    }
  }
  return { maxP, maxD, maxDeg, kinds: [...kinds].sort(), holes };
}

describe('descent mirror = reference: position, du, dv and normal', () => {
  // Measured: P ≤ 4e-16, du, dv ≤ 8.4e-12 of their size, N ≤ 1e-6° (the models and every shared
  // shape: test/eval/descent.test.ts, P and N only).
  const cases: [string, () => Built, number[]][] = [
    ['built-in cube (rings), finest level 10', () => build(BUILTIN_CAGES.cube!), [1, 2, 3]],
    ['built-in cube, finest level 3', () => build(BUILTIN_CAGES.cube!, 3), [1, 2, 3]],
    ['built-in creased-cube, finest level 3 (sharp patches, split cells)', () => build(BUILTIN_CAGES['creased-cube']!, 3), [1, 2, 3]],
    ['built-in pyramid, finest level 3 (triangles, valence-4 apex)', () => build(BUILTIN_CAGES.pyramid!, 3), [1, 2, 3]],
    ['creased-cube compiled past a budget (inner cells at the root)', () => build(BUILTIN_CAGES['creased-cube']!, 4, 1), [1, 2, 3]],
    ['catmark_cube_corner4, finest level 3', () => build(shape('catmark_cube_corner4.obj'), 3), [1, 2, 3]],
    ['catmark_val2_back2back, finest level 3 (vanishing tangents)', () => build(shape('catmark_val2_back2back.obj'), 3), [1, 2, 3]],
    ['catmark_flap, finest level 3 (one-face boundary corners)', () => build(shape('catmark_flap.obj'), 3), [1, 3]],
    ['catmark_hole_test1, finest level 3', () => build(shape('catmark_hole_test1.obj'), 3), [1, 2, 3]],
  ];
  it.each(cases)('%s', (_name, make, kinds) => {
    const built = make();
    const r = compareAll(built);
    expect(r.kinds).toEqual(kinds);
    expect(r.maxP).toBeLessThan(1e-14);
    expect(r.maxD).toBeLessThan(1e-10);
    expect(r.maxDeg).toBeLessThan(1e-5);
    if (_name.includes('hole')) expect(r.holes).toBeGreaterThan(0);
    if (_name.includes('budget')) expect(built.descent.truncatedMeshes).toBeGreaterThan(0);
  });
});

describe('the GPU’s corner derivatives (exactCornerDerivatives off)', () => {
  // The short cut's own du, dv: the exact one-sided limit tangents (a split cell's stored
  // tangent points, a ring's EV masks rotated to the sector), pointing as OpenSubdiv's
  // finest-level derivatives do with their ratio (test/eval/cornerTangents.test.ts on shared
  // shapes; measured ≤ 0.006°, |log ratio| ≤ 2e-4); positions and normals unchanged.
  it.each([
    ['built-in cube (ring EVs)', BUILTIN_CAGES.cube!],
    ['built-in creased-cube (split cells’ corners)', BUILTIN_CAGES['creased-cube']!],
    ['built-in pyramid', BUILTIN_CAGES.pyramid!],
  ])('%s', (_name, make) => {
    const { cage, plan, descent } = build(make);
    const ref = new LimitEvaluator(plan, cage.positions);
    const exact = new DescentEvaluator(plan, descent, cage.positions);
    const gpu = new DescentEvaluator(plan, descent, cage.positions);
    gpu.exactCornerDerivatives = false;
    const want = new Float64Array(12);
    const same = new Float64Array(12);
    const got = new Float64Array(12);
    let corners = 0;
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      for (const [u, v] of [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
        [0.25, 0],
      ] as const) {
        expect(ref.evaluate(p, u, v, want)).toBe(true);
        expect(exact.evaluate(p, u, v, same)).toBe(true);
        expect(gpu.evaluate(p, u, v, got)).toBe(true);
        for (const at of [0, 9]) expect(dist3(got, same, at)).toBeLessThan(1e-15);
        if (ref.lastSampleKind !== 2) {
          // Off the irregular corners the flag changes nothing.
          for (const at of [3, 6]) expect(dist3(got, same, at)).toBeLessThan(1e-15 * len3(same, at));
          continue;
        }
        corners++;
        expect(angle(want, got, 3)).toBeLessThan(0.01);
        expect(angle(want, got, 6)).toBeLessThan(0.01);
        expect(Math.abs(Math.log(len3(got, 3) / len3(got, 6) / (len3(want, 3) / len3(want, 6))))).toBeLessThan(1e-3);
        // The limit's own scale, not OpenSubdiv's level-10 derivatives' ((2λ)^10 of it, λ < ½ here).
        expect(len3(got, 3)).toBeGreaterThan(10 * len3(want, 3));
      }
    }
    expect(corners).toBeGreaterThan(0);
  });
});

describe('ring steps a sample reads (ringStepsRead)', () => {
  // A sample at (x, y)·2^-k from a ring cell's EV corner, x, y ∈ {0.75, 0.375}: the walk halves
  // toward the EV while the sample stays in its quadrant and leaves at block k (x = 0.75) or
  // k + 1 (0.375) for a patch of the next block, reading block + 1 steps — or reaches the last
  // block first (the Gregory cell: blocks − 1 steps). Exactly on the EV, the corner short cut
  // reads block 0 (0 steps), and its finest-level derivatives (exactCornerDerivatives) go down
  // to the Gregory cell; off, they do not.
  it.each([
    ['built-in cube, finest level 10', BUILTIN_CAGES.cube!, 10],
    ['built-in pyramid, finest level 5', BUILTIN_CAGES.pyramid!, 5],
  ])('%s', (_name, make, finestLevel) => {
    const { cage, plan, descent } = build(make, finestLevel);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const gpu = new DescentEvaluator(plan, descent, cage.positions);
    gpu.exactCornerDerivatives = false;
    const out = new Float64Array(12);
    let rings = 0;
    let patchSteps = 0;
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      const n = 1 << plan.ptexDepth[p]!;
      for (let r = 0; r < n * n; r++) {
        const cell = descent.regionCell[plan.ptexRegionOffset[p]! + r]!;
        if (cell < 0 || descent.cells[cell] !== CellKind.Ring) continue;
        rings++;
        const blocks = descent.rings[RING_STRIDE * descent.cells[cell + 1]! + 2]!;
        expect(blocks).toBeGreaterThan(2);
        const k0 = descent.cells[cell + 3]!;
        const cx = k0 === 1 || k0 === 2 ? 1 : 0;
        const cy = k0 >= 2 ? 1 : 0;
        const at = (s: number, t: number): [number, number] => [
          ((r % n) + (cx ? 1 - s : s)) / n,
          (Math.floor(r / n) + (cy ? 1 - t : t)) / n,
        ];
        for (let k = 0; k <= blocks; k++) {
          for (const [x, y, leaves] of [
            [0.75, 0.375, k],
            [0.375, 0.75, k],
            [0.375, 0.375, k + 1],
          ] as const) {
            const [u, v] = at(x * 2 ** -k, y * 2 ** -k);
            mirror.evaluate(p, u, v, out);
            const want = leaves < blocks - 1 ? leaves + 1 : blocks - 1;
            if (leaves < blocks - 1) patchSteps++;
            expect(mirror.ringStepsRead, `ptex ${p} region ${r} (${x}, ${y})·2^-${k}`).toBe(want);
          }
        }
        const [u, v] = at(0, 0);
        mirror.evaluate(p, u, v, out);
        expect(mirror.ringStepsRead).toBe(blocks - 1);
        gpu.evaluate(p, u, v, out);
        expect(gpu.ringStepsRead).toBe(0);
      }
    }
    expect(rings).toBeGreaterThan(0);
    expect(patchSteps).toBeGreaterThan(0);
  });
});

describe('the subdivision pass', () => {
  it('names both counts when the positions do not fit the plan', () => {
    const { cage, plan, descent } = build(BUILTIN_CAGES.cube!, 3);
    const e = thrown(() => new DescentEvaluator(plan, descent, cage.positions.subarray(0, 21)));
    expect(e.kind).toBe('option');
    expect(e.message).toBe('the plan is for 8 vertices, got positions for 7');
    const m = new DescentEvaluator(plan, descent, cage.positions);
    expect(thrown(() => m.setCage(new Float64Array(27))).message).toBe('the plan is for 8 vertices, got positions for 9');
  });

  it('setCage on new positions gives a fresh evaluator’s surface; points can be adopted', () => {
    const { cage, plan, descent } = build(BUILTIN_CAGES.pyramid!, 4);
    const moved = cage.positions.map((x, i) => x * (1 + 0.1 * (i % 3)) + 0.05 * Math.sin(i));
    const reused = new DescentEvaluator(plan, descent, cage.positions);
    reused.setCage(moved);
    const fresh = new DescentEvaluator(plan, descent, moved);
    expect(reused.points).toEqual(fresh.points);
    // No cage: the point buffer is sized for plan, derived and ring points, and stays zero.
    const empty = new DescentEvaluator(plan, descent, null);
    expect(empty.points.length).toBe(3 * (descent.ringPointBase + descent.numRingPoints));
    expect(empty.points.every((x) => x === 0)).toBe(true);
    // Adopted points: the same buffer, the same surface.
    const adopted = new DescentEvaluator(plan, descent, null, fresh.points);
    expect(adopted.points).toBe(fresh.points);
    const ref = new LimitEvaluator(plan, moved);
    const a = new Float64Array(12);
    const b = new Float64Array(12);
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      for (const [u, v] of SAMPLES) {
        ref.evaluate(p, u, v, a);
        adopted.evaluate(p, u, v, b);
        expect(dist3(a, b, 0)).toBeLessThan(1e-14);
        expect(dist3(a, b, 3)).toBeLessThan(1e-10 * Math.max(1, len3(a, 3)));
      }
    }
  });
});

describe('patch lines (patchLineReduce, patchLineSample) = evaluate', () => {
  // The uniform writer's tensor form over each line region that is one stored patch (semisharp
  // and infinitely sharp lines on the creased cube; ring block patches beside the cube's EVs).
  it.each([
    ['built-in cube', BUILTIN_CAGES.cube!],
    ['built-in creased-cube', BUILTIN_CAGES['creased-cube']!],
    ['built-in torus', BUILTIN_CAGES.torus!],
    ['catmark_cube_corner4', shape('catmark_cube_corner4.obj')],
  ])('%s', (_name, make) => {
    const { cage, plan, descent } = build(make, 4);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const want = new Float64Array(12);
    const got = new Float64Array(12);
    let lines = 0;
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      const L = descent.lineRegions[2 * p]!;
      if (L === NO_LINES) continue;
      const m = 1 << L;
      for (let ry = 0; ry < m; ry++) {
        for (let rx = 0; rx < m; rx++) {
          const lp = mirror.linePatch(p, rx, ry);
          if (!lp) continue;
          const [pid, shift] = lp;
          const pd = L - shift;
          const part = 1 << shift;
          for (const column of [false, true]) {
            for (const x of [0, 0.3, 1]) {
              const xp = (((column ? rx : ry) % part) + x) / part;
              mirror.patchLineReduce(pid, xp, column);
              lines++;
              for (const y of [0, 0.7, 1]) {
                const yp = (((column ? ry : rx) % part) + y) / part;
                mirror.patchLineSample(pid, yp, 1 << pd, got);
                const [s, t] = column ? [xp, yp] : [yp, xp];
                expect(mirror.evaluate(p, ((rx >> shift) + s) / (1 << pd), ((ry >> shift) + t) / (1 << pd), want)).toBe(true);
                for (let k = 0; k < 12; k++)
                  expect(Math.abs(got[k]! - want[k]!), `${k}`).toBeLessThan(1e-12 * Math.max(1, Math.abs(want[k]!)));
              }
            }
          }
        }
      }
    }
    expect(lines).toBeGreaterThan(0);
  });

  it('regionPatch is the region’s root patch, or −1', () => {
    const { cage, plan, descent } = build(BUILTIN_CAGES.grid!, 3);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    let patches = 0;
    let others = 0;
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      const n = 1 << plan.ptexDepth[p]!;
      for (let y = 0; y < n; y++) {
        for (let x = 0; x < n; x++) {
          const c = descent.regionCell[plan.ptexRegionOffset[p]! + y * n + x]!;
          const isPatch = c >= 0 && descent.cells[c] === CellKind.Patch;
          expect(mirror.regionPatch(p, x, y)).toBe(isPatch ? descent.cells[c + 1]! : -1);
          if (isPatch) patches++;
          else others++;
        }
      }
    }
    expect(patches).toBeGreaterThan(0);
    expect(others).toBeGreaterThan(0);
  });
});

describe('the bilinear inner cell (Form.Inner)', () => {
  // compileDescent writes every inner cell with a Gregory patch (their local meshes are at
  // level 1 or deeper: all quads, so gregoryPatchWeights never fails), so the bilinear form
  // — the cell layout's "−1 where it has none" — is reached by rewriting a compiled root inner
  // cell as one: its corners' limit points (each Gregory corner's P), tangent points for three
  // corners (none for the fourth), against the form's definition — position bilinear between
  // the corners, du and dv the blended chords times the cell's scale, normal and projection by
  // blendNormals of the corners' unitCross normals.
  it('is bilinear between its corners, with the blended corner normals', () => {
    const { cage, plan, descent } = build(BUILTIN_CAGES['creased-cube']!, 4, 1);
    const cells = descent.cells.slice();
    let rewritten = 0;
    const pts = new DescentEvaluator(plan, descent, cage.positions).points;
    const checks: { p: number; x: number; y: number; n: number; corners: number[]; tangents: number[][] }[] = [];
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      const n = 1 << plan.ptexDepth[p]!;
      for (let r = 0; r < n * n; r++) {
        const c = descent.regionCell[plan.ptexRegionOffset[p]! + r]!;
        if (c < 0 || cells[c] !== CellKind.Inner) continue;
        const first = descent.cells[c + 13]!;
        if (first < 0) continue;
        const corners = [0, 1, 2, 3].map((q) => first + 5 * q);
        // Corner q's tangents: two other Gregory points of the cell (corner 3: none).
        const tangents = [0, 1, 2, 3].map((q) => (q === 3 ? [-1, -1] : [first + 5 * q + 1, first + 5 * ((q + 1) & 3) + 2]));
        for (let q = 0; q < 4; q++) {
          cells[c + 1 + q] = corners[q]!;
          cells[c + 5 + 2 * q] = tangents[q]![0]!;
          cells[c + 6 + 2 * q] = tangents[q]![1]!;
        }
        cells[c + 13] = -1;
        rewritten++;
        checks.push({ p, x: r % n, y: Math.floor(r / n), n, corners, tangents });
      }
    }
    expect(rewritten).toBeGreaterThan(0);
    expect(cellSize(CellKind.Inner)).toBe(14);
    const mirror = new DescentEvaluator(plan, { ...descent, cells }, cage.positions);
    const got = new Float64Array(12);
    const want = new Float64Array(12);
    const N = new Float64Array(12);
    const T = new Float64Array(6);
    const P = (id: number, c: number) => pts[3 * id + c]!;
    for (const { p, x, y, n, corners, tangents } of checks) {
      for (let q = 0; q < 4; q++) {
        N.fill(0, 3 * q, 3 * q + 3);
        if (tangents[q]![0]! < 0) continue;
        for (let c = 0; c < 3; c++) {
          T[c] = P(tangents[q]![0]!, c);
          T[3 + c] = P(tangents[q]![1]!, c);
        }
        unitCross(T, N, 3 * q);
      }
      for (const [s, t] of [
        [0, 0],
        [0.3, 0.7],
        [0.999, 0.5],
        [0.5, 0.999],
        [0.875, 0.875],
        [0.9, 0.05],
      ] as const) {
        // (s < 1, t < 1: at 1 the sample is the next region's.)
        expect(mirror.evaluate(p, (x + s) / n, (y + t) / n, got)).toBe(true);
        const [l0, l1, l2, l3] = corners as [number, number, number, number];
        for (let c = 0; c < 3; c++) {
          want[c] = (1 - s) * (1 - t) * P(l0, c) + s * (1 - t) * P(l1, c) + s * t * P(l2, c) + (1 - s) * t * P(l3, c);
          want[3 + c] = n * ((1 - t) * (P(l1, c) - P(l0, c)) + t * (P(l2, c) - P(l3, c)));
          want[6 + c] = n * ((1 - s) * (P(l3, c) - P(l0, c)) + s * (P(l2, c) - P(l1, c)));
        }
        blendNormals(N, [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t], want);
        for (let k = 0; k < 12; k++) expect(got[k]!, `ptex ${p} (${s}, ${t}) [${k}]`).toBeCloseTo(want[k]!, 12);
      }
    }
  });
});

describe('unitCross, normalFromDerivatives, blendNormals', () => {
  it('unitCross: the unit cross product, zero when nearly parallel or one tangent is short', () => {
    const N = new Float64Array(7).fill(9);
    unitCross([2, 0, 0, 0, 3, 0], N, 2);
    expect(Array.from(N)).toEqual([9, 9, 0, 0, 1, 9, 9]);
    unitCross([0, 0, 1, 1, 0, 0], N, 2);
    expect(Array.from(N)).toEqual([9, 9, 0, 1, 0, 9, 9]);
    unitCross([0, 1, 0, 0, 0, 1], N, 2);
    expect(Array.from(N)).toEqual([9, 9, 1, 0, 0, 9, 9]);
    const a = [1, 2, 3];
    const b = [-2, 0.5, 1];
    unitCross([...a, ...b], N, 0);
    const c = [2 * 1 - 3 * 0.5, 3 * -2 - 1 * 1, 1 * 0.5 - 2 * -2];
    const lc = Math.hypot(...c);
    for (let i = 0; i < 3; i++) expect(N[i]!).toBeCloseTo(c[i]! / lc, 15);
    // Parallel to within the sine TANGENT_SIN: none; just past it, the normal.
    const sine = (x: number) => [1, 0, 0, Math.sqrt(1 - x * x), x, 0];
    unitCross(sine(0.5 * TANGENT_SIN), N, 0);
    expect(Array.from(N.subarray(0, 3))).toEqual([0, 0, 0]);
    unitCross(sine(2 * TANGENT_SIN), N, 0);
    expect(Array.from(N.subarray(0, 3))).toEqual([0, 0, 1]);
    // One tangent shorter than TANGENT_RATIO times the other, either one: none.
    for (const [x, y, want] of [
      [0.5 * TANGENT_RATIO, 1, 0],
      [1, 0.5 * TANGENT_RATIO, 0],
      [2 * TANGENT_RATIO, 1, 1],
      [1, 2 * TANGENT_RATIO, 1],
    ] as const) {
      unitCross([x, 0, 0, 0, y, 0], N, 0);
      expect(Array.from(N.subarray(0, 3)), `${x}, ${y}`).toEqual([0, 0, want]);
    }
    unitCross([0, 0, 0, 0, 0, 0], N, 0);
    expect(Array.from(N.subarray(0, 3))).toEqual([0, 0, 0]);
  });

  it('the constants are evaluate.wgsl’s', () => {
    const wgsl = readFileSync(join(import.meta.dirname, '..', '..', 'src', 'gpu', 'shaders', 'evaluate.wgsl'), 'utf8');
    const constant = (name: string) => Number(new RegExp(`const ${name} = ([0-9.e-]+);`).exec(wgsl)![1]);
    expect(constant('TANGENT_SIN')).toBe(TANGENT_SIN);
    expect(constant('TANGENT_RATIO')).toBe(TANGENT_RATIO);
    expect(constant('VANISHING_STEP')).toBe(VANISHING_STEP);
  });

  it('normalFromDerivatives: du × dv normalised into out[9..11], zero where it vanishes', () => {
    const out = new Float64Array(12);
    out.set([5, 6, 7, 1, 2, 3, -2, 0.5, 1, 8, 8, 8]);
    normalFromDerivatives(out);
    const c = [2 * 1 - 3 * 0.5, 3 * -2 - 1 * 1, 1 * 0.5 - 2 * -2];
    const lc = Math.hypot(...c);
    expect(Array.from(out.subarray(0, 9))).toEqual([5, 6, 7, 1, 2, 3, -2, 0.5, 1]);
    for (let i = 0; i < 3; i++) expect(out[9 + i]!).toBeCloseTo(c[i]! / lc, 15);
    out.set([0, 0, 0, 1, 2, 3, 2, 4, 6, 8, 8, 8]);
    normalFromDerivatives(out);
    expect(Array.from(out.subarray(9))).toEqual([0, 0, 0]);
  });

  it('blendNormals: the weighted blend, then the unweighted mean, then du × dv; du, dv projected', () => {
    const s = Math.SQRT1_2;
    // Corner normals +z, +x, none, +y; du, dv with components along every axis.
    const N = new Float64Array([0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 1, 0]);
    const out = new Float64Array(12);
    const derivatives = [1, 2, 3, -1, 0.5, 2];
    const project = (n: number[]) => {
      const r: number[] = [];
      for (const d of [0, 3]) {
        const p = derivatives[d]! * n[0]! + derivatives[d + 1]! * n[1]! + derivatives[d + 2]! * n[2]!;
        for (let c = 0; c < 3; c++) r.push(derivatives[d + c]! - p * n[c]!);
      }
      return r;
    };
    const expectOut = (n: number[]) => {
      const want = [...project(n), ...n];
      for (let i = 0; i < 9; i++) expect(out[3 + i]!, `[${3 + i}]`).toBeCloseTo(want[i]!, 14);
    };
    // The blend of corners 0 and 1 (1/2 each; corner 3's normal weighs 0).
    out.set(derivatives, 3);
    blendNormals(N, [0.5, 0.5, 0, 0], out);
    expectOut([s, 0, s]);
    // Weights on corner 0 and 3, unequal.
    out.set(derivatives, 3);
    blendNormals(N, [0.75, 0, 0, 0.25], out);
    const l = Math.hypot(0.75, 0.25);
    expectOut([0, 0.25 / l, 0.75 / l]);
    // On the corner without a normal: the mean of the others (+x, +y, +z).
    out.set(derivatives, 3);
    blendNormals(N, [0, 0, 1, 0], out);
    const t = 1 / Math.sqrt(3);
    expectOut([t, t, t]);
    // No normal anywhere: du × dv, du and dv as they are.
    out.set(derivatives, 3);
    blendNormals(new Float64Array(12), [0, 0, 1, 0], out);
    const c = [2 * 2 - 3 * 0.5, 3 * -1 - 1 * 2, 1 * 0.5 - 2 * -1];
    const lc = Math.hypot(...c);
    for (let i = 0; i < 6; i++) expect(out[3 + i]).toBe(derivatives[i]);
    for (let i = 0; i < 3; i++) expect(out[9 + i]!).toBeCloseTo(c[i]! / lc, 14);
  });
});

describe('the ring pass’s limit points and normals (the points the GPU reads)', () => {
  // Per ring (records.ts): the EV's limit point at the first and the last block and its unit
  // normal; per sector the limit points of e_i, f_i at both blocks and their unit normals at the
  // last — which the CPU walk itself mostly does not read (the corner short cut takes exact
  // tangents, the Gregory cell its 20 points), so they are held here to the reference at the
  // ring cell's corners: block b's cell is the region's 2^-b toward the EV.
  // (Normals to 1e-7: the rings store cos θ, sin θ as float32, as the GPU reads them.)
  it.each([
    ['built-in cube', BUILTIN_CAGES.cube!, 10],
    ['built-in pyramid', BUILTIN_CAGES.pyramid!, 4],
    ['catmark_cube_corner4 (a ring beside corners)', shape('catmark_cube_corner4.obj'), 4],
  ])('%s', (_name, make, finestLevel) => {
    const { cage, plan, descent: d } = build(make, finestLevel);
    const mirror = new DescentEvaluator(plan, d, cage.positions);
    const ref = new LimitEvaluator(plan, cage.positions);
    const diag = bboxDiagonal(cage);
    const P = mirror.points;
    const o = new Float64Array(12);
    let checked = 0;
    const near = (id: number, at: number, what: string) => {
      expect(
        Math.hypot(P[3 * id]! - o[at]!, P[3 * id + 1]! - o[at + 1]!, P[3 * id + 2]! - o[at + 2]!) / (at ? 1 : diag),
        what,
      ).toBeLessThan(at ? 1e-7 : 1e-14);
      checked++;
    };
    for (let p = 0; p < plan.ptexDepth.length; p++) {
      const n = 1 << plan.ptexDepth[p]!;
      for (let r = 0; r < n * n; r++) {
        const cell = d.regionCell[plan.ptexRegionOffset[p]! + r]!;
        if (cell < 0 || d.cells[cell] !== CellKind.Ring) continue;
        const ring = d.cells[cell + 1]!;
        const i = d.cells[cell + 2]!;
        const k0 = d.cells[cell + 3]!;
        const R = RING_STRIDE * ring;
        const valence = d.rings[R]!;
        const blocks = d.rings[R + 2]!;
        const extra = d.ringPointBase + d.rings[R + 4]! + blocks * (12 * valence + 1);
        // Cell corner k at block b, in ptex (u, v).
        const corner = (k: number, b: number): [number, number] => {
          const h = 2 ** -b;
          const ex = k0 === 1 || k0 === 2 ? 1 : 0;
          const ey = k0 >= 2 ? 1 : 0;
          const kx = k === 1 || k === 2 ? 1 : 0;
          const ky = k >= 2 ? 1 : 0;
          return [((r % n) + ex + (kx - ex) * h) / n, (Math.floor(r / n) + ey + (ky - ey) * h) / n];
        };
        const [eu, ev] = corner(k0, 0);
        expect(ref.evaluate(p, eu, ev, o)).toBe(true);
        near(extra, 0, 'EV, first block');
        near(extra + 1, 0, 'EV, last block');
        near(extra + 2, 9, 'EV normal');
        for (const [last, b] of [
          [0, 0],
          [1, blocks - 1],
        ] as const) {
          for (const slot of [0, 1]) {
            const [u, v] = corner((k0 + 1 + slot) & 3, b);
            expect(ref.evaluate(p, u, v, o)).toBe(true);
            near(extra + 3 + 4 * i + 2 * last + slot, 0, `sector ${i} slot ${slot}, block ${b}`);
            if (last) near(extra + 3 + 4 * valence + 2 * i + slot, 9, `sector ${i} slot ${slot} normal`);
          }
        }
      }
    }
    expect(checked).toBeGreaterThan(0);
  });
});
