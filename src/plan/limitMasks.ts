/**
 * Limit masks of one vertex of a level as explicit weights over that level's vertices: the
 * limit position (rules/catmark.ts `limitVertexMask`) and, for smooth ordered vertices, the
 * two Catmull-Clark limit tangents. Shared by the CPU evaluator (eval/limit.ts) and the
 * descent compiled for the GPU (plan/descent.ts), so that both use the same weights.
 */
import { VertexMask, limitVertexMask } from '../rules/catmark.js';
import type { Rule } from '../rules/crease.js';
import type { Level } from '../topology/level.js';
import { farEnd } from '../refine/masks.js';

/** Weights over vertices of a level (parallel arrays; a vertex may repeat). */
export interface VertexWeights {
  vertices: number[];
  weights: number[];
}

/**
 * Whether the limit mask of v is exact at this level: a smooth vertex (valence ≥ 3, quads,
 * no sharp edge — its 1-ring then refines by the smooth rules alone), or an infinitely sharp
 * corner. Everything else is refined to the finest level instead.
 */
export function limitIsExact(lv: Level, v: number): boolean {
  const rule = lv.vertexRule[v]!;
  const e0 = lv.vertexEdgeOffsets[v]!;
  const e1 = lv.vertexEdgeOffsets[v + 1]!;
  // Corners and creases are exact too, but their one-sided tangents are not worth the code:
  // only a corner that is infinitely sharp itself takes the short cut.
  if (rule === 8) return lv.vertexSharpness[v]! >= 10;
  if (rule !== 1 || lv.vertexNonManifold[v]) return false;
  const f0 = lv.vertexFaceOffsets[v]!;
  const f1 = lv.vertexFaceOffsets[v + 1]!;
  if (f1 - f0 < 3 || e1 - e0 !== f1 - f0) return false;
  for (let k = e0; k < e1; k++) if (lv.edgeSharpness[lv.vertexEdges[k]!]! > 0) return false;
  for (let k = f0; k < f1; k++) {
    const f = lv.vertexFaces[k]!;
    if (lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! !== 4) return false;
  }
  return true;
}

/** The vertex opposite v in v's i-th (quad) face. */
function oppositeCorner(lv: Level, v: number, i: number): number {
  const f0 = lv.vertexFaceOffsets[v]!;
  const f = lv.vertexFaces[f0 + i]!;
  return lv.faceVertices[lv.faceOffsets[f]! + ((lv.vertexFaceCorner[f0 + i]! + 2) & 3)]!;
}

const scratchMask = new VertexMask();
const scratchEnds = new Int32Array(2);
let scratchSharp = new Float32Array(64);

/** Limit position of v (exact, by its rule's limit mask) as weights over the level's vertices. */
export function limitPositionWeights(lv: Level, v: number): VertexWeights {
  const e0 = lv.vertexEdgeOffsets[v]!;
  const eCount = lv.vertexEdgeOffsets[v + 1]! - e0;
  const fCount = lv.vertexFaceOffsets[v + 1]! - lv.vertexFaceOffsets[v]!;
  if (eCount > scratchSharp.length) scratchSharp = new Float32Array(2 * eCount);
  for (let i = 0; i < eCount; i++) scratchSharp[i] = lv.edgeSharpness[lv.vertexEdges[e0 + i]!]!;
  const m = scratchMask;
  limitVertexMask(m, lv.vertexRule[v]! as Rule, eCount, fCount, scratchSharp, scratchEnds);
  const out: VertexWeights = { vertices: [v], weights: [m.vertex] };
  if (m.hasEdgeWeights) {
    for (let i = 0; i < eCount; i++) {
      out.vertices.push(farEnd(lv, v, e0 + i));
      out.weights.push(m.edge[i]!);
    }
  }
  if (m.hasFaceWeights) {
    for (let i = 0; i < fCount; i++) {
      out.vertices.push(oppositeCorner(lv, v, i));
      out.weights.push(m.face[i]!);
    }
  }
  return out;
}

/**
 * The two limit tangent masks of a smooth, rotationally ordered vertex (as OpenSubdiv's
 * Catmull-Clark tangent masks); their cross product is the limit normal. Null where they do
 * not apply (not ordered, not smooth/dart, valence < 3, or edges ≠ faces).
 */
