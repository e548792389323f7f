/**
 * The fast CPU evaluator: the limit surface through the compiled plan the GPU uses
 * (plan/descent.ts), evaluated a block of grid points at a time. Where a ptex face's line
 * region is a stored patch (plan/lineRegions.ts: the plan's regular patches, the descent's, the
 * rings' block patches — what tessellate.wgsl evaluates by lines), its points go by rows: the
 * patch is reduced once per row with the row's v weights into 4 points along the row and 4 of
 * ∂v (`patchLineReduce` in evaluate.wgsl and DescentEvaluator), and each point of the row is
 * then a 4-term sum with its column's u weights. The u weights of a column are the same for
 * every patch without sharpness at the same K and the same place in its ptex face, so they are
 * computed once per (grid size, region) and kept (`smoothColumns`); a sharp patch computes its
 * own per block. Every other point (at an extraordinary vertex, in local regions, in faces
 * deeper than the line regions) is one DescentEvaluator.evaluate, the mirror of evaluatePtex.
 *
 * Same surface as the GPU (float32) to float32 rounding, in float64; the points (the
 * subdivision pass, DescentEvaluator.setCage) are computed once per cage and may live in a
 * SharedArrayBuffer that several threads read (src/cpu/threads.ts). Normals come from
 * normalFromDerivatives, the evaluator's own.
 */
import { bsplineWeights, curveWeights } from '../eval/bspline.js';
import { DescentEvaluator, normalFromDerivatives } from '../eval/descentEval.js';
import { type Descent, gridRingSteps, regionPatch, ringCellSteps } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import { CellKind, NO_LINES, RING_STRIDE } from '../plan/records.js';
import { CORNER_X, CORNER_Y, QUADRANT_CORNER, ringBlockSize, ringPatchLattice, ringSlotAround } from '../plan/sectorRing.js';
import { applyPlanStencils, applyStencilRows } from '../plan/stencils.js';
import { CcError } from '../mesh/errors.js';
import type { AdaptiveFactors } from '../tess/adaptive.js';
import { FastRings } from './rings.js';

/** Where a block of grid points goes: positions and normals (x, y, z per vertex). */
/** Stored patches whose control points FastSurface keeps loaded (a power of two). */
const PATCH_SLOTS = 16;
/** Ring block patches whose control points FastSurface keeps loaded (a power of two). */
const RING_SLOTS = 8;

export interface VertexOutput {
  positions: Float64Array;
  normals: Float64Array;
}

/** Point count of a descent's point buffer (plan points, derived points, ring points): 3 floats each. */
export function descentPointCount(d: Descent): number {
  return d.ringPointBase + d.numRingPoints;
}

export class FastSurface {
  /** The mirror, for the points that go one by one (and the subdivision pass). */
  private readonly mirror: DescentEvaluator;
  readonly points: Float64Array;
  /** The ring iteration of the subdivision pass (its rings can be split between threads: CpuPool). */
  readonly rings: FastRings;
  private readonly sample = new Float64Array(12);
  /**
   * The 16 control points of recently read stored patches (x, y, z each; zero beyond an
   * infinitely sharp line), 48 per slot, patch pid in slot pid mod PATCH_SLOTS (`patchTag`: its
   * pid, −1: none): a face's corners, edges and interior are separate blocks over the same few
   * patches, and each load is 48 scattered reads.
   */
  private readonly patchCache = new Float64Array(48 * PATCH_SLOTS);
  private readonly patchTag = new Int32Array(PATCH_SLOTS).fill(-1);
  /** One row of it reduced: 4 points along it, then 4 of ∂v (x, y, z each). */
  private readonly line = new Float64Array(24);
  /** The same for the current ring block patch (ringPoint), apart: an EV's faces alternate between the two. */
  /**
   * The control points of recently read ring block patches (48 per slot, entry e in slot
   * e mod RING_SLOTS, `ringTag`: its entry, −1: none), apart from the stored patches' (an EV's
   * faces alternate between the two), and each slot's row reduced at `ringLineT` (NaN: none):
   * a block's rows visit the same few block patches (quadrants of the blocks toward the EV)
   * row after row, and each load is 48 scattered reads of ring points.
   */
  private readonly ringCps = new Float64Array(48 * RING_SLOTS);
  private readonly ringLine = new Float64Array(24 * RING_SLOTS);
  private readonly ringTag = new Int32Array(RING_SLOTS).fill(-1);
  private readonly ringLineT = new Float64Array(RING_SLOTS).fill(Number.NaN);
  private readonly lattice = new Int32Array(32);
  private readonly wv = new Float64Array(4);
  private readonly dwv = new Float64Array(4);
  private readonly wu = new Float64Array(4);
  private readonly dwu = new Float64Array(4);
  /** u (v) weights (4) and their derivatives (4) per column (row) of a block, for a sharp patch. */
  private sharpColumns: Float64Array = new Float64Array(8 * 65);
  private sharpRows: Float64Array = new Float64Array(8 * 65);
  /** Smooth B-spline weights per (grid size S, region count nd, region X) at 32·S + 4·nd + X: 8 per column (row) i ∈ [0, S]. */
  private readonly smoothColumns: (Float64Array | undefined)[] = new Array(32 * 1025).fill(undefined);
  /** Per stored patch: 1 where none of its four curve ends is sharp (its weights are the shared smooth tables'). */
  private readonly smoothPatch: Uint8Array;
  /**
   * Ring block patches' point ids, in a flat table filled on first use: a ring cell's entries
   * (4 quadrants per block) from `ringEntryOf[cell]` (−1: none yet), 16 ids each, `ringFilled`
   * once computed. (A map of 16-id arrays cost more to look up than the 48 point loads, and
   * more memory.)
   */
  private ringEntryOf: Int32Array;
  private ringIds = new Int32Array(0);
  private ringFilled = new Uint8Array(0);
  private ringEntries = 0;

