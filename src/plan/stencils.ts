/**
 * Stencils: each point of a refined level as a weighted sum of cage vertices, computed once
 * per topology so that deforming the cage costs one sparse product per frame (DESIGN.md).
 * Built lazily, level by level, from the same masks as the reference refiner.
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
  private readonly cache: Map<number, Stencil>[];
  private readonly masks: StepMasks[];
  private readonly acc: Float64Array;
  private readonly touched: Uint32Array;
  private readonly mark: Uint8Array;

  constructor(
    private readonly levels: Level[],
    options: Pick<SubdivisionOptions, 'creasing' | 'triangles'>,
  ) {
    this.cache = levels.map(() => new Map());
    this.masks = levels.slice(1).map((child, i) => new StepMasks(levels[i]!, child, options));
    const n = levels[0]!.numVertices;
    this.acc = new Float64Array(n);
    this.touched = new Uint32Array(n);
    this.mark = new Uint8Array(n);
  }

  /** The stencil of vertex `v` of level `k`. */
  get(k: number, v: number): Stencil {
    if (k === 0) return { vertices: Uint32Array.of(v), weights: Float64Array.of(1) };
    const cached = this.cache[k]!.get(v);
    if (cached) return cached;
    const parent = this.levels[k - 1]!;
    const nV = parent.numVertices;
    const nF = parent.numFaces;
    // Terms: [level, vertex, weight] on the parent level (or on face points of this level).
    const terms: [number, number, number][] = [];
    if (v < nV) {
      const m = this.masks[k - 1]!.vertexMask(v);
      const weight = m.vertex;
      const edgeWeights = m.hasEdgeWeights ? Array.from(m.edge.subarray(0, parent.vertexEdgeOffsets[v + 1]! - parent.vertexEdgeOffsets[v]!)) : [];
      const faceWeights = m.hasFaceWeights ? Array.from(m.face.subarray(0, parent.vertexFaceOffsets[v + 1]! - parent.vertexFaceOffsets[v]!)) : [];
      terms.push([k - 1, v, weight]);
      edgeWeights.forEach((w, i) => {
        if (w !== 0) terms.push([k - 1, farEnd(parent, v, parent.vertexEdgeOffsets[v]! + i), w]);
      });
      faceWeights.forEach((w, i) => {
        if (w !== 0) terms.push([k, nV + parent.vertexFaces[parent.vertexFaceOffsets[v]! + i]!, w]);
      });
    } else if (v < nV + nF) {
      const f = v - nV;
      const o = parent.faceOffsets[f]!;
      const n = parent.faceOffsets[f + 1]! - o;
      for (let i = 0; i < n; i++) terms.push([k - 1, parent.faceVertices[o + i]!, 1 / n]);
    } else {
      const e = v - nV - nF;
      const m = this.masks[k - 1]!.edgeMask(e);
      terms.push([k - 1, parent.edgeVertices[2 * e]!, m.vertexWeight], [k - 1, parent.edgeVertices[2 * e + 1]!, m.vertexWeight]);
      if (m.faceWeight !== 0) {
        const fw = m.faceWeight;
        for (let i = parent.edgeFaceOffsets[e]!; i < parent.edgeFaceOffsets[e + 1]!; i++) terms.push([k, nV + parent.edgeFaces[i]!, fw]);
      }
    }
    const s = this.combine(terms);
    this.cache[k]!.set(v, s);
    return s;
  }

  private combine(terms: [number, number, number][]): Stencil {
    // Resolve the terms' own stencils first: they may need `combine` themselves, and the
    // accumulator below is shared.
    const resolved = terms.map(([k, v, w]) => [this.get(k, v), w] as const);
    const { acc, touched, mark } = this;
    let n = 0;
    for (const [s, w] of resolved) {
      for (let i = 0; i < s.vertices.length; i++) {
        const b = s.vertices[i]!;
        if (!mark[b]) {
          mark[b] = 1;
          touched[n++] = b;
        }
        acc[b]! += w * s.weights[i]!;
      }
    }
    const idx = touched.slice(0, n).sort();
    const vertices = new Uint32Array(n);
    const weights = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      const b = idx[i]!;
      vertices[i] = b;
      weights[i] = acc[b]!;
      acc[b] = 0;
      mark[b] = 0;
    }
    return { vertices, weights };
  }
}
