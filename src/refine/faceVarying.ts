/**
 * Face-varying UVs (OBJ `vt` with per-corner indices) as their own cage: the **UV cage**.
 *
 * OpenSubdiv keeps a face-varying channel as "sibling values" per vertex on the mesh's own
 * topology (`Vtr::internal::FVarLevel`) and refines each value with either the mesh's vertex
 * mask (where the values around a vertex match) or one of two boundary rules — *corner* (the
 * value stays) or *crease* (the 1/8, 6/8, 1/8 rule along the two face-varying boundary edges of
 * the value's span, blended with the corner rule while semisharp features decay) — while every
 * edge on a UV seam gets midpoints on each side (`Far::PrimvarRefiner::interpFVarFrom*`).
 *
 * We express the same rules as an ordinary cage and let the existing machinery (topology,
 * rules, refinement, plan, evaluator) do the rest:
 *
 * - a UV-cage vertex per sibling value: per distinct (mesh vertex, uv index) pair, except that a
 *   uv index in separate fans around a vertex may be two siblings, as OpenSubdiv 3.5 numbers
 *   them (see `cornerSiblings`); the same faces in the same order over those vertices, so
 *   refined faces and ptex faces are numbered as the mesh's are, and a sample (ptex face, u, v)
 *   of the UV cage *is* the UV at that sample;
 * - UV seams become boundaries of the UV cage (two faces across a seam have different UV
 *   vertices there), so seam edges are infinitely sharp: midpoints on each side, and a value on
 *   a seam follows the crease rule with the two neighbours along the seam (OpenSubdiv's "crease
 *   end values");
 * - the mesh's edge sharpness (boundaries, creases, non-manifold edges) and vertex sharpness
 *   (corner tags, edge-and-corner boundary corners, non-manifold vertices) are carried over, so
 *   a value whose neighbourhood matches the mesh's gets exactly the mesh's mask, an infinitely
 *   sharp edge inside a span makes it a corner (3 sharp edges), and a semisharp one makes it a
 *   corner that decays to a crease with the same fractional weight;
 * - the face-varying linear-interpolation mode decides which *mismatched* values (those at a
 *   vertex with a seam edge, or on a mesh boundary where the mode linearises boundaries or
 *   corners) are made infinitely sharp corners, with the tests of
 *   `FVarLevel::completeTopologyFromFaceValues` (see `cornerValues` below); `all` makes every
 *   edge and vertex infinitely sharp, which is bilinear subdivision (face centroids, edge
 *   midpoints, vertices stay), and the plan evaluates it as bilinear patches.
 *
 * What the UV cage cannot express exactly: OpenSubdiv's "dependent sharpness" (corners-plus1/2,
 * a vertex with two values of which only one span holds semisharp edges: the other value uses
 * the first one's fractional weight). We give the dependent value a vertex sharpness equal to
 * the largest semisharp edge sharpness of the other span, which is the same weight for a
 * single semisharp edge under uniform creasing.
 */
import {
  type Cage,
  FACE_VARYING_MODES,
  type FaceVaryingInterpolation,
  type SubdivisionOptions,
  numFaces,
  numVertices,
} from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { SHARPNESS_INFINITE, isInfinite, isSemiSharp } from '../rules/crease.js';
import { buildTopology } from '../topology/build.js';
import { refineTopology } from './refineLevel.js';
import { type UniformRefinement, refineUniform } from './uniform.js';
import type { Level } from '../topology/level.js';

export { FACE_VARYING_MODES, type FaceVaryingInterpolation };
/** USD's default (OpenSubdiv's own `Sdc::Options` default is `all`). */
export const DEFAULT_FACE_VARYING: FaceVaryingInterpolation = 'corners-plus1';

export function faceVaryingFromCode(code: number): FaceVaryingInterpolation {
  const m = FACE_VARYING_MODES[code];
  if (m === undefined || !Number.isInteger(code)) {
    throw new CcError('option', `face-varying interpolation must be an integer from 0 to 5, got ${code}`);
  }
  return m;
}

