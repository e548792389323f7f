/**
 * The fast CPU tessellator's ring iteration (src/cpu/rings.ts FastRings) against the descent
 * mirror's (DescentEvaluator.setCage, ring.wgsl's line-for-line mirror): every ring point —
 * blocks, the sectors' limit points, the EV's limit points and normal, and the per-sector unit
 * normals at the last block that the innermost ring cells blend, the innermost cells' Gregory
 * points — the same bits (FastRings keeps the mirror's sums in the mirror's order).
 */
import { readFileSync } from 'node:fs';
import { describe, expect, test } from 'vitest';
import { FastRings } from '../../src/cpu/rings.js';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import type { Cage } from '../../src/mesh/cage.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

/** Ring points (from the ring base) where FastRings' bits differ from the mirror's. */
function differingRingFloats(cage: Cage, finestLevel?: number): { floats: number; differing: number } {
  const plan = buildPlan(cage, finestLevel === undefined ? {} : { finestLevel });
  const descent = compileDescent(plan);
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const ref = mirror.points;
  const P = Float64Array.from(ref);
  const from = 3 * descent.ringPointBase;
  P.fill(0, from);
  new FastRings(descent).run(P);
  let differing = 0;
  for (let k = from; k < ref.length; k++) if (!Object.is(P[k], ref[k])) differing++;
  return { floats: ref.length - from, differing };
}

describe('FastRings = the mirror ring pass', () => {
  test.each(['cube', 'pyramid'])('built-in %s', (name) => {
    const cage = BUILTIN_CAGES[name as keyof typeof BUILTIN_CAGES]();
    for (const finestLevel of [10, 3]) {
      const r = differingRingFloats(cage, finestLevel);
      expect(r.floats).toBeGreaterThan(0);
      expect(r.differing, `${name}, finest level ${finestLevel}`).toBe(0);
    }
  });

  // Valence 8 (the Gregory points' per-ring cosine table), rings beside holes.
  test.each(['catmark_pole8', 'catmark_hole_test1'])('%s', (name) => {
    const file = `../shared/meshes/opensubdiv/${name}.obj`;
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const r = differingRingFloats(cage);
    expect(r.floats).toBeGreaterThan(0);
    expect(r.differing).toBe(0);
  });
});
