/// <reference types="@webgpu/types" preserve="true" />
/**
 * `ccsubdiv/internal`: the building blocks below the public API — refinement rules, the
 * descent's cell records, tessellation layouts and factors, UV refinement details. For tools
 * and tests that need them; unlike `ccsubdiv`, these names may change in any release.
 * @packageDocumentation
 */
export * as crease from './rules/crease.js';
export * as catmark from './rules/catmark.js';
export { findEdge } from './topology/build.js';
export { refineTopology } from './refine/refineLevel.js';
export { interpolateLevel } from './refine/interpolate.js';
export { surfaceFaces } from './refine/uniform.js';
export { descentBytes, CellKind, cellSize, MAX_MESH_POINTS } from './plan/descent.js';
export { DescentEvaluator } from './eval/descentEval.js';
export { FastRings } from './cpu/rings.js';
export { uniformJob, adaptiveJob, allocateOutput, writeFaces, faceChunks, type TessJob, type TessOutput } from './cpu/tessellate.js';
export { workerHandler, type WorkerRequest, type WorkerReply } from './cpu/worker.js';
export { bsplineWeights, curveWeights } from './eval/bspline.js';
export { tessLayout, faceInteriorCount, faceTriangleCount, faceBlockOffsets } from './tess/uniform.js';
export {
  validateAdaptiveFactors,
  adaptiveOutputSize,
  adaptiveFaceInteriorCount,
  adaptiveFaceTriangleCount,
  domainTriangleCount,
} from './tess/adaptive.js';
export { scaleFactors, edgeSampleParam, cullSlopes } from './tess/factors.js';
export { uvFactors } from './tess/uv.js';
export { refineUV, cornerUVs, validateUVs, bowtieUVs, parseFaceVarying, faceVaryingFromCode } from './refine/faceVarying.js';
export { markQuadDiagonals, uploadUVs } from './gpu/surface.js';
