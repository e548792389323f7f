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
import {
  CellKind,
  type Descent,
  RING_NORMAL_SLOT,
  RING_SECTOR_LIMITS,
  RING_STRIDE,
  linePatch,
  regionPatch,
  ringSectorGregory,
  ringSectorNormal,
} from '../plan/descent.js';
import { tangentCoefficient } from '../plan/gregoryMasks.js';
import {
  CORNER_X,
  CORNER_Y,
  QUADRANT_CORNER,
  RING_SECTOR_POINTS,
  ringBlockSize,
  ringPatchLattice,
  ringSlotAround,
} from '../plan/sectorRing.js';
import type { Plan } from '../plan/plan.js';
import { applyPlanStencils, applyStencilRows } from '../plan/stencils.js';
import { bsplineWeights, curveWeights } from './bspline.js';
import { evaluateGregory } from './gregory.js';

export class DescentEvaluator {
  /** x, y, z per point: plan points, derived points, ring points (the GPU's point buffer minus the cage). */
  readonly points: Float64Array;
  private readonly wu = new Float64Array(4);
  private readonly dwu = new Float64Array(4);
  private readonly wv = new Float64Array(4);
  private readonly dwv = new Float64Array(4);
  private readonly grid = new Int32Array(16);
  private readonly lattice = new Int32Array(32);
  /** patchLineReduce's result: 4 points along the line (x, y, z each), then 4 of the derivative across it. */
  private readonly line = new Float64Array(24);
  /** Unit normals at a cell's four corners (Form.Inner), or the corner's (Form.Corner) first. */
  private readonly cornerNormals = new Float64Array(12);
  private readonly tangentPair = new Float64Array(6);
  /** Whether the last evaluateCells was exactly on a corner whose tangents vanish. */
  private lastVanishing = false;
  /** Whether the last evaluateCells took the corner short cut (Form.Corner). */
  private lastCorner = false;
  /**
   * Whether a sample exactly on an irregular corner takes du and dv from the finest level
   * (evaluate's second pass: OpenSubdiv's derivatives there, as LimitEvaluator gives them)
   * instead of the short cut's chords. On by default. evaluate.wgsl has no such pass: the GPU
   * outputs no du, dv but to the displacement's vector frame, and float32 points of the finest
   * level do not resolve them (tried: 0.108° of displaced normals and 7.1e-6 × diagonal against
   * 0.021° and 2.8e-7 with the chords, catmark_cube) — so the GPU's CPU mirrors (FastSurface,
   * the ring-step test) turn it off.
   */
  exactCornerDerivatives = true;
  private readonly inside = new Float64Array(12);
  /** Form.Gregory: the cell's 20 Gregory points (x, y, z each) by cell corner. */
  private readonly gregory = new Float64Array(60);
  private lineColumn = false;
  /** Block steps of the ring iteration the last evaluate read (0 outside ring cells): what gridRingSteps bounds. */
  ringStepsRead = 0;

  /**
   * `points`: adopt these (a subdivision pass already run into them, e.g. shared between the
   * CPU tessellator's worker threads: src/cpu/) instead of running setCage on `cagePositions`.
   */
  constructor(
    readonly plan: Plan,
    readonly descent: Descent,
    cagePositions: Float64Array | null,
    points?: Float64Array,
  ) {
    this.points = points ?? new Float64Array(3 * (descent.ringPointBase + descent.numRingPoints));
    if (cagePositions) this.setCage(cagePositions);
  }

  /** The subdivision pass: every plan point from its stencil over the cage, then wave after wave of derived points. */
  setCage(cage: Float64Array): void {
    const { plan, descent: d, points: P } = this;
    if (cage.length !== plan.numBaseVertices * 3) {
      throw new CcError('option', `the plan is for ${plan.numBaseVertices} vertices, got positions for ${cage.length / 3}`);
    }
    applyPlanStencils(plan, cage, P);
    // Waves in order (each reads only earlier ones; within a wave the order is free).
    applyStencilRows(d.pointOffsets, d.pointSources, d.pointWeights, P, P, d.numPlanPoints);
    // The ring iteration (shaders/ring.wgsl): one thread per sector; a dispatch per step.
    const threads = d.ringThreads.length;
    for (let th = 0; th < threads; th++) this.ringCopy(th);
    for (let step = 0; step < d.ringStepThreads.length; step++) {
      for (let th = 0; th < d.ringStepThreads[step]!; th++) this.ringStep(th, step);
    }
    for (let th = 0; th < threads; th++) this.ringLimits(th);
  }

  // ---- The ring iteration (ring.wgsl), sector coordinates as in plan/sectorRing.ts. ----

  /** Ring r seen from sector i (ring.wgsl `ringView`). */
  private ringView(r: number, i: number): RingView {
    const d = this.descent;
    const R = RING_STRIDE * r;
    const n = d.rings[R]!;
    const blocks = d.rings[R + 2]!;
    const first = d.ringPointBase + d.rings[R + 4]!;
    const size = ringBlockSize(n);
    const im = i === 0 ? n - 1 : i - 1;
    const ip = i + 1 === n ? 0 : i + 1;
    const ip2 = ip + 1 === n ? 0 : ip + 1;
    return { n, blocks, first, size, extra: first + blocks * size, i, im, ip, ip2 };
  }

  /** Point id of lattice point (a, b) of the view's sector in block `block`. */
  private ringAt(w: RingView, block: number, a: number, b: number): number {
    return w.first + block * w.size + ringSlotAround(w.i, w.im, w.ip, w.ip2, a, b);
  }

