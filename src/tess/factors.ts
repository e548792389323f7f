/**
 * Adaptive tessellation factors from a camera: how many segments each cage edge gets and how
 * fine each face's interior is, so that the on-screen distance between the limit surface and
 * its tessellation stays under a target in pixels. The CPU mirror of src/gpu/shaders/
 * factors.wgsl (same samples, same arithmetic, same order), used by the tests and by the CPU
 * backend.
 *
 * Metric. Along a cage edge the limit curve is sampled at t = 0, ¼, ½, ¾, 1 (evaluated from
 * the edge's owner face, like the tessellation's own edge samples) and projected to pixels;
 * the largest second difference Δ estimates |P''| ≈ 16 Δ, and a chord over 1/k of the edge
 * deviates from the curve by about |P''| / (8 k²) = 2 Δ / k². So k = ⌈√(2 Δ / ε)⌉ for a
 * target error ε pixels, and also at least the projected length over `maxSegmentPx` (no
 * triangle edge longer than that on screen). A face's interior factor is the same bound from
 * a 5×5 grid of samples per ptex face (spacing ¼: deviation 2 Δ / m²), and at least the mean
 * of its sides, clamped to [2, maxFactor]. Edges of triangles and n-gons get an even factor
 * (their two halves belong to two ptex faces).
 *
 * Culling: a face whose 5×5 samples all lie outside one plane of the view frustum (with a
 * margin of `cullMargin` of the clip extent), or whose sampled normals all face away from the
 * eye by more than `backfaceCos`, emits nothing. These are tests on samples, not bounds: the
 * margins are what keeps silhouettes and bulges between samples.
 *
 * Displaced surfaces (a `BoundedSurface`: DisplacedEvaluator, the limit surface moved by a map
 * by at most `bound`): the metric above runs on the displaced samples (positions and normals
 * from its evaluate), so displaced detail is diced where it shows on screen. The frustum test
 * instead takes the smooth limit samples (`positions`), each grown to a ball of radius `bound`:
 * a sample counts as outside a plane only when its whole ball is (the plane's clip function is
 * Lipschitz with constant |row| + (1 + margin)·|row w| in world space, so the test subtracts
 * bound × that), and a face is culled only when every ball is outside the same plane. So the
 * displacement between the samples can never bring a culled face into view, whatever the
 * map's frequency; with bound 0 it is the test above, bit for bit. Back faces keep the sample
 * test, on the displaced normals (the facets actually drawn), with the same cosine margin.
 *
 * Budget: when the total triangle count exceeds `maxTriangles`, every factor is scaled by
 * √(budget / total) (rounded down, at least 1 and 2) and counted again; if it still does not
 * fit, the output is empty (the GPU's overflow rule).
 */
import { curveWeights } from '../eval/bspline.js';
import type { LimitEvaluator } from '../eval/limit.js';
import { CellKind, type Descent, RING_NORMAL_SLOT, RING_STRIDE } from '../plan/records.js';
import { CORNER_X, CORNER_Y, QUADRANT_CORNER, ringBlockSize, ringPatchLattice, ringSlotAround } from '../plan/sectorRing.js';
import { decrementSharpness, isInfinite, isSemiSharp } from '../rules/crease.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';
import type { AdaptiveFactors } from './adaptive.js';
import type { TessLayout } from './uniform.js';
import { CELL_SAFETY, ERROR_SAFETY, FACE_GRID, LEAF_CELLS, MAX_CELL_LEAVES, RING_STOP } from './factorConstants.js';

export interface AdaptiveSettings {
  /** Column-major 4×4 view-projection (WebGPU clip space, z ∈ [0, 1]). */
  viewProjection: ArrayLike<number>;
  eye: ArrayLike<number>;
  width: number;
  height: number;
  /** Target on-screen geometric error in pixels (default 0.5). */
  errorPx?: number;
  /** Longest on-screen segment in pixels (default 64; 0: no length criterion). */
  maxSegmentPx?: number;
  /** Largest factor (default 64). */
  maxFactor?: number;
  /** Frustum culling margin as a fraction of the clip extent (default 0.1; negative: no frustum culling). */
  cullMargin?: number;
  /** Back-face culling: cull when every sampled normal has dot(n, toEye) < −backfaceCos (default 0.2; ≥ 1: never). */
  backfaceCos?: number;
  /** false: no culling at all (cullMargin and backfaceCos ignored): the whole surface, closed for a closed cage. */
  cull?: boolean;
}

// ERROR_SAFETY and FACE_GRID live in factorConstants.ts (a leaf the shader generator reads).
export { CELL_SAFETY, ERROR_SAFETY, FACE_GRID, LEAF_CELLS, MAX_CELL_LEAVES, RING_STOP };

/**
 * A surface within `bound` of a smooth base surface `positions` (DisplacedEvaluator): the
 * factors measure the surface itself, frustum culling tests the base's samples grown by `bound`.
 */
export interface BoundedSurface {
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean;
  readonly positions: Pick<LimitEvaluator, 'evaluate'>;
  readonly bound: number;
}

function isBounded(e: Pick<LimitEvaluator, 'evaluate'>): e is BoundedSurface {
  const b = e as Partial<BoundedSurface>;
  return typeof b.bound === 'number' && typeof b.positions?.evaluate === 'function';
}

/**
 * Lipschitz constants (world space) of the frustum test's six plane functions, for the balls
 * of a BoundedSurface: |a_x| + k|a_w|, |a_y| + k|a_w| (left/right, bottom/top), |a_w| (behind
 * the eye), |a_z| + k|a_w| (far), with a_r the xyz part of row r of the view-projection and
 * k = 1 + margin. adaptive.wgsl's faceFactors computes the same.
 */
export function cullSlopes(m: ArrayLike<number>, margin: number): [number, number, number, number] {
  const row = (r: number) => length3(m[r]!, m[4 + r]!, m[8 + r]!);
  const k = 1 + margin;
  const w = row(3);
  return [row(0) + k * w, row(1) + k * w, w, row(2) + k * w];
}

export const ADAPTIVE_DEFAULTS = { errorPx: 0.5, maxSegmentPx: 64, maxFactor: 64, cullMargin: 0.1, backfaceCos: 0.2 } as const;

/** Where the point at t ∈ [0, 1] along local edge k (from corner k) of face f lies: ptex face and (u, v). */
export function edgeSampleParam(plan: Plan, base: Level, f: number, k: number, t: number): [number, number, number] {
  const n = base.faceOffsets[f + 1]! - base.faceOffsets[f]!;
  const p0 = plan.facePtexOffset[f]!;
  if (n === 4) {
    if (k === 0) return [p0, t, 0];
    if (k === 1) return [p0, 1, t];
    if (k === 2) return [p0, 1 - t, 1];
    return [p0, 0, 1 - t];
  }
  if (t <= 0.5) return [p0 + k, 2 * t, 0];
  return [p0 + ((k + 1) % n), 0, 2 * (1 - t)];
}

/** Pixel position of a world point, or null behind the eye (w ≤ 0). */
function project(
  m: ArrayLike<number>,
  x: number,
  y: number,
  z: number,
  width: number,
  height: number,
  out: Float64Array,
  at: number,
): boolean {
  const cx = m[0]! * x + m[4]! * y + m[8]! * z + m[12]!;
  const cy = m[1]! * x + m[5]! * y + m[9]! * z + m[13]!;
  const cw = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
  if (!(cw > 1e-9)) return false;
  out[at] = ((cx / cw) * 0.5 + 0.5) * width;
  out[at + 1] = (0.5 - (cy / cw) * 0.5) * height;
  return true;
}

/**
 * |(x, y)| as WGSL's length() computes it, √(x² + y²) (Math.hypot, which guards against
 * overflow and differs from this in the last bit about a third of the time, costs about 20×
 * as much in V8; pixel coordinates are far from overflowing).
 */
function length2(x: number, y: number): number {
  return Math.sqrt(x * x + y * y);
}

/** |(x, y, z)| as WGSL's length(): √(x² + y² + z²). */
function length3(x: number, y: number, z: number): number {
  return Math.sqrt(x * x + y * y + z * z);
}

/**
 * Factors (before the budget) for every edge and face: the CPU mirror of adaptive-factors.wgsl's
 * edgeFactors and faceFactors. A DescentEvaluator (the GPU's own surface: stored patches and
 * their control points) gets the factors from bounds on the control nets (`boundedFactors`,
 * the GPU's path without a displacement map); any other evaluator — a displaced surface, or one
 * without control nets — gets them from samples (`sampledFactors`, the GPU's path with a map).
 */
export function adaptiveFactors(
  plan: Plan,
  base: Level,
  layout: TessLayout,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  s: AdaptiveSettings,
): AdaptiveFactors {
  if (!isBounded(evaluator) && hasNets(evaluator)) return boundedFactors(plan, base, layout, evaluator, s);
  return sampledFactors(plan, base, layout, evaluator, s);
}