export function limitTangentWeights(lv: Level, v: number): [VertexWeights, VertexWeights] | null {
  const rule = lv.vertexRule[v]!;
  if (!lv.vertexOrdered[v] || (rule !== 1 && rule !== 2)) return null;
  const e0 = lv.vertexEdgeOffsets[v]!;
  const f0 = lv.vertexFaceOffsets[v]!;
  const n = lv.vertexFaceOffsets[v + 1]! - f0;
  if (n < 3 || lv.vertexEdgeOffsets[v + 1]! - e0 !== n) return null;
  const t1: VertexWeights = { vertices: [], weights: [] };
  const t2: VertexWeights = { vertices: [], weights: [] };
  const theta = (2 * Math.PI) / n;
  const lambda = 5 / 16 + (Math.cos(theta) + Math.cos(theta / 2) * Math.sqrt(2 * (9 + Math.cos(theta)))) / 16;
  const faceScale = 1 / (4 * lambda - 1);
  for (let i = 0; i < n; i++) {
    const far = farEnd(lv, v, e0 + i);
    const opp = oppositeCorner(lv, v, i);
    t1.vertices.push(far, opp);
    t1.weights.push(4 * Math.cos(i * theta), faceScale * (Math.cos(i * theta) + Math.cos((i + 1) * theta)));
    t2.vertices.push(far, opp);
    t2.weights.push(4 * Math.cos((i - 1) * theta), faceScale * (Math.cos((i - 1) * theta) + Math.cos(i * theta)));
  }
  return [t1, t2];
}

/** Σ weights × P[vertex] (3 components) into out[at..at+2]. */
export function applyWeights(w: VertexWeights, P: Float64Array, out: Float64Array | number[], at: number): void {
  let x = 0;
  let y = 0;
  let z = 0;
  for (let i = 0; i < w.vertices.length; i++) {
    const b = 3 * w.vertices[i]!;
    const c = w.weights[i]!;
    x += c * P[b]!;
    y += c * P[b + 1]!;
    z += c * P[b + 2]!;
  }
  out[at] = x;
  out[at + 1] = y;
  out[at + 2] = z;
}

/** The level whose chords give a sharp corner's tangents: OpenSubdiv's isolation level (10) as the conformance harness runs it. */
export const SHARP_CORNER_LEVEL = 10;
/** Chord refinement steps (refinedCornerChords) at a sharp corner of a local level at absolute level `absLevel`. */
export const chordStepsAt = (absLevel: number): number => Math.max(0, SHARP_CORNER_LEVEL - absLevel);

/**
 * The one-sided limit tangents of face `face` at its corner `k` (vertex v): the tangent
 * along the face's edge from v to corner k + 1 and along its edge from v to corner k − 1,
 * as weights over the level's vertices; cross(next, prev) is the face's limit normal at v,
 * oriented as ∂u × ∂v of the face's ptex coordinates. The cases are those of OpenSubdiv's
 * Gregory end caps (Far GregoryConverter, the corner points P, Ep, Em), whose normal at the
 * vertex EvaluateBasis gives:
 * - smooth or dart vertex, valence ≥ 3: the Catmull-Clark tangent masks, rotated onto the
 *   two edges (the same directions as limitTangentWeights);
 * - crease vertex (two sharp edges, or a boundary): within the face's sector between the sharp
 *   edges (k faces), cos(jπ/k) times the crease tangent plus sin(jπ/k) times the interior
 *   tangent across it (Biermann et al.'s masks) along the sector's edge j;
 * - sharp corner (corner rule, non-manifold): the chords along the face's edges, which the
 *   crease curves leave at the vertex (exact along infinitely sharp edges);
 * - null where OpenSubdiv's own tangents are parallel or zero (its du × dv vanishes): interior
 *   valence 2, and a crease sector of one face (a smooth boundary corner).
 */
