/**
 * UVs of a tessellation: the same tessellation (uniform or adaptive, same factors) of the
 * **UV cage** (refine/faceVarying.ts), whose faces are the mesh's in the mesh's order.
 *
 * Seams: the canonical layout (uniform.ts header) shares cage vertices, cage-edge samples and
 * n-gon spokes. Applied to the UV cage it shares them exactly where the UVs are continuous —
 * two faces across a UV seam have different UV-cage vertices and edges there, so their points
 * on the seam are separate UV vertices. The result is a second index stream: triangle t,
 * corner c is position vertex `triangles[3t + c]` of the mesh's tessellation (unchanged, still
 * watertight by index) with UV vertex `uvTriangles[3t + c]`. Triangles correspond one to one
 * because both tessellations emit the non-hole faces in increasing order with the same cells
 * (the layout depends on face sizes, holes and factors only), and corner c of both samples
 * the same (ptex face, u, v). This is the OBJ `v/vt/vn` form; the GPU renderer pulls a UV per
 * corner through the second index buffer.
 *
 * Adaptive: the factors are the mesh's, carried to the UV cage's edges (each UV edge lies on
 * one mesh edge; a seam edge's two UV edges get that edge's factor), so both sides of a seam
 * and the positions have the same samples.
 */
import type { LimitEvaluator } from '../eval/limit.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';
import { type AdaptiveFactors, tessellateAdaptive } from './adaptive.js';
import { tessellateUniform } from './uniform.js';

export interface UVTessellation {
  /** u, v per UV vertex. */
  uvs: Float64Array;
  /** Three UV-vertex indices per triangle, in the order of the mesh tessellation's triangles. */
  uvTriangles: Uint32Array;
}

function toUV(t: { positions: Float64Array; triangles: Uint32Array }): UVTessellation {
  const n = t.positions.length / 3;
  const uvs = new Float64Array(2 * n);
  for (let i = 0; i < n; i++) {
    uvs[2 * i] = t.positions[3 * i]!;
    uvs[2 * i + 1] = t.positions[3 * i + 1]!;
  }
  return { uvs, uvTriangles: t.triangles };
}

/** UVs of `tessellateUniform(plan, base, …, segments)`: the UV cage's plan, level 0 and evaluator. */
export function tessellateUVUniform(uvPlan: Plan, uvBase: Level, uvEvaluator: LimitEvaluator, segments: number): UVTessellation {
  return toUV(tessellateUniform(uvPlan, uvBase, uvEvaluator, segments));
}

/** The mesh's adaptive factors on the UV cage's edges and faces. */
export function uvFactors(meshBase: Level, uvBase: Level, factors: AdaptiveFactors): AdaptiveFactors {
  const edge = new Uint32Array(uvBase.numEdges);
  for (let k = 0; k < uvBase.faceEdges.length; k++) edge[uvBase.faceEdges[k]!] = factors.edge[meshBase.faceEdges[k]!]!;
  return { edge, face: factors.face.slice() };
}

/** UVs of `tessellateAdaptive(plan, meshBase, …, factors)`. */
export function tessellateUVAdaptive(
  uvPlan: Plan,
  uvBase: Level,
  uvEvaluator: LimitEvaluator,
  meshBase: Level,
  factors: AdaptiveFactors,
): UVTessellation {
  return toUV(tessellateAdaptive(uvPlan, uvBase, uvEvaluator, uvFactors(meshBase, uvBase, factors)));
}
