/**
 * The short fuzz pass of `make test`: every property of properties.ts for 150 cases, with a
 * fixed seed so that CI cannot go red by chance (fast-check prints the seed and the shrunk case
 * of any failure). `make fuzz` (scripts/fuzz.mjs) runs the same properties for many more cases
 * with a fresh seed, in worker threads (worker.ts). The GPU passes are fuzzed here only (a few
 * cases: SwiftShader compiles each cage's pipelines), against the fast CPU tessellator.
 */
import fc from 'fast-check';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import type { Cage } from '../../src/mesh/cage.js';
import { requestNodeDevice } from '../../src/node/gpu.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import type { Tessellation } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { bboxDiagonal } from '../helpers.js';
import { PROPERTIES, Tally, type FuzzCamera, cameraArb, cameraSettings, tessCageArb, uniformSegments } from './properties.js';

const RUNS = 150;
const SEED = 20261212;
const tally = new Tally();

describe('fuzz', () => {
  for (const p of PROPERTIES) {
    // A loaded machine: the random topologies take 20 s here at load 20 (each case compiles a descent).
    it(`${p.name}: every case succeeds or ends in a CcError`, { timeout: 300_000 }, () => {
      tally.property = p.name;
      fc.assert(p.make(tally, false), { numRuns: Math.max(20, Math.round(RUNS * p.share)), seed: SEED });
      expect(tally.casesBy[p.name]).toBeGreaterThan(0);
    });
  }
});

it('fuzz outcomes: most cases get all the way through', () => {
  const total = Object.values(tally.outcomes).reduce((a, b) => a + b, 0);
  console.log(`fuzz: ${total} cases (seed ${SEED}), outcomes ${JSON.stringify(tally.outcomes)}`);
  expect(tally.outcomes.crash ?? 0).toBe(0);
  // Inputs are built to be mostly valid: if nearly everything errors out, the fuzzer tests nothing.
  expect(tally.outcomes.ok ?? 0).toBeGreaterThan(total / 3);
});

/** GPU_RUNS cases: each builds a GpuSubdivision (its pipelines compile on SwiftShader in seconds). */
const GPU_RUNS = 4;
const skipGpu = process.env.CCSUBDIV_NO_GPU === '1';

/** Same triangles index for index; positions within float32 rounding of the CPU's float64 (test/gpu/subdivision.test.ts: ≤ 3e-7 × diagonal measured on such cages). */
function expectGpuIsCpu(gpu: Tessellation, cpu: Tessellation, diag: number, what: string): void {
  expect(Array.from(gpu.triangles), `${what}: triangles`).toEqual(Array.from(cpu.triangles));
  expect(gpu.positions.length, `${what}: vertices`).toBe(cpu.positions.length);
  let max = 0;
  for (let i = 0; i < cpu.positions.length; i++) max = Math.max(max, Math.abs(gpu.positions[i]! - cpu.positions[i]!));
  expect(max / diag, `${what}: positions`).toBeLessThan(1e-5);
}

describe.skipIf(skipGpu)('fuzz: the GPU passes', () => {
  let device: GPUDevice;
  beforeAll(async () => {
    device = (await requestNodeDevice()).device;
  });
  afterAll(() => device?.destroy());

  it(`jittered closed cages, random K and cameras: GPU = CPU, uniform and adaptive (${GPU_RUNS} cases)`, { timeout: 600_000 }, async () => {
    let cases = 0;
    await fc.assert(
      fc.asyncProperty(tessCageArb, fc.integer({ min: 1, max: 6 }), cameraArb, async (cage: Cage, k: number, cam: FuzzCamera) => {
        cases++;
        const plan = buildPlan(cage);
        const descent = compileDescent(plan);
        const cpu = new CpuTessellator(plan, cage.positions, descent);
        const gpu = new GpuSubdivision(device, plan, buildTopology(cage).level, { descent, maxAdaptiveTriangles: 1 << 20 });
        const diag = bboxDiagonal(cage);
        try {
          device.pushErrorScope('validation');
          gpu.setCage(cage.positions);
          const K = uniformSegments(plan, k);
          let enc = device.createCommandEncoder();
          gpu.encode(enc, { segments: K });
          device.queue.submit([enc.finish()]);
          expectGpuIsCpu(await gpu.readTessellation(), cpu.uniform(K), diag, `uniform K = ${K}`);
          const settings = cameraSettings(cage.positions, cam);
          enc = device.createCommandEncoder();
          gpu.encodeAdaptive(enc, settings);
          device.queue.submit([enc.finish()]);
          expect((await gpu.readStats()).overflow).toBe(false);
          const got = await gpu.readTessellation();
          // The CPU tessellates the GPU's own factors (factor equality is test/gpu/adaptive.test.ts's).
          expectGpuIsCpu(got, cpu.adaptive(await gpu.readFactors()), diag, 'adaptive');
          expect((await device.popErrorScope())?.message ?? null).toBeNull();
        } finally {
          gpu.destroy();
        }
      }),
      { numRuns: GPU_RUNS, seed: SEED, endOnFailure: true },
    );
    expect(cases).toBeGreaterThanOrEqual(GPU_RUNS);
  });
});
