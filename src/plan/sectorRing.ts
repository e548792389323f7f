/**
 * The canonical sector layout of a *smooth irregular ring*: an interior extraordinary vertex
 * of valence n whose 2-ring is all quads, every other vertex of its quads a smooth valence-4
 * vertex, and no crease anywhere near. Such a ring refines by the plain Catmull-Clark rules
 * into three regular patches per sector and the same ring one level down, forever; so the GPU
 * iterates it with one thread per sector and closed-form masks (shaders/ring.wgsl, mirrored
 * by eval/descentEval.ts), from the 6n + 1 points of its first level alone. That is the
 * article's ring iteration (../shared/seed/, "Irregular subdivision"): "store only the ring at
 * the first level (6 points per poly, single level) and recalculate the finer levels on the
 * fly … one thread per valence".
 *
 * Sector coordinates: sector i is the quad (EV, e_i, f_i, e_{i+1}) in that face's own winding,
 * with the EV at (0, 0), e_i at (1, 0) (the a axis) and e_{i+1} at (0, 1) (the b axis). The
 * ring holds, per sector, the lattice points (a, b) with a ∈ {1, 2}, b ∈ {0, 1, 2}; points
 * with a = 0 belong to sector i + 1 (its (b, 0)), points with b < 0 to sector i − 1 (its
 * (1, a)). Levels below the first keep 12 points per sector (a ∈ 1..3, b ∈ 0..3): enough for
 * the 4×4 grids of that level's three regular patches (`ringSlot`).
 */
import type { Level } from '../topology/level.js';

export interface SectorRing {
  valence: number;
  /** 6n + 1 vertices of the level: the EV, then per sector (1,0), (2,0), (1,1), (2,1), (1,2), (2,2). */
  vertices: Int32Array;
  /** Per sector: its face and the EV's corner index in it. */
  faces: Int32Array;
  corners: Int32Array;
}

/** Offsets of a sector's ring vertices, in `SectorRing.vertices` order. */
export const RING_SECTOR_POINTS: readonly (readonly [number, number])[] = [
  [1, 0],
  [2, 0],
  [1, 1],
  [2, 1],
  [1, 2],
  [2, 2],
];

/** Points per level of an iterated ring of valence n (EV + 12 per sector). */
export const ringBlockSize = (n: number): number => 12 * n + 1;

/**
 * Index within a level's block of lattice point (a, b) of sector i (a, b ∈ −1..3, not both
 * negative): the EV is 0; sector i's (a, b), a ∈ 1..3, b ∈ 0..3, is 1 + 12 i + 3 b + a − 1.
 */
export function ringSlot(n: number, i: number, a: number, b: number): number {
  for (;;) {
    if (a === 0 && b === 0) return 0;
    if (b < 0) {
      // Across e_i into sector i − 1, where this point is (1, a).
      i = (i + n - 1) % n;
      b = a;
      a = 1;
    } else if (a <= 0) {
      // Across e_{i+1} into sector i + 1: (0, b) is its (b, 0), (−1, b) its (b, 1).
      i = (i + 1) % n;
      const t = a;
      a = b;
      b = -t;
    } else {
      return 1 + 12 * i + 3 * b + a - 1;
    }
  }
}

/**
 * `ringSlot` for sector i with its neighbours im = i − 1, ip = i + 1, ip2 = i + 2 (mod n)
 * given: no loop and no integer division, as the shaders need it (same slots).
 */
export function ringSlotAround(i: number, im: number, ip: number, ip2: number, a: number, b: number): number {
  if (a === 0 && b === 0) return 0;
  // (a, −1) is sector i − 1's (1, a).
  if (b < 0) return 1 + 12 * im + 3 * a;
  // (−1, 0) is sector i + 1's (0, 1), which is sector i + 2's (1, 0); (a ≤ 0, b) is sector i + 1's (b, −a).
  if (a <= 0) return b === 0 ? 1 + 12 * ip2 : 1 + 12 * ip - 3 * a + b - 1;
  return 1 + 12 * i + 3 * b + a - 1;
}

/** Face corner k's position in its face's (u, v) frame (evaluate.wgsl cornerX / cornerY). */
export const CORNER_X = [0, 1, 1, 0];
export const CORNER_Y = [0, 0, 1, 1];
/** The corner of quadrant qy·2 + qx (evaluate.wgsl quadrantCorner). */
export const QUADRANT_CORNER = [0, 1, 3, 2];

/**
 * The 4×4 grid of the next block's regular patch around quadrant (qx, qy) of a ring cell
 * whose EV is its corner k0 (the cell's lattice is [0, 2]² in the face's frame), as lattice
 * points (a, b) of the cell's sector — a toward corner k0 + 1, b toward k0 + 3 — grid point
 * 4·gj + gi at out[2g], out[2g + 1] (evaluatePtex's FORM_PATCH of a ring cell; ringSlotAround
 * then names them).
 */
export function ringPatchLattice(k0: number, qx: number, qy: number, out: Int32Array): void {
  const ox = CORNER_X[k0]!;
  const oy = CORNER_Y[k0]!;
  const ax = CORNER_X[(k0 + 1) & 3]! - ox;
  const ay = CORNER_Y[(k0 + 1) & 3]! - oy;
  const bx = CORNER_X[(k0 + 3) & 3]! - ox;
  const by = CORNER_Y[(k0 + 3) & 3]! - oy;
  for (let gj = 0; gj < 4; gj++) {
    for (let gi = 0; gi < 4; gi++) {
      const x = qx - 1 + gi - 2 * ox;
      const y = qy - 1 + gj - 2 * oy;
      out[2 * (4 * gj + gi)] = x * ax + y * ay;
      out[2 * (4 * gj + gi) + 1] = x * bx + y * by;
    }
  }
}

