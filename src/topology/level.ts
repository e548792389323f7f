/**
 * One level of a subdivision hierarchy: compact CSR connectivity plus the sharpness and
 * rule tags that the masks need. Level 0 is built from a cage (`buildTopology`); each
 * further level by one Catmull-Clark step (`refine/`).
 *
 * Numbering follows OpenSubdiv's `Far::TopologyRefiner` defaults exactly (see
 * `docs/conformance.md`): at level 0, edges in order of first appearance walking the faces;
 * in a refined level, vertices from parent vertices first, then from faces, then from edges;
 * faces per parent face corner; edges from faces (one per corner) then two per parent edge.
 */

export interface Level {
  numVertices: number;
  numFaces: number;
  numEdges: number;

  /** numFaces + 1 offsets into faceVertices / faceEdges. */
  faceOffsets: Uint32Array;
  faceVertices: Uint32Array;
  /** faceEdges[k] is the edge from faceVertices[k] to the next corner. */
  faceEdges: Uint32Array;

  /** Two vertices per edge. */
  edgeVertices: Uint32Array;
  /** numEdges + 1 offsets into edgeFaces. */
  edgeFaceOffsets: Uint32Array;
  edgeFaces: Uint32Array;

  /** numVertices + 1 offsets into vertexFaces / vertexEdges (same counts only where manifold). */
  vertexFaceOffsets: Uint32Array;
  vertexFaces: Uint32Array;
  vertexEdgeOffsets: Uint32Array;
  vertexEdges: Uint32Array;
  /** For each vertexEdges entry: which end (0 or 1) of the edge the vertex is. */
  vertexEdgeEnd: Uint8Array;
  /**
   * 1 where the vertex's faces and edges are in counter-clockwise rotational order
   * (face i lies between edges i and i+1; on a boundary edge 0 is the leading boundary edge).
   * Level 0 orders every manifold vertex; refined levels leave this 0 (refinement masks are
   * symmetric sums and do not need it).
   */
  vertexOrdered: Uint8Array;

  /** Edge sharpness (0 smooth … ≥ 10 infinitely sharp; boundaries and non-manifold edges are 10). */
  edgeSharpness: Float32Array;
  /** Vertex sharpness (corners, and vertices OpenSubdiv sharpens). */
  vertexSharpness: Float32Array;
  /** `Rule` of each vertex at this level (rules/crease.ts). */
  vertexRule: Uint8Array;

  /** 1 for faces that have no limit surface (tagged holes and their descendants). */
  faceHole: Uint8Array;
  /** 1 for non-manifold edges (3+ faces, faces of opposite winding, degenerate or repeated). */
  edgeNonManifold: Uint8Array;
  /** 1 for non-manifold vertices (incident to such edges, or faces not forming one fan). */
  vertexNonManifold: Uint8Array;
}

export function faceSize(level: Level, f: number): number {
  return level.faceOffsets[f + 1]! - level.faceOffsets[f]!;
}

export function vertexValence(level: Level, v: number): number {
  return level.vertexEdgeOffsets[v + 1]! - level.vertexEdgeOffsets[v]!;
}

export function vertexFaceCount(level: Level, v: number): number {
  return level.vertexFaceOffsets[v + 1]! - level.vertexFaceOffsets[v]!;
}

export function edgeFaceCount(level: Level, e: number): number {
  return level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]!;
}

/**
 * CSR "who points at me" by counting sort: for items 0..numTargets−1, the sources that name
 * them in `targets` (source of entry k is `sourceOf(k)`), kept in entry order.
 */
export function invertRelation(
  numTargets: number,
  targets: Uint32Array,
  sourceOfEntry: (k: number) => number,
): { offsets: Uint32Array; items: Uint32Array } {
  const offsets = new Uint32Array(numTargets + 1);
  for (let k = 0; k < targets.length; k++) offsets[targets[k]! + 1]!++;
  for (let i = 0; i < numTargets; i++) offsets[i + 1]! += offsets[i]!;
  const fill = offsets.slice(0, numTargets);
  const items = new Uint32Array(targets.length);
  for (let k = 0; k < targets.length; k++) items[fill[targets[k]!]!++] = sourceOfEntry(k);
  return { offsets, items };
}

/** Offsets → per-entry owner index (entry k belongs to owner `ownerOf[k]`). */
export function ownersOf(offsets: Uint32Array): Uint32Array {
  const n = offsets.length - 1;
  const owner = new Uint32Array(offsets[n]!);
  for (let i = 0; i < n; i++) owner.fill(i, offsets[i]!, offsets[i + 1]!);
  return owner;
}

/**
 * Vertex→faces (one entry per face corner, in face order) and vertex→edges (in edge order,
 * each edge at its first then its second vertex), with the end index of each vertex-edge.
 */
export function buildVertexRelations(
  numVertices: number,
  faceOffsets: Uint32Array,
  faceVertices: Uint32Array,
  edgeVertices: Uint32Array,
): Pick<Level, 'vertexFaceOffsets' | 'vertexFaces' | 'vertexEdgeOffsets' | 'vertexEdges' | 'vertexEdgeEnd'> {
  const faceOfCorner = ownersOf(faceOffsets);
  const vf = invertRelation(numVertices, faceVertices, (k) => faceOfCorner[k]!);
  const ve = invertRelation(numVertices, edgeVertices, (k) => k >>> 1);
  // End index: for a degenerate edge (both ends the same vertex) the first occurrence is end 0.
  const vertexEdgeEnd = new Uint8Array(ve.items.length);
  for (let v = 0; v < numVertices; v++) {
    for (let k = ve.offsets[v]!; k < ve.offsets[v + 1]!; k++) {
      const e = ve.items[k]!;
      const a = edgeVertices[2 * e]!;
      const b = edgeVertices[2 * e + 1]!;
      vertexEdgeEnd[k] = a !== b ? (v === b ? 1 : 0) : k > ve.offsets[v]! && ve.items[k - 1] === e ? 1 : 0;
    }
  }
  return {
    vertexFaceOffsets: vf.offsets,
    vertexFaces: vf.items,
    vertexEdgeOffsets: ve.offsets,
    vertexEdges: ve.items,
    vertexEdgeEnd,
  };
}
