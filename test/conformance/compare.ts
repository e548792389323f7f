/**
 * The comparisons of the conformance tests, shared by the tests over the shared shapes and
 * the generated extreme cases: our reference refiner and limit evaluator against
 * OpenSubdiv's, through the harness (osd_harness.cpp).
 */
import { LimitEvaluator } from '../../src/eval/limit.js';
import { type BoundaryInterpolation, type Cage, FACE_VARYING_MODES } from '../../src/mesh/cage.js';
import { buildUVPlan } from '../../src/eval/uv.js';
import { cornerUVs, refineUV } from '../../src/refine/faceVarying.js';
import { buildPlan } from '../../src/plan/plan.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { bboxDiagonal } from '../helpers.js';
import { runOsdFVar, runOsdLimit, runOsdRefine } from './osdResult.js';

export interface RefineRow {
  shape: string;
  boundary: BoundaryInterpolation;
  level: number;
  vertices: number;
  faces: number;
  maxError: number;
  relError: number;
  ok: boolean;
  problem?: string;
}

export interface LimitRow {
  shape: string;
  samples: number;
  maxError: number;
  /** Max position error / diagonal of the samples toward the corners (2^-1 … 2^-12), innermost cells against end caps. */
  maxCornerError: number;
  maxRegularError: number;
  maxNormalDeg: number;
  /** 99.9th percentile of the normal errors (degrees). */
  p999NormalDeg: number;
  normalsChecked: number;
  /** Samples where OpenSubdiv's du × dv vanishes (its normal is zero): not compared. */
  zeroNormals: number;
  /** Samples in OpenSubdiv's end caps whose vertex has no normal (its du × dv vanishes there: interior valence 2 …), and their max normal error: counted apart, bounded as all others. */
  degenerateCapSamples: number;
  maxDegenerateCapDeg: number;
  /** Max |Δdu|, |Δdv| / |(du, dv)| where both evaluate a regular patch. */
  maxDerivativeError: number;
  /**
   * The same at every other sample (ours an innermost cell, OpenSubdiv's an end cap or a patch
   * beside one), those exactly on an irregular corner included (our kind 2, the corner short
   * cut: du, dv there from the descent to the finest level, as OpenSubdiv's end cap).
   */
  maxInnerDerivativeError: number;
  /**
   * Samples strictly inside an innermost cell (toward a corner, closer than the plan's finest
   * level: d < 2^-(finest − ptex root level)), where neither side is the limit surface: both
   * evaluate OpenSubdiv's Gregory end cap of the cell (eval/gregory.ts). Their normals are in the shape's p99.9 and max like every other sample, and
   * counted here apart too (p99.9, max); where they differ by more than 2°, both are compared
   * with the exact limit (our evaluator at finest level 16, the sample on a regular patch there).
   */
  innerNormalsChecked: number;
  innerP999NormalDeg: number;
  innerMaxNormalDeg: number;
  innerTriaged: number;
  innerOursVsExactDeg: number;
  innerOsdVsExactDeg: number;
  /** Per "our sample kind / OpenSubdiv's patch kind" (LimitEvaluator.lastSampleKind / 1 regular, 2 Gregory end cap, 3 other): samples and max normal error. */
  normalsByKind: Record<string, { n: number; maxDeg: number }>;
  ms: number;
  ok: boolean;
  problem?: string;
}

function firstDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  if (a.length !== b.length) return Math.min(a.length, b.length);
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return i;
  return -1;
}

const harnessBoundary = (b: BoundaryInterpolation) => (b === 'edge-only' ? 'edge' : b);

/**
 * Bound on refined positions, |Δ coordinate| / bbox diagonal: both sides apply the same masks
 * in float64, so only rounding differs (measured at most 1.3e-15, catmark_flap: docs/conformance.md).
 */
export const REFINE_POSITION_BOUND = 1e-14;

/**
 * Uniform refinement of `file` (whose parsed cage is `cage`) to levels 1..maxLevel under
 * `boundary`, ours vs OpenSubdiv's: counts, faces and edges index for index, hole flags,
 * sharpness, and positions within REFINE_POSITION_BOUND × diagonal.
 */