  /**
   * `points`: the subdivision pass already run (shared between threads); otherwise it runs
   * here on `cagePositions`.
   */
  constructor(
    readonly plan: Plan,
    readonly descent: Descent,
    cagePositions: Float64Array | null,
    points?: Float64Array,
  ) {
    this.mirror = new DescentEvaluator(plan, descent, null, points);
    // As the GPU evaluates: an irregular corner's du, dv are the short cut's exact limit tangents
    // (evaluate.wgsl has no finest-level pass: float32 does not resolve the derivatives there), so
    // a displaced surface's vector frame here is the GPU's.
    this.mirror.exactCornerDerivatives = false;
    this.ringEntryOf = new Int32Array(descent.cells.length).fill(-1);
    const so = descent.patchSharpnessOffsets;
    const sh = descent.patchSharpnessRows;
    this.smoothPatch = new Uint8Array(so.length);
    for (let pid = 0; pid < so.length; pid++) {
      const o = so[pid]!;
      this.smoothPatch[pid] = sh[o] === 0 && sh[o + 1] === 0 && sh[o + 2] === 0 && sh[o + 3] === 0 ? 1 : 0;
    }
    this.points = this.mirror.points;
    this.rings = new FastRings(descent);
    if (cagePositions) this.setCage(cagePositions);
  }

  /**
   * The stored patch that is region (x, y) of ptex face `ptex`, or −1 — with `descent` and
   * `points` this makes the surface the control nets that tess/factors.ts bounds, so the CPU's
   * adaptive factors are the GPU's (factors from bounds, not from samples).
   */
  regionPatch(ptex: number, x: number, y: number): number {
    return regionPatch(this.plan, this.descent, ptex, x, y);
  }

  /**
   * The subdivision pass for new cage positions, as the mirror's setCage: every plan point from
   * its stencil over the cage, the descent's waves in order, then the ring iteration (FastRings).
   */
  setCage(cagePositions: Float64Array): void {
    this.setPlanPoints(cagePositions);
    this.completeRings();
  }

  /**
   * Block steps every ring holds since the last setPlanPoints (−1: none; Infinity: all — the
   * surface complete). Set by completeRings, or by whoever ran the rings' ranges elsewhere
   * (CpuPool's workers) through `ringsRan`.
   */
  ringSteps = Number.POSITIVE_INFINITY;
  private gridSteps: ((K: number) => number) | null = null;

  /** Ring steps a uniform grid at K reads (gridRingSteps, the GPU's ringStepsFor): deeper blocks are not sampled. */
  uniformRingSteps(K: number): number {
    this.gridSteps ??= gridRingSteps(this.plan, this.descent);
    return this.gridSteps(Math.max(1, K));
  }

  private ringCells: ReturnType<typeof ringCellSteps> | null = null;
  private ptexFace: Int32Array | null = null;

  /**
   * Ring steps an adaptive frame with these factors reads: the most over the ring cells of
   * gridRingSteps' rule for every grid its ptex face is sampled at — the face's factor (its
   * interior), its sides' factors (the edge samples; halved on a triangle's or n-gon's sub-face)
   * and 1 (the corners), each taken as a whole grid (a superset of the samples). Coarse
   * factors near every EV stop the rings well short of their blocks (Big Guy at 0.5 px: 4 of 9).
   */
  adaptiveRingSteps(factors: AdaptiveFactors): number {
    const { plan } = this;
    const cells = (this.ringCells ??= ringCellSteps(plan, this.descent));
    if (!this.ptexFace) {
      const fp = plan.facePtexOffset;
      const pf = new Int32Array(plan.ptexDepth.length);
      for (let f = 0; f < plan.base.numFaces; f++) pf.fill(f, fp[f]!, fp[f + 1]!);
      this.ptexFace = pf;
    }
    const { faceOffsets: fo, faceEdges: fe } = plan.base;
    const kE = factors.edge;
    let most = 0;
    for (let k = 0; k < cells.count; k++) {
      if (most >= cells.most(k)) continue;
      const p = cells.ptex[k]!;
      const f = this.ptexFace[p]!;
      const o = fo[f]!;
      const n = fo[f + 1]! - o;
      const m = factors.face[f]!;
      most = Math.max(most, cells.steps(k, 1));
      if (m > 0) most = Math.max(most, cells.steps(k, m));
      if (n === 4) {
        for (let e = 0; e < 4; e++) most = Math.max(most, cells.steps(k, kE[fe[o + e]!]!));
      } else {
        const c = p - plan.facePtexOffset[f]!;
        most = Math.max(most, cells.steps(k, kE[fe[o + c]!]! / 2), cells.steps(k, kE[fe[o + ((c + n - 1) % n)]!]! / 2));
      }
    }
    return most;
  }

  /** The ring iteration on this thread up to `steps` block steps (default: all), from where it stands. */
  completeRings(steps = Number.POSITIVE_INFINITY): void {
    if (this.ringSteps >= steps) return;
    this.rings.runRings(this.points, 0, this.rings.numRings, Math.max(0, this.ringSteps), steps);
    this.ringsRan(steps);
  }

  /** The rings now hold `steps` block steps (run here or on other threads into the shared points). */
  ringsRan(steps: number): void {
    this.ringSteps = steps;
    this.pointsChanged();
  }

  /**
   * The subdivision pass without its ring iteration: the plan points and the descent's waves.
   * The rings then run by ranges (`rings.runRings`, on any threads) before the surface is read.
   */
  setPlanPoints(cagePositions: Float64Array): void {
    const { plan, descent: d, points: P } = this;
    if (cagePositions.length !== plan.numBaseVertices * 3) {
      throw new CcError('option', `the plan is for ${plan.numBaseVertices} vertices, got positions for ${cagePositions.length / 3}`);
    }
    this.patchTag.fill(-1);
    this.ringTag.fill(-1);
    this.ringSteps = -1;
    applyPlanStencils(plan, cagePositions, P);
    applyStencilRows(d.pointOffsets, d.pointSources, d.pointWeights, P, P, d.numPlanPoints);
  }