/** Factors from samples of the surface (5 per edge, 5×5 per ptex face): the path for displaced surfaces. */
export function sampledFactors(
  plan: Plan,
  base: Level,
  layout: TessLayout,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  s: AdaptiveSettings,
): AdaptiveFactors {
  const eps = s.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
  const maxSeg = s.maxSegmentPx ?? ADAPTIVE_DEFAULTS.maxSegmentPx;
  const maxFactor = s.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor;
  const margin = s.cull === false ? -1 : (s.cullMargin ?? ADAPTIVE_DEFAULTS.cullMargin);
  const backCos = s.cull === false ? 2 : (s.backfaceCos ?? ADAPTIVE_DEFAULTS.backfaceCos);
  const m = s.viewProjection;
  const sample = new Float64Array(12);
  const px = new Float64Array(10);
  const edge = new Uint32Array(base.numEdges);
  const face = new Uint32Array(base.numFaces);
  const inNonQuad = new Uint8Array(base.numEdges);
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    if (n !== 4) for (let k = 0; k < n; k++) inNonQuad[base.faceEdges[o + k]!] = 1;
  }
  for (let e = 0; e < base.numEdges; e++) {
    const f = layout.edgeOwner[e]!;
    if (f < 0) continue;
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    let k = 0;
    while (base.faceEdges[o + k] !== e) k++;
    let behind = false;
    for (let i = 0; i < 5; i++) {
      const [p, u, v] = edgeSampleParam(plan, base, f, k, i / 4);
      evaluator.evaluate(p, u, v, sample);
      if (!project(m, sample[0]!, sample[1]!, sample[2]!, s.width, s.height, px, 2 * i)) behind = true;
    }
    let factor = maxFactor;
    if (!behind) {
      let d = 0;
      let len = 0;
      for (let i = 1; i < 4; i++)
        d = Math.max(d, length2(px[2 * i - 2]! - 2 * px[2 * i]! + px[2 * i + 2]!, px[2 * i - 1]! - 2 * px[2 * i + 1]! + px[2 * i + 3]!));
      for (let i = 0; i < 4; i++) len += length2(px[2 * i + 2]! - px[2 * i]!, px[2 * i + 3]! - px[2 * i + 1]!);
      factor = Math.max(1, Math.ceil(Math.sqrt((2 * ERROR_SAFETY * d) / eps)), maxSeg > 0 ? Math.ceil(len / maxSeg) : 1);
      factor = Math.min(factor, maxFactor);
    }
    if (inNonQuad[e] && factor % 2) factor = factor + 1 > maxFactor ? factor - 1 : factor + 1;
    if (inNonQuad[e] && factor < 2) factor = 2;
    edge[e] = factor;
    void n;
  }
  const G = FACE_GRID;
  const grid = new Float64Array(2 * G * G);
  const toEye = [0, 0, 0];
  // Displaced surfaces: frustum culling on the smooth samples grown by the bound (header).
  const bounded = isBounded(evaluator) ? evaluator : null;
  const R = bounded ? bounded.bound : 0;
  const [lx, ly, lw, lz] = cullSlopes(m, margin);
  const smooth = new Float64Array(12);
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const domains = n === 4 ? 1 : n;
    let d = 0;
    // Frustum planes: all samples beyond one of them → culled. Back faces: all normals away.
    let outside = 0b111111;
    let allBack = true;
    let behind = false;
    for (let c = 0; c < domains; c++) {
      for (let j = 0; j < G; j++) {
        for (let i = 0; i < G; i++) {
          evaluator.evaluate(p0 + c, i / (G - 1), j / (G - 1), sample);
          const x = sample[0]!;
          const y = sample[1]!;
          const z = sample[2]!;
          // The point the frustum test takes: the sample, or for a displaced surface its smooth limit point (a ball of radius R).
          let bx = x,
            by = y,
            bz = z;
          if (bounded) {
            bounded.positions.evaluate(p0 + c, i / (G - 1), j / (G - 1), smooth);
            bx = smooth[0]!;
            by = smooth[1]!;
            bz = smooth[2]!;
          }
          const cx = m[0]! * bx + m[4]! * by + m[8]! * bz + m[12]!;
          const cy = m[1]! * bx + m[5]! * by + m[9]! * bz + m[13]!;
          const cz = m[2]! * bx + m[6]! * by + m[10]! * bz + m[14]!;
          const cw = m[3]! * bx + m[7]! * by + m[11]! * bz + m[15]!;
          const w = Math.abs(cw) * (1 + margin);
          let bits = 0;
          if (cx < -w - R * lx) bits |= 1;
          if (cx > w + R * lx) bits |= 2;
          if (cy < -w - R * ly) bits |= 4;
          if (cy > w + R * ly) bits |= 8;
          if (cw <= -R * lw) bits |= 16;
          if (cz > w + R * lz) bits |= 32;
          outside &= bits;
          toEye[0] = s.eye[0]! - x;
          toEye[1] = s.eye[1]! - y;
          toEye[2] = s.eye[2]! - z;
          const l = length3(toEye[0]!, toEye[1]!, toEye[2]!);
          const dn = l > 0 ? (sample[9]! * toEye[0]! + sample[10]! * toEye[1]! + sample[11]! * toEye[2]!) / l : 0;
          if (!(dn < -backCos)) allBack = false;
          if (!project(m, x, y, z, s.width, s.height, grid, 2 * (G * j + i))) behind = true;
        }
      }
      if (!behind) {
        // Second differences along u (rows) and along v (columns).
        for (let r = 0; r < G; r++) {
          for (let q = 1; q < G - 1; q++) {
            const a = 2 * (G * r + q);
            d = Math.max(d, length2(grid[a - 2]! - 2 * grid[a]! + grid[a + 2]!, grid[a - 1]! - 2 * grid[a + 1]! + grid[a + 3]!));
            const b = 2 * (G * q + r);
            d = Math.max(
              d,
              length2(grid[b - 2 * G]! - 2 * grid[b]! + grid[b + 2 * G]!, grid[b - 2 * G + 1]! - 2 * grid[b + 1]! + grid[b + 2 * G + 1]!),
            );
          }
        }
      }
    }
    const culled = (margin >= 0 && outside !== 0) || (backCos < 1 && allBack);
    if (culled) continue;
    let sides = 0;
    for (let k = 0; k < n; k++) sides += edge[base.faceEdges[o + k]!]!;
    const mean = n === 4 ? sides / 4 : sides / (2 * n);
    // Spacing h = 1/(G−1): |P''| ≈ Δ/h², a chord over 1/m deviates |P''|/(8m²).
    const h2 = (G - 1) * (G - 1);
    let mf = behind ? maxFactor : Math.max(Math.ceil(Math.sqrt((ERROR_SAFETY * h2 * d) / (8 * eps))), Math.ceil(mean));
    mf = Math.min(Math.max(mf, 2), maxFactor);
    face[f] = mf;
  }
  return { edge, face };
}

/** Scales factors by `scale` (< 1) as the budget step does: ⌊k·scale⌋, at least 1 (2 and even for edges of non-quads), faces at least 2. */
export function scaleFactors(base: Level, layout: TessLayout, factors: AdaptiveFactors, scale: number): AdaptiveFactors {
  const edge = factors.edge.slice();
  const face = factors.face.slice();
  const inNonQuad = new Uint8Array(base.numEdges);
  for (let f = 0; f < base.numFaces; f++) {
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    if (n !== 4 && layout.faceUsed[f]) for (let k = 0; k < n; k++) inNonQuad[base.faceEdges[o + k]!] = 1;
  }
  for (let e = 0; e < edge.length; e++) {
    if (edge[e] === 0) continue;
    let k = Math.max(1, Math.floor(edge[e]! * scale));
    if (inNonQuad[e]) k = Math.max(2, k - (k % 2));
    edge[e] = k;
  }
  for (let f = 0; f < face.length; f++) if (face[f] !== 0) face[f] = Math.max(2, Math.floor(face[f]! * scale));
  return { edge, face };
}

// ---- Factors from bounds on the control nets (boundedFactors; adaptive-factors.wgsl's bound path). ----

/**
 * What the bound path reads (DescentEvaluator): the plan's stored patches (16 point ids and 4
 * line sharpnesses each, `Descent.patchPoints` / `patchSharpnessRows`), the points they index
 * (`points`, x y z per plan point) and the surface itself, for the regions that are no patch.
 */
export interface ControlNets {
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean;
  regionPatch(ptex: number, x: number, y: number): number;
  readonly descent: Descent;
  readonly points: Float64Array;
}

function hasNets(e: Pick<LimitEvaluator, 'evaluate'>): e is ControlNets {
  const n = e as Partial<ControlNets>;
  return n.descent !== undefined && n.points instanceof Float64Array && typeof n.regionPatch === 'function';
}

/** loadNet's result: stored patch's 4×4 control points (x y z, index 4j + i, i along u) with phantoms. */
const NET = new Float64Array(48);
/** projectNet's result: NET in pixels (x y per point). */
const NET_PX = new Float64Array(32);
const CURVE = new Float64Array(8);
const HALF_LEFT = new Float64Array(8);
const HALF_RIGHT = new Float64Array(8);
const CHAIN = new Float64Array(8);
const BOTH_LEFT = new Float64Array(8);
const BOTH_RIGHT = new Float64Array(8);
const CW = new Float64Array(4);
const CDW = new Float64Array(4);

/** P[to] = 2 P[a] − P[b] (xyz, in NET): curveWeights' phantom point beyond an infinitely sharp line; not a point of the plan (NET_ID −1). */
function phantom(to: number, a: number, b: number): void {
  for (let c = 0; c < 3; c++) NET[3 * to + c] = 2 * NET[3 * a + c]! - NET[3 * b + c]!;
  NET_ID[to] = -1;
}

/** The plan point behind each of NET's 16 points (projectNet's cache key), −1 for a phantom. */
const NET_ID = new Int32Array(16);
/**
 * Whether NET holds the world points yet: a net of plan points only is loaded lazily (projectNet
 * reads a point's coordinates where it projects it; netCull loads them for its facets), since
 * most nets need neither (their points projected by an earlier net, their face's facing decided).
 */
let netLoaded = false;

/** NET's world points from NET_ID (a net without phantoms). */
function fillNet(P: Float64Array): void {
  for (let g = 0; g < 16; g++) {
    const id = NET_ID[g]!;
    NET[3 * g] = P[3 * id]!;
    NET[3 * g + 1] = P[3 * id + 1]!;
    NET[3 * g + 2] = P[3 * id + 2]!;
  }
  netLoaded = true;
}

/**
 * Stored patch `pid`'s control net in world space (WGSL loadNet): its 16 points, and where a
 * line end is infinitely sharp the phantom points curveWeights puts there (2·P1 − P2, columns 0
 * and 3 along u, rows 0 and 3 along v; the ids there are −1). The patch is then exactly the
 * uniform bicubic B-spline of this net for smooth and infinitely sharp lines. Without phantoms
 * only the ids are read here (netLoaded).
 */
