/**
 * The descent (plan/descent.ts) walked by the CPU mirror of the GPU passes
 * (eval/descentEval.ts) against the reference evaluator (eval/limit.ts, itself held to
 * OpenSubdiv): the same surface, position and normal, on every shared shape and model.
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { CellKind, type Descent, compileDescent, gridRingSteps } from '../../src/plan/descent.js';
import { NO_LINES } from '../../src/plan/lineRegions.js';
import { type Plan, buildPlan, patchLineSharpness } from '../../src/plan/plan.js';
import { bboxDiagonal } from '../helpers.js';

const sharedMeshes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const files: string[] = [];
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (existsSync(dir)) for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}

/**
 * A shared file's cage, plan and descent under the default options, compiled once per file:
 * three describes below walk the same descent (compiling the models' descents is most of this
 * file's time). Neither the evaluators nor the tests write to them.
 */
const compiled = new Map<string, { cage: Cage; plan: Plan; descent: Descent }>();
function compiledShape(file: string) {
  let c = compiled.get(file);
  if (!c) {
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    c = { cage, plan, descent: compileDescent(plan) };
    compiled.set(file, c);
  }
  return c;
}

/** Max position difference / diagonal and max normal angle (degrees) over an N×N grid per sampled ptex face. */
function compare(
  cage: Cage,
  N: number,
  maxPtex = Infinity,
  opts: { maxMeshPoints?: number; toldLevels?: boolean } = {},
  built?: { plan: Plan; descent: Descent },
) {
  const plan = built?.plan ?? buildPlan(cage);
  const descent = built?.descent ?? compileDescent(plan, opts.maxMeshPoints !== undefined ? { maxMeshPoints: opts.maxMeshPoints } : {});
  // The reference is told the levels the compile gave meshes past their budget (none on the shared shapes).
  const ref = new LimitEvaluator(plan, cage.positions, opts.toldLevels === false ? {} : { meshFinestLevel: descent.meshFinestLevel });
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const a = new Float64Array(12);
  const b = new Float64Array(12);
  const diag = bboxDiagonal(cage);
  let maxP = 0;
  let maxDeg = 0;
  let samples = 0;
  const nP = plan.ptexDepth.length;
  const step = Math.max(1, Math.floor(nP / maxPtex));
  for (let p = 0; p < nP; p += step) {
    for (let j = 0; j < N; j++) {
      for (let i = 0; i < N; i++) {
        const u = i / (N - 1);
        const v = j / (N - 1);
        const okA = ref.evaluate(p, u, v, a);
        const okB = mirror.evaluate(p, u, v, b);
        expect(okB, `ptex ${p} (${u}, ${v}) has surface`).toBe(okA);
        if (!okA) continue;
        samples++;
        maxP = Math.max(maxP, Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!) / diag);
        const la = Math.hypot(a[9]!, a[10]!, a[11]!);
        const lb = Math.hypot(b[9]!, b[10]!, b[11]!);
        if (la > 0 && lb > 0 && wellDefined(a, diag)) {
          const c = Math.min(1, (a[9]! * b[9]! + a[10]! * b[10]! + a[11]! * b[11]!) / (la * lb));
          maxDeg = Math.max(maxDeg, (Math.acos(c) * 180) / Math.PI);
        }
        // Where du × dv (nearly) vanishes — valence-2 and degenerate non-manifold corners — the
        // normal is rounding noise on both sides (even its sign): only positions are compared.
      }
    }
  }
  return { maxP, maxDeg, samples, truncatedMeshes: descent.truncatedMeshes };
}

/**
 * Compiling its descent takes about a minute (a valence-360 non-manifold pole: each of its
 * hundreds of local meshes holds the whole fan): run with CCSUBDIV_FULL=1.
 */
const SLOW = new Set(['opensubdiv/catmark_nonman_quadpole360.obj']);
const full = process.env.CCSUBDIV_FULL === '1';

/** Neither derivative vanishes and |du × dv| is not negligible against |du|·|dv|: the normal is not rounding noise. */
function wellDefined(o: Float64Array, diag: number): boolean {
  const cx = o[4]! * o[8]! - o[5]! * o[7]!;
  const cy = o[5]! * o[6]! - o[3]! * o[8]!;
  const cz = o[3]! * o[7]! - o[4]! * o[6]!;
  const uv = Math.hypot(o[3]!, o[4]!, o[5]!) * Math.hypot(o[6]!, o[7]!, o[8]!);
  return uv > 1e-12 * diag * diag && Math.hypot(cx, cy, cz) > 1e-6 * uv;
}

