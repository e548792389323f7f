/**
 * OpenSubdiv's Gregory end cap of an innermost cell, built and evaluated on the CPU: the 20
 * control points of the cubic Gregory patch of a quad of the finest level from its corners'
 * 1-rings, and the patch's position and derivatives at (s, t).
 *
 * OpenSubdiv (isolation level 10, ENDCAP_GREGORY_BASIS, as the conformance harness runs it)
 * covers the cells touching an irregular vertex at that level with this patch; evaluating the
 * same patch here makes our innermost cells its surface to rounding. The construction follows
 * Far's GregoryConverter (far/catmarkPatchBuilder.cpp: the corner point P, the edge points
 * Ep, Em from CatmarkLimits' point weights, the face points Fp, Fm) with its corner spans
 * from far/patchBuilder.cpp; the basis is EvalBasisGregory (far/patchBasis.cpp), with the
 * derivatives of the Bézier patch the (s, t) picks (OpenSubdiv's default, not the rational
 * derivative). Control points are labelled as in Loop, Schaefer, Ni, Castaño, "Approximating
 * subdivision surfaces with Gregory patches for hardware tessellation" (SIGGRAPH Asia 2009).
 * Our own code; the formulas are restated, not copied.
 *
 * Point layout (5 per corner c, corner c of the face at ptex corner c of the cell):
 * G[15c + 3i + x] for i = 0 P, 1 Ep (toward corner c + 1), 2 Em (toward c − 1), 3 Fp, 4 Fm.
 */
import { isInfinite } from '../rules/crease.js';
import type { Level } from '../topology/level.js';

/** Per-corner data of the cell (GregoryConverter's CornerTopology). */
interface GregoryCorner {
  v: number;
  /** 1-ring in OpenSubdiv's order: per face of the span, its leading edge's far end then its opposite corner; a span's last trailing edge's far end closes it. */
  ring: number[];
  numFaces: number;
  faceInRing: number;
  boundary: boolean;
  sharp: boolean;
  regular: boolean;
  cosFaceAngle: number;
}

const RULE_DART = 2;
const RULE_CORNER = 8;

/** The edge from corner kk of face f to corner kk + 1 (its leading edge at that corner) and to kk − 1 (trailing). */
function leadingEdge(lv: Level, f: number, kk: number): number {
  return lv.faceEdges[lv.faceOffsets[f]! + kk]!;
}
function trailingEdge(lv: Level, f: number, kk: number): number {
  return lv.faceEdges[lv.faceOffsets[f]! + ((kk + 3) & 3)]!;
}
function cornerVertex(lv: Level, f: number, kk: number): number {
  return lv.faceVertices[lv.faceOffsets[f]! + (kk & 3)]!;
}

/**
 * Corner k of quad `face`: its span of faces between singular edges (boundaries and, unless
 * the vertex is a dart, infinitely sharp edges; the whole fan where there are none) and the
 * flags GregoryConverter reads. Null where the neighbourhood is not a manifold fan of quads.
 */
