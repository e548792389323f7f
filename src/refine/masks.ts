/**
 * The mask of each child vertex of one refinement step, from the rules of `rules/` and the
 * tags of the two levels: shared by position interpolation (`interpolate.ts`) and stencil
 * tables (`plan/stencils.ts`), so that both apply exactly the same weights.
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import { type EdgeMask, VertexMask, VertexMaskScratch, edgeVertexMask, vertexVertexMask } from '../rules/catmark.js';
import type { Rule } from '../rules/crease.js';
import type { Level } from '../topology/level.js';

export class StepMasks {
  readonly edge: EdgeMask = { vertexWeight: 0, faceWeight: 0 };
  readonly vertex = new VertexMask();
  private readonly scratch = new VertexMaskScratch();
  private pSharp = new Float32Array(16);
  private cSharp = new Float32Array(16);
  private readonly smoothTriangles: boolean;
  private readonly chaikin: boolean;

  constructor(
    readonly parent: Level,
    readonly child: Level,
    options: Pick<SubdivisionOptions, 'creasing' | 'triangles'>,
  ) {
    this.smoothTriangles = options.triangles === 'smooth';
    this.chaikin = options.creasing === 'chaikin';
  }

  /** Mask of the child of edge e: `vertexWeight` on each end, `faceWeight` on each incident face point. */
  edgeMask(e: number): EdgeMask {
    const p = this.parent;
    const f0 = p.edgeFaceOffsets[e]!;
    const fCount = p.edgeFaceOffsets[e + 1]! - f0;
    let tri0 = false;
    let tri1 = false;
    if (this.smoothTriangles && fCount === 2) {
      const g0 = p.edgeFaces[f0]!;
      const g1 = p.edgeFaces[f0 + 1]!;
      tri0 = p.faceOffsets[g0 + 1]! - p.faceOffsets[g0]! === 3;
      tri1 = p.faceOffsets[g1 + 1]! - p.faceOffsets[g1]! === 3;
    }
    const ec = p.numVertices + p.numFaces + e;
    return edgeVertexMask(this.edge, p.edgeSharpness[e]!, this.child.vertexRule[ec]! as Rule, fCount, this.smoothTriangles, tri0, tri1);
  }

  /**
   * Mask of the child of vertex v: `vertex` on v, `edge[i]` on the far end of v's i-th edge,
   * `face[i]` on the face point of v's i-th face (in the parent's vertex-edge/-face order).
   */
  vertexMask(v: number): VertexMask {
    const p = this.parent;
    const c = this.child;
    const e0 = p.vertexEdgeOffsets[v]!;
    const eCount = p.vertexEdgeOffsets[v + 1]! - e0;
    const fCount = p.vertexFaceOffsets[v + 1]! - p.vertexFaceOffsets[v]!;
    if (eCount > this.pSharp.length) {
      this.pSharp = new Float32Array(eCount * 2);
      this.cSharp = new Float32Array(eCount * 2);
    }
    const nCorners = p.faceVertices.length;
    for (let i = 0; i < eCount; i++) {
      const e = p.vertexEdges[e0 + i]!;
      this.pSharp[i] = p.edgeSharpness[e]!;
      this.cSharp[i] = c.edgeSharpness[nCorners + 2 * e + p.vertexEdgeEnd[e0 + i]!]!;
    }
    vertexVertexMask(
      this.vertex,
      this.scratch,
      eCount,
      fCount,
      p.vertexRule[v]! as Rule,
      c.vertexRule[v]! as Rule,
      p.vertexSharpness[v]!,
      c.vertexSharpness[v]!,
      this.pSharp,
      this.cSharp,
      this.chaikin,
    );
    return this.vertex;
  }
}

/** The vertex at the far end of the k-th vertex-edge entry of v. */
export function farEnd(level: Level, v: number, k: number): number {
  const e = level.vertexEdges[k]!;
  const a = level.edgeVertices[2 * e]!;
  return a === v ? level.edgeVertices[2 * e + 1]! : a;
}
