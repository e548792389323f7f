/**
 * Level 0 from a cage: edges, incidence, manifold checks, and the sharpness/rule tags the
 * subdivision rules need. Mirrors what OpenSubdiv's `Far::TopologyRefinerFactory` does with
 * the same input, so that both refine to the same surface with the same numbering:
 *
 * - Edges are numbered in order of first appearance walking faces and their corners.
 * - Non-manifold configurations are *handled*, as OpenSubdiv handles them: an edge with 3+
 *   faces, an edge shared by two faces of the same winding, a degenerate edge (a face
 *   repeating a vertex consecutively) and a repeated edge within a face are tagged
 *   non-manifold and made infinitely sharp; a vertex on such an edge, or whose faces do not
 *   form a single fan, is non-manifold and made an infinitely sharp corner (except on an
 *   interior non-manifold crease, where it stays a crease vertex).
 * - Boundary edges are infinitely sharp; with boundary interpolation `edge-and-corner` a
 *   vertex with one face is a sharp corner; with `none` every face touching a boundary
 *   vertex is treated as a hole, unless all that vertex's boundary edges were tagged
 *   infinitely sharp (OpenSubdiv ≥ 3.5 semantics).
 *
 * Rejected with a `CcError` naming the face or vertex: out-of-range indices, faces with fewer
 * than 3 corners, non-finite coordinates, out-of-range corner or hole indices. Crease tags
 * naming a vertex pair that is not an edge are reported as warnings and ignored (as
 * OpenSubdiv does).
 */
import { CcError } from '../mesh/errors.js';
import { type Cage, MAX_COORDINATE, numFaces, numVertices } from '../mesh/cage.js';
import { SHARPNESS_INFINITE, isInfinite, isSharp, vertexRule } from '../rules/crease.js';
import { type Level, invertCorners, ownersOf } from './level.js';

export interface Topology {
  level: Level;
  /** Non-fatal findings, one line each (unmatched crease pairs and the like). */
  warnings: string[];
}

export interface TopologyOptions {
  /** File name used in error locations. */
  file?: string;
}

