/**
 * The surface façade (src/gpu/gpuSurface.ts) against the same passes wired by hand: the mesh's
 * and the UV cage's GpuSubdivision over plans built beside topology rebuilt from the cage,
 * GpuDisplacement over them. Uniform, adaptive, UVs (GPU uniform, CPU-for-GPU-factors adaptive),
 * displacement (both), setCage: the façade's read-back equals the direct path's byte for byte.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { buildUVPlan } from '../../src/eval/uv.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { GpuDisplacement } from '../../src/gpu/displacement.js';
import { GpuSurface, planSurface, prepareSurface } from '../../src/gpu/gpuSurface.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import type { Tessellation } from '../../src/tess/uniform.js';
import { type UVTessellation, tessellateUVAdaptive } from '../../src/tess/uv.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, expectNoGpuErrors, proceduralMap, testDevice } from './device.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
const W = 160;
const H = 120;

let device: GPUDevice;
beforeAll(async () => {
  if (NO_GPU) return;
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

function cube(): Cage {
  const file = join(shapes, 'catmark_cube.obj');
  return parseObj(readFileSync(file, 'utf8'), { file }).cage;
}

/** The direct path: both GpuSubdivisions (topology rebuilt beside the plans, as callers did), the map's GpuDisplacement. */
function direct(cage: Cage, map?: ReturnType<typeof proceduralMap>) {
  const plan = buildPlan(cage);
  const uvp = buildUVPlan(cage);
  const mesh = new GpuSubdivision(device, plan, buildTopology(cage).level);
  const uv = new GpuSubdivision(device, uvp.plan, buildTopology(uvp.uv.cage).level);
  const disp = map ? new GpuDisplacement(device, mesh, uv, map, { scale: 0.2 }) : null;
  mesh.setCage(cage.positions);
  uv.setCage(uvp.uv.cage.positions);
  const destroy = () => (disp?.destroy(), uv.destroy(), mesh.destroy());
  return { plan, uvp, mesh, uv, disp, destroy };
}

const bytes = (t: Tessellation) => [Array.from(t.positions), Array.from(t.normals), Array.from(t.triangles)];
const uvBytes = (u: UVTessellation | null) => (u ? [Array.from(u.uvs), Array.from(u.uvTriangles)] : null);
const uvOf = (t: Tessellation): UVTessellation => ({
  uvs: Float64Array.from({ length: (t.positions.length / 3) * 2 }, (_, i) => t.positions[3 * (i >> 1) + (i & 1)]!),
  uvTriangles: t.triangles,
});

function adaptiveSettings(box: ReturnType<typeof bounds>) {
  const camera = frameCamera(box.min, box.max, W, H, {});
  const vp = viewProjection(camera, W, H);
  return { viewProjection: vp, eye: camera.eye, width: W, height: H, errorPx: 0.5 };
}

describe('planSurface', () => {
  test('keeps the plan, its level-0 topology, the descent and the UV plan; uvs: false drops the UVs', () => {
    const cage = cube();
    const p = planSurface(cage);
    expect(p.plan.base).toEqual(buildTopology(cage).level);
    expect(p.uv).not.toBeNull();
    expect(p.uv!.plan.base).toEqual(buildTopology(p.uv!.uv.cage).level);
    expect(p.nonQuads).toBe(false);
    expect(planSurface(cage, { uvs: false }).uv).toBeNull();
    expect(planSurface(cage, { uvs: { mode: 'all' } }).uv!.uv.mode).toBe('all');
  });
});

