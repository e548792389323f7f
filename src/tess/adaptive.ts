/**
 * Adaptive tessellation of the limit surface on the CPU: a factor k_e per cage edge (segments
 * along it) and m_f per face (interior density), crack-free because each edge's samples exist
 * once and every face that has the edge stitches to the same points. The WGSL mirror
 * reproduces it exactly; this comment is the contract. It extends uniform.ts's contract
 * (read that first: `tessLayout` owners/slots/ranks, holes, corner(k)/edge(k), p0, "t steps
 * along edge(k) from corner k"), with K replaced by k_e on edges and M by k_e/2 or m_f.
 *
 * Factors: `edge[e]` = k_e, `face[f]` = m_f (lengths numEdges / numFaces exactly; m_f = 0: the
 * face is culled — no interior, no triangles, but it still evaluates the corners and edge
 * samples it owns, which its neighbours may use). Checked on
 * non-hole faces and their edges only (CcError 'option' naming the face / edge): m_f ∈
 * [2, 4096]; k_e ∈ [1, 4096], and k_e even when the edge belongs to a non-hole face with n ≠ 4
 * (its midpoint is a sample). Entries of holes and unused edges are ignored.
 *
 * Output vertices (B = numUsedVertices):
 * 1. [0, B): vertexSlot[v], as in uniform.
 * 2. Edge section: edge e, sample s = 1..k_e−1 (fraction s/k_e from edgeVertices[2e]) at
 *    B + edgeOffset[e] + s − 1; edgeOffset = exclusive prefix sum over e of
 *    (used ? k_e − 1 : 0) (an unused edge's offset is never read). E = B + Σ_used (k_e − 1).
 * 3. Face section from E, blocks in increasing f (exclusive prefix sum; holes 0), m = m_f:
 *    quad (m−1)²: (i, j) ∈ [1, m−1]² at block + (i−1) + (j−1)(m−1); other n: centre at block,
 *    spoke c sample j ∈ [1, m−1] at block + 1 + c(m−1) + j − 1, sub-face c interior (i, j) at
 *    block + 1 + n(m−1) + c(m−1)² + (i−1) + (j−1)(m−1); size 1 + n(m−1) + n(m−1)².
 *
 * Who evaluates (once each; positions out[0..2], normals out[9..11]; the floats exactly these
 * double expressions, h = k_e/2, an integer):
 * - cage vertex: vertexOwner at its lowest local corner k: quad p0 (0,0) (1,0) (1,1) (0,1);
 *   n-gon sub-face k (0, 0).
 * - edge e: edgeOwner at its lowest local edge k, sample t = 1..k_e−1 steps from corner k:
 *   quad k = 0: (t/k_e, 0), 1: (1, t/k_e), 2: ((k_e−t)/k_e, 1), 3: (0, (k_e−t)/k_e); n-gon
 *   t ≤ h: sub-face k (t/h, 0) (midpoint included), t > h: sub-face k+1 (mod n) (0, (k_e−t)/h).
 * - quad interior (i/m, j/m); n-gon centre sub-face 0 (1, 1); spoke c sample j sub-face c
 *   (1, j/m); sub-face interiors (i/m, j/m) on their sub-face.
 * With k_e = K, m_f = K on quads and K/2 on non-quads, all of this is tessellateUniform(K)'s
 * vertex output, bit for bit.
 *
 * Domains (a quad's ptex p0, or sub-face c = ptex p0 + c of an n-gon), each with factor m and
 * four sides, counter-clockwise: side 0 v = 0, u 0→1; side 1 u = 1, v 0→1; side 2 v = 1,
 * u 1→0; side 3 u = 0, v 1→0. Outer polyline O_k[a], a = 0..s_k (O_k[0] the side's start,
 * O_k[s_k] = O_{k+1}[0]):
 * - quad: s_k = k_{edge(k)}, O_k[a] = the point a steps along edge(k) from corner k (a = 0:
 *   corner k, a = s_k: corner k+1).
 * - sub-face c (c' = c−1 mod n, h_c = k_{edge c}/2): s_0 = h_c, O_0[a] = a steps along edge c
 *   from corner c; s_1 = m, O_1 = [midpoint of edge c, spoke c samples 1..m−1, centre];
 *   s_2 = m, O_2 = [centre, spoke c' samples m−1 down to 1, midpoint of edge c']; s_3 = h_c',
 *   O_3[a] = h_c' + a steps along edge c' from corner c' (a = h_c': corner c).
 * Inner grid point (i, j) ∈ [1, m−1]² (the domain's interior block); inner polylines I_k[b],
 * b = 0..m−2: I_0 = (b+1, 1), I_1 = (m−1, b+1), I_2 = (m−1−b, m−1), I_3 = (1, m−1−b).
 *
 * Triangles of a domain, in this order:
 * - inner cells (m ≥ 3): j = 1..m−2 outer, i = 1..m−2 inner, a = (i, j), b = (i+1, j),
 *   c = (i+1, j+1), d = (i, j+1): (a, b, c), (a, c, d).
 * - strips k = 0..3: a = b = 0; while a < s_k or b < m−2: if b == m−2 or (a < s_k and
 *   (a+1)·m ≤ (b+2)·s_k) emit (O_k[a], O_k[a+1], I_k[b]), a++; else emit
 *   (O_k[a], I_k[b+1], I_k[b]), b++.
 * That is 2(m−2)² + Σ_k (s_k + m − 2) triangles: a quad 2(m−2)² + 4(m−2) + Σ_k k_{edge(k)};
 * an n-gon n(2(m−2)² + 6m − 8) + Σ_c k_{edge c}. Output: non-hole faces in increasing f; a
 * quad its domain; an n-gon sub-faces c = 0..n−1. Per-face offsets: `adaptiveCounts`.
 *
 * Choices this contract fixes where the brief left room: factor arrays are Uint32Arrays of
 * exactly numEdges / numFaces entries (else an option error); validation walks non-hole faces
 * in increasing f, the face factor then its edges in corner order, and reports the first bad
 * one (an odd edge names the edge and the non-quad face); unused edges count 0 in the edge
 * scan (their offset is whatever the scan gives); quad sides 2 and 3 use (k−t)/k, never
 * 1 − t/k (uniform's floats); more than 2^32 − 1 vertices or triangle indices is a 'limit'
 * error.
 */
