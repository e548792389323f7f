/**
 * The plan: import-time analysis of a cage into regions of the limit surface, as plain typed
 * arrays (ready to upload and to serialise). The article's algorithm (../shared/seed/,
 * docs/architecture.md "The algorithm in our words"):
 *
 * - Every ptex face is split into 4^d regions (cells) at depth d ∈ {0, 1, 2}: a quad that is
 *   a regular patch as it is → 1 region (*regular*); a quad whose four level-1 cells can all
 *   be resolved → 4 (*Subdiv-1*); any other quad → 16 (*Subdiv-2*); a triangle or n-gon is n
 *   ptex faces (its level-1 quads), each split once more → 4n regions (*triangle*: 12,
 *   *n-gon*: 4n), all at level 2.
 * - A cell is a **patch** when it is a regular patch at its level (bicubic B-spline with full
 *   crease lines or boundaries along its grid lines, eval/bspline.ts): 16 control points.
 * - A cell with exactly one irregular corner whose 2-ring is clean is a section of that
 *   vertex's **irregular ring** (6n + 1 points for valence n), shared by the n cells around
 *   it; the evaluator iterates Catmull-Clark on the ring alone down to the finest level.
 * - Anything else left at level 2 (two irregular corners, non-manifold neighbourhoods) is a
 *   **local** region: a local mesh around one of its irregular corners (the anchor: faces
 *   within two rings of the anchor's one-ring, shared by every cell at that vertex), refined
 *   the same way.
 *
 * Every control point is a stencil (weights over cage vertices, and over shared points for
 * large faces and valences: Plan.stencilVertices) of a level-0, -1 or -2 point.
 */
import { type Cage, type SubdivisionOptions, numFaces } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type GlobalLevel, childIds, refinedGlobal } from '../refine/childIds.js';
import { SHARPNESS_INFINITE } from '../rules/crease.js';
import { refineTopology } from '../refine/refineLevel.js';
import { buildTopology } from '../topology/build.js';
import type { Level } from '../topology/level.js';
import { SubLevelScratch, faceRings, restrictLevel } from '../topology/subLevel.js';
import {
  anchorNeighbourhood,
  faceNeighbourhood,
  gatherGrid,
  irregularCorners,
  isRegularPatch,
  lineSharpness,
  ringIsClean,
} from './regular.js';
import { Growable } from './growable.js';
import { PackedIds } from './packedIds.js';
import { StencilBuilder } from './stencils.js';
import { WeightRows } from './weightRows.js';

/** How a base face is split (`Plan.faceKind`). */
export const FaceKind = { Hole: 0, Regular: 1, Subdiv1: 2, Subdiv2: 3, Triangle: 4, Ngon: 5 } as const;
export type FaceKind = (typeof FaceKind)[keyof typeof FaceKind];
export const FACE_KIND_NAMES = ['hole', 'regular', 'subdiv-1', 'subdiv-2', 'triangle', 'n-gon'] as const;

/** What a region is (`Plan.regionKind`). */
export const RegionKind = { None: 0, Patch: 1, Ring: 2, Local: 3 } as const;
export type RegionKind = (typeof RegionKind)[keyof typeof RegionKind];

export interface PlanOptions {
  /** Finest level of the ring iteration (absolute level); default 10, OpenSubdiv's isolation level (the innermost cells are its end-cap cells). */
  finestLevel?: number;
  boundary?: SubdivisionOptions['boundary'];
  creasing?: SubdivisionOptions['creasing'];
  triangles?: SubdivisionOptions['triangles'];
  file?: string;
  /**
   * Bilinear surface (a face-varying channel in mode `all`, refine/faceVarying.ts): every ptex
   * face is one patch over its four corners (level 0 for quads, level 1 for the sub-faces of
   * other faces) with infinitely sharp lines on all four sides — exactly bilinear. The cage
   * should have every edge and vertex infinitely sharp, so that its refinement is bilinear too.
   */
  bilinear?: boolean;
  /**
   * Stencils of more entries than this are shared rows (default SHARED_STENCIL_SIZE; Infinity:
   * every stencil over cage vertices, quadratic near large faces — for tests and measurements).
   */
  stencilShareAbove?: number;
  /**
   * Called now and then while the plan is built: `stage` 'plan' (the faces) then 'stencils',
   * `fraction` from 0 to 1 within it. For progress bars (the viewer's loader worker, the CLI's
   * progress line); not stored.
   */
  onProgress?: ProgressCallback;
  /**
   * Cage faces refined at a time (default PLAN_CHUNK_FACES): the builder's working memory is
   * that of one chunk and its margin. The plan does not depend on it; Infinity refines the
   * whole cage at once (what the tests compare the chunked build against).
   */
  chunkFaces?: number;
  /** Vertex-rings of margin around a chunk (default CHUNK_MARGIN_RINGS; fewer give wrong plans: for the tests that show it matters). */
  chunkMarginRings?: number;
}

