/**
 * Stencils: each point of a refined level as a weighted sum of cage vertices, computed once
 * per topology so that deforming the cage costs one sparse product per frame (docs/architecture.md).
 * Built lazily, level by level, from the same masks as the reference refiner, into one
 * growing CSR store (no object per stencil: meshes have millions of them).
 *
 * Shared rows (`shareAbove`): expanded over cage vertices, the stencils near an n-gon are
 * quadratic — the n-gon's face point has n weights, and each of the O(n) level-1 and level-2
 * points around it holds all of them (a 1,000-gon: 10⁶ weights, 14 s to plan). With
 * `shareAbove`, a stencil of more entries than that is not copied into the stencils that use
 * it: they name it as one entry instead (source `numBase + i`, shared row i, `sharedKey`), and
 * it is evaluated once, in an earlier wave (`wave`). Each stencil then holds at most
 * `shareAbove` entries per term of its mask, so the table is linear in face size and valence;
 * smaller stencils are copied as before (cages without large faces or valences are unchanged).
 * (OpenSubdiv's Far::StencilTable expands every stencil over the control vertices, quadratic
 * here too; the per-level subdivision tables of Nießner et al. 2012, which the descent's waves
 * follow, factor every step; this factors only the stencils where it pays.)
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import { StepMasks, farEnd } from '../refine/masks.js';
import type { Level } from '../topology/level.js';
import type { Plan } from './plan.js';

export interface Stencil {
  vertices: Uint32Array;
  weights: Float64Array;
}

/** Stencils of the vertices of `levels[k]` over the vertices of `levels[0]` (and over shared rows, see the file comment). */
export class StencilBuilder {
  /** Per level ≥ 1: stencil id + 1 of each vertex (0 = not built yet). */
  private readonly ids: Int32Array[];
  private readonly masks: StepMasks[];
  // Sized for a small mesh and doubled as needed: the descent makes one builder per local mesh
  // it refines, most of a few dozen vertices (fixed 100 KB buffers were most of its allocations).
  private offsets = new Uint32Array(64);
  private vertices = new Uint32Array(512);
  private weights = new Float64Array(512);
  /** Per stencil: its wave (0: cage vertices only; w: shared rows of waves below w), and its shared-row index + 1 (0: none yet). */
  private waves = new Uint8Array(64);
  private sharedIndex = new Int32Array(64);
  /** Per shared row: its stencil's (level, vertex). */
  private sharedLevel: number[] = [];
  private sharedVertex: number[] = [];
  private count = 0;
  private acc: Float64Array;
  private touched: Uint32Array;
  private mark: Uint8Array;
  private readonly numBase: number;
  /** Stencils of more entries than this are shared rows (Infinity: none, every stencil over cage vertices). */
  private readonly shareAbove: number;

  constructor(
    private readonly levels: Level[],
    options: Pick<SubdivisionOptions, 'creasing' | 'triangles'>,
    { shareAbove = Number.POSITIVE_INFINITY }: { shareAbove?: number } = {},
  ) {
    this.ids = levels.map((l, k) => (k === 0 ? new Int32Array(0) : new Int32Array(l.numVertices)));
    this.masks = levels.slice(1).map((child, i) => new StepMasks(levels[i]!, child, options));
    const n = levels[0]!.numVertices;
    this.numBase = n;
    this.shareAbove = shareAbove;
    this.acc = new Float64Array(n + 16);
    this.touched = new Uint32Array(n + 16);
    this.mark = new Uint8Array(n + 16);
  }

  /** Shared rows named so far (sources numBase + i); a shared row names only rows before it. */
  get numShared(): number {
    return this.sharedLevel.length;
  }

  /** The (level, vertex) of shared row i. */
  sharedKey(i: number): [number, number] {
    return [this.sharedLevel[i]!, this.sharedVertex[i]!];
  }

  /** The wave of (k, v)'s stencil: 0 when it names no shared row, else one past the highest wave it names. */
  wave(k: number, v: number): number {
    return k === 0 ? 0 : this.waves[this.id(k, v)]!;
  }

  /** The stencil of vertex `v` of level `k` (a fresh copy; a source ≥ numBase is shared row source − numBase). */
  get(k: number, v: number): Stencil {
    if (k === 0) return { vertices: Uint32Array.of(v), weights: Float64Array.of(1) };
    const id = this.id(k, v);
    const a = this.offsets[id]!;
    const b = this.offsets[id + 1]!;
    return { vertices: this.vertices.slice(a, b), weights: this.weights.slice(a, b) };
  }

