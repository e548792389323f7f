/**
 * A part of a level: the given faces, their vertices and edges, renumbered in the level's
 * order (sub-id order is global-id order, so anything that sorts or walks ids in order — the
 * refiner's child numbering included — does the same on the part as on the whole). Incidence
 * is restricted to the part: a vertex or edge on the part's rim sees only its faces inside
 * it, so its masks and tags are those of a boundary, not the level's. The plan builder
 * (plan/plan.ts) refines such parts — a chunk of the cage's faces and a margin of rings
 * around them — and uses only what lies far enough inside the margin.
 */
import type { Level } from './level.js';

export interface SubLevel {
  level: Level;
  /** Global id of each sub vertex, face, edge (ascending). */
  vertices: Uint32Array;
  faces: Uint32Array;
  edges: Uint32Array;
}

/**
 * Scratch reused across parts of one level (global-size index arrays, 12 bytes per vertex,
 * face and edge of the level, so that a part costs only its own size to extract).
 */
export class SubLevelScratch {
  readonly vertexSub: Int32Array;
  readonly faceSub: Int32Array;
  readonly edgeSub: Int32Array;
  /** The part the index arrays name now. */
  last: SubLevel | null = null;
  constructor(readonly level: Level) {
    this.vertexSub = new Int32Array(level.numVertices).fill(-1);
    this.faceSub = new Int32Array(level.numFaces).fill(-1);
    this.edgeSub = new Int32Array(level.numEdges).fill(-1);
  }
}

/**
 * The faces `faces` of `scratch.level` (global ids, ascending, no repeats) as a level of their
 * own. The scratch's index arrays name the part's ids until the next call (−1 elsewhere).
 */