function loadNet(nets: ControlNets, pid: number): void {
  const d = nets.descent;
  const P = nets.points;
  const ids = d.patchPoints;
  let missing = false;
  for (let g = 0; g < 16; g++) {
    const id = ids[16 * pid + g]!;
    NET_ID[g] = id;
    if (id < 0) missing = true;
  }
  const rows = d.patchSharpnessRows;
  const sh = d.patchSharpnessOffsets[pid]!;
  const u0 = isInfinite(rows[sh]!);
  const u1 = isInfinite(rows[sh + 1]!);
  const v0 = isInfinite(rows[sh + 2]!);
  const v1 = isInfinite(rows[sh + 3]!);
  netLoaded = false;
  if (!(missing || u0 || u1 || v0 || v1)) return;
  for (let g = 0; g < 16; g++) {
    const id = NET_ID[g]!;
    if (id >= 0) {
      NET[3 * g] = P[3 * id]!;
      NET[3 * g + 1] = P[3 * id + 1]!;
      NET[3 * g + 2] = P[3 * id + 2]!;
    } else NET[3 * g] = NET[3 * g + 1] = NET[3 * g + 2] = 0;
  }
  netLoaded = true;
  for (let j = 0; j < 4; j++) {
    if (u0) phantom(4 * j, 4 * j + 1, 4 * j + 2);
    if (u1) phantom(4 * j + 3, 4 * j + 2, 4 * j + 1);
  }
  for (let i = 0; i < 4; i++) {
    if (v0) phantom(i, 4 + i, 8 + i);
    if (v1) phantom(12 + i, 8 + i, 4 + i);
  }
}

/**
 * The pass's projected points (one thread's): a plan point is read by up to 16 nets (the patches
 * around it, a ring's three patches a level and its neighbour sectors' — Big Guy's 4 778 patches
 * read 15 000 points, Imrod's 60 000 read 109 000), so projectNet projects each once per pass and
 * keeps its pixels and its frustum bits (cullPoint's; bit 6: behind the eye, no pixels) by point
 * id: functions of the point and the camera, so the same numbers. Direct-mapped by the id's low
 * bits (a slot holds the last id there); newNetPass empties it.
 */
const POINT_SLOTS = 1 << 15;
const POINT_CACHE = {
  // Allocated by the first pass (newNetPass): 672 KB a thread.
  id: new Int32Array(0),
  px: new Float64Array(0),
  bits: new Uint8Array(0),
  /** The pass's frustum margin (the bits'). */
  margin: 0,
};
/** projectNet's frustum bits of NET's points (cullPoint's), ANDed: the planes every point is beyond (netCull). */
let netOutside = 0;
const BEHIND_BIT = 64;

/** The frustum bits (cullPoint's) and pixels (project's: into px[at], px[at + 1] unless behind, BEHIND_BIT then) of a world point. */
function projectPoint(
  m: ArrayLike<number>,
  width: number,
  height: number,
  margin: number,
  x: number,
  y: number,
  z: number,
  px: Float64Array,
  at: number,
): number {
  // cullPoint's and project's clip coordinates: the same expressions.
  const cx = m[0]! * x + m[4]! * y + m[8]! * z + m[12]!;
  const cy = m[1]! * x + m[5]! * y + m[9]! * z + m[13]!;
  const cz = m[2]! * x + m[6]! * y + m[10]! * z + m[14]!;
  const cw = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
  const w = Math.abs(cw) * (1 + margin);
  let bits = 0;
  if (cx < -w) bits |= 1;
  if (cx > w) bits |= 2;
  if (cy < -w) bits |= 4;
  if (cy > w) bits |= 8;
  if (cw <= 0) bits |= 16;
  if (cz > w) bits |= 32;
  if (!(cw > 1e-9)) return bits | BEHIND_BIT;
  px[at] = ((cx / cw) * 0.5 + 0.5) * width;
  px[at + 1] = (0.5 - (cy / cw) * 0.5) * height;
  return bits;
}

/**
 * NET in pixels (WGSL projectNet): false when a point is behind the eye (its pixels are then
 * left as they were, as project leaves them). Also the frustum planes every point is beyond
 * (cullPoint's bits, ANDed) into netOutside, for netCull. A plan point's pixels and bits come
 * from POINT_CACHE after its first net.
 */
function projectNet(s: AdaptiveSettings, P: Float64Array): boolean {
  const m = s.viewProjection;
  const c = POINT_CACHE;
  const cid = c.id;
  const cpx = c.px;
  const cbits = c.bits;
  const px = NET_PX;
  let all = 63;
  let behind = 0;
  for (let g = 0; g < 16; g++) {
    const id = NET_ID[g]!;
    let bits: number;
    if (id < 0) bits = projectPoint(m, s.width, s.height, c.margin, NET[3 * g]!, NET[3 * g + 1]!, NET[3 * g + 2]!, px, 2 * g);
    else {
      const slot = id & (POINT_SLOTS - 1);
      if (cid[slot] !== id) {
        cid[slot] = id;
        cbits[slot] = projectPoint(m, s.width, s.height, c.margin, P[3 * id]!, P[3 * id + 1]!, P[3 * id + 2]!, cpx, 2 * slot);
      }
      bits = cbits[slot]!;
      if (!(bits & BEHIND_BIT)) {
        px[2 * g] = cpx[2 * slot]!;
        px[2 * g + 1] = cpx[2 * slot + 1]!;
      }
    }
    all &= bits;
    behind |= bits;
  }
  netOutside = all;
  return !(behind & BEHIND_BIT);
}

/** Largest second difference of a control polygon of 4 pixel points (x y each; WGSL secondDifference). */
function secondDifference(q: Float64Array): number {
  return Math.max(
    length2(q[0]! - 2 * q[2]! + q[4]!, q[1]! - 2 * q[3]! + q[5]!),
    length2(q[2]! - 2 * q[4]! + q[6]!, q[3]! - 2 * q[5]! + q[7]!),
  );
}

/** One halving of the segment Q1–Q2 by the 1D crease rules (curveWeights' step, WGSL halveCurve): its left and right halves. */
function halveCurve(q: Float64Array, a: number, b: number, left: Float64Array, right: Float64Array): void {
  const wa = Math.min(a, 1);
  const wb = Math.min(b, 1);
  for (let c = 0; c < 2; c++) {
    const q0 = q[c]!;
    const q1 = q[2 + c]!;
    const q2 = q[4 + c]!;
    const q3 = q[6 + c]!;
    const e12 = 0.5 * (q1 + q2);
    const v1 = wa * q1 + (1 - wa) * ((q0 + 6 * q1 + q2) / 8);
    const v2 = wb * q2 + (1 - wb) * ((q1 + 6 * q2 + q3) / 8);
    left[c] = 0.5 * (q0 + q1);
    left[2 + c] = v1;
    left[4 + c] = e12;
    left[6 + c] = v2;
    right[c] = v1;
    right[2 + c] = e12;
    right[4 + c] = v2;
    right[6 + c] = 0.5 * (q2 + q3);
  }
}

/** Phantom ends of a pixel polygon (2·Q1 − Q2 at an infinitely sharp end), as curveWeights puts them. */
function curvePhantoms(q: Float64Array, a: number, b: number): void {
  for (let c = 0; c < 2; c++) {
    if (isInfinite(a)) q[c] = 2 * q[2 + c]! - q[4 + c]!;
    if (isInfinite(b)) q[6 + c] = 2 * q[4 + c]! - q[2 + c]!;
  }
}

/**
 * sup |C''| over the segment Q1–Q2 of a curve with sharpness a at Q1 and b at Q2, at most one
 * of them semisharp (WGSL sharpChain). A smooth or infinitely sharp segment is one uniform cubic
 * B-spline piece, whose second derivative is the linear B-spline of its polygon's second
 * differences: |C''| ≤ max |Δ²Q|. A semisharp end is halved toward, as curveWeights does until
 * the sharpness has decayed; each half left behind is such a piece over 2^−level of the
 * parameter, so it bounds |C''| by 4^level · max |Δ²|.
 */
function sharpChain(q: Float64Array, a0: number, b0: number): number {
  const c = CHAIN;
  c.set(q);
  let a = a0;
  let b = b0;
  let best = 0;
  let scale = 1;
  for (let step = 0; step < 32; step++) {
    curvePhantoms(c, a, b);
    if (!isSemiSharp(a) && !isSemiSharp(b)) {
      best = Math.max(best, scale * secondDifference(c));
      break;
    }
    halveCurve(c, a, b, HALF_LEFT, HALF_RIGHT);
    if (isSemiSharp(a)) {
      curvePhantoms(HALF_RIGHT, 0, decrementSharpness(b));
      best = Math.max(best, 4 * scale * secondDifference(HALF_RIGHT));
      c.set(HALF_LEFT);
      a = decrementSharpness(a);
      b = 0;
    } else {
      curvePhantoms(HALF_LEFT, decrementSharpness(a), 0);
      best = Math.max(best, 4 * scale * secondDifference(HALF_LEFT));
      c.set(HALF_RIGHT);
      b = decrementSharpness(b);
      a = 0;
    }
    scale *= 4;
  }
  return best;
}

/** sup |C''| of a crease curve segment (sharpChain), both ends semisharp: one halving first (WGSL curveBound). */
export function curveBound(q: Float64Array, a: number, b: number): number {
  if (isSemiSharp(a) && isSemiSharp(b)) {
    halveCurve(q, a, b, HALF_LEFT, HALF_RIGHT);
    // Copies: sharpChain halves into HALF_LEFT / HALF_RIGHT itself.
    BOTH_LEFT.set(HALF_LEFT);
    BOTH_RIGHT.set(HALF_RIGHT);
    return 4 * Math.max(sharpChain(BOTH_LEFT, decrementSharpness(a), 0), sharpChain(BOTH_RIGHT, 0, decrementSharpness(b)));
  }
  return sharpChain(q, a, b);
}

/**
 * M_uu + 2 M_uv + M_vv of the projected net (WGSL netFaceBound): bounds on |S_uu|, |S_uv|,
 * |S_vv| in pixels per unit² of the patch's parameter. Along u and v the crease curves of its
 * rows and columns (curveBound: S_uu is a convex combination of the rows' C''); across, the
 * largest twist difference of the net (S_uv is the biquadratic B-spline of the twists; exact for
 * smooth and infinitely sharp lines, an estimate beside a semisharp one). Filip, Magedson and
 * Markot, "Surface algorithms using bounds on derivatives" (CAGD 1986): a grid of spacing h
 * triangulated by diagonals is within h²/8 · (M_uu + 2 M_uv + M_vv) of the surface.
 * From NET_BOUNDS (netLineBounds of the same net).
 */
