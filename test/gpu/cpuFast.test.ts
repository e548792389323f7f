/**
 * The fast CPU tessellator (src/cpu/) against the GPU (SwiftShader in CI): the same output,
 * index for index — uniform at K and adaptive with the GPU's own factors — and the same
 * positions and normals to float32 rounding (the GPU computes in float32, the CPU in float64),
 * on a few small shapes: triangles and a quad (pyramid), creases (catmark_cube_creases2), an
 * extraordinary ring with boundaries (catmark_pole8).
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import type { Tessellation } from '../../src/tess/uniform.js';
import { bboxDiagonal } from '../helpers.js';
import { NO_GPU, expectNoGpuErrors, testDevice } from './device.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
let device: GPUDevice;
beforeAll(async () => {
  if (NO_GPU) return;
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

const cases: [string, () => Cage][] = [['built-in pyramid', BUILTIN_CAGES.pyramid!]];
for (const name of ['catmark_cube_creases2.obj', 'catmark_pole8.obj']) {
  const file = join(shapes, name);
  if (existsSync(file)) cases.push([name, () => parseObj(readFileSync(file, 'utf8'), { file }).cage]);
}

/** Largest position difference / diagonal; largest normal angle in degrees (unit normals on both sides). */
function compare(gpu: Tessellation, cpu: Tessellation, diag: number) {
  let pos = 0;
  let deg = 0;
  for (let i = 0; i < cpu.positions.length; i += 3) {
    const d = Math.hypot(
      gpu.positions[i]! - cpu.positions[i]!,
      gpu.positions[i + 1]! - cpu.positions[i + 1]!,
      gpu.positions[i + 2]! - cpu.positions[i + 2]!,
    );
    pos = Math.max(pos, d / diag);
    const c = gpu.normals[i]! * cpu.normals[i]! + gpu.normals[i + 1]! * cpu.normals[i + 1]! + gpu.normals[i + 2]! * cpu.normals[i + 2]!;
    if (Math.hypot(cpu.normals[i]!, cpu.normals[i + 1]!, cpu.normals[i + 2]!) > 0.5)
      deg = Math.max(deg, (Math.acos(Math.min(1, c)) * 180) / Math.PI);
  }
  return { pos, deg };
}

describe.skipIf(NO_GPU)('fast CPU tessellator = GPU, index for index', () => {
  test.each(cases)('%s: uniform K = 4 and adaptive', { timeout: 300_000 }, async (_name, make) => {
    const cage = make();
    const plan = buildPlan(cage);
    const cpu = new CpuTessellator(plan, cage.positions);
    const gpu = new GpuSubdivision(device, plan, plan.base, { descent: cpu.descent, maxAdaptiveTriangles: 1 << 18 });
    const diag = bboxDiagonal(cage);
    try {
      gpu.setCage(cage.positions);
      await expectNoGpuErrors(device, async () => {
        const enc = device.createCommandEncoder();
        gpu.encode(enc, { segments: 4 });
        device.queue.submit([enc.finish()]);
        const got = await gpu.readTessellation();
        const want = cpu.uniform(4);
        expect(Array.from(got.triangles)).toEqual(Array.from(want.triangles));
        expect(got.positions.length).toBe(want.positions.length);
        const m = compare(got, want, diag);
        expect(m.pos).toBeLessThan(1e-6);
        expect(m.deg).toBeLessThan(0.5); // float32: du × dv is ill-conditioned at a few degenerate corners
      });
      const box = bounds(cage.positions);
      const camera = frameCamera(box.min, box.max, 200, 150);
      await expectNoGpuErrors(device, async () => {
        const enc = device.createCommandEncoder();
        gpu.encodeAdaptive(enc, {
          viewProjection: viewProjection(camera, 200, 150),
          eye: camera.eye,
          width: 200,
          height: 150,
          errorPx: 0.5,
        });
        device.queue.submit([enc.finish()]);
        const got = await gpu.readTessellation();
        const want = cpu.adaptive(await gpu.readFactors());
        expect(got.triangles.length).toBeGreaterThan(0);
        expect(Array.from(got.triangles)).toEqual(Array.from(want.triangles));
        const m = compare(got, want, diag);
        expect(m.pos).toBeLessThan(1e-6);
        expect(m.deg).toBeLessThan(0.5);
      });
    } finally {
      gpu.destroy();
    }
  });
});
