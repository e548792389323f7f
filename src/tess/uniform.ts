/**
 * Uniform tessellation of the limit surface on the CPU: every ptex face of a quad as a K×K
 * grid, every ptex face of a triangle or n-gon as an M×M grid, M = K/2 (so the spacing along
 * a shared cage edge is the same on both sides; K must be even when the cage has non-quads),
 * each grid cell split into two triangles. Shared points (cage vertices, cage edge samples,
 * n-gon spokes and centres) exist once, so a closed cage gives a closed indexed 2-manifold
 * without welding. Holes emit nothing.
 *
 * The output numbering is a fixed layout that the WGSL kernel reproduces with prefix sums;
 * this comment is the contract (indices 0-based; Level CSR names; `n` corners per face).
 *
 * Static layout (`tessLayout`, independent of K):
 * - Face f is a *hole* when regionKind[ptexRegionOffset[facePtexOffset[f]]] === None; holes
 *   emit nothing. `faceUsed[f]` = 1 for the others.
 * - vertexOwner[v] = lowest non-hole face with v as a corner, else −1; vertexSlot[v] = number
 *   of used vertices (owner ≥ 0) below v, −1 if unused; numUsedVertices.
 * - edgeOwner[e] = lowest non-hole face with e in its faceEdges, else −1; edgeRank[e] = number
 *   of used edges below e, −1 if unused; numUsedEdges.
 *
 * Output vertices for K (B = numUsedVertices, E = B + numUsedEdges·(K−1)):
 * 1. [0, B): vertexSlot[v] is cage vertex v's limit point.
 * 2. [B, E): edge e, sample s = 1..K−1 (at fraction s/K from edgeVertices[2e] toward
 *    edgeVertices[2e+1]) at B + edgeRank[e]·(K−1) + s − 1.
 * 3. From E: one block per non-hole face in increasing f (an exclusive prefix sum of
 *    `faceInteriorCount(n, K)`, 0 for holes; `faceBlockOffsets`):
 *    - quad: (K−1)² points, (i, j) ∈ [1, K−1]² at block + (i−1) + (j−1)(K−1);
 *    - other n: centre at block; spoke c = 0..n−1 sample j = 1..M−1 at
 *      block + 1 + c(M−1) + (j−1); sub-face c point (i, j) ∈ [1, M−1]² at
 *      block + 1 + n(M−1) + c(M−1)² + (i−1) + (j−1)(M−1). Size 1 + n(M−1) + n(M−1)².
 *
 * Grid points (corner(k) = faceVertices[o+k], edge(k) = faceEdges[o+k] joins corner k, k+1;
 * p0 = facePtexOffset[f]). The point t steps along e = edge(k) from corner k is edge sample
 * s = t if edgeVertices[2e] === corner(k), else K − t (t = 0 / K are the corners); a point t
 * steps from corner k+1 is K − t steps from corner k. (For an ordinary edge this is "s = t
 * when the edge starts at the corner measured from"; the local form also fixes degenerate
 * edges, whose two ends are the same vertex.)
 * - Quad, grid (i, j) ∈ [0, K]² on ptex p0 at (u, v) = (i/K, j/K): j = 0 is edge 0 from
 *   corner 0 (t = i); i = K is edge 1 from corner 1 (t = j); j = K is edge 2 from corner 2
 *   (t = K−i); i = 0 is edge 3 from corner 3 (t = K−j); the rest is interior (i, j).
 * - Other n, sub-face c = ptex p0 + c, grid (i, j) ∈ [0, M]² at (i/M, j/M): (0, 0) is corner
 *   c; row j = 0 is edge c from corner c (t = i; (M, 0) is its midpoint); column i = 0 is edge
 *   c−1 (mod n) from corner c (t = j); column i = M, j ∈ [1, M−1] is spoke c sample j; row
 *   j = M, i ∈ [1, M−1] is spoke c−1 (mod n) sample i; (M, M) is the centre.
 *
 * Who evaluates (each output vertex is written exactly once, deterministically):
 * - cage vertex v: face vertexOwner[v] at its lowest local corner k with corner(k) = v: a
 *   quad at ptex p0, (u, v) = (0,0), (1,0), (1,1), (0,1) for k = 0..3; an n-gon at sub-face
 *   k, (0, 0).
 * - edge e: face edgeOwner[e] at its lowest local edge k with edge(k) = e (the topology gives
 *   an edge repeated within a face a new instance, so there is one such k), sample t = 1..K−1
 *   from corner k: a quad on its grid line above (k = 0: (t, 0), 1: (K, t), 2: (K−t, K),
 *   3: (0, K−t), all /K); an n-gon for t ≤ M on sub-face k, row j = 0, (t/M, 0) (the
 *   midpoint t = M included), for t > M on sub-face k+1 (mod n), column i = 0, which runs
 *   along edge k from corner k+1: j = K − t ∈ [1, M−1] there, (0, (K−t)/M).
 * - face points by their own face: quad interior (i, j) at (i/K, j/K); n-gon centre on
 *   sub-face 0 at (1, 1), spoke c sample j on sub-face c at (1, j/M), sub-face interiors on
 *   their sub-face.
 * Positions are evaluate()'s out[0..2], normals out[9..11].
 *
 * Triangles: non-hole faces in increasing f; a quad's cells (i, j), j outer 0..K−1, i inner,
 * each as (a, b, c), (a, c, d) with a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1);
 * other faces: sub-faces c = 0..n−1, each M×M cells the same way. 2K² triangles per quad,
 * 2nM² per other face.
 *
 * UVs (cages with `vt`; tess/uv.ts): this same layout applied to the UV cage
 * (refine/faceVarying.ts: the mesh's faces, in order, over one vertex per (vertex, uv index))
 * is the UV output — a second vertex array and a second index stream, triangle for triangle
 * and corner for corner the same samples as the positions'. Its sharing follows the UV cage,
 * so points on a UV seam are one position vertex (watertight by index, as above) and two or
 * more UV vertices; nothing in the position layout changes.
 */
