/**
 * The descent: the plan's ring and local regions compiled, once per topology, into data a GPU
 * (or the CPU mirror, eval/descentEval.ts) walks without any topology code:
 *
 * - **Derived points**, each a small weighted sum of earlier points (plan points or derived
 *   points of the previous wave) — the refinement of each local mesh toward its irregular
 *   vertices, one Catmull-Clark step per wave, restricted to the neighbourhoods the evaluator
 *   keeps (the irregular ring, the anchor's 3-ring, a regular cell's 2-ring), plus the exact
 *   limit points and limit tangents the evaluator needs. Per frame the subdivision pass
 *   evaluates wave after wave; the cost is proportional to the irregular vertices, never to the
 *   output. This is the per-level subdivision-table scheme of Nießner, Loop, Meyer and DeRose,
 *   "Feature-Adaptive GPU Rendering of Catmull-Clark Subdivision Surfaces" (TOG 2012), with the
 *   tables made exact for every rule by composing the reference refiner's own masks.
 * - **Cells**: every region is the root of a tree of cells. A *patch* cell is a bicubic
 *   B-spline (16 point ids + line sharpness, as plan patches); a *split* cell halves (u, v)
 *   and continues in one of four children, after the short cut for a sample exactly on one of
 *   its irregular corners (exact limit point, chords to its neighbours' limit points projected
 *   onto the exact tangent plane); an *inner* cell, at the plan's finest level, is bilinear
 *   between its corners' limit points.
 *
 * It follows LimitEvaluator (eval/limit.ts) decision for decision — same neighbourhoods, same
 * masks, same short cuts — so that the GPU and the CPU evaluate the same surface; the test
 * test/eval/descent.test.ts holds them together.
 */
import type { SubdivisionOptions } from '../mesh/cage.js';
import { refineTopology } from '../refine/refineLevel.js';
import { buildTopology } from '../topology/build.js';
import type { Level } from '../topology/level.js';
import { Growable } from './growable.js';
import { type VertexWeights, chordStepsAt, cornerIsExact, limitPositionWeights, oneSidedTangentWeights } from './limitMasks.js';
import { gregoryPatchWeights, vanishingCorners } from './gregoryMasks.js';
import { type Plan, type ProgressCallback, RegionKind } from './plan.js';
import {
  anchorNeighbourhood,
  faceNeighbourhood,
  gatherGrid,
  irregularCorners,
  isRegularPatch,
  lineSharpness,
  poleNear,
  poleNeighbourhood,
  ringIsClean,
} from './regular.js';
import { StencilBuilder } from './stencils.js';
import { neighbourhoodCage, planLocalCage } from './localMesh.js';
import { CORNER_X, CORNER_Y, QUADRANT_CORNER, type SectorRing, ringBlockSize, sectorRing } from './sectorRing.js';
import { compileLineRegions } from './lineRegions.js';
import { CellKind, type Descent, NO_LINES, RING_SECTOR_LIMITS, RING_STRIDE, cellSize } from './records.js';
import { WeightRows } from './weightRows.js';

export {
  CellKind,
  cellSize,
  type Descent,
  RING_NORMAL_SLOT,
  RING_SECTOR_LIMITS,
  RING_STRIDE,
  ringSectorGregory,
  ringSectorNormal,
} from './records.js';

/** Extra points of a ring of valence n. */
const ringExtraPoints = (n: number): number => RING_SECTOR_LIMITS + 26 * n;
/** Points of a ring of valence n with `blocks` blocks: the blocks, then its extra points. */
export const ringPointCount = (n: number, blocks: number): number => blocks * ringBlockSize(n) + ringExtraPoints(n);

/**
 * Line region (x, y) of ptex face `ptex` at its line depth (lineRegions.ts): [patch id, shift]
 * (the patch spans 2^shift × 2^shift line regions), or null: point by point (tessellate.wgsl lineRegionPatch).
 */
export function linePatch(d: Descent, ptex: number, x: number, y: number): [number, number] | null {
  const L = d.lineRegions[2 * ptex]!;
  if (L === NO_LINES) return null;
  const e = d.lineEntries[d.lineRegions[2 * ptex + 1]! + y * (1 << L) + x]!;
  return e < 0 ? null : [e >> 1, e & 1];
}

/**
 * The stored patch that is region (x, y) of ptex face `ptex` at its depth (its root cell a
 * patch), or −1 (evaluate.wgsl regionPatch: the adaptive writer's one-patch faces).
 */
