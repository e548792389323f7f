/**
 * The CPU mirror of the GPU passes (src/gpu/shaders/subdivide.wgsl and evaluate.wgsl), line
 * for line: the subdivision pass (plan stencils, then the descent's waves) and the limit
 * evaluation of one (ptex, u, v) by walking the region's cell tree (plan/descent.ts).
 *
 * It computes in float64 where the GPU computes in float32, so the two agree to float32
 * rounding; test/eval/descent.test.ts holds this mirror to LimitEvaluator (the reference,
 * itself held to OpenSubdiv) and test/gpu/ holds the WGSL to this mirror.
 */
import { CcError } from '../mesh/errors.js';
import { CELL_STRIDE, CellKind, type Descent } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import { applyStencilRows } from '../plan/stencils.js';
import { curveWeights } from './bspline.js';

export class DescentEvaluator {
  /** x, y, z per point: plan points, then derived points (the GPU's point buffer minus the cage). */
  readonly points: Float64Array;
  private readonly wu = new Float64Array(4);
  private readonly dwu = new Float64Array(4);
  private readonly wv = new Float64Array(4);
  private readonly dwv = new Float64Array(4);

  constructor(
    readonly plan: Plan,
    readonly descent: Descent,
    cagePositions: Float64Array,
  ) {
    this.points = new Float64Array(3 * (descent.numPlanPoints + descent.pointOffsets.length - 1));
    this.setCage(cagePositions);
  }

  /** The subdivision pass: every plan point from its stencil over the cage, then wave after wave of derived points. */
  setCage(cage: Float64Array): void {
    const { plan, descent: d, points: P } = this;
    if (cage.length !== plan.numBaseVertices * 3) {
      throw new CcError('option', `the plan is for ${plan.numBaseVertices} vertices, got positions for ${cage.length / 3}`);
    }
    applyStencilRows(plan.stencilOffsets, plan.stencilVertices, plan.stencilWeights, cage, P);
    // Waves in order (each reads only earlier ones; within a wave the order is free).
    applyStencilRows(d.pointOffsets, d.pointSources, d.pointWeights, P, P, d.numPlanPoints);
  }