export function parseFaceVarying(name: string): FaceVaryingInterpolation {
  if ((FACE_VARYING_MODES as readonly string[]).includes(name)) return name as FaceVaryingInterpolation;
  if (/^[0-5]$/.test(name)) return FACE_VARYING_MODES[Number(name)]!;
  throw new CcError('option', `face-varying interpolation must be one of ${FACE_VARYING_MODES.join(', ')} (or 0..5), got '${name}'`);
}

export interface UVCage {
  /** The UV cage: positions (u, v, 0), the mesh's faces over UV vertices, sharpness as tags. */
  cage: Cage;
  mode: FaceVaryingInterpolation;
  /** True for `all`: bilinear (build its plan with `bilinear: true`). */
  linear: boolean;
  /** Per UV-cage vertex: its mesh vertex and its uv index (into `cage.uvs` of the mesh). */
  meshVertex: Uint32Array;
  uvIndex: Uint32Array;
  /** Number of UV-cage vertices on a seam or boundary made corners by the mode (for reports). */
  sharpenedValues: number;
}

export interface UVCageOptions {
  mode?: FaceVaryingInterpolation;
  boundary?: SubdivisionOptions['boundary'];
  creasing?: SubdivisionOptions['creasing'];
  triangles?: SubdivisionOptions['triangles'];
  file?: string;
}

/** True when the cage has a complete UV layout (every face corner has a uv index). */
export function hasUVs(cage: Cage): boolean {
  return cage.uvs !== undefined && cage.faceUVs !== undefined && cage.uvs.length >= 2;
}

/** Checks the UV layout against the faces; throws `CcError` naming the face. */
export function validateUVs(cage: Cage, file?: string): void {
  const at = (extra: { face?: number }) => (file !== undefined ? { file, ...extra } : extra);
  const { uvs, faceUVs } = cage;
  if (!uvs || !faceUVs) throw new CcError('topology', 'the cage has no texture coordinates (vt with per-corner indices)', at({}));
  if (uvs.length % 2 !== 0)
    throw new CcError('topology', `cage.uvs has ${uvs.length} numbers; 2 per texture coordinate are needed`, at({}));
  if (faceUVs.length !== cage.faceVertices.length) {
    throw new CcError(
      'topology',
      `${faceUVs.length} texture indices for ${cage.faceVertices.length} face corners; every corner needs one`,
      at({}),
    );
  }
  const nUV = uvs.length / 2;
  for (let f = 0; f < numFaces(cage); f++) {
    for (let k = cage.faceOffsets[f]!; k < cage.faceOffsets[f + 1]!; k++) {
      if (faceUVs[k]! >= nUV)
        throw new CcError(
          'topology',
          `texture index ${faceUVs[k]} is out of range (the cage has ${nUV} texture coordinates)`,
          at({ face: f }),
        );
    }
  }
  for (let i = 0; i < uvs.length; i++) {
    if (!Number.isFinite(uvs[i]!)) throw new CcError('geometry', `texture coordinate ${i >> 1} is not finite`, at({}));
  }
}

