/**
 * OpenSubdiv's Gregory end cap of a quad of a level, as weights over the level's vertices: the
 * 20 control points of the cubic Gregory patch Far's GregoryConverter builds from the face's
 * corners' 1-rings (far/catmarkPatchBuilder.cpp: the corner point P, the edge points Ep, Em
 * from CatmarkLimits' point weights, the face points Fp, Fm), with the corner spans of
 * far/patchBuilder.cpp. OpenSubdiv (isolation level 10, ENDCAP_GREGORY_BASIS) covers the cells
 * touching an irregular vertex at that level with this patch; eval/gregory.ts evaluates it, the
 * descent (plan/descent.ts) derives its points. Control points are labelled as in Loop,
 * Schaefer, Ni, Castaño, "Approximating subdivision surfaces with Gregory patches for hardware
 * tessellation" (SIGGRAPH Asia 2009). Our own code; the formulas are restated, not copied.
 *
 * Point 5c + i of the patch, for corner c of the face: i = 0 P, 1 Ep (toward corner c + 1),
 * 2 Em (toward c − 1), 3 Fp (beside Ep), 4 Fm (beside Em).
 */
import { isInfinite } from '../rules/crease.js';
import type { Level } from '../topology/level.js';
import { type VertexWeights, oneSidedTangentWeights } from './limitMasks.js';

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
export function tangentCoefficient(n: number): number {
  if (n < 3) return 0;
  const c = Math.cos((2 * Math.PI) / n);
  return 16 / (n * (c + 5 + Math.sqrt((c + 9) * (c + 1))));
}

/** A control point as weights over the level's vertices. */
type Row = Map<number, number>;

/** row += w · vertex. */
function add(row: Row, vertex: number, w: number): void {
  row.set(vertex, (row.get(vertex) ?? 0) + w);
}

/** row += w · other. */
function addRow(row: Row, other: Row, w: number): void {
  for (const [v, c] of other) add(row, v, w * c);
}

/** P, Ep, Em of corner c (GregoryConverter's assignRegularEdgePoints / computeIrregularEdgePoints) into rows 5c, 5c + 1, 5c + 2. */
function edgePoints(lv: Level, face: number, c: number, q: GregoryCorner, G: Row[]): void {
  const p = new Map<number, number>();
  const ep = new Map<number, number>();
  const em = new Map<number, number>();
  G[5 * c] = p;
  G[5 * c + 1] = ep;
  G[5 * c + 2] = em;
  const { v, ring } = q;
  if (q.sharp) {
    // The face's chords ("approximating these for now", as OpenSubdiv says).
    add(p, v, 1);
    add(ep, v, 2 / 3);
    add(ep, cornerVertex(lv, face, c + 1), 1 / 3);
    add(em, v, 2 / 3);
    add(em, cornerVertex(lv, face, c + 3), 1 / 3);
    return;
  }
  if (!q.boundary) {
    // Interior: the limit point; Ep, Em = P + tanCoeff · the ring's cosine-weighted tangent
    // rotated onto edge j (Ep) or j + 1 (Em): edge m weighs 2c(m−j−1) + 4c(m−j) + 2c(m−j+1),
    // face m weighs c(m−j) + c(m−j+1).
    const n = q.numFaces;
    const pc = 1 / (n * (n + 5));
    add(p, v, n / (n + 5));
    for (let m = 0; m < n; m++) {
      add(p, ring[2 * m]!, 4 * pc);
      add(p, ring[2 * m + 1]!, pc);
    }
    const tanCoeff = (tangentCoefficient(n) * 0.5) / (n + 5);
    const theta = (2 * Math.PI) / n;
    for (const [row, j] of [
      [ep, q.faceInRing],
      [em, q.faceInRing + 1],
    ] as const) {
      addRow(row, p, 1);
      const cs = (m: number) => Math.cos(theta * (m - j));
      for (let m = 0; m < n; m++) {
        add(row, ring[2 * m]!, tanCoeff * (2 * cs(m - 1) + 4 * cs(m) + 2 * cs(m + 1)));
        add(row, ring[2 * m + 1]!, tanCoeff * (cs(m) + cs(m + 1)));
      }
    }
    return;
  }
  // A span ending in singular edges (boundary or crease, k faces): CatmarkLimits'
  // boundary point weights; an edge point on a singular edge is 2/3 v + 1/3 its far end.
  const k = q.numFaces;
  const last = ring[2 * k]!;
  add(p, v, 2 / 3);
  add(p, ring[0]!, 1 / 6);
  add(p, last, 1 / 6);
  const theta = Math.PI / k;
  const cos = Math.cos(theta);
  const sin = Math.sin(theta);
  const div = 1 / (3 * k + cos);
  const alpha0k = (-((1 + 2 * cos) * Math.sqrt(1 + cos)) * div) / Math.sqrt(1 - cos);
  const interiorTangent = (row: Row, scale: number) => {
    add(row, v, (scale * (-4 * sin * div)) / 3);
    add(row, ring[0]!, (scale * alpha0k) / 3);
    add(row, last, (scale * alpha0k) / 3);
    for (let i = 0; i < k; i++) {
      if (i > 0) add(row, ring[2 * i]!, (scale * 4 * Math.sin(theta * i) * div) / 3);
      add(row, ring[2 * i + 1]!, (scale * (Math.sin(theta * i) + Math.sin(theta * (i + 1))) * div) / 3);
    }
  };
  for (const [row, onSingular, far, j] of [
    [ep, q.faceInRing === 0, ring[0]!, q.faceInRing],
    [em, q.faceInRing === k - 1, last, q.faceInRing + 1],
  ] as const) {
    if (onSingular) {
      add(row, v, 2 / 3);
      add(row, far, 1 / 3);
      continue;
    }
    addRow(row, p, 1);
    interiorTangent(row, Math.sin(theta * j));
    add(row, ring[0]!, Math.cos(theta * j) / 6);
    add(row, last, -Math.cos(theta * j) / 6);
  }
}