  private copyPoint(to: number, from: number): void {
    for (let c = 0; c < 3; c++) this.points[3 * to + c] = this.points[3 * from + c]!;
  }

  /** Block 0 of thread th's sector: its six points (and the EV, sector 0) from the ring's sources. */
  private ringCopy(th: number): void {
    const d = this.descent;
    const r = d.ringThreads[th]!;
    const w = this.ringView(r, th - d.rings[RING_STRIDE * r + 5]!);
    const src = d.rings[RING_STRIDE * r + 3]!;
    if (w.i === 0) this.copyPoint(this.ringAt(w, 0, 0, 0), d.ringSources[src]!);
    for (let k = 0; k < 6; k++) {
      const [a, b] = RING_SECTOR_POINTS[k]!;
      this.copyPoint(this.ringAt(w, 0, a, b), d.ringSources[src + 1 + 6 * w.i + k]!);
    }
  }

  /** One Catmull-Clark step of thread th's sector: block `step` → the 12 points (and EV) of block step + 1. */
  private ringStep(th: number, step: number): void {
    const d = this.descent;
    const r = d.ringThreads[th]!;
    const w = this.ringView(r, th - d.rings[RING_STRIDE * r + 5]!);
    const n = w.n;
    const P = this.points;
    const out = (a: number, b: number) => 3 * this.ringAt(w, step + 1, a, b);
    for (let c = 0; c < 3; c++) {
      const p = (a: number, b: number) => P[3 * this.ringAt(w, step, a, b) + c]!;
      // Face points of the level's quads (0,0), (1,0), (0,1), (1,1), (0,−1), (1,−1).
      const f00 = (p(0, 0) + p(1, 0) + p(1, 1) + p(0, 1)) / 4;
      const f10 = (p(1, 0) + p(2, 0) + p(2, 1) + p(1, 1)) / 4;
      const f01 = (p(0, 1) + p(1, 1) + p(1, 2) + p(0, 2)) / 4;
      const f11 = (p(1, 1) + p(2, 1) + p(2, 2) + p(1, 2)) / 4;
      const f0m = (p(0, 0) + p(1, 0) + p(1, -1) + p(0, -1)) / 4;
      const f1m = (p(1, 0) + p(2, 0) + p(2, -1) + p(1, -1)) / 4;
      P[out(1, 1) + c] = f00;
      P[out(3, 1) + c] = f10;
      P[out(1, 3) + c] = f01;
      P[out(3, 3) + c] = f11;
      // Edge points: the two ends and the two new face points.
      P[out(1, 0) + c] = (p(0, 0) + p(1, 0) + f00 + f0m) / 4;
      P[out(3, 0) + c] = (p(1, 0) + p(2, 0) + f10 + f1m) / 4;
      P[out(2, 1) + c] = (p(1, 0) + p(1, 1) + f00 + f10) / 4;
      P[out(1, 2) + c] = (p(0, 1) + p(1, 1) + f00 + f01) / 4;
      P[out(3, 2) + c] = (p(1, 1) + p(2, 1) + f10 + f11) / 4;
      P[out(2, 3) + c] = (p(1, 1) + p(1, 2) + f01 + f11) / 4;
      // Vertex points of the two valence-4 vertices e_i = (1,0) and f_i = (1,1).
      P[out(2, 0) + c] =
        (9 / 16) * p(1, 0) + (3 / 32) * (p(0, 0) + p(2, 0) + p(1, 1) + p(1, -1)) + (1 / 64) * (p(0, 1) + p(2, 1) + p(2, -1) + p(0, -1));
      P[out(2, 2) + c] =
        (9 / 16) * p(1, 1) + (3 / 32) * (p(1, 0) + p(0, 1) + p(2, 1) + p(1, 2)) + (1 / 64) * (p(0, 0) + p(2, 0) + p(2, 2) + p(0, 2));
      if (w.i === 0) {
        // The EV: (1 − 7/(4n)) v + 3/(2n²) Σ e_j + 1/(4n²) Σ f_j, as v plus sums of offsets
        // from v (the weights sum to one: no cancellation of large positions in float32).
        let se = 0;
        let sf = 0;
        for (let j = 0; j < n; j++) {
          se += P[3 * (w.first + step * w.size + 1 + 12 * j) + c]! - p(0, 0);
          sf += P[3 * (w.first + step * w.size + 1 + 12 * j + 3) + c]! - p(0, 0);
        }
        P[out(0, 0) + c] = p(0, 0) + (3 / (2 * n * n)) * se + (1 / (4 * n * n)) * sf;
      }
    }
  }

