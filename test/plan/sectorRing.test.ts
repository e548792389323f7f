/**
 * The sector layout of smooth irregular rings (plan/sectorRing.ts): the lattice addressing
 * (ringSlot) is one consistent numbering across sectors, the layout found on real levels
 * matches the mesh's edges, only smooth rings qualify, and the descent then needs no tables
 * for them (the ring iteration replaces its derived points).
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { cubeCage, creasedCubeCage, gridCage } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import { CellKind, RING_STRIDE, cellSize, compileDescent, descentBytes } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import {
  CORNER_X,
  CORNER_Y,
  QUADRANT_CORNER,
  RING_SECTOR_POINTS,
  ringBlockSize,
  ringPatchLattice,
  ringSlot,
  ringSlotAround,
  sectorRing,
} from '../../src/plan/sectorRing.js';
import { planLocalCage } from '../../src/plan/localMesh.js';
import { buildTopology, findEdge } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';

describe('ringSlot', () => {
  test.each([3, 5, 7])('valence %i: one slot per point, shared points agree across sectors', (n) => {
    const seen = new Set<number>();
    for (let i = 0; i < n; i++) {
      for (let b = 0; b <= 3; b++) {
        for (let a = 1; a <= 3; a++) {
          const s = ringSlot(n, i, a, b);
          expect(s).toBe(1 + 12 * i + 3 * b + a - 1);
          seen.add(s);
        }
      }
      expect(ringSlot(n, i, 0, 0)).toBe(0);
      for (let b = 1; b <= 3; b++) expect(ringSlot(n, i, 0, b)).toBe(ringSlot(n, (i + 1) % n, b, 0));
      for (let b = 0; b <= 3; b++) expect(ringSlot(n, i, -1, b)).toBe(ringSlot(n, (i + 1) % n, b, 1));
      for (let a = 0; a <= 3; a++) expect(ringSlot(n, i, a, -1)).toBe(ringSlot(n, (i + n - 1) % n, 1, a));
    }
    expect(seen.size).toBe(ringBlockSize(n) - 1);
    // The shaders' form, with the neighbouring sectors given: the same slot for every point used.
    for (let i = 0; i < n; i++) {
      const [im, ip, ip2] = [(i + n - 1) % n, (i + 1) % n, (i + 2) % n];
      for (let a = -1; a <= 3; a++)
        for (let b = -1; b <= 3; b++)
          if (a >= 0 || b >= 0) expect(ringSlotAround(i, im, ip, ip2, a, b), `${i} (${a},${b})`).toBe(ringSlot(n, i, a, b));
    }
    expect(Math.max(...seen)).toBe(ringBlockSize(n) - 1);
  });
});

/** The levels of a plan's ring meshes (local cages around one EV, as the descent builds them), with their EV. */
function ringMeshes(cage: ReturnType<typeof cubeCage>): [Level, number][] {
  const plan = buildPlan(cage);
  const options = { boundary: 'edge-only', creasing: plan.options.creasing, triangles: plan.options.triangles } as const;
  const out: [Level, number][] = [];
  for (let m = 0; m < plan.localCenter.length; m++) {
    if (plan.localCenter[m]! >= 0) out.push([buildTopology(planLocalCage(plan, m, null, options)).level, plan.localCenter[m]!]);
  }
  return out;
}

