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
import type { Level } from '../topology/level.js';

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
  for (let f = 0; f < nF; f++) {
    const fc = faceChild(f);
    for (let k = faceOffsets[f]!; k < faceOffsets[f + 1]!; k++) {
      cEdgeVertices[2 * k] = fc;
      cEdgeVertices[2 * k + 1] = edgeChild(faceEdges[k]!);
    }
  }
  for (let e = 0; e < nE; e++) {
    const c = nCorners + 2 * e;
    cEdgeVertices[2 * c] = edgeChild(e);
    cEdgeVertices[2 * c + 1] = edgeVertices[2 * e]!;
    cEdgeVertices[2 * c + 2] = edgeChild(e);
    cEdgeVertices[2 * c + 3] = edgeVertices[2 * e + 1]!;
  }

  // Incidence, filled directly from the parent's (no sorting): the counts are known.
  const { vertexFaceOffsets: pVF, vertexEdgeOffsets: pVE, edgeFaceOffsets: pEF } = parent;
  const cVF = new Uint32Array(cV + 1);
  const cVE = new Uint32Array(cV + 1);
  for (let v = 0; v < nV; v++) {
    cVF[v + 1] = cVF[v]! + (pVF[v + 1]! - pVF[v]!);
    cVE[v + 1] = cVE[v]! + (pVE[v + 1]! - pVE[v]!);
  }
  for (let f = 0; f < nF; f++) {
    const n = faceOffsets[f + 1]! - faceOffsets[f]!;
    cVF[nV + f + 1] = cVF[nV + f]! + n;
    cVE[nV + f + 1] = cVE[nV + f]! + n;
  }
  for (let e = 0; e < nE; e++) {
    const m = pEF[e + 1]! - pEF[e]!;
    const i = nV + nF + e;
    cVF[i + 1] = cVF[i]! + 2 * m;
    cVE[i + 1] = cVE[i]! + 2 + m;
  }
  const cVertexFaces = new Uint32Array(cVF[cV]!);
  const cVertexFaceCorner = new Uint16Array(cVF[cV]!);
  const cVertexEdges = new Uint32Array(cVE[cV]!);
  const cVertexEdgeEnd = new Uint8Array(cVE[cV]!);
  const cEF = new Uint32Array(cE + 1);
  for (let k = 0; k < nCorners; k++) cEF[k + 1] = cEF[k]! + 2;
  for (let e = 0; e < nE; e++) {
    const m = pEF[e + 1]! - pEF[e]!;
    const c = nCorners + 2 * e;
    cEF[c + 1] = cEF[c]! + m;
    cEF[c + 2] = cEF[c + 1]! + m;
  }
  const cEdgeFaces = new Uint32Array(cEF[cE]!);
  const cEdgeFaceEdge = new Uint16Array(cEF[cE]!);

  // Children of vertices: one child face per incident face corner, one half per incident edge.
  for (let v = 0; v < nV; v++) {
    let w = cVF[v]!;
    for (let k = pVF[v]!; k < pVF[v + 1]!; k++, w++) {
      const f = parent.vertexFaces[k]!;
      const c = parent.vertexFaceCorner[k]!;
      cVertexFaces[w] = faceOffsets[f]! + c;
      cVertexFaceCorner[w] = faceOffsets[f + 1]! - faceOffsets[f]! === 4 ? c : 0;
    }
    w = cVE[v]!;
    for (let k = pVE[v]!; k < pVE[v + 1]!; k++, w++) {
      cVertexEdges[w] = nCorners + 2 * parent.vertexEdges[k]! + parent.vertexEdgeEnd[k]!;
      cVertexEdgeEnd[w] = 1;
    }
  }
  // Face points: the face's child faces and interior edges; interior edges: two child faces.
  for (let f = 0; f < nF; f++) {
    const o = faceOffsets[f]!;
    const n = faceOffsets[f + 1]! - o;
    const wf = cVF[nV + f]!;
    const we = cVE[nV + f]!;
    for (let j = 0; j < n; j++) {
      const jNext = j + 1 < n ? j + 1 : 0;
      cVertexFaces[wf + j] = o + j;
      cVertexFaceCorner[wf + j] = n === 4 ? (j + 2) & 3 : 2;
      cVertexEdges[we + j] = o + j;
      cVertexEdgeEnd[we + j] = 0;
      const ef = cEF[o + j]!;
      cEdgeFaces[ef] = o + j;
      cEdgeFaceEdge[ef] = n === 4 ? (j + 1) & 3 : 1;
      cEdgeFaces[ef + 1] = o + jNext;
      cEdgeFaceEdge[ef + 1] = n === 4 ? (jNext + 2) & 3 : 2;
    }
  }
  // Edge points: two halves plus one interior edge and two child faces per incident face.
  for (let e = 0; e < nE; e++) {
    const c = nCorners + 2 * e;
    const i = nV + nF + e;
    let wf = cVF[i]!;
    let we = cVE[i]!;
    cVertexEdges[we] = c;
    cVertexEdgeEnd[we++] = 0;
    const m = pEF[e + 1]! - pEF[e]!;
    const h0 = cEF[c]!;
    const h1 = cEF[c + 1]!;
    for (let t = 0; t < m; t++) {
      const f = parent.edgeFaces[pEF[e]! + t]!;
      const k = parent.edgeFaceEdge[pEF[e]! + t]!;
      const o = faceOffsets[f]!;
      const n = faceOffsets[f + 1]! - o;
      const kNext = k + 1 < n ? k + 1 : 0;
      cVertexFaces[wf] = o + k;
      cVertexFaceCorner[wf++] = n === 4 ? (k + 1) & 3 : 1;
      cVertexFaces[wf] = o + kNext;
      cVertexFaceCorner[wf++] = n === 4 ? (kNext + 3) & 3 : 3;
      cVertexEdges[we] = o + k;
      cVertexEdgeEnd[we++] = 1;
      // Face edge k runs from corner k to corner k+1: the half touching corner k is that
      // corner's "next" child edge, the other half corner k+1's "previous" one.
      const a = edgeVertices[2 * e]!;
      const b = edgeVertices[2 * e + 1]!;
      const hNext = a !== b ? (a !== faceVertices[o + k] ? 1 : 0) : 0;
      const slotNext = (hNext ? h1 : h0) + t;
      const slotPrev = (hNext ? h0 : h1) + t;
      cEdgeFaces[slotNext] = o + k;
      cEdgeFaceEdge[slotNext] = n === 4 ? k : 0;
      cEdgeFaces[slotPrev] = o + kNext;
      cEdgeFaceEdge[slotPrev] = n === 4 ? (kNext + 3) & 3 : 3;
    }
    cVertexEdges[we] = c + 1;
    cVertexEdgeEnd[we] = 0;
  }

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

  // Rules follow from sharpness at every level (equivalent to OpenSubdiv's tag propagation);
  // only halves of sharp parent edges can be sharp, so count those at their two ends.
  const sharpCount = new Uint8Array(cV);
  for (let e = 0; e < nE; e++) {
    if (!isSharp(parent.edgeSharpness[e]!)) continue;
    const c = nCorners + 2 * e;
    for (let k = 0; k < 2; k++) {
      if (!isSharp(cEdgeSharpness[c + k]!)) continue;
      const a = cEdgeVertices[2 * (c + k)]!;
      const b = cEdgeVertices[2 * (c + k) + 1]!;
      if (sharpCount[a]! < 3) sharpCount[a]!++;
      if (sharpCount[b]! < 3) sharpCount[b]!++;
    }
  }
  const cVertexRule = new Uint8Array(cV);
  for (let v = 0; v < cV; v++) cVertexRule[v] = vertexRule(cVertexSharpness[v]!, sharpCount[v]!);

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
    edgeFaceOffsets: cEF,
    edgeFaces: cEdgeFaces,
    edgeFaceEdge: cEdgeFaceEdge,
    vertexFaceOffsets: cVF,
    vertexFaces: cVertexFaces,
    vertexFaceCorner: cVertexFaceCorner,
    vertexEdgeOffsets: cVE,
    vertexEdges: cVertexEdges,
    vertexEdgeEnd: cVertexEdgeEnd,
    vertexOrdered: new Uint8Array(cV),
    edgeSharpness: cEdgeSharpness,
    vertexSharpness: cVertexSharpness,
    vertexRule: cVertexRule,
    faceHole: cFaceHole,
    edgeNonManifold: cEdgeNonManifold,
    vertexNonManifold: cVertexNonManifold,
  };
}