/** A long build's progress: its stage and the fraction of it done (0 to 1). */
export type ProgressCallback = (stage: string, fraction: number) => void;

/** Calls to a ProgressCallback per stage: about this many, plus the last (cheap next to the work). */
const PROGRESS_STEPS = 64;

export interface Plan {
  options: SubdivisionOptions;
  finestLevel: number;
  numBaseVertices: number;
  /**
   * The cage's level-0 topology, as this plan built it (with the plan's options): what
   * GpuSubdivision and the CPU tessellators take beside the plan, so no caller rebuilds it.
   * Not plan payload: `planBytes` counts the tables only.
   */
  base: Level;

  /** Per base face: `FaceKind`, and its first ptex face. */
  faceKind: Uint8Array;
  facePtexOffset: Uint32Array;

  /** Per ptex face: depth d (4^d regions, row-major cells), first region, level of the root quad (0 or 1). */
  ptexDepth: Uint8Array;
  ptexRegionOffset: Uint32Array;
  ptexRootLevel: Uint8Array;

  /** Per region: `RegionKind`, level, patch or local-mesh index, and the cell's face in its local mesh. */
  regionKind: Uint8Array;
  regionLevel: Uint8Array;
  regionIndex: Uint32Array;
  regionLocalFace: Uint32Array;

  /** Per patch: 16 point ids (row-major grid, i along u; −1 beyond an infinitely sharp line). */
  patchPoints: Int32Array;
  /**
   * The sharpness of each patch's grid lines [u = 0, u = 1, v = 0, v = 1], stored once per
   * distinct four (weightRows.ts; a cage has a handful: all zero where nothing is creased):
   * patch p's four are `patchSharpnessRows[patchSharpnessOffsets[p] + i]`, i < 4.
   */
  patchSharpnessOffsets: Uint32Array;
  patchSharpnessRows: Float32Array;

  /**
   * Points: stencils (CSR) over cage vertices — a source s < numBaseVertices — and over points
   * of earlier waves — s ≥ numBaseVertices names point s − numBaseVertices, the numbering of
   * the GPU's point buffer (cage vertices, then points). A stencil of more than
   * SHARED_STENCIL_SIZE entries is not copied into the stencils that use it but named by them
   * (stencils.ts: what keeps an n-gon's or a pole's stencils linear); cages without such
   * stencils have one wave, every source a cage vertex.
   *
   * Weights are float64, stored once per distinct row (weightRows.ts: a big cage has a few
   * hundred): entry k of point i, k in [stencilOffsets[i], stencilOffsets[i + 1]), weighs
   * `stencilWeightRows[stencilWeightOffsets[i] + k − stencilOffsets[i]]`. The GPU upload
   * expands and narrows them.
   */
  stencilOffsets: Uint32Array;
  stencilVertices: Uint32Array;
  /** Per point: where its weights start in stencilWeightRows. */
  stencilWeightOffsets: Uint32Array;
  /** The distinct weight rows, end to end. */
  stencilWeightRows: Float64Array;
  /** Points per wave: wave w is points [pointWaveOffsets[w], pointWaveOffsets[w + 1]) and names only points of waves before it. */
  pointWaveOffsets: Uint32Array;

  /**
   * Local meshes (rings and local regions), each a small cage over points: vertices (point
   * ids), faces (CSR over local vertex indices), crease and corner tags, and for rings the
   * local index of the irregular vertex (−1 for other local meshes).
   */
  localVertexOffsets: Uint32Array;
  localVertexPoints: Uint32Array;
  localFaceOffsets: Uint32Array; // per local mesh: range of faces in localFaceVertexOffsets
  localFaceVertexOffsets: Uint32Array; // per face: range in localFaceVertices
  localFaceVertices: Uint32Array;
  localCreaseOffsets: Uint32Array; // per local mesh: range of creases
  localCreaseVertices: Uint32Array; // 2 local indices per crease
  localCreaseSharpness: Float32Array;
  localCornerOffsets: Uint32Array;
  localCornerVertices: Uint32Array;
  localCornerSharpness: Float32Array;
  localCenter: Int32Array;
  /** For local meshes shared by the cells around one irregular vertex: its local index (else −1). */
  localAnchor: Int32Array;
}

export const DEFAULT_FINEST_LEVEL = 10;

/**
 * Stencils of more entries than this are shared rows, named by the stencils that use them
 * (stencils.ts). Above every stencil of the shared OpenSubdiv shapes but catmark_pole360's (the
 * largest there: 29 entries), so ordinary cages keep one wave of stencils over cage vertices.
 */
export const SHARED_STENCIL_SIZE = 64;