export function regionPatch(plan: Plan, d: Descent, ptex: number, x: number, y: number): number {
  const n = 1 << plan.ptexDepth[ptex]!;
  const c = d.regionCell[plan.ptexRegionOffset[ptex]! + y * n + x]!;
  return c >= 0 && d.cells[c] === CellKind.Patch ? d.cells[c + 1]! : -1;
}

/**
 * Block steps of the ring iteration that a uniform grid of K segments per face side reads (the
 * ring walk of evaluatePtex / DescentEvaluator.evaluate), as a function of K: a coarse grid
 * stops far from every EV, and the subdivision pass then steps the rings no deeper (Imrod at
 * K = 6: 2 of 7). Ptex face p's samples are (i, j)/S, S = K >> ptexRootLevel[p] (a sub-face of
 * a triangle or n-gon gets K/2).
 *
 * For each ring cell (depth dc in its ptex face, position (cx, cy) there, EV at cell corner
 * k0): the nearest grid sample it holds that is not on the EV, at Chebyshev distance d (in
 * cell units) from it. The walk doubles d per block and leaves at the first block b with
 * 2^b·d past ½, reading block b + 1; at ½ exactly it may stay (the side depends on the corner),
 * and float32's rounding of i/S is allowed for by a margin that grows with the depth. So the
 * cell needs b + 1 steps, or all of its ring's (blocks − 1) if the walk would reach the last
 * block first. The test "coarse grids step the rings no deeper than they read" runs each K
 * with these steps (same bytes as the full pass) and with one fewer (different bytes).
 */
export function gridRingSteps(plan: Plan, d: Descent): (K: number) => number {
  const cells = ringCellSteps(plan, d);
  const memo = new Map<number, number>();
  return (K: number) => {
    let most = memo.get(K);
    if (most !== undefined) return most;
    most = 0;
    for (let k = 0; k < cells.count; k++) {
      if (most >= cells.most(k)) continue;
      most = Math.max(most, cells.steps(k, K >> plan.ptexRootLevel[cells.ptex[k]!]!));
    }
    memo.set(K, most);
    return most;
  };
}

/**
 * The ring cells of a plan's ptex faces (`ptex[k]`: cell k's ptex face) and the block steps a
 * grid of S × S samples (i, j)/S over that ptex face reads in cell k (`steps(k, S)`: gridRingSteps'
 * rule, at most `most(k)`, its ring's blocks − 1) — for any set of grids over the ptex faces (an
 * adaptive frame's: a face's factor and its edges') the most over their cells and sizes.
 */
