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
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { CpuThreads } from '../../src/node/cpuThreads.js';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import type { Cage } from '../../src/mesh/cage.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { RING_STRIDE } from '../../src/plan/records.js';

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

describe('a uniform or adaptive frame steps the rings only as deep as it reads', () => {
  const same = (a: Float64Array | Uint32Array, b: Float64Array | Uint32Array) =>
    Buffer.from(a.buffer, a.byteOffset, a.byteLength).equals(Buffer.from(b.buffer, b.byteOffset, b.byteLength));
  test.each(['catmark_pole8', 'catmark_hole_test1'])('%s: the bytes of the full pass', { timeout: 120_000 }, async (name) => {
    const file = `../shared/meshes/opensubdiv/${name}.obj`;
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const moved = cage.positions.map((x, i) => x + 0.03 * Math.sin(3 * i));
    const full = new CpuTessellator(plan, moved, descent); // the constructor's pass is complete
    const one = new CpuTessellator(plan, cage.positions, descent);
    const pool = new CpuThreads(plan, cage.positions, { descent, threads: 2, minWorkPerThread: 0 });
    try {
      const box = bounds(moved);
      const camera = frameCamera(box.min, box.max, 400, 300);
      const factors = full.factors({
        viewProjection: viewProjection(camera, 400, 300),
        eye: camera.eye,
        width: 400,
        height: 300,
        errorPx: 0.5,
      });
      for (const K of [2, 4, 8]) {
        const want = full.uniform(K);
        one.setCage(moved);
        pool.setCage(moved);
        const got = [one.uniform(K), await pool.uniform(K)];
        // Short of the rings' deepest blocks (the test would not hold the shortcut otherwise).
        const steps = one['fast'].ringSteps;
        expect(steps, `K = ${K}`).toBeLessThan(Number.POSITIVE_INFINITY);
        expect(steps).toBe(pool['fast'].ringSteps);
        for (const g of got) {
          expect(
            same(g.positions, want.positions) && same(g.normals, want.normals) && same(g.triangles, want.triangles),
            `uniform K = ${K}`,
          ).toBe(true);
        }
        // The next adaptive frame steps the rings on from there, as deep as its factors read (on the pool's threads): the full pass's bytes.
        const wantA = full.adaptive(factors);
        for (const g of [one.adaptive(factors), await pool.adaptive(factors)]) {
          expect(same(g.positions, wantA.positions) && same(g.normals, wantA.normals), `adaptive after K = ${K}`).toBe(true);
        }
        expect(one['fast'].ringSteps).toBe(Math.max(steps, one['fast'].adaptiveRingSteps(factors)));
      }
      // An adaptive frame first, at a coarse and a fine view: its own steps (short of the full
      // pass at the coarse one), the full pass's bytes; a read of the points completes the pass.
      let fullSteps = 0;
      for (let r = 0; r < descent.rings.length / RING_STRIDE; r++) fullSteps = Math.max(fullSteps, descent.rings[RING_STRIDE * r + 2]! - 1);
      for (const errorPx of [4, 0.5, 0.05]) {
        const f = full.factors({ viewProjection: viewProjection(camera, 400, 300), eye: camera.eye, width: 400, height: 300, errorPx });
        const wantA = full.adaptive(f);
        one.setCage(moved);
        pool.setCage(moved);
        const got = [one.adaptive(f), await pool.adaptive(f)];
        const steps = one['fast'].ringSteps;
        expect(steps, `${errorPx} px`).toBe(one['fast'].adaptiveRingSteps(f));
        expect(pool['fast'].ringSteps).toBe(steps);
        if (errorPx === 4) expect(steps, 'a coarse view stops short').toBeLessThan(fullSteps);
        for (const g of got) {
          expect(
            same(g.positions, wantA.positions) && same(g.normals, wantA.normals) && same(g.triangles, wantA.triangles),
            `adaptive first, ${errorPx} px (${steps} of ${fullSteps} steps)`,
          ).toBe(true);
        }
        expect(same(one.surface.points, full.surface.points), 'the points read: the full pass').toBe(true);
      }
    } finally {
      await pool.close();
    }
  });
});
