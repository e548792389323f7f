/**
 * The cage: what an artist authored, before any connectivity is derived.
 * Plain typed arrays (docs/architecture.md: typed arrays over object graphs), float64 positions.
 */

/** OpenSubdiv `Sdc::Options::VtxBoundaryInterpolation`. */
export type BoundaryInterpolation = 'none' | 'edge-only' | 'edge-and-corner';
/** OpenSubdiv `Sdc::Options::CreasingMethod`: uniform decay (s-1) or Chaikin. */
export type CreasingMethod = 'uniform' | 'chaikin';
/** OpenSubdiv `Sdc::Options::TriangleSubdivision`: plain Catmull-Clark or the smooth-triangle edge rule. */
export type TriangleSubdivision = 'catmark' | 'smooth';

/**
 * OpenSubdiv `Sdc::Options::FVarLinearInterpolation` of the UV channel, in its order (the OBJ tag
 * `facevaryinginterpolateboundary` 0..5): smooth everywhere, sharp corners, plus junctions,
 * plus darts and corner pairs, linear boundaries, bilinear everywhere.
 */
export const FACE_VARYING_MODES = ['none', 'corners-only', 'corners-plus1', 'corners-plus2', 'boundaries', 'all'] as const;
export type FaceVaryingInterpolation = (typeof FACE_VARYING_MODES)[number];

export interface SubdivisionOptions {
  boundary: BoundaryInterpolation;
  creasing: CreasingMethod;
  triangles: TriangleSubdivision;
}

/** Defaults of OpenSubdiv's regression harness (far_utils.h `GetSdcOptions`). */
export const DEFAULT_OPTIONS: Readonly<SubdivisionOptions> = Object.freeze({
  boundary: 'edge-only',
  creasing: 'uniform',
  triangles: 'catmark',
});

export interface Cage {
  /** x, y, z per vertex. */
  positions: Float64Array;
  /** numFaces + 1 offsets into `faceVertices`; face f is faceVertices[faceOffsets[f] .. faceOffsets[f+1]). */
  faceOffsets: Uint32Array;
  /** 0-based vertex indices, counter-clockwise seen from outside. */
  faceVertices: Uint32Array;
  /** Optional texture coordinates (u, v per `vt`) and per-corner indices into them (same layout as faceVertices). */
  uvs?: Float64Array;
  faceUVs?: Uint32Array;
  /** How the UVs are interpolated (absent: corners-plus1, USD's default; see refine/faceVarying.ts). */
  faceVarying?: FaceVaryingInterpolation;
  /** Edge creases: pairs of vertex indices (2 per crease) and one sharpness each (0 smooth, ≥ 10 infinitely sharp). */
  creaseVertices: Uint32Array;
  creaseSharpness: Float32Array;
  /** Vertex sharpness ("corners"): vertex indices and one sharpness each. */
  cornerVertices: Uint32Array;
  cornerSharpness: Float32Array;
  /** Indices of faces tagged as holes. */
  holes: Uint32Array;
  options: SubdivisionOptions;
}

/**
 * The largest coordinate magnitude accepted (positions and texture coordinates). Beyond it
 * the evaluators' sums of weighted points, and the cross products of their derivatives,
 * overflow double precision to infinities and NaNs (a fuzzed 1e308 did); real cages are far
 * inside it. The GPU's float32 has its own, smaller range (GpuSubdivision.setCage).
 */
export const MAX_COORDINATE = 1e150;

export function numVertices(cage: Cage): number {
  return cage.positions.length / 3;
}

export function numFaces(cage: Cage): number {
  return cage.faceOffsets.length - 1;
}

/** A cage from plain arrays: the constructor used by built-in cages and tests. */
export function makeCage(
  positions: ArrayLike<number>,
  faces: ArrayLike<ArrayLike<number>>,
  extra: Partial<Omit<Cage, 'positions' | 'faceOffsets' | 'faceVertices' | 'options'>> & {
    options?: Partial<SubdivisionOptions>;
  } = {},
): Cage {
  const faceOffsets = new Uint32Array(faces.length + 1);
  let total = 0;
  for (let f = 0; f < faces.length; f++) {
    total += faces[f]!.length;
    faceOffsets[f + 1] = total;
  }
  const faceVertices = new Uint32Array(total);
  for (let f = 0, k = 0; f < faces.length; f++) {
    const face = faces[f]!;
    for (let i = 0; i < face.length; i++) faceVertices[k++] = face[i]!;
  }
  const cage: Cage = {
    positions: Float64Array.from(positions),
    faceOffsets,
    faceVertices,
    creaseVertices: extra.creaseVertices ?? new Uint32Array(0),
    creaseSharpness: extra.creaseSharpness ?? new Float32Array(0),
    cornerVertices: extra.cornerVertices ?? new Uint32Array(0),
    cornerSharpness: extra.cornerSharpness ?? new Float32Array(0),
    holes: extra.holes ?? new Uint32Array(0),
    options: { ...DEFAULT_OPTIONS, ...(extra.options ?? {}) },
  };
  if (extra.uvs) cage.uvs = extra.uvs;
  if (extra.faceUVs) cage.faceUVs = extra.faceUVs;
  if (extra.faceVarying) cage.faceVarying = extra.faceVarying;
  return cage;
}