describe.skipIf(NO_GPU)('GpuSurface equals the passes wired by hand', () => {
  test('uniform K = 5 with UVs, then setCage', async () => {
    const cage = cube();
    const d = direct(cage);
    const s = prepareSurface(device, cage);
    try {
      await expectNoGpuErrors(device, async () => {
        const enc = device.createCommandEncoder();
        d.mesh.encode(enc, { segments: 5 });
        d.uv.encode(enc, { segments: 5 });
        const e = s.encode(enc, { segments: 5 });
        device.queue.submit([enc.finish()]);
        expect(e).toMatchObject({ segments: 5, uvs: true, displaced: false });
        const got = await s.read();
        expect(bytes(got.mesh)).toEqual(bytes(await d.mesh.readTessellation()));
        expect(uvBytes(got.uvs)).toEqual(uvBytes(uvOf(await d.uv.readTessellation())));
        // Animation: new positions through both.
        const moved = cage.positions.map((x, i) => x * (1 + 0.1 * Math.sin(i)));
        d.mesh.setCage(moved);
        s.setCage(moved);
        const enc2 = device.createCommandEncoder();
        d.mesh.encode(enc2, { segments: 3 });
        s.encode(enc2, { segments: 3, uvs: false });
        device.queue.submit([enc2.finish()]);
        const again = await s.read();
        expect(again.uvs).toBeNull(); // no UV pass asked for
        expect(bytes(again.mesh)).toEqual(bytes(await d.mesh.readTessellation()));
        expect(bytes(again.mesh)).not.toEqual(bytes(got.mesh));
      });
    } finally {
      s.destroy();
      d.destroy();
    }
  }, 120_000);

  test('adaptive with UVs (the CPU UVs for the GPU factors), framed by the K = 2 bounds', async () => {
    const cage = cube();
    const d = direct(cage);
    const s = prepareSurface(device, cage);
    try {
      const enc0 = device.createCommandEncoder();
      d.mesh.encode(enc0, { segments: 2 });
      device.queue.submit([enc0.finish()]);
      const box = bounds((await d.mesh.readTessellation()).positions);
      expect(await s.measureBounds()).toEqual(box);
      const settings = adaptiveSettings(box);
      expect(s.view(W, H, { errorPx: 0.5 }).settings).toEqual(settings);
      const enc = device.createCommandEncoder();
      d.mesh.encodeAdaptive(enc, settings);
      expect(s.encodeAdaptive(enc, s.view(W, H, { errorPx: 0.5 }).settings)).toEqual({ displaced: false });
      device.queue.submit([enc.finish()]);
      const got = await s.read();
      const want = await d.mesh.readTessellation();
      expect(want.triangles.length).toBeGreaterThan(0);
      expect(bytes(got.mesh)).toEqual(bytes(want));
      const uvWant = tessellateUVAdaptive(
        d.uvp.plan,
        buildTopology(d.uvp.uv.cage).level,
        new LimitEvaluator(d.uvp.plan, d.uvp.uv.cage.positions),
        buildTopology(cage).level,
        await d.mesh.readFactors(),
      );
      expect(uvBytes(got.uvs)).toEqual(uvBytes(uvWant));
      // The renderer's adaptive buffers carry the uploaded UVs (stride 2).
      expect((await s.renderBuffers()).uvStride).toBe(2);
    } finally {
      s.destroy();
      d.destroy();
    }
  }, 120_000);

  test('displaced, uniform and adaptive', async () => {
    const cage = cube();
    const map = proceduralMap(32, 1);
    const d = direct(cage, map);
    const s = prepareSurface(device, cage, { displacement: { map, scale: 0.2 } });
    try {
      const enc = device.createCommandEncoder();
      d.mesh.encode(enc, { segments: 4 });
      d.uv.encode(enc, { segments: 4 });
      d.disp!.encode(enc);
      device.queue.submit([enc.finish()]);
      const want = await d.mesh.readTessellation();
      const box = await s.measureBounds(4);
      expect(s.encoded).toMatchObject({ segments: 4, uvs: true, displaced: true });
      expect(box).toEqual(bounds(want.positions));
      const got = await s.read();
      expect(bytes(got.mesh)).toEqual(bytes(want));
      expect(uvBytes(got.uvs)).toEqual(uvBytes(uvOf(await d.uv.readTessellation())));
      // Without the displacement (same surface): the smooth surface, not the displaced one.
      const enc1 = device.createCommandEncoder();
      expect(s.encode(enc1, { segments: 4, displace: false }).displaced).toBe(false);
      device.queue.submit([enc1.finish()]);
      expect(bytes((await s.read()).mesh)).not.toEqual(bytes(want));

      const settings = adaptiveSettings(box);
      const enc2 = device.createCommandEncoder();
      d.disp!.encodeAdaptive(enc2, settings);
      expect(s.encodeAdaptive(enc2, settings)).toEqual({ displaced: true });
      device.queue.submit([enc2.finish()]);
      const got2 = await s.read();
      const want2 = await d.mesh.readTessellation();
      expect(want2.triangles.length).toBeGreaterThan(0);
      expect(bytes(got2.mesh)).toEqual(bytes(want2));
      expect(got2.uvs!.uvTriangles.length).toBe(want2.triangles.length);
    } finally {
      s.destroy();
      d.destroy();
    }
  }, 180_000);

  test('a new GpuSurface from the same SurfacePlan (device loss) gives the same output; no UVs, no displacement', async () => {
    const cage = cube();
    const p = planSurface(cage, { uvs: false });
    const a = new GpuSurface(device, p);
    const b = new GpuSurface(device, p);
    try {
      expect(a.uv).toBeNull();
      expect(() => a.setDisplacement({ map: proceduralMap(8, 1) })).toThrow(/texture coordinates/);
      const enc = device.createCommandEncoder();
      a.encode(enc, { segments: 3 });
      b.encode(enc, { segments: 3 });
      device.queue.submit([enc.finish()]);
      expect(bytes((await a.read()).mesh)).toEqual(bytes((await b.read()).mesh));
      expect((await a.read()).uvs).toBeNull();
    } finally {
      a.destroy();
      b.destroy();
    }
  }, 120_000);
});
