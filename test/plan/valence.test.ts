/**
 * Cost linear in valence and in face size (issue 25): a pole of valence n and an n-gon each cost
 * O(n) in the plan build, the descent compile and the CPU tessellation — per face, the same at
 * n = 48 and 384 (poles) or 50 and 800 (n-gons). Before, every cell near a pole extracted its own
 * O(n) neighbourhood (the descent held O(n²) points, the CPU evaluator rebuilt O(n) meshes per
 * face), every cell at it walked its O(n) ring, and every plan point near an n-gon held all n
 * of its corners in its stencil (O(n²) weights: a 1,000-gon took 14 s to plan). Work is counted,
 * not timed; bench/scaling.mjs --valence measures 8 … 10,000 and n-gons to 100,000 corners.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { poleCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { compileDescent, descentBytes } from '../../src/plan/descent.js';
import { type PlanOptions, SHARED_STENCIL_SIZE, buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';

/** An n-gon (a circle, alternately raised), and a fan of n triangles around it to a far vertex. */
function ngonCage(n: number): Cage {
  const p: number[] = [];
  for (let i = 0; i < n; i++) p.push(Math.cos((2 * Math.PI * i) / n), Math.sin((2 * Math.PI * i) / n), i % 2 ? 0.1 : 0);
  p.push(0, 0, 1);
  const f: number[][] = [Array.from({ length: n }, (_, i) => i)];
  for (let i = 0; i < n; i++) f.push([n, (i + 1) % n, i]);
  return makeCage(p, f);
}

/**
 * Per ptex face: the work of the plan build (stencil entries, a sum of weights per frame on the
 * GPU and the CPU), of the descent compile (faces of the local meshes it extracts), of the CPU
 * tessellation at 4×4 (vertices of the local meshes the evaluator builds) and of the GPU's
 * subdivision pass per frame (stencil entries of plan and derived points, ring points), all counted.
 */
function costs(cage: Cage, opts: PlanOptions = {}): { stencil: number; descent: number; evaluator: number; gpu: number } {
  const plan = buildPlan(cage, opts);
  const ev = new LimitEvaluator(plan, cage.positions);
  tessellateUniform(plan, buildTopology(cage).level, ev, 4);
  const descent = compileDescent(plan);
  expect(descentBytes(descent)).toBeGreaterThan(0);
  const n = plan.ptexDepth.length;
  // The GPU's subdivision pass: plan and derived stencil entries, plus the ring points it iterates.
  const gpu = plan.stencilVertices.length + descent.pointSources.length + descent.numRingPoints;
  return {
    stencil: plan.stencilVertices.length / n,
    descent: descent.extractedFaces / n,
    evaluator: ev.localVerticesBuilt / n,
    gpu: gpu / n,
  };
}

describe('cost linear in valence', () => {
  for (const [name, rows] of [
    ['an open fan of quads', 0],
    ['a closed spindle (two poles, 4 rings)', 4],
  ] as const) {
    it(`${name}: per face, valence 384 costs what valence 48 does`, { timeout: 300_000 }, () => {
      const small = costs(poleCage(48, rows));
      const large = costs(poleCage(384, rows));
      console.log(
        `${name}, per face: stencil entries ${small.stencil.toFixed(1)} → ${large.stencil.toFixed(1)}, descent compile ${small.descent.toFixed(0)} → ${large.descent.toFixed(0)} faces extracted, CPU evaluator ${small.evaluator.toFixed(0)} → ${large.evaluator.toFixed(0)} local vertices, GPU subdivision ${small.gpu.toFixed(0)} → ${large.gpu.toFixed(0)} entries and ring points`,
      );
      // Counted work, deterministic (quadratic grows 8× from 48 to 384).
      expect(large.stencil / small.stencil).toBeLessThan(1.5);
      expect((large.descent + 1) / (small.descent + 1)).toBeLessThan(1.5); // + 1: a spindle's rings extract none
      expect(large.evaluator / small.evaluator).toBeLessThan(1.5);
      expect(large.gpu / small.gpu).toBeLessThan(1.5);
    });
  }
});

