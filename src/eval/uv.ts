/**
 * Face-varying UVs on the limit surface: the UV cage of refine/faceVarying.ts, its own plan
 * (bilinear for mode `all`) and a `LimitEvaluator` over it. The UV cage has the mesh's faces in
 * the mesh's order, so its ptex faces are the mesh's: `evaluate(ptex, u, v)` is the UV at the
 * same sample as `LimitEvaluator.evaluate` on the positions.
 */
import type { Cage } from '../mesh/cage.js';
import { type Plan, type PlanOptions, buildPlan } from '../plan/plan.js';
import { type UVCage, type UVCageOptions, buildUVCage } from '../refine/faceVarying.js';
import { LimitEvaluator } from './limit.js';

export interface UVPlan {
  uv: UVCage;
  plan: Plan;
}

/** The UV cage and its plan (same finest level as the positions' plan when given). */
export function buildUVPlan(cage: Cage, opts: UVCageOptions & Pick<PlanOptions, 'finestLevel' | 'onProgress'> = {}): UVPlan {
  const { onProgress, ...cageOpts } = opts;
  const uv = buildUVCage(cage, cageOpts);
  const planOpts: PlanOptions = { bilinear: uv.linear };
  if (onProgress) planOpts.onProgress = onProgress;
  if (opts.finestLevel !== undefined) planOpts.finestLevel = opts.finestLevel;
  if (opts.file !== undefined) planOpts.file = opts.file;
  return { uv, plan: buildPlan(uv.cage, planOpts) };
}

export class UVEvaluator {
  readonly uv: UVCage;
  readonly plan: Plan;
  private readonly ev: LimitEvaluator;
  private readonly tmp = new Float64Array(12);

  constructor(cage: Cage, opts: UVCageOptions & Pick<PlanOptions, 'finestLevel'> = {}) {
    const { uv, plan } = buildUVPlan(cage, opts);
    this.uv = uv;
    this.plan = plan;
    this.ev = new LimitEvaluator(plan, uv.cage.positions);
  }

  get numPtexFaces(): number {
    return this.ev.numPtexFaces;
  }

  /** How the last sample was evaluated (`LimitEvaluator.lastSampleKind`). */
  get lastSampleKind(): number {
    return this.ev.lastSampleKind;
  }

  /**
   * UV at (ptex, u, v) into `out`: u, v, then ∂/∂u and ∂/∂v of both (6 numbers). Returns false
   * (NaNs) where the face has no surface.
   */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    return uvSample(this.ev, this.tmp, ptex, u, v, out);
  }
}

/** UVEvaluator.evaluate's 6 numbers from an evaluator of a UV plan (positions u, v, 0), with `t` (12) as scratch. */
function uvSample(ev: Pick<LimitEvaluator, 'evaluate'>, t: Float64Array, ptex: number, u: number, v: number, out: Float64Array): boolean {
  const ok = ev.evaluate(ptex, u, v, t);
  out[0] = t[0]!;
  out[1] = t[1]!;
  out[2] = t[3]!;
  out[3] = t[4]!;
  out[4] = t[6]!;
  out[5] = t[7]!;
  return ok;
}

/**
 * UVEvaluator's `evaluate` over any evaluator of a UV plan — the fast CPU surface or a descent
 * mirror of the GPU's — for DisplacedEvaluator's `uvs`.
 */
export function uvSamples(ev: Pick<LimitEvaluator, 'evaluate'>): Pick<UVEvaluator, 'evaluate'> {
  const t = new Float64Array(12);
  return { evaluate: (ptex, u, v, out) => uvSample(ev, t, ptex, u, v, out) };
}
