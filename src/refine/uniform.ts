/**
 * Uniform reference refinement (float64): the cage refined N times with every rule of
 * `rules/`. This is the ground truth the plan, the CPU evaluator and the GPU passes are
 * tested against, and it is tested against OpenSubdiv's `Far::TopologyRefiner`.
 */
import type { Cage, SubdivisionOptions } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { buildTopology } from '../topology/build.js';
import type { Level } from '../topology/level.js';
import { interpolateLevel } from './interpolate.js';
import { refineTopology } from './refineLevel.js';

export interface UniformRefinement {
  /** levels[0] is the cage's topology, levels[k] the k-th refinement. */
  levels: Level[];
  /** positions[k]: x, y, z per vertex of levels[k]. */
  positions: Float64Array[];
  options: SubdivisionOptions;
  warnings: string[];
}

export interface RefineOptions {
  /** Overrides of the cage's own options (from its tags). */
  boundary?: SubdivisionOptions['boundary'];
  creasing?: SubdivisionOptions['creasing'];
  triangles?: SubdivisionOptions['triangles'];
  /** Used in error locations. */
  file?: string;
  /** Refuse (with a `CcError` of kind 'limit') to make more faces than this. Default 2^25. */
  maxFaces?: number;
}

export const DEFAULT_MAX_FACES = 2 ** 25;

/** The most levels we refine to: 4^12 faces per quad is already beyond any memory. */
export const MAX_UNIFORM_LEVEL = 12;

export function refineUniform(cage: Cage, level: number, opts: RefineOptions = {}): UniformRefinement {
  if (!Number.isInteger(level) || level < 0 || level > MAX_UNIFORM_LEVEL) {
    throw new CcError('option', `refinement level must be an integer from 0 to ${MAX_UNIFORM_LEVEL}, got ${level}`);
  }
  const options: SubdivisionOptions = {
    boundary: opts.boundary ?? cage.options.boundary,
    creasing: opts.creasing ?? cage.options.creasing,
    triangles: opts.triangles ?? cage.options.triangles,
  };
  const maxFaces = opts.maxFaces ?? DEFAULT_MAX_FACES;
  // Level 1 has one quad per cage corner; each later level four times as many.
  const facesAtLevel = level === 0 ? cage.faceOffsets.length - 1 : cage.faceVertices.length * 4 ** (level - 1);
  if (facesAtLevel > maxFaces) {
    throw new CcError(
      'limit',
      `level ${level} would make ${facesAtLevel} faces, more than the limit of ${maxFaces}; choose a lower level`,
      opts.file !== undefined ? { file: opts.file } : {},
    );
  }
  const effective: Cage = { ...cage, options };
  const topo = buildTopology(effective, opts.file !== undefined ? { file: opts.file } : {});
  const levels: Level[] = [topo.level];
  const positions: Float64Array[] = [cage.positions];
  for (let k = 1; k <= level; k++) {
    const parent = levels[k - 1]!;
    const child = refineTopology(parent, options.creasing);
    levels.push(child);
    positions.push(interpolateLevel(parent, child, positions[k - 1]!, 3, options));
  }
  return { levels, positions, options, warnings: topo.warnings };
}

/** Faces of a level that have a surface (not holes): indices into the level's faces. */
export function surfaceFaces(level: Level): Uint32Array {
  let n = 0;
  for (let f = 0; f < level.numFaces; f++) if (!level.faceHole[f]) n++;
  const out = new Uint32Array(n);
  for (let f = 0, k = 0; f < level.numFaces; f++) if (!level.faceHole[f]) out[k++] = f;
  return out;
}