test('the shared shapes are there', () => {
  expect(files.length).toBeGreaterThan(0);
});

describe('descent mirror = reference evaluator', () => {
  test.each(Object.keys(BUILTIN_CAGES))('built-in %s', (name) => {
    const r = compare(BUILTIN_CAGES[name as keyof typeof BUILTIN_CAGES](), 9);
    expect(r.maxP).toBeLessThan(1e-12);
    expect(r.maxDeg).toBeLessThan(1e-4);
  });
  const named = files.map((f) => [f.split('/').slice(-2).join('/'), f] as const);
  const mirrorsReference = (name: string, file: string) => {
    const { cage, plan, descent } = compiledShape(file);
    const r = compare(cage, name.startsWith('models/') ? 3 : 7, name.startsWith('models/') ? 400 : Infinity, {}, { plan, descent });
    expect(r.samples).toBeGreaterThan(0);
    expect(r.maxP, name).toBeLessThan(1e-12);
    expect(r.maxDeg, name).toBeLessThan(1e-4);
  };
  test.each(named.filter(([name]) => !SLOW.has(name)))('%s', { timeout: 600_000 }, mirrorsReference);
  // Reported as skipped, not as passed, unless CCSUBDIV_FULL=1 runs them.
  test.skipIf(!full).each(named.filter(([name]) => SLOW.has(name)))(
    '%s (slow to compile: CCSUBDIV_FULL=1)',
    { timeout: 600_000 },
    mirrorsReference,
  );

  // A mesh past its budget of derived points is compiled whole to a shallower finest level;
  // the reference told that level evaluates the same surface, and not told, another one
  // (the budget once cut meshes short mid-compile, and the two disagreed at finest level 10).
  const fan = join(sharedMeshes, 'opensubdiv', 'catmark_fan.obj');
  test.skipIf(!existsSync(fan))(
    'catmark_fan with a small budget: meshes compiled shallower, the same surface',
    { timeout: 600_000 },
    () => {
      const { cage } = parseObj(readFileSync(fan, 'utf8'), { file: fan });
      const told = compare(cage, 7, Infinity, { maxMeshPoints: 8000 });
      expect(told.truncatedMeshes).toBeGreaterThan(0);
      expect(told.maxP).toBeLessThan(1e-12);
      expect(told.maxDeg).toBeLessThan(1e-4);
      // Not told, the reference evaluates finer cells where the compile stopped (level 7): the two
      // differ inside the truncated meshes' innermost cells (Gregory patches of different levels),
      // which only samples near the corners reach (a grid's are on exact patches of both).
      const plan = buildPlan(cage);
      const descent = compileDescent(plan, { maxMeshPoints: 8000 });
      const ref = new LimitEvaluator(plan, cage.positions);
      const mirror = new DescentEvaluator(plan, descent, cage.positions);
      const a = new Float64Array(12);
      const b = new Float64Array(12);
      let notTold = 0;
      for (let p = 0; p < plan.ptexDepth.length; p++) {
        for (let corner = 0; corner < 4; corner++) {
          for (let k = 6; k <= 10; k++) {
            const u = corner === 1 || corner === 2 ? 1 - 2 ** -k : 2 ** -k;
            const v = corner >= 2 ? 1 - 2 ** -k : 2 ** -k;
            if (!ref.evaluate(p, u, v, a) || !mirror.evaluate(p, u, v, b)) continue;
            notTold = Math.max(notTold, Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!) / bboxDiagonal(cage));
          }
        }
      }
      expect(notTold).toBeGreaterThan(1e-9);
    },
  );
});

/**
 * Ring cells (smooth irregular rings iterated in closed form) near their EV: samples at
 * 2^-k of the cell toward the EV corner reach every block down to the innermost (Gregory)
 * cell and the corner short cut, which the grids above never sample.
 */