import { CcError } from '../mesh/errors.js';
import type { LimitEvaluator } from '../eval/limit.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';

export interface Tessellation {
  /** x, y, z per vertex. */
  positions: Float64Array;
  /** Unit normal per vertex. */
  normals: Float64Array;
  /** Three vertex indices per triangle, counter-clockwise. */
  triangles: Uint32Array;
}

/** The K-independent part of the output layout (see the header comment). */
export interface TessLayout {
  /** 1 for faces with a surface, 0 for holes. */
  faceUsed: Uint8Array;
  /** Lowest non-hole face with the vertex as a corner, else −1. */
  vertexOwner: Int32Array;
  /** Output index of the vertex in the vertex section, −1 if unused. */
  vertexSlot: Int32Array;
  numUsedVertices: number;
  /** Lowest non-hole face with the edge, else −1. */
  edgeOwner: Int32Array;
  /** Number of used edges before this one, −1 if unused. */
  edgeRank: Int32Array;
  numUsedEdges: number;
}

/** Hole test of the layout: the face's first ptex face's first region has no surface. */
function isHole(plan: Plan, f: number): boolean {
  return plan.regionKind[plan.ptexRegionOffset[plan.facePtexOffset[f]!]!] === 0;
}

/** Where each base face's output goes (the layout every tessellator shares); `base` defaults to the plan's own level 0. */
export function tessLayout(plan: Plan, base: Level = plan.base): TessLayout {
  const nF = base.numFaces;
  const nV = base.numVertices;
  const nE = base.numEdges;
  const faceUsed = new Uint8Array(nF);
  const vertexOwner = new Int32Array(nV).fill(-1);
  const edgeOwner = new Int32Array(nE).fill(-1);
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  for (let f = 0; f < nF; f++) {
    if (isHole(plan, f)) continue;
    faceUsed[f] = 1;
    for (let k = fo[f]!; k < fo[f + 1]!; k++) {
      const v = fv[k]!;
      if (vertexOwner[v]! < 0) vertexOwner[v] = f;
      const e = fe[k]!;
      if (edgeOwner[e]! < 0) edgeOwner[e] = f;
    }
  }
  const vertexSlot = new Int32Array(nV);
  let numUsedVertices = 0;
  for (let v = 0; v < nV; v++) vertexSlot[v] = vertexOwner[v]! >= 0 ? numUsedVertices++ : -1;
  const edgeRank = new Int32Array(nE);
  let numUsedEdges = 0;
  for (let e = 0; e < nE; e++) edgeRank[e] = edgeOwner[e]! >= 0 ? numUsedEdges++ : -1;
  return { faceUsed, vertexOwner, vertexSlot, numUsedVertices, edgeOwner, edgeRank, numUsedEdges };
}