function netFaceBound(): number {
  return NET_BOUNDS[0]! + 2 * NET_BOUNDS[2]! + NET_BOUNDS[1]!;
}

/** netLineBounds' result: M_uu, M_vv, M_uv of the projected net. */
const NET_BOUNDS = new Float64Array(3);

/** netLineBounds of a projected net given in pixels (`px`: x y for 16 points, index 4j + i) and its 4 line sharpnesses, into out (M_uu, M_vv, M_uv). */
export function projectedNetBounds(px: ArrayLike<number>, sh: ArrayLike<number>, out: Float64Array): void {
  for (let k = 0; k < 32; k++) NET_PX[k] = px[k]!;
  netLineBounds(sh, 0);
  out.set(NET_BOUNDS);
}

/**
 * The three bounds of the projected net that netFaceBound sums and netSideM reads (M_uu for
 * sides 0 and 2, M_vv for 1 and 3, M_uv for all: the side's lines are the face's rows or
 * columns, the same curveBound calls), computed once per net into NET_BOUNDS. Sharpnesses:
 * sh[at..at+3] (u0, u1, v0, v1).
 */
function netLineBounds(sh: ArrayLike<number>, at: number): void {
  const su0 = sh[at]!;
  const su1 = sh[at + 1]!;
  const sv0 = sh[at + 2]!;
  const sv1 = sh[at + 3]!;
  let muu = 0;
  let mvv = 0;
  if (isSemiSharp(su0) || isSemiSharp(su1) || isSemiSharp(sv0) || isSemiSharp(sv1)) {
    for (let r = 0; r < 4; r++) {
      for (let i = 0; i < 4; i++) {
        CURVE[2 * i] = NET_PX[2 * (4 * r + i)]!;
        CURVE[2 * i + 1] = NET_PX[2 * (4 * r + i) + 1]!;
      }
      muu = Math.max(muu, curveBound(CURVE, su0, su1));
      for (let j = 0; j < 4; j++) {
        CURVE[2 * j] = NET_PX[2 * (4 * j + r)]!;
        CURVE[2 * j + 1] = NET_PX[2 * (4 * j + r) + 1]!;
      }
      mvv = Math.max(mvv, curveBound(CURVE, sv0, sv1));
    }
  } else {
    // No semisharp end: every curveBound is curvePhantoms then secondDifference (sharpChain's first step).
    muu = linesBound(2, 8, isInfinite(su0), isInfinite(su1));
    mvv = linesBound(8, 2, isInfinite(sv0), isInfinite(sv1));
  }
  // The largest twist difference, as √ of the largest square (see linesBound).
  let t2 = 0;
  for (let j = 0; j < 3; j++) {
    for (let i = 0; i < 3; i++) {
      const a = 2 * (4 * j + i);
      const tx = NET_PX[a + 10]! - NET_PX[a + 8]! - NET_PX[a + 2]! + NET_PX[a]!;
      const ty = NET_PX[a + 11]! - NET_PX[a + 9]! - NET_PX[a + 3]! + NET_PX[a + 1]!;
      t2 = Math.max(t2, tx * tx + ty * ty);
    }
  }
  NET_BOUNDS[0] = muu;
  NET_BOUNDS[1] = mvv;
  NET_BOUNDS[2] = Math.sqrt(t2);
}

/**
 * max over the 4 lines of NET_PX in one direction of curveBound without a semisharp end: each
 * line's pixel polygon with its phantom ends (curvePhantoms, where `phantomA` / `phantomB`: an
 * infinitely sharp end), its secondDifference. Point i of line l has its x at NET_PX[l·across +
 * i·along], its y next to it (rows: along 2, across 8; columns: along 8, across 2). The largest of the 8 lengths is taken
 * as √ of the largest of their squares: √ is correctly rounded, so monotonic, and
 * max(√a, √b) = √max(a, b) exactly — one root instead of 8, the same number.
 */
function linesBound(along: number, across: number, phantomA: boolean, phantomB: boolean): number {
  const q = NET_PX;
  let d2 = 0;
  for (let l = 0; l < 4; l++) {
    const o = l * across;
    let x0 = q[o]!;
    let y0 = q[o + 1]!;
    const x1 = q[o + along]!;
    const y1 = q[o + along + 1]!;
    const x2 = q[o + 2 * along]!;
    const y2 = q[o + 2 * along + 1]!;
    let x3 = q[o + 3 * along]!;
    let y3 = q[o + 3 * along + 1]!;
    if (phantomA) {
      x0 = 2 * x1 - x2;
      y0 = 2 * y1 - y2;
    }
    if (phantomB) {
      x3 = 2 * x2 - x1;
      y3 = 2 * y2 - y1;
    }
    const ax = x0 - 2 * x1 + x2;
    const ay = y0 - 2 * y1 + y2;
    const bx = x1 - 2 * x2 + x3;
    const by = y1 - 2 * y2 + y3;
    d2 = Math.max(d2, ax * ax + ay * ay, bx * bx + by * by);
  }
  return Math.sqrt(d2);
}

/**
 * Along local side k of the projected net (0: v = 0, 1: u = 1, 2: v = 1, 3: u = 0; WGSL's side
 * bound in boundEdgeFactor): sup |C''| over the net's 4 lines in the side's direction
 * (curveBound; S_uu or S_vv over the whole patch, a convex combination of them) — every line of
 * the net along the side, not its boundary curve alone: the strip of triangles along the side
 * spans 1/k of it into the patch, where the curve may bend more (a straight crease line beside a
 * curved surface): the rows' M_uu or the columns' M_vv. And the twist: a strip triangle spans
 * 1/k along the side and 1/m across, its error has the term 2 M_uv / (8 k m) ≤ 2 M_uv / (8 k²)
 * where m ≥ k. Both from netLineBounds (NET_BOUNDS).
 */
function netSideM(k: number): number {
  return (k === 0 || k === 2 ? NET_BOUNDS[0]! : NET_BOUNDS[1]!) + 2 * NET_BOUNDS[2]!;
}

/**
 * The chord length in pixels of the projected net's boundary curve on local side k (WGSL
 * netSideLength): its 4 control points are the lines weighted by curveWeights across the side.
 */
function netSideLength(k: number, sh: ArrayLike<number>, at: number): number {
  const alongU = k === 0 || k === 2;
  // Across the side: weights of the other direction at its end (0 or 1).
  const across = endWeights(k === 1 || k === 2 ? 1 : 0, alongU ? sh[at + 2]! : sh[at]!, alongU ? sh[at + 3]! : sh[at + 1]!);
  const w0 = across[0]!;
  const w1 = across[1]!;
  const w2 = across[2]!;
  const w3 = across[3]!;
  // Point b of the side's line a: alongU, 4b + a; else 4a + b.
  const sa = alongU ? 2 : 8;
  const sb = alongU ? 8 : 2;
  for (let a = 0; a < 4; a++) {
    const g = a * sa;
    let x = 0;
    let y = 0;
    x += w0 * NET_PX[g]!;
    y += w0 * NET_PX[g + 1]!;
    x += w1 * NET_PX[g + sb]!;
    y += w1 * NET_PX[g + sb + 1]!;
    x += w2 * NET_PX[g + 2 * sb]!;
    y += w2 * NET_PX[g + 2 * sb + 1]!;
    x += w3 * NET_PX[g + 3 * sb]!;
    y += w3 * NET_PX[g + 3 * sb + 1]!;
    CURVE[2 * a] = x;
    CURVE[2 * a + 1] = y;
  }
  const ea = alongU ? sh[at]! : sh[at + 2]!;
  const eb = alongU ? sh[at + 1]! : sh[at + 3]!;
  // The side's end points: the curve at 0 and 1.
  let x0 = 0;
  let y0 = 0;
  const c0 = endWeights(0, ea, eb);
  for (let a = 0; a < 4; a++) (x0 += c0[a]! * CURVE[2 * a]!), (y0 += c0[a]! * CURVE[2 * a + 1]!);
  let x1 = 0;
  let y1 = 0;
  const c1 = endWeights(1, ea, eb);
  for (let a = 0; a < 4; a++) (x1 += c1[a]! * CURVE[2 * a]!), (y1 += c1[a]! * CURVE[2 * a + 1]!);
  return length2(x1 - x0, y1 - y0);
}

/** curveWeights(t, a, b) for t = 0 or 1 (in CW, or a smooth line's, a = b = 0, kept from one call: the same numbers); read before the next call. */
function endWeights(t: number, a: number, b: number): Float64Array {
  if (a === 0 && b === 0) return t === 0 ? SMOOTH_AT_0 : SMOOTH_AT_1;
  curveWeights(t, a, b, CW, CDW);
  return CW;
}
const SMOOTH_AT_0 = new Float64Array(4);
const SMOOTH_AT_1 = new Float64Array(4);
curveWeights(0, 0, 0, SMOOTH_AT_0, new Float64Array(4));
curveWeights(1, 0, 0, SMOOTH_AT_1, new Float64Array(4));

/** (u, v) of local (s, t) in cell (x, y) of N × N of a ptex face into UV (WGSL cellParam). */
function cellParam(N: number, x: number, y: number, s: number, t: number): void {
  UV[0] = (x + s) / N;
  UV[1] = (y + t) / N;
}
const UV = new Float64Array(2);

/** Region (x, y) of the r-th region along local side k of a ptex face with N × N regions into REGION (WGSL sideRegionOf). */
function sideRegionOf(N: number, k: number, r: number): void {
  REGION[0] = k === 0 || k === 2 ? r : k === 1 ? N - 1 : 0;
  REGION[1] = k === 1 || k === 3 ? r : k === 0 ? 0 : N - 1;
}
const REGION = new Int32Array(2);

/** Local (s, t) of the point at t along side k of a cell, from its corner k, into ST (WGSL cellSideParam). */
function cellSideParam(k: number, t: number): void {
  ST[0] = k === 0 ? t : k === 1 ? 1 : k === 2 ? 1 - t : 0;
  ST[1] = k === 0 ? 0 : k === 1 ? t : k === 2 ? 1 : 1 - t;
}
const ST = new Float64Array(2);