/** Byte size of the plan's typed arrays (the tables; not `base`, the cage's topology kept beside them). */
export function planBytes(plan: Plan): number {
  let n = 0;
  for (const v of Object.values(plan)) if (ArrayBuffer.isView(v)) n += v.byteLength;
  return n;
}

/** Patch p's four line sharpnesses [u = 0, u = 1, v = 0, v = 1]: a view of its shared row (of a plan or a descent). */
export function patchLineSharpness(t: Pick<Plan, 'patchSharpnessOffsets' | 'patchSharpnessRows'>, p: number): Float32Array {
  const o = t.patchSharpnessOffsets[p]!;
  return t.patchSharpnessRows.subarray(o, o + 4);
}

/** Counts for reports: faces by kind, regions by kind, rings, points, stencil entries. */
export function planStats(plan: Plan) {
  const faces: Record<string, number> = {};
  for (const k of plan.faceKind) faces[FACE_KIND_NAMES[k]!] = (faces[FACE_KIND_NAMES[k]!] ?? 0) + 1;
  const regions = { patch: 0, ring: 0, local: 0, none: 0 };
  for (const k of plan.regionKind) {
    if (k === RegionKind.Patch) regions.patch++;
    else if (k === RegionKind.Ring) regions.ring++;
    else if (k === RegionKind.Local) regions.local++;
    else regions.none++;
  }
  let rings = 0;
  for (const c of plan.localCenter) if (c >= 0) rings++;
  return {
    faces,
    ptexFaces: plan.ptexDepth.length,
    regions,
    patches: plan.patchSharpnessOffsets.length,
    rings,
    localMeshes: plan.localCenter.length - rings,
    points: plan.stencilOffsets.length - 1,
    stencilEntries: plan.stencilVertices.length,
    bytes: planBytes(plan),
  };
}

/** A bilinear patch's lines: infinitely sharp on all four sides, so its curves are linear. */
const BILINEAR_SHARPNESS = Float32Array.of(SHARPNESS_INFINITE, SHARPNESS_INFINITE, SHARPNESS_INFINITE, SHARPNESS_INFINITE);

const QUADRANT_CORNER = [0, 1, 3, 2]; // cell (x, y) of a quad → child at corner: (0,0)→0 (1,0)→1 (0,1)→3 (1,1)→2

/** The faces of the 2^d × 2^d cells of quad `f` at level `l` (row-major), at level l + d. */
function cellFaces(levels: Level[], l: number, f: number, d: number): number[] {
  if (d === 0) return [f];
  const n = 1 << d;
  const out = new Array<number>(n * n);
  const half = n >> 1;
  for (let qy = 0; qy < 2; qy++) {
    for (let qx = 0; qx < 2; qx++) {
      const child = levels[l]!.faceOffsets[f]! + QUADRANT_CORNER[qy * 2 + qx]!;
      const sub = cellFaces(levels, l + 1, child, d - 1);
      for (let y = 0; y < half; y++) for (let x = 0; x < half; x++) out[(qy * half + y) * n + qx * half + x] = sub[y * half + x]!;
    }
  }
  return out;
}

/**
 * Cage faces refined together (PlanOptions.chunkFaces): the plan builder refines the faces that
 * need levels 1 and 2 a chunk at a time, never the whole cage, so its working memory is that of
 * one chunk however large the cage (docs/robustness.md, "Scaling"). 8 k faces and their margin
 * refine to about 40 MB; the margin costs about 20 % more refinement on the scaling cage.
 */
export const PLAN_CHUNK_FACES = 8192;

/**
 * Vertex-rings of cage faces around a chunk's faces that its refinement holds: everything a
 * face f's regions read lies within them, exactly as in the refinement of the whole cage. The
 * local meshes of f's level-2 cells (an anchor's 3-ring at most) lie in the cage faces one ring
 * around f; the level-1 masks of their points read level-1 neighbourhoods one ring further;
 * the level-0 masks of those level-1 points, and the tags they read (Chaikin's sharpness of a
 * half edge reads the edges at its end), need the whole one-ring of cage vertices two rings
 * out: three rings. test/plan/chunks.test.ts holds one-face chunks to the whole cage byte for
 * byte; with one ring they differ (on the shared shapes, two rings already agree).
 */
export const CHUNK_MARGIN_RINGS = 3;

/**
 * Levels of a part of the cage, and the global id (in the refinement of the whole cage) of
 * each of their vertices and faces (null: the ids are global, the part is the whole level).
 */
interface Part {
  levels: Level[];
  vertexIds: (Uint32Array | null)[];
  faceIds: (Uint32Array | null)[];
}

/** Thrown inside the chunked build when a stencil would be a shared row: the whole-cage build takes over. */
const NEEDS_SHARED_ROWS = Symbol('shared rows');