function gregoryCorner(lv: Level, face: number, k: number): GregoryCorner | null {
  const v = cornerVertex(lv, face, k);
  const f0 = lv.vertexFaceOffsets[v]!;
  const nf = lv.vertexFaceOffsets[v + 1]! - f0;
  for (let j = 0; j < nf; j++) {
    const f = lv.vertexFaces[f0 + j]!;
    if (lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! !== 4) return null;
  }
  const rule = lv.vertexRule[v]!;
  const singular = (e: number) =>
    lv.edgeFaceOffsets[e + 1]! - lv.edgeFaceOffsets[e]! < 2 || (rule !== RULE_DART && isInfinite(lv.edgeSharpness[e]!));
  // The (face, corner) of v across edge e from (f, kk), on the side where e is `side`'s edge.
  const across = (e: number, f: number, kk: number, trailing: boolean): [number, number] | null => {
    for (let j = 0; j < nf; j++) {
      const g = lv.vertexFaces[f0 + j]!;
      const kg = lv.vertexFaceCorner[f0 + j]!;
      if (g === f && kg === kk) continue;
      if ((trailing ? trailingEdge(lv, g, kg) : leadingEdge(lv, g, kg)) === e) return [g, kg];
    }
    return null;
  };
  // Back across leading edges to the span's first face (patchBuilder's identifyManifoldCornerSpan).
  let cur: [number, number] = [face, k];
  let faceInRing = 0;
  let periodic = false;
  for (let c = 0; c < nf; c++) {
    const e = leadingEdge(lv, cur[0], cur[1]);
    if (singular(e)) break;
    const g = across(e, cur[0], cur[1], true);
    if (!g) break;
    if (g[0] === face && g[1] === k) {
      periodic = true;
      break;
    }
    cur = g;
    faceInRing++;
  }
  if (periodic) {
    cur = [face, k];
    faceInRing = 0;
  }
  const start = cur;
  const faces: [number, number][] = [start];
  for (let c = 1; c < nf; c++) {
    const e = trailingEdge(lv, cur[0], cur[1]);
    if (!periodic && singular(e)) break;
    const g = across(e, cur[0], cur[1], false);
    if (!g || (g[0] === start[0] && g[1] === start[1])) break;
    faces.push(g);
    cur = g;
  }
  const ring: number[] = [];
  for (const [f, kk] of faces) ring.push(cornerVertex(lv, f, kk + 1), cornerVertex(lv, f, kk + 2));
  const boundary = !periodic;
  if (boundary) ring.push(cornerVertex(lv, cur[0], cur[1] + 3));
  const numFaces = faces.length;
  // Sharp: a corner-rule vertex (infinitely sharp, or three or more infinitely sharp edges; a
  // non-manifold vertex OpenSubdiv sharpens).
  const sharp = rule === RULE_CORNER;
  const regular = numFaces << (boundary ? 1 : 0) === 4 && !sharp;
  const cosFaceAngle = regular ? 0 : Math.cos((boundary ? Math.PI : 2 * Math.PI) / numFaces);
  return { v, ring, numFaces, faceInRing, boundary, sharp, regular, cosFaceAngle };
}

/** OpenSubdiv's tangent scale of an interior vertex of valence n (CatmarkLimits computeCoefficient: 16 / (n (c + 5 + √((c + 9)(c + 1)))), c = cos 2π/n; 0 below 3). */
function tangentCoefficient(n: number): number {
  if (n < 3) return 0;
  const c = Math.cos((2 * Math.PI) / n);
  return 16 / (n * (c + 5 + Math.sqrt((c + 9) * (c + 1))));
}

/** out[at..] += w · P[vertex]. */
function add(out: Float64Array, at: number, P: Float64Array, vertex: number, w: number): void {
  out[at]! += w * P[3 * vertex]!;
  out[at + 1]! += w * P[3 * vertex + 1]!;
  out[at + 2]! += w * P[3 * vertex + 2]!;
}