export function ringCellSteps(
  plan: Plan,
  d: Descent,
): { count: number; ptex: Int32Array; most: (k: number) => number; steps: (k: number, S: number) => number } {
  // The ring cells: ptex face, depth, EV position at that depth (units 2^−depth) and the
  // cell's columns/rows, and the ring's most steps.
  const cells: number[] = [];
  const visit = (c: number, p: number, depth: number, cx: number, cy: number) => {
    if (c < 0) return;
    const kind = d.cells[c];
    if (kind === CellKind.Split) {
      for (let q = 0; q < 4; q++) visit(d.cells[c + 1 + q]!, p, depth + 1, 2 * cx + (q & 1), 2 * cy + (q >> 1));
    } else if (kind === CellKind.Ring) {
      const k0 = d.cells[c + 3]!;
      const steps = d.rings[RING_STRIDE * d.cells[c + 1]! + 2]! - 1;
      cells.push(p, depth, cx, cy, CORNER_X[k0]!, CORNER_Y[k0]!, steps);
    }
  };
  for (let p = 0; p < plan.ptexDepth.length; p++) {
    const n = 1 << plan.ptexDepth[p]!;
    for (let y = 0; y < n; y++) {
      for (let x = 0; x < n; x++) visit(d.regionCell[plan.ptexRegionOffset[p]! + y * n + x]!, p, plan.ptexDepth[p]!, x, y);
    }
  }
  const count = cells.length / 7;
  const table = Int32Array.from(cells);
  const ptex = new Int32Array(count);
  for (let k = 0; k < count; k++) ptex[k] = table[7 * k]!;
  // The two smallest distances (numerators over S, cell units) from edge e·2^−depth of the grid
  // columns the cell [c, c + 1)·2^−depth holds (u = 1 with the last cell), into near[at], near[at + 1]:
  // −1 where there is none (no column: both). No arrays: an adaptive frame asks per cell and size.
  const near = new Float64Array(4);
  const nearest = (S: number, depth: number, c: number, atFar: number, at: number): void => {
    const n = 2 ** depth;
    const first = Math.ceil((c * S) / n);
    let last = Math.ceil(((c + 1) * S) / n) - 1;
    if (c === n - 1) last = S;
    near[at] = near[at + 1] = -1;
    if (last < first) return;
    const e = c + atFar;
    near[at] = Math.abs((atFar ? last : first) * n - e * S);
    if (last > first) near[at + 1] = Math.abs((atFar ? last - 1 : first + 1) * n - e * S);
  };
  const compute = (k: number, S: number): number => {
    const at = 7 * k;
    const depth = table[at + 1]!;
    const most = table[at + 6]!;
    nearest(S, depth, table[at + 2]!, table[at + 4]!, 0);
    nearest(S, depth, table[at + 3]!, table[at + 5]!, 2);
    if (near[0]! < 0 || near[2]! < 0) return 0;
    // The nearest sample not on the EV (max of the two offsets; on the EV's row or column the next one).
    const a1 = near[1]! < 0 ? Number.POSITIVE_INFINITY : near[1]!;
    const b1 = near[3]! < 0 ? Number.POSITIVE_INFINITY : near[3]!;
    const dN = near[0]! > 0 || near[2]! > 0 ? Math.max(near[0]!, near[2]!) : Math.min(a1, b1);
    if (!Number.isFinite(dN)) return 0;
    // First block b at which 2^b·d exceeds ½ by more than float32's error there (2^(depth + b)·2^−22).
    // (Powers of two kept by doubling: exact, and no Math.pow per step.)
    let blk = 0;
    let grow = 2; // 2^(blk + 1)
    let margin = 2 ** (depth - 22); // 2^(depth + blk − 22)
    while (blk < most && (grow * dN - S) / (2 * S) <= margin) {
      blk++;
      grow *= 2;
      margin *= 2;
    }
    return Math.min(most, blk + 1);
  };
  // Cells alike in all but their ptex face (depth, position, EV corner, ring steps) read alike:
  // the answers are kept per kind of cell and S ≤ MEMO_S (−1: not yet), a few hundred kinds.
  const MEMO_S = 1024;
  const kindOf = new Int32Array(count);
  const kinds = new Map<string, number>();
  for (let k = 0; k < count; k++) {
    const key = Array.from(table.subarray(7 * k + 1, 7 * k + 7)).join(',');
    let id = kinds.get(key);
    if (id === undefined) kinds.set(key, (id = kinds.size));
    kindOf[k] = id;
  }
  const memo = new Int8Array(kinds.size * (MEMO_S + 1)).fill(-1);
  const steps = (k: number, S: number): number => {
    if (!(S >= 0 && S <= MEMO_S && Number.isInteger(S))) return compute(k, S);
    const at = kindOf[k]! * (MEMO_S + 1) + S;
    let r = memo[at]!;
    if (r < 0) memo[at] = r = compute(k, S);
    return r;
  };
  return { count, ptex, most: (k) => table[7 * k + 6]!, steps };
}

/**
 * Most derived points one local mesh may add (the default of DescentOptions.maxMeshPoints): a
 * valence-n ring needs about 125·n over the default ten levels, a neighbourhood that is no
 * clean ring (a non-manifold or crease vertex, two irregular vertices close together) about
 * 100 per vertex of its root mesh per level — Suzanne's triangulated poles 82,000, catmark_fan's
 * non-manifold fans 51,000 at level 10. Past it, memory and compile time would grow with the
 * square of the fan (each level's neighbourhood holds the whole fan), so such a mesh is
 * compiled to a shallower finest level of its own (Descent.meshFinestLevel).
 */
export const MAX_MESH_POINTS = 1 << 17;

interface Node {
  level: Level;
  /** Point id (temporary numbering) of each local vertex. */
  pts: Int32Array;
  absLevel: number;
  /** Local index of the ring's irregular vertex when this is a ring neighbourhood, else −1. */
  center: number;
  /** Its smooth sector layout (null: not one), once asked; and the ring's id. */
  ring?: { layout: SectorRing; id: number; sectorOf: Map<number, number> } | null;
  /** Depth below the region's root: its points are in wave `depth` (0 = plan points). */
  depth: number;
  anchor: number;
  refined?: { level: Level; stencils: StencilBuilder; pts: Int32Array };
  children: Map<string, { node: Node; faceOf: Map<number, number> }>;
  cells: Map<number, number>;
  limits: Map<number, number>;
  /** One-sided tangent point pairs by face · 4 + corner. */
  tangents: Map<number, [number, number] | null>;
}

/** Options of compileDescent. */
export interface DescentOptions {
  /** Called now and then: stage 'descent', `fraction` of the local meshes compiled (0 to 1). For progress bars. */
  onProgress?: ProgressCallback;
  /** Budget of derived points per local mesh (default MAX_MESH_POINTS); see Descent.meshFinestLevel. */
  maxMeshPoints?: number;
}

