/**
 * The fast CPU tessellator's writers: uniform (tess/uniform.ts's layout contract) and adaptive
 * (tess/adaptive.ts's), face by face over any range of faces, each face writing only its own
 * output — the vertices it owns and its triangles, at offsets fixed before any face is written
 * (the prefix sums the GPU computes). So ranges are independent: threads split the faces
 * (src/cpu/threads.ts) and the bytes are the same whatever the split. The layout tables are
 * tess/'s (`tessLayout`, `faceBlockOffsets`, `adaptiveCounts`, `validateAdaptiveFactors`); the
 * points are evaluated by blocks of grid points (FastSurface.block): one call per face
 * interior, per owned edge and per owned corner instead of one per point.
 *
 * The walk is tessellateUniform's and tessellateAdaptive's, point for point and triangle for
 * triangle (test/cpu/fast.test.ts holds the indices equal on every shape it runs; the GPU's
 * writers are held to the same contract by test/gpu/).
 */
import { CcError } from '../mesh/errors.js';
import type { Plan } from '../plan/plan.js';
import { type AdaptiveCounts, type AdaptiveFactors, adaptiveCounts, validateAdaptiveFactors } from '../tess/adaptive.js';
import { type NormalCage, type NormalTessellation, normalFactors } from '../tess/hardEdges.js';
import { type TessLayout, faceBlockOffsets, faceTriangleCount } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import type { FastSurface, VertexOutput } from './surface.js';

/** Output arrays of a tessellation (any backing store: a SharedArrayBuffer for threads). */
export interface TessOutput extends VertexOutput {
  triangles: Uint32Array;
}

/** What a writer needs beside the surface: the plan's level 0, its layout and the offsets for one K or one set of factors. */
export type TessJob =
  | { kind: 'uniform'; K: number; blocks: Uint32Array; faceTriangles: Uint32Array; vertices: number; triangles: number }
  | ({ kind: 'adaptive'; factors: AdaptiveFactors } & AdaptiveCounts);

const MAX_INDEX = 0xffffffff;

/** Offsets of a uniform tessellation with K segments (the checks and errors of tessellateUniform). */
export function uniformJob(base: Level, layout: TessLayout, segments: number): Extract<TessJob, { kind: 'uniform' }> {
  const K = segments;
  if (!Number.isInteger(K) || K < 1 || K > 1024) throw new CcError('option', `segments must be an integer from 1 to 1024, got ${segments}`);
  const nF = base.numFaces;
  const fo = base.faceOffsets;
  let hasNonQuads = false;
  for (let f = 0; f < nF && !hasNonQuads; f++) hasNonQuads = fo[f + 1]! - fo[f]! !== 4;
  if (hasNonQuads && K % 2 !== 0) {
    throw new CcError('option', `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K}`);
  }
  const blocks = faceBlockOffsets(layout, base, K);
  const faceTriangles = new Uint32Array(nF + 1);
  let tri = 0;
  for (let f = 0; f < nF; f++) {
    faceTriangles[f] = tri;
    if (layout.faceUsed[f]) tri += faceTriangleCount(fo[f + 1]! - fo[f]!, K);
  }
  faceTriangles[nF] = tri;
  if (3 * tri > MAX_INDEX) throw new CcError('limit', `tessellation with ${K} segments has more than 2^32 triangle indices`);
  return { kind: 'uniform', K, blocks, faceTriangles, vertices: blocks[nF]!, triangles: tri };
}

/** Offsets of an adaptive tessellation (the factors validated as tessellateAdaptive does). */
export function adaptiveJob(base: Level, layout: TessLayout, factors: AdaptiveFactors): Extract<TessJob, { kind: 'adaptive' }> {
  validateAdaptiveFactors(layout, base, factors);
  return { kind: 'adaptive', factors, ...adaptiveCounts(layout, base, factors) };
}

/**
 * adaptiveJob, kept for the next frame: a renderer's frames reuse their factors (the view has not
 * moved), so a frame whose factors hold the same numbers as the last one's takes the last job
 * (its offsets, over a copy of those factors) instead of validating and counting again.
 */
export class AdaptiveJobs {
  private last: Extract<TessJob, { kind: 'adaptive' }> | null = null;

  constructor(
    private readonly base: Level,
    private readonly layout: TessLayout,
  ) {}

