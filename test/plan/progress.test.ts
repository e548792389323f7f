/**
 * The optional progress reports of buildPlan, compileDescent and planSurface (what the viewer's
 * loader worker turns into its progress bar): each stage from 0 to exactly 1 in order, a bounded
 * number of calls, and the same tables as without a callback. And gpuTables (the GPU tables
 * built ahead) against what a GpuSubdivision builds itself: the same bytes on the GPU.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { planSurface } from '../../src/gpu/gpuSurface.js';
import { GpuSubdivision, gpuTables, pointsPerBinding } from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES, gridCage } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { NO_GPU, expectNoGpuErrors, testDevice } from '../gpu/device.js';

/** The calls a callback got, as [stage, fraction]. */
function recorder() {
  const calls: [string, number][] = [];
  return { calls, onProgress: (stage: string, fraction: number) => void calls.push([stage, fraction]) };
}

/** Stages in order of first call, each with non-decreasing fractions in [0, 1] ending at 1. */
function checkStages(calls: [string, number][], want: string[]): void {
  const stages = [...new Set(calls.map((c) => c[0]))];
  expect(stages).toEqual(want);
  for (const s of want) {
    const f = calls.filter((c) => c[0] === s).map((c) => c[1]);
    expect(f[0]).toBe(0);
    expect(f[f.length - 1]).toBe(1);
    for (let i = 1; i < f.length; i++) expect(f[i]!).toBeGreaterThanOrEqual(f[i - 1]!);
    // About 64 reports per stage plus the last, however big the cage.
    expect(f.length).toBeLessThanOrEqual(66);
  }
  // Stages do not interleave: once the next begins, the last is done.
  for (let i = 1; i < calls.length; i++) if (calls[i]![0] !== calls[i - 1]![0]) expect(calls[i - 1]![1]).toBe(1);
}

describe('progress reports', () => {
  const cage = gridCage(30);

  it('buildPlan reports plan then stencils, and builds the same plan as without a callback', () => {
    const r = recorder();
    const plan = buildPlan(cage, { onProgress: r.onProgress });
    checkStages(r.calls, ['plan', 'stencils']);
    const { base: _a, ...withProgress } = plan;
    const { base: _b, ...without } = buildPlan(cage);
    expect(withProgress).toEqual(without);
  });

  it('compileDescent reports descent, with the same tables as without', () => {
    const cube = BUILTIN_CAGES['creased-cube']!();
    const plan = buildPlan(cube);
    const r = recorder();
    const d = compileDescent(plan, { onProgress: r.onProgress });
    checkStages(r.calls, ['descent']);
    expect(d).toEqual(compileDescent(plan));
  });

  it("planSurface passes it on, the UV channel's stages prefixed 'uv '", () => {
    const strip = ['v 0 0 0', 'v 1 0 0', 'v 1 1 0', 'v 0 1 0', 'v 2 0 0', 'v 2 1 0', 'vt 0 0', 'vt 1 0', 'vt 1 1', 'vt 0 1'];
    strip.push('vt 0 0', 'vt 1 0', 'vt 1 1', 'vt 0 1', 'f 1/1 2/2 3/3 4/4', 'f 2/5 5/6 6/7 3/8');
    const withUVs = parseObj(strip.join('\n')).cage;
    const r = recorder();
    const sp = planSurface(withUVs, { onProgress: r.onProgress });
    expect(sp.uv).not.toBe(null);
    checkStages(r.calls, ['plan', 'stencils', 'uv plan', 'uv stencils']);
    const none = recorder();
    planSurface(BUILTIN_CAGES.torus!(), { onProgress: none.onProgress });
    checkStages(none.calls, ['plan', 'stencils']);
  });
});

describe.skipIf(NO_GPU)('GPU tables built ahead', () => {
  let device: GPUDevice;
  beforeAll(async () => {
    device = (await testDevice()).device;
  });
  afterAll(() => device?.destroy());

  it('a GpuSubdivision given gpuTables outputs the same bytes as one that builds its own; tables for other limits are rebuilt', async () => {
    const cage = BUILTIN_CAGES['creased-cube']!();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const chunk = pointsPerBinding(device.limits);
    const run = async (tables?: ReturnType<typeof gpuTables>) =>
      expectNoGpuErrors(device, async () => {
        const g = new GpuSubdivision(device, plan, plan.base, { descent, ...(tables ? { tables } : {}) });
        g.setCage(cage.positions);
        const enc = device.createCommandEncoder();
        g.encode(enc, { segments: 6 });
        device.queue.submit([enc.finish()]);
        const t = await g.readTessellation();
        g.destroy();
        return [Buffer.from(t.positions.buffer).toString('base64'), Buffer.from(t.triangles.buffer).toString('base64')];
      });
    const own = await run();
    expect(await run(gpuTables(plan, descent, chunk))).toEqual(own);
    // Laid out for a different binding size: not used (a wrong plan table would give other bytes).
    const other = gpuTables(plan, descent, chunk - 1);
    other.planTable = new Uint32Array(other.planTable.length); // would draw garbage if it were used
    expect(await run(other)).toEqual(own);
    // Used when it matches: a zeroed table changes the output (so the test above can fail).
    const zeroed = gpuTables(plan, descent, chunk);
    zeroed.planTable = new Uint32Array(zeroed.planTable.length);
    expect(await run(zeroed)).not.toEqual(own);
  });
});
