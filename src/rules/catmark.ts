/**
 * The Catmull-Clark masks: face, edge and vertex points with their crease cases.
 * E. Catmull, J. Clark, "Recursively generated B-spline surfaces on arbitrary topological
 * meshes", CAD 1978; semisharp creases after DeRose, Kass, Truong, SIGGRAPH 1998.
 * The weights and the way rules combine are those of OpenSubdiv's `Sdc::Scheme<CATMARK>`,
 * which is our reference surface. Everything that subdivides calls this module.
 *
 * A mask is expressed over a vertex's (or edge's) neighbourhood in the *parent* level:
 * a weight on the vertex itself, one on the far end of each incident edge and one on the
 * face point (the already computed child vertex) of each incident face.
 */
import { Rule, creaseEnds, fractionalWeightAtVertex } from './crease.js';

/** Weight of each corner in a face point: the centroid. */
export function faceVertexWeight(faceSize: number): number {
  return 1 / faceSize;
}

/** OpenSubdiv's smooth-triangle edge weight ("triangle subdivision: smooth"), from Hbr. */
const SMOOTH_TRIANGLE_EDGE_WEIGHT = 0.47;

/** An edge point: `vertexWeight` on each end, `faceWeight` on each incident face point. */
export interface EdgeMask {
  vertexWeight: number;
  faceWeight: number;
}

/**
 * Edge point mask. `parentSharpness` is the edge's sharpness; `childRule` the rule of the
 * edge's child vertex (crease when both child edges stay sharp, else smooth or dart).
 * A crease parent whose child is not a crease blends the crease midpoint with the smooth
 * rule by the (fractional) parent sharpness — the semisharp transition.
 * `tri0`/`tri1` say whether the two incident faces are triangles (smooth-triangle option).
 */
export function edgeVertexMask(
  out: EdgeMask,
  parentSharpness: number,
  childRule: Rule,
  faceCount: number,
  smoothTriangles: boolean,
  tri0: boolean,
  tri1: boolean,
): EdgeMask {
  const parentIsCrease = parentSharpness > 0;
  if (parentIsCrease && childRule === Rule.Crease) {
    out.vertexWeight = 0.5;
    out.faceWeight = 0;
    return out;
  }
  // Smooth mask (Catmull-Clark edge point), optionally with the smooth-triangle weights.
  if (smoothTriangles && faceCount === 2 && (tri0 || tri1)) {
    const f0 = tri0 ? SMOOTH_TRIANGLE_EDGE_WEIGHT : 0.25;
    const f1 = tri1 ? SMOOTH_TRIANGLE_EDGE_WEIGHT : 0.25;
    const fw = 0.5 * (f0 + f1);
    out.vertexWeight = 0.5 * (1 - 2 * fw);
    out.faceWeight = fw;
  } else {
    out.vertexWeight = 0.25;
    out.faceWeight = faceCount === 2 ? 0.25 : 0.5 / faceCount;
  }
  if (parentIsCrease) {
    // Crease → smooth transition: blend by the parent sharpness (not clamped, as in OpenSubdiv).
    const p = parentSharpness;
    const c = 1 - p;
    out.vertexWeight = p * 0.5 + c * out.vertexWeight;
    out.faceWeight *= c;
  }
  return out;
}

/** A vertex point: `vertex` on the vertex, `edge[i]` on the far end of incident edge i, `face[i]` on face point i. */
export class VertexMask {
  vertex = 0;
  edge: Float64Array;
  face: Float64Array;
  hasEdgeWeights = false;
  hasFaceWeights = false;
  constructor(maxValence = 16) {
    this.edge = new Float64Array(maxValence);
    this.face = new Float64Array(maxValence);
  }
  /** Make room for `n` incident edges/faces. */
  reserve(n: number): void {
    if (n > this.edge.length) {
      const size = Math.max(n, this.edge.length * 2);
      this.edge = new Float64Array(size);
      this.face = new Float64Array(size);
    }
  }
}

/** Smooth (and dart) vertex: (n−2)/n · v + 1/n² · Σ edge ends + 1/n² · Σ face points. */
export function smoothVertexMask(m: VertexMask, valence: number): void {
  m.reserve(valence);
  const w = 1 / (valence * valence);
  m.vertex = (valence - 2) / valence;
  for (let i = 0; i < valence; i++) {
    m.edge[i] = w;
    m.face[i] = w;
  }
  m.hasEdgeWeights = true;
  m.hasFaceWeights = true;
}

/** Crease vertex: 3/4 · v + 1/8 · each of the two crease edges' far ends. */
export function creaseVertexMask(m: VertexMask, edgeCount: number, end0: number, end1: number): void {
  m.reserve(edgeCount);
  m.vertex = 0.75;
  m.edge.fill(0, 0, edgeCount);
  m.edge[end0] = 0.125;
  m.edge[end1] = 0.125;
  m.hasEdgeWeights = true;
  m.hasFaceWeights = false;
}

