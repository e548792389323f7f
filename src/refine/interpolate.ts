/**
 * One Catmull-Clark step of vertex data (positions, or any `dim`-component primvar) from a
 * parent level to its refined child, with the masks of `rules/`. Float64 throughout.
 * The order of operations follows OpenSubdiv's `Far::PrimvarRefiner::Interpolate`: face
 * points, then edge points (which use the new face points), then vertex points.
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import {
  type EdgeMask,
  VertexMask,
  VertexMaskScratch,
  edgeVertexMask,
  vertexVertexMask,
} from '../rules/catmark.js';
import { Rule } from '../rules/crease.js';
import type { Level } from '../topology/level.js';

export function interpolateLevel(
  parent: Level,
  child: Level,
  src: Float64Array,
  dim: number,
  options: Pick<SubdivisionOptions, 'creasing' | 'triangles'>,
): Float64Array {
  const nV = parent.numVertices;
  const nF = parent.numFaces;
  const nE = parent.numEdges;
  const nCorners = parent.faceVertices.length;
  const dst = new Float64Array(child.numVertices * dim);
  const { faceOffsets, faceVertices } = parent;

  // Face points: centroids.
  for (let f = 0; f < nF; f++) {
    const o = faceOffsets[f]!;
    const n = faceOffsets[f + 1]! - o;
    const w = 1 / n;
    const d = (nV + f) * dim;
    for (let i = 0; i < n; i++) {
      const s = faceVertices[o + i]! * dim;
      for (let c = 0; c < dim; c++) dst[d + c]! += w * src[s + c]!;
    }
  }

  // Edge points.
  const smoothTriangles = options.triangles === 'smooth';
  const em: EdgeMask = { vertexWeight: 0, faceWeight: 0 };
  for (let e = 0; e < nE; e++) {
    const a = parent.edgeVertices[2 * e]! * dim;
    const b = parent.edgeVertices[2 * e + 1]! * dim;
    const f0 = parent.edgeFaceOffsets[e]!;
    const fCount = parent.edgeFaceOffsets[e + 1]! - f0;
    const ec = nV + nF + e;
    let tri0 = false;
    let tri1 = false;
    if (smoothTriangles && fCount === 2) {
      const g0 = parent.edgeFaces[f0]!;
      const g1 = parent.edgeFaces[f0 + 1]!;
      tri0 = faceOffsets[g0 + 1]! - faceOffsets[g0]! === 3;
      tri1 = faceOffsets[g1 + 1]! - faceOffsets[g1]! === 3;
    }
    edgeVertexMask(em, parent.edgeSharpness[e]!, child.vertexRule[ec]! as Rule, fCount, smoothTriangles, tri0, tri1);
    const d = ec * dim;
    for (let c = 0; c < dim; c++) dst[d + c] = em.vertexWeight * src[a + c]! + em.vertexWeight * src[b + c]!;
    if (em.faceWeight !== 0) {
      for (let i = 0; i < fCount; i++) {
        const fp = (nV + parent.edgeFaces[f0 + i]!) * dim;
        for (let c = 0; c < dim; c++) dst[d + c]! += em.faceWeight * dst[fp + c]!;
      }
    }
  }

  // Vertex points.
  const chaikin = options.creasing === 'chaikin';
  const vm = new VertexMask();
  const scratch = new VertexMaskScratch();
  let pSharp = new Float32Array(16);
  let cSharp = new Float32Array(16);
  for (let v = 0; v < nV; v++) {
    const pRule = parent.vertexRule[v]! as Rule;
    const cRule = child.vertexRule[v]! as Rule;
    const d = v * dim;
    const s = v * dim;
    const f0 = parent.vertexFaceOffsets[v]!;
    const fCount = parent.vertexFaceOffsets[v + 1]! - f0;
    const e0 = parent.vertexEdgeOffsets[v]!;
    const eCount = parent.vertexEdgeOffsets[v + 1]! - e0;

    if (pRule === Rule.Corner && cRule === Rule.Corner) {
      for (let c = 0; c < dim; c++) dst[d + c] = src[s + c]!;
      continue;
    }
    if (pRule === Rule.Smooth || pRule === Rule.Dart) {
      // The common case inline: (n−2)/n · v + 1/n² · (Σ face points + Σ edge ends).
      const n = fCount;
      const w = 1 / (n * n);
      for (let i = 0; i < n; i++) {
        const fp = (nV + parent.vertexFaces[f0 + i]!) * dim;
        for (let c = 0; c < dim; c++) dst[d + c]! += w * dst[fp + c]!;
      }
      for (let i = 0; i < n; i++) {
        const e = parent.vertexEdges[e0 + i]!;
        const far = (parent.edgeVertices[2 * e]! === v ? parent.edgeVertices[2 * e + 1]! : parent.edgeVertices[2 * e]!) * dim;
        for (let c = 0; c < dim; c++) dst[d + c]! += w * src[far + c]!;
      }
      const vw = (n - 2) / n;
      for (let c = 0; c < dim; c++) dst[d + c]! += vw * src[s + c]!;
      continue;
    }

    if (eCount > pSharp.length) {
      pSharp = new Float32Array(eCount * 2);
      cSharp = new Float32Array(eCount * 2);
    }
    for (let i = 0; i < eCount; i++) {
      const e = parent.vertexEdges[e0 + i]!;
      pSharp[i] = parent.edgeSharpness[e]!;
      cSharp[i] = child.edgeSharpness[nCorners + 2 * e + parent.vertexEdgeEnd[e0 + i]!]!;
    }
    vertexVertexMask(
      vm,
      scratch,
      eCount,
      fCount,
      pRule,
      cRule,
      parent.vertexSharpness[v]!,
      child.vertexSharpness[v]!,
      pSharp,
      cSharp,
      chaikin,
    );
    if (vm.hasFaceWeights) {
      for (let i = 0; i < fCount; i++) {
        const fp = (nV + parent.vertexFaces[f0 + i]!) * dim;
        const w = vm.face[i]!;
        for (let c = 0; c < dim; c++) dst[d + c]! += w * dst[fp + c]!;
      }
    }
    if (vm.hasEdgeWeights) {
      for (let i = 0; i < eCount; i++) {
        const w = vm.edge[i]!;
        if (w === 0) continue;
        const e = parent.vertexEdges[e0 + i]!;
        const far = (parent.edgeVertices[2 * e]! === v ? parent.edgeVertices[2 * e + 1]! : parent.edgeVertices[2 * e]!) * dim;
        for (let c = 0; c < dim; c++) dst[d + c]! += w * src[far + c]!;
      }
    }
    for (let c = 0; c < dim; c++) dst[d + c]! += vm.vertex * src[s + c]!;
  }
  return dst;
}