/** The UV cage of a cage with UVs (see the file comment). */
export function buildUVCage(cage: Cage, opts: UVCageOptions = {}): UVCage {
  validateUVs(cage, opts.file);
  const mode = opts.mode ?? cage.faceVarying ?? DEFAULT_FACE_VARYING;
  const options: SubdivisionOptions = {
    boundary: opts.boundary ?? cage.options.boundary,
    creasing: opts.creasing ?? cage.options.creasing,
    triangles: opts.triangles ?? cage.options.triangles,
  };
  const mesh = buildTopology({ ...cage, options }, opts.file !== undefined ? { file: opts.file } : {}).level;
  const faceUVs = cage.faceUVs!;
  const uvs = cage.uvs!;
  const nV = numVertices(cage);
  const nCorners = cage.faceVertices.length;

  // UV vertices: distinct (mesh vertex, sibling) pairs in order of first use.
  const sibling = cornerSiblings(mesh, faceUVs);
  const pairId = new Map<number, number>();
  const cornerUV = new Uint32Array(nCorners);
  const meshVertex: number[] = [];
  const uvIndex: number[] = [];
  for (let k = 0; k < nCorners; k++) {
    const v = cage.faceVertices[k]!;
    const key = v * nCorners + sibling[k]!;
    let id = pairId.get(key);
    if (id === undefined) {
      id = meshVertex.length;
      pairId.set(key, id);
      meshVertex.push(v);
      uvIndex.push(faceUVs[k]!);
    }
    cornerUV[k] = id;
  }
  const nW = meshVertex.length;
  const positions = new Float64Array(3 * nW);
  for (let w = 0; w < nW; w++) {
    positions[3 * w] = uvs[2 * uvIndex[w]!]!;
    positions[3 * w + 1] = uvs[2 * uvIndex[w]! + 1]!;
  }

  // The mesh's edge sharpness on the UV edges of every face corner (seam edges appear twice).
  const creaseVertices: number[] = [];
  const creaseSharpness: number[] = [];
  const linear = mode === 'all';
  for (let f = 0; f < mesh.numFaces; f++) {
    const o = mesh.faceOffsets[f]!;
    const n = mesh.faceOffsets[f + 1]! - o;
    for (let i = 0; i < n; i++) {
      const s = linear ? SHARPNESS_INFINITE : mesh.edgeSharpness[mesh.faceEdges[o + i]!]!;
      if (s > 0) {
        creaseVertices.push(cornerUV[o + i]!, cornerUV[o + ((i + 1) % n)]!);
        creaseSharpness.push(s);
      }
    }
  }
  const holes: number[] = [];
  for (let f = 0; f < mesh.numFaces; f++) if (mesh.faceHole[f]) holes.push(f);

  const vertexSharpness = new Float32Array(nW);
  for (let w = 0; w < nW; w++) vertexSharpness[w] = linear ? SHARPNESS_INFINITE : mesh.vertexSharpness[meshVertex[w]!]!;
  let sharpenedValues = 0;
  const uvOptions: SubdivisionOptions = { ...options, boundary: 'edge-only' };
  const makeCage = (): Cage => {
    const corners: number[] = [];
    const cs: number[] = [];
    for (let w = 0; w < nW; w++) {
      if (vertexSharpness[w]! > 0) {
        corners.push(w);
        cs.push(vertexSharpness[w]!);
      }
    }
    return {
      positions,
      faceOffsets: cage.faceOffsets,
      faceVertices: cornerUV,
      creaseVertices: Uint32Array.from(creaseVertices),
      creaseSharpness: Float32Array.from(creaseSharpness),
      cornerVertices: Uint32Array.from(corners),
      cornerSharpness: Float32Array.from(cs),
      holes: Uint32Array.from(holes),
      options: uvOptions,
    };
  };
  if (!linear) {
    const uvLevel = buildTopology(makeCage()).level;
    sharpenedValues = cornerValues(mesh, uvLevel, cornerUV, meshVertex, mode, options, nV, vertexSharpness);
  }
  return {
    cage: makeCage(),
    mode,
    linear,
    meshVertex: Uint32Array.from(meshVertex),
    uvIndex: Uint32Array.from(uvIndex),
    sharpenedValues,
  };
}

/**
 * The sibling of every face corner: which of its vertex's face-varying values the corner uses,
 * numbered as OpenSubdiv 3.5 numbers them (`FVarLevel::completeTopologyFromFaceValues`, the
 * first pass), which is *not* always one sibling per distinct uv index.
 *
 * The faces around the vertex are walked in the mesh's vertex-face order (OpenSubdiv's; the
 * first face's value is sibling 0). A face with the same uv index as the previous face keeps its
 * sibling. Otherwise the uv index is looked up among the siblings found so far and a new sibling
 * is made when it is not there — but while there are exactly two siblings the lookup only
 * compares with sibling 0 (the previous face, whose index differs, is taken to be sibling 1).
 * That holds when the previous face is sibling 1; when it is sibling 0, a return to sibling 1's
 * uv index (indices a b a b around the vertex: a *bowtie* value b, in two fans separated by a's
 * fans) makes a third sibling for the second fan of b. From then on the lookup is complete (the
 * first match), so further fans of b join sibling 1.
 *
 * Each sibling is its own value from then on: refined, tagged (corner, crease with its own
 * end values) and limited on its own, so the UV cage gets one vertex per sibling. A value left
 * in several fans (a above, b's first and later fans) is a "disjoint" span: a corner.
 *
 * Not at a non-manifold mesh vertex: its faces are not in fan order, so two siblings of one uv
 * index may share an edge that OpenSubdiv keeps continuous (it compares uv indices, not
 * siblings, along edges), which the UV cage could only express as a seam. Every value there is
 * a corner, so such siblings keep the same UV at every level: one UV-cage vertex per uv index
 * (a complete lookup) gives the same values.
 */