describe('descent mirror = reference evaluator, toward the extraordinary vertices', () => {
  const cages: [string, () => Cage][] = [
    ['built-in cube', BUILTIN_CAGES.cube!],
    ['built-in creased-cube', BUILTIN_CAGES['creased-cube']!],
    ['built-in pyramid', BUILTIN_CAGES.pyramid!],
  ];
  for (const name of ['catmark_bishop.obj', 'catmark_pole360.obj', 'catmark_gregory_test8.obj']) {
    const file = join(sharedMeshes, 'opensubdiv', name);
    if (existsSync(file)) cages.push([name, () => parseObj(readFileSync(file, 'utf8'), { file }).cage]);
  }
  test.each(cages.flatMap(([name, make]) => [10, 3].map((finestLevel) => [name, finestLevel, make] as const)))(
    '%s, finest level %i',
    { timeout: 600_000 },
    (_name, finestLevel, make) => {
      const cage = make();
      const plan = buildPlan(cage, { finestLevel });
      const descent = compileDescent(plan);
      const ref = new LimitEvaluator(plan, cage.positions);
      const mirror = new DescentEvaluator(plan, descent, cage.positions);
      const diag = bboxDiagonal(cage);
      const a = new Float64Array(12);
      const b = new Float64Array(12);
      const kinds = new Set<number>();
      let maxP = 0;
      let maxDeg = 0;
      let ringRegions = 0;
      for (let p = 0; p < plan.ptexDepth.length; p++) {
        const d = plan.ptexDepth[p]!;
        const n = 1 << d;
        for (let r = 0; r < n * n; r++) {
          const cell = descent.regionCell[plan.ptexRegionOffset[p]! + r]!;
          if (cell < 0 || descent.cells[cell] !== CellKind.Ring || ringRegions >= 48) continue;
          ringRegions++;
          const k0 = descent.cells[cell + 3]!;
          const cx = k0 === 1 || k0 === 2 ? 1 : 0;
          const cy = k0 >= 2 ? 1 : 0;
          for (let k = 0; k <= 11; k++) {
            for (const [x, y] of [
              [0, 0],
              [1, 0],
              [0, 1],
              [1, 1],
              [3, 1],
              [1, 3],
              [0.5, 0.25],
            ]) {
              const h = 2 ** -k;
              // Toward the EV corner (cx, cy) of region r of the ptex face.
              const s = cx ? 1 - x! * h : x! * h;
              const t = cy ? 1 - y! * h : y! * h;
              if (s < 0 || s > 1 || t < 0 || t > 1) continue;
              const u = ((r % n) + s) / n;
              const v = (Math.floor(r / n) + t) / n;
              ref.evaluate(p, u, v, a);
              mirror.evaluate(p, u, v, b);
              kinds.add(ref.lastSampleKind);
              maxP = Math.max(maxP, Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!) / diag);
              if (wellDefined(a, diag)) {
                const c = Math.min(1, a[9]! * b[9]! + a[10]! * b[10]! + a[11]! * b[11]!);
                maxDeg = Math.max(maxDeg, (Math.acos(c) * 180) / Math.PI);
              }
            }
          }
        }
      }
      expect(ringRegions).toBeGreaterThan(0);
      // Patches, the corner short cut and innermost cells were all sampled.
      expect([...kinds].sort()).toEqual([1, 2, 3]);
      expect(maxP).toBeLessThan(1e-12);
      expect(maxDeg).toBeLessThan(1e-4);
    },
  );
});

/**
 * Innermost cells and corner short cuts at every kind of irregular and feature vertex (local
 * regions: creases, corners, darts, valence 2, non-manifold; rings): samples toward every ptex
 * face corner at (d, d), (d, 0) and (0, d) for d = 2^-1 … 2^-12 and on the corner, where the
 * surface is the cells' Gregory patches (innermost cells) or the corner's exact limit point and
 * normal (short cuts): the mirror gives the reference's surface, position and normal.
 */
