/**
 * Limit surface evaluation from a plan: position, ∂/∂u, ∂/∂v and unit normal at any
 * (ptex face, u, v), with OpenSubdiv's ptex numbering and orientation (docs/limit.md).
 *
 * - Patch regions: the tensor-product crease B-spline of eval/bspline.ts (exact).
 * - Ring and local regions: Catmull-Clark iterated on the small local mesh alone, with the
 *   same rules as everything else (refine/), halving toward (u, v) until the cell holding
 *   it is a patch (exact), down to the plan's finest level; there the innermost cell is
 *   OpenSubdiv's Gregory end cap of the cell (eval/gregory.ts), as at isolation level 10.
 *
 * The level a ring sample lands on is ⌊−log2(max(u, v))⌋ below the region's level, as in
 * the article; refined local meshes are cached per region, so many samples cost little more
 * than one.
 */
import type { Cage, SubdivisionOptions } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type Plan, RegionKind } from '../plan/plan.js';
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
} from '../plan/regular.js';
import { interpolateLevel } from '../refine/interpolate.js';
import { neighbourhoodCage, planLocalCage } from '../plan/localMesh.js';
import { applyPlanStencils } from '../plan/stencils.js';
import { refineTopology } from '../refine/refineLevel.js';
import { applyWeights, chordStepsAt, cornerIsExact, limitPositionWeights, oneSidedTangentWeights } from '../plan/limitMasks.js';
import { vanishingCorners } from '../plan/gregoryMasks.js';
import { buildTopology } from '../topology/build.js';
import type { Level } from '../topology/level.js';
import { curveWeights } from './bspline.js';
import { cornerAt, evaluateGregory, gregoryPatchPoints } from './gregory.js';
import { VANISHING_STEP, blendNormals, normalFromDerivatives, unitCross } from './descentEval.js';

/** One limit sample: position, derivatives in ptex (u, v), unit normal (du × dv normalised; zero where du × dv vanishes, as on faces that repeat a vertex). */
export interface LimitSample {
  position: [number, number, number];
  du: [number, number, number];
  dv: [number, number, number];
  normal: [number, number, number];
}

/** Options of LimitEvaluator. */
export interface LimitOptions {
  /**
   * The finest level of each local mesh (Descent.meshFinestLevel): the descent compiles a mesh
   * past its budget of derived points to a shallower level, and this evaluator, given the
   * levels, stops there too. Default: the plan's finest level everywhere.
   */
  meshFinestLevel?: Uint8Array;
}

interface MiniNode {
  level: Level;
  positions: Float64Array;
  absLevel: number;
  /** Its local mesh's finest level: cells at it are innermost cells. */
  finest: number;
  /** Local index of the irregular vertex this mesh is the 3-ring of, or −1. */
  anchor: number;
  refined?: { level: Level; positions: Float64Array };
  /** Child neighbourhoods by key (ring vertex, or face·4 + quadrant). */
  children: Map<string, { node: MiniNode; faceOf: Map<number, number> }>;
}

const QUADRANT_CORNER = [0, 1, 3, 2];