/**
 * The leaf cells (patch, inner, ring) of the cell tree at `root`, cell (x, y) of N × N in its
 * ptex face, down its split cells (quadrant q = 2·qy + qx halves both ways) to LEAF_CELLS per
 * side (a split cell there is one leaf, estimated from samples); with `side` ≥ 0
 * only those touching that local side (WGSL cellLeaves). Into `out`, four words a leaf: cell id,
 * N, x, y (the leaf is cell (x, y) of N × N of the ptex face); returns the count.
 */
export function cellLeaves(d: Descent, root: number, N: number, x: number, y: number, side: number, out: Int32Array): number {
  if (root < 0) return 0;
  if (d.cells[root] !== CellKind.Split || N >= LEAF_CELLS) {
    // The root is the leaf (most regions): what the walk below gives, without its stack.
    out[0] = root;
    out[1] = N;
    out[2] = x;
    out[3] = y;
    return 1;
  }
  const stack = CELL_STACK;
  let count = 0;
  stack[0] = root;
  stack[1] = N;
  stack[2] = x;
  stack[3] = y;
  let top = 1;
  while (top > 0 && count < MAX_CELL_LEAVES) {
    top--;
    const c = stack[4 * top]!;
    const n = stack[4 * top + 1]!;
    const cx = stack[4 * top + 2]!;
    const cy = stack[4 * top + 3]!;
    if (c < 0) continue;
    if (d.cells[c] !== CellKind.Split || n >= LEAF_CELLS) {
      out[4 * count] = c;
      out[4 * count + 1] = n;
      out[4 * count + 2] = cx;
      out[4 * count + 3] = cy;
      count++;
      continue;
    }
    for (let q = 0; q < 4; q++) {
      const qx = q & 1;
      const qy = q >> 1;
      const off = (side === 0 && qy !== 0) || (side === 1 && qx !== 1) || (side === 2 && qy !== 1) || (side === 3 && qx !== 0);
      if (off || top >= MAX_CELL_LEAVES) continue;
      stack[4 * top] = d.cells[c + 1 + q]!;
      stack[4 * top + 1] = 2 * n;
      stack[4 * top + 2] = 2 * cx + qx;
      stack[4 * top + 3] = 2 * cy + qy;
      top++;
    }
  }
  return count;
}
const CELL_STACK = new Int32Array(4 * MAX_CELL_LEAVES);
const LEAVES = new Int32Array(4 * MAX_CELL_LEAVES);

/** The frustum and back-face tests of a face, point by point (WGSL's cullOutside, cullAllBack). */
interface CullState {
  outside: number;
  allBack: boolean;
}

/** A point's frustum bits into the face's (all its points beyond one plane: culled; WGSL cullPoint). */
function cullPoint(st: CullState, m: ArrayLike<number>, margin: number, x: number, y: number, z: number): void {
  if (st.outside === 0) return; // in front of every plane already: no point can change that
  const cx = m[0]! * x + m[4]! * y + m[8]! * z + m[12]!;
  const cy = m[1]! * x + m[5]! * y + m[9]! * z + m[13]!;
  const cz = m[2]! * x + m[6]! * y + m[10]! * z + m[14]!;
  const cw = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
  const w = Math.abs(cw) * (1 + margin);
  let bits = 0;
  if (cx < -w) bits |= 1;
  if (cx > w) bits |= 2;
  if (cy < -w) bits |= 4;
  if (cy > w) bits |= 8;
  if (cw <= 0) bits |= 16;
  if (cz > w) bits |= 32;
  st.outside &= bits;
}

/** A normal (any length) at a point: not facing away from the eye by more than backCos → the face is not back-facing (WGSL cullNormal). */
function cullNormal(
  st: CullState,
  eye: ArrayLike<number>,
  backCos: number,
  x: number,
  y: number,
  z: number,
  nx: number,
  ny: number,
  nz: number,
): void {
  if (!st.allBack) return; // a normal faced the eye already: no other can change that
  const tx = eye[0]! - x;
  const ty = eye[1]! - y;
  const tz = eye[2]! - z;
  const l = length3(tx, ty, tz) * length3(nx, ny, nz);
  const dn = l > 0 ? (nx * tx + ny * ty + nz * tz) / l : 0;
  if (!(dn < -backCos)) st.allBack = false;
}

/**
 * The culling tests on NET (WGSL netCull): its 16 points (the patch lies in their convex hull, so
 * a net beyond one plane is a patch beyond it) and its 9 facets' normals (the cross product of a
 * facet's diagonals, twice its mean du × dv) at their centres. After projectNet, whose frustum
 * bits of the points it takes (the pass's margin).
 */
function netCull(st: CullState, s: AdaptiveSettings, backCos: number, P: Float64Array): void {
  // cullPoint on each point: the planes all are beyond, projectNet's netOutside (an AND, in any order).
  st.outside &= netOutside;
  if (st.allBack && !netLoaded) fillNet(P);
  for (let j = 0; j < 3 && st.allBack; j++) {
    for (let i = 0; i < 3; i++) {
      const a = 3 * (4 * j + i);
      const d1x = NET[a + 15]! - NET[a]!;
      const d1y = NET[a + 16]! - NET[a + 1]!;
      const d1z = NET[a + 17]! - NET[a + 2]!;
      const d2x = NET[a + 12]! - NET[a + 3]!;
      const d2y = NET[a + 13]! - NET[a + 4]!;
      const d2z = NET[a + 14]! - NET[a + 5]!;
      cullNormal(
        st,
        s.eye,
        backCos,
        0.25 * (NET[a]! + NET[a + 3]! + NET[a + 12]! + NET[a + 15]!),
        0.25 * (NET[a + 1]! + NET[a + 4]! + NET[a + 13]! + NET[a + 16]!),
        0.25 * (NET[a + 2]! + NET[a + 5]! + NET[a + 14]! + NET[a + 17]!),
        d1y * d2z - d1z * d2y,
        d1z * d2x - d1x * d2z,
        d1x * d2y - d1y * d2x,
      );
    }
  }
}

/**
 * Estimated sup |C''| + 2 |S_uv| along local side k of a leaf cell that has no net (an inner
 * cell, or a split cell clipped at LEAF_CELLS), in the cell's units, and the side's chord length
 * in pixels (WGSL cellSideFromGrid, which reads the same points from the face grid): 3 samples on
 * the side and 3 on the line half the cell inside it (spacing ½ along: |C''| ≈ 4 Δ² on either
 * line; the twist of the two lines' ends, ½ across: |S_uv| ≈ 2 Δ_uv), times CELL_SAFETY — as
 * netSideM does for a patch, since the strip of triangles along the side reaches into the
 * cell (the side's own curve alone left `catmark_fan` at 3.2× the target beside a side of factor
 * 1). Into ESTIMATE: M, the length, 1 or 0 (a sample behind the eye).
 */
function cellSideEstimate(nets: ControlNets, s: AdaptiveSettings, p: number, leaf: number, k: number): void {
  let behind = 0;
  // Inward across the side (local s, t): the strip along it reaches into the cell.
  const ix = k === 1 ? -1 : k === 3 ? 1 : 0;
  const iy = k === 0 ? 1 : k === 2 ? -1 : 0;
  // Three samples on the side, three on the line half the cell inside it.
  for (let i = 0; i < 6; i++) {
    cellSideParam(k, (i % 3) / 2);
    const w = i < 3 ? 0 : 0.5;
    cellParam(LEAVES[4 * leaf + 1]!, LEAVES[4 * leaf + 2]!, LEAVES[4 * leaf + 3]!, ST[0]! + w * ix, ST[1]! + w * iy);
    sampleAt(nets, p, UV[0]!, UV[1]!);
    if (!project(s.viewProjection, SAMPLE[0]!, SAMPLE[1]!, SAMPLE[2]!, s.width, s.height, PX, 2 * i)) behind = 1;
  }
  // |C''| ≈ 4 Δ² on either line (spacing ½), |S_uv| ≈ 2 Δ_uv (spacing 1 along, ½ across): as netSideM, C'' plus twice the twist.
  const side = length2(PX[0]! - 2 * PX[2]! + PX[4]!, PX[1]! - 2 * PX[3]! + PX[5]!);
  const inner = length2(PX[6]! - 2 * PX[8]! + PX[10]!, PX[7]! - 2 * PX[9]! + PX[11]!);
  const twist = length2(PX[10]! - PX[6]! - PX[4]! + PX[0]!, PX[11]! - PX[7]! - PX[5]! + PX[1]!);
  ESTIMATE[0] = CELL_SAFETY * (4 * Math.max(side, inner) + 4 * twist);
  ESTIMATE[1] = length2(PX[2]! - PX[0]!, PX[3]! - PX[1]!) + length2(PX[4]! - PX[2]!, PX[5]! - PX[3]!);
  ESTIMATE[2] = behind;
}

/**
 * Estimated M_uu + 2 M_uv + M_vv of a leaf cell that has no net (an inner cell, or a split cell
 * clipped at LEAF_CELLS), in the cell's units (WGSL cellFaceEstimate): a 3 × 3 grid of samples
 * (spacing ½: |S_uu| ≈ 4 Δ², |S_uv| ≈ the corners' twist), times CELL_SAFETY. Every sample goes
 * through the culling tests. Into ESTIMATE: B, 1 or 0 (a sample behind the eye).
 */