/** Compiles the descent of every ring and local region of a plan (see the file comment). */
export function compileDescent(plan: Plan, opts: DescentOptions = {}): Descent {
  const numPlanPoints = plan.stencilOffsets.length - 1;
  const miniOptions: SubdivisionOptions = { boundary: 'edge-only', creasing: plan.options.creasing, triangles: plan.options.triangles };
  const maxMeshPoints = opts.maxMeshPoints ?? MAX_MESH_POINTS;
  // The finest level of the local mesh being compiled: the plan's, or lower where the mesh's
  // descent would pass the budget (then the whole mesh is compiled again one level shallower,
  // so that its cells depend on the mesh alone, and LimitEvaluator, told the level, agrees).
  let finest = plan.finestLevel;

  // Derived points in creation order, with their wave; renumbered by wave at the end.
  const dWave = new Growable(Uint8Array);
  const dOffsets = new Growable(Uint32Array);
  dOffsets.push(0);
  const dSources = new Growable(Int32Array); // temporary ids
  const dWeights = new Growable(Float64Array);
  // Temporary ids: plan points as they are, derived point i as numPlanPoints + i.
  const derive = (wave: number, node: Node, w: VertexWeights): number => {
    // Merge repeated vertices (a local vertex may appear twice in a mask).
    const acc = new Map<number, number>();
    for (let i = 0; i < w.vertices.length; i++) {
      const p = node.pts[w.vertices[i]!]!;
      acc.set(p, (acc.get(p) ?? 0) + w.weights[i]!);
    }
    for (const [p, c] of acc) {
      if (c === 0) continue;
      dSources.push(p);
      dWeights.push(c);
    }
    dOffsets.push(dSources.length);
    dWave.push(wave);
    return numPlanPoints + dWave.length - 1;
  };

  // Derived points of the local mesh being compiled (its budget, maxMeshPoints).
  let meshStart = 0;
  const meshPoints = (): number => dWave.length - meshStart;
  let overBudget = false;

  // The descent's patches: the plan's, then those it adds (cells of local meshes, rings' block
  // patches), numbered on from the plan's. Only the added ones are built here; the plan's
  // tables are not copied unless patches are added (a cage of regular and ring regions adds
  // none, and its descent shares the plan's tables: half a kilobyte per face of a big cage).
  const planPatches = plan.patchSharpnessOffsets.length;
  const patchPoints = new Growable(Int32Array);
  const patchSharpnessOffsets = new Growable(Uint32Array);
  // The plan's distinct fours first, in order: each keeps its offset.
  const sharpnessRows = new WeightRows(Float32Array);
  for (let o = 0; o < plan.patchSharpnessRows.length; o += 4) sharpnessRows.add(plan.patchSharpnessRows.subarray(o, o + 4));
  const planSharpnessRows = sharpnessRows.size;
  const cells = new Growable(Int32Array);
  /** A new record of `size` words (all −1); its id is its word offset. */
  const newCell = (size: number): number => {
    const c = cells.length;
    for (let i = 0; i < size; i++) cells.push(-1);
    return c;
  };
  const grid = new Int32Array(16);
  const sharp = new Float32Array(4);

  const limitOf = (node: Node, v: number): number => {
    let id = node.limits.get(v);
    if (id === undefined) node.limits.set(v, (id = derive(node.depth + 1, node, limitPositionWeights(node.level, v))));
    return id;
  };
  const tangentsOf = (node: Node, face: number, k: number): [number, number] | null => {
    let t = node.tangents.get(4 * face + k);
    if (t === undefined) {
      const m = oneSidedTangentWeights(node.level, face, k, chordStepsAt(node.absLevel));
      t = m ? [derive(node.depth + 1, node, m[0]), derive(node.depth + 1, node, m[1])] : null;
      node.tangents.set(4 * face + k, t);
    }
    return t;
  };
  const makeNode = (level: Level, pts: Int32Array, absLevel: number, depth: number, anchor: number, center: number): Node => ({
    level,
    pts,
    absLevel,
    center,
    depth,
    anchor,
    children: new Map(),
    cells: new Map(),
    limits: new Map(),
    tangents: new Map(),
  });

  /** A point of the node's refinement (created on first use, in the next wave). */
  const refinedPoint = (node: Node, v: number): number => {
    const R = node.refined!;
    let id = R.pts[v]!;
    if (id < 0) {
      const w: VertexWeights = { vertices: [], weights: [] };
      R.stencils.appendTo(1, v, w.vertices, w.weights);
      id = derive(node.depth + 1, node, w);
      R.pts[v] = id;
    }
    return id;
  };

  /** The child neighbourhood of node's refinement, as in LimitEvaluator.extract. */
  let extractedFaces = 0;
  const extract = (node: Node, faces: number[], anchor: number, center: number): { node: Node; faceOf: Map<number, number> } => {
    extractedFaces += faces.length;
    const { cage, localOf, faceOf } = neighbourhoodCage(node.refined!.level, faces, null, miniOptions);
    const pts = new Int32Array(localOf.size);
    for (const [v, i] of localOf) pts[i] = refinedPoint(node, v);
    const local = (v: number) => (v >= 0 ? localOf.get(v)! : -1);
    const child = makeNode(buildTopology(cage).level, pts, node.absLevel + 1, node.depth + 1, local(anchor), local(center));
    return { node: child, faceOf };
  };

  /** A patch of face f of level lv, its grid points named by `pointOf`. */
  const newPatch = (lv: Level, f: number, pointOf: (v: number) => number): number => {
    gatherGrid(lv, f, grid);
    lineSharpness(lv, f, sharp);
    for (let i = 0; i < 16; i++) patchPoints.push(grid[i]! >= 0 ? pointOf(grid[i]!) : -1);
    patchSharpnessOffsets.push(sharpnessRows.add(sharp));
    return planPatches + patchSharpnessOffsets.length - 1;
  };
  const patchCell = (lv: Level, f: number, pointOf: (v: number) => number): number => {
    const c = newCell(cellSize(CellKind.Patch));
    cells.set(c, CellKind.Patch);
    cells.set(c + 1, newPatch(lv, f, pointOf));
    return c;
  };

  // Smooth irregular rings: sources and records (temporary point ids, remapped at the end).
  const ringRecords: number[] = [];
  const ringSrc = new Growable(Int32Array);
  let ringPoints = 0;
  /** The node's smooth ring (the LimitEvaluator reaches the same ring: see sectorRing.ts). */
  const ringOf = (node: Node) => {
    if (node.ring !== undefined) return node.ring;
    node.ring = null;
    if (node.center < 0 || node.anchor >= 0) return null;
    const layout = sectorRing(node.level, node.center);
    if (!layout) return null;
    const n = layout.valence;
    const blocks = node.absLevel >= finest ? 1 : finest - node.absLevel + 1;
    const id = ringRecords.length / RING_STRIDE;
    const theta = (2 * Math.PI) / n;
    const lambda = 5 / 16 + (Math.cos(theta) + Math.cos(theta / 2) * Math.sqrt(2 * (9 + Math.cos(theta)))) / 16;
    const trig = new Uint32Array(Float32Array.of(Math.cos(theta), Math.sin(theta), 1 / (4 * lambda - 1)).buffer);
    ringRecords.push(n, node.absLevel, blocks, ringSrc.length, ringPoints, 0, trig[0]!, trig[1]!, trig[2]!);
    for (let k = 0; k < layout.vertices.length; k++) ringSrc.push(node.pts[layout.vertices[k]!]!);
    ringPoints += ringPointCount(n, blocks);
    const sectorOf = new Map<number, number>();
    for (let i = 0; i < n; i++) sectorOf.set(layout.faces[i]!, i);
    node.ring = { layout, id, sectorOf };
    return node.ring;
  };

  const compileCell = (node: Node, face: number): number => {
    const known = node.cells.get(face);
    if (known !== undefined) return known;
    const lv = node.level;
    const o = lv.faceOffsets[face]!;
    const ring = ringOf(node);
    const sector = ring?.sectorOf.get(face);
    // The kind (and a split's mask) first: they size the record.
    let kind: number;
    let mask = 0;
    if (ring && sector !== undefined) kind = CellKind.Ring;
    else if (isRegularPatch(lv, face)) kind = CellKind.Patch;
    else if (node.absLevel >= finest) kind = CellKind.Inner;
    // Past the budget (the refinement has about 4× the node's vertices): this compile of the
    // mesh is given up (finished cheaply, as inner cells, then rolled back).
    else if (overBudget || meshPoints() + 4 * lv.numVertices > maxMeshPoints) {
      overBudget = true;
      kind = CellKind.Inner;
    } else {
      kind = CellKind.Split;
      for (const k of irregularCorners(lv, face)) if (cornerIsExact(lv, face, k)) mask |= 1 << k;
    }
    const c = newCell(cellSize(kind, mask));
    node.cells.set(face, c);
    cells.set(c, kind);
    if (kind === CellKind.Ring) {
      cells.set(c + 1, ring!.id);
      cells.set(c + 2, sector!);
      cells.set(c + 3, ring!.layout.corners[sector!]!);
      return c;
    }
    if (kind === CellKind.Patch) {
      cells.set(
        c + 1,
        newPatch(lv, face, (v) => node.pts[v]!),
      );
      return c;
    }
    if (kind === CellKind.Inner) {
      // OpenSubdiv's Gregory end cap of the cell: 20 points derived one after the other in one
      // wave, so consecutive after the renumbering by wave (which keeps their order).
      const gregory = gregoryPatchWeights(lv, face);
      if (gregory) {
        const first = derive(node.depth + 1, node, gregory[0]!);
        for (let i = 1; i < 20; i++) derive(node.depth + 1, node, gregory[i]!);
        cells.set(c + 1, vanishingCorners(lv, face));
        cells.set(c + 13, first);
        return c;
      }
      for (let k = 0; k < 4; k++) cells.set(c + 1 + k, limitOf(node, lv.faceVertices[o + k]!));
      for (let k = 0; k < 4; k++) {
        const t = tangentsOf(node, face, k);
        if (t) {
          cells.set(c + 5 + 2 * k, t[0]);
          cells.set(c + 6 + 2 * k, t[1]);
        }
      }
      return c;
    }
    cells.set(c + 5, mask);
    if (mask) {
      for (let k = 0; k < 4; k++) cells.set(c + 6 + k, limitOf(node, lv.faceVertices[o + k]!));
      for (let k = 0; k < 4; k++) {
        if (!(mask & (1 << k))) continue;
        const t = tangentsOf(node, face, k);
        if (t) {
          cells.set(c + 10 + 2 * k, t[0]);
          cells.set(c + 11 + 2 * k, t[1]);
        }
      }
    }
    if (!node.refined) {
      const level = refineTopology(lv, miniOptions.creasing);
      node.refined = { level, stencils: new StencilBuilder([lv, level], miniOptions), pts: new Int32Array(level.numVertices).fill(-1) };
    }
    const R = node.refined.level;
    for (let q = 0; q < 4; q++) {
      const cf = lv.faceOffsets[face]! + QUADRANT_CORNER[q]!;
      // A quadrant that is a patch in the refinement is the patch the evaluator finds in that
      // quadrant's 2-ring (which holds the one-rings of its corners): no need to extract it.
      if (isRegularPatch(R, cf)) {
        cells.set(
          c + 1 + q,
          patchCell(R, cf, (v) => refinedPoint(node, v)),
        );
        continue;
      }
      const ri = irregularCorners(R, cf);
      const ro = R.faceOffsets[cf]!;
      const cornerVertices = Array.from(R.faceVertices.subarray(ro, ro + 4));
      const keepsAnchor = node.anchor >= 0 && ri.some((k) => cornerVertices[k] === node.anchor);
      const ringVertex = !keepsAnchor && ri.length === 1 ? cornerVertices[ri[0]!]! : -1;
      const useRing = ringVertex >= 0 && ringIsClean(R, ringVertex);
      // As the CPU evaluator: near a pole, the pole's neighbourhood shared by every cell near it.
      const pole = keepsAnchor || useRing ? -1 : poleNear(R, cornerVertices);
      const key = keepsAnchor ? 'a' : useRing ? `r${ringVertex}` : pole >= 0 ? `p${pole}` : `f${cf}`;
      let child = node.children.get(key);
      if (!child) {
        const faces = keepsAnchor
          ? anchorNeighbourhood(R, node.anchor)
          : pole >= 0
            ? poleNeighbourhood(R, pole)
            : faceNeighbourhood(R, useRing ? [ringVertex] : cornerVertices);
        child = extract(node, faces, keepsAnchor ? node.anchor : -1, useRing ? ringVertex : -1);
        node.children.set(key, child);
      }
      cells.set(c + 1 + q, compileCell(child.node, child.faceOf.get(cf)!));
    }
    return c;
  };

  // Roots: one node per local mesh of the plan, over plan points.
  const rootOf = (mesh: number, absLevel: number): Node => {
    const v0 = plan.localVertexOffsets[mesh]!;
    const pts = Int32Array.from(plan.localVertexPoints.subarray(v0, plan.localVertexOffsets[mesh + 1]!));
    const level = buildTopology(planLocalCage(plan, mesh, null, miniOptions)).level;
    return makeNode(level, pts, absLevel, 0, plan.localAnchor[mesh]!, plan.localCenter[mesh]!);
  };

  const nR = plan.regionKind.length;
  const regionCell = new Int32Array(nR).fill(-1);
  // Regions grouped by local mesh: each mesh's tree is compiled whole, then let go (bounded memory).
  const byMesh = new Map<number, number[]>();
  for (let r = 0; r < nR; r++) {
    const kind = plan.regionKind[r]!;
    if (kind === RegionKind.Patch) {
      const c = newCell(cellSize(CellKind.Patch));
      cells.set(c, CellKind.Patch);
      cells.set(c + 1, plan.regionIndex[r]!);
      regionCell[r] = c;
    } else if (kind === RegionKind.Ring || kind === RegionKind.Local) {
      const m = plan.regionIndex[r]!;
      const list = byMesh.get(m);
      if (list) list.push(r);
      else byMesh.set(m, [r]);
    }
  }
  let truncatedMeshes = 0;
  const numMeshes = plan.localVertexOffsets.length - 1;
  const meshFinestLevel = new Uint8Array(numMeshes).fill(plan.finestLevel);
  const { onProgress } = opts;
  const meshStride = Math.max(1, Math.ceil(byMesh.size / 64)); // about 64 calls
  let meshesDone = 0;
  for (const [mesh, regions] of byMesh) {
    if (onProgress && meshesDone++ % meshStride === 0) onProgress('descent', (meshesDone - 1) / byMesh.size);
    const rootLevel = plan.regionLevel[regions[0]!]!;
    // What a compile of this mesh appends, to roll back to.
    const mark = [dWave, dOffsets, dSources, dWeights, patchPoints, patchSharpnessOffsets, cells, ringSrc].map((g) => g.length);
    const marks = { rings: ringRecords.length, ringPoints };
    meshStart = dWave.length;
    const compileMesh = (level: number): boolean => {
      finest = level;
      overBudget = false;
      const root = rootOf(mesh, rootLevel);
      for (const r of regions) regionCell[r] = compileCell(root, plan.regionLocalFace[r]!);
      return !overBudget || level <= rootLevel;
    };
    const rollBack = () => {
      [dWave, dOffsets, dSources, dWeights, patchPoints, patchSharpnessOffsets, cells, ringSrc].forEach((g, i) => g.truncate(mark[i]!));
      ringRecords.length = marks.rings;
      ringPoints = marks.ringPoints;
    };
    if (!compileMesh(plan.finestLevel)) {
      // Past the budget: the deepest level that fits, by bisection (each try costs at most
      // the budget); the root level always fits (its cells are inner cells at once).
      rollBack();
      let fits = rootLevel;
      let fails = plan.finestLevel;
      while (fails - fits > 1) {
        const mid = (fits + fails) >> 1;
        const ok = compileMesh(mid);
        rollBack();
        if (ok) fits = mid;
        else fails = mid;
      }
      compileMesh(fits);
    }
    meshFinestLevel[mesh] = finest;
    if (finest < plan.finestLevel) truncatedMeshes++;
  }
  onProgress?.('descent', 1);

  // Renumber derived points by wave (stable), and every reference to them.
  const nD = dWave.length;
  const waves = dWave.take();
  let numWaves = 0;
  for (let i = 0; i < nD; i++) numWaves = Math.max(numWaves, waves[i]!);
  const waveOffsets = new Uint32Array(numWaves + 1);
  for (let i = 0; i < nD; i++) waveOffsets[waves[i]!]!++; // wave w ≥ 1 counted at index w
  for (let w = 1; w <= numWaves; w++) waveOffsets[w]! += waveOffsets[w - 1]!;
  // waveOffsets[w] is now the end of wave w, so wave w starts at waveOffsets[w − 1].
  const next = new Uint32Array(numWaves + 1);
  for (let w = 1; w <= numWaves; w++) next[w] = waveOffsets[w - 1]!;
  const newId = new Int32Array(nD);
  for (let i = 0; i < nD; i++) newId[i] = next[waves[i]!]!++;
  const remap = (p: number): number => (p >= numPlanPoints ? numPlanPoints + newId[p - numPlanPoints]! : p);
  const srcOff = dOffsets.take();
  let srcIds: Int32Array | null = dSources.take();
  let srcW: Float64Array | null = dWeights.take();
  const sizes = new Uint32Array(nD);
  for (let i = 0; i < nD; i++) sizes[newId[i]!] = srcOff[i + 1]! - srcOff[i]!;
  const pointOffsets = new Uint32Array(nD + 1);
  for (let i = 0; i < nD; i++) pointOffsets[i + 1] = pointOffsets[i]! + sizes[i]!;
  const pointSources = new Uint32Array(srcIds.length);
  const pointWeights = new Float64Array(srcIds.length);
  for (let i = 0; i < nD; i++) {
    let at = pointOffsets[newId[i]!]!;
    for (let k = srcOff[i]!; k < srcOff[i + 1]!; k++) {
      pointSources[at] = remap(srcIds[k]!);
      pointWeights[at++] = srcW[k]!;
    }
  }
  srcIds = srcW = null; // let go before the tables below
  for (let i = 0; i < patchPoints.length; i++) {
    const p = patchPoints.get(i);
    if (p >= 0) patchPoints.set(i, remap(p));
  }
  const cc = cells.take();
  // Point references: an inner cell's words 1..12, or 13 alone where it has a Gregory patch (word
  // 1 is then its corner bits), a split's 6..17 (present when its mask is not 0).
  for (let c = 0; c < cc.length; ) {
    const kind = cc[c]!;
    const size = kind === CellKind.Split ? cellSize(kind, cc[c + 5]!) : cellSize(kind);
    const first = kind === CellKind.Inner ? (cc[c + 13]! >= 0 ? 13 : 1) : kind === CellKind.Split ? 6 : size;
    for (let k = first; k < size; k++) if (cc[c + k]! >= 0) cc[c + k] = remap(cc[c + k]!);
    c += size;
  }
  // Rings: sources remapped; sector threads ordered by blocks (most first).
  const rings = Uint32Array.from(ringRecords);
  const numRings = rings.length / RING_STRIDE;
  const ringSrcIds = ringSrc.take();
  const ringSources = new Uint32Array(ringSrcIds.length);
  for (let i = 0; i < ringSources.length; i++) ringSources[i] = remap(ringSrcIds[i]!);
  const order = Array.from({ length: numRings }, (_, r) => r).sort(
    (a, b) => rings[RING_STRIDE * b + 2]! - rings[RING_STRIDE * a + 2]! || a - b,
  );
  const threads: number[] = [];
  let maxSteps = 0;
  for (const r of order) {
    rings[RING_STRIDE * r + 5] = threads.length;
    for (let i = 0; i < rings[RING_STRIDE * r]!; i++) threads.push(r);
    maxSteps = Math.max(maxSteps, rings[RING_STRIDE * r + 2]! - 1);
  }
  const ringStepThreads = new Uint32Array(maxSteps);
  for (let dStep = 0; dStep < maxSteps; dStep++) {
    let k = 0;
    for (const r of order) if (rings[RING_STRIDE * r + 2]! - 1 > dStep) k += rings[RING_STRIDE * r]!;
    ringStepThreads[dStep] = k;
  }
  const lines = compileLineRegions(plan, { cells: cc, regionCell, rings, ringPointBase: numPlanPoints + nD }, patchPoints, (sharp) =>
    patchSharpnessOffsets.push(sharpnessRows.add(sharp)),
  );
  const added = patchSharpnessOffsets.length > 0;
  const allPatchPoints = added ? concat(plan.patchPoints, patchPoints.take()) : plan.patchPoints;
  const allSharpnessOffsets = added ? concat(plan.patchSharpnessOffsets, patchSharpnessOffsets.take()) : plan.patchSharpnessOffsets;
  const allSharpnessRows = sharpnessRows.size > planSharpnessRows ? sharpnessRows.take() : plan.patchSharpnessRows;
  opts.onProgress?.('descent', 1);
  return {
    numPlanPoints,
    planWaveOffsets: plan.pointWaveOffsets.slice(),
    rings,
    ringSources,
    ringThreads: Uint32Array.from(threads),
    ringStepThreads,
    ringPointBase: numPlanPoints + nD,
    numRingPoints: ringPoints,
    pointOffsets,
    pointSources,
    pointWeights,
    waveOffsets,
    patchPoints: allPatchPoints,
    patchSharpnessOffsets: allSharpnessOffsets,
    patchSharpnessRows: allSharpnessRows,
    cells: cc,
    regionCell,
    lineRegions: lines.lineRegions,
    lineEntries: lines.entries,
    ringPatchFirst: lines.ringPatchFirst,
    ringPatchRing: lines.ringPatchRing,
    truncatedMeshes,
    meshFinestLevel,
    extractedFaces,
  };
}

/** a then b, in one new array. */
function concat<T extends Int32Array | Uint32Array>(a: T, b: T): T {
  const out = new (a.constructor as new (n: number) => T)(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

/**
 * Byte size of a descent's arrays; with `plan`, less the arrays it shares with that plan (the
 * patch tables, when the descent adds no patch).
 */
export function descentBytes(d: Descent, plan?: Plan): number {
  const shared = new Set<ArrayBufferLike>();
  if (plan) for (const v of Object.values(plan)) if (ArrayBuffer.isView(v)) shared.add(v.buffer);
  let n = 0;
  for (const v of Object.values(d)) if (ArrayBuffer.isView(v) && !shared.has(v.buffer)) n += v.byteLength;
  return n;
}