/** Validates the cage and builds level 0. Throws `CcError` on input no subdivision can use. */
export function buildTopology(cage: Cage, opts: TopologyOptions = {}): Topology {
  validateCage(cage, opts.file);
  const nV = numVertices(cage);
  const nF = numFaces(cage);
  const { faceOffsets, faceVertices } = cage;
  const nCorners = faceVertices.length;

  // --- Edges by first appearance (OpenSubdiv `Level::completeTopologyFromFaceVertices`).
  // Each vertex keeps its incident edges as an insertion-ordered linked list.
  const faceEdges = new Uint32Array(nCorners);
  let edgeCap = Math.max(16, nCorners);
  let edgeVerts = new Uint32Array(edgeCap * 2);
  let edgeLastFace = new Int32Array(edgeCap);
  let edgeFaceCount = new Uint32Array(edgeCap);
  let nE = 0;
  const vHead = new Int32Array(nV).fill(-1);
  const vTail = new Int32Array(nV).fill(-1);
  const linkEdge = new Int32Array(nCorners * 2);
  const linkNext = new Int32Array(nCorners * 2).fill(-1);
  let nLinks = 0;
  const nonManifoldEdges: number[] = [];

  const appendVertexEdge = (v: number, e: number): void => {
    const l = nLinks++;
    linkEdge[l] = e;
    if (vTail[v]! < 0) vHead[v] = l;
    else linkNext[vTail[v]!] = l;
    vTail[v] = l;
  };
  const findEdge = (v0: number, v1: number): number => {
    for (let l = vHead[v0]!; l >= 0; l = linkNext[l]!) {
      const e = linkEdge[l]!;
      if (edgeVerts[2 * e] === v1 || edgeVerts[2 * e + 1] === v1) return e;
    }
    return -1;
  };

  for (let f = 0; f < nF; f++) {
    const o = faceOffsets[f]!;
    const n = faceOffsets[f + 1]! - o;
    for (let i = 0; i < n; i++) {
      const v0 = faceVertices[o + i]!;
      const v1 = faceVertices[o + ((i + 1) % n)]!;
      let e = -1;
      if (v0 !== v1) {
        e = findEdge(v0, v1);
      } else {
        nonManifoldEdges.push(nE); // degenerate edge: always a new instance
      }
      if (e >= 0) {
        if (edgeLastFace[e] === f) {
          // The edge already occurs in this face: a repeated edge gets a new instance.
          nonManifoldEdges.push(e, nE);
          e = -1;
        } else if (edgeFaceCount[e]! > 1) {
          nonManifoldEdges.push(e);
        } else if (edgeVerts[2 * e] === v0) {
          nonManifoldEdges.push(e); // same direction in both faces: opposite windings
        }
      }
      if (e < 0) {
        if (nE === edgeCap) {
          edgeCap *= 2;
          edgeVerts = grow(edgeVerts, edgeCap * 2);
          edgeLastFace = growI(edgeLastFace, edgeCap);
          edgeFaceCount = grow(edgeFaceCount, edgeCap);
        }
        e = nE++;
        edgeVerts[2 * e] = v0;
        edgeVerts[2 * e + 1] = v1;
        edgeLastFace[e] = -1;
        appendVertexEdge(v0, e);
        appendVertexEdge(v1, e);
      }
      edgeLastFace[e] = f;
      edgeFaceCount[e]!++;
      faceEdges[o + i] = e;
    }
  }
  const edgeVertices = edgeVerts.slice(0, nE * 2);
  const cornerFace = ownersOf(faceOffsets);
  const ef = invertCorners(nE, faceEdges);
  const edgeFaces = new Uint32Array(ef.corners.length);
  const edgeFaceEdge = new Uint16Array(ef.corners.length);
  for (let i = 0; i < ef.corners.length; i++) {
    const k = ef.corners[i]!;
    const f = cornerFace[k]!;
    edgeFaces[i] = f;
    edgeFaceEdge[i] = k - faceOffsets[f]!;
  }
  const vf = invertCorners(nV, faceVertices);
  const vertexFaces = new Uint32Array(vf.corners.length);
  const vertexFaceCorner = new Uint16Array(vf.corners.length);
  for (let i = 0; i < vf.corners.length; i++) {
    const k = vf.corners[i]!;
    const f = cornerFace[k]!;
    vertexFaces[i] = f;
    vertexFaceCorner[i] = k - faceOffsets[f]!;
  }
  // Each edge at its first then its second vertex: for a degenerate edge, end 0 comes first.
  const ve = invertCorners(nV, edgeVertices);
  const vertexEdges = new Uint32Array(ve.corners.length);
  const vertexEdgeEnd = new Uint8Array(ve.corners.length);
  for (let i = 0; i < ve.corners.length; i++) {
    vertexEdges[i] = ve.corners[i]! >>> 1;
    vertexEdgeEnd[i] = ve.corners[i]! & 1;
  }

  const edgeNonManifold = new Uint8Array(nE);
  const vertexNonManifold = new Uint8Array(nV);
  for (const e of nonManifoldEdges) {
    edgeNonManifold[e] = 1;
    vertexNonManifold[edgeVertices[2 * e]!] = 1;
    vertexNonManifold[edgeVertices[2 * e + 1]!] = 1;
  }

  const level: Level = {
    numVertices: nV,
    numFaces: nF,
    numEdges: nE,
    faceOffsets,
    faceVertices,
    faceEdges,
    edgeVertices,
    edgeFaceOffsets: ef.offsets,
    edgeFaces,
    edgeFaceEdge,
    vertexFaceOffsets: vf.offsets,
    vertexFaces,
    vertexFaceCorner,
    vertexEdgeOffsets: ve.offsets,
    vertexEdges,
    vertexEdgeEnd,
    vertexOrdered: new Uint8Array(nV),
    edgeSharpness: new Float32Array(nE),
    vertexSharpness: new Float32Array(nV),
    vertexRule: new Uint8Array(nV),
    faceHole: new Uint8Array(nF),
    edgeNonManifold,
    vertexNonManifold,
  };

  // --- Rotational order of manifold vertices; a failed walk makes the vertex non-manifold.
  const scratch = new Uint32Array(2 * Math.max(1, maxCount(ve.offsets), maxCount(vf.offsets)));
  for (let v = 0; v < nV; v++) {
    if (vertexNonManifold[v]) continue;
    if (orderVertex(level, v, scratch)) level.vertexOrdered[v] = 1;
    else vertexNonManifold[v] = 1;
  }

  const warnings: string[] = [];
  applyTags(level, cage, warnings);
  return { level, warnings };
}