describe('cost linear in face size', () => {
  it('an n-gon in a fan of triangles: per ptex face, an 800-gon costs what a 50-gon does', { timeout: 300_000 }, () => {
    const small = costs(ngonCage(50));
    const large = costs(ngonCage(800));
    console.log(
      `n-gon, per ptex face: stencil entries ${small.stencil.toFixed(1)} → ${large.stencil.toFixed(1)}, descent compile ${small.descent.toFixed(1)} → ${large.descent.toFixed(1)} faces extracted, CPU evaluator ${small.evaluator.toFixed(1)} → ${large.evaluator.toFixed(1)} local vertices, GPU subdivision ${small.gpu.toFixed(0)} → ${large.gpu.toFixed(0)} entries and ring points`,
    );
    // Quadratic grows 16× from 50 to 800 (the stencils did: every stencil near the n-gon held its n corners).
    expect(large.stencil / small.stencil).toBeLessThan(1.5);
    expect((large.descent + 1) / (small.descent + 1)).toBeLessThan(1.5);
    expect((large.evaluator + 1) / (small.evaluator + 1)).toBeLessThan(1.5);
    expect(large.gpu / small.gpu).toBeLessThan(1.5);
    // Without shared rows, the stencils are the quadratic table they were.
    const expanded = costs(ngonCage(800), { stencilShareAbove: Number.POSITIVE_INFINITY });
    expect(expanded.stencil / large.stencil).toBeGreaterThan(20);
  });

  it('shared rows name only earlier waves and give the surface of the expanded stencils', () => {
    const lone = makeCage(Array.from({ length: 300 }, (_, i) => [Math.cos(i / 47.7), Math.sin(i / 47.7), i % 3 ? 0 : 0.2]).flat(), [
      Array.from({ length: 300 }, (_, i) => i),
    ]);
    for (const cage of [ngonCage(200), lone]) {
      const plan = buildPlan(cage);
      const flat = buildPlan(cage, { stencilShareAbove: Number.POSITIVE_INFINITY });
      expect(plan.pointWaveOffsets.length).toBeGreaterThan(2); // shared rows: more than one wave
      expect(flat.pointWaveOffsets).toEqual(Uint32Array.of(0, flat.stencilOffsets.length - 1));
      let most = 0;
      for (let i = 0; i + 1 < plan.stencilOffsets.length; i++) most = Math.max(most, plan.stencilOffsets[i + 1]! - plan.stencilOffsets[i]!);
      // A shared row (the n-gon's face point, a pole's vertex point) holds its O(n) weights once; no other row is that long.
      expect(most).toBeLessThan(400);
      const a = new LimitEvaluator(plan, cage.positions);
      const b = new LimitEvaluator(flat, cage.positions);
      const pa = new Float64Array(12);
      const pb = new Float64Array(12);
      let worst = 0;
      for (let p = 0; p < a.numPtexFaces; p += 7) {
        for (const [u, v] of [
          [0.5, 0.5],
          [0, 0],
          [0.9, 0.2],
        ] as const) {
          expect(a.evaluate(p, u, v, pa)).toBe(b.evaluate(p, u, v, pb));
          for (let k = 0; k < 12; k++) worst = Math.max(worst, Math.abs(pa[k]! - pb[k]!));
        }
      }
      expect(worst).toBeLessThan(1e-12);
    }
  });

  it(`ordinary cages have no shared rows: every stencil over cage vertices (at most ${SHARED_STENCIL_SIZE} entries)`, () => {
    const plan = buildPlan(poleCage(8, 2));
    expect(plan.pointWaveOffsets.length).toBe(2);
    for (const v of plan.stencilVertices) expect(v).toBeLessThan(plan.numBaseVertices);
  });
});