  /** Appends the stencil of (k, v) to `outV`/`outW` (plain arrays, for the plan; sources as in `get`). */
  appendTo(k: number, v: number, outV: { push(x: number): void }, outW: { push(x: number): void }): void {
    if (k === 0) {
      outV.push(v);
      outW.push(1);
      return;
    }
    const id = this.id(k, v);
    for (let i = this.offsets[id]!; i < this.offsets[id + 1]!; i++) {
      outV.push(this.vertices[i]!);
      outW.push(this.weights[i]!);
    }
  }

  private id(k: number, v: number): number {
    const known = this.ids[k]![v]!;
    if (known) return known - 1;
    const parent = this.levels[k - 1]!;
    const nV = parent.numVertices;
    const nF = parent.numFaces;
    // Terms on the parent level, or on face points of this level: (level, vertex, weight).
    const tk: number[] = [];
    const tv: number[] = [];
    const tw: number[] = [];
    const term = (level: number, vertex: number, w: number) => {
      if (w === 0) return;
      tk.push(level);
      tv.push(vertex);
      tw.push(w);
    };
    if (v < nV) {
      const m = this.masks[k - 1]!.vertexMask(v);
      const e0 = parent.vertexEdgeOffsets[v]!;
      const f0 = parent.vertexFaceOffsets[v]!;
      term(k - 1, v, m.vertex);
      if (m.hasEdgeWeights)
        for (let i = 0; i < parent.vertexEdgeOffsets[v + 1]! - e0; i++) term(k - 1, farEnd(parent, v, e0 + i), m.edge[i]!);
      if (m.hasFaceWeights)
        for (let i = 0; i < parent.vertexFaceOffsets[v + 1]! - f0; i++) term(k, nV + parent.vertexFaces[f0 + i]!, m.face[i]!);
    } else if (v < nV + nF) {
      const f = v - nV;
      const o = parent.faceOffsets[f]!;
      const n = parent.faceOffsets[f + 1]! - o;
      for (let i = 0; i < n; i++) term(k - 1, parent.faceVertices[o + i]!, 1 / n);
    } else {
      const e = v - nV - nF;
      const m = this.masks[k - 1]!.edgeMask(e);
      const fw = m.faceWeight;
      term(k - 1, parent.edgeVertices[2 * e]!, m.vertexWeight);
      term(k - 1, parent.edgeVertices[2 * e + 1]!, m.vertexWeight);
      for (let i = parent.edgeFaceOffsets[e]!; i < parent.edgeFaceOffsets[e + 1]!; i++) term(k, nV + parent.edgeFaces[i]!, fw);
    }
    // Resolve the terms' own stencils first: they may need building, and the accumulator is shared.
    const ids = tk.map((level, i) => (level === 0 ? -1 - tv[i]! : this.id(level, tv[i]!)));
    let n = 0;
    let wave = 0;
    const add = (b: number, w: number) => {
      if (!this.mark[b]) {
        this.mark[b] = 1;
        this.touched[n++] = b;
      }
      this.acc[b]! += w;
    };
    ids.forEach((sid, i) => {
      const w = tw[i]!;
      if (sid < 0) add(-1 - sid, w);
      else if (this.offsets[sid + 1]! - this.offsets[sid]! > this.shareAbove) {
        add(this.numBase + this.share(sid, tk[i]!, tv[i]!), w);
        wave = Math.max(wave, this.waves[sid]! + 1);
      } else {
        for (let q = this.offsets[sid]!; q < this.offsets[sid + 1]!; q++) add(this.vertices[q]!, w * this.weights[q]!);
        wave = Math.max(wave, this.waves[sid]!);
      }
    });
    const { acc, touched, mark } = this;
    const idx = touched.slice(0, n).sort();
    const id = this.count++;
    this.reserve(n);
    this.waves[id] = wave;
    let at = this.offsets[id]!;
    for (let i = 0; i < n; i++) {
      const b = idx[i]!;
      this.vertices[at] = b;
      this.weights[at++] = acc[b]!;
      acc[b] = 0;
      mark[b] = 0;
    }
    this.offsets[id + 1] = at;
    this.ids[k]![v] = id + 1;
    return id;
  }

