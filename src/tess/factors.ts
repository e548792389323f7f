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
import type { LimitEvaluator } from '../eval/limit.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';
import type { AdaptiveFactors } from './adaptive.js';
import type { TessLayout } from './uniform.js';
import { ERROR_SAFETY, FACE_GRID } from './factorConstants.js';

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
}

// ERROR_SAFETY and FACE_GRID live in factorConstants.ts (a leaf the shader generator reads).
export { ERROR_SAFETY, FACE_GRID };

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
  const row = (r: number) => Math.hypot(m[r]!, m[4 + r]!, m[8 + r]!);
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

/** Factors (before the budget) for every edge and face: the CPU mirror of factors.wgsl's edgeFactors and faceFactors. */
export function adaptiveFactors(
  plan: Plan,
  base: Level,
  layout: TessLayout,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  s: AdaptiveSettings,
): AdaptiveFactors {
  const eps = s.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
  const maxSeg = s.maxSegmentPx ?? ADAPTIVE_DEFAULTS.maxSegmentPx;
  const maxFactor = s.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor;
  const margin = s.cullMargin ?? ADAPTIVE_DEFAULTS.cullMargin;
  const backCos = s.backfaceCos ?? ADAPTIVE_DEFAULTS.backfaceCos;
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
        d = Math.max(d, Math.hypot(px[2 * i - 2]! - 2 * px[2 * i]! + px[2 * i + 2]!, px[2 * i - 1]! - 2 * px[2 * i + 1]! + px[2 * i + 3]!));
      for (let i = 0; i < 4; i++) len += Math.hypot(px[2 * i + 2]! - px[2 * i]!, px[2 * i + 3]! - px[2 * i + 1]!);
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
          const l = Math.hypot(toEye[0]!, toEye[1]!, toEye[2]!);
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
            d = Math.max(d, Math.hypot(grid[a - 2]! - 2 * grid[a]! + grid[a + 2]!, grid[a - 1]! - 2 * grid[a + 1]! + grid[a + 3]!));
            const b = 2 * (G * q + r);
            d = Math.max(
              d,
              Math.hypot(
                grid[b - 2 * G]! - 2 * grid[b]! + grid[b + 2 * G]!,
                grid[b - 2 * G + 1]! - 2 * grid[b + 1]! + grid[b + 2 * G + 1]!,
              ),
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
