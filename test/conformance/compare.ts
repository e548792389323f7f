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
  maxRegularError: number;
  maxNormalDeg: number;
  normalsChecked: number;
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
 * Uniform refinement of `file` (whose parsed cage is `cage`) to levels 1..maxLevel under
 * `boundary`, ours vs OpenSubdiv's: counts, faces and edges index for index, hole flags,
 * sharpness, and positions within 1e-6 × diagonal.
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
    if (!problem && !(relError <= 1e-6)) problem = `max position error ${relError.toExponential(2)} × diagonal`;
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
 * The limit surface at an N×N grid per ptex face, ours vs OpenSubdiv's PatchTable: same
 * samples with surface, position within 1e-4 × diagonal (1e-6 on OpenSubdiv's regular
 * patches), normals within 0.5° where both evaluate regular patches and the normal is defined.
 */
export function compareLimit(name: string, file: string, cage: Cage, N: number): { row: LimitRow; problems: string[] } {
  const { limit: osd } = runOsdLimit(file, N);
  const t0 = performance.now();
  const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
  const diag = bboxDiagonal(cage);
  const out = new Float64Array(12);
  const problems: string[] = [];
  if (osd.ptexFaces !== ev.numPtexFaces) problems.push(`${ev.numPtexFaces} ptex faces, OpenSubdiv ${osd.ptexFaces}`);
  let maxError = 0;
  let maxRegularError = 0;
  let maxNormalDeg = 0;
  let normalsChecked = 0;
  let worst = '';
  let mismatch = 0;
  for (let p = 0, k = 0; p < osd.ptexFaces && !problems.length; p++) {
    for (let j = 0; j < N; j++) {
      for (let i = 0; i < N; i++, k++) {
        const u = i / (N - 1);
        const v = j / (N - 1);
        const ok = ev.evaluate(p, u, v, out);
        if (ok !== (osd.found[k] === 1)) {
          mismatch++;
          continue;
        }
        if (!ok) continue;
        const e = Math.hypot(out[0]! - osd.P[3 * k]!, out[1]! - osd.P[3 * k + 1]!, out[2]! - osd.P[3 * k + 2]!) / diag;
        if (e > maxError) {
          maxError = e;
          worst = `ptex ${p} (${u}, ${v})`;
        }
        const regular = osd.kind[k] === 1;
        if (regular) maxRegularError = Math.max(maxRegularError, e);
        // Normals: where both evaluate a regular patch and du × dv is defined on OpenSubdiv's side.
        const du = Math.hypot(osd.du[3 * k]!, osd.du[3 * k + 1]!, osd.du[3 * k + 2]!);
        const dv = Math.hypot(osd.dv[3 * k]!, osd.dv[3 * k + 1]!, osd.dv[3 * k + 2]!);
        const nOsd = Math.hypot(osd.normal[3 * k]!, osd.normal[3 * k + 1]!, osd.normal[3 * k + 2]!);
        const degenerate = nOsd === 0 || Math.min(du, dv) <= 1e-9 * Math.max(du, dv) || Math.max(du, dv) <= 1e-12 * diag;
        if (regular && ev.lastSampleKind === 1 && !degenerate) {
          const dot = out[9]! * osd.normal[3 * k]! + out[10]! * osd.normal[3 * k + 1]! + out[11]! * osd.normal[3 * k + 2]!;
          maxNormalDeg = Math.max(maxNormalDeg, (Math.acos(Math.min(1, Math.max(-1, dot))) * 180) / Math.PI);
          normalsChecked++;
        }
      }
    }
  }
  if (mismatch) problems.push(`${mismatch} samples with surface on one side only`);
  if (!(maxError <= 1e-4)) problems.push(`max position error ${maxError.toExponential(2)} × diagonal at ${worst}`);
  if (!(maxRegularError <= 1e-6)) problems.push(`max error on regular patches ${maxRegularError.toExponential(2)} × diagonal`);
  if (!(maxNormalDeg <= 0.5)) problems.push(`max normal error ${maxNormalDeg.toFixed(3)}°`);
  const ms = performance.now() - t0;
  const row: LimitRow = {
    shape: name,
    samples: osd.ptexFaces * N * N,
    maxError,
    maxRegularError,
    maxNormalDeg,
    normalsChecked,
    ms,
    ok: !problems.length,
    ...(problems.length ? { problem: problems.join('; ') } : {}),
  };
  return { row, problems };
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
  bounds = { refine: 1e-9, limit: 1e-4, regular: 1e-9 },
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