export function oneSidedTangentWeights(lv: Level, face: number, k: number, chordSteps = 0): [VertexWeights, VertexWeights] | null {
  const o = lv.faceOffsets[face]!;
  const nCorners = lv.faceOffsets[face + 1]! - o;
  const v = lv.faceVertices[o + k]!;
  const nextEdge = lv.faceEdges[o + k]!;
  const prevEdge = lv.faceEdges[o + ((k + nCorners - 1) % nCorners)]!;
  const chords = (): [VertexWeights, VertexWeights] => [
    { vertices: [v, lv.faceVertices[o + ((k + 1) % nCorners)]!], weights: [-1, 1] },
    { vertices: [v, lv.faceVertices[o + ((k + nCorners - 1) % nCorners)]!], weights: [-1, 1] },
  ];
  const rule = lv.vertexRule[v]!;
  if (rule === 8 && chordSteps > 0 && !lv.vertexNonManifold[v] && lv.vertexOrdered[v]) {
    const refined = refinedCornerChords(lv, face, k, chordSteps);
    if (refined) return refined;
  }
  if (rule === 8 || lv.vertexNonManifold[v] || !lv.vertexOrdered[v]) return rule === 8 || lv.vertexNonManifold[v] ? chords() : null;
  const e0 = lv.vertexEdgeOffsets[v]!;
  const m = lv.vertexEdgeOffsets[v + 1]! - e0;
  const f0 = lv.vertexFaceOffsets[v]!;
  const nf = lv.vertexFaceOffsets[v + 1]! - f0;
  // Positions of the face's two edges in v's rotational order (a valence-2 vertex has both
  // edges in both of its faces: take the face's own position i, between edges i and i + 1).
  let i = -1;
  for (let j = 0; j < nf; j++) if (lv.vertexFaces[f0 + j] === face && lv.vertexFaceCorner[f0 + j] === k) i = j;
  if (i < 0) return null;
  const ea = i;
  const eb = (i + 1) % m;
  const aIsNext = lv.vertexEdges[e0 + ea] === nextEdge && lv.vertexEdges[e0 + eb] === prevEdge;
  const aIsPrev = lv.vertexEdges[e0 + ea] === prevEdge && lv.vertexEdges[e0 + eb] === nextEdge;
  if (!aIsNext && !aIsPrev) return null;
  const isQuad = (f: number) => lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! === 4;
  for (let j = 0; j < nf; j++) if (!isQuad(lv.vertexFaces[f0 + j]!)) return null;
  const order = (a: VertexWeights, b: VertexWeights): [VertexWeights, VertexWeights] => (aIsNext ? [a, b] : [b, a]);
  if (rule === 1 || rule === 2) {
    if (m !== nf || nf < 3) return null;
    const n = nf;
    const theta = (2 * Math.PI) / n;
    const lambda = 5 / 16 + (Math.cos(theta) + Math.cos(theta / 2) * Math.sqrt(2 * (9 + Math.cos(theta)))) / 16;
    const faceScale = 1 / (4 * lambda - 1);
    const along = (j: number): VertexWeights => {
      const w: VertexWeights = { vertices: [], weights: [] };
      for (let q = 0; q < n; q++) {
        w.vertices.push(farEnd(lv, v, e0 + q), oppositeCorner(lv, v, q));
        w.weights.push(4 * Math.cos((q - j) * theta), faceScale * (Math.cos((q - j) * theta) + Math.cos((q + 1 - j) * theta)));
      }
      return w;
    };
    return order(along(ea), along(eb));
  }
  // Crease: the sector of face i between v's sharp edges.
  const sharp = (j: number) => lv.edgeSharpness[lv.vertexEdges[e0 + (((j % m) + m) % m)]!]! > 0;
  const boundary = m === nf + 1;
  let s = i; // first edge of the sector
  for (let c = 0; c < m && !sharp(s); c++) s = boundary ? s - 1 : (s - 1 + m) % m;
  let t = (i + 1) % m; // last edge
  for (let c = 0; c < m && !sharp(t); c++) t = boundary ? t + 1 : (t + 1) % m;
  if (!sharp(s) || !sharp(t) || s < 0 || t >= m) return null;
  const kf = (t - s + m) % m || m; // faces of the sector
  if (kf < 2) return null;
  const edge = (j: number) => farEnd(lv, v, e0 + ((s + j) % m));
  const sectorFace = (j: number) => oppositeCorner(lv, v, (s + j) % m);
  const theta = Math.PI / kf;
  const c = Math.cos(theta);
  const div = 1 / (3 * kf + c);
  const interior: VertexWeights = {
    vertices: [v, edge(0), edge(kf), sectorFace(0)],
    weights: [
      (-4 * Math.sin(theta) * div) / 3,
      (-((1 + 2 * c) * Math.sqrt(1 + c)) * div) / Math.sqrt(1 - c) / 3,
      (-((1 + 2 * c) * Math.sqrt(1 + c)) * div) / Math.sqrt(1 - c) / 3,
      (Math.sin(theta) * div) / 3,
    ],
  };
  for (let j = 1; j < kf; j++) {
    interior.vertices.push(edge(j), sectorFace(j));
    interior.weights.push((4 * Math.sin(theta * j) * div) / 3, ((Math.sin(theta * j) + Math.sin(theta * (j + 1))) * div) / 3);
  }
  const along = (j: number): VertexWeights => {
    const w: VertexWeights = { vertices: [edge(0), edge(kf)], weights: [Math.cos(j * theta) / 6, -Math.cos(j * theta) / 6] };
    const sj = Math.sin(j * theta);
    if (sj !== 0)
      for (let q = 0; q < interior.vertices.length; q++) {
        w.vertices.push(interior.vertices[q]!);
        w.weights.push(sj * interior.weights[q]!);
      }
    return w;
  };
  const ja = (ea - s + m) % m;
  return order(along(ja), along(ja + 1));
}

