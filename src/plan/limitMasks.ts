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