export function compareRefine(
  name: string,
  file: string,
  cage: Cage,
  maxLevel: number,
  boundary: BoundaryInterpolation,
  diag = bboxDiagonal(cage),
): { problems: string[]; rows: RefineRow[] } {
  const osd = runOsdRefine(file, maxLevel, ['--boundary', harnessBoundary(boundary)]);
  const ours = refineUniform(cage, maxLevel, { boundary });
  const problems: string[] = [];
  const rows: RefineRow[] = [];
  for (let l = 1; l <= maxLevel; l++) {
    const a = ours.levels[l]!;
    const b = osd.levels[l - 1]!;
    const P = ours.positions[l]!;
    let problem: string | undefined;
    const d = (what: string, x: ArrayLike<number>, y: ArrayLike<number>) => {
      const i = firstDifference(x, y);
      if (i >= 0 && !problem) problem = `${what} differ at index ${i} (ours ${x[i]}, OpenSubdiv ${y[i]})`;
    };
    if (a.numVertices * 3 !== b.positions.length) problem = `${a.numVertices} vertices, OpenSubdiv ${b.positions.length / 3}`;
    d('face vertices', a.faceVertices, b.faceVertices);
    d('hole flags', a.faceHole, b.holes);
    d('edge vertices', a.edgeVertices, b.edgeVertices);
    d('edge sharpness', a.edgeSharpness, b.edgeSharpness);
    d('vertex sharpness', a.vertexSharpness, b.vertexSharpness);
    let maxError = 0;
    if (!problem) for (let i = 0; i < P.length; i++) maxError = Math.max(maxError, Math.abs(P[i]! - b.positions[i]!));
    const relError = diag > 0 ? maxError / diag : maxError;
    if (!problem && !(relError <= REFINE_POSITION_BOUND)) problem = `max position error ${relError.toExponential(2)} × diagonal`;
    rows.push({
      shape: name,
      boundary,
      level: l,
      vertices: a.numVertices,
      faces: a.numFaces,
      maxError,
      relError,
      ok: !problem,
      ...(problem ? { problem } : {}),
    });
    if (problem) problems.push(`level ${l}: ${problem}`);
  }
  return { problems, rows };
}

/**
 * compareLimit's position and derivative bounds, each at most 10× the worst measured over all
 * shapes (docs/conformance.md): on the grid (× diagonal; measured 2.0e-7), where both evaluate a
 * regular patch (× diagonal; 1.5e-14: float64 rounding) and du, dv there (relative; 5.3e-10),
 * and du, dv at every other sample, the exact corners included (innerDerivatives, relative; 3.0e-7,
 * catmark_val2_nonman; INNER_DERIVATIVE_EXCEPTIONS apart).
 */
export const LIMIT_BOUNDS = { grid: 2e-6, regular: 1e-13, derivatives: 5e-9, innerDerivatives: 1e-6 } as const;

/**
 * Shapes whose du, dv beside an irregular vertex are held to a bound of their own, with the
 * reason: catmark_nonman_edges has one non-manifold crease corner whose span or sharpness we
 * classify unlike OpenSubdiv's identifyNonManifoldCornerSpan (docs/conformance.md), its end cap
 * differs (5e-3 measured, positions 3.9e-7 × diagonal, normals 0.27°).
 */
export const INNER_DERIVATIVE_EXCEPTIONS: Record<string, number> = { 'opensubdiv/catmark_nonman_edges.obj': 5e-2 };

/** Samples toward each ptex face corner, (d, d) from it for d = 2^-1 … 2^-CORNER_SAMPLES: where the innermost cells are. */
export const CORNER_SAMPLES = 12;

/**
 * The (u, v) of sample `i` of a ptex face in the harness's order: the N×N grid (v-major),
 * then toward corners (0,0), (1,0), (1,1), (0,1) in turn, (d, d) from each, d = 2^-1 … 2^-C.
 */
export function limitSampleUV(i: number, N: number, C: number): [number, number] {
  if (i < N * N) return [(i % N) / (N - 1), Math.floor(i / N) / (N - 1)];
  const j = i - N * N;
  const corner = Math.floor(j / C);
  const d = 2 ** -((j % C) + 1);
  return [corner === 1 || corner === 2 ? 1 - d : d, corner >= 2 ? 1 - d : d];
}