  get(factors: AdaptiveFactors): Extract<TessJob, { kind: 'adaptive' }> {
    const last = this.last;
    if (last && sameNumbers(last.factors.edge, factors.edge) && sameNumbers(last.factors.face, factors.face)) return last;
    const job = adaptiveJob(this.base, this.layout, factors);
    // Copies: the caller may change its arrays after this frame.
    const kept = { ...job, factors: { edge: Uint32Array.from(factors.edge), face: Uint32Array.from(factors.face) } };
    this.last = kept;
    return kept;
  }
}

function sameNumbers(a: Uint32Array, b: unknown): boolean {
  if (!(b instanceof Uint32Array) || a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}

/**
 * Output arrays for a job (plain ArrayBuffers, or SharedArrayBuffers for threads). `into`: arrays
 * to reuse (a previous frame's output) — where each is long enough (and, for threads, shares
 * memory) the result is a view of its first elements, so a frame allocates nothing and leaves the
 * garbage collector nothing to do; otherwise that array is new. Every output element is written
 * (each vertex by the face that owns it, each triangle by its face), so what `into` held before
 * does not show through.
 */
export function allocateOutput(job: TessJob, shared = false, into?: Partial<TessOutput>): TessOutput {
  const f64 = (n: number, old: Float64Array | undefined): Float64Array => {
    if (old && old.length >= n && (!shared || old.buffer instanceof SharedArrayBuffer)) return old.subarray(0, n);
    return shared ? new Float64Array(new SharedArrayBuffer(8 * n)) : new Float64Array(n);
  };
  const n = 3 * job.triangles;
  const old = into?.triangles;
  const triangles =
    old && old.length >= n && (!shared || old.buffer instanceof SharedArrayBuffer)
      ? old.subarray(0, n)
      : shared
        ? new Uint32Array(new SharedArrayBuffer(4 * n))
        : new Uint32Array(n);
  return { positions: f64(3 * job.vertices, into?.positions), normals: f64(3 * job.vertices, into?.normals), triangles };
}

/** Writes faces [f0, f1) of the job into out (their owned vertices and their triangles). */
export function writeFaces(
  surface: FastSurface,
  plan: Plan,
  base: Level,
  layout: TessLayout,
  job: TessJob,
  f0: number,
  f1: number,
  out: TessOutput,
): void {
  if (job.kind === 'uniform') writeUniformFaces(surface, plan, base, layout, job, f0, f1, out);
  else writeAdaptiveFaces(surface, plan, base, layout, job, f0, f1, out);
}

/** Whether local corner (edge) k is the face's first occurrence of that vertex (edge). */
function firstOf(arr: Uint32Array, o: number, k: number): boolean {
  const x = arr[o + k]!;
  for (let q = 0; q < k; q++) if (arr[o + q] === x) return false;
  return true;
}

function writeUniformFaces(
  surface: FastSurface,
  plan: Plan,
  base: Level,
  layout: TessLayout,
  job: Extract<TessJob, { kind: 'uniform' }>,
  f0: number,
  f1: number,
  out: TessOutput,
): void {
  const { K, blocks, faceTriangles } = job;
  const M = K >> 1;
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  const ev = base.edgeVertices;
  const { faceUsed, vertexOwner, vertexSlot, edgeOwner, edgeRank } = layout;
  const triangles = out.triangles;
  const edgeBase = layout.numUsedVertices - 1; // + rank·(K−1) + s
  /** Output index of the point t ∈ [1, K−1] steps along edge e from corner `from`. */
  const edgePoint = (e: number, from: number, t: number): number => edgeBase + edgeRank[e]! * (K - 1) + (ev[2 * e] === from ? t : K - t);
  const grid = new Uint32Array((K + 1) * (K + 1));
  let tri = 0;
  const emitGrid = (G: number): void => {
    const w = G + 1;
    for (let j = 0; j < G; j++) {
      for (let i = 0; i < G; i++) {
        const a = grid[j * w + i]!;
        const b = grid[j * w + i + 1]!;
        const c = grid[(j + 1) * w + i + 1]!;
        const d = grid[(j + 1) * w + i]!;
        triangles[tri] = a;
        triangles[tri + 1] = b;
        triangles[tri + 2] = c;
        triangles[tri + 3] = a;
        triangles[tri + 4] = c;
        triangles[tri + 5] = d;
        tri += 6;
      }
    }
  };
  /**
   * emitGrid(K) for a quad whose interior point (i, j), 0 < i, j < K, is block + (j − 1)(K − 1) +
   * i − 1: the same triangles in the same order, the interior indices by arithmetic (only the
   * grid's border is filled).
   */
  const emitQuad = (G: number, block: number): void => {
    const w = G + 1;
    const g1 = G - 1;
    for (let j = 0; j < G; j++) {
      const inner = j > 0 && j < G - 1;
      for (let i = 0; i < G; i++) {
        let a: number;
        let b: number;
        let c: number;
        let d: number;
        if (inner && i > 0 && i < G - 1) {
          a = block + (j - 1) * g1 + i - 1;
          b = a + 1;
          d = a + g1;
          c = d + 1;
        } else {
          a = grid[j * w + i]!;
          b = grid[j * w + i + 1]!;
          c = grid[(j + 1) * w + i + 1]!;
          d = grid[(j + 1) * w + i]!;
        }
        triangles[tri] = a;
        triangles[tri + 1] = b;
        triangles[tri + 2] = c;
        triangles[tri + 3] = a;
        triangles[tri + 4] = c;
        triangles[tri + 5] = d;
        tri += 6;
      }
    }
  };
  for (let f = f0; f < f1; f++) {
    if (!faceUsed[f]) continue;
    const o = fo[f]!;
    const n = fo[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const block = blocks[f]!;
    tri = 3 * faceTriangles[f]!;
    if (n === 4) {
      for (let k = 0; k < 4; k++) {
        const v = fv[o + k]!;
        if (vertexOwner[v] !== f || !firstOf(fv, o, k)) continue;
        const i = k === 1 || k === 2 ? K : 0;
        const j = k >= 2 ? K : 0;
        surface.block(p0, K, i, i, j, j, vertexSlot[v]!, 0, 0, out);
      }
      for (let k = 0; k < 4; k++) {
        const e = fe[o + k]!;
        if (edgeOwner[e] !== f || !firstOf(fe, o, k)) continue;
        // Edge e's samples as seen from corner k: index = a + step·t.
        const step = ev[2 * e] === fv[o + k] ? 1 : -1;
        const a = edgeBase + edgeRank[e]! * (K - 1) + (step < 0 ? K : 0);
        // t steps from corner k: k = 0 (t, 0); 1 (K, t); 2 (K − t, 0→K); 3 (0, K − t).
        if (k === 0) surface.block(p0, K, 1, K - 1, 0, 0, a, step, 0, out);
        else if (k === 1) surface.block(p0, K, K, K, 1, K - 1, a, 0, step, out);
        else if (k === 2) surface.block(p0, K, 1, K - 1, K, K, a + step * K, -step, 0, out);
        else surface.block(p0, K, 0, 0, 1, K - 1, a + step * K, 0, -step, out);
      }
      surface.block(p0, K, 1, K - 1, 1, K - 1, block - 1 - (K - 1), 1, K - 1, out);

      const c0 = fv[o]!;
      const c1 = fv[o + 1]!;
      const c2 = fv[o + 2]!;
      const c3 = fv[o + 3]!;
      const w = K + 1;
      grid[0] = vertexSlot[c0]!;
      grid[K] = vertexSlot[c1]!;
      grid[K * w + K] = vertexSlot[c2]!;
      grid[K * w] = vertexSlot[c3]!;
      for (let t = 1; t < K; t++) {
        grid[t] = edgePoint(fe[o]!, c0, t);
        grid[t * w + K] = edgePoint(fe[o + 1]!, c1, t);
        grid[K * w + (K - t)] = edgePoint(fe[o + 2]!, c2, t);
        grid[(K - t) * w] = edgePoint(fe[o + 3]!, c3, t);
      }
      // The interior points next to the border (the border cells' inner corners): the rest goes by arithmetic.
      const inner = (i: number, j: number): number => block + (j - 1) * (K - 1) + i - 1;
      for (let t = 1; t < K; t++) {
        grid[w + t] = inner(t, 1);
        grid[(K - 1) * w + t] = inner(t, K - 1);
        grid[t * w + 1] = inner(1, t);
        grid[t * w + K - 1] = inner(K - 1, t);
      }
      emitQuad(K, block);
    } else {
      const m1 = M - 1;
      const spokes = block + 1;
      const inner = block + 1 + n * m1;
      surface.block(p0, M, M, M, M, M, block, 0, 0, out); // centre, on sub-face 0 at (1, 1)
      for (let c = 0; c < n; c++) {
        const ptex = p0 + c;
        const v = fv[o + c]!;
        if (vertexOwner[v] === f && firstOf(fv, o, c)) surface.block(ptex, M, 0, 0, 0, 0, vertexSlot[v]!, 0, 0, out);
        const e = fe[o + c]!;
        if (edgeOwner[e] === f && firstOf(fe, o, c)) {
          const step = ev[2 * e] === v ? 1 : -1;
          const a = edgeBase + edgeRank[e]! * (K - 1) + (step < 0 ? K : 0);
          // t ≤ M: sub-face c, row 0, i = t; t > M: sub-face c + 1, column 0, j = K − t.
          surface.block(ptex, M, 1, M, 0, 0, a, step, 0, out);
          surface.block(p0 + ((c + 1) % n), M, 0, 0, 1, M - 1, a + step * K, 0, -step, out);
        }
        surface.block(ptex, M, M, M, 1, M - 1, spokes + c * m1 - 1, 0, 1, out);
        surface.block(ptex, M, 1, M - 1, 1, M - 1, inner + c * m1 * m1 - 1 - m1, 1, m1, out);
      }
      const w = M + 1;
      for (let c = 0; c < n; c++) {
        const cp = (c + n - 1) % n;
        const v = fv[o + c]!;
        const eNext = fe[o + c]!;
        const ePrev = fe[o + cp]!;
        const vPrev = fv[o + cp]!;
        grid[0] = vertexSlot[v]!;
        for (let t = 1; t <= M; t++) {
          grid[t] = edgePoint(eNext, v, t);
          grid[t * w] = edgePoint(ePrev, vPrev, K - t);
        }
        for (let t = 1; t < M; t++) {
          grid[t * w + M] = spokes + c * m1 + (t - 1);
          grid[M * w + t] = spokes + cp * m1 + (t - 1);
        }
        grid[M * w + M] = block;
        const sub = inner + c * m1 * m1;
        for (let j = 1; j < M; j++) {
          const row = sub + (j - 1) * m1 - 1;
          for (let i = 1; i < M; i++) grid[j * w + i] = row + i;
        }
        emitGrid(M);
      }
    }
  }
}

function writeAdaptiveFaces(
  surface: FastSurface,
  plan: Plan,
  base: Level,
  layout: TessLayout,
  job: Extract<TessJob, { kind: 'adaptive' }>,
  f0: number,
  f1: number,
  out: TessOutput,
): void {
  const { factors, edgeOffsets, faceBlocks, faceTriangles } = job;
  const kE = factors.edge;
  const mF = factors.face;
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  const ev = base.edgeVertices;
  const { faceUsed, vertexOwner, vertexSlot, edgeOwner } = layout;
  const triangles = out.triangles;
  const edgeBase = layout.numUsedVertices - 1; // + edgeOffset + s
  /**
   * Output indices of the points t = from … from + count steps along local edge k of the face at
   * o (n corners), from corner k, into O[0 … count] (the edge's own samples, its corners' slots
   * at t = 0 and t = k_e).
   */
  const along = (O: Uint32Array, o: number, n: number, k: number, from: number, count: number): void => {
    const e = fe[o + k]!;
    const K = kE[e]!;
    const v0 = vertexSlot[fv[o + k]!]!;
    const v1 = vertexSlot[fv[o + ((k + 1) % n)]!]!;
    const first = edgeBase + edgeOffsets[e]!;
    const forward = ev[2 * e] === fv[o + k];
    for (let a = 0; a <= count; a++) {
      const t = from + a;
      O[a] = t === 0 ? v0 : t === K ? v1 : first + (forward ? t : K - t);
    }
  };
  let maxFactor = 2;
  for (let f = f0; f < f1; f++) {
    if (!faceUsed[f]) continue;
    maxFactor = Math.max(maxFactor, mF[f]!);
    for (let k = fo[f]!; k < fo[f + 1]!; k++) maxFactor = Math.max(maxFactor, kE[fe[k]!]!);
  }
  const outer = [0, 1, 2, 3].map(() => new Uint32Array(maxFactor + 1));
  const sides = new Int32Array(4);
  let tri = 0;
  /** Triangles of a domain with factor m, interior block at `ib`, outer polylines in `outer`/`sides` (tessellateAdaptive's emitDomain, without closures: it runs per triangle). */
  const emitDomain = (m: number, ib: number): void => {
    const m1 = m - 1;
    let t = tri;
    // Inner point (i, j) is ib + (i − 1) + (j − 1)(m − 1).
    for (let j = 1; j < m1; j++) {
      for (let i = 1; i < m1; i++) {
        const a = ib + (i - 1) + (j - 1) * m1;
        const c = a + 1 + m1;
        triangles[t] = a;
        triangles[t + 1] = a + 1;
        triangles[t + 2] = c;
        triangles[t + 3] = a;
        triangles[t + 4] = c;
        triangles[t + 5] = c - 1;
        t += 6;
      }
    }
    const last = m - 2;
    for (let k = 0; k < 4; k++) {
      const O = outer[k]!;
      const s = sides[k]!;
      // I_k[b] = first + step·b: I_0 = (b + 1, 1), I_1 = (m − 1, b + 1), I_2 = (m − 1 − b, m − 1), I_3 = (1, m − 1 − b).
      const first = k === 0 ? ib : k === 1 ? ib + (m1 - 1) : k === 2 ? ib + (m1 - 1) + (m1 - 1) * m1 : ib + (m1 - 1) * m1;
      const step = k === 0 ? 1 : k === 1 ? m1 : k === 2 ? -1 : -m1;
      let a = 0;
      let b = 0;
      while (a < s || b < last) {
        if (b === last || (a < s && (a + 1) * m <= (b + 2) * s)) {
          triangles[t] = O[a]!;
          triangles[t + 1] = O[a + 1]!;
          triangles[t + 2] = first + step * b;
          a++;
        } else {
          triangles[t] = O[a]!;
          triangles[t + 1] = first + step * (b + 1);
          triangles[t + 2] = first + step * b;
          b++;
        }
        t += 3;
      }
    }
    tri = t;
  };
  for (let f = f0; f < f1; f++) {
    if (!faceUsed[f]) continue;
    const o = fo[f]!;
    const n = fo[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const block = faceBlocks[f]!;
    const m = mF[f]!;
    const m1 = m - 1;
    tri = 3 * faceTriangles[f]!;
    if (n === 4) {
      for (let k = 0; k < 4; k++) {
        const v = fv[o + k]!;
        if (vertexOwner[v] !== f || !firstOf(fv, o, k)) continue;
        const i = k === 1 || k === 2 ? 1 : 0;
        const j = k >= 2 ? 1 : 0;
        surface.block(p0, 1, i, i, j, j, vertexSlot[v]!, 0, 0, out);
      }
      for (let k = 0; k < 4; k++) {
        const e = fe[o + k]!;
        if (edgeOwner[e] !== f || !firstOf(fe, o, k)) continue;
        const K = kE[e]!;
        const a0 = edgeBase + edgeOffsets[e]!;
        const step = ev[2 * e] === fv[o + k] ? 1 : -1;
        const a = step > 0 ? a0 : a0 + K;
        if (k === 0) surface.block(p0, K, 1, K - 1, 0, 0, a, step, 0, out);
        else if (k === 1) surface.block(p0, K, K, K, 1, K - 1, a, 0, step, out);
        else if (k === 2) surface.block(p0, K, 1, K - 1, K, K, a + step * K, -step, 0, out);
        else surface.block(p0, K, 0, 0, 1, K - 1, a + step * K, 0, -step, out);
      }
      if (m === 0) continue; // culled: its owned corners and edge samples only
      surface.block(p0, m, 1, m - 1, 1, m - 1, block - 1 - m1, 1, m1, out);
      for (let k = 0; k < 4; k++) {
        const s = kE[fe[o + k]!]!;
        sides[k] = s;
        along(outer[k]!, o, 4, k, 0, s);
      }
      emitDomain(m, block);
    } else {
      const spokes = block + 1;
      const inner = block + 1 + n * m1;
      if (m > 0) surface.block(p0, m, m, m, m, m, block, 0, 0, out); // centre, sub-face 0 at (1, 1)
      for (let c = 0; c < n; c++) {
        const ptex = p0 + c;
        const v = fv[o + c]!;
        if (vertexOwner[v] === f && firstOf(fv, o, c)) surface.block(ptex, 1, 0, 0, 0, 0, vertexSlot[v]!, 0, 0, out);
        const e = fe[o + c]!;
        if (edgeOwner[e] === f && firstOf(fe, o, c)) {
          const K = kE[e]!;
          const h = K / 2;
          const a0 = edgeBase + edgeOffsets[e]!;
          const step = ev[2 * e] === v ? 1 : -1;
          const a = step > 0 ? a0 : a0 + K;
          surface.block(ptex, h, 1, h, 0, 0, a, step, 0, out);
          surface.block(p0 + ((c + 1) % n), h, 0, 0, 1, h - 1, a + step * K, 0, -step, out);
        }
        if (m === 0) continue;
        surface.block(ptex, m, m, m, 1, m - 1, spokes + c * m1 - 1, 0, 1, out);
        surface.block(ptex, m, 1, m - 1, 1, m - 1, inner + c * m1 * m1 - 1 - m1, 1, m1, out);
      }
      for (let c = 0; m > 0 && c < n; c++) {
        const cp = (c + n - 1) % n;
        const h = kE[fe[o + c]!]! / 2;
        const hp = kE[fe[o + cp]!]! / 2;
        sides[0] = h;
        sides[1] = m;
        sides[2] = m;
        sides[3] = hp;
        // (Indexed, not destructured: an array pattern runs the iterator protocol per sub-face.)
        const O0 = outer[0]!;
        const O1 = outer[1]!;
        const O2 = outer[2]!;
        const O3 = outer[3]!;
        along(O0, o, n, c, 0, h);
        O1[0] = O0[h]!;
        for (let a = 1; a < m; a++) O1[a] = spokes + c * m1 + (a - 1);
        O1[m] = block;
        O2[0] = block;
        for (let a = 1; a < m; a++) O2[a] = spokes + cp * m1 + (m - a - 1);
        along(O3, o, n, cp, hp, hp);
        O2[m] = O3[0]!;
        emitDomain(m, inner + c * m1 * m1);
      }
    }
  }
}

/**
 * Face ranges [start, end) of about equal work (output vertices + triangles of each face), at
 * most `chunks` of them: how threads split a job (any split gives the same bytes).
 */
export function faceChunks(job: TessJob, numFaces: number, chunks: number): number[] {
  const blocks = job.kind === 'uniform' ? job.blocks : job.faceBlocks;
  return workChunks((f) => blocks[f]! + job.faceTriangles[f]!, numFaces, chunks);
}

/**
 * Face ranges [start, end) of about equal work, at most `chunks` of them; `done(f)`: the work of
 * faces [0, f) (a prefix sum, done(numFaces) the total).
 */
export function workChunks(done: (f: number) => number, numFaces: number, chunks: number): number[] {
  const total = done(numFaces);
  const bounds = [0];
  let next = 1;
  for (let f = 0; f < numFaces && next < chunks; f++) {
    const d = done(f + 1);
    if (d >= (total * next) / chunks) {
      bounds.push(f + 1);
      while (next < chunks && d >= (total * next) / chunks) next++;
    }
  }
  if (bounds[bounds.length - 1] !== numFaces) bounds.push(numFaces);
  return bounds;
}

/**
 * Split normals (tess/hardEdges.ts) through the fast surface, on one thread: the normal cage's
 * layout with the mesh's factors (`factors`: adaptive; else uniform with `segments`) —
 * tessellateNormalsUniform / tessellateNormalsAdaptive's output.
 */
export function writeNormals(
  surface: FastSurface,
  plan: Plan,
  normals: NormalCage,
  layout: TessLayout,
  job: { segments: number } | { factors: AdaptiveFactors },
): NormalTessellation {
  const base = normals.level;
  const j =
    'factors' in job ? adaptiveJob(base, layout, normalFactors(plan.base, normals, job.factors)) : uniformJob(base, layout, job.segments);
  const out = allocateOutput(j);
  writeFaces(surface, plan, base, layout, j, 0, base.numFaces, out);
  return { normals: out.normals, normalTriangles: out.triangles };
}