import { CcError } from '../mesh/errors.js';
import type { LimitEvaluator } from '../eval/limit.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';
import { type TessLayout, type Tessellation, sampleWriter, tessLayout } from './uniform.js';

/** Tessellation factors: segments per base edge, interior density per base face. */
export interface AdaptiveFactors {
  /** k_e per base edge (≥ 1; even on edges of triangles and n-gons). */
  edge: Uint32Array;
  /** m_f per base face (≥ 2). */
  face: Uint32Array;
}

/** Largest edge or face factor. */
export const MAX_ADAPTIVE_FACTOR = 4096;

/** Offsets and totals of an adaptive tessellation's output (header comment). */
export interface AdaptiveCounts {
  /** Per edge (numEdges + 1): exclusive prefix sum of k_e − 1 over used edges; the last entry is the edge section's size. */
  edgeOffsets: Uint32Array;
  /** Per face (numFaces + 1): absolute output index of the face's block; the last entry is the vertex count. */
  faceBlocks: Uint32Array;
  /** Per face (numFaces + 1): index of the face's first triangle; the last entry is the triangle count. */
  faceTriangles: Uint32Array;
  vertices: number;
  triangles: number;
}

const MAX_INDEX = 0xffffffff;

/** Throws an option error naming the first bad factor (only non-hole faces and their edges are checked). */
export function validateAdaptiveFactors(layout: TessLayout, base: Level, factors: AdaptiveFactors): void {
  const { edge, face } = factors;
  if (!(edge instanceof Uint32Array) || edge.length !== base.numEdges) {
    throw new CcError(
      'option',
      `edge factors must be a Uint32Array with one entry per edge (${base.numEdges}), got ${describeLength(edge)}`,
    );
  }
  if (!(face instanceof Uint32Array) || face.length !== base.numFaces) {
    throw new CcError(
      'option',
      `face factors must be a Uint32Array with one entry per face (${base.numFaces}), got ${describeLength(face)}`,
    );
  }
  const fo = base.faceOffsets;
  const fe = base.faceEdges;
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const m = face[f]!;
    if ((m < 2 && m !== 0) || m > MAX_ADAPTIVE_FACTOR) {
      throw new CcError('option', `face factor must be 0 (culled) or from 2 to ${MAX_ADAPTIVE_FACTOR}, got ${m}`, { face: f });
    }
    const n = fo[f + 1]! - fo[f]!;
    for (let k = fo[f]!; k < fo[f + 1]!; k++) {
      const e = fe[k]!;
      const s = edge[e]!;
      if (s < 1 || s > MAX_ADAPTIVE_FACTOR) {
        throw new CcError('option', `edge factor must be from 1 to ${MAX_ADAPTIVE_FACTOR}, got ${s}`, { edge: e });
      }
      if (n !== 4 && s % 2 !== 0) {
        throw new CcError(
          'option',
          `edge factor must be even on an edge of a triangle or n-gon (face ${f}: its midpoint is a sample), got ${s}`,
          { edge: e, face: f },
        );
      }
    }
  }
}

