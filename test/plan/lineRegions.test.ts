/**
 * Line regions (src/plan/lineRegions.ts) on a hand-built plan and descent: each ptex face's line
 * depth and entries, word for word, from the rules in the module's header — a quad of region
 * depth D ≤ 2 has 4^D line regions, each its region's patch or none; D ≤ 1 next to a ring cell
 * goes one level deeper (a patch region's quarters the same patch with shift 1, a ring cell's
 * three quarters away from the EV the regular patches of the ring's block 1, appended as patches
 * of their own, the EV's quarter none); the sub-faces of a triangle or n-gon of up to 8 sides
 * share their deepest depth when it is at most 1, and their ring cells stay point by point.
 */
import { describe, expect, it } from 'vitest';
import { Growable } from '../../src/plan/growable.js';
import { NO_LINES, compileLineRegions } from '../../src/plan/lineRegions.js';
import type { Plan } from '../../src/plan/plan.js';
import { CellKind, RING_STRIDE } from '../../src/plan/records.js';
import { QUADRANT_CORNER, ringBlockSize, ringPatchLattice, ringSlot } from '../../src/plan/sectorRing.js';

/** Cells: word offset → record (records.ts). */
const RING_A = 0; // ring 2 (valence 5, 3 blocks), sector 4, EV at corner 1 (a ring cell at word 0)
const P10 = 4; // patch 10
const P11 = 6; // patch 11
const SPLIT = 8; // a split cell (point by point), its children at word 2
const INNER = 14; // an inner cell (point by point), its limit points 2
const RING_1BLOCK = 28; // ring 0 (valence 3, 1 block: no block 1), sector 0, EV at corner 0
const RING_B = 32; // ring 2, sector 0, EV at corner 2
const RING_C = 36; // ring 2, sector 3, EV at corner 3
const RING_D = 40; // ring 2, sector 2, EV at corner 0

function cells(): Int32Array {
  const c = new Int32Array(44).fill(-7);
  c.set([CellKind.Ring, 2, 4, 1], RING_A);
  c.set([CellKind.Patch, 10], P10);
  c.set([CellKind.Patch, 11], P11);
  // A split's and an inner cell's words are not a ring's: their 2s are no ring id, sector or corner.
  c.set([CellKind.Split, 2, 2, 2, 2, 0], SPLIT);
  c.set([CellKind.Inner, 2, 2, 2, 2], INNER);
  c.set([CellKind.Ring, 0, 0, 0], RING_1BLOCK);
  c.set([CellKind.Ring, 2, 0, 2], RING_B);
  c.set([CellKind.Ring, 2, 3, 3], RING_C);
  c.set([CellKind.Ring, 2, 2, 0], RING_D);
  return c;
}

/** Three rings (RING_STRIDE words each): valence, first level, blocks, first source, first point, … (ring 1 unused). */
const RINGS = new Uint32Array(3 * RING_STRIDE);
RINGS.set([3, 1, 1, 0, 0], 0);
RINGS.set([4, 1, 2, 0, 50], RING_STRIDE);
RINGS.set([5, 1, 3, 0, 100], 2 * RING_STRIDE);
const RING_POINT_BASE = 1000;
/** Ring 2's block 1 starts after its block 0 (ringBlockSize(5) points). */
const RING2_BLOCK1 = RING_POINT_BASE + 100 + ringBlockSize(5);

/** Faces as [sub-face depths, regions of each sub-face (4^depth cells, −1 none)], ptex faces in order. */
type Face = { depth: number; regions: number[] }[];
const FACES: Face[] = [
  // 0: a quad of depth 0, one patch.
  [{ depth: 0, regions: [P10] }],
  // 1: depth 1, no ring: a patch, none, a split, an inner cell.
  [{ depth: 1, regions: [P11, -1, SPLIT, INNER] }],
  // 2: depth 0, one ring cell: four quarters.
  [{ depth: 0, regions: [RING_A] }],
  // 3: depth 1 with a ring cell: sixteen line regions, a patch's quarters, a ring's, a ring without block 1.
  [{ depth: 1, regions: [P10, RING_B, -1, RING_1BLOCK] }],
  // 4: depth 2 (a ring cell there stays point by point: no deeper lines).
  [{ depth: 2, regions: [P10, P11, P10, P11, P10, RING_C, -1, P10, P11, P10, P11, P10, SPLIT, P10, P10, P11] }],
  // 5: depth 3: no lines.
  [{ depth: 3, regions: new Array(64).fill(P10) }],
  // 6: a triangle, sub-face depths 0, 1, 0 (line depth 1; the ring cells not lines).
  [
    { depth: 0, regions: [P11] },
    { depth: 1, regions: [P10, RING_C, SPLIT, -1] },
    { depth: 0, regions: [RING_D] },
  ],
  // 7: a pentagon with a sub-face of depth 2: no lines.
  [{ depth: 2, regions: new Array(16).fill(P10) }, ...new Array(4).fill({ depth: 0, regions: [P11] })],
  // 8: an 8-gon of depth 0: lines (line depth 0).
  new Array(8).fill(0).map((_, k) => ({ depth: 0, regions: [k % 2 ? P11 : P10] })),
  // 9: a 9-gon: no lines (more than 8 sub-faces).
  new Array(9).fill({ depth: 0, regions: [P10] }),
  // 10: depth 0, a ring cell whose EV is at corner 3 (quarter (0, 1)).
  [{ depth: 0, regions: [RING_C] }],
  // 11: depth 0, EV at corner 2 (quarter (1, 1)); then 12: corner 0 (quarter (0, 0)).
  [{ depth: 0, regions: [RING_B] }],
  [{ depth: 0, regions: [RING_D] }],
  // 13: depth 1, a split, an inner cell, a ring cell and none: line depth 2.
  [{ depth: 1, regions: [SPLIT, INNER, RING_A, -1] }],
];