/** Angle in degrees between unit vectors a[i..] and b[j..]. */
function angleDeg(a: ArrayLike<number>, i: number, b: ArrayLike<number>, j: number): number {
  const dot = a[i]! * b[j]! + a[i + 1]! * b[j + 1]! + a[i + 2]! * b[j + 2]!;
  return (Math.acos(Math.min(1, Math.max(-1, dot))) * 180) / Math.PI;
}

/** The q-quantile (0..1) of the values (sorted in place). */
export function quantile(values: Float64Array, q: number): number {
  if (!values.length) return 0;
  values.sort();
  return values[Math.min(values.length - 1, Math.floor(q * values.length))]!;
}

/**
 * Bound on the normal difference with OpenSubdiv strictly inside the innermost cells, the same
 * as everywhere since both evaluate the Gregory end cap there (see
 * LimitRow.innerNormalsChecked): there both sides interpolate between the exact normals at the
 * cell's corners, differently (measured against the exact limit: docs/conformance.md; the
 * largest difference, 33.3°, is Armor Guy's); no tessellation of at most 2^finest segments per
 * ptex face side puts a sample there.
 */
export const INNER_CELL_NORMAL_BOUND = 2;
/**
 * Bound on the position error / diagonal toward the corners (in the innermost cells, against
 * the end caps): our Gregory patch is OpenSubdiv's, to rounding (1e-16) on all but the
 * non-manifold shapes (catmark_nonman_edges 3e-7, see docs/conformance.md).
 */
export const CORNER_POSITION_BOUND = 1e-6;

/**
 * The limit surface at an N×N grid per ptex face and CORNER_SAMPLES toward each of its
 * corners, ours vs OpenSubdiv's PatchTable: same samples with surface; positions within
 * LIMIT_BOUNDS.grid × diagonal on the grid, CORNER_POSITION_BOUND toward the corners (our
 * innermost cells' Gregory patches against OpenSubdiv's end caps), LIMIT_BOUNDS.regular where
 * both evaluate a regular patch; normals at every sample where OpenSubdiv's du × dv does not
 * vanish, innermost cells and end caps at valence-2 vertices included, max ≤ 2° (the p99.9 ≤
 * 0.5° bound is over all shapes: limit.test.ts; the errors are returned); du and dv within
 * LIMIT_BOUNDS.derivatives (relative) where both evaluate a regular patch, and reported
 * (maxInnerDerivativeError) where both evaluate the end cap.
 */
