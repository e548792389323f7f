/**
 * One Catmull-Clark step of vertex data (positions, or any `dim`-component primvar) from a
 * parent level to its refined child, with the masks of `rules/`. Float64 throughout.
 * The order of operations follows OpenSubdiv's `Far::PrimvarRefiner::Interpolate`: face
 * points, then edge points (which use the new face points), then vertex points.
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import { StepMasks } from './masks.js';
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
  const masks = new StepMasks(parent, child, options);
  for (let e = 0; e < nE; e++) {
    const a = parent.edgeVertices[2 * e]! * dim;
    const b = parent.edgeVertices[2 * e + 1]! * dim;
    const em = masks.edgeMask(e);
    const d = (nV + nF + e) * dim;
    for (let c = 0; c < dim; c++) dst[d + c] = em.vertexWeight * src[a + c]! + em.vertexWeight * src[b + c]!;
    if (em.faceWeight !== 0) {
      for (let i = parent.edgeFaceOffsets[e]!; i < parent.edgeFaceOffsets[e + 1]!; i++) {
        const fp = (nV + parent.edgeFaces[i]!) * dim;
        for (let c = 0; c < dim; c++) dst[d + c]! += em.faceWeight * dst[fp + c]!;
      }
    }
  }

  // Vertex points.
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

    const vm = masks.vertexMask(v);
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