function build(faces: Face[] = FACES, table: Int32Array = cells()) {
  const facePtexOffset = [0];
  const ptexDepth: number[] = [];
  const ptexRootLevel: number[] = [];
  const ptexRegionOffset: number[] = [];
  const regionCell: number[] = [];
  for (const face of faces) {
    for (const sub of face) {
      expect(sub.regions.length).toBe(4 ** sub.depth);
      ptexDepth.push(sub.depth);
      ptexRootLevel.push(face.length === 1 ? 0 : 1);
      ptexRegionOffset.push(regionCell.length);
      regionCell.push(...sub.regions);
    }
    facePtexOffset.push(ptexDepth.length);
  }
  const plan = {
    facePtexOffset: Uint32Array.from(facePtexOffset),
    ptexDepth: Uint8Array.from(ptexDepth),
    ptexRootLevel: Uint8Array.from(ptexRootLevel),
    ptexRegionOffset: Uint32Array.from(ptexRegionOffset),
    // 12 plan patches; the descent has added 2 of its own before the ring patches.
    patchSharpnessOffsets: new Uint32Array(12),
  } as unknown as Plan;
  const patchPoints = new Growable(Int32Array);
  for (let i = 0; i < 32; i++) patchPoints.push(-3);
  const sharpness: number[][] = [];
  const lr = compileLineRegions(
    plan,
    { cells: table, regionCell: Int32Array.from(regionCell), rings: RINGS, ringPointBase: RING_POINT_BASE },
    patchPoints,
    (s) => sharpness.push(Array.from(s)),
  );
  return { lr, points: patchPoints.toArray(), sharpness, nPtex: ptexDepth.length };
}

/** The 16 ring point ids of the regular patch of block 1 around quadrant (qx, qy) of a ring cell. */
function ringPatch(n: number, sector: number, k0: number, qx: number, qy: number): number[] {
  const lattice = new Int32Array(32);
  ringPatchLattice(k0, qx, qy, lattice);
  const out: number[] = [];
  for (let g = 0; g < 16; g++) out.push(RING2_BLOCK1 + ringSlot(n, sector, lattice[2 * g]!, lattice[2 * g + 1]!));
  return out;
}

/** Entry of patch `id` spanning `shift` levels of line regions. */
const patch = (id: number, shift = 0) => (id << 1) | shift;
const FIRST_RING_PATCH = 12 + 2;