export class LimitEvaluator {
  /**
   * How the last sample was evaluated: 1 on a patch (exact), 2 at an irregular corner's limit
   * point (exact position and normal; du, dv of the finest level's patch there), 3 in an innermost cell (position interpolated between
   * exact corner limit points, normal between their exact one-sided limit normals), 0 no surface.
   */
  lastSampleKind = 0;
  /**
   * Whether the last sample's innermost cell (or corner) has a corner without a one-sided limit
   * normal — interior valence 2, a smooth boundary corner, degenerate non-manifold corners:
   * where OpenSubdiv's own du × dv vanishes at the vertex (oneSidedTangentWeights).
   */
  lastSampleNearDegenerate = false;
  /** Whether the last innermost-cell sample was exactly on a corner whose tangents vanish (evaluateGregory). */
  private lastVanishing = false;
  /** Off while evaluate takes an irregular corner's du and dv from the finest level (the descent without evalCorner). */
  private cornerShortCut = true;
  private readonly inside = new Float64Array(12);
  private readonly atCorner = new Float64Array(12);
  /** Plan points (x, y, z each): the stencils applied to the cage positions. */
  readonly points: Float64Array;
  private readonly roots = new Map<number, MiniNode>();
  /**
   * Vertices of the local meshes built since the cache was last dropped (bounds memory: samples
   * come in ptex order), and the largest one built. The cache holds at least 16 times the
   * largest, so that a high-valence pole's meshes (each O(valence)) are rebuilt a bounded number
   * of times however many small meshes its faces' cells add: a count of meshes instead made the
   * pole's rebuilds, and so the whole tessellation, quadratic in its valence.
   */
  private verticesBuilt = 0;
  private largestBuilt = 0;
  /** Vertices of all the local meshes built so far (its work: linear in the samples, and in valence). */
  localVerticesBuilt = 0;
  private readonly miniOptions: SubdivisionOptions;
  private readonly grid = new Int32Array(16);
  private readonly sharp = new Float32Array(4);
  private readonly wu = new Float64Array(4);
  private readonly dwu = new Float64Array(4);
  private readonly wv = new Float64Array(4);
  private readonly dwv = new Float64Array(4);

  private readonly meshFinestLevel: Uint8Array | undefined;

  constructor(
    readonly plan: Plan,
    cagePositions: Float64Array,
    opts: LimitOptions = {},
  ) {
    this.meshFinestLevel = opts.meshFinestLevel;
    if (this.meshFinestLevel && this.meshFinestLevel.length !== plan.localVertexOffsets.length - 1) {
      throw new CcError(
        'option',
        `meshFinestLevel has ${this.meshFinestLevel.length} entries, the plan ${plan.localVertexOffsets.length - 1} local meshes`,
      );
    }
    if (cagePositions.length !== plan.numBaseVertices * 3) {
      throw new CcError('option', `the plan is for ${plan.numBaseVertices} vertices, got positions for ${cagePositions.length / 3}`);
    }
    this.points = new Float64Array(3 * (plan.stencilOffsets.length - 1));
    this.setCage(cagePositions);
    // Local meshes: artificial borders may be anything; real corners carry their sharpness as tags.
    this.miniOptions = { boundary: 'edge-only', creasing: plan.options.creasing, triangles: plan.options.triangles };
  }

  /** New cage positions (same topology): reruns the subdivision pass and drops cached local meshes. */
  setCage(cagePositions: Float64Array): void {
    const plan = this.plan;
    if (cagePositions.length !== plan.numBaseVertices * 3) {
      throw new CcError('option', `the plan is for ${plan.numBaseVertices} vertices, got positions for ${cagePositions.length / 3}`);
    }
    // The subdivision pass of the CPU mirror: every plan point from its stencil.
    applyPlanStencils(plan, cagePositions, this.points);
    this.roots.clear();
    this.verticesBuilt = 0;
  }

  get numPtexFaces(): number {
    return this.plan.ptexDepth.length;
  }