function cornerSiblings(mesh: Level, faceUVs: Uint32Array): Uint16Array {
  const sibling = new Uint16Array(faceUVs.length);
  const unique: number[] = [];
  for (let v = 0; v < mesh.numVertices; v++) {
    const k0 = mesh.vertexFaceOffsets[v]!;
    const k1 = mesh.vertexFaceOffsets[v + 1]!;
    unique.length = 0;
    const complete = mesh.vertexNonManifold[v] === 1;
    let prevValue = -1;
    let prevSibling = 0;
    for (let k = k0; k < k1; k++) {
      const corner = mesh.faceOffsets[mesh.vertexFaces[k]!]! + mesh.vertexFaceCorner[k]!;
      const t = faceUVs[corner]!;
      let s: number;
      if (k === k0) {
        unique.push(t);
        s = 0;
      } else if (t === prevValue) {
        s = prevSibling;
      } else if (!complete && (unique.length === 1 || (unique.length === 2 && t !== unique[0]))) {
        s = unique.length;
        unique.push(t);
      } else {
        s = unique.indexOf(t);
        if (s < 0) {
          s = unique.length;
          unique.push(t);
        }
      }
      sibling[corner] = s;
      prevValue = t;
      prevSibling = s;
    }
  }
  return sibling;
}

/**
 * Marks the UV values the mode makes infinitely sharp corners (sets `vertexSharpness` to 10),
 * with the tests of OpenSubdiv's `FVarLevel::completeTopologyFromFaceValues` (3.5):
 *
 * - a vertex is *mismatched* when one of its edges is discontinuous in UV (its faces disagree
 *   on the value at either end), or it lies on a mesh boundary and the mode linearises
 *   boundaries (`boundaries`), or it is a boundary vertex with one face, the mode sharpens
 *   corners (anything but `none`) and the mesh's own boundary rule does not already;
 * - at a mismatched vertex every value is a corner when the mode linearises boundaries, the
 *   vertex is infinitely sharp or non-manifold, it has more than two values (corners-plus1/2:
 *   a "junction"), or (corners-plus2, boundaries) it is an interior vertex with one value (a
 *   "dart" where a seam ends); with two values (corners-plus1/2) both are corners when either
 *   span is disjoint, and (corners-plus2) when either spans a single face;
 * - otherwise each value on its own: a corner when its span is disjoint, or spans one face and
 *   the mode is not `none`; else a crease (the UV cage's boundary rule does that by itself).
 *
 * "Disjoint" (a span broken by an infinitely sharp edge or a seam the value continues across,
 * or a sibling in two separate spans) is, in the UV cage, a non-manifold UV vertex or one with
 * an infinitely sharp interior edge — both already corners there, so only the two-value rule
 * needs it explicitly. The value count is OpenSubdiv's sibling count (`cornerSiblings`).
 */
