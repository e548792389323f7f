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
