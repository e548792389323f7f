/**
 * Stencils: each point of a refined level as a weighted sum of cage vertices, computed once
 * per topology so that deforming the cage costs one sparse product per frame (docs/architecture.md).
 * Built lazily, level by level, from the same masks as the reference refiner, into one
 * growing CSR store (no object per stencil: meshes have millions of them).
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import { StepMasks, farEnd } from '../refine/masks.js';
import type { Level } from '../topology/level.js';

export interface Stencil {
  vertices: Uint32Array;
  weights: Float64Array;
}

/** Stencils of the vertices of `levels[k]` over the vertices of `levels[0]`. */
export class StencilBuilder {
  /** Per level ≥ 1: stencil id + 1 of each vertex (0 = not built yet). */
  private readonly ids: Int32Array[];
  private readonly masks: StepMasks[];
  private offsets = new Uint32Array(1024);
  private vertices = new Uint32Array(8192);
  private weights = new Float64Array(8192);
  private count = 0;
  private readonly acc: Float64Array;
  private readonly touched: Uint32Array;
  private readonly mark: Uint8Array;

  constructor(
    private readonly levels: Level[],
    options: Pick<SubdivisionOptions, 'creasing' | 'triangles'>,
  ) {
    this.ids = levels.map((l, k) => (k === 0 ? new Int32Array(0) : new Int32Array(l.numVertices)));
    this.masks = levels.slice(1).map((child, i) => new StepMasks(levels[i]!, child, options));
    const n = levels[0]!.numVertices;
    this.acc = new Float64Array(n);
    this.touched = new Uint32Array(n);
    this.mark = new Uint8Array(n);
  }

  /** The stencil of vertex `v` of level `k` (a fresh copy). */
  get(k: number, v: number): Stencil {
    if (k === 0) return { vertices: Uint32Array.of(v), weights: Float64Array.of(1) };
    const id = this.id(k, v);
    const a = this.offsets[id]!;
    const b = this.offsets[id + 1]!;
    return { vertices: this.vertices.slice(a, b), weights: this.weights.slice(a, b) };
  }

  /** Appends the stencil of (k, v) to `outV`/`outW` (plain arrays, for the plan). */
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
    const { acc, touched, mark } = this;
    let n = 0;
    const add = (b: number, w: number) => {
      if (!mark[b]) {
        mark[b] = 1;
        touched[n++] = b;
      }
      acc[b]! += w;
    };
    ids.forEach((sid, i) => {
      const w = tw[i]!;
      if (sid < 0) add(-1 - sid, w);
      else for (let q = this.offsets[sid]!; q < this.offsets[sid + 1]!; q++) add(this.vertices[q]!, w * this.weights[q]!);
    });
    const idx = touched.slice(0, n).sort();
    const id = this.count++;
    this.reserve(n);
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

  private reserve(entries: number): void {
    if (this.count + 1 >= this.offsets.length) {
      const o = new Uint32Array(this.offsets.length * 2);
      o.set(this.offsets);
      this.offsets = o;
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
