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
import { refineTopology } from '../refine/refineLevel.js';
import { buildTopology } from '../topology/build.js';
import type { Level } from '../topology/level.js';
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
import { StencilBuilder } from './stencils.js';

/** How a base face is split (`Plan.faceKind`). */
export const FaceKind = { Hole: 0, Regular: 1, Subdiv1: 2, Subdiv2: 3, Triangle: 4, Ngon: 5 } as const;
export type FaceKind = (typeof FaceKind)[keyof typeof FaceKind];
export const FACE_KIND_NAMES = ['hole', 'regular', 'subdiv-1', 'subdiv-2', 'triangle', 'n-gon'] as const;

/** What a region is (`Plan.regionKind`). */
export const RegionKind = { None: 0, Patch: 1, Ring: 2, Local: 3 } as const;
export type RegionKind = (typeof RegionKind)[keyof typeof RegionKind];

export interface PlanOptions {
  /** Finest level of the ring iteration (absolute level); default 8. */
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

  /** Per patch: 16 point ids (row-major grid, i along u; −1 beyond an infinitely sharp line) and the sharpness of its grid lines [u = 0, u = 1, v = 0, v = 1]. */
  patchPoints: Int32Array;
  patchSharpness: Float32Array;

  /**
   * Points: stencils (CSR) over cage vertices — a source s < numBaseVertices — and over points
   * of earlier waves — s ≥ numBaseVertices names point s − numBaseVertices, the numbering of
   * the GPU's point buffer (cage vertices, then points). Weights are float64 here; the GPU
   * upload narrows them. A stencil of more than SHARED_STENCIL_SIZE entries is not copied into
   * the stencils that use it but named by them (stencils.ts: what keeps an n-gon's or a pole's
   * stencils linear); cages without such stencils have one wave, every source a cage vertex.
   */
  stencilOffsets: Uint32Array;
  stencilVertices: Uint32Array;
  stencilWeights: Float64Array;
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

export const DEFAULT_FINEST_LEVEL = 8;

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
    patches: plan.patchSharpness.length / 4,
    rings,
    localMeshes: plan.localCenter.length - rings,
    points: plan.stencilOffsets.length - 1,
    stencilEntries: plan.stencilVertices.length,
    bytes: planBytes(plan),
  };
}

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
  const topo = buildTopology({ ...cage, options }, opts.file !== undefined ? { file: opts.file } : {});
  const l0 = topo.level;
  const l1 = refineTopology(l0, options.creasing);
  const l2 = refineTopology(l1, options.creasing);
  const levels = [l0, l1, l2];
  const stencils = new StencilBuilder(levels, options, { shareAbove: opts.stencilShareAbove ?? SHARED_STENCIL_SIZE });

  const nF = numFaces(cage);
  const faceKind = new Uint8Array(nF);
  const facePtexOffset = new Uint32Array(nF + 1);
  const ptexDepth: number[] = [];
  const ptexRootLevel: number[] = [];
  const ptexRegionOffset: number[] = [0];
  const regionKind = new Growable(Uint8Array);
  const regionLevel = new Growable(Uint8Array);
  const regionIndex = new Growable(Uint32Array);
  const regionLocalFace = new Growable(Uint32Array);
  const patchPoints = new Growable(Int32Array);
  const patchSharpness = new Growable(Float32Array);

  // Points, deduplicated by (level, vertex).
  const pointIds = new Map<number, number>();
  const pointKeys: number[] = [];
  const pointOf = (level: number, v: number): number => {
    const key = level * 0x10000000 + v;
    let id = pointIds.get(key);
    if (id === undefined) {
      id = pointKeys.length;
      pointKeys.push(key);
      pointIds.set(key, id);
    }
    return id;
  };

  // Local meshes.
  const local = {
    vertexOffsets: [0],
    vertexPoints: new Growable(Uint32Array),
    faceOffsets: [0],
    faceVertexOffsets: new Growable(Uint32Array),
    faceVertices: new Growable(Uint32Array),
    creaseOffsets: [0],
    creaseVertices: [] as number[],
    creaseSharpness: [] as number[],
    cornerOffsets: [0],
    cornerVertices: [] as number[],
    cornerSharpness: [] as number[],
    center: [] as number[],
    anchor: [] as number[],
  };
  local.faceVertexOffsets.push(0);
  const ringIds = new Map<number, { id: number; faceLocal: Map<number, number> }>();
  const anchorIds = new Map<number, { id: number; faceLocal: Map<number, number> }>();
  const addLocalMesh = (k: number, faces: number[], center: number, anchor = -1): { id: number; faceLocal: Map<number, number> } => {
    const lv = levels[k]!;
    const localOf = new Map<number, number>();
    const faceLocal = new Map<number, number>();
    const edges = new Set<number>();
    faces.forEach((f, i) => {
      faceLocal.set(f, i);
      for (let q = lv.faceOffsets[f]!; q < lv.faceOffsets[f + 1]!; q++) {
        const v = lv.faceVertices[q]!;
        if (!localOf.has(v)) {
          localOf.set(v, localOf.size);
          local.vertexPoints.push(pointOf(k, v));
        }
        local.faceVertices.push(localOf.get(v)!);
        edges.add(lv.faceEdges[q]!);
      }
      local.faceVertexOffsets.push(local.faceVertices.length);
    });
    for (const e of [...edges].sort((a, b) => a - b)) {
      const s = lv.edgeSharpness[e]!;
      if (s > 0) {
        local.creaseVertices.push(localOf.get(lv.edgeVertices[2 * e]!)!, localOf.get(lv.edgeVertices[2 * e + 1]!)!);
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
    return { id: local.center.length - 1, faceLocal };
  };

  const grid = new Int32Array(16);
  const sharp = new Float32Array(4);
  const resolvable = (k: number, f: number): boolean => {
    const lv = levels[k]!;
    if (isRegularPatch(lv, f)) return true;
    const irr = irregularCorners(lv, f);
    return irr.length === 1 && ringIsClean(lv, lv.faceVertices[lv.faceOffsets[f]! + irr[0]!]!);
  };
  const emitRegion = (k: number, f: number): void => {
    const lv = levels[k]!;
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
      regionIndex.push(patchSharpness.length / 4);
      regionLocalFace.push(0);
      for (let i = 0; i < 16; i++) patchPoints.push(grid[i]! >= 0 ? pointOf(k, grid[i]!) : -1);
      for (let i = 0; i < 4; i++) patchSharpness.push(sharp[i]!);
      return;
    }
    const irr = irregularCorners(lv, f);
    const corner = irr.length === 1 ? lv.faceVertices[lv.faceOffsets[f]! + irr[0]!]! : -1;
    if (corner >= 0 && ringIsClean(lv, corner)) {
      const key = k * 0x10000000 + corner;
      let ring = ringIds.get(key);
      if (!ring) {
        ring = addLocalMesh(k, faceNeighbourhood(lv, [corner]), corner);
        ringIds.set(key, ring);
      }
      regionKind.push(RegionKind.Ring);
      regionIndex.push(ring.id);
      regionLocalFace.push(ring.faceLocal.get(f)!);
      return;
    }
    // Shared by all cells around one irregular corner (the anchor): its 3-ring.
    const anchor = lv.faceVertices[lv.faceOffsets[f]! + (irr[0] ?? 0)]!; // a non-patch cell always has one
    const key = k * 0x10000000 + anchor;
    let mesh = anchorIds.get(key);
    if (!mesh) {
      mesh = addLocalMesh(k, anchorNeighbourhood(lv, anchor), -1, anchor);
      anchorIds.set(key, mesh);
    }
    regionKind.push(RegionKind.Local);
    regionIndex.push(mesh.id);
    regionLocalFace.push(mesh.faceLocal.get(f)!);
  };
  const emitPtex = (rootLevel: number, root: number, depth: number): void => {
    ptexDepth.push(depth);
    ptexRootLevel.push(rootLevel);
    for (const f of cellFaces(levels, rootLevel, root, depth)) emitRegion(rootLevel + depth, f);
    ptexRegionOffset.push(regionKind.length);
  };

  const emitBilinear = (k: number, f: number): void => {
    const lv = levels[k]!;
    ptexDepth.push(0);
    ptexRootLevel.push(k);
    regionLevel.push(k);
    if (lv.faceHole[f]) {
      regionKind.push(RegionKind.None);
      regionIndex.push(0);
      regionLocalFace.push(0);
    } else {
      regionKind.push(RegionKind.Patch);
      regionIndex.push(patchSharpness.length / 4);
      regionLocalFace.push(0);
      const o = lv.faceOffsets[f]!;
      grid.fill(-1);
      grid[5] = pointOf(k, lv.faceVertices[o]!);
      grid[6] = pointOf(k, lv.faceVertices[o + 1]!);
      grid[10] = pointOf(k, lv.faceVertices[o + 2]!);
      grid[9] = pointOf(k, lv.faceVertices[o + 3]!);
      for (let i = 0; i < 16; i++) patchPoints.push(grid[i]!);
      for (let i = 0; i < 4; i++) patchSharpness.push(10);
    }
    ptexRegionOffset.push(regionKind.length);
  };

  const onProgress = opts.onProgress;
  const faceStride = Math.max(1, Math.ceil(nF / PROGRESS_STEPS));
  for (let f = 0; f < nF; f++) {
    if (onProgress && f % faceStride === 0) onProgress('plan', f / nF);
    facePtexOffset[f] = ptexDepth.length;
    const o = l0.faceOffsets[f]!;
    const n = l0.faceOffsets[f + 1]! - o;
    if (opts.bilinear) {
      faceKind[f] = l0.faceHole[f] ? FaceKind.Hole : n === 4 ? FaceKind.Regular : n === 3 ? FaceKind.Triangle : FaceKind.Ngon;
      if (n === 4) emitBilinear(0, f);
      else for (let j = 0; j < n; j++) emitBilinear(1, o + j);
      continue;
    }
    if (n === 4) {
      let depth: number;
      if (l0.faceHole[f]) {
        faceKind[f] = FaceKind.Hole;
        depth = 0;
      } else if (isRegularPatch(l0, f)) {
        faceKind[f] = FaceKind.Regular;
        depth = 0;
      } else if ([0, 1, 2, 3].every((j) => resolvable(1, o + j))) {
        faceKind[f] = FaceKind.Subdiv1;
        depth = 1;
      } else {
        faceKind[f] = FaceKind.Subdiv2;
        depth = 2;
      }
      emitPtex(0, f, depth);
    } else {
      faceKind[f] = l0.faceHole[f] ? FaceKind.Hole : n === 3 ? FaceKind.Triangle : FaceKind.Ngon;
      for (let j = 0; j < n; j++) emitPtex(1, o + j, 1);
    }
  }
  facePtexOffset[nF] = ptexDepth.length;

  // Stencils of all points, and of the shared rows they name (points too, appended as they
  // are first named; a shared row names only rows before it, so the loop meets each once).
  const n0 = l0.numVertices;
  const rowV: number[] = [];
  const rowW: number[] = [];
  const tmpOffsets = new Growable(Uint32Array);
  tmpOffsets.push(0);
  const sv = new Growable(Uint32Array);
  const sw = new Growable(Float64Array);
  onProgress?.('plan', 1);
  const pointStride = Math.max(1, Math.ceil(pointKeys.length / PROGRESS_STEPS));
  for (let i = 0; i < pointKeys.length; i++) {
    if (onProgress && i % pointStride === 0) onProgress('stencils', i / pointKeys.length);
    const key = pointKeys[i]!;
    rowV.length = 0;
    rowW.length = 0;
    stencils.appendTo(Math.floor(key / 0x10000000), key % 0x10000000, rowV, rowW);
    for (let q = 0; q < rowV.length; q++) {
      const b = rowV[q]!;
      if (b < n0) sv.push(b);
      else {
        const [k, v] = stencils.sharedKey(b - n0);
        sv.push(n0 + pointOf(k, v));
      }
      sw.push(rowW[q]!);
    }
    tmpOffsets.push(sv.length);
  }
  // Points in wave order (stable; one wave, the identity, when nothing is shared), and every
  // point id renumbered: patches, local meshes, the shared rows' sources.
  const numPoints = pointKeys.length;
  const pointWave = new Uint8Array(numPoints);
  let numWaves = 1;
  for (let i = 0; i < numPoints; i++) {
    const key = pointKeys[i]!;
    pointWave[i] = stencils.wave(Math.floor(key / 0x10000000), key % 0x10000000);
    numWaves = Math.max(numWaves, pointWave[i]! + 1);
  }
  const pointWaveOffsets = new Uint32Array(numWaves + 1);
  for (let i = 0; i < numPoints; i++) pointWaveOffsets[pointWave[i]! + 1]!++;
  for (let w = 0; w < numWaves; w++) pointWaveOffsets[w + 1]! += pointWaveOffsets[w]!;
  const nextInWave = pointWaveOffsets.slice(0, numWaves);
  const newId = new Uint32Array(numPoints);
  for (let i = 0; i < numPoints; i++) newId[i] = nextInWave[pointWave[i]!]!++;
  const oldOffsets = tmpOffsets.toArray();
  const oldV = sv.toArray();
  const oldW = sw.toArray();
  const stencilOffsets = new Uint32Array(numPoints + 1);
  for (let i = 0; i < numPoints; i++) stencilOffsets[newId[i]! + 1] = oldOffsets[i + 1]! - oldOffsets[i]!;
  for (let i = 0; i < numPoints; i++) stencilOffsets[i + 1]! += stencilOffsets[i]!;
  const stencilVertices = new Uint32Array(oldV.length);
  const stencilWeights = new Float64Array(oldV.length);
  for (let i = 0; i < numPoints; i++) {
    let at = stencilOffsets[newId[i]!]!;
    for (let q = oldOffsets[i]!; q < oldOffsets[i + 1]!; q++) {
      const b = oldV[q]!;
      stencilVertices[at] = b < n0 ? b : n0 + newId[b - n0]!;
      stencilWeights[at++] = oldW[q]!;
    }
  }
  const patchPointIds = patchPoints.toArray();
  for (let i = 0; i < patchPointIds.length; i++) if (patchPointIds[i]! >= 0) patchPointIds[i] = newId[patchPointIds[i]!]!;
  const localVertexPoints = local.vertexPoints.toArray();
  for (let i = 0; i < localVertexPoints.length; i++) localVertexPoints[i] = newId[localVertexPoints[i]!]!;
  onProgress?.('stencils', 1);

  return {
    options,
    finestLevel,
    numBaseVertices: l0.numVertices,
    base: l0,
    faceKind,
    facePtexOffset,
    ptexDepth: Uint8Array.from(ptexDepth),
    ptexRegionOffset: Uint32Array.from(ptexRegionOffset),
    ptexRootLevel: Uint8Array.from(ptexRootLevel),
    regionKind: regionKind.toArray(),
    regionLevel: regionLevel.toArray(),
    regionIndex: regionIndex.toArray(),
    regionLocalFace: regionLocalFace.toArray(),
    patchPoints: patchPointIds,
    patchSharpness: patchSharpness.toArray(),
    stencilOffsets,
    stencilVertices,
    stencilWeights,
    pointWaveOffsets,
    localVertexOffsets: Uint32Array.from(local.vertexOffsets),
    localVertexPoints,
    localFaceOffsets: Uint32Array.from(local.faceOffsets),
    localFaceVertexOffsets: local.faceVertexOffsets.toArray(),
    localFaceVertices: local.faceVertices.toArray(),
    localCreaseOffsets: Uint32Array.from(local.creaseOffsets),
    localCreaseVertices: Uint32Array.from(local.creaseVertices),
    localCreaseSharpness: Float32Array.from(local.creaseSharpness),
    localCornerOffsets: Uint32Array.from(local.cornerOffsets),
    localCornerVertices: Uint32Array.from(local.cornerVertices),
    localCornerSharpness: Float32Array.from(local.cornerSharpness),
    localCenter: Int32Array.from(local.center),
    localAnchor: Int32Array.from(local.anchor),
  };
}