describe('compileLineRegions', () => {
  it('gives each ptex face its line depth and first entry, and each line region its patch, word for word', () => {
    const { lr, nPtex } = build();
    const depth = Array.from({ length: nPtex }, (_, p) => lr.lineRegions[2 * p]);
    const first = Array.from({ length: nPtex }, (_, p) => lr.lineRegions[2 * p + 1]);
    // Ptex faces: 0, 1, 2, 3, 4, 5, 6-8 (triangle), 9-13 (pentagon), 14-21 (8-gon), 22-30 (9-gon), 31, 32, 33, 34.
    const N = NO_LINES;
    expect(depth).toEqual([0, 1, 1, 2, 2, N, 1, 1, 1, N, N, N, N, N, 0, 0, 0, 0, 0, 0, 0, 0, ...new Array(9).fill(N), 1, 1, 1, 2]);
    const entryCounts = [1, 4, 4, 16, 16, 0, 4, 4, 4, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, ...new Array(9).fill(0), 4, 4, 4, 16];
    let at = 0;
    for (let p = 0; p < nPtex; p++) {
      expect(first[p], `ptex ${p}`).toBe(at);
      at += entryCounts[p]!;
    }
    expect(lr.entries.length).toBe(at);
    const e = (p: number) => Array.from(lr.entries.subarray(first[p]!, first[p]! + entryCounts[p]!));
    let ring = FIRST_RING_PATCH;
    expect(e(0)).toEqual([patch(10)]);
    expect(e(1)).toEqual([patch(11), -1, -1, -1]);
    // Face 2: EV at corner 1, quarter (1, 0); quarters in row order (0,0), (1,0), (0,1), (1,1).
    expect(e(2)).toEqual([patch(ring++), -1, patch(ring++), patch(ring++)]);
    // Face 3: rows of four; region (0,0) patch 10 spans 2 × 2 (shift 1), region (1,0) a ring
    // cell with its EV at corner 2 (quarter (1, 1)), region (0,1) none, (1,1) a ring without block 1.
    const r0 = ring;
    ring += 3;
    expect(e(3)).toEqual([
      patch(10, 1),
      patch(10, 1),
      patch(r0),
      patch(r0 + 1),
      patch(10, 1),
      patch(10, 1),
      patch(r0 + 2),
      -1,
      -1,
      -1,
      -1,
      -1,
      -1,
      -1,
      -1,
      -1,
    ]);
    expect(e(4)).toEqual([10, 11, 10, 11, 10, 0, 0, 10, 11, 10, 11, 10, 0, 10, 10, 11].map((id) => (id ? patch(id) : -1)));
    // The triangle: sub-face 0 (depth 0) its patch's quarters; sub-face 1 a patch, then a ring
    // cell, a split, none; sub-face 2 a ring cell: point by point.
    expect(e(6)).toEqual([patch(11, 1), patch(11, 1), patch(11, 1), patch(11, 1)]);
    expect(e(7)).toEqual([patch(10), -1, -1, -1]);
    expect(e(8)).toEqual([-1, -1, -1, -1]);
    for (let k = 0; k < 8; k++) expect(e(14 + k)).toEqual([patch(k % 2 ? 11 : 10)]);
    // EV at corner 3: quarter (0, 1); at corner 2: (1, 1); at corner 0: (0, 0).
    expect(e(31)).toEqual([patch(ring), patch(ring + 1), -1, patch(ring + 2)]);
    expect(e(32)).toEqual([patch(ring + 3), patch(ring + 4), patch(ring + 5), -1]);
    expect(e(33)).toEqual([-1, patch(ring + 6), patch(ring + 7), patch(ring + 8)]);
    ring += 9;
    // Face 13: rows of four; the split and the inner cell point by point, the ring cell (EV at corner 1) in rows 2 and 3.
    expect(e(34)).toEqual([...new Array(8).fill(-1), patch(ring), -1, -1, -1, patch(ring + 1), patch(ring + 2), -1, -1]);
    ring += 3;
    expect(lr.ringPatchFirst).toBe(FIRST_RING_PATCH);
    expect(lr.ringPatchRing.length).toBe(ring - FIRST_RING_PATCH);
  });

  it("appends each ring quarter's block-1 patch (16 ring points, smooth lines), in the order of its entries", () => {
    const { lr, points, sharpness } = build();
    // The quarters that became patches, in order: [ring cell's sector, EV corner, qx, qy].
    const quarters: [number, number, number, number][] = [];
    // Faces 2, 3, 10, 11, 12, 13: [sector, EV corner] of their ring cells.
    for (const [sector, k0] of [
      [4, 1],
      [0, 2],
      [3, 3],
      [0, 2],
      [2, 0],
      [4, 1],
    ] as const) {
      for (const [qx, qy] of [
        [0, 0],
        [1, 0],
        [0, 1],
        [1, 1],
      ] as const) {
        if (QUADRANT_CORNER[qy * 2 + qx] !== k0) quarters.push([sector, k0, qx, qy]);
      }
    }
    expect(quarters.length).toBe(18);
    expect(lr.ringPatchRing).toEqual(new Uint32Array(18).fill(2));
    expect(points.length).toBe(32 + 16 * 18);
    expect(Array.from(points.subarray(0, 32))).toEqual(new Array(32).fill(-3));
    for (let q = 0; q < 18; q++) {
      const [sector, k0, qx, qy] = quarters[q]!;
      expect(Array.from(points.subarray(32 + 16 * q, 48 + 16 * q)), `ring patch ${q}`).toEqual(ringPatch(5, sector, k0, qx, qy));
    }
    expect(sharpness).toEqual(new Array(18).fill([0, 0, 0, 0]));
  });

  it('a patch cell at word 0', () => {
    const { lr } = build([[{ depth: 1, regions: [0, -1, 0, 2] }]], Int32Array.from([CellKind.Patch, 9, CellKind.Patch, 3]));
    expect(Array.from(lr.lineRegions)).toEqual([1, 0]);
    expect(Array.from(lr.entries)).toEqual([patch(9), -1, patch(9), patch(3)]);
  });

  it('a quad of depth 1 whose ring cell has no block 1 still goes one level deeper, with no ring patches', () => {
    const { lr, points } = build([[{ depth: 1, regions: [RING_1BLOCK, P11, -1, SPLIT] }]]);
    expect(Array.from(lr.lineRegions)).toEqual([2, 0]);
    expect(Array.from(lr.entries)).toEqual([
      -1,
      -1,
      patch(11, 1),
      patch(11, 1),
      -1,
      -1,
      patch(11, 1),
      patch(11, 1),
      ...new Array(8).fill(-1),
    ]);
    expect(points.length).toBe(32);
    expect(lr.ringPatchRing.length).toBe(0);
  });
});