/** Whether v is a smooth interior vertex with quads only and no sharpness on it or its edges. */
function smoothQuadVertex(lv: Level, v: number): boolean {
  if (lv.vertexNonManifold[v] || lv.vertexRule[v] !== 1 || lv.vertexSharpness[v] !== 0) return false;
  const e0 = lv.vertexEdgeOffsets[v]!;
  const e1 = lv.vertexEdgeOffsets[v + 1]!;
  if (e1 - e0 !== lv.vertexFaceOffsets[v + 1]! - lv.vertexFaceOffsets[v]!) return false;
  for (let k = e0; k < e1; k++) {
    const e = lv.vertexEdges[k]!;
    if (lv.edgeSharpness[e] !== 0 || lv.edgeFaceOffsets[e + 1]! - lv.edgeFaceOffsets[e]! !== 2) return false;
  }
  for (let k = lv.vertexFaceOffsets[v]!; k < lv.vertexFaceOffsets[v + 1]!; k++) {
    const f = lv.vertexFaces[k]!;
    if (lv.faceOffsets[f + 1]! - lv.faceOffsets[f]! !== 4 || lv.faceHole[f]) return false;
  }
  return true;
}

/** The quad with the directed edge a → b (in its winding), and b's corner in it, or null. */
function faceWithEdge(lv: Level, a: number, b: number): [number, number] | null {
  for (let k = lv.vertexFaceOffsets[a]!; k < lv.vertexFaceOffsets[a + 1]!; k++) {
    const f = lv.vertexFaces[k]!;
    const o = lv.faceOffsets[f]!;
    if (lv.faceOffsets[f + 1]! - o !== 4) continue;
    const c = lv.vertexFaceCorner[k]!;
    if (lv.faceVertices[o + ((c + 1) & 3)] === b) return [f, (c + 1) & 3];
  }
  return null;
}

/**
 * The sector layout of the ring around v, or null when v's neighbourhood is not a smooth
 * irregular ring (then the tabulated descent handles it: creases, boundaries, triangles,
 * neighbouring irregular vertices, inconsistent winding, a 2-ring that touches itself).
 */
export function sectorRing(lv: Level, v: number): SectorRing | null {
  if (!smoothQuadVertex(lv, v) || !lv.vertexOrdered[v]) return null;
  const n = lv.vertexFaceOffsets[v + 1]! - lv.vertexFaceOffsets[v]!;
  if (n < 3 || n === 4) return null;
  const vertices = new Int32Array(6 * n + 1);
  const faces = new Int32Array(n);
  const corners = new Int32Array(n);
  vertices[0] = v;
  // Start at v's first face, walk around in the faces' winding: sector i + 1 is the face with
  // the directed edge v → e_{i+1}.
  const f0 = lv.vertexFaces[lv.vertexFaceOffsets[v]!]!;
  let f = f0;
  let c = lv.vertexFaceCorner[lv.vertexFaceOffsets[v]!]!;
  const at = (face: number, k: number) => lv.faceVertices[lv.faceOffsets[face]! + (k & 3)]!;
  for (let i = 0; i < n; i++) {
    if (i > 0 && f === f0) return null;
    faces[i] = f;
    corners[i] = c;
    const e = at(f, c + 1);
    const fi = at(f, c + 2);
    const eNext = at(f, c + 3);
    if (!smoothQuadVertex(lv, e) || !smoothQuadVertex(lv, fi)) return null;
    if (lv.vertexFaceOffsets[e + 1]! - lv.vertexFaceOffsets[e]! !== 4 || lv.vertexFaceOffsets[fi + 1]! - lv.vertexFaceOffsets[fi]! !== 4)
      return null;
    // Quad (1,0): f_i → e_i → (2,0) → (2,1); quad (0,1): e_{i+1} → f_i → (1,2) → (0,2);
    // quad (1,1): f_i → (2,1) → (2,2) → (1,2).
    const q10 = faceWithEdge(lv, fi, e);
    const q01 = faceWithEdge(lv, eNext, fi);
    if (!q10 || !q01) return null;
    const p20 = at(q10[0], q10[1] + 1);
    const p21 = at(q10[0], q10[1] + 2);
    const p12 = at(q01[0], q01[1] + 1);
    const q11 = faceWithEdge(lv, fi, p21);
    if (!q11 || at(q11[0], q11[1] + 2) !== p12) return null;
    const p22 = at(q11[0], q11[1] + 1);
    vertices.set([e, p20, fi, p21, p12, p22], 1 + 6 * i);
    const next = faceWithEdge(lv, v, eNext);
    if (!next) return null;
    f = next[0];
    c = (next[1] + 3) & 3;
  }
  if (f !== f0) return null;
  // The (0, 2) of sector i is the (2, 0) of sector i + 1; the ring must not touch itself.
  for (let i = 0; i < n; i++) {
    const q01 = faceWithEdge(lv, vertices[1 + 6 * ((i + 1) % n)]!, vertices[1 + 6 * i + 2]!);
    if (!q01 || at(q01[0], q01[1] + 2) !== vertices[1 + 6 * ((i + 1) % n) + 1]) return null;
  }
  if (new Set(vertices).size !== vertices.length) return null;
  return { valence: n, vertices, faces, corners };
}