export function compareLimit(
  name: string,
  file: string,
  cage: Cage,
  N: number,
): { row: LimitRow; problems: string[]; normalErrors: Float64Array; innerNormalErrors: Float64Array } {
  const C = CORNER_SAMPLES;
  const { limit: osd } = runOsdLimit(file, N, ['--corner-samples', String(C)]);
  const t0 = performance.now();
  const plan = buildPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  // The exact limit inside the innermost cells (made on first use): ten levels deeper there.
  let exactEv: LimitEvaluator | null = null;
  const exact = new Float64Array(12);
  const innerErrors = new Float64Array(osd.ptexFaces * 4 * C);
  let innerChecked = 0;
  let innerTriaged = 0;
  let innerOursVsExactDeg = 0;
  let innerOsdVsExactDeg = 0;
  let worstInner = '';
  let worstInnerDeg = 0;
  const diag = bboxDiagonal(cage);
  const out = new Float64Array(12);
  const problems: string[] = [];
  if (osd.ptexFaces !== ev.numPtexFaces) problems.push(`${ev.numPtexFaces} ptex faces, OpenSubdiv ${osd.ptexFaces}`);
  const perFace = N * N + 4 * C;
  let maxError = 0;
  let maxCornerError = 0;
  let maxRegularError = 0;
  let maxDerivativeError = 0;
  let maxInnerDerivativeError = 0;
  let worst = '';
  let worstNormal = '';
  let worstNormalDeg = 0;
  let mismatch = 0;
  let zeroNormals = 0;
  let degenerateCapSamples = 0;
  let maxDegenerateCapDeg = 0;
  const normalErrors = new Float64Array(osd.ptexFaces * perFace);
  let normalsChecked = 0;
  const byKind = new Map<string, { n: number; max: number }>();
  for (let p = 0, k = 0; p < osd.ptexFaces && !problems.length; p++) {
    for (let i = 0; i < perFace; i++, k++) {
      const [u, v] = limitSampleUV(i, N, C);
      const ok = ev.evaluate(p, u, v, out);
      if (ok !== (osd.found[k] === 1)) {
        mismatch++;
        continue;
      }
      if (!ok) continue;
      const e = Math.hypot(out[0]! - osd.P[3 * k]!, out[1]! - osd.P[3 * k + 1]!, out[2]! - osd.P[3 * k + 2]!) / diag;
      if (i >= N * N) {
        // Toward the corners: inside the innermost cells (ours) and end caps (OpenSubdiv's), both approximate.
        maxCornerError = Math.max(maxCornerError, e);
      } else if (e > maxError) {
        maxError = e;
        worst = `ptex ${p} (${u}, ${v})`;
      }
      const regular = osd.kind[k] === 1;
      if (regular && ev.lastSampleKind === 1) maxRegularError = Math.max(maxRegularError, e);
      // Normals everywhere OpenSubdiv's du × dv does not vanish (its normal is then zero).
      const nOsd = Math.hypot(osd.normal[3 * k]!, osd.normal[3 * k + 1]!, osd.normal[3 * k + 2]!);
      const du = Math.hypot(osd.du[3 * k]!, osd.du[3 * k + 1]!, osd.du[3 * k + 2]!);
      const dv = Math.hypot(osd.dv[3 * k]!, osd.dv[3 * k + 1]!, osd.dv[3 * k + 2]!);
      // du × dv vanishes: parallel (the harness zeroes the normal), or one of them zero (to rounding).
      if (nOsd === 0 || Math.min(du, dv) <= 1e-9 * Math.max(du, dv) || Math.max(du, dv) <= 1e-12 * diag) {
        zeroNormals++;
        continue;
      }
      const deg = angleDeg(out, 9, osd.normal, 3 * k);
      // An end cap at a vertex where OpenSubdiv's du × dv vanishes (interior valence 2: a
      // surface folding over itself, whose du × dv changes sign inside the cap): counted apart.
      if (osd.kind[k] === 2 && ev.lastSampleNearDegenerate) {
        degenerateCapSamples++;
        maxDegenerateCapDeg = Math.max(maxDegenerateCapDeg, deg);
      }
      // Strictly inside an innermost cell (see LimitRow.innerNormalsChecked).
      if (i >= N * N && 2 ** -(((i - N * N) % C) + 1) < 2 ** -(plan.finestLevel - plan.ptexRootLevel[p]!)) {
        innerErrors[innerChecked++] = deg;
        if (deg > worstInnerDeg) {
          worstInnerDeg = deg;
          worstInner = `ptex ${p} (${u}, ${v})`;
        }
        if (deg > 2) {
          exactEv ??= new LimitEvaluator(buildPlan(cage, { finestLevel: 16 }), cage.positions);
          exactEv.evaluate(p, u, v, exact);
          if (exactEv.lastSampleKind === 1 || exactEv.lastSampleKind === 2) {
            innerTriaged++;
            innerOursVsExactDeg = Math.max(innerOursVsExactDeg, angleDeg(out, 9, exact, 9));
            innerOsdVsExactDeg = Math.max(innerOsdVsExactDeg, angleDeg(osd.normal, 3 * k, exact, 9));
          }
        }
      }
      if (deg > worstNormalDeg) {
        worstNormalDeg = deg;
        worstNormal = `ptex ${p} (${u}, ${v}) our kind ${ev.lastSampleKind}, OpenSubdiv kind ${osd.kind[k]}`;
      }
      normalErrors[normalsChecked++] = deg;
      const key = `${ev.lastSampleKind}/${osd.kind[k]}`;
      const kk = byKind.get(key) ?? { n: 0, max: 0 };
      kk.n++;
      kk.max = Math.max(kk.max, deg);
      byKind.set(key, kk);
      const bothRegular = regular && ev.lastSampleKind === 1;
      for (const d of [3, 6]) {
        const len = Math.hypot(
          osd.du[3 * k]!,
          osd.du[3 * k + 1]!,
          osd.du[3 * k + 2]!,
          osd.dv[3 * k]!,
          osd.dv[3 * k + 1]!,
          osd.dv[3 * k + 2]!,
        );
        const ref = d === 3 ? osd.du : osd.dv;
        const de = Math.hypot(out[d]! - ref[3 * k]!, out[d + 1]! - ref[3 * k + 1]!, out[d + 2]! - ref[3 * k + 2]!) / len;
        if (bothRegular) maxDerivativeError = Math.max(maxDerivativeError, de);
        else maxInnerDerivativeError = Math.max(maxInnerDerivativeError, de);
      }
    }
  }
  const inner = innerErrors.slice(0, innerChecked);
  const innerMaxNormalDeg = maxOf(inner, inner.length);
  if (!(innerMaxNormalDeg <= INNER_CELL_NORMAL_BOUND)) {
    problems.push(`max normal error inside an innermost cell ${innerMaxNormalDeg.toFixed(3)}° at ${worstInner}`);
  }
  const errors = normalErrors.slice(0, normalsChecked);
  const maxNormalDeg = maxOf(errors, errors.length);
  const p999NormalDeg = quantile(errors.slice(), 0.999);
  if (mismatch) problems.push(`${mismatch} samples with surface on one side only`);
  if (!(maxError <= LIMIT_BOUNDS.grid)) problems.push(`max position error ${maxError.toExponential(2)} × diagonal at ${worst}`);
  if (!(maxRegularError <= LIMIT_BOUNDS.regular))
    problems.push(`max error on regular patches ${maxRegularError.toExponential(2)} × diagonal`);
  if (!(maxCornerError <= CORNER_POSITION_BOUND))
    problems.push(`max position error toward the corners ${maxCornerError.toExponential(2)} × diagonal`);
  if (!(maxNormalDeg <= 2)) problems.push(`max normal error ${maxNormalDeg.toFixed(3)}° at ${worstNormal}`);
  if (!(maxDerivativeError <= LIMIT_BOUNDS.derivatives))
    problems.push(`max du/dv error on regular patches ${maxDerivativeError.toExponential(2)} (relative)`);
  const innerBound = INNER_DERIVATIVE_EXCEPTIONS[name] ?? LIMIT_BOUNDS.innerDerivatives;
  if (!(maxInnerDerivativeError <= innerBound))
    problems.push(
      `max du/dv error beside the irregular vertices ${maxInnerDerivativeError.toExponential(2)} (relative, bound ${innerBound})`,
    );
  const ms = performance.now() - t0;
  const kinds = Object.fromEntries([...byKind].map(([key, x]) => [key, { n: x.n, maxDeg: x.max }]));
  const row: LimitRow = {
    shape: name,
    samples: osd.ptexFaces * perFace,
    maxError,
    maxCornerError,
    maxRegularError,
    maxNormalDeg,
    p999NormalDeg,
    normalsChecked,
    zeroNormals,
    degenerateCapSamples,
    maxDegenerateCapDeg,
    maxDerivativeError,
    maxInnerDerivativeError,
    innerNormalsChecked: innerChecked,
    innerP999NormalDeg: quantile(inner.slice(), 0.999),
    innerMaxNormalDeg,
    innerTriaged,
    innerOursVsExactDeg,
    innerOsdVsExactDeg,
    normalsByKind: kinds,
    ms,
    ok: !problems.length,
    ...(problems.length ? { problem: problems.join('; ') } : {}),
  };
  return { row, problems, normalErrors: errors, innerNormalErrors: inner };
}