describe('sectorRing', () => {
  test("on the cube's rings, every corner is a smooth valence-3 ring whose lattice follows the edges", () => {
    const meshes = ringMeshes(cubeCage());
    expect(meshes.length).toBe(8);
    for (const [lv, v] of meshes) {
      const r = sectorRing(lv, v);
      expect(r).not.toBeNull();
      const n = r!.valence;
      expect(n).toBe(3);
      // Lattice point (a, b) of sector i, a, b ∈ 0..2, as a vertex of the level.
      const at = (i: number, a: number, b: number): number => {
        if (a === 0 && b === 0) return r!.vertices[0]!;
        if (a === 0) return at((i + 1) % n, b, 0);
        const k = RING_SECTOR_POINTS.findIndex(([x, y]) => x === a && y === b);
        return r!.vertices[1 + 6 * i + k]!;
      };
      for (let i = 0; i < n; i++) {
        // The sector's face is (EV, e_i, f_i, e_{i+1}) in its own winding from the EV's corner.
        const o = lv.faceOffsets[r!.faces[i]!]!;
        const c = r!.corners[i]!;
        expect([0, 1, 2, 3].map((k) => lv.faceVertices[o + ((c + k) & 3)])).toEqual([at(i, 0, 0), at(i, 1, 0), at(i, 1, 1), at(i, 0, 1)]);
        for (let a = 0; a <= 2; a++) {
          for (let b = 0; b <= 2; b++) {
            if (a < 2)
              expect(findEdge(lv, at(i, a, b), at(i, a + 1, b)), `sector ${i} (${a},${b})→(${a + 1},${b})`).toBeGreaterThanOrEqual(0);
            if (b < 2)
              expect(findEdge(lv, at(i, a, b), at(i, a, b + 1)), `sector ${i} (${a},${b})→(${a},${b + 1})`).toBeGreaterThanOrEqual(0);
          }
        }
      }
      // Not a ring around any other vertex of the mesh (all regular or on its border).
      for (let w = 0; w < lv.numVertices; w++) if (w !== v) expect(sectorRing(lv, w)).toBeNull();
    }
  });

  test('creased rings and boundary rings are not smooth rings', () => {
    // The creased cube: its top corners carry semisharp edges and corner 0 is sharp; only the
    // three other bottom corners stay smooth. A grid's irregular vertices are on its boundary.
    const creased = ringMeshes(creasedCubeCage());
    expect(creased.length).toBe(8);
    expect(creased.filter(([lv, v]) => sectorRing(lv, v)).length).toBe(3);
    for (const [lv, v] of ringMeshes(gridCage(4))) expect(sectorRing(lv, v)).toBeNull();
  });
});

describe('the descent of smooth rings', () => {
  test('Big Guy: every ring region is a ring cell, no derived point, tables under 1 MB', () => {
    const file = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'models', 'bigguy.obj');
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    const d = compileDescent(plan);
    expect(d.pointOffsets.length - 1).toBe(0);
    expect(d.rings.length / RING_STRIDE).toBeGreaterThan(100);
    let ringCells = 0;
    for (let c = 0; c < d.cells.length; c += cellSize(d.cells[c]!, d.cells[c + 5])) if (d.cells[c] === CellKind.Ring) ringCells++;
    expect(ringCells).toBe(Array.from(plan.regionKind).filter((k) => k === 2).length);
    expect(descentBytes(d)).toBeLessThan(1_000_000);
    // Sector threads: one per sector of every ring, rings with more steps first.
    let sectors = 0;
    for (let r = 0; r < d.rings.length / RING_STRIDE; r++) sectors += d.rings[RING_STRIDE * r]!;
    expect(d.ringThreads.length).toBe(sectors);
    for (let s = 1; s < d.ringStepThreads.length; s++) expect(d.ringStepThreads[s]!).toBeLessThanOrEqual(d.ringStepThreads[s - 1]!);
  });
});

describe('ringPatchLattice', () => {
  test('the 4 × 4 grid around each quadrant, for each EV corner: the face frame turned onto the sector', () => {
    // Face-frame lattice point (X, Y) of the cell [0, 2]² in sector coordinates (a toward corner
    // k0 + 1, b toward k0 + 3), by hand: k0 = 0 (X, Y), 1 (Y, 2 − X), 2 (2 − X, 2 − Y), 3 (2 − Y, X).
    const turn = [
      (X: number, Y: number) => [X, Y],
      (X: number, Y: number) => [Y, 2 - X],
      (X: number, Y: number) => [2 - X, 2 - Y],
      (X: number, Y: number) => [2 - Y, X],
    ];
    const out = new Int32Array(32);
    for (let k0 = 0; k0 < 4; k0++) {
      for (const [qx, qy] of [
        [0, 0],
        [1, 0],
        [0, 1],
        [1, 1],
      ]) {
        out.fill(99);
        ringPatchLattice(k0, qx!, qy!, out);
        const want: number[] = [];
        for (let gj = 0; gj < 4; gj++) for (let gi = 0; gi < 4; gi++) want.push(...turn[k0]!(qx! - 1 + gi, qy! - 1 + gj));
        expect(Array.from(out), `k0 ${k0} quadrant (${qx}, ${qy})`).toEqual(want);
      }
    }
  });
  test('CORNER_X, CORNER_Y and QUADRANT_CORNER: corner k at its (u, v), quadrant (qx, qy) at corner (qx, qy)', () => {
    expect([0, 1, 2, 3].map((k) => [CORNER_X[k], CORNER_Y[k]])).toEqual([
      [0, 0],
      [1, 0],
      [1, 1],
      [0, 1],
    ]);
    for (let q = 0; q < 4; q++) expect([CORNER_X[QUADRANT_CORNER[q]!], CORNER_Y[QUADRANT_CORNER[q]!]]).toEqual([q & 1, q >> 1]);
  });
});
