/**
 * One Catmull-Clark step of topology and tags: every n-sided face splits into n quads.
 * Child numbering is OpenSubdiv's default (`Vtr::internal::QuadRefinement`, vertices from
 * vertices first): child of vertex v = v; of face f = V + f; of edge e = V + F + e.
 * Child face j of face f is `faceOffsets[f] + j`; child edges are one per face corner
 * (joining the face point to the corner's edge point), then two per parent edge (child k
 * touching the edge's k-th end).
 */
import {
  SHARPNESS_INFINITE,
  decrementSharpness,
  isInfinite,
  isSharp,
  subdivideEdgeSharpnessAtVertex,
  vertexRule,
} from '../rules/crease.js';
import type { CreasingMethod } from '../mesh/cage.js';
import { type Level, buildVertexRelations, invertRelation, ownersOf } from '../topology/level.js';

export function refineTopology(parent: Level, creasing: CreasingMethod): Level {
  const nV = parent.numVertices;
  const nF = parent.numFaces;
  const nE = parent.numEdges;
  const { faceOffsets, faceVertices, faceEdges, edgeVertices } = parent;
  const nCorners = faceVertices.length;

  const cV = nV + nF + nE;
  const cF = nCorners;
  const cE = nCorners + 2 * nE;
  const faceChild = (f: number) => nV + f;
  const edgeChild = (e: number) => nV + nF + e;

  // Faces: quads, oriented as in OpenSubdiv (a quad's child j keeps corner j at index j).
  const cFaceOffsets = new Uint32Array(cF + 1);
  for (let i = 0; i <= cF; i++) cFaceOffsets[i] = 4 * i;
  const cFaceVertices = new Uint32Array(4 * cF);
  const cFaceEdges = new Uint32Array(4 * cF);
  const cFaceHole = new Uint8Array(cF);
  for (let f = 0; f < nF; f++) {
    const o = faceOffsets[f]!;
    const n = faceOffsets[f + 1]! - o;
    const fc = faceChild(f);
    for (let j = 0; j < n; j++) {
      const jPrev = j ? j - 1 : n - 1;
      const corner = faceVertices[o + j]!;
      const ePrev = faceEdges[o + jPrev]!;
      const eNext = faceEdges[o + j]!;
      // Which child of the previous/next edge touches this corner (degenerate edges: by convention).
      const pa = edgeVertices[2 * ePrev]!;
      const pb = edgeVertices[2 * ePrev + 1]!;
      const na = edgeVertices[2 * eNext]!;
      const nb = edgeVertices[2 * eNext + 1]!;
      const cornerInPrev = pa !== pb ? (pa !== corner ? 1 : 0) : 1;
      const cornerInNext = na !== nb ? (na !== corner ? 1 : 0) : 0;
      const cEdgePrev = nCorners + 2 * ePrev + cornerInPrev;
      const cEdgeNext = nCorners + 2 * eNext + cornerInNext;
      const cPerpPrev = o + jPrev;
      const cPerpNext = o + j;
      const c = 4 * (o + j);
      const r = n === 4 ? j : 0; // rotation of the child's corners
      cFaceVertices[c + r] = corner;
      cFaceVertices[c + ((r + 1) & 3)] = edgeChild(eNext);
      cFaceVertices[c + ((r + 2) & 3)] = fc;
      cFaceVertices[c + ((r + 3) & 3)] = edgeChild(ePrev);
      cFaceEdges[c + r] = cEdgeNext;
      cFaceEdges[c + ((r + 1) & 3)] = cPerpNext;
      cFaceEdges[c + ((r + 2) & 3)] = cPerpPrev;
      cFaceEdges[c + ((r + 3) & 3)] = cEdgePrev;
      cFaceHole[o + j] = parent.faceHole[f]!;
    }
  }

  // Edges: face-interior ones (face point → edge point), then the halves of parent edges.
  const cEdgeVertices = new Uint32Array(2 * cE);
  const cornerFace = ownersOf(faceOffsets);
  for (let k = 0; k < nCorners; k++) {
    cEdgeVertices[2 * k] = faceChild(cornerFace[k]!);
    cEdgeVertices[2 * k + 1] = edgeChild(faceEdges[k]!);
  }
  for (let e = 0; e < nE; e++) {
    const c = nCorners + 2 * e;
    cEdgeVertices[2 * c] = edgeChild(e);
    cEdgeVertices[2 * c + 1] = edgeVertices[2 * e]!;
    cEdgeVertices[2 * c + 2] = edgeChild(e);
    cEdgeVertices[2 * c + 3] = edgeVertices[2 * e + 1]!;
  }
  const childFaceOfSlot = (k: number) => k >>> 2;
  const ef = invertRelation(cE, cFaceEdges, childFaceOfSlot);
  const vr = buildVertexRelations(cV, cFaceOffsets, cFaceVertices, cEdgeVertices);

  // Sharpness: interior edges smooth; halves of parent edges decay (per end for Chaikin).
  const chaikin = creasing === 'chaikin';
  const cEdgeSharpness = new Float32Array(cE);
  const cEdgeNonManifold = new Uint8Array(cE);
  let incidentBuf = new Float32Array(16);
  for (let e = 0; e < nE; e++) {
    const s = parent.edgeSharpness[e]!;
    const c = nCorners + 2 * e;
    cEdgeNonManifold[c] = cEdgeNonManifold[c + 1] = parent.edgeNonManifold[e]!;
    if (!isSharp(s)) continue;
    if (isInfinite(s)) {
      cEdgeSharpness[c] = cEdgeSharpness[c + 1] = SHARPNESS_INFINITE;
    } else if (!chaikin) {
      cEdgeSharpness[c] = cEdgeSharpness[c + 1] = decrementSharpness(s);
    } else {
      for (let k = 0; k < 2; k++) {
        const v = edgeVertices[2 * e + k]!;
        const a = parent.vertexEdgeOffsets[v]!;
        const n = parent.vertexEdgeOffsets[v + 1]! - a;
        if (n > incidentBuf.length) incidentBuf = new Float32Array(n * 2);
        for (let i = 0; i < n; i++) incidentBuf[i] = parent.edgeSharpness[parent.vertexEdges[a + i]!]!;
        cEdgeSharpness[c + k] = subdivideEdgeSharpnessAtVertex(true, s, incidentBuf, n);
      }
    }
  }
  const cVertexSharpness = new Float32Array(cV);
  for (let v = 0; v < nV; v++) cVertexSharpness[v] = decrementSharpness(parent.vertexSharpness[v]!);

  // Rules follow from sharpness at every level (equivalent to OpenSubdiv's tag propagation).
  const cVertexRule = new Uint8Array(cV);
  for (let v = 0; v < cV; v++) {
    let sharp = 0;
    for (let k = vr.vertexEdgeOffsets[v]!; k < vr.vertexEdgeOffsets[v + 1]!; k++) {
      if (isSharp(cEdgeSharpness[vr.vertexEdges[k]!]!)) sharp++;
    }
    cVertexRule[v] = vertexRule(cVertexSharpness[v]!, sharp);
  }

  const cVertexNonManifold = new Uint8Array(cV);
  cVertexNonManifold.set(parent.vertexNonManifold, 0);
  cVertexNonManifold.set(parent.edgeNonManifold, nV + nF);

  return {
    numVertices: cV,
    numFaces: cF,
    numEdges: cE,
    faceOffsets: cFaceOffsets,
    faceVertices: cFaceVertices,
    faceEdges: cFaceEdges,
    edgeVertices: cEdgeVertices,
    edgeFaceOffsets: ef.offsets,
    edgeFaces: ef.items,
    ...vr,
    vertexOrdered: new Uint8Array(cV),
    edgeSharpness: cEdgeSharpness,
    vertexSharpness: cVertexSharpness,
    vertexRule: cVertexRule,
    faceHole: cFaceHole,
    edgeNonManifold: cEdgeNonManifold,
    vertexNonManifold: cVertexNonManifold,
  };
}
