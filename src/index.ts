/// <reference types="@webgpu/types" preserve="true" />
/**
 * ccsubdiv: Catmull-Clark subdivision surfaces — exact, with semisharp creases — for WebGPU.
 * The library (everything exported here) runs unchanged in browsers and Node; the Node-only
 * helpers (a Dawn device, PNG files) are `ccsubdiv/node`, the building blocks below this API
 * (refinement rules, descent cells, tessellation layouts) `ccsubdiv/internal`, which may change
 * in any release. Integration with three.js, Babylon.js and raw WebGPU: docs/integration.md.
 * @packageDocumentation
 */

// Cages: parse, build, validate.
export * from './mesh/cage.js';
export * from './mesh/errors.js';

// Other mesh formats: USD text in, glTF out.
export {
  parseUsda,
  isUsdCrate,
  type UsdaParseOptions,
  type UsdaParseResult,
  type UsdaWarning,
  type UsdStageInfo,
  type CagePart,
} from './mesh/usda.js';
export { writeUsda, type UsdaWriteOptions } from './mesh/usdaWrite.js';
export { usdzRootLayer, writeUsdz, type UsdzEntry } from './mesh/usdz.js';
export { readCage, isCageFile, extensionOf, CAGE_EXTENSIONS, type LoadedCage, type ReadCageOptions } from './mesh/formats.js';
export {
  splitTessellation,
  gltfDocument,
  writeGlb,
  writeGltf,
  type GltfMeshData,
  type GltfSplit,
  type PartRange,
  type GltfOptions,
  type TessellationLike,
  type UVTessellationLike,
  type NormalTessellationLike,
} from './mesh/gltf.js';
export { parseObj, writeObj, type ObjParseResult, type ObjWarning, type ObjParseOptions, type ObjWriteOptions } from './mesh/obj.js';
export { BUILTIN_CAGES, cubeCage, creasedCubeCage, torusCage, pyramidCage, gridCage, poleCage } from './mesh/builtin.js';
export { buildTopology, validateCage, type Topology, type TopologyOptions } from './topology/build.js';
export type { Level } from './topology/level.js';

// The plan (built once per cage topology), baked plans, the compiled descent GpuSubdivision uploads.
export {
  buildPlan,
  planBytes,
  planStats,
  FaceKind,
  RegionKind,
  FACE_KIND_NAMES,
  DEFAULT_FINEST_LEVEL,
  type Plan,
  type PlanOptions,
  type ProgressCallback,
} from './plan/plan.js';
export { serializePlan, loadPlan, bakePlan, PLAN_FORMAT_VERSION, type BakedPlan, type LoadPlanOptions } from './plan/planFile.js';
export { compileDescent, type Descent, type DescentOptions } from './plan/descent.js';

// The GPU runtime: subdivision and tessellation per frame, displacement, drawing.
export {
  GpuSubdivision,
  type GpuSubdivisionOptions,
  gpuTables,
  pointsPerBinding,
  type GpuTables,
  type StencilRows,
  type PassTimestampWrites,
  type TessellationSettings,
  type EncodedTessellation,
  type AdaptiveTessellationSettings,
} from './gpu/subdivision.js';
export { GpuDisplacement, type GpuDisplacementOptions } from './gpu/displacement.js';
export {
  SurfaceRenderer,
  REGION_PALETTE,
  RegionCode,
  TriangleInfo,
  DEFAULT_MATERIAL,
  type ColorMode,
  type SurfaceBuffers,
  type SurfaceView,
  type RenderOptions,
  type SurfaceRendererOptions,
} from './gpu/render.js';
export { uploadSurface, type SurfaceMesh, type UploadedSurface } from './gpu/surface.js';
export {
  type Camera,
  type Vec3,
  DEFAULT_FOV_DEG,
  parseCamera,
  frameCamera,
  viewProjection,
  cameraBasis,
  transformPoint,
  bounds,
} from './gpu/camera.js';
export { ADAPTIVE_DEFAULTS, type AdaptiveSettings } from './tess/factors.js';

// The CPU reference: refinement, limit evaluation, tessellation (float64).
export { refineUniform, MAX_UNIFORM_LEVEL, type UniformRefinement, type RefineOptions } from './refine/uniform.js';
export { LimitEvaluator, evaluateLimit, type LimitOptions, type LimitSample } from './eval/limit.js';
export { tessellateUniform, type Tessellation, type TessLayout } from './tess/uniform.js';
export { tessellateAdaptive, adaptiveCounts, MAX_ADAPTIVE_FACTOR, type AdaptiveFactors, type AdaptiveCounts } from './tess/adaptive.js';
export { adaptiveFactors, type BoundedSurface, type FaceBounds } from './tess/factors.js';

// The fast CPU tessellator: the GPU's compiled plan on the CPU (float64), where there is no GPU (docs/cpu.md);
// every core of a browser: CpuWorkers (Web Workers running ccsubdiv/cpu-worker); in Node: CpuThreads (ccsubdiv/node).
export { CpuTessellator, type CpuTessellateOptions } from './cpu/tessellator.js';
export { CpuWorkers, type CpuWorkersOptions, type WebWorker } from './cpu/webWorkers.js';
export { CpuPool, canShareMemory, type CpuPoolOptions, type PoolWorker } from './cpu/pool.js';
export type { WorkerRequest, WorkerReply } from './cpu/worker.js';
export type { TessJob, TessOutput } from './cpu/tessellate.js';
export { FastSurface, type VertexOutput } from './cpu/surface.js';
export type { FastRings } from './cpu/rings.js';

// UVs (face-varying) and displacement maps.
export { buildUVCage, hasUVs, DEFAULT_FACE_VARYING, type UVCage, type UVCageOptions } from './refine/faceVarying.js';
export { UVEvaluator, buildUVPlan, type UVPlan } from './eval/uv.js';
export { tessellateUVUniform, tessellateUVAdaptive, type UVTessellation } from './tess/uv.js';
export { weldUVs, TEXTURED_VERTEX_FLOATS, type TexturedTessellation } from './tess/uvWeld.js';
export {
  normalCage,
  tessellateNormalsUniform,
  tessellateNormalsAdaptive,
  weldNormals,
  SHADED_VERTEX_FLOATS,
  type NormalCage,
  type NormalTessellation,
  type ShadedTessellation,
} from './tess/hardEdges.js';
export {
  DisplacedEvaluator,
  displacementBound,
  sampleMap,
  validateDisplacementMap,
  parsePfm,
  encodePfm,
  mapFromRgba,
  mapFromSamples,
  type DisplacementMap,
  type DisplacementOptions,
} from './eval/displacement.js';
export { readPngChunks, pngSamples, type DecodedSamples, type PngChunks } from './image/png.js';
export {
  GpuSurface,
  prepareSurface,
  planSurface,
  type SurfacePlan,
  type SurfacePlanOptions,
  type GpuSurfaceOptions,
  type PrepareSurfaceOptions,
  type SurfaceDisplacement,
  type SurfaceTessellationSettings,
  type EncodedSurface,
  type FramedView,
  type Box,
} from './gpu/gpuSurface.js';
export { TEXTURED_VERTEX_BYTES, type TexturedBuffers } from './gpu/texturedOutput.js';
