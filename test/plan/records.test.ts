/**
 * The descent's record format (src/plan/records.ts): each cell kind's record length, the ring
 * points' extra-slot layout, and a compiled descent read back with them — every cell record
 * walked by `cellSize` lands on the next record and ends at the table's end, every region's root
 * cell is a record start, and every ring's points add up to the descent's ring point count.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import type { Cage } from '../../src/mesh/cage.js';
import { cubeCage, creasedCubeCage, gridCage } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent, ringPointCount } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import {
  CellKind,
  LINE_DEPTH,
  NO_LINES,
  RING_NORMAL_SLOT,
  RING_SECTOR_LIMITS,
  RING_STRIDE,
  cellSize,
  ringSectorGregory,
  ringSectorNormal,
} from '../../src/plan/records.js';

/** A shared cage whose descent has every kind of cell, splits with a corner mask among them. */
function gregoryTest4(): Cage {
  const file = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv', 'catmark_gregory_test4.obj');
  return parseObj(readFileSync(file, 'utf8'), { file }).cage;
}

describe('cell records', () => {
  it('each kind is as long as its fields: patch 2, inner 14, ring 4, split 6 or 18 with a corner mask', () => {
    expect(CellKind).toEqual({ Patch: 1, Split: 2, Inner: 3, Ring: 4 });
    expect(cellSize(CellKind.Patch)).toBe(2);
    expect(cellSize(CellKind.Inner)).toBe(14);
    expect(cellSize(CellKind.Ring)).toBe(4);
    expect(cellSize(CellKind.Split)).toBe(6);
    expect(cellSize(CellKind.Split, 0)).toBe(6);
    for (const mask of [1, 5, 15]) expect(cellSize(CellKind.Split, mask)).toBe(18);
    // The mask is read for a split only.
    expect(cellSize(CellKind.Patch, 15)).toBe(2);
    expect(cellSize(CellKind.Inner, 15)).toBe(14);
    expect(cellSize(CellKind.Ring, 15)).toBe(4);
    for (const kind of [0, 5, -1]) expect(() => cellSize(kind)).toThrow(new Error(`cellSize: unknown cell kind ${kind}`));
  });

  it.each([
    ['cube', cubeCage],
    ['creased cube', creasedCubeCage],
    ['grid', () => gridCage(4)],
    ['catmark_gregory_test4', gregoryTest4],
  ])("the %s's descent walks record by record to the table's end, each region's root a record", (_, cage) => {
    const plan = buildPlan(cage());
    const d = compileDescent(plan);
    const starts = new Set<number>();
    let c = 0;
    while (c < d.cells.length) {
      starts.add(c);
      expect([1, 2, 3, 4]).toContain(d.cells[c]);
      c += cellSize(d.cells[c]!, d.cells[c + 5]);
    }
    expect(c).toBe(d.cells.length);
    for (const root of d.regionCell) if (root >= 0) expect(starts.has(root)).toBe(true);
    // A split's children are records too.
    for (const s of starts) {
      if (d.cells[s] !== CellKind.Split) continue;
      for (let q = 1; q <= 4; q++) if (d.cells[s + q]! >= 0) expect(starts.has(d.cells[s + q]!)).toBe(true);
    }
  });

  it('catmark_gregory_test4 holds every kind, and splits with and without a corner mask', () => {
    const seen = new Set<string>();
    for (const cage of [gregoryTest4()]) {
      const d = compileDescent(buildPlan(cage));
      for (let c = 0; c < d.cells.length; c += cellSize(d.cells[c]!, d.cells[c + 5])) {
        seen.add(d.cells[c] === CellKind.Split ? `split ${d.cells[c + 5] === 0 ? 0 : 'mask'}` : `${d.cells[c]}`);
      }
    }
    expect([...seen].sort()).toEqual(['1', '3', '4', 'split 0', 'split mask']);
  });
});

describe('ring records', () => {
  it("a ring's extra points: 3, then 4 limit points per sector, 2 normals per sector, 20 Gregory points per sector", () => {
    expect([RING_STRIDE, RING_NORMAL_SLOT, RING_SECTOR_LIMITS, NO_LINES, LINE_DEPTH]).toEqual([9, 2, 3, 255, 2]);
    for (const n of [3, 5, 8]) {
      expect(ringSectorNormal(n, 0, 0)).toBe(RING_SECTOR_LIMITS + 4 * n);
      for (let i = 0; i < n; i++) {
        expect(ringSectorNormal(n, i, 0)).toBe(3 + 4 * n + 2 * i);
        expect(ringSectorNormal(n, i, 1)).toBe(3 + 4 * n + 2 * i + 1);
        expect(ringSectorGregory(n, i)).toBe(3 + 6 * n + 20 * i);
      }
      // The Gregory patches follow the last normal and end at the ring's last extra point.
      expect(ringSectorGregory(n, 0)).toBe(ringSectorNormal(n, n - 1, 1) + 1);
      expect(ringSectorGregory(n, n - 1) + 20).toBe(ringPointCount(n, 0));
    }
  });

  it("the cube's rings: their points, block by block and then the extra ones, are the descent's ring points", () => {
    const d = compileDescent(buildPlan(cubeCage()));
    const rings = d.rings.length / RING_STRIDE;
    expect(rings).toBe(8);
    let total = 0;
    for (let r = 0; r < rings; r++) {
      const n = d.rings[RING_STRIDE * r]!;
      expect(n).toBe(3);
      expect(d.rings[RING_STRIDE * r + 4]).toBe(total);
      total += ringPointCount(n, d.rings[RING_STRIDE * r + 2]!);
    }
    expect(d.numRingPoints).toBe(total);
  });
});
