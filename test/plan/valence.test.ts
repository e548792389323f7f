/**
 * Cost linear in valence (issue 25): a pole of valence n costs O(n) in the plan build, the
 * descent compile and the CPU tessellation — per face, the same at valence 64 and 512. Before,
 * every cell near a pole extracted its own O(n) neighbourhood (the descent held O(n²) points, the
 * CPU evaluator rebuilt O(n) meshes per face) and every cell at it walked its O(n) ring.
 * Sized to run in seconds; bench/scaling.mjs --valence measures 8 … 10,000.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { poleCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { compileDescent, descentBytes } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';

const faces = (c: Cage) => c.faceOffsets.length - 1;

/**
 * Per face: the work of the descent compile (faces of the local meshes it extracts) and of the
 * CPU tessellation at 4×4 (vertices of the local meshes the evaluator builds), both counted, and
 * the milliseconds of plan build + tessellation.
 */
function costs(cage: Cage): { descent: number; evaluator: number; ms: number } {
  const t0 = performance.now();
  const plan = buildPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  tessellateUniform(plan, buildTopology(cage).level, ev, 4);
  const ms = performance.now() - t0;
  const descent = compileDescent(plan);
  expect(descentBytes(descent)).toBeGreaterThan(0);
  const n = faces(cage);
  return { descent: descent.extractedFaces / n, evaluator: ev.localVerticesBuilt / n, ms: ms / n };
}

describe('cost linear in valence', () => {
  for (const [name, rows] of [
    ['an open fan of quads', 0],
    ['a closed spindle (two poles, 4 rings)', 4],
  ] as const) {
    it(`${name}: per face, valence 384 costs what valence 48 does`, { timeout: 300_000 }, () => {
      costs(poleCage(16, rows)); // warm-up (JIT)
      const small = costs(poleCage(48, rows));
      const large = costs(poleCage(384, rows));
      console.log(
        `${name}, per face: descent compile ${small.descent.toFixed(0)} → ${large.descent.toFixed(0)} faces extracted, CPU evaluator ${small.evaluator.toFixed(0)} → ${large.evaluator.toFixed(0)} local vertices, plan + tessellation ${(1000 * small.ms).toFixed(0)} → ${(1000 * large.ms).toFixed(0)} µs`,
      );
      // Counted work, deterministic (quadratic grows 8× from 48 to 384).
      expect((large.descent + 1) / (small.descent + 1)).toBeLessThan(1.5); // + 1: a spindle's rings extract none
      expect(large.evaluator / small.evaluator).toBeLessThan(1.5);
      // Timing on a shared machine: loose, but quadratic would be about 8×.
      expect(large.ms / small.ms).toBeLessThan(4);
    });
  }
});