  /**
   * Evaluates ptex face `ptex` at (u, v) ∈ [0,1]² into `out` (12 numbers: position, du, dv,
   * normal). Returns false (and NaNs) where the face has no surface (holes).
   */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    const plan = this.plan;
    if (!(Number.isInteger(ptex) && ptex >= 0 && ptex < plan.ptexDepth.length) || !(u >= 0 && u <= 1 && v >= 0 && v <= 1)) {
      throw new CcError('option', `sample (${ptex}, ${u}, ${v}) is outside the ptex faces [0, ${plan.ptexDepth.length}) × [0,1]²`);
    }
    const d = plan.ptexDepth[ptex]!;
    const n = 1 << d;
    const x = Math.min(n - 1, Math.floor(u * n));
    const y = Math.min(n - 1, Math.floor(v * n));
    const s = u * n - x;
    const t = v * n - y;
    const r = plan.ptexRegionOffset[ptex]! + y * n + x;
    const kind = plan.regionKind[r]!;
    let ok = true;
    this.lastSampleKind = 1;
    this.lastSampleNearDegenerate = false;
    this.lastVanishing = false;
    if (kind === RegionKind.Patch) {
      const p = plan.regionIndex[r]!;
      for (let i = 0; i < 16; i++) this.grid[i] = plan.patchPoints[16 * p + i]!;
      for (let i = 0; i < 4; i++) this.sharp[i] = plan.patchSharpnessRows[plan.patchSharpnessOffsets[p]! + i]!;
      this.evalPatch(this.points, this.grid, this.sharp, s, t, n, out);
    } else if (kind === RegionKind.Ring || kind === RegionKind.Local) {
      const node = this.root(plan.regionIndex[r]!, plan.regionLevel[r]!);
      this.evalNode(node, plan.regionLocalFace[r]!, s, t, n, out);
    } else {
      out.fill(NaN);
      ok = false;
      this.lastSampleKind = 0;
    }
    if (ok && this.lastSampleKind === 1) normalFromDerivatives(out);
    if (ok && this.lastSampleKind === 2) {
      // Exactly on an irregular corner: position and normal are the exact limit's (evalCorner),
      // du and dv OpenSubdiv's — the derivatives of the patch at the finest level there (a
      // Gregory end cap, or the regular patch a feature corner becomes): the descent again
      // without the short cut. Kind and flags stay this sample's.
      const near = this.lastSampleNearDegenerate;
      this.cornerShortCut = false;
      this.evaluate(ptex, u, v, this.atCorner);
      this.cornerShortCut = true;
      for (let i = 3; i < 9; i++) out[i] = this.atCorner[i]!;
      this.lastSampleKind = 2;
      this.lastSampleNearDegenerate = near;
      this.lastVanishing = false;
    } else if (ok && this.lastVanishing) {
      // Exactly on a corner whose tangents vanish (evaluateGregory): the normal VANISHING_STEP
      // into the face, as DescentEvaluator and the GPU take it. Kind and flags stay this sample's.
      const kind = this.lastSampleKind;
      const near = this.lastSampleNearDegenerate;
      this.lastVanishing = false;
      this.evaluate(ptex, u + (0.5 - u) * VANISHING_STEP, v + (0.5 - v) * VANISHING_STEP, this.inside);
      for (let i = 9; i < 12; i++) out[i] = this.inside[i]!;
      this.lastSampleKind = kind;
      this.lastSampleNearDegenerate = near;
    }
    return ok;
  }

  /** Tensor-product crease B-spline over 16 points of `P` (indices −1 only where weights vanish). */
  private evalPatch(P: Float64Array, grid: Int32Array, sharp: Float32Array, s: number, t: number, scale: number, out: Float64Array): void {
    const { wu, dwu, wv, dwv } = this;
    curveWeights(s, sharp[0]!, sharp[1]!, wu, dwu);
    curveWeights(t, sharp[2]!, sharp[3]!, wv, dwv);
    out.fill(0, 0, 9);
    for (let j = 0; j < 4; j++) {
      for (let i = 0; i < 4; i++) {
        const g = grid[4 * j + i]!;
        const w = wv[j]! * wu[i]!;
        const a = wv[j]! * dwu[i]!;
        const b = dwv[j]! * wu[i]!;
        if (g < 0) continue; // beyond an infinitely sharp line: its weights are zero
        const px = P[3 * g]!;
        const py = P[3 * g + 1]!;
        const pz = P[3 * g + 2]!;
        out[0]! += w * px;
        out[1]! += w * py;
        out[2]! += w * pz;
        out[3]! += a * px;
        out[4]! += a * py;
        out[5]! += a * pz;
        out[6]! += b * px;
        out[7]! += b * py;
        out[8]! += b * pz;
      }
    }
    for (let i = 3; i < 9; i++) out[i]! *= scale;
  }

  private root(mesh: number, absLevel: number): MiniNode {
    let node = this.roots.get(mesh);
    if (node) return node;
    if (this.verticesBuilt > Math.max(MAX_CACHED_VERTICES, 16 * this.largestBuilt)) {
      this.roots.clear();
      this.verticesBuilt = 0;
    }
    const plan = this.plan;
    const v0 = plan.localVertexOffsets[mesh]!;
    const nv = plan.localVertexOffsets[mesh + 1]! - v0;
    const positions = new Float64Array(3 * nv);
    for (let i = 0; i < nv; i++) {
      const p = plan.localVertexPoints[v0 + i]!;
      positions[3 * i] = this.points[3 * p]!;
      positions[3 * i + 1] = this.points[3 * p + 1]!;
      positions[3 * i + 2] = this.points[3 * p + 2]!;
    }
    const cage = planLocalCage(plan, mesh, positions, this.miniOptions);
    node = this.node(cage, absLevel, this.meshFinestLevel?.[mesh] ?? plan.finestLevel, plan.localAnchor[mesh]!);
    this.roots.set(mesh, node);
    return node;
  }

  private node(cage: Cage, absLevel: number, finest: number, anchor = -1): MiniNode {
    const level = buildTopology(cage).level;
    this.verticesBuilt += level.numVertices;
    this.localVerticesBuilt += level.numVertices;
    this.largestBuilt = Math.max(this.largestBuilt, level.numVertices);
    return { level, positions: cage.positions, absLevel, finest, anchor, children: new Map() };
  }

  private evalNode(node: MiniNode, face: number, s: number, t: number, scale: number, out: Float64Array): void {
    const lv = node.level;
    if (isRegularPatch(lv, face)) {
      gatherGrid(lv, face, this.grid);
      lineSharpness(lv, face, this.sharp);
      this.evalPatch(node.positions, this.grid, this.sharp, s, t, scale, out);
      return;
    }
    if (node.absLevel >= node.finest) {
      this.evalInnermost(node, face, s, t, scale, out);
      return;
    }
    // A sample exactly on an irregular corner: the surface passes through that vertex's limit
    // point, so no further subdivision is needed (and a 9×9 grid never recurses deeply).
    if (this.cornerShortCut && (s === 0 || s === 1) && (t === 0 || t === 1)) {
      const k = s === 0 ? (t === 0 ? 0 : 3) : t === 0 ? 1 : 2;
      if (irregularCorners(lv, face).includes(k) && cornerIsExact(lv, face, k)) {
        this.evalCorner(node, face, k, scale, out);
        return;
      }
    }
    const qx = s < 0.5 ? 0 : 1;
    const qy = t < 0.5 ? 0 : 1;
    if (!node.refined) {
      const level = refineTopology(lv, this.miniOptions.creasing);
      node.refined = { level, positions: interpolateLevel(lv, level, node.positions, 3, this.miniOptions) };
    }
    const R = node.refined;
    const c = lv.faceOffsets[face]! + QUADRANT_CORNER[qy * 2 + qx]!;
    // A quadrant that is a patch in the refinement is the patch its own 2-ring would give (it
    // holds the one-rings of its corners, all exact in R): evaluated here, nothing extracted —
    // as the descent compile does. Extracting it cost a local mesh per sample cell near every EV.
    if (isRegularPatch(R.level, c)) {
      gatherGrid(R.level, c, this.grid);
      lineSharpness(R.level, c, this.sharp);
      this.evalPatch(R.positions, this.grid, this.sharp, 2 * s - qx, 2 * t - qy, 2 * scale, out);
      return;
    }
    const irr = irregularCorners(R.level, c);
    const o = R.level.faceOffsets[c]!;
    // Which neighbourhood of c to carry down (each lies inside the exactly refined part of R):
    // the anchor's 3-ring while c still touches the anchor (its vertex child keeps its index),
    // the clean ring of c's single irregular corner, or else c's own 2-ring.
    const cornerVertices = Array.from(R.level.faceVertices.subarray(o, o + 4));
    const keepsAnchor = node.anchor >= 0 && irr.some((k) => cornerVertices[k] === node.anchor);
    const ringVertex = !keepsAnchor && irr.length === 1 ? cornerVertices[irr[0]!]! : -1;
    const useRing = ringVertex >= 0 && ringIsClean(R.level, ringVertex);
    // Otherwise c's own 2-ring — or, near a pole, the pole's wider neighbourhood that every cell near it shares.
    const pole = keepsAnchor || useRing ? -1 : poleNear(R.level, cornerVertices);
    const key = keepsAnchor ? 'a' : useRing ? `r${ringVertex}` : pole >= 0 ? `p${pole}` : `f${c}`;
    let child = node.children.get(key);
    if (!child) {
      const faces = keepsAnchor
        ? anchorNeighbourhood(R.level, node.anchor)
        : pole >= 0
          ? poleNeighbourhood(R.level, pole)
          : faceNeighbourhood(R.level, useRing ? [ringVertex] : cornerVertices);
      child = this.extract(R.level, R.positions, faces, node.absLevel + 1, node.finest, keepsAnchor ? node.anchor : -1);
      node.children.set(key, child);
    }
    this.evalNode(child.node, child.faceOf.get(c)!, 2 * s - qx, 2 * t - qy, 2 * scale, out);
  }

  /** A local mesh of the given faces of a level, with that level's sharpness as tags. */
  private extract(
    lv: Level,
    P: Float64Array,
    faces: number[],
    absLevel: number,
    finest: number,
    anchor: number,
  ): { node: MiniNode; faceOf: Map<number, number> } {
    const { cage, localOf, faceOf } = neighbourhoodCage(lv, faces, P, this.miniOptions);
    return { node: this.node(cage, absLevel, finest, anchor >= 0 ? localOf.get(anchor)! : -1), faceOf };
  }

  /**
   * Innermost cell: OpenSubdiv's Gregory end cap of the cell (eval/gregory.ts: the 20-point
   * patch GregoryConverter builds from the corners' 1-rings at this level, and its basis), so
   * position, du, dv and normal are the reference's surface there. Where the patch cannot be
   * built (a corner whose faces are not all quads: a local mesh compiled to its root level 0),
   * interpolated: the position bilinear between the exact limit points of its four corners, the
   * normal the normalised bilinear blend of the corners' exact one-sided limit normals (corners
   * without one, where OpenSubdiv's du × dv vanishes, are left out), du and dv the cell's chords
   * projected onto the tangent plane of that normal.
   */
  private evalInnermost(node: MiniNode, face: number, s: number, t: number, scale: number, out: Float64Array): void {
    this.lastSampleKind = 3;
    const lv = node.level;
    const N = CORNER_NORMALS;
    this.cornerNormals(lv, node.positions, face, N, node.absLevel);
    for (let k = 0; k < 4; k++) if (N[3 * k] === 0 && N[3 * k + 1] === 0 && N[3 * k + 2] === 0) this.lastSampleNearDegenerate = true;
    if (gregoryPatchPoints(lv, node.positions, face, GREGORY)) {
      this.lastVanishing = evaluateGregory(GREGORY, s, t, scale, out, cornerAt(s, t) >= 0 ? vanishingCorners(lv, face) : 0);
      return;
    }
    const o = lv.faceOffsets[face]!;
    const L = INNER;
    for (let k = 0; k < 4; k++) this.limitPoint(lv, node.positions, lv.faceVertices[o + k]!, L, 3 * k);
    const w = [(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t];
    for (let c = 0; c < 3; c++) {
      out[c] = w[0]! * L[c]! + w[1]! * L[3 + c]! + w[2]! * L[6 + c]! + w[3]! * L[9 + c]!;
      out[3 + c] = scale * ((1 - t) * (L[3 + c]! - L[c]!) + t * (L[6 + c]! - L[9 + c]!));
      out[6 + c] = scale * ((1 - s) * (L[9 + c]! - L[c]!) + s * (L[6 + c]! - L[3 + c]!));
    }
    blendNormals(N, w, out);
  }

  /** The unit one-sided limit normal of each corner of a quad face of a local level into N (zero where none). */
  private cornerNormals(lv: Level, P: Float64Array, face: number, N: Float64Array, absLevel: number): void {
    for (let k = 0; k < 4; k++) oneSidedNormal(lv, P, face, k, N, 3 * k, chordStepsAt(absLevel));
  }

  /**
   * At corner k of a cell whose vertex is irregular: the exact limit point, the exact
   * one-sided limit normal (oneSidedTangentWeights), and as du, dv the cell's edge chords to
   * its neighbouring corners' limit points projected onto that normal's tangent plane — which
   * evaluate then replaces by the finest level's (its second descent, without this short cut).
   */
  private evalCorner(node: MiniNode, face: number, k: number, scale: number, out: Float64Array): void {
    this.lastSampleKind = 2;
    const lv = node.level;
    const o = lv.faceOffsets[face]!;
    const L = INNER;
    for (let i = 0; i < 4; i++) this.limitPoint(lv, node.positions, lv.faceVertices[o + i]!, L, 3 * i);
    // Chords along the cell's u and v edges at corner k, pointing toward +u and +v.
    const next = (k + 1) & 3;
    const prev = (k + 3) & 3;
    for (let c = 0; c < 3; c++) {
      const a = L[3 * next + c]! - L[3 * k + c]!;
      const b = L[3 * prev + c]! - L[3 * k + c]!;
      // Corner 0: next is +u, prev is +v; corner 1: next is +v, prev is −u; and so on around.
      const [uc, vc] = k === 0 ? [a, b] : k === 1 ? [-b, a] : k === 2 ? [-a, -b] : [b, -a];
      out[3 + c] = scale * uc;
      out[6 + c] = scale * vc;
      out[c] = L[3 * k + c]!;
    }
    const N = CORNER_NORMALS;
    N.fill(0);
    oneSidedNormal(lv, node.positions, face, k, N, 3 * k, chordStepsAt(node.absLevel));
    if (N[3 * k] === 0 && N[3 * k + 1] === 0 && N[3 * k + 2] === 0) this.lastSampleNearDegenerate = true;
    const w = [0, 0, 0, 0];
    w[k] = 1;
    blendNormals(N, w, out);
  }

  /** Limit position of vertex v of a local level (exact, by its rule's limit mask). */
  private limitPoint(lv: Level, P: Float64Array, v: number, out: Float64Array, at: number): void {
    applyWeights(limitPositionWeights(lv, v), P, out, at);
  }
}

