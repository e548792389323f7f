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
  /** For each vertexFaces entry: the corner of that face the vertex is. */
  vertexFaceCorner: Uint16Array;
  /** For each edgeFaces entry: which edge of that face (faceEdges index within the face) it is. */
  edgeFaceEdge: Uint16Array;
  /**
   * 1 where the vertex's faces and edges are in counter-clockwise rotational order
   * (face i lies between edges i and i+1; on a boundary edge 0 is the leading boundary edge).
   * Level 0 orders every manifold vertex; refined levels leave this 0 (refinement masks are
   * symmetric sums and do not need it; the plan orders the rings it extracts itself).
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
 * CSR inverse of a "corner → target" array: for each target, the corners naming it, in
 * corner order (a counting sort). Returns offsets (numTargets + 1) and corner indices.
 */
export function invertCorners(numTargets: number, targets: Uint32Array): { offsets: Uint32Array; corners: Uint32Array } {
  const offsets = new Uint32Array(numTargets + 1);
  const n = targets.length;
  for (let k = 0; k < n; k++) offsets[targets[k]! + 1]!++;
  for (let i = 0; i < numTargets; i++) offsets[i + 1]! += offsets[i]!;
  const fill = offsets.slice(0, numTargets);
  const corners = new Uint32Array(n);
  for (let k = 0; k < n; k++) corners[fill[targets[k]!]!++] = k;
  return { offsets, corners };
}

/** Offsets → per-entry owner index (entry k belongs to owner `ownerOf[k]`). */
export function ownersOf(offsets: Uint32Array): Uint32Array {
  const n = offsets.length - 1;
  const owner = new Uint32Array(offsets[n]!);
  for (let i = 0; i < n; i++) owner.fill(i, offsets[i]!, offsets[i + 1]!);
  return owner;
}