function describeLength(x: unknown): string {
  if (x instanceof Uint32Array) return `${x.length} entries`;
  return x === null || x === undefined ? String(x) : ((x as object).constructor?.name ?? typeof x);
}

/** Size of a non-hole face's block for face factor m: (m−1)² for a quad, 1 + n(m−1) + n(m−1)² otherwise. */
export function adaptiveFaceInteriorCount(n: number, m: number): number {
  if (m === 0) return 0; // culled
  const m1 = m - 1;
  return n === 4 ? m1 * m1 : 1 + n * m1 + n * m1 * m1;
}

/** Triangles of one domain with interior factor m and side segments s0..s3: 2(m−2)² + Σ (s_k + m − 2). */
export function domainTriangleCount(m: number, s0: number, s1: number, s2: number, s3: number): number {
  return 2 * (m - 2) * (m - 2) + s0 + s1 + s2 + s3 + 4 * (m - 2);
}

/** Triangles of non-hole face f: 2(m−2)² + 4(m−2) + Σ k for a quad, n(2(m−2)² + 6m − 8) + Σ k otherwise. */
export function adaptiveFaceTriangleCount(base: Level, f: number, factors: AdaptiveFactors): number {
  const o = base.faceOffsets[f]!;
  const n = base.faceOffsets[f + 1]! - o;
  const m = factors.face[f]!;
  if (m === 0) return 0; // culled
  let sum = 0;
  for (let k = 0; k < n; k++) sum += factors.edge[base.faceEdges[o + k]!]!;
  return n === 4 ? 2 * (m - 2) * (m - 2) + 4 * (m - 2) + sum : n * (2 * (m - 2) * (m - 2) + 6 * m - 8) + sum;
}

/**
 * Edge offsets, face block and first-triangle offsets and totals (factors assumed valid:
 * `validateAdaptiveFactors`). Throws a limit error past 32-bit vertex or triangle-index counts.
 */
export function adaptiveCounts(layout: TessLayout, base: Level, factors: AdaptiveFactors): AdaptiveCounts {
  const nE = base.numEdges;
  const nF = base.numFaces;
  const edgeOffsets = new Uint32Array(nE + 1);
  let at = 0;
  for (let e = 0; e < nE; e++) {
    edgeOffsets[e] = at;
    if (layout.edgeRank[e]! >= 0) at += factors.edge[e]! - 1;
    if (at > MAX_INDEX) throw new CcError('limit', 'adaptive tessellation has more than 2^32 vertices');
  }
  edgeOffsets[nE] = at;
  at += layout.numUsedVertices;
  const faceBlocks = new Uint32Array(nF + 1);
  const faceTriangles = new Uint32Array(nF + 1);
  let tri = 0;
  for (let f = 0; f < nF; f++) {
    faceBlocks[f] = at;
    faceTriangles[f] = tri;
    if (!layout.faceUsed[f]) continue;
    at += adaptiveFaceInteriorCount(base.faceOffsets[f + 1]! - base.faceOffsets[f]!, factors.face[f]!);
    tri += adaptiveFaceTriangleCount(base, f, factors);
    if (at > MAX_INDEX) throw new CcError('limit', 'adaptive tessellation has more than 2^32 vertices');
    if (3 * tri > MAX_INDEX) throw new CcError('limit', 'adaptive tessellation has more than 2^32 triangle indices');
  }
  faceBlocks[nF] = at;
  faceTriangles[nF] = tri;
  return { edgeOffsets, faceBlocks, faceTriangles, vertices: at, triangles: tri };
}

