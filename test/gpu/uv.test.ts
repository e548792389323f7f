/**
 * UVs on the GPU: a second GpuSubdivision over the UV cage's plan (src/eval/uv.ts) runs the
 * same subdivision and tessellation passes; its output is the CPU's tessellateUVUniform index
 * for index, UVs to float32 rounding — seams, corners-plus1 and the bilinear plans of mode all.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { buildUVPlan } from '../../src/eval/uv.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import type { FaceVaryingInterpolation } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { tessellateUVUniform } from '../../src/tess/uv.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, testDevice } from './device.js';

let device: GPUDevice;
beforeAll(async () => {
  if (NO_GPU) return;
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');

describe.skipIf(NO_GPU)('UV tessellation on the GPU', () => {
  const cases: [string, FaceVaryingInterpolation, number][] = [
    ['catmark_cube.obj', 'corners-plus1', 4],
    ['catmark_fvar_bound1.obj', 'none', 3],
    ['catmark_pyramid.obj', 'all', 4],
  ];
  test.each(cases)('%s (%s), K = %d', async (name, mode, K) => {
    const file = join(shapes, name);
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const { uv, plan } = buildUVPlan(cage, { mode });
    const base = buildTopology(uv.cage).level;
    const cpu = tessellateUVUniform(plan, base, new LimitEvaluator(plan, uv.cage.positions), K);
    const gpu = new GpuSubdivision(device, plan, base);
    try {
      gpu.setCage(uv.cage.positions);
      const enc = device.createCommandEncoder();
      gpu.encode(enc, { segments: K });
      device.queue.submit([enc.finish()]);
      const t = await gpu.readTessellation();
      expect(Array.from(t.triangles)).toEqual(Array.from(cpu.uvTriangles));
      let err = 0;
      for (let i = 0; i < cpu.uvs.length / 2; i++) {
        err = Math.max(err, Math.abs(t.positions[3 * i]! - cpu.uvs[2 * i]!), Math.abs(t.positions[3 * i + 1]! - cpu.uvs[2 * i + 1]!));
      }
      expect(err).toBeLessThan(2e-6);
    } finally {
      gpu.destroy();
    }
  }, 120_000);
});