  /**
   * Limit points the ring cells read (ring.wgsl `ringLimits`, one thread per sector): its
   * sector's e_i = (1,0) and f_i = (1,1) at the first and last blocks (regular masks), and
   * (sector 0) the EV's limit point at both and its unit limit normal at the first (tangent
   * masks of limitMasks.ts; cos jθ by rotation from the ring's cos θ, sin θ).
   */
  private ringLimits(th: number): void {
    const d = this.descent;
    const r = d.ringThreads[th]!;
    const w = this.ringView(r, th - d.rings[RING_STRIDE * r + 5]!);
    const n = w.n;
    const P = this.points;
    for (let last = 0; last < 2; last++) {
      const block = last ? w.blocks - 1 : 0;
      for (const [slot, a, b] of [
        [0, 1, 0],
        [1, 1, 1],
      ] as const) {
        for (let c = 0; c < 3; c++) {
          const p = (x: number, y: number) => P[3 * this.ringAt(w, block, x, y) + c]!;
          const edges = p(a - 1, b) + p(a + 1, b) + p(a, b - 1) + p(a, b + 1);
          const diagonals = p(a - 1, b - 1) + p(a + 1, b - 1) + p(a + 1, b + 1) + p(a - 1, b + 1);
          P[3 * (w.extra + RING_SECTOR_LIMITS + 4 * w.i + 2 * last + slot) + c] = (16 * p(a, b) + 4 * edges + diagonals) / 36;
        }
      }
    }
    // The unit limit normals of e_i and f_i at the last block (the innermost cells' corners):
    // the B-spline tangents along a and b of a regular vertex, (1, 4, 1)-weighted differences.
    const block = w.blocks - 1;
    for (const [slot, a, b] of [
      [0, 1, 0],
      [1, 1, 1],
    ] as const) {
      const T = [0, 0, 0, 0, 0, 0];
      for (let c = 0; c < 3; c++) {
        const p = (x: number, y: number) => P[3 * this.ringAt(w, block, x, y) + c]!;
        T[c] = p(a + 1, b - 1) - p(a - 1, b - 1) + 4 * (p(a + 1, b) - p(a - 1, b)) + p(a + 1, b + 1) - p(a - 1, b + 1);
        T[3 + c] = p(a - 1, b + 1) - p(a - 1, b - 1) + 4 * (p(a, b + 1) - p(a, b - 1)) + p(a + 1, b + 1) - p(a + 1, b - 1);
      }
      unitCross(T, P, 3 * (w.extra + ringSectorNormal(n, w.i, slot)));
    }
    this.ringGregory(r, w);
    if (w.i !== 0) return;
    for (let last = 0; last < 2; last++) {
      const block = last ? w.blocks - 1 : 0;
      for (let c = 0; c < 3; c++) {
        // (n² v + 4 Σ e_j + Σ f_j) / (n (n + 5)), as v plus offsets from v.
        const v0 = P[3 * this.ringAt(w, block, 0, 0) + c]!;
        let se = 0;
        let sf = 0;
        for (let j = 0; j < n; j++) {
          se += P[3 * (w.first + block * w.size + 1 + 12 * j) + c]! - v0;
          sf += P[3 * (w.first + block * w.size + 1 + 12 * j + 3) + c]! - v0;
        }
        P[3 * (w.extra + last) + c] = v0 + (4 * se + sf) / (n * (n + 5));
      }
    }
    const f32 = new Float32Array(d.rings.buffer, d.rings.byteOffset + 4 * (RING_STRIDE * r + 6), 3);
    const cosT = f32[0]!;
    const sinT = f32[1]!;
    const faceScale = f32[2]!;
    const t1 = [0, 0, 0];
    const t2 = [0, 0, 0];
    // The masks sum to zero: applied to offsets from the EV (no cancellation of positions).
    const v = [0, 1, 2].map((c) => P[3 * this.ringAt(w, 0, 0, 0) + c]!);
    let cj = 1;
    let sj = 0;
    for (let j = 0; j < n; j++) {
      const cNext = cj * cosT - sj * sinT;
      const cPrev = cj * cosT + sj * sinT;
      for (let c = 0; c < 3; c++) {
        const e = P[3 * (w.first + 1 + 12 * j) + c]! - v[c]!;
        const f = P[3 * (w.first + 1 + 12 * j + 3) + c]! - v[c]!;
        t1[c]! += 4 * cj * e + faceScale * (cj + cNext) * f;
        t2[c]! += 4 * cPrev * e + faceScale * (cPrev + cj) * f;
      }
      const sNext = sj * cosT + cj * sinT;
      cj = cNext;
      sj = sNext;
    }
    const nrm = cross(t1, t2);
    const len = Math.hypot(nrm[0]!, nrm[1]!, nrm[2]!);
    for (let c = 0; c < 3; c++) P[3 * (w.extra + RING_NORMAL_SLOT) + c] = len > 0 ? nrm[c]! / len : 0;
  }

  /**
   * The Gregory patch of sector w.i's innermost cell (ring.wgsl `ringGregory`): OpenSubdiv's end
   * cap of the quad EV, e_i, f_i, e_{i+1} at the last block, as plan/gregoryMasks.ts builds it
   * for a smooth ring — the EV's P, Ep, Em from its whole ring (CatmarkLimits' interior
   * weights), the three regular corners' from their lattice neighbours, the face points beside
   * the EV rational (computeIrregularFacePoint), the others Bézier — into ringSectorGregory.
   * e_{i+1}'s neighbourhood is read in sector i + 1's frame, where it is (1, 0).
   */
  private ringGregory(r: number, w: RingView): void {
    const block = w.blocks - 1;
    const wp = this.ringView(r, w.ip);
    sectorGregory(
      this.points,
      w.n,
      w.i,
      (a, b) => this.ringAt(w, block, a, b),
      (a, b) => this.ringAt(wp, block, a, b),
      w.first + block * w.size + 1,
      w.extra + ringSectorGregory(w.n, w.i),
    );
  }