  /** The shared points changed under this evaluator (another thread ran setCage): forget what it loaded from them. */
  pointsChanged(): void {
    this.patchTag.fill(-1);
    this.ringTag.fill(-1);
  }

  /**
   * The limit surface at (ptex, u, v) into out (position, ∂u, ∂v, normal), as
   * DescentEvaluator.evaluate: false where the face has no surface. For the adaptive factor
   * pass and other scattered samples; grids go through `block`.
   */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    const d = this.descent;
    const L = d.lineRegions[2 * ptex]!;
    const lines = L !== NO_LINES;
    const depth = lines ? L : this.plan.ptexDepth[ptex]!;
    const n = 1 << depth;
    const x = Math.min(n - 1, Math.floor(u * n));
    const y = Math.min(n - 1, Math.floor(v * n));
    const e = this.regionPatchEntry(ptex, lines, depth, x, y);
    // No stored patch: a ring cell's regular patches as the tessellation evaluates them (pointBlock), else the mirror.
    if (e < 0) return this.ringPoint(ptex, u, v, out) || this.mirror.evaluate(ptex, u, v, out);
    const pid = e >> 1;
    const nd = n >> (e & 1);
    const sh = d.patchSharpnessRows;
    const so = d.patchSharpnessOffsets[pid]!;
    weights(u * nd - (x >> (e & 1)), sh[so]!, sh[so + 1]!, this.wu, this.dwu);
    weights(v * nd - (y >> (e & 1)), sh[so + 2]!, sh[so + 3]!, this.wv, this.dwv);
    this.reduceRow(this.patchCache, this.loadPatch(pid), this.line, this.wv, this.dwv);
    this.lineSample(this.line, this.wu, 0, this.dwu, 0, nd, out);
    return true;
  }

  /**
   * Grid points (i/S, j/S) of ptex face `ptex` for i ∈ [i0, i1], j ∈ [j0, j1] (inclusive; empty
   * ranges write nothing) into output vertex base + di·i + dj·j.
   */
  block(
    ptex: number,
    S: number,
    i0: number,
    i1: number,
    j0: number,
    j1: number,
    base: number,
    di: number,
    dj: number,
    out: VertexOutput,
  ): void {
    if (i0 > i1 || j0 > j1) return;
    const d = this.descent;
    const L = d.lineRegions[2 * ptex]!;
    const lines = L !== NO_LINES;
    const depth = lines ? L : this.plan.ptexDepth[ptex]!;
    const n = 1 << depth;
    // Index i lies in region ⌊i·n/S⌋ (the last one for i = S): only the regions the ranges reach.
    const x0 = regionOf(i0, n, S);
    const x1 = regionOf(i1, n, S);
    for (let y = regionOf(j0, n, S), y1 = regionOf(j1, n, S); y <= y1; y++) {
      // Rows of region y: the first index ⌈y·S/n⌉ (regionFirst in tessellate.wgsl) to the next's − 1, S in the last.
      const ja = Math.max(j0, regionFirst(y, depth, S));
      const jb = Math.min(j1, y === n - 1 ? S : regionFirst(y + 1, depth, S) - 1);
      if (ja > jb) continue;
      for (let x = x0; x <= x1; x++) {
        const ia = Math.max(i0, regionFirst(x, depth, S));
        const ib = Math.min(i1, x === n - 1 ? S : regionFirst(x + 1, depth, S) - 1);
        if (ia > ib) continue;
        const e = this.regionPatchEntry(ptex, lines, depth, x, y);
        if (e >= 0) this.patchBlock(e >> 1, n >> (e & 1), x >> (e & 1), y >> (e & 1), S, ia, ib, ja, jb, base, di, dj, out);
        else this.pointBlock(ptex, S, ia, ib, ja, jb, base, di, dj, out);
      }
    }
  }

  /** The stored patch of region (x, y) at `depth` as a line entry ((pid << 1) | shift), or −1: point by point. */
  private regionPatchEntry(ptex: number, lines: boolean, depth: number, x: number, y: number): number {
    const d = this.descent;
    if (lines) return d.lineEntries[d.lineRegions[2 * ptex + 1]! + y * (1 << depth) + x]!;
    const c = d.regionCell[this.plan.ptexRegionOffset[ptex]! + y * (1 << depth) + x]!;
    return c >= 0 && d.cells[c] === CellKind.Patch ? d.cells[c + 1]! << 1 : -1;
  }

  private pointBlock(
    ptex: number,
    S: number,
    ia: number,
    ib: number,
    ja: number,
    jb: number,
    base: number,
    di: number,
    dj: number,
    out: VertexOutput,
  ): void {
    const s = this.sample;
    const { positions: P, normals: N } = out;
    for (let j = ja; j <= jb; j++) {
      for (let i = ia; i <= ib; i++) {
        if (!this.ringPoint(ptex, i / S, j / S, s, true)) this.mirror.evaluate(ptex, i / S, j / S, s);
        const o = 3 * (base + di * i + dj * j);
        P[o] = s[0]!;
        P[o + 1] = s[1]!;
        P[o + 2] = s[2]!;
        N[o] = s[9]!;
        N[o + 1] = s[10]!;
        N[o + 2] = s[11]!;
      }
    }
  }

  /**
   * A point of a region whose root cell is a ring cell, where the ring walk (evaluatePtex,
   * DescentEvaluator.evaluate: halve toward the EV until the sample leaves its quadrant) ends on
   * a regular patch of a ring block: that patch, its 16 point ids kept per (cell, block,
   * quadrant). False — the mirror takes it — on the EV itself (the corner short cut) and in the
   * last block (bilinear between limit points), or for any other cell.
   */
  private ringPoint(ptex: number, u: number, v: number, out: Float64Array, splits = false): boolean {
    const { plan, descent: d } = this;
    const depth = plan.ptexDepth[ptex]!;
    const n = 1 << depth;
    const x = Math.min(n - 1, Math.floor(u * n));
    const y = Math.min(n - 1, Math.floor(v * n));
    let c = d.regionCell[plan.ptexRegionOffset[ptex]! + y * n + x]!;
    let s = u * n - x;
    let t = v * n - y;
    let scale = n;
    if (splits) {
      // A region split deeper than its line regions (Imrod: most of the points the mirror took):
      // down its split cells as evaluateCells goes, to a stored patch or a ring cell; the mirror
      // keeps the corner short cut (a sample on an irregular corner with an exact limit).
      const cells = d.cells;
      for (let level = 0; c >= 0 && cells[c] === CellKind.Split && level < 32; level++) {
        const mask = cells[c + 5]!;
        if (mask !== 0 && (s === 0 || s === 1) && (t === 0 || t === 1)) {
          const k = s === 0 ? (t === 0 ? 0 : 3) : t === 0 ? 1 : 2;
          if ((mask >> k) & 1) return false;
        }
        const qx = s < 0.5 ? 0 : 1;
        const qy = t < 0.5 ? 0 : 1;
        c = cells[c + 1 + qy * 2 + qx]!;
        s = 2 * s - qx;
        t = 2 * t - qy;
        scale *= 2;
      }
      if (c >= 0 && cells[c] === CellKind.Patch) {
        // The stored patch at the cell's own coordinates, as evaluate's line-region patches.
        const pid = cells[c + 1]!;
        const sh = d.patchSharpnessRows;
        const so = d.patchSharpnessOffsets[pid]!;
        weights(s, sh[so]!, sh[so + 1]!, this.wu, this.dwu);
        weights(t, sh[so + 2]!, sh[so + 3]!, this.wv, this.dwv);
        this.reduceRow(this.patchCache, this.loadPatch(pid), this.line, this.wv, this.dwv);
        this.lineSample(this.line, this.wu, 0, this.dwu, 0, scale, out);
        return true;
      }
    }
    if (c < 0 || d.cells[c] !== CellKind.Ring) return false;
    const k0 = d.cells[c + 3]!;
    const R = RING_STRIDE * d.cells[c + 1]!;
    const blocks = d.rings[R + 2]!;
    if (s === CORNER_X[k0] && t === CORNER_Y[k0]) return false;
    let block = 0;
    let q = 0;
    for (; ; block++) {
      if (block === blocks - 1) return false;
      const qx = s < 0.5 ? 0 : 1;
      const qy = t < 0.5 ? 0 : 1;
      s = 2 * s - qx;
      t = 2 * t - qy;
      scale *= 2;
      q = qy * 2 + qx;
      if (QUADRANT_CORNER[q] !== k0) break;
    }
    let entry = this.ringEntryOf[c]!;
    if (entry < 0) entry = this.newRingEntries(c, blocks);
    entry += 4 * block + q;
    // The points that end on the same block patch share its points and, at the same t, its reduced row.
    const slot = entry & (RING_SLOTS - 1);
    if (this.ringTag[slot] !== entry) this.loadRing(entry, slot, c, block, q, k0, R);
    bsplineWeights(s, this.wu, this.dwu);
    if (t !== this.ringLineT[slot]) {
      bsplineWeights(t, this.wv, this.dwv);
      this.reduceRow(this.ringCps, 48 * slot, this.ringLine, this.wv, this.dwv, 24 * slot);
      this.ringLineT[slot] = t;
    }
    this.lineSample(this.ringLine, this.wu, 0, this.dwu, 0, scale, out, 24 * slot);
    return true;
  }

  /** Ring block patch `entry` (cell c, block, quadrant q) into ring slot `slot`: its 16 point ids, kept per entry. */
  private loadRing(entry: number, slot: number, c: number, block: number, q: number, k0: number, R: number): void {
    if (!this.ringFilled[entry]) {
      const d = this.descent;
      const ringN = d.rings[R]!;
      const i = d.cells[c + 2]!;
      const im = i === 0 ? ringN - 1 : i - 1;
      const ip = i + 1 === ringN ? 0 : i + 1;
      const ip2 = ip + 1 === ringN ? 0 : ip + 1;
      const first = d.ringPointBase + d.rings[R + 4]! + (block + 1) * ringBlockSize(ringN);
      const L = this.lattice;
      ringPatchLattice(k0, q & 1, q >> 1, L);
      for (let g = 0; g < 16; g++) this.ringIds[16 * entry + g] = first + ringSlotAround(i, im, ip, ip2, L[2 * g]!, L[2 * g + 1]!);
      this.ringFilled[entry] = 1;
    }
    this.loadPoints(this.ringIds, 16 * entry, this.ringCps, 48 * slot);
    this.ringTag[slot] = entry;
    this.ringLineT[slot] = Number.NaN;
  }

  /** Table entries for ring cell c's `blocks` blocks × 4 quadrants (the table doubles when full): the first entry. */
  private newRingEntries(c: number, blocks: number): number {
    const first = this.ringEntries;
    const need = first + 4 * blocks;
    if (need > this.ringFilled.length) {
      const size = Math.max(need, 2 * this.ringFilled.length, 1024);
      const ids = new Int32Array(16 * size);
      ids.set(this.ringIds);
      this.ringIds = ids;
      const filled = new Uint8Array(size);
      filled.set(this.ringFilled);
      this.ringFilled = filled;
    }
    this.ringEntries = need;
    this.ringEntryOf[c] = first;
    return first;
  }

  /** Patch pid's control points in `patchCache` (loaded unless its slot holds them): their offset there. */
  private loadPatch(pid: number): number {
    const slot = pid & (PATCH_SLOTS - 1);
    if (this.patchTag[slot] !== pid) {
      this.loadPoints(this.descent.patchPoints, 16 * pid, this.patchCache, 48 * slot);
      this.patchTag[slot] = pid;
    }
    return 48 * slot;
  }

  /** 16 point ids ids[at..at+15] into q[qAt..qAt+47] (zero where the id is −1). */
  private loadPoints(ids: Int32Array, at: number, q: Float64Array, qAt = 0): void {
    const P = this.points;
    for (let g = 0; g < 16; g++) {
      const p = ids[at + g]!;
      const o = qAt + 3 * g;
      if (p < 0) {
        q[o] = q[o + 1] = q[o + 2] = 0;
      } else {
        q[o] = P[3 * p]!;
        q[o + 1] = P[3 * p + 1]!;
        q[o + 2] = P[3 * p + 2]!;
      }
    }
  }

  /** The loaded patch reduced across its rows with weights wv, dwv: `line` = 4 points along u, then 4 of ∂/∂t. */
  private reduceRow(q: Float64Array, qAt: number, l: Float64Array, wv: Float64Array, dwv: Float64Array, lAt = 0): void {
    const w0 = wv[0]!;
    const w1 = wv[1]!;
    const w2 = wv[2]!;
    const w3 = wv[3]!;
    const d0 = dwv[0]!;
    const d1 = dwv[1]!;
    const d2 = dwv[2]!;
    const d3 = dwv[3]!;
    for (let k = 0; k < 12; k++) {
      // k = 3a + c: point a of the row, coordinate c; grid row b at 12b + k.
      const p0 = q[qAt + k]!;
      const p1 = q[qAt + 12 + k]!;
      const p2 = q[qAt + 24 + k]!;
      const p3 = q[qAt + 36 + k]!;
      l[lAt + k] = w0 * p0 + w1 * p1 + w2 * p2 + w3 * p3;
      l[lAt + 12 + k] = d0 * p0 + d1 * p1 + d2 * p2 + d3 * p3;
    }
  }

  /** One point of the reduced row: column weights w[at..at+3], dw[dAt..dAt+3]; derivatives times `scale`. */
  private lineSample(
    l: Float64Array,
    w: Float64Array,
    at: number,
    dw: Float64Array,
    dAt: number,
    scale: number,
    s: Float64Array,
    lAt = 0,
  ): void {
    const a0 = w[at]!;
    const a1 = w[at + 1]!;
    const a2 = w[at + 2]!;
    const a3 = w[at + 3]!;
    const b0 = dw[dAt]!;
    const b1 = dw[dAt + 1]!;
    const b2 = dw[dAt + 2]!;
    const b3 = dw[dAt + 3]!;
    for (let c = 0; c < 3; c++) {
      const q0 = l[lAt + c]!;
      const q1 = l[lAt + 3 + c]!;
      const q2 = l[lAt + 6 + c]!;
      const q3 = l[lAt + 9 + c]!;
      s[c] = a0 * q0 + a1 * q1 + a2 * q2 + a3 * q3;
      s[3 + c] = scale * (b0 * q0 + b1 * q1 + b2 * q2 + b3 * q3);
      s[6 + c] = scale * (a0 * l[lAt + 12 + c]! + a1 * l[lAt + 15 + c]! + a2 * l[lAt + 18 + c]! + a3 * l[lAt + 21 + c]!);
    }
    // The unit normal du × dv / |du × dv|; where it vanishes, the evaluator's own rule (normalFromDerivatives).
    const nx = s[4]! * s[8]! - s[5]! * s[7]!;
    const ny = s[5]! * s[6]! - s[3]! * s[8]!;
    const nz = s[3]! * s[7]! - s[4]! * s[6]!;
    const len2 = nx * nx + ny * ny + nz * nz;
    if (len2 > 1e-200) {
      const k = 1 / Math.sqrt(len2);
      s[9] = nx * k;
      s[10] = ny * k;
      s[11] = nz * k;
    } else normalFromDerivatives(s);
  }

  /**
   * The points of columns [ia, ib] × rows [ja, jb] (grid size S) on patch pid, whose domain is
   * region (X, Y) of nd × nd in the ptex face. The patch is reduced along the block's longer
   * side: by rows (each row's 4 points along u and 4 of ∂v, then a 4-term sum per point) when
   * it has at least as many columns as rows, else by columns (each column's 4 points along v and
   * 4 of ∂u) — an adaptive frame's blocks are short (a vertical edge's samples are one per row),
   * and a reduction costs 96 multiply-adds against 36 per point.
   */
  private patchBlock(
    pid: number,
    nd: number,
    X: number,
    Y: number,
    S: number,
    ia: number,
    ib: number,
    ja: number,
    jb: number,
    base: number,
    di: number,
    dj: number,
    out: VertexOutput,
  ): void {
    // Weights: 8 per column (row) — 4 of B, 4 of B' — at 8i (smooth, shared per (S, nd, X)) or 8(i − ia) (sharp, this block's).
    let cols: Float64Array;
    let rows: Float64Array;
    let firstCol = 0;
    let firstRow = 0;
    if (this.smoothPatch[pid] === 1) {
      cols = this.smoothTable(S, nd, X);
      rows = this.smoothTable(S, nd, Y);
    } else {
      const sh = this.descent.patchSharpnessRows;
      const so = this.descent.patchSharpnessOffsets[pid]!;
      const su0 = sh[so]!;
      const su1 = sh[so + 1]!;
      const sv0 = sh[so + 2]!;
      const sv1 = sh[so + 3]!;
      if (su0 === 0 && su1 === 0) cols = this.smoothTable(S, nd, X);
      else {
        cols = this.sharpColumns = sharpTable(this.sharpColumns, S, nd, X, ia, ib, su0, su1, this.wu, this.dwu);
        firstCol = ia;
      }
      if (sv0 === 0 && sv1 === 0) rows = this.smoothTable(S, nd, Y);
      else {
        rows = this.sharpRows = sharpTable(this.sharpRows, S, nd, Y, ja, jb, sv0, sv1, this.wv, this.dwv);
        firstRow = ja;
      }
    }
    const q = this.loadPatch(pid);
    // One point (most of an adaptive frame's blocks: a corner, a short edge's sample, a small
    // interior's point in each region): the same sums in registers, without the reduced row.
    if (
      ia === ib &&
      ja === jb &&
      onePoint(this.patchCache, q, cols, 8 * (ia - firstCol), rows, 8 * (ja - firstRow), nd, 3 * (base + di * ia + dj * ja), out)
    )
      return;
    if (ib - ia >= jb - ja) {
      for (let j = ja; j <= jb; j++) {
        reduceRows(this.patchCache, q, this.line, rows, 8 * (j - firstRow));
        this.rowSamples(cols, firstCol, ia, ib, nd, base + dj * j, di, out);
      }
    } else {
      for (let i = ia; i <= ib; i++) {
        reduceColumns(this.patchCache, q, this.line, cols, 8 * (i - firstCol));
        this.columnSamples(rows, firstRow, ja, jb, nd, base + di * i, dj, out);
      }
    }
  }

  /**
   * The points j ∈ [ja, jb] of the reduced column (`line`: 4 points along v, then 4 of ∂u) with
   * row weights rows[8(j − first)..] into output vertex colBase + dj·j: rowSamples transposed.
   */
  private columnSamples(
    rows: Float64Array,
    first: number,
    ja: number,
    jb: number,
    scale: number,
    colBase: number,
    dj: number,
    out: VertexOutput,
  ): void {
    const l = this.line;
    const { positions: P, normals: N } = out;
    const x0 = l[0]!,
      y0 = l[1]!,
      z0 = l[2]!,
      x1 = l[3]!,
      y1 = l[4]!,
      z1 = l[5]!;
    const x2 = l[6]!,
      y2 = l[7]!,
      z2 = l[8]!,
      x3 = l[9]!,
      y3 = l[10]!,
      z3 = l[11]!;
    const ux0 = l[12]!,
      uy0 = l[13]!,
      uz0 = l[14]!,
      ux1 = l[15]!,
      uy1 = l[16]!,
      uz1 = l[17]!;
    const ux2 = l[18]!,
      uy2 = l[19]!,
      uz2 = l[20]!,
      ux3 = l[21]!,
      uy3 = l[22]!,
      uz3 = l[23]!;
    for (let j = ja; j <= jb; j++) {
      const at = 8 * (j - first);
      const a0 = rows[at]!,
        a1 = rows[at + 1]!,
        a2 = rows[at + 2]!,
        a3 = rows[at + 3]!;
      const b0 = rows[at + 4]!,
        b1 = rows[at + 5]!,
        b2 = rows[at + 6]!,
        b3 = rows[at + 7]!;
      const ux = scale * (a0 * ux0 + a1 * ux1 + a2 * ux2 + a3 * ux3);
      const uy = scale * (a0 * uy0 + a1 * uy1 + a2 * uy2 + a3 * uy3);
      const uz = scale * (a0 * uz0 + a1 * uz1 + a2 * uz2 + a3 * uz3);
      const wx = scale * (b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3);
      const wy = scale * (b0 * y0 + b1 * y1 + b2 * y2 + b3 * y3);
      const wz = scale * (b0 * z0 + b1 * z1 + b2 * z2 + b3 * z3);
      const o = 3 * (colBase + dj * j);
      P[o] = a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3;
      P[o + 1] = a0 * y0 + a1 * y1 + a2 * y2 + a3 * y3;
      P[o + 2] = a0 * z0 + a1 * z1 + a2 * z2 + a3 * z3;
      const nx = uy * wz - uz * wy;
      const ny = uz * wx - ux * wz;
      const nz = ux * wy - uy * wx;
      const len2 = nx * nx + ny * ny + nz * nz;
      if (len2 > 1e-200) {
        const k = 1 / Math.sqrt(len2);
        N[o] = nx * k;
        N[o + 1] = ny * k;
        N[o + 2] = nz * k;
      } else {
        // A degenerate normal: the evaluator's own rule on the full sample.
        const s = this.sample;
        s[3] = ux;
        s[4] = uy;
        s[5] = uz;
        s[6] = wx;
        s[7] = wy;
        s[8] = wz;
        normalFromDerivatives(s);
        N[o] = s[9]!;
        N[o + 1] = s[10]!;
        N[o + 2] = s[11]!;
      }
    }
  }

  /**
   * The points i ∈ [ia, ib] of the reduced row (`line`) with column weights cols[8(i − first)..]
   * into output vertex rowBase + di·i: lineSample's arithmetic, term for term (the same bits),
   * with the row in locals and the results written straight to the output.
   */
  private rowSamples(
    cols: Float64Array,
    first: number,
    ia: number,
    ib: number,
    scale: number,
    rowBase: number,
    di: number,
    out: VertexOutput,
  ): void {
    const l = this.line;
    const { positions: P, normals: N } = out;
    const x0 = l[0]!,
      y0 = l[1]!,
      z0 = l[2]!,
      x1 = l[3]!,
      y1 = l[4]!,
      z1 = l[5]!;
    const x2 = l[6]!,
      y2 = l[7]!,
      z2 = l[8]!,
      x3 = l[9]!,
      y3 = l[10]!,
      z3 = l[11]!;
    const vx0 = l[12]!,
      vy0 = l[13]!,
      vz0 = l[14]!,
      vx1 = l[15]!,
      vy1 = l[16]!,
      vz1 = l[17]!;
    const vx2 = l[18]!,
      vy2 = l[19]!,
      vz2 = l[20]!,
      vx3 = l[21]!,
      vy3 = l[22]!,
      vz3 = l[23]!;
    for (let i = ia; i <= ib; i++) {
      const at = 8 * (i - first);
      const a0 = cols[at]!,
        a1 = cols[at + 1]!,
        a2 = cols[at + 2]!,
        a3 = cols[at + 3]!;
      const b0 = cols[at + 4]!,
        b1 = cols[at + 5]!,
        b2 = cols[at + 6]!,
        b3 = cols[at + 7]!;
      const ux = scale * (b0 * x0 + b1 * x1 + b2 * x2 + b3 * x3);
      const uy = scale * (b0 * y0 + b1 * y1 + b2 * y2 + b3 * y3);
      const uz = scale * (b0 * z0 + b1 * z1 + b2 * z2 + b3 * z3);
      const wx = scale * (a0 * vx0 + a1 * vx1 + a2 * vx2 + a3 * vx3);
      const wy = scale * (a0 * vy0 + a1 * vy1 + a2 * vy2 + a3 * vy3);
      const wz = scale * (a0 * vz0 + a1 * vz1 + a2 * vz2 + a3 * vz3);
      const o = 3 * (rowBase + di * i);
      P[o] = a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3;
      P[o + 1] = a0 * y0 + a1 * y1 + a2 * y2 + a3 * y3;
      P[o + 2] = a0 * z0 + a1 * z1 + a2 * z2 + a3 * z3;
      const nx = uy * wz - uz * wy;
      const ny = uz * wx - ux * wz;
      const nz = ux * wy - uy * wx;
      const len2 = nx * nx + ny * ny + nz * nz;
      if (len2 > 1e-200) {
        const k = 1 / Math.sqrt(len2);
        N[o] = nx * k;
        N[o + 1] = ny * k;
        N[o + 2] = nz * k;
      } else {
        // A degenerate normal: the evaluator's own rule on the full sample.
        const s = this.sample;
        this.lineSample(l, cols, at, cols, at + 4, scale, s);
        N[o] = s[9]!;
        N[o + 1] = s[10]!;
        N[o + 2] = s[11]!;
      }
    }
  }

  /** Smooth B-spline weights of the columns (rows) i ∈ [0, S] that fall in region X of nd (others unset): 8 per column. */
  private smoothTable(S: number, nd: number, X: number): Float64Array {
    // nd ∈ {1, 2, 4}, X < nd: nd·4 + X is unique below 32.
    const key = 32 * S + nd * 4 + X;
    let t = this.smoothColumns[key];
    if (t === undefined) {
      t = new Float64Array(8 * (S + 1));
      const first = regionFirst(X, 31 - Math.clz32(nd), S);
      const last = X === nd - 1 ? S : regionFirst(X + 1, 31 - Math.clz32(nd), S) - 1;
      // The columns of region X of nd are those of its line regions (2X, 2X + 1 of 2nd when the patch spans two).
      for (let i = first; i <= last; i++) {
        bsplineWeights((i / S) * nd - X, this.wu, this.dwu);
        for (let k = 0; k < 4; k++) {
          t[8 * i + k] = this.wu[k]!;
          t[8 * i + 4 + k] = this.dwu[k]!;
        }
      }
      this.smoothColumns[key] = t;
    }
    return t;
  }
}