/** Size of a non-hole face's block in the face section: (K−1)² for a quad, 1 + n(M−1) + n(M−1)² (M = K/2) otherwise. */
export function faceInteriorCount(n: number, K: number): number {
  if (n === 4) return (K - 1) * (K - 1);
  const m = K / 2 - 1;
  return 1 + n * m + n * m * m;
}

/** Triangles of a non-hole face: 2K² for a quad, 2n(K/2)² otherwise. */
export function faceTriangleCount(n: number, K: number): number {
  return n === 4 ? 2 * K * K : (n * K * K) / 2;
}

const MAX_INDEX = 0xffffffff;

/**
 * Absolute output index of each face's block (numFaces + 1 entries; holes have empty blocks;
 * the last entry is the total vertex count). Throws a limit error past 32-bit indices.
 */
export function faceBlockOffsets(layout: TessLayout, base: Level, K: number): Uint32Array {
  const nF = base.numFaces;
  const out = new Uint32Array(nF + 1);
  let at = layout.numUsedVertices + layout.numUsedEdges * (K - 1);
  for (let f = 0; f < nF; f++) {
    if (at > MAX_INDEX) break;
    out[f] = at;
    if (layout.faceUsed[f]) at += faceInteriorCount(base.faceOffsets[f + 1]! - base.faceOffsets[f]!, K);
  }
  if (at > MAX_INDEX) throw new CcError('limit', `tessellation with ${K} segments has more than 2^32 vertices`);
  out[nF] = at;
  return out;
}

/** put(index, ptex, u, v): the limit position and normal at (ptex, u, v) into output vertex `index`. */
export function sampleWriter(
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  positions: Float64Array,
  normals: Float64Array,
): (index: number, ptex: number, u: number, v: number) => void {
  const sample = new Float64Array(12);
  return (index, ptex, u, v) => {
    evaluator.evaluate(ptex, u, v, sample);
    const b = 3 * index;
    positions[b] = sample[0]!;
    positions[b + 1] = sample[1]!;
    positions[b + 2] = sample[2]!;
    normals[b] = sample[9]!;
    normals[b + 1] = sample[10]!;
    normals[b + 2] = sample[11]!;
  };
}