/** P, Ep, Em of corner c (GregoryConverter's assignRegularEdgePoints / computeIrregularEdgePoints) into G. */
function edgePoints(lv: Level, P: Float64Array, face: number, c: number, q: GregoryCorner, G: Float64Array): void {
  const p = 15 * c;
  const ep = p + 3;
  const em = p + 6;
  G.fill(0, p, p + 9);
  const { v, ring } = q;
  if (q.sharp) {
    // The face's chords ("approximating these for now", as OpenSubdiv says).
    add(G, p, P, v, 1);
    add(G, ep, P, v, 2 / 3);
    add(G, ep, P, cornerVertex(lv, face, c + 1), 1 / 3);
    add(G, em, P, v, 2 / 3);
    add(G, em, P, cornerVertex(lv, face, c + 3), 1 / 3);
    return;
  }
  if (!q.boundary) {
    // Interior: the limit point; Ep, Em = P + tanCoeff · the ring's cosine-weighted tangent
    // rotated onto edge j (Ep) or j + 1 (Em): edge m weighs 2c(m−j−1) + 4c(m−j) + 2c(m−j+1),
    // face m weighs c(m−j) + c(m−j+1).
    const n = q.numFaces;
    const pc = 1 / (n * (n + 5));
    add(G, p, P, v, n / (n + 5));
    for (let m = 0; m < n; m++) {
      add(G, p, P, ring[2 * m]!, 4 * pc);
      add(G, p, P, ring[2 * m + 1]!, pc);
    }
    for (let i = 0; i < 3; i++) G[ep + i] = G[em + i] = G[p + i]!;
    const tanCoeff = (tangentCoefficient(n) * 0.5) / (n + 5);
    const theta = (2 * Math.PI) / n;
    for (const [at, j] of [
      [ep, q.faceInRing],
      [em, q.faceInRing + 1],
    ] as const) {
      const cs = (m: number) => Math.cos(theta * (m - j));
      for (let m = 0; m < n; m++) {
        add(G, at, P, ring[2 * m]!, tanCoeff * (2 * cs(m - 1) + 4 * cs(m) + 2 * cs(m + 1)));
        add(G, at, P, ring[2 * m + 1]!, tanCoeff * (cs(m) + cs(m + 1)));
      }
    }
    return;
  }
  // A span ending in singular edges (boundary or crease, k faces): CatmarkLimits'
  // boundary point weights; an edge point on a singular edge is 2/3 v + 1/3 its far end.
  const k = q.numFaces;
  const last = ring[2 * k]!;
  add(G, p, P, v, 2 / 3);
  add(G, p, P, ring[0]!, 1 / 6);
  add(G, p, P, last, 1 / 6);
  const theta = Math.PI / k;
  const cos = Math.cos(theta);
  const sin = Math.sin(theta);
  const div = 1 / (3 * k + cos);
  const alpha0k = (-((1 + 2 * cos) * Math.sqrt(1 + cos)) * div) / Math.sqrt(1 - cos);
  const interiorTangent = (at: number, scale: number) => {
    add(G, at, P, v, (scale * (-4 * sin * div)) / 3);
    add(G, at, P, ring[0]!, (scale * alpha0k) / 3);
    add(G, at, P, last, (scale * alpha0k) / 3);
    for (let i = 0; i < k; i++) {
      if (i > 0) add(G, at, P, ring[2 * i]!, (scale * 4 * Math.sin(theta * i) * div) / 3);
      add(G, at, P, ring[2 * i + 1]!, (scale * (Math.sin(theta * i) + Math.sin(theta * (i + 1))) * div) / 3);
    }
  };
  for (const [at, onSingular, far, j] of [
    [ep, q.faceInRing === 0, ring[0]!, q.faceInRing],
    [em, q.faceInRing === k - 1, last, q.faceInRing + 1],
  ] as const) {
    if (onSingular) {
      add(G, at, P, v, 2 / 3);
      add(G, at, P, far, 1 / 3);
      continue;
    }
    for (let i = 0; i < 3; i++) G[at + i] = G[p + i]!;
    interiorTangent(at, Math.sin(theta * j));
    add(G, at, P, ring[0]!, Math.cos(theta * j) / 6);
    add(G, at, P, last, -Math.cos(theta * j) / 6);
  }
}

/**
 * The 20 control points of OpenSubdiv's Gregory end cap of quad `face` of level `lv`
 * (positions P, x, y, z per vertex) into G (60 numbers, layout in the file comment). False
 * where a corner's neighbourhood is not a manifold fan of quads (G is then unset).
 */
export function gregoryPatchPoints(lv: Level, P: Float64Array, face: number, G: Float64Array): boolean {
  if (lv.faceOffsets[face + 1]! - lv.faceOffsets[face]! !== 4) return false;
  const corners: GregoryCorner[] = [];
  for (let c = 0; c < 4; c++) {
    const q = gregoryCorner(lv, face, c);
    if (!q) return false;
    corners.push(q);
  }
  for (let c = 0; c < 4; c++) edgePoints(lv, P, face, c, corners[c]!, G);
  for (let c = 0; c < 4; c++) {
    const q = corners[c]!;
    const next = (c + 1) & 3;
    const prev = (c + 3) & 3;
    // Which face points are the regular (Bézier) ones and which are copied across a singular edge.
    let fpRegular = q.regular && corners[next]!.regular;
    let fmRegular = q.regular && corners[prev]!.regular;
    let fpCopied = false;
    let fmCopied = false;
    if (q.boundary) {
      if (q.numFaces > 1) {
        if (q.faceInRing === 0) {
          fpRegular = fmRegular;
          fpCopied = !fpRegular;
        }
        if (q.faceInRing === q.numFaces - 1) {
          fmRegular = fpRegular;
          fmCopied = !fmRegular;
        }
      } else {
        fpRegular = fmRegular = true;
      }
    }
    const fp = 15 * c + 9;
    const fm = 15 * c + 12;
    const regularFacePoint = (at: number) => {
      G.fill(0, at, at + 3);
      add(G, at, P, cornerVertex(lv, face, c), 4 / 9);
      add(G, at, P, cornerVertex(lv, face, prev), 2 / 9);
      add(G, at, P, cornerVertex(lv, face, next), 2 / 9);
      add(G, at, P, cornerVertex(lv, face, c + 2), 1 / 9);
    };
    if (fpRegular) regularFacePoint(fp);
    if (fmRegular) regularFacePoint(fm);
    // computeIrregularFacePoint: cos(far)/3 P + (3 − 2 cos(near) − cos(far))/3 e_near +
    // 2 cos(near)/3 e_far ± R, R from the two pairs of ring points beside the interior edge.
    const valence = q.numFaces + (q.boundary ? 1 : 0);
    const irregular = (at: number, iEdge: number, far: number, eNear: number, eFar: number, sign: number) => {
      const cosNear = q.cosFaceAngle;
      const cosFar = corners[far]!.cosFaceAngle;
      const wP = cosFar / 3;
      const wNear = (3 - 2 * cosNear - cosFar) / 3;
      const wFar = (2 * cosNear) / 3;
      for (let i = 0; i < 3; i++) G[at + i] = wP * G[15 * c + i]! + wNear * G[eNear + i]! + wFar * G[eFar + i]!;
      const iPrev = (iEdge + valence - 1) % valence;
      const iNext = (iEdge + 1) % valence;
      add(G, at, P, q.ring[2 * iPrev]!, -sign / 9);
      add(G, at, P, q.ring[2 * iPrev + 1]!, -sign / 18);
      add(G, at, P, q.ring[2 * iEdge + 1]!, sign / 18);
      add(G, at, P, q.ring[2 * iNext]!, sign / 9);
    };
    if (!fpRegular && !fpCopied) irregular(fp, q.faceInRing, next, 15 * c + 3, 15 * next + 6, 1);
    if (!fmRegular && !fmCopied) irregular(fm, (q.faceInRing + 1) % valence, prev, 15 * c + 6, 15 * prev + 3, -1);
    if (fpCopied) for (let i = 0; i < 3; i++) G[fp + i] = G[fm + i]!;
    if (fmCopied) for (let i = 0; i < 3; i++) G[fm + i] = G[fp + i]!;
  }
  return true;
}