/** The region (of n) that grid index i (of 0..S) lies in: the last x with regionFirst(x) ≤ i. */
function regionOf(i: number, n: number, S: number): number {
  return Math.min(n - 1, Math.floor((i * n) / S));
}

/** The first grid index (of 0..S) in region x of n = 2^depth along one direction: ⌈x·S/n⌉ (tessellate.wgsl regionFirst), by a shift. */
function regionFirst(x: number, depth: number, S: number): number {
  return (x * S + (1 << depth) - 1) >> depth;
}

/**
 * Weights of a sharp curve (curveWeights) at the columns (rows) i ∈ [ia, ib] of region X of nd,
 * grid size S: 8 per column at 8(i − ia), in `t` or a larger array (returned).
 */
function sharpTable(
  t: Float64Array,
  S: number,
  nd: number,
  X: number,
  ia: number,
  ib: number,
  s1: number,
  s2: number,
  w: Float64Array,
  dw: Float64Array,
): Float64Array {
  if (t.length < 8 * (ib - ia + 1)) t = new Float64Array(8 * (ib - ia + 1));
  for (let i = ia; i <= ib; i++) {
    curveWeights((i / S) * nd - X, s1, s2, w, dw);
    for (let k = 0; k < 4; k++) {
      t[8 * (i - ia) + k] = w[k]!;
      t[8 * (i - ia) + 4 + k] = dw[k]!;
    }
  }
  return t;
}