/**
 * The 20 control points of OpenSubdiv's Gregory end cap of quad `face` of level `lv`, as
 * weights over the level's vertices (row 5c + i: corner c's P, Ep, Em, Fp, Fm; the layout of
 * the file comment). Null where a corner's faces are not all quads.
 */
export function gregoryPatchRows(lv: Level, face: number): Map<number, number>[] | null {
  if (lv.faceOffsets[face + 1]! - lv.faceOffsets[face]! !== 4) return null;
  const corners: GregoryCorner[] = [];
  for (let c = 0; c < 4; c++) {
    const q = gregoryCorner(lv, face, c);
    if (!q) return null;
    corners.push(q);
  }
  const G: Row[] = [];
  for (let c = 0; c < 4; c++) edgePoints(lv, face, c, corners[c]!, G);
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
    const regularFacePoint = (): Row => {
      const row: Row = new Map();
      add(row, cornerVertex(lv, face, c), 4 / 9);
      add(row, cornerVertex(lv, face, prev), 2 / 9);
      add(row, cornerVertex(lv, face, next), 2 / 9);
      add(row, cornerVertex(lv, face, c + 2), 1 / 9);
      return row;
    };
    // computeIrregularFacePoint: cos(far)/3 P + (3 − 2 cos(near) − cos(far))/3 e_near +
    // 2 cos(near)/3 e_far ± R, R from the two pairs of ring points beside the interior edge.
    const valence = q.numFaces + (q.boundary ? 1 : 0);
    const irregular = (iEdge: number, far: number, eNear: Row, eFar: Row, sign: number): Row => {
      const cosNear = q.cosFaceAngle;
      const cosFar = corners[far]!.cosFaceAngle;
      const row: Row = new Map();
      addRow(row, G[5 * c]!, cosFar / 3);
      addRow(row, eNear, (3 - 2 * cosNear - cosFar) / 3);
      addRow(row, eFar, (2 * cosNear) / 3);
      const iPrev = (iEdge + valence - 1) % valence;
      const iNext = (iEdge + 1) % valence;
      add(row, q.ring[2 * iPrev]!, -sign / 9);
      add(row, q.ring[2 * iPrev + 1]!, -sign / 18);
      add(row, q.ring[2 * iEdge + 1]!, sign / 18);
      add(row, q.ring[2 * iNext]!, sign / 9);
      return row;
    };
    let fp: Row | null = fpRegular ? regularFacePoint() : null;
    let fm: Row | null = fmRegular ? regularFacePoint() : null;
    if (!fpRegular && !fpCopied) fp = irregular(q.faceInRing, next, G[5 * c + 1]!, G[5 * next + 2]!, 1);
    if (!fmRegular && !fmCopied) fm = irregular((q.faceInRing + 1) % valence, prev, G[5 * c + 2]!, G[5 * prev + 1]!, -1);
    if (fpCopied) fp = fm;
    if (fmCopied) fm = fp;
    G[5 * c + 3] = fp!;
    G[5 * c + 4] = fm!;
  }
  return G;
}

/** gregoryPatchRows as VertexWeights (the descent's derived points). */
export function gregoryPatchWeights(lv: Level, face: number): VertexWeights[] | null {
  const rows = gregoryPatchRows(lv, face);
  return rows ? rows.map((r) => ({ vertices: [...r.keys()], weights: [...r.values()] })) : null;
}

/**
 * The corners of quad `face` whose one-sided limit tangents are parallel or zero, as bits
 * (bit k: corner k): an interior valence-2 vertex, a smooth boundary corner with one face —
 * where OpenSubdiv's du × dv vanishes too (oneSidedTangentWeights is null there). A sample
 * exactly on such a corner takes its normal from the patch's other corners (eval/gregory.ts
 * evaluateGregory); the plan stores the bits so that the GPU decides by topology alike.
 */
export function vanishingCorners(lv: Level, face: number): number {
  let bits = 0;
  for (let k = 0; k < 4; k++) if (!oneSidedTangentWeights(lv, face, k)) bits |= 1 << k;
  return bits;
}