  /**
   * The limit surface at ptex face `ptex`, (u, v) ∈ [0,1]² into `out` (position, ∂u, ∂v,
   * normal); false (and NaNs) where the face has no surface. Mirrors `evaluatePtex` in WGSL:
   * down the cell tree to a patch, an inner cell, a ring cell or an irregular corner; a ring
   * cell on toward its EV block by block; then one of three forms (Form) is evaluated.
   */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    // A second pass where the first one needs it: exactly on an irregular corner (the short
    // cut: exact position and normal), du and dv from the descent without the short cut, to the
    // finest level's patch as OpenSubdiv evaluates there (CPU only: exactCornerDerivatives); on a
    // corner whose tangents vanish (evaluateGregory's result), the normal VANISHING_STEP into the
    // face (evaluatePtex's loop).
    const ok = this.evaluateCells(ptex, u, v, out, true);
    if (!ok) return ok;
    const inside = this.inside;
    if (this.lastCorner && this.exactCornerDerivatives) {
      const steps = this.ringStepsRead;
      this.evaluateCells(ptex, u, v, inside, false);
      for (let i = 3; i < 9; i++) out[i] = inside[i]!;
      this.ringStepsRead = Math.max(steps, this.ringStepsRead);
    } else if (this.lastVanishing) {
      this.evaluateCells(ptex, u + (0.5 - u) * VANISHING_STEP, v + (0.5 - v) * VANISHING_STEP, inside, true);
      for (let i = 9; i < 12; i++) out[i] = inside[i]!;
    }
    this.lastVanishing = false;
    this.lastCorner = false;
    return true;
  }

  /** The descent of evaluate (WGSL evaluateCells); sets lastVanishing. */
  private evaluateCells(ptex: number, u: number, v: number, out: Float64Array, shortCut: boolean): boolean {
    this.lastVanishing = false;
    this.lastCorner = false;
    const { plan, descent: d } = this;
    this.ringStepsRead = 0;
    const cells = d.cells;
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
    let form = Form.None;
    let pid = -1; // Form.Patch: the stored patch, or −1: the ring block's patch around quadrant (qx, qy)
    const ids = [-1, -1, -1, -1]; // Form.Inner: the corners' limit points; Form.Corner: lk, ln, lp
    let k = 0; // Form.Corner: the corner
    let nrm = [0, 0, 0]; // Form.Corner: the unit limit normal there (zero: none)
    let vanishing = 0; // Form.Gregory: the cell's corners whose tangents vanish (bits)
    const N = this.cornerNormals.fill(0); // Form.Inner: the corners' unit one-sided limit normals (zero: none)
    // 1. Down the cell tree to a patch, an inner cell, a ring cell or an irregular corner.
    for (let level = 0; level < 32; level++) {
      const base = c; // a cell id is its record's word offset
      const kind = cells[base]!;
      if (kind === CellKind.Patch) {
        form = Form.Patch;
        pid = cells[base + 1]!;
        break;
      }
      if (kind === CellKind.Inner) {
        if (cells[base + 13]! >= 0) {
          form = Form.Gregory;
          ids[0] = cells[base + 13]!;
          vanishing = cells[base + 1]!;
          k = 0; // stored in the cell's own corner order (a split above may have set k)
          break;
        }
        form = Form.Inner;
        for (let q = 0; q < 4; q++) {
          ids[q] = cells[base + 1 + q]!;
          this.tangentNormal(cells[base + 5 + 2 * q]!, cells[base + 6 + 2 * q]!, N, 3 * q);
        }
        break;
      }
      if (kind === CellKind.Ring) break;
      // Split: a sample exactly on an irregular corner with an exact limit takes the short cut:
      // its normal from the exact one-sided limit tangents (cell words 10 + 2k, 11 + 2k).
      const mask = cells[base + 5]!;
      if (mask !== 0 && shortCut && (s === 0 || s === 1) && (t === 0 || t === 1)) {
        k = s === 0 ? (t === 0 ? 0 : 3) : t === 0 ? 1 : 2;
        if ((mask >> k) & 1) {
          form = Form.Corner;
          ids[0] = cells[base + 6 + k]!;
          ids[1] = cells[base + 6 + ((k + 1) & 3)]!;
          ids[2] = cells[base + 6 + ((k + 3) & 3)]!;
          this.tangentNormal(cells[base + 10 + 2 * k]!, cells[base + 11 + 2 * k]!, N, 0);
          nrm = [N[0]!, N[1]!, N[2]!];
          break;
        }
      }
      const qx = s < 0.5 ? 0 : 1;
      const qy = t < 0.5 ? 0 : 1;
      c = cells[base + 1 + qy * 2 + qx]!;
      s = 2 * s - qx;
      t = 2 * t - qy;
      scale *= 2;
    }
    // 2. A ring cell (LimitEvaluator.evalNode on a smooth ring, decision for decision): halve
    // toward the EV corner k0 until the sample leaves it — then the quadrant is a regular patch
    // of the next block — or the finest block is reached (bilinear between its corners' limit
    // points); a sample exactly on the EV takes the corner short cut at the first block (later
    // blocks cannot see it first: halving maps the EV corner to itself).
    let w: RingView | null = null;
    let block = 0;
    let qx = 0;
    let qy = 0;
    let k0 = 0;
    if (form === Form.None && cells[c]! === CellKind.Ring) {
      const base = c;
      w = this.ringView(cells[base + 1]!, cells[base + 2]!);
      k0 = cells[base + 3]!;
      // The walk decides only where it stops; the forms' ids are gathered after it.
      for (block = 0; block < w.blocks; block++) {
        if (block === w.blocks - 1) {
          form = Form.Gregory;
          break;
        }
        if (block === 0 && shortCut && s === CORNER_X[k0] && t === CORNER_Y[k0]) {
          form = Form.Corner;
          break;
        }
        qx = s < 0.5 ? 0 : 1;
        qy = t < 0.5 ? 0 : 1;
        s = 2 * s - qx;
        t = 2 * t - qy;
        scale *= 2;
        if (QUADRANT_CORNER[qy * 2 + qx] !== k0) {
          form = Form.Patch;
          break;
        }
      }
      // Blocks 0 … block + 1 read (a patch of the next block), or the last block's limits.
      this.ringStepsRead = form === Form.Patch ? block + 1 : form === Form.Gregory ? w.blocks - 1 : 0;
      if (form === Form.Gregory) {
        ids[0] = w.extra + ringSectorGregory(w.n, w.i);
        k = k0;
      }
      if (form === Form.Corner) {
        k = k0;
        ids[0] = this.ringCornerLimit(w, k0, k0, 0);
        ids[1] = this.ringCornerLimit(w, k0, (k0 + 1) & 3, 0);
        ids[2] = this.ringCornerLimit(w, k0, (k0 + 3) & 3, 0);
        nrm = this.vec(w.extra + RING_NORMAL_SLOT);
      }
    }
    // 3. Evaluate the form.
    if (form === Form.Patch) {
      const { wu, dwu, wv, dwv, grid } = this;
      if (pid >= 0) {
        const sh = d.patchSharpnessOffsets[pid]!;
        curveWeights(s, d.patchSharpnessRows[sh]!, d.patchSharpnessRows[sh + 1]!, wu, dwu);
        curveWeights(t, d.patchSharpnessRows[sh + 2]!, d.patchSharpnessRows[sh + 3]!, wv, dwv);
        for (let i = 0; i < 16; i++) grid[i] = d.patchPoints[16 * pid + i]!;
      } else {
        // Block + 1's 4×4 grid around quadrant (qx, qy) of the cell (ringPatchLattice).
        bsplineWeights(s, wu, dwu);
        bsplineWeights(t, wv, dwv);
        const L = this.lattice;
        ringPatchLattice(k0, qx, qy, L);
        for (let g = 0; g < 16; g++) grid[g] = this.ringAt(w!, block + 1, L[2 * g]!, L[2 * g + 1]!);
      }
      this.patchSum(scale, out);
      normalFromDerivatives(out);
    } else if (form === Form.Gregory) {
      // The cell's corner q is the patch's corner (q − k) & 3 (k: the EV's corner of a ring cell; 0 stored).
      const G = this.gregory;
      for (let q = 0; q < 4; q++) {
        const first = ids[0]! + 5 * ((q - k) & 3);
        for (let i = 0; i < 15; i++) G[15 * q + i] = this.points[3 * first + i]!;
      }
      this.lastVanishing = evaluateGregory(G, s, t, scale, out, vanishing);
    } else if (form === Form.Inner) {
      this.innerSample(ids[0]!, ids[1]!, ids[2]!, ids[3]!, s, t, scale, N, out);
    } else if (form === Form.Corner) {
      this.cornerSample(ids[0]!, ids[1]!, ids[2]!, k, nrm, scale, out);
      this.lastCorner = true;
    } else {
      out.fill(0, 0, 9);
      normalFromDerivatives(out);
    }
    return true;
  }

  /** Line region (x, y) of ptex face `ptex`: [patch id, shift], or null (WGSL lineRegionPatch; plan/lineRegions.ts). */
  linePatch(ptex: number, x: number, y: number): [number, number] | null {
    return linePatch(this.descent, ptex, x, y);
  }

  /** The stored patch that is region (x, y) of ptex face `ptex`, or −1 (WGSL regionPatch). */
  regionPatch(ptex: number, x: number, y: number): number {
    return regionPatch(this.plan, this.descent, ptex, x, y);
  }

  /**
   * Reduce stored patch `pid` across one of its lines (WGSL patchLineReduce): the row v = x
   * (column false) or the column u = x (true), into 4 points of the curve along the line and 4
   * of its derivative across it; patchLineSample then evaluates points of that line with a
   * 4-term sum each. The same surface as evaluate() in another order of summation: the uniform
   * tessellation's points on one patch go by rows and sides this way on the GPU.
   */
  patchLineReduce(pid: number, x: number, column: boolean): void {
    const d = this.descent;
    const sh = d.patchSharpnessOffsets[pid]! + (column ? 0 : 2);
    curveWeights(x, d.patchSharpnessRows[sh]!, d.patchSharpnessRows[sh + 1]!, this.wv, this.dwv);
    // Grid index of (along a, across b): a row's P(a, b) is 4b + a, a column's P(b, a) is 4a + b.
    const da = column ? 4 : 1;
    const db = column ? 1 : 4;
    const q = this.line.fill(0);
    for (let b = 0; b < 4; b++) {
      for (let a = 0; a < 4; a++) {
        const g = d.patchPoints[16 * pid + db * b + da * a]!;
        if (g < 0) continue; // beyond an infinitely sharp line: weight zero
        for (let c = 0; c < 3; c++) {
          q[3 * a + c]! += this.wv[b]! * this.point(g, c);
          q[12 + 3 * a + c]! += this.dwv[b]! * this.point(g, c);
        }
      }
    }
    this.lineColumn = column;
  }

  /**
   * The point at y along the line patchLineReduce reduced (WGSL patchLineSample): position, ∂u,
   * ∂v (times `scale`, ∂/∂(s, t) to ∂/∂(u, v)), normal into `out`.
   */
  patchLineSample(pid: number, y: number, scale: number, out: Float64Array): void {
    const d = this.descent;
    const sh = d.patchSharpnessOffsets[pid]! + (this.lineColumn ? 2 : 0);
    curveWeights(y, d.patchSharpnessRows[sh]!, d.patchSharpnessRows[sh + 1]!, this.wu, this.dwu);
    const q = this.line;
    const along = this.lineColumn ? 6 : 3;
    const across = this.lineColumn ? 3 : 6;
    out.fill(0, 0, 9);
    for (let a = 0; a < 4; a++) {
      for (let c = 0; c < 3; c++) {
        out[c]! += this.wu[a]! * q[3 * a + c]!;
        out[along + c]! += this.dwu[a]! * q[3 * a + c]!;
        out[across + c]! += this.wu[a]! * q[12 + 3 * a + c]!;
      }
    }
    for (let i = 3; i < 9; i++) out[i]! *= scale;
    normalFromDerivatives(out);
  }

  private point(p: number, c: number): number {
    return this.points[3 * p + c]!;
  }

  private vec(p: number): number[] {
    return [this.point(p, 0), this.point(p, 1), this.point(p, 2)];
  }

  /** Unit normal of the tangent points tn, tp (toward the next and the previous corner) into N[at..] (zero: none, or tn < 0). */
  private tangentNormal(tn: number, tp: number, N: Float64Array, at: number): void {
    N[at] = N[at + 1] = N[at + 2] = 0;
    if (tn < 0) return;
    const T = this.tangentPair;
    for (let c = 0; c < 3; c++) {
      T[c] = this.point(tn, c);
      T[3 + c] = this.point(tp, c);
    }
    unitCross(T, N, at);
  }

  /** Point id of the limit point at face corner k of a ring cell (EV at k0), at the first or the last block. */
  private ringCornerLimit(w: RingView, k0: number, k: number, last: number): number {
    const m = (k - k0) & 3;
    if (m === 0) return w.extra + last;
    // e_i, f_i of this sector; e_{i+1} is sector i + 1's e.
    const sector = m === 3 ? w.ip : w.i;
    return w.extra + RING_SECTOR_LIMITS + 4 * sector + 2 * last + (m === 2 ? 1 : 0);
  }

  /** Σ over the 4×4 grid of point ids in `grid` (−1: beyond an infinitely sharp line, weight zero) with the weights in wu, wv. */
  private patchSum(scale: number, out: Float64Array): void {
    const { wu, dwu, wv, dwv, grid } = this;
    out.fill(0, 0, 9);
    for (let j = 0; j < 4; j++) {
      for (let i = 0; i < 4; i++) {
        const g = grid[4 * j + i]!;
        if (g < 0) continue;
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

  /**
   * An innermost cell: bilinear between the limit points l0..l3 at its four corners; the normal
   * the normalised bilinear blend of the corners' unit normals N (blendNormals).
   */
  private innerSample(
    l0: number,
    l1: number,
    l2: number,
    l3: number,
    s: number,
    t: number,
    scale: number,
    N: Float64Array,
    out: Float64Array,
  ): void {
    for (let c = 0; c < 3; c++) {
      const p0 = this.point(l0, c);
      const p1 = this.point(l1, c);
      const p2 = this.point(l2, c);
      const p3 = this.point(l3, c);
      out[c] = (1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3;
      out[3 + c] = scale * ((1 - t) * (p1 - p0) + t * (p2 - p3));
      out[6 + c] = scale * ((1 - s) * (p3 - p0) + s * (p2 - p1));
    }
    blendNormals(N, [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t], out);
  }

  /**
   * A sample on corner k of a cell: limit point lk; the normal nrm (the corner's unit
   * one-sided limit normal), du, dv the chords to the neighbouring corners' limit points ln
   * (next) and lp (previous) projected onto its tangent plane; where nrm is zero, du × dv.
   */
  private cornerSample(lk: number, ln: number, lp: number, k: number, nrm: number[], scale: number, out: Float64Array): void {
    for (let c = 0; c < 3; c++) {
      const a = this.point(ln, c) - this.point(lk, c);
      const b = this.point(lp, c) - this.point(lk, c);
      // Corner 0: next is +u, prev is +v; corner 1: next is +v, prev is −u; and so on around.
      out[3 + c] = scale * (k === 0 ? a : k === 1 ? -b : k === 2 ? -a : b);
      out[6 + c] = scale * (k === 0 ? b : k === 1 ? a : k === 2 ? -b : -a);
      out[c] = this.point(lk, c);
    }
    const N = this.cornerNormals.fill(0);
    for (let c = 0; c < 3; c++) N[c] = nrm[c]!;
    blendNormals(N, [1, 0, 0, 0], out);
  }
}

/** A ring as one sector's thread sees it: valence, blocks, first point id, block size, first extra point, the sector and its neighbours. */
interface RingView {
  n: number;
  blocks: number;
  first: number;
  size: number;
  extra: number;
  i: number;
  im: number;
  ip: number;
  ip2: number;
}

/** How evaluate() evaluates a sample once it has found its cell (evaluate.wgsl's FORM_*). */
enum Form {
  None = 0,
  /** 16 points: a stored patch (curve weights with its sharpness) or a ring block's regular patch. */
  Patch = 1,
  /** Bilinear between four limit points (an inner cell without a Gregory patch). */
  Inner = 2,
  /** Exactly on a cell corner: its limit point and the chords to its neighbours'. */
  Corner = 3,
  /** 20 points: the innermost cell's Gregory patch (OpenSubdiv's end cap; eval/gregory.ts). */
  Gregory = 4,
}

function cross(a: number[], b: number[]): number[] {
  return [a[1]! * b[2]! - a[2]! * b[1]!, a[2]! * b[0]! - a[0]! * b[2]!, a[0]! * b[1]! - a[1]! * b[0]!];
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

/**
 * Unit cross product of the tangents T[0..2] and T[3..5] into N[at..at+2]; zero where they are
 * degenerate: one shorter than TANGENT_RATIO times the other (a tangent that vanishes, as
 * OpenSubdiv's do at interior valence-2 vertices, is rounding noise — in float32 on the GPU
 * about 1e-7 of the positions, 1e-3 of a level-10 tangent), or parallel to within the sine
 * TANGENT_SIN (OpenSubdiv's normal is degenerate there too). Genuine tangent pairs are far from
 * both: the two edges of one face at one vertex.
 */
export function unitCross(T: ArrayLike<number>, N: Float64Array, at: number): void {
  const x = T[1]! * T[5]! - T[2]! * T[4]!;
  const y = T[2]! * T[3]! - T[0]! * T[5]!;
  const z = T[0]! * T[4]! - T[1]! * T[3]!;
  const len = Math.hypot(x, y, z);
  const la = Math.hypot(T[0]!, T[1]!, T[2]!);
  const lb = Math.hypot(T[3]!, T[4]!, T[5]!);
  const ok = len > TANGENT_SIN * la * lb && Math.min(la, lb) > TANGENT_RATIO * Math.max(la, lb);
  N[at] = ok ? x / len : 0;
  N[at + 1] = ok ? y / len : 0;
  N[at + 2] = ok ? z / len : 0;
}

/** Tangents closer to parallel than this sine give no corner normal (evaluate.wgsl TANGENT_SIN). */
export const TANGENT_SIN = 1e-3;
/**
 * How far toward the ptex face's centre (a fraction of the way) the normal of a corner whose
 * tangents vanish is taken (evaluate.wgsl VANISHING_STEP): 1/64 of the face from the corner, at
 * a level whose float32 points resolve the tangents — a level-10 cell's do not, beside a
 * vanishing derivative (2.8° between GPU and CPU on catmark_gregory_test8 with the cell's other
 * corners' normals instead).
 */
export const VANISHING_STEP = 1 / 32;
/** A tangent shorter than this times the other gives no corner normal (evaluate.wgsl TANGENT_RATIO). */
export const TANGENT_RATIO = 1e-2;

/**
 * out's normal (9..11) = the normalised blend Σ w_k N_k of the corner normals in N (zero ones
 * are left out), and du (3..5), dv (6..8) projected onto its tangent plane; where the blend
 * vanishes, Σ N_k; where that does too, du × dv as it is (evaluate.wgsl's blendNormals step for step).
 */
export function blendNormals(N: Float64Array, w: ArrayLike<number>, out: Float64Array): void {
  let x = 0;
  let y = 0;
  let z = 0;
  for (let k = 0; k < 4; k++) {
    x += w[k]! * N[3 * k]!;
    y += w[k]! * N[3 * k + 1]!;
    z += w[k]! * N[3 * k + 2]!;
  }
  let len = Math.hypot(x, y, z);
  if (!(len > 0)) {
    // On a corner without a normal (weight 1 there, 0 elsewhere): the mean of the cell's other
    // corners' normals, the surface's from inside the cell (its chords are near parallel there).
    for (let k = 0; k < 4; k++) {
      x += N[3 * k]!;
      y += N[3 * k + 1]!;
      z += N[3 * k + 2]!;
    }
    len = Math.hypot(x, y, z);
  }
  if (!(len > 0)) {
    normalFromDerivatives(out);
    return;
  }
  x /= len;
  y /= len;
  z /= len;
  for (const d of [3, 6]) {
    const p = out[d]! * x + out[d + 1]! * y + out[d + 2]! * z;
    out[d] = out[d]! - p * x;
    out[d + 1] = out[d + 1]! - p * y;
    out[d + 2] = out[d + 2]! - p * z;
  }
  out[9] = x;
  out[10] = y;
  out[11] = z;
}

/**
 * The Gregory patch of sector j's innermost cell of a smooth ring of valence n (see
 * DescentEvaluator.ringGregory; ring.wgsl `ringGregory`, and the CPU ring pass, src/cpu/rings.ts,
 * call it too): V(a, b) and U(a, b) are the point ids of lattice point (a, b) of sector j and of
 * sector j + 1 at the last block, `ring` the id of e_0 there (e_m at ring + 12m, f_m at + 3); the
 * 20 points into P from point id `first` on (5 per corner from the EV: P, Ep, Em, Fp, Fm).
 */
export function sectorGregory(
  P: Float64Array,
  n: number,
  j: number,
  V: (a: number, b: number) => number,
  U: (a: number, b: number) => number,
  ring: number,
  first: number,
): void {
  const theta = (2 * Math.PI) / n;
  const cos0 = Math.cos(theta);
  const tc = (tangentCoefficient(n) * 0.5) / (n + 5);
  // The EV's tangent toward e_j: edge m weighs tc (2c(m−j−1) + 4c(m−j) + 2c(m−j+1)) =
  // 4 tc (1 + cos θ) c(m−j), face m tc (c(m−j) + c(m−j+1)), c(k) = cos kθ.
  const edgeScale = 4 * tc * (1 + cos0);
  for (let c = 0; c < 3; c++) {
    const X = (at: (a: number, b: number) => number) => (a: number, b: number) => P[3 * at(a, b) + c]!;
    const pv = X(V);
    const pu = X(U);
    // A regular corner at (a, b) of a view x, toward its next corner d1, its previous d2:
    // [P, Ep, Em, R for Fp, R for Fm] (GregoryConverter's regular points; R as in its face points).
    const regular = (
      x0f: (a: number, b: number) => number,
      a: number,
      b: number,
      ux: number,
      uy: number,
      vx: number,
      vy: number,
    ): number[] => {
      const x = (dx: number, dy: number) => x0f(a + dx, b + dy);
      const x0 = x(0, 0);
      const p = (16 * x0 + 4 * (x(1, 0) + x(-1, 0) + x(0, 1) + x(0, -1)) + x(1, 1) + x(-1, 1) + x(1, -1) + x(-1, -1)) / 36;
      const ep =
        (4 / 9) * x0 + (2 / 9) * x(ux, uy) + (1 / 9) * (x(vx, vy) + x(-vx, -vy)) + (1 / 18) * (x(ux + vx, uy + vy) + x(ux - vx, uy - vy));
      const em =
        (4 / 9) * x0 + (2 / 9) * x(vx, vy) + (1 / 9) * (x(ux, uy) + x(-ux, -uy)) + (1 / 18) * (x(ux + vx, uy + vy) + x(vx - ux, vy - uy));
      const rp = (1 / 9) * (x(vx, vy) - x(-vx, -vy)) + (1 / 18) * (x(ux + vx, uy + vy) - x(ux - vx, uy - vy));
      const rm = (1 / 9) * (x(-ux, -uy) - x(ux, uy)) + (1 / 18) * (x(vx - ux, vy - uy) - x(ux + vx, uy + vy));
      return [p, ep, em, rp, rm];
    };
    const c1 = regular(pv, 1, 0, 0, 1, -1, 0);
    const c2 = regular(pv, 1, 1, -1, 0, 0, -1);
    const c3 = regular(pu, 1, 0, -1, 0, 0, -1);
    // The EV: its limit point, and Ep, Em = P + the tangent weights on offsets from v.
    const v0 = pv(0, 0);
    const e = (m: number) => P[3 * (ring + 12 * (((m % n) + n) % n)) + c]! - v0;
    const f = (m: number) => P[3 * (ring + 12 * (((m % n) + n) % n) + 3) + c]! - v0;
    let se = 0;
    let sf = 0;
    let tp = 0;
    let tm = 0;
    for (let m = 0; m < n; m++) {
      const em = e(m);
      const fm = f(m);
      se += em;
      sf += fm;
      const ca = Math.cos(theta * (m - j));
      const cn = Math.cos(theta * (m - j + 1));
      const cp = Math.cos(theta * (m - j - 1));
      tp += edgeScale * ca * em + tc * (ca + cn) * fm;
      tm += edgeScale * cp * em + tc * (cp + ca) * fm;
    }
    const p0 = v0 + (4 * se + sf) / (n * (n + 5));
    const ep0 = p0 + tp;
    const em0 = p0 + tm;
    const x1 = pv(1, 0);
    const x2 = pv(1, 1);
    const x3 = pv(0, 1);
    // Face points: beside the EV rational (cos0 = cos 2π/n, a regular corner's 0), else Bézier.
    const fp0 = ((3 - 2 * cos0) / 3) * ep0 + ((2 * cos0) / 3) * c1[2]! + (1 / 9) * (e(j + 1) - e(j - 1)) + (1 / 18) * (f(j) - f(j - 1));
    const fm0 = ((3 - 2 * cos0) / 3) * em0 + ((2 * cos0) / 3) * c3[1]! - ((1 / 9) * (e(j + 2) - e(j)) + (1 / 18) * (f(j + 1) - f(j)));
    const fp1 = (4 / 9) * x1 + (2 / 9) * (v0 + x2) + (1 / 9) * x3;
    const fm1 = (cos0 / 3) * c1[0]! + ((3 - cos0) / 3) * c1[2]! - c1[4]!;
    const f2 = (4 / 9) * x2 + (2 / 9) * (x1 + x3) + (1 / 9) * v0;
    const fp3 = (cos0 / 3) * c3[0]! + ((3 - cos0) / 3) * c3[1]! + c3[3]!;
    const fm3 = (4 / 9) * x3 + (2 / 9) * (x2 + v0) + (1 / 9) * x1;
    const pts = [
      p0,
      ep0,
      em0,
      fp0,
      fm0,
      c1[0]!,
      c1[1]!,
      c1[2]!,
      fp1,
      fm1,
      c2[0]!,
      c2[1]!,
      c2[2]!,
      f2,
      f2,
      c3[0]!,
      c3[1]!,
      c3[2]!,
      fp3,
      fm3,
    ];
    for (let k = 0; k < 20; k++) P[3 * (first + k) + c] = pts[k]!;
  }
}
