/**
 * Which quads of a level are *regular patches* — bicubic B-spline patches, possibly with
 * full crease lines or boundaries along their grid lines (see eval/bspline.ts) — and the
 * 4×4 control grid of such a patch, found by walking across edges (refined levels keep no
 * rotational vertex order, so nothing here relies on one).
 */
import { isInfinite, isSemiSharp } from '../rules/crease.js';
import type { Level } from '../topology/level.js';

/**
 * A vertex whose neighbourhood is a regular grid with tensor-product features only:
 * manifold, all faces quads, and one of
 *  - interior, 4 edges: opposite edges equally sharp, at most one semisharp line;
 *  - boundary, 3 edges and 2 faces: the boundary line (infinitely sharp) and one interior edge;
 *  - corner, 2 edges and 1 face: infinitely sharp corner (rule corner).
 * The vertex's own sharpness must be 0 unless both lines through it are infinitely sharp.
 */
export function isRegularVertex(level: Level, v: number): boolean {
  if (level.vertexNonManifold[v]) return false;
  const f0 = level.vertexFaceOffsets[v]!;
  const fCount = level.vertexFaceOffsets[v + 1]! - f0;
  const e0 = level.vertexEdgeOffsets[v]!;
  const eCount = level.vertexEdgeOffsets[v + 1]! - e0;
  if (fCount > 4) return false; // before the loop over its faces: O(1) at a pole
  for (let k = f0; k < f0 + fCount; k++) {
    const f = level.vertexFaces[k]!;
    if (level.faceOffsets[f + 1]! - level.faceOffsets[f]! !== 4) return false;
  }
  const vs = level.vertexSharpness[v]!;
  if (eCount === 4 && fCount === 4) {
    // Opposite pairs: edges that share no face at v.
    const opp = oppositeOf(level, v, 0);
    if (opp < 0) return false;
    const b0 = opp === 1 ? 2 : 1;
    const b1 = 6 - opp - b0; // the remaining index of 1, 2, 3
    if (sharedFace(level, v, b0, b1)) return false;
    const sa = level.edgeSharpness[level.vertexEdges[e0]!]!;
    const sb = level.edgeSharpness[level.vertexEdges[e0 + b0]!]!;
    if (sa !== level.edgeSharpness[level.vertexEdges[e0 + opp]!]! || sb !== level.edgeSharpness[level.vertexEdges[e0 + b1]!]!) return false;
    if (isSemiSharp(sa) && isSemiSharp(sb)) return false;
    if (vs !== 0 && !(isInfinite(sa) && isInfinite(sb))) return false;
    return true;
  }
  if (eCount === 3 && fCount === 2) {
    let interior = -1;
    let boundaryEdges = 0;
    for (let i = 0; i < 3; i++) {
      const e = level.vertexEdges[e0 + i]!;
      const n = level.edgeFaceOffsets[e + 1]! - level.edgeFaceOffsets[e]!;
      if (n === 1) boundaryEdges++;
      else if (n === 2) interior = i;
    }
    if (boundaryEdges !== 2 || interior < 0) return false;
    if (vs !== 0 && !isInfinite(level.edgeSharpness[level.vertexEdges[e0 + interior]!]!)) return false;
    return true;
  }
  if (eCount === 2 && fCount === 1) return isInfinite(vs); // a corner by rule; edge-only corners are not
  return false;
}

/** Index (into v's edge list) of the edge opposite edge i of a valence-4 interior vertex, or −1. */
function oppositeOf(level: Level, v: number, i: number): number {
  let found = -1;
  for (let j = 0; j < 4; j++) {
    if (j === i) continue;
    if (!sharedFace(level, v, i, j)) {
      if (found >= 0) return -1;
      found = j;
    }
  }
  return found;
}

/** Whether v's edges i and j are consecutive edges of one of v's faces. */
function sharedFace(level: Level, v: number, i: number, j: number): boolean {
  const e0 = level.vertexEdgeOffsets[v]!;
  const a = level.vertexEdges[e0 + i]!;
  const b = level.vertexEdges[e0 + j]!;
  for (let k = level.edgeFaceOffsets[a]!; k < level.edgeFaceOffsets[a + 1]!; k++) {
    const f = level.edgeFaces[k]!;
    for (let q = level.edgeFaceOffsets[b]!; q < level.edgeFaceOffsets[b + 1]!; q++) if (level.edgeFaces[q] === f) return true;
  }
  return false;
}