/**
 * A patch's 16 control points q (x, y, z at qAt + 12b + 3a: row b, column a) reduced across its
 * rows with the weights w[at..at+3] and derivatives w[at+4..at+7]: `l` = 4 points along u (at
 * 3a), then 4 of the v derivative (at 12 + 3a) — reduceRow's sums, term for term.
 */
function reduceRows(q: Float64Array, qAt: number, l: Float64Array, w: Float64Array, at: number): void {
  const w0 = w[at]!;
  const w1 = w[at + 1]!;
  const w2 = w[at + 2]!;
  const w3 = w[at + 3]!;
  const d0 = w[at + 4]!;
  const d1 = w[at + 5]!;
  const d2 = w[at + 6]!;
  const d3 = w[at + 7]!;
  for (let k = 0; k < 12; k++) {
    const p0 = q[qAt + k]!;
    const p1 = q[qAt + 12 + k]!;
    const p2 = q[qAt + 24 + k]!;
    const p3 = q[qAt + 36 + k]!;
    l[k] = w0 * p0 + w1 * p1 + w2 * p2 + w3 * p3;
    l[12 + k] = d0 * p0 + d1 * p1 + d2 * p2 + d3 * p3;
  }
}

/**
 * One grid point of a patch (control points q at qAt, column weights cols[ca..ca+7], row weights
 * rows[ra..ra+7]) into output offset o: reduceRows then rowSamples' sums, term for term (the
 * same bits), in registers. False — nothing written — where du × dv vanishes (the caller's
 * general path then applies the evaluator's rule).
 */
