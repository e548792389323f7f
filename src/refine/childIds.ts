/**
 * Global ids in a refined part of a level (topology/subLevel.ts): a part refined on its own
 * numbers its children among themselves (refineLevel.ts: vertices from vertices, then from
 * faces, then from edges; faces and interior edges per parent corner, then two halves per
 * parent edge); these are the ids the same children have in the refinement of the whole level.
 * Both numberings keep the parents' order, so a part's ids ascend with the global ones.
 */
import type { Level } from '../topology/level.js';

/** Counts of a whole level, and the first corner of each of its faces. */
export interface GlobalLevel {
  numVertices: number;
  numFaces: number;
  numEdges: number;
  numCorners: number;
  /** Global id of the first corner of global face f. */
  firstCorner(f: number): number;
}

export interface PartIds {
  vertices: Uint32Array;
  faces: Uint32Array;
  edges: Uint32Array;
}

/** The whole level below `g` (one Catmull-Clark step of it): its counts; every face a quad. */
export function refinedGlobal(g: GlobalLevel): GlobalLevel {
  return {
    numVertices: g.numVertices + g.numFaces + g.numEdges,
    numFaces: g.numCorners,
    numEdges: g.numCorners + 2 * g.numEdges,
    numCorners: 4 * g.numCorners,
    firstCorner: (f) => 4 * f,
  };
}

/** Global ids of the vertices, faces and edges of `child` = refineTopology(`parent`), a part with ids `ids` of the whole level `g`. */
export function childIds(parent: Level, ids: PartIds, g: GlobalLevel, child: Level): PartIds {
  const nV = parent.numVertices;
  const nF = parent.numFaces;
  const nCorners = parent.faceVertices.length;
  const vertices = new Uint32Array(child.numVertices);
  const faces = new Uint32Array(child.numFaces);
  const edges = new Uint32Array(child.numEdges);
  for (let v = 0; v < nV; v++) vertices[v] = ids.vertices[v]!;
  for (let f = 0; f < nF; f++) {
    vertices[nV + f] = g.numVertices + ids.faces[f]!;
    const first = g.firstCorner(ids.faces[f]!);
    for (let q = parent.faceOffsets[f]!, j = 0; q < parent.faceOffsets[f + 1]!; q++, j++) {
      faces[q] = first + j; // child face of a corner, and the interior edge of that corner
      edges[q] = first + j;
    }
  }
  for (let e = 0; e < parent.numEdges; e++) {
    vertices[nV + nF + e] = g.numVertices + g.numFaces + ids.edges[e]!;
    edges[nCorners + 2 * e] = g.numCorners + 2 * ids.edges[e]!;
    edges[nCorners + 2 * e + 1] = g.numCorners + 2 * ids.edges[e]! + 1;
  }
  return { vertices, faces, edges };
}