function maxCount(offsets: Uint32Array): number {
  let m = 0;
  for (let i = 0; i + 1 < offsets.length; i++) m = Math.max(m, offsets[i + 1]! - offsets[i]!);
  return m;
}

function grow(a: Uint32Array, n: number): Uint32Array<ArrayBuffer> {
  const b = new Uint32Array(n);
  b.set(a);
  return b;
}
function growI(a: Int32Array, n: number): Int32Array<ArrayBuffer> {
  const b = new Int32Array(n);
  b.set(a);
  return b;
}

/** Corner of face f at vertex v (the first, if it repeats). */
function cornerOf(level: Level, f: number, v: number): number {
  const o = level.faceOffsets[f]!;
  const n = level.faceOffsets[f + 1]! - o;
  for (let i = 0; i < n; i++) if (level.faceVertices[o + i] === v) return i;
  return n;
}

/** Index of edge e within face f. */
function edgeInFace(level: Level, f: number, e: number): number {
  const o = level.faceOffsets[f]!;
  const n = level.faceOffsets[f + 1]! - o;
  for (let i = 0; i < n; i++) if (level.faceEdges[o + i] === e) return i;
  return n;
}

/**
 * Orders the faces and edges around a vertex counter-clockwise (OpenSubdiv
 * `Level::orderVertexFacesAndEdges`): start at the first face (interior) or at the leading
 * boundary edge, and walk across the edge entering the vertex in each face. Returns false
 * where the faces do not form one fan.
 */
function orderVertex(level: Level, v: number, scratch: Uint32Array): boolean {
  const { faceOffsets, faceEdges, edgeFaceOffsets, edgeFaces } = level;
  const f0 = level.vertexFaceOffsets[v]!;
  const fCount = level.vertexFaceOffsets[v + 1]! - f0;
  const e0 = level.vertexEdgeOffsets[v]!;
  const eCount = level.vertexEdgeOffsets[v + 1]! - e0;
  if (fCount === 0 || eCount < 2 || eCount - fCount > 1) return false;

  let fStart: number;
  let eStart = -1;
  let fvStart = 0;
  if (eCount === fCount) {
    fStart = level.vertexFaces[f0]!;
    fvStart = cornerOf(level, fStart, v);
    eStart = faceEdges[faceOffsets[fStart]! + fvStart]!;
  } else {
    fStart = -1;
    for (let i = 0; i < eCount; i++) {
      const e = level.vertexEdges[e0 + i]!;
      if (edgeFaceOffsets[e + 1]! - edgeFaceOffsets[e]! === 1) {
        eStart = e;
        fStart = edgeFaces[edgeFaceOffsets[e]!]!;
        fvStart = cornerOf(level, fStart, v);
        if (eStart === faceEdges[faceOffsets[fStart]! + fvStart]) break;
      }
    }
    if (fStart < 0) return false;
  }

  // scratch[0 .. fCount) holds the faces, scratch[half ..) the edges (no subarray views:
  // they cost more than the walk itself on small meshes).
  const half = scratch.length >> 1;
  let eOrdered = 1;
  let fOrdered = 1;
  scratch[0] = fStart;
  scratch[half] = eStart;
  const eFirst = eStart;
  while (eOrdered < eCount) {
    const o = faceOffsets[fStart]!;
    const n = faceOffsets[fStart + 1]! - o;
    const feNext = fvStart ? fvStart - 1 : n - 1;
    const eNext = faceEdges[o + feNext]!;
    if (eNext === eStart || eNext === eFirst) return false;
    scratch[half + eOrdered++] = eNext;
    if (fOrdered < fCount) {
      const a = edgeFaceOffsets[eNext]!;
      const c = edgeFaceOffsets[eNext + 1]! - a;
      if (c === 0) return false;
      if (c === 1 && edgeFaces[a] === fStart) return false;
      fStart = edgeFaces[a + (edgeFaces[a] === fStart ? 1 : 0)]!;
      fvStart = edgeInFace(level, fStart, eNext);
      scratch[fOrdered++] = fStart;
    }
    eStart = eNext;
  }
  for (let i = 0; i < fCount; i++) {
    const f = scratch[i]!;
    level.vertexFaces[f0 + i] = f;
    level.vertexFaceCorner[f0 + i] = cornerOf(level, f, v);
  }
  for (let i = 0; i < eCount; i++) {
    const e = scratch[half + i]!;
    level.vertexEdges[e0 + i] = e;
    level.vertexEdgeEnd[e0 + i] = level.edgeVertices[2 * e + 1] === v ? 1 : 0;
  }
  return true;
}

