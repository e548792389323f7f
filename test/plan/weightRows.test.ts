import { describe, expect, it } from 'vitest';
import { gpuTables } from '../../src/gpu/subdivision.js';
import { cubeCage, torusCage } from '../../src/mesh/builtin.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { stencilEntryWeights } from '../../src/plan/stencils.js';
import { WeightRows } from '../../src/plan/weightRows.js';

describe('shared stencil weight rows', () => {
  it('an equal row is stored once; any difference (a weight, its bits, the length) is a new row', () => {
    const t = new WeightRows();
    const a = t.add([0.25, 0.5, 0.25]);
    expect(t.add([0.25, 0.5, 0.25])).toBe(a);
    const b = t.add([0.25, 0.5]);
    const c = t.add([0.25, 0.5, 0.25, 0]);
    const d = t.add([0.25, 0.5, 0.2500000000000001]);
    const z = t.add([0]);
    const nz = t.add([-0]);
    expect(new Set([a, b, c, d, z, nz]).size).toBe(6);
    expect(t.size).toBe(6);
    // Only the first n of a longer scratch row count.
    expect(t.add([0.25, 0.5, 0.25, 99], 3)).toBe(a);
    const w = t.take();
    expect(Array.from(w.subarray(a, a + 3))).toEqual([0.25, 0.5, 0.25]);
    expect(Array.from(w.subarray(d, d + 3))).toEqual([0.25, 0.5, 0.2500000000000001]);
    expect(Object.is(w[nz], -0)).toBe(true);
    expect(Object.is(w[z], 0)).toBe(true);
  });

  it('survives growing its hash table: thousands of rows, each found again at its offset', () => {
    const t = new WeightRows();
    const at: number[] = [];
    for (let i = 0; i < 5000; i++) at.push(t.add([i / 7, 1 - i / 7, i % 3]));
    for (let i = 0; i < 5000; i++) expect(t.add([i / 7, 1 - i / 7, i % 3])).toBe(at[i]);
    expect(t.size).toBe(5000);
    const w = t.take();
    expect(w.length).toBe(15000);
    for (let i = 0; i < 5000; i += 499) expect(w[at[i]! + 1]).toBe(1 - i / 7);
  });

  it('a cage has far fewer rows than points, and each point reads its own stencil back', () => {
    const plan = buildPlan(torusCage());
    const points = plan.stencilOffsets.length - 1;
    const entries = plan.stencilVertices.length;
    expect(plan.stencilWeightRows.length).toBeLessThan(entries / 4);
    const w = stencilEntryWeights(plan);
    expect(w.length).toBe(entries);
    for (let i = 0; i < points; i++) {
      let s = 0;
      for (let k = plan.stencilOffsets[i]!; k < plan.stencilOffsets[i + 1]!; k++) s += w[k]!;
      expect(Math.abs(s - 1)).toBeLessThan(1e-14);
    }
  });

  it("the GPU's stencil table: float32 rows stored once, each entry's weight the plan's or the descent's, narrowed", () => {
    for (const [cage, big] of [
      [torusCage(), true],
      [cubeCage(), false],
    ] as const) {
      const plan = buildPlan(cage);
      const d = compileDescent(plan);
      const t = gpuTables(plan, d, 1 << 20).stencils;
      const rows = t.offsets.length - 1;
      expect(rows).toBe(d.numPlanPoints + d.pointOffsets.length - 1);
      expect(t.weights.length).toBeLessThan(big ? t.sources.length / 4 : t.sources.length);
      const planWeights = stencilEntryWeights(plan);
      const entries = plan.stencilVertices.length;
      for (let r = 0; r < rows; r++) {
        for (let k = t.offsets[r]!; k < t.offsets[r + 1]!; k++) {
          const want = k < entries ? planWeights[k]! : d.pointWeights[k - entries]!;
          expect(t.weights[t.weightOffsets[r]! + k - t.offsets[r]!]).toBe(Math.fround(want));
        }
      }
    }
  });
});

describe('shared weight rows of float32 (the patches line sharpnesses)', () => {
  it('rows equal as float32 are one row; the table is float32; rows longer than the 16-entry scratch row', () => {
    const t = new WeightRows(Float32Array);
    const a = t.add([0.1, 0.2, 0.7]);
    // Different doubles, the same floats: one row.
    expect(t.add([Math.fround(0.1), Math.fround(0.2), Math.fround(0.7)])).toBe(a);
    expect(t.add([0.1 + 1e-12, 0.2, 0.7])).toBe(a);
    const b = t.add([0.1, 0.2, 0.7000001]);
    expect(b).not.toBe(a);
    const long = Array.from({ length: 20 }, (_, i) => i / 3);
    const c = t.add(long);
    const d = t.add(long.slice(0, 17));
    expect(t.add(long.map((x) => Math.fround(x)))).toBe(c);
    expect(t.add([...long, 9], 20)).toBe(c);
    expect(new Set([a, b, c, d]).size).toBe(4);
    expect(t.size).toBe(4);
    const w = t.take();
    expect(w).toBeInstanceOf(Float32Array);
    expect(w.length).toBe(3 + 3 + 20 + 17);
    expect(Array.from(w.subarray(c, c + 20))).toEqual(long.map((x) => Math.fround(x)));
    expect(Array.from(w.subarray(d, d + 17))).toEqual(long.slice(0, 17).map((x) => Math.fround(x)));
    expect(Array.from(w.subarray(a, a + 3))).toEqual([0.1, 0.2, 0.7].map((x) => Math.fround(x)));
  });

  it('rows that are prefixes of each other are different rows, each found again at its own offset', () => {
    // 600 rows 1/7, 2/7, … k/7 of every length k, longest first (so that a shorter row's probe
    // meets longer rows that start as it does): rows end to end, row k after rows 600 … k + 1.
    const t = new WeightRows();
    const row = (k: number) => Array.from({ length: k }, (_, i) => (i + 1) / 7);
    const at = (k: number) => (600 * 601) / 2 - (k * (k + 1)) / 2;
    for (let k = 600; k >= 1; k--) expect(t.add(row(k))).toBe(at(k));
    for (let k = 1; k <= 600; k++) expect(t.add(row(k))).toBe(at(k));
    // A longer scratch row, only its first n counted.
    for (let k = 1; k <= 600; k += 37) expect(t.add(row(600), k)).toBe(at(k));
    expect(t.size).toBe(600);
  });

  it('offsets are where each row starts, rows end to end in order of first sight', () => {
    const t = new WeightRows();
    expect(t.add([1, 2])).toBe(0);
    expect(t.add([3])).toBe(2);
    expect(t.add([1, 2])).toBe(0);
    expect(t.add([4, 5, 6])).toBe(3);
    expect(t.add([3])).toBe(2);
    expect(t.add([])).toBe(6);
    expect(t.add([])).toBe(6);
    expect(t.size).toBe(4);
    expect(Array.from(t.take())).toEqual([1, 2, 3, 4, 5, 6]);
  });
});