function cellFaceEstimate(
  nets: ControlNets,
  s: AdaptiveSettings,
  st: CullState,
  margin: number,
  backCos: number,
  p: number,
  leaf: number,
): void {
  let behind = 0;
  for (let q = 0; q < 9; q++) {
    cellParam(LEAVES[4 * leaf + 1]!, LEAVES[4 * leaf + 2]!, LEAVES[4 * leaf + 3]!, (q % 3) / 2, Math.floor(q / 3) / 2);
    sampleAt(nets, p, UV[0]!, UV[1]!);
    cullPoint(st, s.viewProjection, margin, SAMPLE[0]!, SAMPLE[1]!, SAMPLE[2]!);
    cullNormal(st, s.eye, backCos, SAMPLE[0]!, SAMPLE[1]!, SAMPLE[2]!, SAMPLE[9]!, SAMPLE[10]!, SAMPLE[11]!);
    if (!project(s.viewProjection, SAMPLE[0]!, SAMPLE[1]!, SAMPLE[2]!, s.width, s.height, PX, 2 * q)) behind = 1;
  }
  let muu = 0;
  let mvv = 0;
  for (let r = 0; r < 3; r++) {
    const a = 6 * r;
    muu = Math.max(muu, length2(PX[a]! - 2 * PX[a + 2]! + PX[a + 4]!, PX[a + 1]! - 2 * PX[a + 3]! + PX[a + 5]!));
    const b = 2 * r;
    mvv = Math.max(mvv, length2(PX[b]! - 2 * PX[b + 6]! + PX[b + 12]!, PX[b + 1]! - 2 * PX[b + 7]! + PX[b + 13]!));
  }
  const muv = length2(PX[16]! - PX[12]! - PX[4]! + PX[0]!, PX[17]! - PX[13]! - PX[5]! + PX[1]!);
  ESTIMATE[0] = CELL_SAFETY * (4 * muu + 2 * muv + 4 * mvv);
  ESTIMATE[1] = behind;
}

/** The ring iteration's nets are smooth: no line sharpness (netLineBounds, netSideLength read it). */
const NO_SHARPNESS = new Float32Array(4);

/**
 * The net of the regular patch of block `block` around quadrant (qx, qy) of a ring cell (EV at
 * its corner k0) into NET (WGSL loadRingNet): the 4×4 lattice points the evaluator sums there
 * (ringPatchLattice, DescentEvaluator's Form.Patch of a ring cell), from the points the ring
 * iteration wrote: their ids into NET_ID (the points themselves when read, netLoaded). `first`
 * is the ring's first point, `size` its block size, `i`, `im`, `ip`, `ip2` the sector and its
 * neighbours.
 */
function loadRingNet(
  first: number,
  size: number,
  i: number,
  im: number,
  ip: number,
  ip2: number,
  block: number,
  k0: number,
  qx: number,
  qy: number,
): void {
  const b0 = first + block * size;
  for (let g = 0; g < 16; g++) NET_ID[g] = b0 + ringNetSlot(k0, qx, qy, g, i, im, ip, ip2);
  // Its world points when read (netLoaded).
  netLoaded = false;
}

/**
 * loadRingNet's slots, tabled once: for each EV corner k0, quadrant 2·qy + qx and grid point g,
 * ringSlotAround(i, im, ip, ip2, ringPatchLattice's (a, b)) as which sector it lies in (0: the EV,
 * slot 0; 1–4: im, ip2, ip, i) and its offset there (slot 1 + 12·sector + offset) — the same slots
 * without the lattice and its branches per point.
 */
const RING_NET_SLOTS = (() => {
  const t = new Int8Array(4 * 4 * 32);
  const lattice = new Int32Array(32);
  // Stand-ins 1–4 for im, ip2, ip, i: ringSlotAround's slot names its sector and offset.
  for (let k0 = 0; k0 < 4; k0++) {
    for (let q = 0; q < 4; q++) {
      ringPatchLattice(k0, q & 1, q >> 1, lattice);
      for (let g = 0; g < 16; g++) {
        const slot = ringSlotAround(4, 1, 3, 2, lattice[2 * g]!, lattice[2 * g + 1]!);
        t[32 * (4 * k0 + q) + 2 * g] = slot === 0 ? 0 : Math.floor((slot - 1) / 12);
        t[32 * (4 * k0 + q) + 2 * g + 1] = slot === 0 ? 0 : (slot - 1) % 12;
      }
    }
  }
  return t;
})();

/**
 * The slot in its block of grid point g of the regular patch around quadrant (qx, qy) of a ring
 * cell (EV at corner k0) of sector i, neighbours im, ip, ip2: ringSlotAround of ringPatchLattice's
 * (a, b), from RING_NET_SLOTS (loadRingNet).
 */
export function ringNetSlot(k0: number, qx: number, qy: number, g: number, i: number, im: number, ip: number, ip2: number): number {
  const at = 32 * (4 * k0 + 2 * qy + qx) + 2 * g;
  const sector = RING_NET_SLOTS[at]!;
  if (sector === 0) return 0;
  const s = sector === 1 ? im : sector === 2 ? ip2 : sector === 3 ? ip : i;
  return 1 + 12 * s + RING_NET_SLOTS[at + 1]!;
}

/**
 * Bounds of a leaf that is a ring sector (a cell of a smooth irregular ring, its extraordinary
 * vertex at the cell's corner k0; WGSL ringLeafBound): the ring iteration refines it into three
 * regular bicubic patches per level and the same sector one level down (plan/sectorRing.ts), and
 * the evaluator sums exactly those patches' nets. So each is bounded like a stored patch (its
 * projected net, Filip et al.; netLineBounds), its bound scaled to its size z in the cell
 * (× 1/z²): the face's B, and for each cell side it lies on, the side's M and its chord length.
 * Level after level toward the vertex, until the patches are no larger than about the triangles
 * their bound asks for (need · z² ≤ 8ε · RING_STOP: a triangle of the factor √(N² need / 8ε)
 * spans at least 1/√RING_STOP of a patch, so the finer levels lie inside triangles measured at
 * this scale — their own bounds in the ptex parameters grow like (4λ)^level toward a vertex of
 * valence > 4, the chord error of a triangle over them shrinks like λ^level) or than
 * 1/LEAF_CELLS of the ptex face (the shortest segment), or the ring's last block. What is left, the sub-cell at the vertex below that level,
 * is estimated: it takes the last level's side lengths, and the culling tests take the vertex's
 * limit point and normal. Into RING_BOUND: B, behind (0 or 1), then per side k the side's M and
 * length — the length only for the sides in the mask `lengths` (the factors read a side's length
 * where its face owns the edge; 0 elsewhere). `st` null: no culling (a side walk).
 */
function ringLeafBound(
  nets: ControlNets,
  s: AdaptiveSettings,
  st: CullState | null,
  margin: number,
  backCos: number,
  leaf: number,
  lengths: number,
): void {
  const d = nets.descent;
  const cell = LEAVES[4 * leaf]!;
  const Nc = LEAVES[4 * leaf + 1]!;
  const R = RING_STRIDE * d.cells[cell + 1]!;
  const i = d.cells[cell + 2]!;
  const k0 = d.cells[cell + 3]!;
  const n = d.rings[R]!;
  const blocks = d.rings[R + 2]!;
  const first = d.ringPointBase + d.rings[R + 4]!;
  const size = ringBlockSize(n);
  const im = i === 0 ? n - 1 : i - 1;
  const ip = i + 1 === n ? 0 : i + 1;
  const ip2 = ip + 1 === n ? 0 : ip + 1;
  const eps = s.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
  const ox = CORNER_X[k0]!;
  const oy = CORNER_Y[k0]!;
  const out = RING_BOUND;
  for (let k = 0; k < 10; k++) out[k] = 0;
  const last = RING_LAST;
  for (let k = 0; k < 4; k++) last[k] = 0;
  let need = 0;
  let behind = 0;
  const P = nets.points;
  for (let block = 0; block + 1 < blocks; block++) {
    // The sub-cell at the vertex (size zc, its corner k0 at the cell's) and its three patches of size z.
    const zc = 1 / (1 << block);
    const z = zc / 2;
    for (let q = 0; q < 4; q++) {
      if (QUADRANT_CORNER[q] === k0) continue;
      const qx = q & 1;
      const qy = q >> 1;
      loadRingNet(first, size, i, im, ip, ip2, block + 1, k0, qx, qy);
      if (!projectNet(s, P)) behind = 1;
      if (st) netCull(st, s, backCos, P);
      netLineBounds(NO_SHARPNESS, 0);
      const scale = 1 / (z * z);
      out[0] = Math.max(out[0]!, scale * netFaceBound());
      // The cell sides the patch lies on (its extent in the cell: x0 … x0 + z, y0 … y0 + z).
      const x0 = ox * (1 - zc) + qx * z;
      const y0 = oy * (1 - zc) + qy * z;
      const on = (y0 === 0 ? 1 : 0) | (x0 + z === 1 ? 2 : 0) | (y0 + z === 1 ? 4 : 0) | (x0 === 0 ? 8 : 0);
      for (let k = 0; k < 4; k++) {
        if (!(on & (1 << k))) continue;
        out[2 + k] = Math.max(out[2 + k]!, scale * netSideM(k));
        if (!(lengths & (1 << k))) continue;
        const len = netSideLength(k, NO_SHARPNESS, 0);
        out[6 + k] = out[6 + k]! + len;
        last[k] = len;
      }
    }
    need = Math.max(need, out[0]!, out[2]!, out[3]!, out[4]!, out[5]!);
    if (need * z * z <= 8 * RING_STOP * eps || Nc / z >= LEAF_CELLS) break;
  }
  // The sub-cell left at the vertex: as long along its two sides as the last patch beside it.
  out[6 + k0] = out[6 + k0]! + last[k0]!;
  out[6 + ((k0 + 3) & 3)] = out[6 + ((k0 + 3) & 3)]! + last[(k0 + 3) & 3]!;
  if (st) {
    const ev = first + blocks * size;
    cullPoint(st, s.viewProjection, margin, P[3 * ev]!, P[3 * ev + 1]!, P[3 * ev + 2]!);
    const nv = ev + RING_NORMAL_SLOT;
    cullNormal(st, s.eye, backCos, P[3 * ev]!, P[3 * ev + 1]!, P[3 * ev + 2]!, P[3 * nv]!, P[3 * nv + 1]!, P[3 * nv + 2]!);
  }
  out[1] = behind;
}
/** ringLeafBound's result: B, behind, side M ×4, side length ×4. */
const RING_BOUND = new Float64Array(10);
/** The last patch's length along each side (ringLeafBound). */
const RING_LAST = new Float64Array(4);
const SAMPLE = new Float64Array(12);
const PX = new Float64Array(18);
/** cellSideEstimate's and cellFaceEstimate's results. */
const ESTIMATE = new Float64Array(3);