describe('descent mirror = reference evaluator, toward every feature corner', () => {
  const cages: [string, () => Cage][] = [['built-in creased-cube', BUILTIN_CAGES['creased-cube']!]];
  for (const name of [
    'catmark_cube_corner4.obj',
    'catmark_inf_crease0.obj',
    'catmark_single_crease.obj',
    'catmark_val2_back2back.obj',
    'catmark_chaikin1.obj',
    'catmark_dart_edgeonly.obj',
    'catmark_nonman_verts.obj',
    'catmark_edgeonly.obj',
    'catmark_pole8.obj',
  ]) {
    const file = join(sharedMeshes, 'opensubdiv', name);
    if (existsSync(file)) cages.push([name, () => parseObj(readFileSync(file, 'utf8'), { file }).cage]);
  }
  test.each(cages.flatMap(([name, make]) => [10, 3].map((finestLevel) => [name, finestLevel, make] as const)))(
    '%s, finest level %i',
    { timeout: 300_000 },
    (_name, finestLevel, make) => {
      const cage = make();
      const plan = buildPlan(cage, { finestLevel });
      const ref = new LimitEvaluator(plan, cage.positions);
      const mirror = new DescentEvaluator(plan, compileDescent(plan), cage.positions);
      const diag = bboxDiagonal(cage);
      const a = new Float64Array(12);
      const b = new Float64Array(12);
      const kinds = new Set<number>();
      let maxP = 0;
      let maxDeg = 0;
      for (let p = 0; p < plan.ptexDepth.length; p++) {
        for (const [cx, cy] of [
          [0, 0],
          [1, 0],
          [1, 1],
          [0, 1],
        ]) {
          for (let k = 0; k <= 12; k++) {
            const d = k === 0 ? 0 : 2 ** -k;
            for (const [x, y] of [
              [1, 1],
              [1, 0],
              [0, 1],
            ]) {
              const u = cx ? 1 - x! * d : x! * d;
              const v = cy ? 1 - y! * d : y! * d;
              const okA = ref.evaluate(p, u, v, a);
              expect(mirror.evaluate(p, u, v, b)).toBe(okA);
              if (!okA) continue;
              kinds.add(ref.lastSampleKind);
              maxP = Math.max(maxP, Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!) / diag);
              const la = Math.hypot(a[9]!, a[10]!, a[11]!);
              // The normal of the corner short cut (kind 2) comes from the exact one-sided tangents;
              // elsewhere it is du × dv (patches, Gregory patches), noise where that vanishes.
              if (la > 0 && (ref.lastSampleKind === 2 || wellDefined(a, diag))) {
                const c = Math.min(1, a[9]! * b[9]! + a[10]! * b[10]! + a[11]! * b[11]!);
                maxDeg = Math.max(maxDeg, (Math.acos(c) * 180) / Math.PI);
              }
            }
          }
        }
      }
      expect([...kinds].sort()).toContain(3);
      expect(maxP).toBeLessThan(1e-12);
      expect(maxDeg).toBeLessThan(1e-4);
    },
  );
});

/**
 * The tensor form the uniform tessellation evaluates patch regions in (patchLineReduce /
 * patchLineSample, mirrored line for line by evaluate.wgsl): rows and columns of every region of
 * a ptex face (depth 0–2, as the GPU visits them) that is one stored patch, semisharp and
 * infinitely sharp lines included, give the surface evaluate() gives at the same (u, v), to
 * float64 rounding, derivatives scaled from the region to the ptex face.
 */
