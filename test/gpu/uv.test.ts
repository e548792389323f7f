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
import { prepareSurface } from '../../src/gpu/gpuSurface.js';
import { renderToRgb } from '../../src/node/renderPng.js';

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
  test.each(cases)(
    '%s (%s), K = %d',
    async (name, mode, K) => {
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
    },
    120_000,
  );
});

describe.skipIf(NO_GPU)('textured rendering', () => {
  test('uv checkerboard and a texture, UVs from the UV GpuSubdivision (through the surface façade)', async () => {
    const file = join(shapes, 'catmark_cube.obj');
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const surface = prepareSurface(device, cage);
    try {
      const box = await surface.measureBounds(6, { uvs: true });
      expect(surface.buffers.uvStride).toBe(6);
      const buffers = { ...surface.buffers, bounds: box };
      const camera = { eye: [2, 1.6, 2.6] as [number, number, number] };
      const checker = await renderToRgb(device, buffers, { width: 64, height: 64, camera, colorMode: 'uv' });
      // Both check colours appear: bluish (b > r + 40) and light (all channels > 150).
      let blue = 0,
        light = 0;
      for (let i = 0; i < checker.length; i += 3) {
        if (checker[i + 2]! > checker[i]! + 40) blue++;
        else if (checker[i]! > 150 && checker[i + 1]! > 150 && checker[i + 2]! > 150 && checker[i]! < 250) light++;
      }
      expect(blue).toBeGreaterThan(100);
      expect(light).toBeGreaterThan(100);
      const red = await renderToRgb(device, buffers, {
        width: 32,
        height: 32,
        camera,
        colorMode: 'texture',
        texture: { width: 1, height: 1, rgba: Uint8Array.of(255, 0, 0, 255) },
      });
      const centre = 3 * (16 * 32 + 16);
      expect(red[centre]!).toBeGreaterThan(100);
      expect(red[centre + 1]!).toBeLessThan(60);
      expect(red[centre + 2]!).toBeLessThan(60);
    } finally {
      surface.destroy();
    }
  }, 120_000);
});