/** The face across edge k of quad f and that edge's index in it, or [−1, −1] on a boundary. */
function across(level: Level, f: number, k: number, out: Int32Array): boolean {
  const e = level.faceEdges[level.faceOffsets[f]! + k]!;
  const a = level.edgeFaceOffsets[e]!;
  if (level.edgeFaceOffsets[e + 1]! - a !== 2) return false;
  const i = level.edgeFaces[a] === f && level.edgeFaceEdge[a] === k ? 1 : 0;
  const g = level.edgeFaces[a + i]!;
  if (level.faceOffsets[g + 1]! - level.faceOffsets[g]! !== 4) return false;
  out[0] = g;
  out[1] = level.edgeFaceEdge[a + i]!;
  return true;
}

const T0 = new Int32Array(2);
const T1 = new Int32Array(2);

/**
 * The 4×4 grid of quad f (row-major, index 4·j + i, i along u): corners at (1,1), (2,1),
 * (2,2), (1,2) are f's vertices 0..3; −1 where the grid runs off a boundary.
 */
export function gatherGrid(level: Level, f: number, grid: Int32Array): void {
  grid.fill(-1);
  const o = level.faceOffsets[f]!;
  const fv = (k: number) => level.faceVertices[o + (k & 3)]!;
  const gv = (g: number, k: number) => level.faceVertices[level.faceOffsets[g]! + (k & 3)]!;
  grid[5] = fv(0);
  grid[6] = fv(1);
  grid[10] = fv(2);
  grid[9] = fv(3);
  // Per edge k of f: grid slots of the outer neighbours of corner k and k+1, and of the diagonal at corner k.
  const nearK = [1, 7, 14, 8];
  const nearK1 = [2, 11, 13, 4];
  const diagK = [0, 3, 15, 12];
  for (let k = 0; k < 4; k++) {
    if (!across(level, f, k, T0)) continue;
    const g = T0[0]!;
    const m = T0[1]!;
    grid[nearK[k]!] = gv(g, m + 2);
    grid[nearK1[k]!] = gv(g, m + 3);
    if (across(level, g, (m + 1) & 3, T1)) grid[diagK[k]!] = gv(T1[0]!, T1[1]! + 3);
  }
}

/** Crease sharpness of quad f's grid lines through its edges: [col 1 (edge 3), col 2 (edge 1), row 1 (edge 0), row 2 (edge 2)]. */
export function lineSharpness(level: Level, f: number, out: Float32Array): void {
  const o = level.faceOffsets[f]!;
  out[0] = level.edgeSharpness[level.faceEdges[o + 3]!]!;
  out[1] = level.edgeSharpness[level.faceEdges[o + 1]!]!;
  out[2] = level.edgeSharpness[level.faceEdges[o]!]!;
  out[3] = level.edgeSharpness[level.faceEdges[o + 2]!]!;
}

/** Control points a patch's weights need: none beyond an infinitely sharp line. */
export function gridComplete(grid: Int32Array, sharp: Float32Array): boolean {
  const needU = [!isInfinite(sharp[0]!), true, true, !isInfinite(sharp[1]!)];
  const needV = [!isInfinite(sharp[2]!), true, true, !isInfinite(sharp[3]!)];
  for (let j = 0; j < 4; j++) for (let i = 0; i < 4; i++) if (needU[i] && needV[j] && grid[4 * j + i]! < 0) return false;
  return true;
}

const SHARP = new Float32Array(4);
const GRID = new Int32Array(16);

/** Whether quad f is a regular patch (all corners regular, semisharp lines in one direction only). */
export function isRegularPatch(level: Level, f: number): boolean {
  const o = level.faceOffsets[f]!;
  if (level.faceOffsets[f + 1]! - o !== 4) return false;
  for (let k = 0; k < 4; k++) if (!isRegularVertex(level, level.faceVertices[o + k]!)) return false;
  lineSharpness(level, f, SHARP);
  if ((isSemiSharp(SHARP[0]!) || isSemiSharp(SHARP[1]!)) && (isSemiSharp(SHARP[2]!) || isSemiSharp(SHARP[3]!))) return false;
  gatherGrid(level, f, GRID);
  return gridComplete(GRID, SHARP);
}

/** Corners of quad f (indices 0..3) that are not regular vertices. */
export function irregularCorners(level: Level, f: number): number[] {
  const o = level.faceOffsets[f]!;
  const out: number[] = [];
  for (let k = 0; k < 4; k++) if (!isRegularVertex(level, level.faceVertices[o + k]!)) out.push(k);
  return out;
}

/**
 * Whether the 2-ring of v is an irregular ring the ring iteration can use: v manifold with
 * quads around it, and every other vertex of those quads regular (so that, refined, the
 * ring yields regular patches and the next ring).
 */