export function tessellateUniform(plan: Plan, base: Level, evaluator: Pick<LimitEvaluator, 'evaluate'>, segments: number): Tessellation {
  const K = segments;
  if (!Number.isInteger(K) || K < 1 || K > 1024) throw new CcError('option', `segments must be an integer from 1 to 1024, got ${segments}`);
  const nF = base.numFaces;
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  const ev = base.edgeVertices;
  let hasNonQuads = false;
  for (let f = 0; f < nF && !hasNonQuads; f++) hasNonQuads = fo[f + 1]! - fo[f]! !== 4;
  if (hasNonQuads && K % 2 !== 0) {
    throw new CcError('option', `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K}`);
  }
  const M = K >> 1;
  const layout = tessLayout(plan, base);
  const { faceUsed, vertexOwner, vertexSlot, edgeOwner, edgeRank } = layout;
  const blocks = faceBlockOffsets(layout, base, K);
  const numOut = blocks[nF]!;
  let numTriangles = 0;
  for (let f = 0; f < nF; f++) if (faceUsed[f]) numTriangles += faceTriangleCount(fo[f + 1]! - fo[f]!, K);
  if (3 * numTriangles > MAX_INDEX) throw new CcError('limit', `tessellation with ${K} segments has more than 2^32 triangle indices`);

  const positions = new Float64Array(3 * numOut);
  const normals = new Float64Array(3 * numOut);
  const triangles = new Uint32Array(3 * numTriangles);
  const put = sampleWriter(evaluator, positions, normals);
  const edgeBase = layout.numUsedVertices - 1; // + rank·(K−1) + s
  /** Output index of the point t ∈ [1, K−1] steps along edge e = edge(k) measured from corner(k) = `from`. */
  const edgePoint = (e: number, from: number, t: number): number => edgeBase + edgeRank[e]! * (K - 1) + (ev[2 * e] === from ? t : K - t);
  /** Whether local corner k (or local edge k) is the face's first occurrence of that vertex (edge). */
  const firstOf = (arr: Uint32Array, o: number, k: number): boolean => {
    const x = arr[o + k]!;
    for (let q = 0; q < k; q++) if (arr[o + q] === x) return false;
    return true;
  };

  const gridSide = (hasNonQuads ? Math.max(K, M) : K) + 1;
  const grid = new Uint32Array(gridSide * gridSide);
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

  for (let f = 0; f < nF; f++) {
    if (!faceUsed[f]) continue;
    const o = fo[f]!;
    const n = fo[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const block = blocks[f]!;
    if (n === 4) {
      // Evaluation: owned corners, owned edges, interior.
      for (let k = 0; k < 4; k++) {
        const v = fv[o + k]!;
        if (vertexOwner[v] === f && firstOf(fv, o, k)) put(vertexSlot[v]!, p0, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0);
      }
      for (let k = 0; k < 4; k++) {
        const e = fe[o + k]!;
        if (edgeOwner[e] !== f || !firstOf(fe, o, k)) continue;
        const from = fv[o + k]!;
        for (let t = 1; t < K; t++) {
          const index = edgePoint(e, from, t);
          if (k === 0) put(index, p0, t / K, 0);
          else if (k === 1) put(index, p0, 1, t / K);
          else if (k === 2) put(index, p0, (K - t) / K, 1);
          else put(index, p0, 0, (K - t) / K);
        }
      }
      for (let j = 1; j < K; j++) for (let i = 1; i < K; i++) put(block + (i - 1) + (j - 1) * (K - 1), p0, i / K, j / K);

      // Connectivity.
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
        grid[t] = edgePoint(fe[o]!, c0, t); // j = 0, i = t
        grid[t * w + K] = edgePoint(fe[o + 1]!, c1, t); // i = K, j = t
        grid[K * w + (K - t)] = edgePoint(fe[o + 2]!, c2, t); // j = K, i = K − t
        grid[(K - t) * w] = edgePoint(fe[o + 3]!, c3, t); // i = 0, j = K − t
      }
      for (let j = 1; j < K; j++) {
        const row = block + (j - 1) * (K - 1) - 1;
        for (let i = 1; i < K; i++) grid[j * w + i] = row + i;
      }
      emitGrid(K);
    } else {
      const m1 = M - 1;
      const spokes = block + 1; // + c·(M−1) + j − 1
      const inner = block + 1 + n * m1; // + c·(M−1)² + (i−1) + (j−1)(M−1)
      // Evaluation.
      put(block, p0, 1, 1); // centre, on sub-face 0
      for (let c = 0; c < n; c++) {
        const ptex = p0 + c;
        const v = fv[o + c]!;
        if (vertexOwner[v] === f && firstOf(fv, o, c)) put(vertexSlot[v]!, ptex, 0, 0);
        const e = fe[o + c]!;
        if (edgeOwner[e] === f && firstOf(fe, o, c)) {
          // Edge c, t steps from corner c: t ≤ M on sub-face c, row j = 0, i = t (the midpoint
          // t = M included); t > M on sub-face c+1, column i = 0, which runs along edge c from
          // corner c+1: j = K − t ∈ [1, M−1].
          const next = p0 + ((c + 1) % n);
          for (let t = 1; t < K; t++) {
            const index = edgePoint(e, v, t);
            if (t <= M) put(index, ptex, t / M, 0);
            else put(index, next, 0, (K - t) / M);
          }
        }
        for (let j = 1; j < M; j++) put(spokes + c * m1 + (j - 1), ptex, 1, j / M);
        const sub = inner + c * m1 * m1;
        for (let j = 1; j < M; j++) for (let i = 1; i < M; i++) put(sub + (i - 1) + (j - 1) * m1, ptex, i / M, j / M);
      }

      // Connectivity, one sub-face at a time.
      const w = M + 1;
      for (let c = 0; c < n; c++) {
        const cp = (c + n - 1) % n;
        const v = fv[o + c]!;
        const eNext = fe[o + c]!; // edge c, from corner c
        const ePrev = fe[o + cp]!; // edge c − 1, t steps from corner c = K − t from corner c − 1
        const vPrev = fv[o + cp]!;
        grid[0] = vertexSlot[v]!;
        for (let t = 1; t <= M; t++) {
          grid[t] = edgePoint(eNext, v, t); // j = 0, i = t
          grid[t * w] = edgePoint(ePrev, vPrev, K - t); // i = 0, j = t
        }
        for (let t = 1; t < M; t++) {
          grid[t * w + M] = spokes + c * m1 + (t - 1); // i = M, j = t: spoke c
          grid[M * w + t] = spokes + cp * m1 + (t - 1); // j = M, i = t: spoke c − 1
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
  return { positions, normals, triangles };
}