function maxOf(a: Float64Array, n: number): number {
  let m = 0;
  for (let i = 0; i < n; i++) if (a[i]! > m) m = a[i]!;
  return m;
}

export interface FVarRow {
  shape: string;
  mode: string;
  levels: number;
  samples: number;
  /** Max |Δu|, |Δv| over the refined face corners of levels 1..levels. */
  maxRefineError: number;
  /** Max |Δu|, |Δv| over the limit samples, overall and where OpenSubdiv's patch is regular. */
  maxLimitError: number;
  maxRegularError: number;
  ms: number;
  ok: boolean;
  problem?: string;
}

/**
 * Face-varying UVs, ours (UV cage, refine/faceVarying.ts) vs OpenSubdiv's face-varying
 * refinement and patches under linear-interpolation mode `mode` (0..5): every refined face
 * corner of levels 1..levels within `refineBound`, the limit at an N×N grid per ptex face
 * within `limitBound` overall and `regularBound` where OpenSubdiv's patch is regular (UV units).
 */
export function compareFVar(
  name: string,
  file: string,
  cage: Cage,
  mode: number,
  levels: number,
  N: number,
  // At most 10× the worst measured (docs/conformance.md): 4.4e-16 refined, 8.1e-6 next to
  // extraordinary UV values, 1.2e-15 on regular and linear patches.
  bounds = { refine: 4e-15, limit: 8e-5, regular: 1e-14 },
): { row: FVarRow; problems: string[] } {
  const { fvar: osd } = runOsdFVar(file, levels, N, mode);
  const t0 = performance.now();
  const modeName = FACE_VARYING_MODES[mode]!;
  const { uv, plan } = buildUVPlan(cage, { mode: modeName });
  const problems: string[] = [];
  let maxRefineError = 0;
  let worstRefine = '';
  const r = refineUV(uv, levels);
  for (let l = 1; l <= levels; l++) {
    const ours = cornerUVs(r.levels[l]!, r.positions[l]!);
    const theirs = osd.levels[l - 1]!;
    if (ours.length !== theirs.length) {
      problems.push(`level ${l}: ${ours.length / 2} face corners, OpenSubdiv ${theirs.length / 2}`);
      break;
    }
    for (let k = 0; k < ours.length; k++) {
      const e = Math.abs(ours[k]! - theirs[k]!);
      if (e > maxRefineError) {
        maxRefineError = e;
        worstRefine = `level ${l} face ${Math.floor(k / 8)} corner ${(k >> 1) & 3}`;
      }
    }
  }
  const ev = new LimitEvaluator(plan, uv.cage.positions);
  if (osd.ptexFaces !== ev.numPtexFaces) problems.push(`${ev.numPtexFaces} ptex faces, OpenSubdiv ${osd.ptexFaces}`);
  const out = new Float64Array(12);
  let maxLimitError = 0;
  let maxRegularError = 0;
  let worst = '';
  let mismatch = 0;
  for (let p = 0, k = 0; p < osd.ptexFaces && !problems.length; p++) {
    for (let j = 0; j < N; j++) {
      for (let i = 0; i < N; i++, k++) {
        const u = i / (N - 1);
        const v = j / (N - 1);
        const ok = ev.evaluate(p, u, v, out);
        if (ok !== (osd.kind[k] !== 0)) {
          mismatch++;
          continue;
        }
        if (!ok) continue;
        const e = Math.max(Math.abs(out[0]! - osd.uv[2 * k]!), Math.abs(out[1]! - osd.uv[2 * k + 1]!));
        if (e > maxLimitError) {
          maxLimitError = e;
          worst = `ptex ${p} (${u}, ${v}): ours (${out[0]}, ${out[1]}), OpenSubdiv (${osd.uv[2 * k]}, ${osd.uv[2 * k + 1]})`;
        }
        if (osd.kind[k] === 1 || osd.kind[k] === 3) maxRegularError = Math.max(maxRegularError, e);
      }
    }
  }
  if (mismatch) problems.push(`${mismatch} samples with a UV on one side only`);
  if (!(maxRefineError <= bounds.refine)) problems.push(`max refined UV error ${maxRefineError.toExponential(2)} at ${worstRefine}`);
  if (!(maxLimitError <= bounds.limit)) problems.push(`max limit UV error ${maxLimitError.toExponential(2)} at ${worst}`);
  if (!(maxRegularError <= bounds.regular)) problems.push(`max limit UV error on regular patches ${maxRegularError.toExponential(2)}`);
  const ms = performance.now() - t0;
  const row: FVarRow = {
    shape: name,
    mode: modeName,
    levels,
    samples: osd.ptexFaces * N * N,
    maxRefineError,
    maxLimitError,
    maxRegularError,
    ms,
    ok: !problems.length,
    ...(problems.length ? { problem: problems.join('; ') } : {}),
  };
  return { row, problems };
}