  /** The shared-row index of stencil `sid` (of (k, v)), named on first use; the accumulator grows with the rows. */
  private share(sid: number, k: number, v: number): number {
    const known = this.sharedIndex[sid]!;
    if (known) return known - 1;
    const i = this.sharedLevel.length;
    this.sharedLevel.push(k);
    this.sharedVertex.push(v);
    this.sharedIndex[sid] = i + 1;
    const need = this.numBase + i + 1;
    if (need > this.acc.length) {
      const size = Math.max(need, 2 * this.acc.length);
      const acc = new Float64Array(size);
      acc.set(this.acc);
      this.acc = acc;
      const touched = new Uint32Array(size);
      touched.set(this.touched);
      this.touched = touched;
      const mark = new Uint8Array(size);
      mark.set(this.mark);
      this.mark = mark;
    }
    return i;
  }

  private reserve(entries: number): void {
    if (this.count + 1 >= this.offsets.length) {
      const o = new Uint32Array(this.offsets.length * 2);
      o.set(this.offsets);
      this.offsets = o;
      const w = new Uint8Array(this.offsets.length);
      w.set(this.waves);
      this.waves = w;
      const si = new Int32Array(this.offsets.length);
      si.set(this.sharedIndex);
      this.sharedIndex = si;
    }
    const need = this.offsets[this.count - 1 + 0]! + entries;
    if (need > this.vertices.length) {
      const size = Math.max(need, this.vertices.length * 2);
      const vv = new Uint32Array(size);
      vv.set(this.vertices);
      this.vertices = vv;
      const ww = new Float64Array(size);
      ww.set(this.weights);
      this.weights = ww;
    }
  }
}

/**
 * Applies a CSR table of stencils to 3-vectors: row i writes dst[3·(at + i) ..] = Σ weight ·
 * src[3·source ..]. src may be dst when every row reads only earlier rows (the descent's waves).
 */
export function applyStencilRows(
  offsets: ArrayLike<number>,
  sources: ArrayLike<number>,
  weights: ArrayLike<number>,
  src: Float64Array,
  dst: Float64Array,
  at = 0,
): void {
  for (let i = 0; i < offsets.length - 1; i++) {
    let x = 0;
    let y = 0;
    let z = 0;
    for (let k = offsets[i]!; k < offsets[i + 1]!; k++) {
      const w = weights[k]!;
      const b = 3 * sources[k]!;
      x += w * src[b]!;
      y += w * src[b + 1]!;
      z += w * src[b + 2]!;
    }
    const o = 3 * (at + i);
    dst[o] = x;
    dst[o + 1] = y;
    dst[o + 2] = z;
  }
}

/**
 * The plan's points from the cage (the CPU's subdivision pass): row i writes
 * points[3i ..] = Σ weight · (source < numBase ? cage[3·source ..] : points[3·(source − numBase) ..]),
 * its weights from the shared rows (Plan.stencilWeightOffsets, stencilWeightRows).
 * Rows are in wave order (a row names only points of earlier waves, Plan.pointWaveOffsets), so
 * one pass in row order sees every point it names already written.
 */
export function applyPlanStencils(
  plan: Pick<Plan, 'stencilOffsets' | 'stencilVertices' | 'stencilWeightOffsets' | 'stencilWeightRows' | 'numBaseVertices'>,
  cage: Float64Array,
  points: Float64Array,
): void {
  const { stencilOffsets: offsets, stencilVertices: sources, stencilWeightOffsets: weightAt, stencilWeightRows: weights } = plan;
  const numBase = plan.numBaseVertices;
  for (let i = 0; i < offsets.length - 1; i++) {
    let x = 0;
    let y = 0;
    let z = 0;
    const first = offsets[i]!;
    const w0 = weightAt[i]! - first;
    for (let k = first; k < offsets[i + 1]!; k++) {
      const w = weights[w0 + k]!;
      const s = sources[k]!;
      const src = s < numBase ? cage : points;
      const b = 3 * (s < numBase ? s : s - numBase);
      x += w * src[b]!;
      y += w * src[b + 1]!;
      z += w * src[b + 2]!;
    }
    points[3 * i] = x;
    points[3 * i + 1] = y;
    points[3 * i + 2] = z;
  }
}

/** The plan's weights one per stencil entry, in entry order (the shared rows expanded: for checks and exports). */
export function stencilEntryWeights(plan: Pick<Plan, 'stencilOffsets' | 'stencilWeightOffsets' | 'stencilWeightRows'>): Float64Array {
  const { stencilOffsets: offsets, stencilWeightOffsets: weightAt, stencilWeightRows: rows } = plan;
  const out = new Float64Array(offsets[offsets.length - 1] ?? 0);
  for (let i = 0; i + 1 < offsets.length; i++) {
    const w0 = weightAt[i]! - offsets[i]!;
    for (let k = offsets[i]!; k < offsets[i + 1]!; k++) out[k] = rows[w0 + k]!;
  }
  return out;
}