function onePoint(
  q: Float64Array,
  qAt: number,
  cols: Float64Array,
  ca: number,
  rows: Float64Array,
  ra: number,
  scale: number,
  o: number,
  out: VertexOutput,
): boolean {
  const w0 = rows[ra]!;
  const w1 = rows[ra + 1]!;
  const w2 = rows[ra + 2]!;
  const w3 = rows[ra + 3]!;
  const d0 = rows[ra + 4]!;
  const d1 = rows[ra + 5]!;
  const d2 = rows[ra + 6]!;
  const d3 = rows[ra + 7]!;
  const a0 = cols[ca]!;
  const a1 = cols[ca + 1]!;
  const a2 = cols[ca + 2]!;
  const a3 = cols[ca + 3]!;
  const b0 = cols[ca + 4]!;
  const b1 = cols[ca + 5]!;
  const b2 = cols[ca + 6]!;
  const b3 = cols[ca + 7]!;
  const P = out.positions;
  let ux = 0;
  let uy = 0;
  let uz = 0;
  let wx = 0;
  let wy = 0;
  let wz = 0;
  for (let c = 0; c < 3; c++) {
    // Column a of the row reduced with the row weights: l_a (position) and m_a (∂v), as reduceRows.
    const k0 = qAt + c;
    const l0 = w0 * q[k0]! + w1 * q[k0 + 12]! + w2 * q[k0 + 24]! + w3 * q[k0 + 36]!;
    const m0 = d0 * q[k0]! + d1 * q[k0 + 12]! + d2 * q[k0 + 24]! + d3 * q[k0 + 36]!;
    const l1 = w0 * q[k0 + 3]! + w1 * q[k0 + 15]! + w2 * q[k0 + 27]! + w3 * q[k0 + 39]!;
    const m1 = d0 * q[k0 + 3]! + d1 * q[k0 + 15]! + d2 * q[k0 + 27]! + d3 * q[k0 + 39]!;
    const l2 = w0 * q[k0 + 6]! + w1 * q[k0 + 18]! + w2 * q[k0 + 30]! + w3 * q[k0 + 42]!;
    const m2 = d0 * q[k0 + 6]! + d1 * q[k0 + 18]! + d2 * q[k0 + 30]! + d3 * q[k0 + 42]!;
    const l3 = w0 * q[k0 + 9]! + w1 * q[k0 + 21]! + w2 * q[k0 + 33]! + w3 * q[k0 + 45]!;
    const m3 = d0 * q[k0 + 9]! + d1 * q[k0 + 21]! + d2 * q[k0 + 33]! + d3 * q[k0 + 45]!;
    const u = scale * (b0 * l0 + b1 * l1 + b2 * l2 + b3 * l3);
    const w = scale * (a0 * m0 + a1 * m1 + a2 * m2 + a3 * m3);
    P[o + c] = a0 * l0 + a1 * l1 + a2 * l2 + a3 * l3;
    if (c === 0) {
      ux = u;
      wx = w;
    } else if (c === 1) {
      uy = u;
      wy = w;
    } else {
      uz = u;
      wz = w;
    }
  }
  const nx = uy * wz - uz * wy;
  const ny = uz * wx - ux * wz;
  const nz = ux * wy - uy * wx;
  const len2 = nx * nx + ny * ny + nz * nz;
  if (!(len2 > 1e-200)) return false;
  const k = 1 / Math.sqrt(len2);
  const N = out.normals;
  N[o] = nx * k;
  N[o + 1] = ny * k;
  N[o + 2] = nz * k;
  return true;
}

