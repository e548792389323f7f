/// <reference types="@webgpu/types" preserve="true" />
/**
 * `ccsubdiv/node`: the Node-only helpers — a GPUDevice from Dawn (the `webgpu` package, an
 * optional peer dependency, loaded only when a device is requested), PNG pictures of a surface,
 * and files with the project's error conventions. Everything else is in `ccsubdiv`.
 * @packageDocumentation
 */
export { requestNodeDevice, gpuAvailable, describeAdapter, SWIFTSHADER_ICD, type NodeDevice, type NodeDeviceOptions } from './gpu.js';
export { renderToPng, renderToRgb, parseSize, type RenderPngOptions, type BoundedSurfaceBuffers } from './renderPng.js';
export { rasterize, encodePng, type RasterOptions } from './raster.js';
export { decodePng, decodePngSamples, type DecodedImage, type DecodedSamples } from './pngDecode.js';
export { loadDisplacementMap } from './displacementMap.js';
export { readTextFile, readBinaryFile, readObjFile, writeTextFile, type WriteOptions } from './files.js';
export { readPlanFile, writePlanFile } from './planFile.js';
export { CpuThreads, type CpuThreadsOptions } from './cpuThreads.js';