export function restrictLevel(scratch: SubLevelScratch, faces: Uint32Array): SubLevel {
  const g = scratch.level;
  const { vertexSub, faceSub, edgeSub } = scratch;
  // Forget the previous part (only its entries are set).
  const prev = scratch.last;
  if (prev) {
    for (const v of prev.vertices) vertexSub[v] = -1;
    for (const f of prev.faces) faceSub[f] = -1;
    for (const e of prev.edges) edgeSub[e] = -1;
  }
  const nF = faces.length;
  let nCorners = 0;
  for (let i = 0; i < nF; i++) {
    const f = faces[i]!;
    faceSub[f] = i;
    nCorners += g.faceOffsets[f + 1]! - g.faceOffsets[f]!;
  }
  // Vertices and edges of the faces, marked, then listed in ascending order.
  const vList: number[] = [];
  const eList: number[] = [];
  for (let i = 0; i < nF; i++) {
    const f = faces[i]!;
    for (let q = g.faceOffsets[f]!; q < g.faceOffsets[f + 1]!; q++) {
      const v = g.faceVertices[q]!;
      if (vertexSub[v] === -1) {
        vertexSub[v] = -2;
        vList.push(v);
      }
      const e = g.faceEdges[q]!;
      if (edgeSub[e] === -1) {
        edgeSub[e] = -2;
        eList.push(e);
      }
    }
  }
  const vertices = Uint32Array.from(vList).sort();
  const edges = Uint32Array.from(eList).sort();
  const nV = vertices.length;
  const nE = edges.length;
  for (let i = 0; i < nV; i++) vertexSub[vertices[i]!] = i;
  for (let i = 0; i < nE; i++) edgeSub[edges[i]!] = i;
  const part: SubLevel = { level: undefined as unknown as Level, vertices, faces: Uint32Array.from(faces), edges };
  scratch.last = part;

  const faceOffsets = new Uint32Array(nF + 1);
  const faceVertices = new Uint32Array(nCorners);
  const faceEdges = new Uint32Array(nCorners);
  const faceHole = new Uint8Array(nF);
  for (let i = 0, at = 0; i < nF; i++) {
    const f = faces[i]!;
    for (let q = g.faceOffsets[f]!; q < g.faceOffsets[f + 1]!; q++, at++) {
      faceVertices[at] = vertexSub[g.faceVertices[q]!]!;
      faceEdges[at] = edgeSub[g.faceEdges[q]!]!;
    }
    faceOffsets[i + 1] = at;
    faceHole[i] = g.faceHole[f]!;
  }

  const edgeVertices = new Uint32Array(2 * nE);
  const edgeSharpness = new Float32Array(nE);
  const edgeNonManifold = new Uint8Array(nE);
  const edgeFaceOffsets = new Uint32Array(nE + 1);
  const ef: number[] = [];
  const efe: number[] = [];
  for (let i = 0; i < nE; i++) {
    const e = edges[i]!;
    edgeVertices[2 * i] = vertexSub[g.edgeVertices[2 * e]!]!;
    edgeVertices[2 * i + 1] = vertexSub[g.edgeVertices[2 * e + 1]!]!;
    edgeSharpness[i] = g.edgeSharpness[e]!;
    edgeNonManifold[i] = g.edgeNonManifold[e]!;
    for (let k = g.edgeFaceOffsets[e]!; k < g.edgeFaceOffsets[e + 1]!; k++) {
      const s = faceSub[g.edgeFaces[k]!]!;
      if (s < 0) continue;
      ef.push(s);
      efe.push(g.edgeFaceEdge[k]!);
    }
    edgeFaceOffsets[i + 1] = ef.length;
  }

  const vertexFaceOffsets = new Uint32Array(nV + 1);
  const vertexEdgeOffsets = new Uint32Array(nV + 1);
  const vf: number[] = [];
  const vfc: number[] = [];
  const ve: number[] = [];
  const vee: number[] = [];
  const vertexOrdered = new Uint8Array(nV);
  const vertexSharpness = new Float32Array(nV);
  const vertexRule = new Uint8Array(nV);
  const vertexNonManifold = new Uint8Array(nV);
  for (let i = 0; i < nV; i++) {
    const v = vertices[i]!;
    let whole = true;
    for (let k = g.vertexFaceOffsets[v]!; k < g.vertexFaceOffsets[v + 1]!; k++) {
      const s = faceSub[g.vertexFaces[k]!]!;
      if (s < 0) {
        whole = false;
        continue;
      }
      vf.push(s);
      vfc.push(g.vertexFaceCorner[k]!);
    }
    for (let k = g.vertexEdgeOffsets[v]!; k < g.vertexEdgeOffsets[v + 1]!; k++) {
      const s = edgeSub[g.vertexEdges[k]!]!;
      if (s < 0) {
        whole = false;
        continue;
      }
      ve.push(s);
      vee.push(g.vertexEdgeEnd[k]!);
    }
    vertexFaceOffsets[i + 1] = vf.length;
    vertexEdgeOffsets[i + 1] = ve.length;
    vertexOrdered[i] = whole ? g.vertexOrdered[v]! : 0;
    vertexSharpness[i] = g.vertexSharpness[v]!;
    vertexRule[i] = g.vertexRule[v]!;
    vertexNonManifold[i] = g.vertexNonManifold[v]!;
  }

  part.level = {
    numVertices: nV,
    numFaces: nF,
    numEdges: nE,
    faceOffsets,
    faceVertices,
    faceEdges,
    edgeVertices,
    edgeFaceOffsets,
    edgeFaces: Uint32Array.from(ef),
    edgeFaceEdge: Uint16Array.from(efe),
    vertexFaceOffsets,
    vertexFaces: Uint32Array.from(vf),
    vertexFaceCorner: Uint16Array.from(vfc),
    vertexEdgeOffsets,
    vertexEdges: Uint32Array.from(ve),
    vertexEdgeEnd: Uint8Array.from(vee),
    vertexOrdered,
    edgeSharpness,
    vertexSharpness,
    vertexRule,
    faceHole,
    edgeNonManifold,
    vertexNonManifold,
  };
  return part;
}

/**
 * Faces within `rings` vertex-rings of `seed` (global face ids of `level`: ring 1 adds every
 * face sharing a vertex with a seed face, and so on), ascending. `mark` (numFaces entries,
 * zero-filled, left zero again) and `vmark` (numVertices entries, likewise) are scratch.
 */
export function faceRings(level: Level, seed: ArrayLike<number>, rings: number, mark: Uint8Array, vmark: Uint8Array): Uint32Array {
  const out: number[] = [];
  const touched: number[] = [];
  for (let i = 0; i < seed.length; i++) {
    const f = seed[i]!;
    if (!mark[f]) {
      mark[f] = 1;
      out.push(f);
    }
  }
  let from = 0;
  for (let r = 0; r < rings; r++) {
    const to = out.length;
    for (let i = from; i < to; i++) {
      const f = out[i]!;
      for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) {
        const v = level.faceVertices[q]!;
        if (vmark[v]) continue;
        vmark[v] = 1;
        touched.push(v);
        for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) {
          const g = level.vertexFaces[k]!;
          if (!mark[g]) {
            mark[g] = 1;
            out.push(g);
          }
        }
      }
    }
    from = to;
  }
  for (const f of out) mark[f] = 0;
  for (const v of touched) vmark[v] = 0;
  return Uint32Array.from(out).sort();
}