/** The same across its columns: `l` = 4 points along v (at 3b), then 4 of the u derivative (at 12 + 3b). */
function reduceColumns(q: Float64Array, qAt: number, l: Float64Array, w: Float64Array, at: number): void {
  const w0 = w[at]!;
  const w1 = w[at + 1]!;
  const w2 = w[at + 2]!;
  const w3 = w[at + 3]!;
  const d0 = w[at + 4]!;
  const d1 = w[at + 5]!;
  const d2 = w[at + 6]!;
  const d3 = w[at + 7]!;
  for (let b = 0; b < 4; b++) {
    for (let c = 0; c < 3; c++) {
      const o = qAt + 12 * b + c;
      const p0 = q[o]!;
      const p1 = q[o + 3]!;
      const p2 = q[o + 6]!;
      const p3 = q[o + 9]!;
      l[3 * b + c] = w0 * p0 + w1 * p1 + w2 * p2 + w3 * p3;
      l[12 + 3 * b + c] = d0 * p0 + d1 * p1 + d2 * p2 + d3 * p3;
    }
  }
}

/** A curve's weights: the uniform B-spline's where both ends are smooth (what curveWeights reduces to there), else curveWeights. */
function weights(t: number, s1: number, s2: number, w: Float64Array, dw: Float64Array): void {
  if (s1 === 0 && s2 === 0) bsplineWeights(t, w, dw);
  else curveWeights(t, s1, s2, w, dw);
}
