/**
 * docs/architecture.md, Testing 3: the GPU against its CPU mirror on every shared shape and model
 * (SwiftShader in CI). Uniform tessellation at K = 2: the same triangles index for index and
 * positions within float32 rounding of the CPU's; adaptive tessellation at the framed camera:
 * the GPU's output equals tessellateAdaptive run with the GPU's own factors, and the GPU's
 * factors (float32) are the CPU bound's (float64): identical but on the shapes listed in
 * FACTOR_DIFFS, where at most as many as measured differ, by 1 (a ceil at an integer boundary,
 * docs/adaptive.md, Factors; 2 on an even edge).
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { parseObj } from '../../src/mesh/obj.js';
import { requestNodeDevice } from '../../src/node/gpu.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { adaptiveFactors } from '../../src/tess/factors.js';
import { tessLayout, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { bboxDiagonal } from '../helpers.js';

const skip = process.env.CCSUBDIV_NO_GPU === '1';
const sharedMeshes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const files: string[] = [];
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (existsSync(dir)) for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}
/** Compile-time pathological (a valence-360 non-manifold pole; see test/eval/descent.test.ts): CCSUBDIV_FULL=1. */
const SLOW = new Set(['opensubdiv/catmark_nonman_quadpole360.obj']);
const full = process.env.CCSUBDIV_FULL === '1';
/**
 * Factors (of edges and faces) measured to differ between GPU and CPU at this file's view
 * (SwiftShader, commit of the ring bound): how many, and by at most how much — 1, or 2 on the
 * even edges of triangles and n-gons (a raw factor 1 apart, made even). Every other shape: none.
 */
const FACTOR_DIFFS: Record<string, [count: number, most: number]> = {
  'opensubdiv/catmark_car.obj': [2, 1],
  'opensubdiv/catmark_chaikin1.obj': [2, 1],
  'opensubdiv/catmark_cubes_infsharp.obj': [1, 1],
  'opensubdiv/catmark_fan.obj': [3, 1],
  'opensubdiv/catmark_tent.obj': [1, 1],
  'opensubdiv/catmark_val2_nonman.obj': [1, 2],
  'models/armorguy.obj': [10, 1],
  'models/imrod.obj': [1, 1],
  'models/suzanne_tri.obj': [1, 2],
};

let device: GPUDevice;
beforeAll(async () => {
  if (!skip) device = (await requestNodeDevice()).device;
});
afterAll(() => device?.destroy());

test('the shared shapes are there', () => expect(files.length).toBeGreaterThan(0));

const named = files.map((f) => [f.split('/').slice(-2).join('/'), f] as const);
const shapeTests = (name: string, file: string) => {
  test('GPU = CPU, uniform K = 2 and adaptive', { timeout: 600_000 }, async () => {
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const descent = compileDescent(plan);
    const gpu = new GpuSubdivision(device, plan, base, { descent, maxAdaptiveTriangles: 1 << 20 });
    const ev = new LimitEvaluator(plan, cage.positions);
    const diag = bboxDiagonal(cage);
    try {
      gpu.setCage(cage.positions);
      device.pushErrorScope('validation');
      const K = 2;
      let enc = device.createCommandEncoder();
      gpu.encode(enc, { segments: K });
      device.queue.submit([enc.finish()]);
      const got = await gpu.readTessellation();
      const want = tessellateUniform(plan, base, ev, K);
      expect(got.triangles).toEqual(want.triangles);
      let maxP = 0;
      for (let i = 0; i < want.positions.length; i++) maxP = Math.max(maxP, Math.abs(got.positions[i]! - want.positions[i]!));
      expect(maxP / diag, `${name}: uniform positions`).toBeLessThan(5e-5);

      const box = bounds(want.positions.length ? want.positions : cage.positions);
      const camera = frameCamera(box.min, box.max, 320, 240);
      enc = device.createCommandEncoder();
      const settings = { viewProjection: viewProjection(camera, 320, 240), eye: camera.eye, width: 320, height: 240, errorPx: 1 };
      gpu.encodeAdaptive(enc, settings);
      device.queue.submit([enc.finish()]);
      const stats = await gpu.readStats();
      expect(stats.overflow).toBe(false);
      const adaptive = await gpu.readTessellation();
      const factors = await gpu.readFactors();
      const cpuFactors = adaptiveFactors(plan, base, tessLayout(plan, base), new DescentEvaluator(plan, descent, cage.positions), settings);
      let differ = 0;
      let most = 0;
      const count = (a: Uint32Array, b: Uint32Array) => {
        for (let i = 0; i < a.length; i++) {
          const d = Math.abs(a[i]! - b[i]!);
          if (d) differ++;
          most = Math.max(most, d);
        }
      };
      count(factors.edge, cpuFactors.edge);
      count(factors.face, cpuFactors.face);
      if (differ) console.log(`${name}: ${differ} factors differ (at most by ${most})`);
      const [allowed, by] = FACTOR_DIFFS[name] ?? [0, 0];
      expect(differ, `${name}: GPU factors that differ from the CPU's`).toBeLessThanOrEqual(allowed);
      expect(most, `${name}: GPU factors against the CPU's`).toBeLessThanOrEqual(by);
      const cpu = tessellateAdaptive(plan, base, ev, factors);
      expect(adaptive.triangles).toEqual(cpu.triangles);
      let maxA = 0;
      // Only vertices the triangles use: a culled face's unreferenced edge samples are still written, equally.
      for (let i = 0; i < cpu.positions.length; i++) maxA = Math.max(maxA, Math.abs(adaptive.positions[i]! - cpu.positions[i]!));
      expect(maxA / diag, `${name}: adaptive positions`).toBeLessThan(5e-5);
      expect((await device.popErrorScope())?.message ?? null).toBeNull();
    } finally {
      gpu.destroy();
    }
  });
};
describe.skipIf(skip).each(named.filter(([n]) => !SLOW.has(n)))('%s', shapeTests);
// Reported as skipped, not left out, unless CCSUBDIV_FULL=1 runs them.
describe.skipIf(skip || !full).each(named.filter(([n]) => SLOW.has(n)))('%s (slow to compile: CCSUBDIV_FULL=1)', shapeTests);