/** Output vertex and triangle counts (for sizing buffers); validates the factors. */
export function adaptiveOutputSize(layout: TessLayout, base: Level, factors: AdaptiveFactors): { vertices: number; triangles: number } {
  validateAdaptiveFactors(layout, base, factors);
  const c = adaptiveCounts(layout, base, factors);
  return { vertices: c.vertices, triangles: c.triangles };
}

export function tessellateAdaptive(
  plan: Plan,
  base: Level,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  factors: AdaptiveFactors,
): Tessellation {
  const layout = tessLayout(plan, base);
  validateAdaptiveFactors(layout, base, factors);
  const counts = adaptiveCounts(layout, base, factors);
  const { faceUsed, vertexOwner, vertexSlot, edgeOwner } = layout;
  const { edgeOffsets, faceBlocks } = counts;
  const kE = factors.edge;
  const mF = factors.face;
  const nF = base.numFaces;
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  const ev = base.edgeVertices;

  const positions = new Float64Array(3 * counts.vertices);
  const normals = new Float64Array(3 * counts.vertices);
  const triangles = new Uint32Array(3 * counts.triangles);
  const put = sampleWriter(evaluator, positions, normals);
  const edgeBase = layout.numUsedVertices - 1; // + edgeOffset + s
  /** Output index of the point t ∈ [0, k_e] steps along local edge k of the face at o (n corners), from corner k. */
  const along = (o: number, n: number, k: number, t: number): number => {
    const e = fe[o + k]!;
    const K = kE[e]!;
    if (t === 0) return vertexSlot[fv[o + k]!]!;
    if (t === K) return vertexSlot[fv[o + ((k + 1) % n)]!]!;
    return edgeBase + edgeOffsets[e]! + (ev[2 * e] === fv[o + k] ? t : K - t);
  };
  /** Whether local corner (edge) k is the face's first occurrence of that vertex (edge). */
  const firstOf = (arr: Uint32Array, o: number, k: number): boolean => {
    const x = arr[o + k]!;
    for (let q = 0; q < k; q++) if (arr[o + q] === x) return false;
    return true;
  };

  // Scratch: the four outer polylines of the current domain.
  let maxFactor = 2;
  for (let f = 0; f < nF; f++) {
    if (!faceUsed[f]) continue;
    maxFactor = Math.max(maxFactor, mF[f]!);
    for (let k = fo[f]!; k < fo[f + 1]!; k++) maxFactor = Math.max(maxFactor, kE[fe[k]!]!);
  }
  const outer = [0, 1, 2, 3].map(() => new Uint32Array(maxFactor + 1));
  const sides = new Int32Array(4);
  let tri = 0;
  const emit = (a: number, b: number, c: number): void => {
    triangles[tri] = a;
    triangles[tri + 1] = b;
    triangles[tri + 2] = c;
    tri += 3;
  };
  /** Triangles of a domain with factor m, interior block at `ib`, outer polylines in `outer`/`sides`. */
  const emitDomain = (m: number, ib: number): void => {
    const m1 = m - 1;
    const at = (i: number, j: number): number => ib + (i - 1) + (j - 1) * m1;
    for (let j = 1; j < m1; j++) {
      for (let i = 1; i < m1; i++) {
        const a = at(i, j);
        const c = at(i + 1, j + 1);
        emit(a, a + 1, c);
        emit(a, c, c - 1);
      }
    }
    const last = m - 2;
    for (let k = 0; k < 4; k++) {
      const O = outer[k]!;
      const s = sides[k]!;
      const inner = (b: number): number => (k === 0 ? at(b + 1, 1) : k === 1 ? at(m1, b + 1) : k === 2 ? at(m1 - b, m1) : at(1, m1 - b));
      let a = 0;
      let b = 0;
      while (a < s || b < last) {
        if (b === last || (a < s && (a + 1) * m <= (b + 2) * s)) {
          emit(O[a]!, O[a + 1]!, inner(b));
          a++;
        } else {
          emit(O[a]!, inner(b + 1), inner(b));
          b++;
        }
      }
    }
  };

  for (let f = 0; f < nF; f++) {
    if (!faceUsed[f]) continue;
    const o = fo[f]!;
    const n = fo[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    const block = faceBlocks[f]!;
    const m = mF[f]!;
    const m1 = m - 1;
    if (n === 4) {
      // Evaluation: owned corners, owned edges, interior.
      for (let k = 0; k < 4; k++) {
        const v = fv[o + k]!;
        if (vertexOwner[v] === f && firstOf(fv, o, k)) put(vertexSlot[v]!, p0, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0);
      }
      for (let k = 0; k < 4; k++) {
        const e = fe[o + k]!;
        if (edgeOwner[e] !== f || !firstOf(fe, o, k)) continue;
        const K = kE[e]!;
        for (let t = 1; t < K; t++) {
          const index = along(o, 4, k, t);
          if (k === 0) put(index, p0, t / K, 0);
          else if (k === 1) put(index, p0, 1, t / K);
          else if (k === 2) put(index, p0, (K - t) / K, 1);
          else put(index, p0, 0, (K - t) / K);
        }
      }
      if (m === 0) continue; // culled: its owned corners and edge samples only
      for (let j = 1; j < m; j++) for (let i = 1; i < m; i++) put(block + (i - 1) + (j - 1) * m1, p0, i / m, j / m);

      // Connectivity.
      for (let k = 0; k < 4; k++) {
        const s = kE[fe[o + k]!]!;
        sides[k] = s;
        const O = outer[k]!;
        for (let a = 0; a <= s; a++) O[a] = along(o, 4, k, a);
      }
      emitDomain(m, block);
    } else {
      const spokes = block + 1; // + c·(m−1) + j − 1
      const inner = block + 1 + n * m1; // + c·(m−1)² + (i−1) + (j−1)(m−1)
      // Evaluation.
      if (m > 0) put(block, p0, 1, 1); // centre, on sub-face 0
      for (let c = 0; c < n; c++) {
        const ptex = p0 + c;
        const v = fv[o + c]!;
        if (vertexOwner[v] === f && firstOf(fv, o, c)) put(vertexSlot[v]!, ptex, 0, 0);
        const e = fe[o + c]!;
        if (edgeOwner[e] === f && firstOf(fe, o, c)) {
          const K = kE[e]!;
          const h = K / 2;
          const next = p0 + ((c + 1) % n);
          for (let t = 1; t < K; t++) {
            const index = along(o, n, c, t);
            if (t <= h) put(index, ptex, t / h, 0);
            else put(index, next, 0, (K - t) / h);
          }
        }
        if (m === 0) continue; // culled: its owned corners and edge samples only
        for (let j = 1; j < m; j++) put(spokes + c * m1 + (j - 1), ptex, 1, j / m);
        const sub = inner + c * m1 * m1;
        for (let j = 1; j < m; j++) for (let i = 1; i < m; i++) put(sub + (i - 1) + (j - 1) * m1, ptex, i / m, j / m);
      }

      // Connectivity, one sub-face at a time.
      for (let c = 0; m > 0 && c < n; c++) {
        const cp = (c + n - 1) % n;
        const h = kE[fe[o + c]!]! / 2;
        const hp = kE[fe[o + cp]!]! / 2;
        sides[0] = h;
        sides[1] = m;
        sides[2] = m;
        sides[3] = hp;
        const [O0, O1, O2, O3] = outer as [Uint32Array, Uint32Array, Uint32Array, Uint32Array];
        for (let a = 0; a <= h; a++) O0[a] = along(o, n, c, a);
        O1[0] = O0[h]!;
        for (let a = 1; a < m; a++) O1[a] = spokes + c * m1 + (a - 1);
        O1[m] = block;
        O2[0] = block;
        for (let a = 1; a < m; a++) O2[a] = spokes + cp * m1 + (m - a - 1);
        for (let a = 0; a <= hp; a++) O3[a] = along(o, n, cp, hp + a);
        O2[m] = O3[0]!;
        emitDomain(m, inner + c * m1 * m1);
      }
    }
  }
  return { positions, normals, triangles };
}