/**
 * Whether a sample exactly on corner k of `face` may take the short cut at this level: the
 * limit point of its vertex is exact here (limitIsExact) and so are its one-sided tangents —
 * a smooth vertex, or a sharp corner whose two edges in this face are infinitely sharp (the
 * chords along such edges are the limit tangents at every level). Elsewhere the sample
 * descends to the finest level.
 */
export function cornerIsExact(lv: Level, face: number, k: number): boolean {
  const o = lv.faceOffsets[face]!;
  const n = lv.faceOffsets[face + 1]! - o;
  const v = lv.faceVertices[o + k]!;
  if (!limitIsExact(lv, v)) return false;
  if (lv.vertexRule[v] !== 8) return true;
  return lv.edgeSharpness[lv.faceEdges[o + k]!]! >= 10 && lv.edgeSharpness[lv.faceEdges[o + ((k + n - 1) % n)]!]! >= 10;
}

/**
 * The chords of face `face` at its sharp corner k (a corner-rule vertex, which stays fixed)
 * to its neighbours along the face's edges, `steps` levels further down: OpenSubdiv's
 * Gregory end caps take a sharp corner's tangents from these chords at the isolation level
 * (10), where the plan's innermost cells are coarser. The vertex's one-ring refines by itself
 * (offsets from the fixed vertex): face points f_i = (e_i + o_i + e_{i+1}) / 4, edge points
 * e_i / 2 on sharp edges and (e_i + f_{i−1} + f_i) / 4 on smooth ones, and f_i is the next
 * o_i. Null where the ring is not a fan of quads.
 */
function refinedCornerChords(lv: Level, face: number, k: number, steps: number): [VertexWeights, VertexWeights] | null {
  const o = lv.faceOffsets[face]!;
  const v = lv.faceVertices[o + k]!;
  const e0 = lv.vertexEdgeOffsets[v]!;
  const m = lv.vertexEdgeOffsets[v + 1]! - e0;
  const f0 = lv.vertexFaceOffsets[v]!;
  const nf = lv.vertexFaceOffsets[v + 1]! - f0;
  const boundary = m === nf + 1;
  if (!boundary && m !== nf) return null;
  let i = -1;
  for (let j = 0; j < nf; j++) {
    const f = lv.vertexFaces[f0 + j]!;
    if (lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! !== 4) return null;
    if (f === face && lv.vertexFaceCorner[f0 + j] === k) i = j;
  }
  if (i < 0) return null;
  // Ring vertices: v, e_0..e_{m−1}, o_0..o_{nf−1}; each point a weight row over them.
  const size = 1 + m + nf;
  const ringVertex = [v];
  for (let j = 0; j < m; j++) ringVertex.push(farEnd(lv, v, e0 + j));
  for (let j = 0; j < nf; j++) ringVertex.push(oppositeCorner(lv, v, j));
  const unit = (q: number) => {
    const r = new Float64Array(size);
    r[q] = 1;
    return r;
  };
  let E = Array.from({ length: m }, (_, j) => unit(1 + j));
  let O = Array.from({ length: nf }, (_, j) => unit(1 + m + j));
  const V = unit(0);
  const sharpEdge = (j: number) => lv.edgeSharpness[lv.vertexEdges[e0 + j]!]! > 0;
  const mix = (terms: Float64Array[], w: number) => {
    const r = new Float64Array(size);
    for (const t of terms) for (let q = 0; q < size; q++) r[q]! += w * t[q]!;
    return r;
  };
  for (let step = 0; step < steps; step++) {
    const F = O.map((oj, j) => mix([V, E[j]!, oj, E[(j + 1) % m]!], 0.25));
    E = E.map((ej, j) => {
      const prev = boundary ? j - 1 : (j - 1 + nf) % nf;
      const next = j; // face j lies between edges j and j + 1
      if (sharpEdge(j) || (boundary && (j === 0 || j === m - 1))) return mix([V, ej], 0.5);
      return mix([V, ej, F[prev]!, F[next]!], 0.25);
    });
    O = F;
  }
  const nextEdge = lv.faceEdges[o + k]!;
  const ea = i;
  const eb = (i + 1) % m;
  const aIsNext = lv.vertexEdges[e0 + ea] === nextEdge;
  const chord = (row: Float64Array): VertexWeights => {
    const w: VertexWeights = { vertices: [], weights: [] };
    for (let q = 0; q < size; q++) {
      const c = row[q]! - (q === 0 ? 1 : 0);
      if (c !== 0) {
        w.vertices.push(ringVertex[q]!);
        w.weights.push(c);
      }
    }
    return w;
  };
  const a = chord(E[ea]!);
  const b = chord(E[eb]!);
  return aIsNext ? [a, b] : [b, a];
}