/**
 * The samples of one face's cells that have no net, by (ptex, u, v): a side's samples are
 * mostly its cell's face samples again (the 3 × 3 grid's border and middle lines), so each is
 * evaluated once per face (`newFaceSamples` forgets them). Open addressing; a slot is live when
 * its stamp is the current face's.
 */
const MEMO_SLOTS = 1024;
const MEMO = {
  face: 0,
  stamp: new Int32Array(MEMO_SLOTS),
  ptex: new Int32Array(MEMO_SLOTS),
  uv: new Float64Array(2 * MEMO_SLOTS),
  sample: new Float64Array(12 * MEMO_SLOTS),
  used: 0,
};

function newFaceSamples(): void {
  MEMO.face++;
  MEMO.used = 0;
  RING_CACHE.count = 0;
}

/**
 * What a face's walk measured on its ring sector leaves (ringLeafBound's RING_BOUND, with the
 * sides), for the walks of its sides: the same call on the same cell, so the same numbers. By
 * ptex face and cell; emptied per face (newFaceSamples).
 */
const RING_CACHE = { count: 0, ptex: new Int32Array(64), cell: new Int32Array(64), data: new Float64Array(640) };

function keepRing(p: number, cell: number): void {
  const c = RING_CACHE;
  if (c.count >= 64) return;
  c.ptex[c.count] = p;
  c.cell[c.count] = cell;
  c.data.set(RING_BOUND, 10 * c.count);
  c.count++;
}

/** The RING_CACHE entry of (ptex, cell), or −1. */
function ringCached(p: number, cell: number): number {
  const c = RING_CACHE;
  for (let i = 0; i < c.count; i++) if (c.ptex[i] === p && c.cell[i] === cell) return i;
  return -1;
}

/** nets.evaluate(p, u, v) into SAMPLE, once per face and point (the same numbers: evaluate is a function of its arguments). */
function sampleAt(nets: ControlNets, p: number, u: number, v: number): void {
  const m = MEMO;
  let h =
    (Math.imul(p, 0x9e3779b1) ^ Math.imul(Math.floor(u * 4096), 0x85ebca6b) ^ Math.imul(Math.floor(v * 4096), 0xc2b2ae35)) &
    (MEMO_SLOTS - 1);
  for (; m.stamp[h] === m.face; h = (h + 1) & (MEMO_SLOTS - 1)) {
    if (m.ptex[h] === p && m.uv[2 * h] === u && m.uv[2 * h + 1] === v) {
      for (let c = 0; c < 12; c++) SAMPLE[c] = m.sample[12 * h + c]!;
      return;
    }
  }
  // A point without surface leaves SAMPLE as it was (as a direct call would) and is not kept.
  if (!nets.evaluate(p, u, v, SAMPLE) || m.used >= MEMO_SLOTS / 2) return;
  m.stamp[h] = m.face;
  m.ptex[h] = p;
  m.uv[2 * h] = u;
  m.uv[2 * h + 1] = v;
  for (let c = 0; c < 12; c++) m.sample[12 * h + c] = SAMPLE[c]!;
  m.used++;
}

/**
 * What a face's walk measured on its stored patches, for the walks of its sides (one thread's
 * state): a patch lies on its face's walk and on the walks of up to 4 of its sides, which read
 * its net's bounds (netLineBounds), its side lengths (netSideLength) and whether it reaches behind
 * the eye from here instead of loading and projecting the net again — the same calls on the same
 * net, so the same numbers. By patch id; `stamp` marks the entries of the current `pass`.
 */
const NET_CACHE = {
  pass: 0,
  stamp: new Int32Array(0),
  /** M_uu, M_vv, M_uv per patch. */
  bounds: new Float64Array(0),
  /** The length of side k (netSideLength) per patch, 4 each; kept for the sides whose edge the face owns. */
  len: new Float64Array(0),
  /** Bit k: side k's length is kept; bit 4: a point of the net is behind the eye. */
  flags: new Uint8Array(0),
};

/** A new pass over the net cache (sized for `patches`): every entry of an earlier pass is stale. */
function newNetPass(patches: number, margin: number): void {
  const pc = POINT_CACHE;
  if (pc.id.length === 0) {
    pc.id = new Int32Array(POINT_SLOTS);
    pc.px = new Float64Array(2 * POINT_SLOTS);
    pc.bits = new Uint8Array(POINT_SLOTS);
  }
  pc.id.fill(-1);
  pc.margin = margin;
  const c = NET_CACHE;
  if (c.stamp.length < patches) {
    c.stamp = new Int32Array(patches);
    c.bounds = new Float64Array(3 * patches);
    c.len = new Float64Array(4 * patches);
    c.flags = new Uint8Array(patches);
    c.pass = 0;
  }
  c.pass++;
}

/**
 * Side k of face f (WGSL faceSideBound): N²·M over the leaf cells along it (in the ptex face's
 * units: a chord over 1/k of the side deviates by at most that / 8k²; a half edge of a triangle
 * or n-gon is half the edge, ×4), the side's length in pixels, and 1 when a point is behind the
 * eye, into SIDE_BOUND. A quad's side k is side k of its ptex face; a triangle's or n-gon's, side
 * 0 of sub-face k and side 3 of the next. A patch the face's walk measured comes from NET_CACHE.
 */
function faceSideBound(plan: Plan, base: Level, layout: TessLayout, nets: ControlNets, s: AdaptiveSettings, f: number, k: number): void {
  const d = nets.descent;
  const sh = d.patchSharpnessRows;
  const shAt = d.patchSharpnessOffsets;
  const cache = NET_CACHE;
  const n = base.faceOffsets[f + 1]! - base.faceOffsets[f]!;
  // The factors read a side's length from the edge's owner alone (factorsFromBounds): 0 elsewhere.
  const wantLength = layout.edgeOwner[base.faceEdges[base.faceOffsets[f]! + k]!] === f;
  const p0 = plan.facePtexOffset[f]!;
  let behind = 0;
  let bound = 0;
  let len = 0;
  for (let h = 0; h < (n === 4 ? 1 : 2); h++) {
    const p = n === 4 ? p0 : h === 0 ? p0 + k : p0 + ((k + 1) % n);
    const sk = n === 4 ? k : h === 0 ? 0 : 3;
    const c = n === 4 ? 1 : 2;
    const N = 1 << plan.ptexDepth[p]!;
    for (let r = 0; r < N; r++) {
      sideRegionOf(N, sk, r);
      const x = REGION[0]!;
      const y = REGION[1]!;
      const leaves = cellLeaves(d, d.regionCell[plan.ptexRegionOffset[p]! + y * N + x]!, N, x, y, sk, LEAVES);
      for (let l = 0; l < leaves; l++) {
        const cell = LEAVES[4 * l]!;
        const Nc = LEAVES[4 * l + 1]!;
        let M = 0;
        if (d.cells[cell] === CellKind.Patch) {
          const pid = d.cells[cell + 1]!;
          if (cache.stamp[pid] === cache.pass && cache.flags[pid]! & (1 << sk)) {
            if (cache.flags[pid]! & 16) behind = 1;
            M = (sk === 0 || sk === 2 ? cache.bounds[3 * pid]! : cache.bounds[3 * pid + 1]!) + 2 * cache.bounds[3 * pid + 2]!;
            if (wantLength) len += cache.len[4 * pid + sk]!;
          } else {
            loadNet(nets, pid);
            if (!projectNet(s, nets.points)) behind = 1;
            netLineBounds(sh, shAt[pid]!);
            M = netSideM(sk);
            if (wantLength) len += netSideLength(sk, sh, shAt[pid]!);
          }
        } else if (d.cells[cell] === CellKind.Ring) {
          const at = ringCached(p, cell);
          if (at < 0) ringLeafBound(nets, s, null, 0, 0, l, wantLength ? 1 << sk : 0);
          const r = at < 0 ? RING_BOUND : RING_CACHE.data;
          const r0 = at < 0 ? 0 : 10 * at;
          if (r[r0 + 1]) behind = 1;
          M = r[r0 + 2 + sk]!;
          if (wantLength) len += r[r0 + 6 + sk]!;
        } else {
          cellSideEstimate(nets, s, p, l, sk);
          if (ESTIMATE[2]) behind = 1;
          M = ESTIMATE[0]!;
          if (wantLength) len += ESTIMATE[1]!;
        }
        bound = Math.max(bound, c * c * Nc * Nc * M);
      }
    }
  }
  SIDE_BOUND[0] = bound;
  SIDE_BOUND[1] = len;
  SIDE_BOUND[2] = behind;
}
/** faceSideBound's result: bound, length, behind. */
const SIDE_BOUND = new Float64Array(3);

/**
 * What the bound path measures on each face, before the edges and faces combine it into factors
 * (factorsFromBounds): per face its bound and flags, per face corner slot (faceOffsets) the
 * bound, the length and the behind flag of that local side. Faces are independent here, so
 * threads may fill disjoint face ranges (src/cpu/pool.ts) and the factors do not change.
 */
export interface FaceBounds {
  /** Per face: max N²·B over its leaves. */
  face: Float64Array;
  /** Per face: bit 0 a point behind the eye, bit 1 culled, bit 2 measured (a used face). */
  faceFlags: Uint8Array;
  /** Per face corner slot: faceSideBound's bound, length and behind flag of that side. */
  side: Float64Array;
  sideLength: Float64Array;
  sideBehind: Uint8Array;
}

/** FaceBounds for a level (in SharedArrayBuffers when `shared`, for threads). */
export function allocateFaceBounds(base: Level, shared = false): FaceBounds {
  const buf = (bytes: number) => (shared ? new SharedArrayBuffer(bytes) : new ArrayBuffer(bytes));
  const nF = base.numFaces;
  const slots = base.faceOffsets[nF]!;
  return {
    face: new Float64Array(buf(8 * nF)),
    faceFlags: new Uint8Array(buf(nF)),
    side: new Float64Array(buf(8 * slots)),
    sideLength: new Float64Array(buf(8 * slots)),
    sideBehind: new Uint8Array(buf(slots)),
  };
}