function cornerValues(
  mesh: Level,
  uv: Level,
  cornerUV: Uint32Array,
  meshVertex: number[],
  mode: FaceVaryingInterpolation,
  options: SubdivisionOptions,
  nV: number,
  vertexSharpness: Float32Array,
): number {
  const linearBoundaries = mode === 'boundaries';
  const dependent = mode === 'corners-plus1' || mode === 'corners-plus2';
  const fvarCornersSharp = mode !== 'none';
  const makeSmoothCornersSharp = options.boundary !== 'edge-and-corner' && fvarCornersSharp;
  const sharpenBothIfOneCorner = mode === 'corners-plus2';
  const sharpenDarts = sharpenBothIfOneCorner || linearBoundaries;

  // Values per mesh vertex (CSR over UV vertices).
  const valueOffsets = new Uint32Array(nV + 1);
  for (const v of meshVertex) valueOffsets[v + 1]!++;
  for (let v = 0; v < nV; v++) valueOffsets[v + 1]! += valueOffsets[v]!;
  const fill = valueOffsets.slice(0, nV);
  const values = new Uint32Array(meshVertex.length);
  meshVertex.forEach((v, w) => (values[fill[v]!++] = w));

  // Mismatched vertices: both ends of every edge whose faces disagree on a value.
  const mismatched = new Uint8Array(nV);
  for (let e = 0; e < mesh.numEdges; e++) {
    const f0 = mesh.edgeFaceOffsets[e]!;
    const fCount = mesh.edgeFaceOffsets[e + 1]! - f0;
    if (fCount < 2) continue;
    const a = mesh.edgeVertices[2 * e]!;
    let ua = -1;
    let ub = -1;
    let discts = false;
    for (let i = 0; i < fCount && !discts; i++) {
      const f = mesh.edgeFaces[f0 + i]!;
      const j = mesh.edgeFaceEdge[f0 + i]!;
      const o = mesh.faceOffsets[f]!;
      const n = mesh.faceOffsets[f + 1]! - o;
      let x = cornerUV[o + j]!;
      let y = cornerUV[o + ((j + 1) % n)]!;
      if (mesh.faceVertices[o + j] !== a) [x, y] = [y, x];
      if (i === 0) {
        ua = x;
        ub = y;
      } else discts = x !== ua || y !== ub;
    }
    if (discts) {
      mismatched[a] = 1;
      mismatched[mesh.edgeVertices[2 * e + 1]!] = 1;
    }
  }
  const isBoundary = (v: number): boolean => {
    for (let k = mesh.vertexEdgeOffsets[v]!; k < mesh.vertexEdgeOffsets[v + 1]!; k++) {
      const e = mesh.vertexEdges[k]!;
      if (mesh.edgeFaceOffsets[e + 1]! - mesh.edgeFaceOffsets[e]! === 1) return true;
    }
    return false;
  };
  const faceCount = (lv: Level, v: number) => lv.vertexFaceOffsets[v + 1]! - lv.vertexFaceOffsets[v]!;
  /** The span of a UV value is disjoint, or (second) holds semisharp interior edges: their largest sharpness. */
  const span = (w: number): { disjoint: boolean; semiSharp: number } => {
    let disjoint = uv.vertexNonManifold[w] === 1;
    let semiSharp = 0;
    for (let k = uv.vertexEdgeOffsets[w]!; k < uv.vertexEdgeOffsets[w + 1]!; k++) {
      const e = uv.vertexEdges[k]!;
      if (uv.edgeFaceOffsets[e + 1]! - uv.edgeFaceOffsets[e]! < 2) continue; // a seam or boundary: the span's end
      const s = uv.edgeSharpness[e]!;
      if (isInfinite(s)) disjoint = true;
      else if (isSemiSharp(s)) semiSharp = Math.max(semiSharp, s);
    }
    return { disjoint, semiSharp };
  };

  let sharpened = 0;
  const sharpen = (w: number): void => {
    if (vertexSharpness[w]! < SHARPNESS_INFINITE) sharpened++;
    vertexSharpness[w] = SHARPNESS_INFINITE;
  };
  for (let v = 0; v < nV; v++) {
    const boundary = isBoundary(v);
    const fCount = faceCount(mesh, v);
    if (!mismatched[v] && boundary && fCount > 0) {
      if (linearBoundaries || (fCount === 1 && makeSmoothCornersSharp)) mismatched[v] = 1;
    }
    if (!mismatched[v]) continue;
    const w0 = valueOffsets[v]!;
    const nValues = valueOffsets[v + 1]! - w0;
    let allSharp =
      linearBoundaries ||
      isInfinite(mesh.vertexSharpness[v]!) ||
      mesh.vertexNonManifold[v] === 1 ||
      (dependent && nValues > 2) ||
      (sharpenDarts && nValues === 1 && !boundary);
    if (!allSharp && dependent && nValues === 2) {
      const a = values[w0]!;
      const b = values[w0 + 1]!;
      const sa = span(a);
      const sb = span(b);
      allSharp = sa.disjoint || sb.disjoint;
      if (sharpenBothIfOneCorner) allSharp ||= faceCount(uv, a) === 1 || faceCount(uv, b) === 1;
      if (!allSharp && sa.semiSharp > 0 !== sb.semiSharp > 0) {
        // Dependent sharpness: the plain value follows the other one's decay (see the file comment).
        const [plain, s] = sa.semiSharp > 0 ? [b, sa.semiSharp] : [a, sb.semiSharp];
        vertexSharpness[plain] = Math.max(vertexSharpness[plain]!, s);
      }
    }
    for (let i = 0; i < nValues; i++) {
      const w = values[w0 + i]!;
      if (allSharp || span(w).disjoint || (faceCount(uv, w) === 1 && fvarCornersSharp)) sharpen(w);
    }
  }
  return sharpened;
}