export function ringIsClean(level: Level, v: number): boolean {
  if (level.vertexNonManifold[v]) return false;
  const f0 = level.vertexFaceOffsets[v]!;
  const f1 = level.vertexFaceOffsets[v + 1]!;
  if (f1 === f0) return false;
  // A pole's answer is kept (levels do not change once built): every cell at it asks, and the
  // walk is O(valence), which made the plan build quadratic in valence.
  if (f1 - f0 > POLE_VALENCE) {
    let known = cleanPoles.get(level);
    if (!known) cleanPoles.set(level, (known = new Map()));
    let clean = known.get(v);
    if (clean === undefined) known.set(v, (clean = ringFacesClean(level, v, f0, f1)));
    return clean;
  }
  return ringFacesClean(level, v, f0, f1);
}

const cleanPoles = new WeakMap<Level, Map<number, boolean>>();

function ringFacesClean(level: Level, v: number, f0: number, f1: number): boolean {
  for (let k = f0; k < f1; k++) {
    const f = level.vertexFaces[k]!;
    const o = level.faceOffsets[f]!;
    if (level.faceOffsets[f + 1]! - o !== 4) return false;
    for (let i = 0; i < 4; i++) {
      const w = level.faceVertices[o + i]!;
      if (w !== v && !isRegularVertex(level, w)) return false;
    }
  }
  return true;
}

/** Faces within two vertex-rings of the given vertices (ring 1: their faces; ring 2: faces of ring-1 vertices). */
export function faceNeighbourhood(level: Level, vertices: ArrayLike<number>): number[] {
  const faces = new Set<number>();
  const ring1 = new Set<number>();
  for (let i = 0; i < vertices.length; i++) {
    const v = vertices[i]!;
    for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) {
      const f = level.vertexFaces[k]!;
      faces.add(f);
      for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) ring1.add(level.faceVertices[q]!);
    }
  }
  for (const w of ring1) {
    for (let k = level.vertexFaceOffsets[w]!; k < level.vertexFaceOffsets[w + 1]!; k++) faces.add(level.vertexFaces[k]!);
  }
  return [...faces].sort((a, b) => a - b);
}

/**
 * Faces within two vertex-rings of every vertex of v's faces (the "3-ring" of v): enough
 * around v for every cell that touches v, so such cells can share one local mesh.
 */
export function anchorNeighbourhood(level: Level, v: number): number[] {
  const around = new Set<number>();
  for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) {
    const f = level.vertexFaces[k]!;
    for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) around.add(level.faceVertices[q]!);
  }
  if (!around.size) around.add(v);
  return faceNeighbourhood(level, [...around]);
}

/**
 * Valence above which a vertex is a *pole* for the choice of local meshes: a neighbourhood that
 * holds one has O(valence) faces, so the cells near it must share one (`poleNear`) rather than
 * each extract its own — which made the evaluators and the descent compile quadratic in valence.
 */
export const POLE_VALENCE = 16;

/**
 * A pole (vertex of valence above `POLE_VALENCE`) that the 2-ring of the cell with these corners
 * would hold whole — one sharing a face with a corner, or a corner itself — or −1. Its
 * `poleNeighbourhood` then holds that 2-ring, so every such cell can use that one local mesh.
 * Cost O(corners' valences), never O(the pole's).
 */
export function poleNear(level: Level, corners: ArrayLike<number>): number {
  const off = level.vertexFaceOffsets;
  for (let i = 0; i < corners.length; i++) {
    const x = corners[i]!;
    if (off[x + 1]! - off[x]! > POLE_VALENCE) return x;
  }
  for (let i = 0; i < corners.length; i++) {
    const x = corners[i]!;
    for (let k = off[x]!; k < off[x + 1]!; k++) {
      const f = level.vertexFaces[k]!;
      for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) {
        const y = level.faceVertices[q]!;
        if (off[y + 1]! - off[y]! > POLE_VALENCE) return y;
      }
    }
  }
  return -1;
}

/**
 * Faces within two vertex-rings of every vertex within two face-steps of pole w: it holds the
 * 2-ring (`faceNeighbourhood`) of every cell whose corners include w or share a face with it.
 */
export function poleNeighbourhood(level: Level, w: number): number[] {
  const near = new Set<number>([w]);
  for (let step = 0; step < 2; step++) {
    for (const v of [...near]) {
      for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) {
        const f = level.vertexFaces[k]!;
        for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) near.add(level.faceVertices[q]!);
      }
    }
  }
  return faceNeighbourhood(level, [...near]);
}