/** Bézier grid (column, row) of each Gregory point 5c + i (EvalBasisGregory's layout). */
const GREGORY_COL = [0, 1, 0, 1, 1, 3, 3, 2, 2, 2, 3, 2, 3, 2, 2, 0, 0, 1, 1, 1];
const GREGORY_ROW = [0, 0, 1, 1, 1, 0, 1, 0, 1, 1, 3, 3, 2, 2, 2, 3, 2, 3, 2, 2];

const bs = new Float64Array(4);
const dbs = new Float64Array(4);
const bt = new Float64Array(4);
const dbt = new Float64Array(4);

function bezier(x: number, b: Float64Array, db: Float64Array): void {
  const y = 1 - x;
  b[0] = y * y * y;
  b[1] = 3 * x * y * y;
  b[2] = 3 * x * x * y;
  b[3] = x * x * x;
  db[0] = -3 * y * y;
  db[1] = 3 * y * y - 6 * x * y;
  db[2] = 6 * x * y - 3 * x * x;
  db[3] = 3 * x * x;
}

/**
 * The Gregory patch G at (s, t): position, ∂u, ∂v (times `scale`: ∂/∂(s, t) to ∂/∂(u, v))
 * into out[0..8]. The interior pairs blend rationally, Fp·s/(s + t) + Fm·t/(s + t) at corner
 * 0 and so on around; the derivatives are the Bézier patch's with those blended points.
 */
export function evaluateGregory(G: Float64Array, s: number, t: number, scale: number, out: Float64Array): void {
  bezier(s, bs, dbs);
  bezier(t, bt, dbt);
  const sc = 1 - s;
  const tc = 1 - t;
  const inv = (d: number) => (d <= 0 ? 1 : 1 / d);
  const d0 = inv(s + t);
  const d1 = inv(sc + t);
  const d2 = inv(sc + tc);
  const d3 = inv(s + tc);
  // The weight of Fp at each corner (Fm's is one minus it).
  const gp = [s * d0, t * d1, sc * d2, tc * d3];
  out.fill(0, 0, 9);
  for (let i = 0; i < 20; i++) {
    const c = (i / 5) | 0;
    const r = i % 5;
    const g = r === 3 ? gp[c]! : r === 4 ? 1 - gp[c]! : 1;
    const col = GREGORY_COL[i]!;
    const row = GREGORY_ROW[i]!;
    const w = g * bs[col]! * bt[row]!;
    const wu = g * dbs[col]! * bt[row]!;
    const wv = g * bs[col]! * dbt[row]!;
    const at = 15 * c + 3 * r;
    for (let x = 0; x < 3; x++) {
      const p = G[at + x]!;
      out[x]! += w * p;
      out[3 + x]! += wu * p;
      out[6 + x]! += wv * p;
    }
  }
  for (let i = 3; i < 9; i++) out[i]! *= scale;
}