const INNER = new Float64Array(12);
const GREGORY = new Float64Array(60);
const CORNER_NORMALS = new Float64Array(12);
const TANGENTS = new Float64Array(6);
/** The local-mesh cache's budget in vertices (about 2048 meshes of a typical cage). */
const MAX_CACHED_VERTICES = 1 << 17;

/** The unit one-sided limit normal of corner k of a face of a level into N[at..at+2] (zero where there is none). */
function oneSidedNormal(lv: Level, P: Float64Array, face: number, k: number, N: Float64Array, at: number, chordSteps: number): void {
  N[at] = N[at + 1] = N[at + 2] = 0;
  const m = oneSidedTangentWeights(lv, face, k, chordSteps);
  if (!m) return;
  applyWeights(m[0], P, TANGENTS, 0);
  applyWeights(m[1], P, TANGENTS, 3);
  unitCross(TANGENTS, N, at);
}

const evaluators = new WeakMap<Plan, WeakMap<Float64Array, LimitEvaluator>>();

/**
 * The limit surface at (ptexFace, u, v): position, ∂/∂u, ∂/∂v and unit normal, or null where
 * the face has no surface. Caches an evaluator per (plan, positions array): when the cage
 * moves, pass a new array (or keep a `LimitEvaluator` and call its `setCage`).
 */
export function evaluateLimit(plan: Plan, points: Float64Array, ptexFace: number, u: number, v: number): LimitSample | null {
  let byPoints = evaluators.get(plan);
  if (!byPoints) evaluators.set(plan, (byPoints = new WeakMap()));
  let ev = byPoints.get(points);
  if (!ev) byPoints.set(points, (ev = new LimitEvaluator(plan, points)));
  const out = new Float64Array(12);
  if (!ev.evaluate(ptexFace, u, v, out)) return null;
  return {
    position: [out[0]!, out[1]!, out[2]!],
    du: [out[3]!, out[4]!, out[5]!],
    dv: [out[6]!, out[7]!, out[8]!],
    normal: [out[9]!, out[10]!, out[11]!],
  };
}