/** Corner vertex: stays where it is. */
export function cornerVertexMask(m: VertexMask): void {
  m.vertex = 1;
  m.hasEdgeWeights = false;
  m.hasFaceWeights = false;
}

/** Scratch for `vertexVertexMask`; one per caller, reused across vertices. */
export class VertexMaskScratch {
  child = new VertexMask();
  ends = new Int32Array(2);
}

function assignByRule(
  m: VertexMask,
  rule: Rule,
  edgeCount: number,
  faceCount: number,
  edgeSharpness: ArrayLike<number>,
  ends: Int32Array,
): void {
  if (rule === Rule.Smooth || rule === Rule.Dart) {
    smoothVertexMask(m, faceCount);
  } else if (rule === Rule.Crease) {
    creaseEnds(edgeSharpness, edgeCount, ends);
    creaseVertexMask(m, edgeCount, ends[0]!, ends[1]!);
  } else {
    cornerVertexMask(m);
  }
}

/**
 * Vertex point mask with rule transitions. `parentRule`/`childRule` are the vertex's rule
 * before and after this step; where they differ (a semisharp feature decays) the result is
 * w · (parent mask) + (1 − w) · (child mask) with w the fractional weight of the decaying
 * features. `parentEdgeSharpness[i]`/`childEdgeSharpness[i]` belong to incident edge i.
 */
export function vertexVertexMask(
  m: VertexMask,
  scratch: VertexMaskScratch,
  edgeCount: number,
  faceCount: number,
  parentRule: Rule,
  childRule: Rule,
  parentVertexSharpness: number,
  childVertexSharpness: number,
  parentEdgeSharpness: ArrayLike<number>,
  childEdgeSharpness: ArrayLike<number>,
  chaikin: boolean,
): void {
  if (parentRule === Rule.Smooth || parentRule === Rule.Dart) {
    smoothVertexMask(m, faceCount);
    return;
  }
  assignByRule(m, parentRule, edgeCount, faceCount, parentEdgeSharpness, scratch.ends);
  if (childRule === parentRule) return;

  const c = scratch.child;
  assignByRule(c, childRule, edgeCount, faceCount, childEdgeSharpness, scratch.ends);
  const pw = fractionalWeightAtVertex(
    chaikin,
    parentVertexSharpness,
    childVertexSharpness,
    parentEdgeSharpness,
    childEdgeSharpness,
    edgeCount,
  );
  const cw = 1 - pw;
  m.vertex = pw * m.vertex + cw * c.vertex;
  if (c.hasEdgeWeights) {
    m.reserve(edgeCount);
    if (!m.hasEdgeWeights) {
      for (let i = 0; i < edgeCount; i++) m.edge[i] = cw * c.edge[i]!;
      m.hasEdgeWeights = true;
    } else {
      for (let i = 0; i < edgeCount; i++) m.edge[i] = pw * m.edge[i]! + cw * c.edge[i]!;
    }
  }
  if (c.hasFaceWeights) {
    m.reserve(faceCount);
    if (!m.hasFaceWeights) {
      for (let i = 0; i < faceCount; i++) m.face[i] = cw * c.face[i]!;
      m.hasFaceWeights = true;
    } else {
      for (let i = 0; i < faceCount; i++) m.face[i] = pw * m.face[i]! + cw * c.face[i]!;
    }
  }
}

/**
 * Limit position mask of a vertex (where the limit surface passes through it), by rule:
 * smooth and dart — the Catmull-Clark limit stencil (Halstead, Kass, DeRose, SIGGRAPH 1993),
 * `face[i]` applying to the vertex *opposite* v in its i-th (quad) face; crease — 2/3 · v +
 * 1/6 · each crease end; corner — v. Valence 2 smooth vertices are treated as corners, as
 * OpenSubdiv does.
 */
export function limitVertexMask(
  m: VertexMask,
  rule: Rule,
  edgeCount: number,
  faceCount: number,
  edgeSharpness: ArrayLike<number>,
  ends: Int32Array,
): void {
  if (rule === Rule.Smooth || rule === Rule.Dart) {
    const n = faceCount;
    if (n === 2) {
      cornerVertexMask(m);
      return;
    }
    m.reserve(n);
    const f = n === 4 ? 1 / 36 : 1 / (n * (n + 5));
    const e = n === 4 ? 1 / 9 : 4 * f;
    m.vertex = n === 4 ? 4 / 9 : 1 - n * (e + f);
    for (let i = 0; i < n; i++) {
      m.edge[i] = e;
      m.face[i] = f;
    }
    m.hasEdgeWeights = true;
    m.hasFaceWeights = true;
  } else if (rule === Rule.Crease) {
    creaseEnds(edgeSharpness, edgeCount, ends);
    m.reserve(edgeCount);
    m.vertex = 2 / 3;
    m.edge.fill(0, 0, edgeCount);
    m.edge[ends[0]!] = 1 / 6;
    m.edge[ends[1]!] = 1 / 6;
    m.hasEdgeWeights = true;
    m.hasFaceWeights = false;
  } else {
    cornerVertexMask(m);
  }
}