export function buildPlan(cage: Cage, opts: PlanOptions = {}): Plan {
  const options: SubdivisionOptions = {
    boundary: opts.boundary ?? cage.options.boundary,
    creasing: opts.creasing ?? cage.options.creasing,
    triangles: opts.triangles ?? cage.options.triangles,
  };
  const finestLevel = opts.finestLevel ?? DEFAULT_FINEST_LEVEL;
  if (!Number.isInteger(finestLevel) || finestLevel < 2 || finestLevel > 16) {
    throw new CcError('option', `finest level must be an integer from 2 to 16, got ${finestLevel}`);
  }
  const chunkFaces = opts.chunkFaces ?? PLAN_CHUNK_FACES;
  if (!(chunkFaces === Number.POSITIVE_INFINITY || (Number.isInteger(chunkFaces) && chunkFaces >= 1))) {
    throw new CcError('option', `chunk size must be a whole number of faces from 1 (or Infinity), got ${chunkFaces}`);
  }
  const topo = buildTopology({ ...cage, options }, opts.file !== undefined ? { file: opts.file } : {});
  // Progress never runs backwards, even when the whole-cage build takes over from the chunked one.
  const user = opts.onProgress;
  const reached = new Map<string, number>();
  const onProgress: ProgressCallback | undefined = user
    ? (stage, fraction) => {
        const f = Math.max(reached.get(stage) ?? 0, fraction);
        reached.set(stage, f);
        user(stage, f);
      }
    : undefined;
  if (chunkFaces < numFaces(cage)) {
    try {
      return buildPlanOf(topo.level, options, finestLevel, opts, onProgress, chunkFaces);
    } catch (e) {
      // Shared rows (large faces and valences) are numbered in the order the whole-cage
      // build names them, after every other point: that build does them.
      if (e !== NEEDS_SHARED_ROWS) throw e;
    }
  }
  return buildPlanOf(topo.level, options, finestLevel, opts, onProgress, Number.POSITIVE_INFINITY);
}