  /**
   * The limit surface at ptex face `ptex`, (u, v) ∈ [0,1]² into `out` (position, ∂u, ∂v,
   * normal); false (and NaNs) where the face has no surface. Mirrors `evaluatePtex` in WGSL.
   */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    const { plan, descent: d } = this;
    const depth = plan.ptexDepth[ptex]!;
    const n = 1 << depth;
    const x = Math.min(n - 1, Math.floor(u * n));
    const y = Math.min(n - 1, Math.floor(v * n));
    let s = u * n - x;
    let t = v * n - y;
    let c = d.regionCell[plan.ptexRegionOffset[ptex]! + y * n + x]!;
    if (c < 0) {
      out.fill(NaN);
      return false;
    }
    let scale = n;
    for (;;) {
      const base = c * CELL_STRIDE;
      const kind = d.cells[base]!;
      if (kind === CellKind.Patch) {
        this.evalPatch(d.cells[base + 1]!, s, t, scale, out);
        break;
      }
      if (kind === CellKind.Inner) {
        this.evalInner(base + 1, s, t, scale, out);
        break;
      }
      // Split: a sample exactly on an irregular corner with an exact limit takes the short cut.
      const mask = d.cells[base + 5]!;
      if (mask !== 0 && (s === 0 || s === 1) && (t === 0 || t === 1)) {
        const k = s === 0 ? (t === 0 ? 0 : 3) : t === 0 ? 1 : 2;
        if ((mask >> k) & 1) {
          this.evalCorner(base, k, scale, out);
          break;
        }
      }
      const qx = s < 0.5 ? 0 : 1;
      const qy = t < 0.5 ? 0 : 1;
      c = d.cells[base + 1 + qy * 2 + qx]!;
      s = 2 * s - qx;
      t = 2 * t - qy;
      scale *= 2;
    }
    normalFromDerivatives(out);
    return true;
  }

  private point(p: number, c: number): number {
    return this.points[3 * p + c]!;
  }

  private evalPatch(patch: number, s: number, t: number, scale: number, out: Float64Array): void {
    const { wu, dwu, wv, dwv, descent: d } = this;
    curveWeights(s, d.patchSharpness[4 * patch]!, d.patchSharpness[4 * patch + 1]!, wu, dwu);
    curveWeights(t, d.patchSharpness[4 * patch + 2]!, d.patchSharpness[4 * patch + 3]!, wv, dwv);
    out.fill(0, 0, 9);
    for (let j = 0; j < 4; j++) {
      for (let i = 0; i < 4; i++) {
        const g = d.patchPoints[16 * patch + 4 * j + i]!;
        if (g < 0) continue; // beyond an infinitely sharp line: its weights are zero
        const w = wv[j]! * wu[i]!;
        const a = wv[j]! * dwu[i]!;
        const b = dwv[j]! * wu[i]!;
        for (let c = 0; c < 3; c++) {
          const p = this.point(g, c);
          out[c]! += w * p;
          out[3 + c]! += a * p;
          out[6 + c]! += b * p;
        }
      }
    }
    for (let i = 3; i < 9; i++) out[i]! *= scale;
  }

  /** Innermost cell: bilinear between the limit points of its four corners (cells[at..at+3]). */
  private evalInner(at: number, s: number, t: number, scale: number, out: Float64Array): void {
    const cells = this.descent.cells;
    const l0 = cells[at]!;
    const l1 = cells[at + 1]!;
    const l2 = cells[at + 2]!;
    const l3 = cells[at + 3]!;
    for (let c = 0; c < 3; c++) {
      const p0 = this.point(l0, c);
      const p1 = this.point(l1, c);
      const p2 = this.point(l2, c);
      const p3 = this.point(l3, c);
      out[c] = (1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3;
      out[3 + c] = scale * ((1 - t) * (p1 - p0) + t * (p2 - p3));
      out[6 + c] = scale * ((1 - s) * (p3 - p0) + s * (p2 - p1));
    }
  }

  /** Exactly on irregular corner k of a split cell: its limit point; chords to the neighbouring corners' limit points, projected onto the exact tangent plane. */
  private evalCorner(base: number, k: number, scale: number, out: Float64Array): void {
    const cells = this.descent.cells;
    const lk = cells[base + 6 + k]!;
    const ln = cells[base + 6 + ((k + 1) & 3)]!;
    const lp = cells[base + 6 + ((k + 3) & 3)]!;
    const du = [0, 0, 0];
    const dv = [0, 0, 0];
    for (let c = 0; c < 3; c++) {
      const a = this.point(ln, c) - this.point(lk, c);
      const b = this.point(lp, c) - this.point(lk, c);
      // Corner 0: next is +u, prev is +v; corner 1: next is +v, prev is −u; and so on around.
      du[c] = scale * (k === 0 ? a : k === 1 ? -b : k === 2 ? -a : b);
      dv[c] = scale * (k === 0 ? b : k === 1 ? a : k === 2 ? -b : -a);
      out[c] = this.point(lk, c);
    }
    const t1 = cells[base + 10 + 2 * k]!;
    const t2 = cells[base + 11 + 2 * k]!;
    if (t1 >= 0) {
      const a = [this.point(t1, 0), this.point(t1, 1), this.point(t1, 2)];
      const b = [this.point(t2, 0), this.point(t2, 1), this.point(t2, 2)];
      let n = cross(a, b);
      const len = Math.hypot(n[0]!, n[1]!, n[2]!);
      if (len > 0) {
        n = n.map((x) => x / len);
        if (dot(cross(du, dv), n) < 0) n = n.map((x) => -x);
        const pu = dot(du, n);
        const pv = dot(dv, n);
        for (let c = 0; c < 3; c++) {
          du[c] = du[c]! - pu * n[c]!;
          dv[c] = dv[c]! - pv * n[c]!;
        }
      }
    }
    for (let c = 0; c < 3; c++) {
      out[3 + c] = du[c]!;
      out[6 + c] = dv[c]!;
    }
  }
}

function cross(a: number[], b: number[]): number[] {
  return [a[1]! * b[2]! - a[2]! * b[1]!, a[2]! * b[0]! - a[0]! * b[2]!, a[0]! * b[1]! - a[1]! * b[0]!];
}

function dot(a: number[], b: number[]): number {
  return a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
}

/** Unit normal du × dv into out[9..11] (zero where it vanishes). */
export function normalFromDerivatives(out: Float64Array): void {
  const nx = out[4]! * out[8]! - out[5]! * out[7]!;
  const ny = out[5]! * out[6]! - out[3]! * out[8]!;
  const nz = out[3]! * out[7]! - out[4]! * out[6]!;
  const len = Math.hypot(nx, ny, nz);
  if (len > 0) {
    out[9] = nx / len;
    out[10] = ny / len;
    out[11] = nz / len;
  } else {
    out[9] = out[10] = out[11] = 0;
  }
}
