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
import { type GpuSurface, prepareSurface } from '../../src/gpu/gpuSurface.js';
import { TEXTURED_VERTEX_FLOATS, weldUVs } from '../../src/tess/uvWeld.js';
import { UV_CUBE } from '../helpers.js';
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

describe.skipIf(NO_GPU)('textured output (one index per vertex, welded where the UVs agree)', () => {
  /** The surface's textured read back against weldUVs of its own mesh and UV read backs: bit for bit. */
  async function expectWeldMirror(surface: GpuSurface, what: string): Promise<{ vertices: Float32Array; indices: Uint32Array }> {
    const got = await surface.readTextured();
    const { mesh, uvs } = await surface.read();
    const want = weldUVs(mesh, uvs!);
    expect(got).not.toBeNull();
    expect(Array.from(got!.indices)).toEqual(Array.from(want.indices));
    expect(got!.vertices.length).toBe(want.vertices.length);
    // Every vertex a triangle uses (an adaptive layout leaves some slots unused: zeros in weldUVs, not written on the GPU).
    const used = new Uint8Array(want.vertices.length / TEXTURED_VERTEX_FLOATS);
    for (const t of want.indices) used[t] = 1;
    const differing = want.vertices.findIndex(
      (x, i) => used[Math.floor(i / TEXTURED_VERTEX_FLOATS)] === 1 && !Object.is(x, got!.vertices[i]),
    );
    expect(differing, `${what}: float ${differing}: GPU ${got!.vertices[differing]}, weldUVs ${want.vertices[differing]}`).toBe(-1);
    return got!;
  }

  test('uniform and adaptive on the UV cube: GPU weld = weldUVs, seams split, buffers bindable', async () => {
    const surface = prepareSurface(device, parseObj(UV_CUBE).cage);
    try {
      await surface.measureBounds();
      const K = 4;
      let enc = device.createCommandEncoder();
      expect(surface.encode(enc, { segments: K, textured: true }).textured).toBe(true);
      device.queue.submit([enc.finish()]);
      const b = surface.texturedBuffers!;
      expect(b.vertices.usage & GPUBufferUsage.VERTEX).toBeTruthy();
      expect(b.indices.usage & GPUBufferUsage.INDEX).toBeTruthy();
      expect(b.triangleCount).toBe(6 * 2 * K * K);
      const uniform = await expectWeldMirror(surface, `K = ${K}`);
      // The mesh's vertices, and one more per seam sample: 7 seam edges and 6 corners with two uvs.
      const meshVertices = surface.outputSize(K).vertices;
      expect(uniform.vertices.length / TEXTURED_VERTEX_FLOATS).toBe(meshVertices + 7 * (K - 1) + 6);

      // A larger K replaces the buffers and says so.
      const version = b.version;
      enc = device.createCommandEncoder();
      surface.encode(enc, { segments: 2 * K, textured: true });
      device.queue.submit([enc.finish()]);
      expect(surface.texturedBuffers!.version).toBeGreaterThan(version);
      await expectWeldMirror(surface, `K = ${2 * K}`);

      // An encode without `textured` leaves no textured output.
      enc = device.createCommandEncoder();
      surface.encode(enc, { segments: K });
      device.queue.submit([enc.finish()]);
      expect(surface.texturedBuffers).toBeNull();

      // Adaptive: the CPU's UVs for the GPU's factors, welded on the GPU.
      enc = device.createCommandEncoder();
      surface.encodeAdaptive(enc, surface.view(96, 96, { errorPx: 1 }).settings);
      device.queue.submit([enc.finish()]);
      expect(surface.texturedBuffers).toBeNull();
      expect(await surface.weldAdaptiveUVs()).not.toBeNull();
      await expectWeldMirror(surface, 'adaptive');
    } finally {
      surface.destroy();
    }
  }, 180_000);

  test('refused, before anything is recorded, where the UV cage joins what the mesh keeps apart', () => {
    const file = join(shapes, 'catmark_nonman_edges.obj');
    const surface = prepareSurface(device, parseObj(readFileSync(file, 'utf8'), { file }).cage);
    try {
      expect(() => surface.encode(device.createCommandEncoder(), { segments: 2, textured: true })).toThrow(
        /no textured output for this surface: UV-cage (vertex|edge) \d+ lies on mesh/,
      );
      const plain = prepareSurface(device, parseObj('v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n').cage);
      try {
        expect(() => plain.encode(device.createCommandEncoder(), { segments: 2, textured: true })).toThrow(/needs a surface with UVs/);
      } finally {
        plain.destroy();
      }
    } finally {
      surface.destroy();
    }
  }, 120_000);
});