/** Finds the edge joining v0 and v1 (first in v0's edge order), or −1. */
export function findEdge(level: Level, v0: number, v1: number): number {
  const { vertexEdgeOffsets, vertexEdges, edgeVertices } = level;
  for (let k = vertexEdgeOffsets[v0]!; k < vertexEdgeOffsets[v0 + 1]!; k++) {
    const e = vertexEdges[k]!;
    const a = edgeVertices[2 * e]!;
    const b = edgeVertices[2 * e + 1]!;
    if (v0 !== v1 ? a === v1 || b === v1 : a === b) return e;
  }
  return -1;
}

/** Sharpness from tags, boundary sharpening, holes and rules (OpenSubdiv's factory step). */
function applyTags(level: Level, cage: Cage, warnings: string[]): void {
  const { edgeSharpness, vertexSharpness, vertexRule: rules, faceHole } = level;
  const boundary = cage.options.boundary;

  for (let i = 0; i < cage.creaseSharpness.length; i++) {
    const a = cage.creaseVertices[2 * i]!;
    const b = cage.creaseVertices[2 * i + 1]!;
    const e = findEdge(level, a, b);
    if (e < 0) {
      warnings.push(`crease ${i}: vertices ${a} and ${b} do not share an edge; ignored`);
      continue;
    }
    edgeSharpness[e] = Math.max(0, cage.creaseSharpness[i]!);
  }
  for (let i = 0; i < cage.cornerVertices.length; i++) {
    vertexSharpness[cage.cornerVertices[i]!] = Math.max(0, cage.cornerSharpness[i]!);
  }
  for (let i = 0; i < cage.holes.length; i++) faceHole[cage.holes[i]!] = 1;

  // Boundary `none`: before boundaries are sharpened, a vertex on a boundary that was not
  // explicitly made infinitely sharp there excludes (makes holes of) all its faces.
  if (boundary === 'none') {
    for (let v = 0; v < level.numVertices; v++) {
      const k0 = level.vertexEdgeOffsets[v]!;
      const k1 = level.vertexEdgeOffsets[v + 1]!;
      const fCount = level.vertexFaceOffsets[v + 1]! - level.vertexFaceOffsets[v]!;
      if (k1 - k0 === fCount && !level.vertexNonManifold[v]) continue;
      let exclude = false;
      for (let k = k0; k < k1 && !exclude; k++) {
        const e = level.vertexEdges[k]!;
        exclude = level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]! === 1 && !isInfinite(edgeSharpness[e]!);
      }
      if (exclude) {
        for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) faceHole[level.vertexFaces[k]!] = 1;
      }
    }
  }

  const boundaryEdge = new Uint8Array(level.numEdges);
  for (let e = 0; e < level.numEdges; e++) {
    const faces = level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]!;
    boundaryEdge[e] = faces < 2 ? 1 : 0;
    if (boundaryEdge[e] || level.edgeNonManifold[e]) edgeSharpness[e] = SHARPNESS_INFINITE;
  }

  for (let v = 0; v < level.numVertices; v++) {
    let boundaryCount = 0;
    let sharpCount = 0;
    let nonManifoldCount = 0;
    const k0 = level.vertexEdgeOffsets[v]!;
    const k1 = level.vertexEdgeOffsets[v + 1]!;
    for (let k = k0; k < k1; k++) {
      const e = level.vertexEdges[k]!;
      boundaryCount += boundaryEdge[e]!;
      nonManifoldCount += level.edgeNonManifold[e]!;
      if (isSharp(edgeSharpness[e]!)) sharpCount++;
    }
    const eCount = k1 - k0;
    const fCount = level.vertexFaceOffsets[v + 1]! - level.vertexFaceOffsets[v]!;
    const topologicalCorner = fCount === 1 && eCount === 2;
    if (topologicalCorner && boundary === 'edge-and-corner') {
      vertexSharpness[v] = SHARPNESS_INFINITE;
    } else if (level.vertexNonManifold[v]) {
      // An interior non-manifold crease (two non-manifold edges, more faces than edges, no
      // boundary) keeps its sharpness; every other non-manifold vertex becomes a corner.
      const interiorCrease = nonManifoldCount === 2 && boundaryCount === 0 && fCount > eCount;
      if (!interiorCrease) vertexSharpness[v] = SHARPNESS_INFINITE;
    }
    rules[v] = vertexRule(vertexSharpness[v]!, sharpCount);
  }
}