/** Per-face work of the bound path (cells walked), for splitting faces between threads: prefix sums, numFaces + 1. */
export function boundWork(plan: Plan, base: Level): Float64Array {
  const nF = base.numFaces;
  const work = new Float64Array(nF + 1);
  for (let f = 0; f < nF; f++) {
    const n = base.faceOffsets[f + 1]! - base.faceOffsets[f]!;
    const p0 = plan.facePtexOffset[f]!;
    let w = 0;
    // Each region is walked once for the face and about once more for a side.
    for (let c = 0; c < (n === 4 ? 1 : n); c++) w += 2 << (2 * plan.ptexDepth[p0 + c]!);
    work[f + 1] = work[f]! + w;
  }
  return work;
}

/**
 * The bound path's measurements of faces [f0, f1) into `out` (WGSL boundFaceFactor's walk and
 * faceSideBound for each of the face's sides): the face's walk first, which keeps what it
 * measured on each patch (NET_CACHE) for the side walks after it.
 */
export function boundFaces(
  plan: Plan,
  base: Level,
  layout: TessLayout,
  nets: ControlNets,
  s: AdaptiveSettings,
  f0: number,
  f1: number,
  out: FaceBounds,
): void {
  const margin = s.cull === false ? -1 : (s.cullMargin ?? ADAPTIVE_DEFAULTS.cullMargin);
  const backCos = s.cull === false ? 2 : (s.backfaceCos ?? ADAPTIVE_DEFAULTS.backfaceCos);
  const d = nets.descent;
  const sh = d.patchSharpnessRows;
  const shAt = d.patchSharpnessOffsets;
  newNetPass(shAt.length, margin);
  const cache = NET_CACHE;
  const st: CullState = { outside: 0b111111, allBack: true };
  for (let f = f0; f < f1; f++) {
    if (!layout.faceUsed[f]) continue;
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const domains = n === 4 ? 1 : n;
    // The sides whose walks come after this one: a quad's 4, sides 0 and 3 of a sub-face.
    const walked = n === 4 ? 0b1111 : 0b1001;
    const owner = layout.edgeOwner;
    const E = base.faceEdges;
    st.outside = 0b111111;
    st.allBack = true;
    newFaceSamples();
    let bound = 0;
    let behind = false;
    for (let c = 0; c < domains; c++) {
      const p = p0 + c;
      const N = 1 << plan.ptexDepth[p]!;
      // The walked sides whose lengths the factors read (the owner's; a sub-face's side 0 is half of edge c, side 3 of edge c − 1).
      const owned =
        n === 4
          ? (owner[E[o]!] === f ? 1 : 0) |
            (owner[E[o + 1]!] === f ? 2 : 0) |
            (owner[E[o + 2]!] === f ? 4 : 0) |
            (owner[E[o + 3]!] === f ? 8 : 0)
          : (owner[E[o + c]!] === f ? 1 : 0) | (owner[E[o + ((c + n - 1) % n)]!] === f ? 8 : 0);
      for (let r = 0; r < N * N; r++) {
        const leaves = cellLeaves(d, d.regionCell[plan.ptexRegionOffset[p]! + r]!, N, r % N, Math.floor(r / N), -1, LEAVES);
        for (let l = 0; l < leaves; l++) {
          const cell = LEAVES[4 * l]!;
          const Nc = LEAVES[4 * l + 1]!;
          let B = 0;
          const x = LEAVES[4 * l + 2]!;
          const y = LEAVES[4 * l + 3]!;
          // The walked sides this leaf is on.
          const on = walked & ((y === 0 ? 1 : 0) | (x === Nc - 1 ? 2 : 0) | (y === Nc - 1 ? 4 : 0) | (x === 0 ? 8 : 0));
          if (d.cells[cell] === CellKind.Patch) {
            const pid = d.cells[cell + 1]!;
            loadNet(nets, pid);
            const front = projectNet(s, nets.points);
            netCull(st, s, backCos, nets.points);
            if (!front) behind = true;
            netLineBounds(sh, shAt[pid]!);
            B = netFaceBound();
            // Kept for the side walks: the bounds, and the lengths of the owned walked sides this leaf is on.
            cache.stamp[pid] = cache.pass;
            cache.bounds[3 * pid] = NET_BOUNDS[0]!;
            cache.bounds[3 * pid + 1] = NET_BOUNDS[1]!;
            cache.bounds[3 * pid + 2] = NET_BOUNDS[2]!;
            for (let k = 0; k < 4; k++) if (on & owned & (1 << k)) cache.len[4 * pid + k] = netSideLength(k, sh, shAt[pid]!);
            cache.flags[pid] = on | (front ? 0 : 16);
          } else if (d.cells[cell] === CellKind.Ring) {
            ringLeafBound(nets, s, st, margin, backCos, l, on & owned);
            if (RING_BOUND[1]) behind = true;
            B = RING_BOUND[0]!;
            keepRing(p, cell);
          } else {
            cellFaceEstimate(nets, s, st, margin, backCos, p, l);
            if (ESTIMATE[1]) behind = true;
            B = ESTIMATE[0]!;
          }
          bound = Math.max(bound, Nc * Nc * B);
        }
      }
    }
    const culled = (margin >= 0 && st.outside !== 0) || (backCos < 1 && st.allBack);
    out.face[f] = bound;
    out.faceFlags[f] = (behind ? 1 : 0) | (culled ? 2 : 0) | 4;
    for (let k = 0; k < n; k++) {
      faceSideBound(plan, base, layout, nets, s, f, k);
      out.side[o + k] = SIDE_BOUND[0]!;
      out.sideLength[o + k] = SIDE_BOUND[1]!;
      out.sideBehind[o + k] = SIDE_BOUND[2]!;
    }
  }
}

/**
 * The factors from the faces' measurements (boundFaces over every used face; WGSL
 * boundEdgeFactor and boundFaceFactor): every face on an edge bounds it (each has its own strip
 * of triangles along it; across a crease the surfaces differ), the owner gives its length; a
 * face's interior factor is its bound's, at least the mean of its sides.
 */
export function factorsFromBounds(base: Level, layout: TessLayout, s: AdaptiveSettings, b: FaceBounds): AdaptiveFactors {
  const eps = s.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
  const maxSeg = s.maxSegmentPx ?? ADAPTIVE_DEFAULTS.maxSegmentPx;
  const maxFactor = s.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor;
  const edge = new Uint32Array(base.numEdges);
  const face = new Uint32Array(base.numFaces);
  const inNonQuad = new Uint8Array(base.numEdges);
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    if (n !== 4) for (let k = 0; k < n; k++) inNonQuad[base.faceEdges[o + k]!] = 1;
  }
  for (let e = 0; e < base.numEdges; e++) {
    const owner = layout.edgeOwner[e]!;
    if (owner < 0) continue;
    let behind = false;
    let bound = 0;
    let len = 0;
    for (let i = base.edgeFaceOffsets[e]!; i < base.edgeFaceOffsets[e + 1]!; i++) {
      const f = base.edgeFaces[i]!;
      if (!layout.faceUsed[f]) continue;
      const slot = base.faceOffsets[f]! + base.edgeFaceEdge[i]!;
      bound = Math.max(bound, b.side[slot]!);
      if (f === owner) len = b.sideLength[slot]!;
      if (b.sideBehind[slot]) behind = true;
    }
    let factor = maxFactor;
    if (!behind) {
      factor = Math.max(1, Math.ceil(Math.sqrt(bound / (8 * eps))), maxSeg > 0 ? Math.ceil(len / maxSeg) : 1);
      factor = Math.min(factor, maxFactor);
    }
    if (inNonQuad[e] && factor % 2) factor = factor + 1 > maxFactor ? factor - 1 : factor + 1;
    if (inNonQuad[e] && factor < 2) factor = 2;
    edge[e] = factor;
  }
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const flags = b.faceFlags[f]!;
    if (!(flags & 4)) throw new Error(`factorsFromBounds: face ${f} was not measured`);
    if (flags & 2) continue; // culled
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    let sides = 0;
    for (let k = 0; k < n; k++) sides += edge[base.faceEdges[o + k]!]!;
    const mean = n === 4 ? sides / 4 : sides / (2 * n);
    let mf = flags & 1 ? maxFactor : Math.max(Math.ceil(Math.sqrt(b.face[f]! / (8 * eps))), Math.ceil(mean));
    mf = Math.min(Math.max(mf, 2), maxFactor);
    face[f] = mf;
  }
  return { edge, face };
}

/**
 * Factors from bounds (no displacement map; the GPU's path with `displaced` 0). Every ptex face
 * is walked region by region (its 2^depth × 2^depth regions, plan.ptexDepth) and each region down
 * its cell tree (cellLeaves):
 * - a leaf that is a stored patch (every one away from the extraordinary vertices) is measured on
 *   its control net, projected to pixels: netFaceBound for a face, netSideM and netSideLength for an edge. A
 *   leaf of parameter size 1/N, over which a chord spans 1/k of the ptex face, deviates by at
 *   most N² M / (8 k²) (M in the leaf's own units), so k = ⌈√(N² M / 8ε)⌉; a half edge of a
 *   triangle or n-gon spans half the edge (×4 under the root). The net's hull holds the patch, so
 *   the frustum test on the net is exact; the back-face test takes the net's 9 facets.
 * - a leaf that is a ring sector (at a smooth extraordinary vertex) is bounded on the nets of
 *   its ring's regular patches, level by level toward the vertex (ringLeafBound);
 * - a leaf that has no net (an inner cell, a split cell clipped at LEAF_CELLS) is estimated from
 *   samples (cellFaceEstimate, cellSideEstimate) and culled on them.
 * The cost per face is fixed by its cells, not by any sampling density. The faces are measured
 * first (boundFaces: independent, so any split between threads gives the same factors), then
 * combined (factorsFromBounds).
 */
export function boundedFactors(plan: Plan, base: Level, layout: TessLayout, nets: ControlNets, s: AdaptiveSettings): AdaptiveFactors {
  const bounds = allocateFaceBounds(base);
  boundFaces(plan, base, layout, nets, s, 0, base.numFaces, bounds);
  return factorsFromBounds(base, layout, s, bounds);
}
