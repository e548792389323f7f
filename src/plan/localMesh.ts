/**
 * Local meshes as small cages: a plan's stored local mesh, or a neighbourhood (some faces) of a
 * refined level, with that level's sharpness as crease and corner tags. Shared by the CPU
 * evaluator (eval/limit.ts), which refines them with positions, and the descent compiler
 * (plan/descent.ts), which needs only their topology — so both build the same local meshes.
 */
import { type Cage, type SubdivisionOptions, makeCage } from '../mesh/cage.js';
import type { Level } from '../topology/level.js';
import type { Plan } from './plan.js';

/** Local mesh `mesh` of the plan as a cage; `positions` (3 per local vertex) or zeros. */
export function planLocalCage(plan: Plan, mesh: number, positions: Float64Array | null, options: SubdivisionOptions): Cage {
  const v0 = plan.localVertexOffsets[mesh]!;
  const nv = plan.localVertexOffsets[mesh + 1]! - v0;
  const faces: number[][] = [];
  for (let f = plan.localFaceOffsets[mesh]!; f < plan.localFaceOffsets[mesh + 1]!; f++) {
    faces.push(Array.from(plan.localFaceVertices.subarray(plan.localFaceVertexOffsets[f]!, plan.localFaceVertexOffsets[f + 1]!)));
  }
  const c0 = plan.localCreaseOffsets[mesh]!;
  const c1 = plan.localCreaseOffsets[mesh + 1]!;
  const k0 = plan.localCornerOffsets[mesh]!;
  const k1 = plan.localCornerOffsets[mesh + 1]!;
  return makeCage(positions ?? new Float64Array(3 * nv), faces, {
    creaseVertices: plan.localCreaseVertices.slice(2 * c0, 2 * c1),
    creaseSharpness: plan.localCreaseSharpness.slice(c0, c1),
    cornerVertices: plan.localCornerVertices.slice(k0, k1),
    cornerSharpness: plan.localCornerSharpness.slice(k0, k1),
    options,
  });
}

/**
 * The given faces of a level as a local cage (vertices numbered in order of first use), with
 * the level's edge and vertex sharpness as tags; positions from `P` (3 per level vertex) or
 * zeros. `localOf` maps level vertices to local ones, `faceOf` level faces to local faces.
 */
export function neighbourhoodCage(
  lv: Level,
  faces: number[],
  P: Float64Array | null,
  options: SubdivisionOptions,
): { cage: Cage; localOf: Map<number, number>; faceOf: Map<number, number> } {
  const localOf = new Map<number, number>();
  const faceOf = new Map<number, number>();
  const localFaces: number[][] = [];
  const edges = new Set<number>();
  for (const f of faces) {
    faceOf.set(f, localFaces.length);
    const face: number[] = [];
    for (let q = lv.faceOffsets[f]!; q < lv.faceOffsets[f + 1]!; q++) {
      const v = lv.faceVertices[q]!;
      if (!localOf.has(v)) localOf.set(v, localOf.size);
      face.push(localOf.get(v)!);
      edges.add(lv.faceEdges[q]!);
    }
    localFaces.push(face);
  }
  const positions = new Float64Array(3 * localOf.size);
  const cornerVertices: number[] = [];
  const cornerSharpness: number[] = [];
  for (const [v, i] of localOf) {
    if (P) {
      positions[3 * i] = P[3 * v]!;
      positions[3 * i + 1] = P[3 * v + 1]!;
      positions[3 * i + 2] = P[3 * v + 2]!;
    }
    if (lv.vertexSharpness[v]! > 0) {
      cornerVertices.push(i);
      cornerSharpness.push(lv.vertexSharpness[v]!);
    }
  }
  const creaseVertices: number[] = [];
  const creaseSharpness: number[] = [];
  for (const e of edges) {
    if (lv.edgeSharpness[e]! > 0) {
      creaseVertices.push(localOf.get(lv.edgeVertices[2 * e]!)!, localOf.get(lv.edgeVertices[2 * e + 1]!)!);
      creaseSharpness.push(lv.edgeSharpness[e]!);
    }
  }
  const cage = makeCage(positions, localFaces, {
    creaseVertices: Uint32Array.from(creaseVertices),
    creaseSharpness: Float32Array.from(creaseSharpness),
    cornerVertices: Uint32Array.from(cornerVertices),
    cornerSharpness: Float32Array.from(cornerSharpness),
    options,
  });
  return { cage, localOf, faceOf };
}