/** Largest face (corner indices within a face are 16-bit, as OpenSubdiv's `LocalIndex`). */
export const MAX_FACE_SIZE = 65535;

/** Rejects what no subdivision can use; everything OpenSubdiv accepts passes. */
export function validateCage(cage: Cage, file?: string): void {
  const nV = numVertices(cage);
  const nF = numFaces(cage);
  const at = (extra: { face?: number; vertex?: number }) => (file !== undefined ? { file, ...extra } : extra);
  if (nF === 0) throw new CcError('topology', 'the mesh has no faces', at({}));
  const p = cage.positions;
  for (let v = 0; v < nV; v++) {
    if (!Number.isFinite(p[3 * v]!) || !Number.isFinite(p[3 * v + 1]!) || !Number.isFinite(p[3 * v + 2]!)) {
      throw new CcError('geometry', `position (${p[3 * v]}, ${p[3 * v + 1]}, ${p[3 * v + 2]}) is not finite`, at({ vertex: v }));
    }
    if (Math.max(Math.abs(p[3 * v]!), Math.abs(p[3 * v + 1]!), Math.abs(p[3 * v + 2]!)) > MAX_COORDINATE) {
      throw new CcError(
        'geometry',
        `position (${p[3 * v]}, ${p[3 * v + 1]}, ${p[3 * v + 2]}) is too large (beyond ±${MAX_COORDINATE} the limit surface's arithmetic overflows)`,
        at({ vertex: v }),
      );
    }
  }
  for (let f = 0; f < nF; f++) {
    const o = cage.faceOffsets[f]!;
    const n = cage.faceOffsets[f + 1]! - o;
    if (n < 3) throw new CcError('topology', `face has ${n} corner${n === 1 ? '' : 's'}; at least 3 are needed`, at({ face: f }));
    if (n > MAX_FACE_SIZE) throw new CcError('limit', `face has ${n} corners; at most ${MAX_FACE_SIZE} are supported`, at({ face: f }));
    for (let i = 0; i < n; i++) {
      const v = cage.faceVertices[o + i]!;
      if (v >= nV) throw new CcError('topology', `vertex index ${v} is out of range (the mesh has ${nV} vertices)`, at({ face: f }));
    }
  }
  for (let i = 0; i < cage.creaseVertices.length; i++) {
    const v = cage.creaseVertices[i]!;
    if (v >= nV) throw new CcError('topology', `crease ${i >> 1} names vertex ${v}, out of range (the mesh has ${nV} vertices)`, at({}));
  }
  for (let i = 0; i < cage.cornerVertices.length; i++) {
    const v = cage.cornerVertices[i]!;
    if (v >= nV) throw new CcError('topology', `corner ${i} names vertex ${v}, out of range (the mesh has ${nV} vertices)`, at({}));
  }
  for (let i = 0; i < cage.holes.length; i++) {
    const f = cage.holes[i]!;
    if (f >= nF) throw new CcError('topology', `hole ${i} names face ${f}, out of range (the mesh has ${nF} faces)`, at({}));
  }
}