describe("patch lines = the descent walk (line regions: stored patches, quarters of them, rings' block patches)", () => {
  const named = files.filter((f) => !f.includes('quadpole360')).map((f) => [f.split('/').slice(-2).join('/'), f] as const);
  test.each(named)('%s', (name, file) => {
    const { cage, plan, descent } = compiledShape(file);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const diag = bboxDiagonal(cage);
    const want = new Float64Array(12);
    const got = new Float64Array(12);
    let lines = 0;
    let deep = 0;
    let sharp = 0;
    let ringLines = 0;
    let maxP = 0;
    let maxN = 0;
    const d = mirror.descent;
    const nPtex = plan.ptexDepth.length;
    for (let p = 0; p < nPtex; p += Math.max(1, Math.floor(nPtex / 300))) {
      const L = d.lineRegions[2 * p]!;
      if (L === NO_LINES) continue;
      const m = 1 << L;
      for (let ry = 0; ry < m; ry++) {
        for (let rx = 0; rx < m; rx++) {
          const lp = mirror.linePatch(p, rx, ry);
          // Every line region that is not a patch is one the walk does not end in one patch (a ring cell's EV quarter, a local region).
          if (!lp) continue;
          const [pid, shift] = lp;
          // The patch's domain: 2^pd per side, at (rx, ry) >> shift; the line region a 2^−shift part of it.
          const pd = L - shift;
          const part = 1 << shift;
          if (pd > 0 || shift > 0) deep++;
          if (pid >= d.ringPatchFirst) ringLines++;
          if (patchLineSharpness(d, pid).some((x) => x > 0)) sharp++;
          for (const column of [false, true]) {
            for (const x of [0, 0.3, 1]) {
              // A row v = const (column false) or a column u = const, in the patch's coordinates.
              const xp = (((column ? rx : ry) % part) + x) / part;
              mirror.patchLineReduce(pid, xp, column);
              lines++;
              for (const y of [0, 0.25, 0.7, 1]) {
                const yp = (((column ? ry : rx) % part) + y) / part;
                mirror.patchLineSample(pid, yp, 1 << pd, got);
                const [s, t] = column ? [xp, yp] : [yp, xp];
                expect(mirror.evaluate(p, ((rx >> shift) + s) / (1 << pd), ((ry >> shift) + t) / (1 << pd), want)).toBe(true);
                for (let k = 0; k < 9; k++) maxP = Math.max(maxP, Math.abs(got[k]! - want[k]!) / diag);
                // Normals where du × dv is not degenerate (a vanishing derivative at val-2 and
                // non-manifold corners leaves only rounding noise to normalise).
                const cross = Math.hypot(
                  want[4]! * want[8]! - want[5]! * want[7]!,
                  want[5]! * want[6]! - want[3]! * want[8]!,
                  want[3]! * want[7]! - want[4]! * want[6]!,
                );
                const dotN = got[9]! * want[9]! + got[10]! * want[10]! + got[11]! * want[11]!;
                if (cross > 1e-9 * diag * diag) maxN = Math.max(maxN, 1 - dotN);
              }
            }
          }
        }
      }
    }
    // Faces that are one patch exist wherever the cage has regular quads; some with sharp lines,
    // and patch regions of split faces next to every extraordinary vertex of the models.
    if (name.startsWith('models/') && name !== 'models/suzanne_tri.obj') expect(lines, name).toBeGreaterThan(0);
    if (name.startsWith('models/')) expect(deep, `${name}: patch regions of depth 1–2`).toBeGreaterThan(0);
    if (/catmark_(edgecorner|single_crease|pawn|helmet)\.obj$/.test(name))
      expect(sharp, `${name}: one-patch regions with sharp lines`).toBeGreaterThan(0);
    // The three quarters of ring cells away from their EV (lineRegions.ts), on the models of quads.
    if (/models\/(bigguy|suzanne|monsterfrog)\.obj$/.test(name)) expect(ringLines, `${name}: rings' block patches`).toBeGreaterThan(0);
    expect(maxP, name).toBeLessThan(1e-11); // derivatives included: relative to the diagonal
    expect(maxN, name).toBeLessThan(1e-10);
  });
});

describe('ring steps a uniform grid reads', () => {
  // Every sample of every ptex face at float32's (i/S) — the GPU's arithmetic: the walk's
  // halvings are exact — against gridRingSteps, which the subdivision pass of such a frame runs.
  const named = files
    .filter((f) => f.includes('/opensubdiv/') && !f.includes('quadpole360'))
    .map((f) => [f.split('/').slice(-2).join('/'), f] as const);
  test.each(named)('%s: gridRingSteps(K) is the most any sample reads (or one more)', (name, file) => {
    const { cage, plan, descent } = compiledShape(file);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    mirror.exactCornerDerivatives = false; // as the GPU's writers evaluate (no finest-level pass at corners)
    const steps = gridRingSteps(plan, descent);
    const out = new Float64Array(12);
    const nonQuads = plan.ptexRootLevel.some((r) => r > 0);
    const Ks = [1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17].filter((k) => !nonQuads || k % 2 === 0);
    let exact = 0;
    for (const K of Ks) {
      let most = 0;
      for (let p = 0; p < plan.ptexDepth.length; p++) {
        const S = K >> plan.ptexRootLevel[p]!;
        for (let j = 0; j <= S; j++) {
          for (let i = 0; i <= S; i++) {
            mirror.evaluate(p, Math.fround(i / S), Math.fround(j / S), out);
            most = Math.max(most, mirror.ringStepsRead);
          }
        }
      }
      // Never fewer (a sample would read a block the pass left unstepped); one more where the
      // nearest sample takes a split cell's corner short cut before it reaches the ring cell.
      expect(steps(K), `${name} K = ${K}`).toBeGreaterThanOrEqual(most);
      expect(steps(K), `${name} K = ${K}`).toBeLessThanOrEqual(most + 1);
      if (steps(K) === most) exact++;
    }
    expect(exact, name).toBeGreaterThan(Ks.length / 2);
  });
});
