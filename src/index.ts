/**
 * ccsubdiv: Catmull-Clark subdivision surfaces — exact, with semisharp creases — for WebGPU.
 * The library (everything exported here) runs unchanged in browsers and Node.
 */
export * from './mesh/cage.js';
export * from './mesh/errors.js';
export { buildTopology, validateCage, findEdge, type Topology, type TopologyOptions } from './topology/build.js';
export type { Level } from './topology/level.js';
export * as crease from './rules/crease.js';
export * as catmark from './rules/catmark.js';
export { refineTopology } from './refine/refineLevel.js';
export { interpolateLevel } from './refine/interpolate.js';
export { refineUniform, surfaceFaces, MAX_UNIFORM_LEVEL, type UniformRefinement, type RefineOptions } from './refine/uniform.js';
export { buildPlan, planBytes, planStats, FaceKind, RegionKind, FACE_KIND_NAMES, DEFAULT_FINEST_LEVEL, type Plan, type PlanOptions } from './plan/plan.js';
export { LimitEvaluator, evaluateLimit, type LimitSample } from './eval/limit.js';
export { buildUVCage, refineUV, cornerUVs, hasUVs, validateUVs, bowtieUVs, parseFaceVarying, faceVaryingFromCode, DEFAULT_FACE_VARYING, type UVCage, type UVCageOptions } from './refine/faceVarying.js';
export { UVEvaluator, buildUVPlan, type UVPlan } from './eval/uv.js';
export { DisplacedEvaluator, displacementBound, sampleMap, validateDisplacementMap, parsePfm, encodePfm, mapFromRgba, mapFromSamples, type DisplacementMap, type DisplacementOptions } from './eval/displacement.js';
export { tessellateUVUniform, tessellateUVAdaptive, uvFactors, type UVTessellation } from './tess/uv.js';
export { bsplineWeights, curveWeights } from './eval/bspline.js';
export { tessellateUniform, tessLayout, faceInteriorCount, faceTriangleCount, faceBlockOffsets, type Tessellation, type TessLayout } from './tess/uniform.js';
export {
  tessellateAdaptive,
  validateAdaptiveFactors,
  adaptiveCounts,
  adaptiveOutputSize,
  adaptiveFaceInteriorCount,
  adaptiveFaceTriangleCount,
  domainTriangleCount,
  MAX_ADAPTIVE_FACTOR,
  type AdaptiveFactors,
  type AdaptiveCounts,
} from './tess/adaptive.js';
export { parseUsda, isUsdCrate, type UsdaParseOptions, type UsdaParseResult, type UsdaWarning, type UsdStageInfo, type CagePart } from './mesh/usda.js';
export { writeUsda, type UsdaWriteOptions } from './mesh/usdaWrite.js';
export { usdzRootLayer, writeUsdz, type UsdzEntry } from './mesh/usdz.js';
export { readCage, isCageFile, extensionOf, CAGE_EXTENSIONS, type LoadedCage, type ReadCageOptions } from './mesh/formats.js';
export { splitTessellation, gltfDocument, writeGlb, writeGltf, type GltfMeshData, type GltfSplit, type PartRange } from './mesh/gltf.js';
export { parseObj, writeObj, type ObjParseResult, type ObjWarning, type ObjParseOptions, type ObjWriteOptions } from './mesh/obj.js';
export { BUILTIN_CAGES, cubeCage, creasedCubeCage, torusCage, pyramidCage, gridCage, poleCage } from './mesh/builtin.js';
export { type Camera, type Vec3, DEFAULT_FOV_DEG, parseCamera, frameCamera, viewProjection, cameraBasis, transformPoint, bounds } from './gpu/camera.js';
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
export { uploadSurface, markQuadDiagonals, type SurfaceMesh, type UploadedSurface } from './gpu/surface.js';
export { compileDescent, descentBytes, CellKind, cellSize, MAX_MESH_POINTS, type Descent } from './plan/descent.js';
export { DescentEvaluator } from './eval/descentEval.js';
export { GpuDisplacement, type GpuDisplacementOptions } from './gpu/displacement.js';
export { GpuSubdivision, type GpuSubdivisionOptions, type PassTimestampWrites, type TessellationSettings, type EncodedTessellation, type AdaptiveTessellationSettings } from './gpu/subdivision.js';
export { adaptiveFactors, scaleFactors, edgeSampleParam, cullSlopes, ADAPTIVE_DEFAULTS, type AdaptiveSettings, type BoundedSurface } from './tess/factors.js';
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
