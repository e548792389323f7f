/**
 * What `ccsubdiv info` reports about a cage: sizes, boundaries, extraordinary vertices,
 * features and manifoldness, from level 0 of its topology.
 */
import type { Cage } from '../mesh/cage.js';
import { isInfinite, isSemiSharp } from '../rules/crease.js';
import type { Level } from './level.js';

export interface TopologyStats {
  vertices: number;
  faces: number;
  edges: number;
  /** Face count by number of corners ("3", "4", …). */
  facesBySize: Record<string, number>;
  boundaryEdges: number;
  /** Connected loops of boundary edges. */
  boundaryLoops: number;
  /** Manifold vertices whose valence is not the regular one (4 interior, 2 faces on a boundary), by valence (edge count). */
  extraordinaryByValence: Record<string, number>;
  extraordinaryVertices: number;
  semiSharpEdges: number;
  infinitelySharpCreaseEdges: number;
  corners: number;
  holes: number;
  nonManifoldEdges: number;
  nonManifoldVertices: number;
  /** Vertices no face uses. */
  unusedVertices: number;
  components: number;
  closedManifold: boolean;
  maxValence: number;
}

export function topologyStats(level: Level, cage: Cage): TopologyStats {
  const facesBySize: Record<string, number> = {};
  for (let f = 0; f < level.numFaces; f++) {
    const n = String(level.faceOffsets[f + 1]! - level.faceOffsets[f]!);
    facesBySize[n] = (facesBySize[n] ?? 0) + 1;
  }

  // Union-find over vertices joined by edges: components and boundary loops.
  const parent = new Int32Array(level.numVertices);
  const find = (x: number): number => {
    while (parent[x] !== x) {
      parent[x] = parent[parent[x]!]!;
      x = parent[x]!;
    }
    return x;
  };
  const unite = (a: number, b: number) => {
    const ra = find(a);
    const rb = find(b);
    if (ra !== rb) parent[ra] = rb;
  };

  let boundaryEdges = 0;
  let semiSharpEdges = 0;
  let infiniteCreases = 0;
  let nonManifoldEdges = 0;
  const onBoundary = new Uint8Array(level.numVertices);
  for (let v = 0; v < level.numVertices; v++) parent[v] = v;
  // Tagged crease sharpness (boundaries are sharpened inside the level, so count tags).
  const tagged = new Float32Array(level.numEdges);
  for (let i = 0; i < cage.creaseSharpness.length; i++) {
    const a = cage.creaseVertices[2 * i]!;
    const b = cage.creaseVertices[2 * i + 1]!;
    for (let k = level.vertexEdgeOffsets[a]!; k < level.vertexEdgeOffsets[a + 1]!; k++) {
      const e = level.vertexEdges[k]!;
      const o = level.edgeVertices[2 * e] === a ? level.edgeVertices[2 * e + 1]! : level.edgeVertices[2 * e]!;
      if (o === b) {
        tagged[e] = cage.creaseSharpness[i]!;
        break;
      }
    }
  }
  for (let e = 0; e < level.numEdges; e++) {
    const a = level.edgeVertices[2 * e]!;
    const b = level.edgeVertices[2 * e + 1]!;
    unite(a, b);
    const faces = level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]!;
    if (faces === 1) {
      boundaryEdges++;
      onBoundary[a] = onBoundary[b] = 1;
    }
    if (level.edgeNonManifold[e]) nonManifoldEdges++;
    if (isSemiSharp(tagged[e]!)) semiSharpEdges++;
    else if (isInfinite(tagged[e]!)) infiniteCreases++;
  }
  const comps = new Set<number>();
  let unused = 0;
  for (let v = 0; v < level.numVertices; v++) {
    if (level.vertexFaceOffsets[v + 1] === level.vertexFaceOffsets[v]) unused++;
    else comps.add(find(v));
  }
  // Boundary loops: components of the boundary-edge graph.
  for (let v = 0; v < level.numVertices; v++) parent[v] = v;
  for (let e = 0; e < level.numEdges; e++) {
    if (level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]! === 1) unite(level.edgeVertices[2 * e]!, level.edgeVertices[2 * e + 1]!);
  }
  const loops = new Set<number>();
  for (let v = 0; v < level.numVertices; v++) if (onBoundary[v]) loops.add(find(v));

  const extraordinaryByValence: Record<string, number> = {};
  let extraordinary = 0;
  let nonManifoldVertices = 0;
  let maxValence = 0;
  for (let v = 0; v < level.numVertices; v++) {
    const valence = level.vertexEdgeOffsets[v + 1]! - level.vertexEdgeOffsets[v]!;
    const faces = level.vertexFaceOffsets[v + 1]! - level.vertexFaceOffsets[v]!;
    maxValence = Math.max(maxValence, valence);
    if (faces === 0) continue;
    if (level.vertexNonManifold[v]) {
      nonManifoldVertices++;
      continue;
    }
    const boundary = valence !== faces;
    const corner = boundary && faces === 1;
    const regular = boundary ? faces === 2 || corner : valence === 4;
    if (!regular) {
      extraordinary++;
      extraordinaryByValence[String(valence)] = (extraordinaryByValence[String(valence)] ?? 0) + 1;
    }
  }

  return {
    vertices: level.numVertices,
    faces: level.numFaces,
    edges: level.numEdges,
    facesBySize,
    boundaryEdges,
    boundaryLoops: loops.size,
    extraordinaryByValence,
    extraordinaryVertices: extraordinary,
    semiSharpEdges,
    infinitelySharpCreaseEdges: infiniteCreases,
    corners: cage.cornerVertices.length,
    holes: new Set(cage.holes).size,
    nonManifoldEdges,
    nonManifoldVertices,
    unusedVertices: unused,
    components: comps.size,
    closedManifold: boundaryEdges === 0 && nonManifoldEdges === 0 && nonManifoldVertices === 0,
    maxValence,
  };
}