/**
 * Uniform refinement of a UV cage to `level` (float64; positions are (u, v, 0)). Mode `all` is
 * bilinear subdivision — face points are centroids, edge points midpoints, vertices stay — as
 * OpenSubdiv's linear face-varying rule (`PrimvarRefiner`, `isLinearFVar`) at every level.
 */
export function refineUV(uv: UVCage, level: number): UniformRefinement {
  if (!uv.linear) return refineUniform(uv.cage, level);
  const r = refineUniform(uv.cage, 0);
  for (let k = 1; k <= level; k++) {
    const parent = r.levels[k - 1]!;
    const child = refineTopology(parent, r.options.creasing);
    r.levels.push(child);
    r.positions.push(bilinearStep(parent, r.positions[k - 1]!));
  }
  return r;
}

/** One bilinear subdivision step of (x, y, z) points: vertices, then face centroids, then edge midpoints. */
function bilinearStep(parent: Level, src: Float64Array): Float64Array {
  const nV = parent.numVertices;
  const nF = parent.numFaces;
  const dst = new Float64Array(3 * (nV + nF + parent.numEdges));
  dst.set(src.subarray(0, 3 * nV));
  for (let f = 0; f < nF; f++) {
    const o = parent.faceOffsets[f]!;
    const n = parent.faceOffsets[f + 1]! - o;
    for (let i = 0; i < n; i++) {
      const v = parent.faceVertices[o + i]!;
      for (let c = 0; c < 3; c++) dst[3 * (nV + f) + c]! += src[3 * v + c]! / n;
    }
  }
  for (let e = 0; e < parent.numEdges; e++) {
    const a = parent.edgeVertices[2 * e]!;
    const b = parent.edgeVertices[2 * e + 1]!;
    for (let c = 0; c < 3; c++) dst[3 * (nV + nF + e) + c] = 0.5 * src[3 * a + c]! + 0.5 * src[3 * b + c]!;
  }
  return dst;
}

/** UVs (u, v per corner) of every face corner of a level's faces, from its UV-cage positions (3 per vertex). */
export function cornerUVs(level: Level, positions: Float64Array): Float64Array {
  const out = new Float64Array(2 * level.faceVertices.length);
  for (let k = 0; k < level.faceVertices.length; k++) {
    const w = level.faceVertices[k]!;
    out[2 * k] = positions[3 * w]!;
    out[2 * k + 1] = positions[3 * w + 1]!;
  }
  return out;
}

/**
 * Bowtie UV values: UV-cage vertices whose faces do not form one fan although their mesh
 * vertex's do (a sibling left in two or more separate fans around a vertex). They are corners,
 * as in OpenSubdiv. Fans that OpenSubdiv 3.5 numbers as values of their own (`cornerSiblings`)
 * are separate UV-cage vertices and not counted.
 */
export function bowtieUVs(uv: UVCage): number {
  const u = buildTopology(uv.cage).level;
  const meshNonManifold = new Set<number>();
  for (let w = 0; w < u.numVertices; w++) if (u.vertexNonManifold[w]) meshNonManifold.add(w);
  if (meshNonManifold.size === 0) return 0;
  // A UV vertex is a bowtie when it is non-manifold but no mesh edge through it is.
  let n = 0;
  for (const w of meshNonManifold) {
    let nonManifoldEdge = false;
    for (let k = u.vertexEdgeOffsets[w]!; k < u.vertexEdgeOffsets[w + 1]!; k++)
      if (u.edgeNonManifold[u.vertexEdges[k]!]) nonManifoldEdge = true;
    if (!nonManifoldEdge) n++;
  }
  return n;
}