function buildPlanOf(
  l0: Level,
  options: SubdivisionOptions,
  finestLevel: number,
  opts: PlanOptions,
  onProgress: ProgressCallback | undefined,
  chunkFaces: number,
): Plan {
  const nF = l0.numFaces;
  const whole = chunkFaces >= nF;
  const shareAbove = opts.stencilShareAbove ?? SHARED_STENCIL_SIZE;
  const g0: GlobalLevel = {
    numVertices: l0.numVertices,
    numFaces: nF,
    numEdges: l0.numEdges,
    numCorners: l0.faceVertices.length,
    firstCorner: (f) => l0.faceOffsets[f]!,
  };
  const g1 = refinedGlobal(g0);
  const g2 = refinedGlobal(g1);
  const globalVertices = [g0.numVertices, g1.numVertices, g2.numVertices];

  // The whole cage's levels (whole), or level 0 alone for the regular faces of chunks.
  const wholePart: Part | null = whole
    ? (() => {
        const l1 = refineTopology(l0, options.creasing);
        return { levels: [l0, l1, refineTopology(l1, options.creasing)], vertexIds: [null, null, null], faceIds: [null, null, null] };
      })()
    : null;
  const basePart: Part = wholePart ?? { levels: [l0], vertexIds: [null], faceIds: [null] };
  const marginRings = opts.chunkMarginRings ?? CHUNK_MARGIN_RINGS;
  const scratch = whole ? null : new SubLevelScratch(l0);
  const faceMark = whole ? null : new Uint8Array(nF);
  const vertexMark = whole ? null : new Uint8Array(l0.numVertices);
  /** The levels 0 … 2 (1 for bilinear plans) of the faces `need` and their margin. */
  const chunkPart = (need: number[]): Part => {
    const s0 = restrictLevel(scratch!, faceRings(l0, need, marginRings, faceMark!, vertexMark!));
    const s1 = refineTopology(s0.level, options.creasing);
    const ids1 = childIds(s0.level, s0, g0, s1);
    if (opts.bilinear) return { levels: [s0.level, s1], vertexIds: [s0.vertices, ids1.vertices], faceIds: [s0.faces, ids1.faces] };
    const s2 = refineTopology(s1, options.creasing);
    const ids2 = childIds(s1, ids1, g1, s2);
    return {
      levels: [s0.level, s1, s2],
      vertexIds: [s0.vertices, ids1.vertices, ids2.vertices],
      faceIds: [s0.faces, ids1.faces, ids2.faces],
    };
  };
  const globalVertex = (P: Part, k: number, v: number): number => {
    const ids = P.vertexIds[k];
    return ids ? ids[v]! : v;
  };
  const globalFace = (P: Part, k: number, f: number): number => {
    const ids = P.faceIds[k];
    return ids ? ids[f]! : f;
  };

  const faceKind = new Uint8Array(nF);
  const facePtexOffset = new Uint32Array(nF + 1);
  const ptexDepth = new Growable(Uint8Array);
  const ptexRootLevel = new Growable(Uint8Array);
  const ptexRegionOffset = new Growable(Uint32Array);
  ptexRegionOffset.push(0);
  const regionKind = new Growable(Uint8Array);
  const regionLevel = new Growable(Uint8Array);
  const regionIndex = new Growable(Uint32Array);
  const regionLocalFace = new Growable(Uint32Array);
  const patchPoints = new PackedIds();
  const patchSharpnessOffsets = new Growable(Uint32Array);
  const sharpnessRows = new WeightRows(Float32Array);

  // Points, deduplicated by (level, global vertex): per level an index over the whole level's
  // vertices (id + 1; 4 bytes per vertex, a tenth of a Map entry), and per point its level, its
  // global vertex and (for the chunk being built) its vertex in the chunk's levels.
  const pointIndex: (Int32Array | null)[] = [null, null, null];
  const pointLevel = new Growable(Uint8Array);
  const pointVertex = new Growable(Uint32Array);
  const pointInPart = new Growable(Uint32Array);
  let partFirstPoint = 0;
  const pointOf = (P: Part, level: number, v: number): number => {
    const g = globalVertex(P, level, v);
    let index = pointIndex[level];
    if (!index) index = pointIndex[level] = new Int32Array(globalVertices[level]!);
    let id = index[g]! - 1;
    if (id < 0) {
      id = pointLevel.length;
      index[g] = id + 1;
      pointLevel.push(level);
      pointVertex.push(g);
      pointInPart.push(v);
    }
    return id;
  };

  // Local meshes, and the global id of each of their faces (ascending per mesh: found by bisection).
  const local = {
    vertexOffsets: new Growable(Uint32Array),
    vertexPoints: new Growable(Uint32Array),
    faceOffsets: new Growable(Uint32Array),
    faceVertexOffsets: new Growable(Uint32Array),
    faceVertices: new Growable(Uint32Array),
    faceIds: new Growable(Uint32Array),
    creaseOffsets: new Growable(Uint32Array),
    creaseVertices: new Growable(Uint32Array),
    creaseSharpness: new Growable(Float32Array),
    cornerOffsets: new Growable(Uint32Array),
    cornerVertices: new Growable(Uint32Array),
    cornerSharpness: new Growable(Float32Array),
    center: new Growable(Int32Array),
    anchor: new Growable(Int32Array),
  };
  for (const g of [local.vertexOffsets, local.faceOffsets, local.faceVertexOffsets, local.creaseOffsets, local.cornerOffsets]) g.push(0);
  const meshKey = (k: number, g: number) => k * 2 ** 32 + g;
  const ringIds = new Map<number, number>();
  const anchorIds = new Map<number, number>();
  /** The local face of mesh `mesh` that is global face `g` of its level. */
  const localFaceOf = (mesh: number, g: number): number => {
    const first = local.faceOffsets.get(mesh);
    let lo = first;
    let hi = local.faceOffsets.get(mesh + 1) - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (local.faceIds.get(mid) < g) lo = mid + 1;
      else hi = mid;
    }
    return lo - first;
  };
  const addLocalMesh = (P: Part, k: number, faces: number[], center: number, anchor = -1): number => {
    const lv = P.levels[k]!;
    const localOf = new Map<number, number>();
    const edges = new Set<number>();
    for (const f of faces) {
      local.faceIds.push(globalFace(P, k, f));
      for (let q = lv.faceOffsets[f]!; q < lv.faceOffsets[f + 1]!; q++) {
        const v = lv.faceVertices[q]!;
        if (!localOf.has(v)) {
          localOf.set(v, localOf.size);
          local.vertexPoints.push(pointOf(P, k, v));
        }
        local.faceVertices.push(localOf.get(v)!);
        edges.add(lv.faceEdges[q]!);
      }
      local.faceVertexOffsets.push(local.faceVertices.length);
    }
    for (const e of [...edges].sort((a, b) => a - b)) {
      const s = lv.edgeSharpness[e]!;
      if (s > 0) {
        local.creaseVertices.push(localOf.get(lv.edgeVertices[2 * e]!)!);
        local.creaseVertices.push(localOf.get(lv.edgeVertices[2 * e + 1]!)!);
        local.creaseSharpness.push(s);
      }
    }
    for (const [v, i] of localOf) {
      const s = lv.vertexSharpness[v]!;
      if (s > 0) {
        local.cornerVertices.push(i);
        local.cornerSharpness.push(s);
      }
    }
    local.vertexOffsets.push(local.vertexPoints.length);
    local.faceOffsets.push(local.faceVertexOffsets.length - 1);
    local.creaseOffsets.push(local.creaseSharpness.length);
    local.cornerOffsets.push(local.cornerSharpness.length);
    local.center.push(center >= 0 ? localOf.get(center)! : -1);
    local.anchor.push(anchor >= 0 ? localOf.get(anchor)! : -1);
    return local.center.length - 1;
  };

  const grid = new Int32Array(16);
  const sharp = new Float32Array(4);
  const resolvable = (P: Part, k: number, f: number): boolean => {
    const lv = P.levels[k]!;
    if (isRegularPatch(lv, f)) return true;
    const irr = irregularCorners(lv, f);
    return irr.length === 1 && ringIsClean(lv, lv.faceVertices[lv.faceOffsets[f]! + irr[0]!]!);
  };
  const emitRegion = (P: Part, k: number, f: number): void => {
    const lv = P.levels[k]!;
    regionLevel.push(k);
    if (lv.faceHole[f]) {
      regionKind.push(RegionKind.None);
      regionIndex.push(0);
      regionLocalFace.push(0);
      return;
    }
    if (isRegularPatch(lv, f)) {
      gatherGrid(lv, f, grid);
      lineSharpness(lv, f, sharp);
      regionKind.push(RegionKind.Patch);
      regionIndex.push(patchSharpnessOffsets.length);
      regionLocalFace.push(0);
      for (let i = 0; i < 16; i++) patchPoints.push(grid[i]! >= 0 ? pointOf(P, k, grid[i]!) : -1);
      patchSharpnessOffsets.push(sharpnessRows.add(sharp));
      return;
    }
    const irr = irregularCorners(lv, f);
    const corner = irr.length === 1 ? lv.faceVertices[lv.faceOffsets[f]! + irr[0]!]! : -1;
    if (corner >= 0 && ringIsClean(lv, corner)) {
      const key = meshKey(k, globalVertex(P, k, corner));
      let ring = ringIds.get(key);
      if (ring === undefined) {
        ring = addLocalMesh(P, k, faceNeighbourhood(lv, [corner]), corner);
        ringIds.set(key, ring);
      }
      regionKind.push(RegionKind.Ring);
      regionIndex.push(ring);
      regionLocalFace.push(localFaceOf(ring, globalFace(P, k, f)));
      return;
    }
    // Shared by all cells around one irregular corner (the anchor): its 3-ring.
    const anchor = lv.faceVertices[lv.faceOffsets[f]! + (irr[0] ?? 0)]!; // a non-patch cell always has one
    const key = meshKey(k, globalVertex(P, k, anchor));
    let mesh = anchorIds.get(key);
    if (mesh === undefined) {
      mesh = addLocalMesh(P, k, anchorNeighbourhood(lv, anchor), -1, anchor);
      anchorIds.set(key, mesh);
    }
    regionKind.push(RegionKind.Local);
    regionIndex.push(mesh);
    regionLocalFace.push(localFaceOf(mesh, globalFace(P, k, f)));
  };
  const emitPtex = (P: Part, rootLevel: number, root: number, depth: number): void => {
    ptexDepth.push(depth);
    ptexRootLevel.push(rootLevel);
    for (const f of cellFaces(P.levels, rootLevel, root, depth)) emitRegion(P, rootLevel + depth, f);
    ptexRegionOffset.push(regionKind.length);
  };

  const emitBilinear = (P: Part, k: number, f: number): void => {
    const lv = P.levels[k]!;
    ptexDepth.push(0);
    ptexRootLevel.push(k);
    regionLevel.push(k);
    if (lv.faceHole[f]) {
      regionKind.push(RegionKind.None);
      regionIndex.push(0);
      regionLocalFace.push(0);
    } else {
      regionKind.push(RegionKind.Patch);
      regionIndex.push(patchSharpnessOffsets.length);
      regionLocalFace.push(0);
      const o = lv.faceOffsets[f]!;
      grid.fill(-1);
      grid[5] = pointOf(P, k, lv.faceVertices[o]!);
      grid[6] = pointOf(P, k, lv.faceVertices[o + 1]!);
      grid[10] = pointOf(P, k, lv.faceVertices[o + 2]!);
      grid[9] = pointOf(P, k, lv.faceVertices[o + 3]!);
      for (let i = 0; i < 16; i++) patchPoints.push(grid[i]!);
      patchSharpnessOffsets.push(sharpnessRows.add(BILINEAR_SHARPNESS));
    }
    ptexRegionOffset.push(regionKind.length);
  };

  // Stencils: of a chunk's points, built while its levels live (chunked), or of all points at
  // the end (whole cage: the only build with shared rows, which it names as it meets them).
  const n0 = l0.numVertices;
  const rowV: number[] = [];
  const rowW: number[] = [];
  const stencilEnds = new Growable(Uint32Array);
  stencilEnds.push(0);
  const sv = new PackedIds();
  const weightRows = new WeightRows();
  const weightStarts = new Growable(Uint32Array);
  const ONE = [1];
  const partStencils = (P: Part | null): void => {
    const builder = P && P.levels.length > 1 ? new StencilBuilder(P.levels, options, { shareAbove }) : null;
    const base = P?.vertexIds[0];
    for (let i = partFirstPoint; i < pointLevel.length; i++) {
      const k = pointLevel.get(i);
      if (k === 0) {
        sv.push(pointVertex.get(i));
        weightStarts.push(weightRows.add(ONE));
      } else {
        rowV.length = 0;
        rowW.length = 0;
        builder!.appendTo(k, pointInPart.get(i - partFirstPoint), rowV, rowW);
        if (builder!.numShared) throw NEEDS_SHARED_ROWS;
        for (let q = 0; q < rowV.length; q++) sv.push(base ? base[rowV[q]!]! : rowV[q]!);
        weightStarts.push(weightRows.add(rowW));
      }
      stencilEnds.push(sv.length);
    }
  };

  const faceStride = Math.max(1, Math.ceil(nF / PROGRESS_STEPS));
  const bilinear = opts.bilinear === true;
  const need: number[] = [];
  const atLevel0 = new Uint8Array(Math.min(nF, chunkFaces));
  for (let a = 0; a < nF; a += chunkFaces) {
    const b = Math.min(nF, a + chunkFaces);
    // Hole and regular quads are level-0 regions; every other face needs levels 1 and 2.
    need.length = 0;
    for (let f = a; f < b; f++) {
      const n = l0.faceOffsets[f + 1]! - l0.faceOffsets[f]!;
      const level0 = n === 4 && (bilinear || l0.faceHole[f] || isRegularPatch(l0, f));
      atLevel0[f - a] = level0 ? 1 : 0;
      if (level0) faceKind[f] = l0.faceHole[f] ? FaceKind.Hole : FaceKind.Regular;
      else need.push(f);
    }
    const P = wholePart ?? (need.length ? chunkPart(need) : null);
    const partFace = (f: number) => (whole ? f : scratch!.faceSub[f]!);
    partFirstPoint = pointLevel.length;
    pointInPart.truncate(0);
    for (let f = a; f < b; f++) {
      if (onProgress && f % faceStride === 0) onProgress('plan', f / nF);
      facePtexOffset[f] = ptexDepth.length;
      const n = l0.faceOffsets[f + 1]! - l0.faceOffsets[f]!;
      if (bilinear) {
        if (n === 4) emitBilinear(basePart, 0, f);
        else {
          faceKind[f] = l0.faceHole[f] ? FaceKind.Hole : n === 3 ? FaceKind.Triangle : FaceKind.Ngon;
          const fs = partFace(f);
          const o = P!.levels[0]!.faceOffsets[fs]!;
          for (let j = 0; j < n; j++) emitBilinear(P!, 1, o + j);
        }
        continue;
      }
      if (atLevel0[f - a]) {
        emitPtex(basePart, 0, f, 0);
        continue;
      }
      const fs = partFace(f);
      const o = P!.levels[0]!.faceOffsets[fs]!;
      if (n === 4) {
        let depth: number;
        if ([0, 1, 2, 3].every((j) => resolvable(P!, 1, o + j))) {
          faceKind[f] = FaceKind.Subdiv1;
          depth = 1;
        } else {
          faceKind[f] = FaceKind.Subdiv2;
          depth = 2;
        }
        emitPtex(P!, 0, fs, depth);
      } else {
        faceKind[f] = l0.faceHole[f] ? FaceKind.Hole : n === 3 ? FaceKind.Triangle : FaceKind.Ngon;
        for (let j = 0; j < n; j++) emitPtex(P!, 1, o + j, 1);
      }
    }
    if (!whole) partStencils(P);
  }
  facePtexOffset[nF] = ptexDepth.length;
  onProgress?.('plan', 1);
  onProgress?.('stencils', 0);

  const numPoints = pointLevel.length;
  let stencilOffsets: Uint32Array;
  let stencilVertices: Uint32Array;
  let stencilWeightOffsets: Uint32Array;
  let pointWaveOffsets: Uint32Array;
  let patchPointIds: Int32Array;
  let localVertexPoints: Uint32Array;
  if (!whole) {
    // The points' working tables are done with: let them go before the tables are copied out
    // (the copies are the builder's peak).
    pointLevel.release();
    pointVertex.release();
    pointInPart.release();
    pointIndex.fill(null);
    // One wave (no shared rows), the points in the order they were named.
    stencilOffsets = stencilEnds.take();
    stencilVertices = sv.take(Uint32Array);
    stencilWeightOffsets = weightStarts.take();
    pointWaveOffsets = Uint32Array.of(0, numPoints);
    patchPointIds = patchPoints.take(Int32Array);
    localVertexPoints = local.vertexPoints.take();
  } else {
    // Stencils of all points, and of the shared rows they name (points too, appended as they
    // are first named; a shared row names only rows before it, so the loop meets each once).
    const stencils = new StencilBuilder(wholePart!.levels, options, { shareAbove });
    const pointStride = Math.max(1, Math.ceil(numPoints / PROGRESS_STEPS));
    for (let i = 0; i < pointLevel.length; i++) {
      if (onProgress && i % pointStride === 0) onProgress('stencils', i / pointLevel.length);
      rowV.length = 0;
      rowW.length = 0;
      stencils.appendTo(pointLevel.get(i), pointVertex.get(i), rowV, rowW);
      for (let q = 0; q < rowV.length; q++) {
        const b = rowV[q]!;
        if (b < n0) sv.push(b);
        else {
          const [k, v] = stencils.sharedKey(b - n0);
          sv.push(n0 + pointOf(wholePart!, k, v));
        }
      }
      weightStarts.push(weightRows.add(rowW));
      stencilEnds.push(sv.length);
    }
    // Points in wave order (stable; one wave, the identity, when nothing is shared), and every
    // point id renumbered: patches, local meshes, the shared rows' sources.
    const allPoints = pointLevel.length;
    const pointWave = new Uint8Array(allPoints);
    let numWaves = 1;
    for (let i = 0; i < allPoints; i++) {
      pointWave[i] = stencils.wave(pointLevel.get(i), pointVertex.get(i));
      numWaves = Math.max(numWaves, pointWave[i]! + 1);
    }
    pointWaveOffsets = new Uint32Array(numWaves + 1);
    for (let i = 0; i < allPoints; i++) pointWaveOffsets[pointWave[i]! + 1]!++;
    for (let w = 0; w < numWaves; w++) pointWaveOffsets[w + 1]! += pointWaveOffsets[w]!;
    const nextInWave = pointWaveOffsets.slice(0, numWaves);
    const newId = new Uint32Array(allPoints);
    for (let i = 0; i < allPoints; i++) newId[i] = nextInWave[pointWave[i]!]!++;
    const oldOffsets = stencilEnds.take();
    const oldV = sv.take(Uint32Array);
    const oldStarts = weightStarts.take();
    stencilOffsets = new Uint32Array(allPoints + 1);
    for (let i = 0; i < allPoints; i++) stencilOffsets[newId[i]! + 1] = oldOffsets[i + 1]! - oldOffsets[i]!;
    for (let i = 0; i < allPoints; i++) stencilOffsets[i + 1]! += stencilOffsets[i]!;
    stencilVertices = new Uint32Array(oldV.length);
    stencilWeightOffsets = new Uint32Array(allPoints);
    for (let i = 0; i < allPoints; i++) {
      let at = stencilOffsets[newId[i]!]!;
      stencilWeightOffsets[newId[i]!] = oldStarts[i]!;
      for (let q = oldOffsets[i]!; q < oldOffsets[i + 1]!; q++) {
        const b = oldV[q]!;
        stencilVertices[at++] = b < n0 ? b : n0 + newId[b - n0]!;
      }
    }
    patchPointIds = patchPoints.take(Int32Array);
    for (let i = 0; i < patchPointIds.length; i++) if (patchPointIds[i]! >= 0) patchPointIds[i] = newId[patchPointIds[i]!]!;
    localVertexPoints = local.vertexPoints.take();
    for (let i = 0; i < localVertexPoints.length; i++) localVertexPoints[i] = newId[localVertexPoints[i]!]!;
  }
  onProgress?.('stencils', 1);

  return {
    options,
    finestLevel,
    numBaseVertices: l0.numVertices,
    base: l0,
    faceKind,
    facePtexOffset,
    ptexDepth: ptexDepth.take(),
    ptexRegionOffset: ptexRegionOffset.take(),
    ptexRootLevel: ptexRootLevel.take(),
    regionKind: regionKind.take(),
    regionLevel: regionLevel.take(),
    regionIndex: regionIndex.take(),
    regionLocalFace: regionLocalFace.take(),
    patchPoints: patchPointIds,
    patchSharpnessOffsets: patchSharpnessOffsets.take(),
    patchSharpnessRows: sharpnessRows.take(),
    stencilOffsets,
    stencilVertices,
    stencilWeightOffsets,
    stencilWeightRows: weightRows.take(),
    pointWaveOffsets,
    localVertexOffsets: local.vertexOffsets.take(),
    localVertexPoints,
    localFaceOffsets: local.faceOffsets.take(),
    localFaceVertexOffsets: local.faceVertexOffsets.take(),
    localFaceVertices: local.faceVertices.take(),
    localCreaseOffsets: local.creaseOffsets.take(),
    localCreaseVertices: local.creaseVertices.take(),
    localCreaseSharpness: local.creaseSharpness.take(),
    localCornerOffsets: local.cornerOffsets.take(),
    localCornerVertices: local.cornerVertices.take(),
    localCornerSharpness: local.cornerSharpness.take(),
    localCenter: local.center.take(),
    localAnchor: local.anchor.take(),
  };
}
