/**
 * The fast CPU tessellator's ring iteration (src/cpu/rings.ts FastRings) against the descent
 * mirror's (DescentEvaluator.setCage, ring.wgsl's line-for-line mirror): every ring point —
 * blocks, the sectors' limit points, the EV's limit points and normal, and the per-sector unit
 * normals at the last block that the innermost ring cells blend — the same to rounding.
 */
import { describe, expect, test } from 'vitest';
import { FastRings } from '../../src/cpu/rings.js';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

describe('FastRings = the mirror ring pass', () => {
  test.each(['cube', 'pyramid'])('built-in %s', (name) => {
    const cage = BUILTIN_CAGES[name as keyof typeof BUILTIN_CAGES]();
    for (const finestLevel of [10, 3]) {
      const plan = buildPlan(cage, { finestLevel });
      const descent = compileDescent(plan);
      const mirror = new DescentEvaluator(plan, descent, cage.positions);
      const ref = mirror.points;
      const P = Float64Array.from(ref);
      const from = 3 * descent.ringPointBase;
      P.fill(0, from);
      new FastRings(descent).run(P);
      expect(descent.numRingPoints).toBeGreaterThan(0);
      let scale = 0;
      for (let k = 0; k < ref.length; k++) scale = Math.max(scale, Math.abs(ref[k]!));
      let worst = 0;
      for (let k = from; k < ref.length; k++) worst = Math.max(worst, Math.abs(P[k]! - ref[k]!));
      expect(worst / scale, `${name}, finest level ${finestLevel}`).toBeLessThan(1e-12);
    }
  });
});
