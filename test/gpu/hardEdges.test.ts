/**
 * The hard-edged output on the GPU (GpuSurface `hardEdges`, textured.wgsl weldNormals): the
 * normal cage's passes give, index for index, the CPU's split normals (tessellateNormalsUniform)
 * to float32 rounding; the welded vertex buffer is weldNormals of the GPU's own read backs bit
 * for bit (positions copied from the mesh's output: bit-identical across a hard edge); a
 * surface without hard edges hands out the mesh's own buffers; adaptive reads the CPU's split
 * normals for the GPU's factors.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { DisplacedEvaluator } from '../../src/eval/displacement.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { prepareSurface } from '../../src/gpu/gpuSurface.js';
import { cubeCage, creasedCubeCage } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import { tessellateNormalsUniform, weldNormals } from '../../src/tess/hardEdges.js';
import { TEXTURED_VERTEX_FLOATS, weldShadedUVs } from '../../src/tess/uvWeld.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, expectNoGpuErrors, proceduralMap, testDevice } from './device.js';

let device: GPUDevice;
beforeAll(async () => {
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');

/** The angle (rad) between two 3-vectors at a[i], b[j], by atan2 (acos of a float32 near-unit dot loses digits). */
function angle(a: ArrayLike<number>, i: number, b: ArrayLike<number>, j: number): number {
  const [ax, ay, az] = [a[i]!, a[i + 1]!, a[i + 2]!];
  const [bx, by, bz] = [b[j]!, b[j + 1]!, b[j + 2]!];
  return Math.atan2(Math.hypot(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx), ax * bx + ay * by + az * bz);
}

function sharpCube() {
  const c = cubeCage();
  const { level } = buildTopology(c);
  c.creaseVertices = level.edgeVertices.slice();
  c.creaseSharpness = new Float32Array(level.numEdges).fill(10);
  return c;
}

describe.skipIf(NO_GPU)('hard-edged output on the GPU', () => {
  for (const [name, cage] of [
    ['the sharp cube', sharpCube()],
    ['catmark_cube_creases2', parseObj(readFileSync(join(shapes, 'catmark_cube_creases2.obj'), 'utf8')).cage],
  ] as const) {
    test(`${name}: GPU = CPU index for index, weld bit for bit`, async () => {
      const surface = prepareSurface(device, cage);
      try {
        const K = 4;
        await expectNoGpuErrors(device, async () => {
          const enc = device.createCommandEncoder();
          expect(surface.encode(enc, { segments: K, hardEdges: true }).hardEdges).toBe(true);
          device.queue.submit([enc.finish()]);
          await surface.ready();
        });
        const { mesh, normals } = await surface.read(undefined, { hardEdges: true });
        expect(normals).not.toBeNull();
        const ev = new LimitEvaluator(surface.plan, cage.positions);
        const cpuMesh = tessellateUniform(surface.plan, surface.plan.base, ev, K);
        const cpu = tessellateNormalsUniform(surface.plan, surface.normalCage, ev, K);
        expect(mesh.triangles).toEqual(cpuMesh.triangles);
        expect(normals!.normalTriangles).toEqual(cpu.normalTriangles);
        // float32 against float64: the same bound as the mesh's normals (test/gpu/subdivision.test.ts), in degrees.
        let worstDeg = 0;
        const g = normals!.normals;
        const c = cpu.normals;
        for (let i = 0; i < c.length; i += 3) {
          const dot = g[i]! * c[i]! + g[i + 1]! * c[i + 1]! + g[i + 2]! * c[i + 2]!;
          worstDeg = Math.max(worstDeg, (Math.acos(Math.min(1, dot)) * 180) / Math.PI);
        }
        expect(worstDeg).toBeLessThan(0.5);
        expect(cpu.normals.length).toBeGreaterThan(cpuMesh.normals.length);
        const got = (await surface.readHardEdges())!;
        const want = weldNormals(mesh, normals!);
        expect(got.indices).toEqual(want.indices);
        expect(got.vertices).toEqual(want.vertices);
        const b = surface.hardEdgeBuffers!;
        expect(b.vertexCount).toBe(cpu.normals.length / 3);
        expect(b.vertices.usage & GPUBufferUsage.VERTEX).toBeTruthy();
        expect(b.indices.usage & GPUBufferUsage.INDEX).toBeTruthy();
        // Positions at split vertices: bit-identical copies of one mesh vertex.
        for (let c = 0; c < mesh.triangles.length; c++) {
          const m = mesh.triangles[c]!;
          const t = normals!.normalTriangles[c]!;
          for (let k = 0; k < 3; k++) expect(got.vertices[6 * t + k]).toBe(Math.fround(mesh.positions[3 * m + k]!));
        }
        // An encode without `hardEdges` leaves none.
        const enc = device.createCommandEncoder();
        surface.encode(enc, { segments: K });
        device.queue.submit([enc.finish()]);
        expect(surface.hardEdgeBuffers).toBeNull();
      } finally {
        surface.destroy();
      }
    });
  }

  /**
   * Per triangle corner c of the textured output `tex` (8 floats a vertex): the position is the
   * mesh's vertex's bit for bit, the uv the UV stream's, the normal the hard-edged output's for
   * the same corner (`normalAt(c)`) within `deg` — so every split (hard edge, seam, both) holds.
   */
  function expectCornersAgree(
    tex: { vertices: Float32Array; indices: Uint32Array },
    mesh: { positions: Float64Array; triangles: Uint32Array },
    uvs: { uvs: Float64Array; uvTriangles: Uint32Array },
    normalAt: (c: number) => number[],
    deg: number,
  ): void {
    const F = TEXTURED_VERTEX_FLOATS;
    let worst = 0;
    for (let c = 0; c < mesh.triangles.length; c++) {
      const s = tex.indices[c]!;
      const m = mesh.triangles[c]!;
      const t = uvs.uvTriangles[c]!;
      for (let k = 0; k < 3; k++) expect(tex.vertices[F * s + k]).toBe(Math.fround(mesh.positions[3 * m + k]!));
      for (let k = 0; k < 2; k++) expect(tex.vertices[F * s + 6 + k]).toBe(Math.fround(uvs.uvs[2 * t + k]!));
      // The angle by atan2(|a × b|, a · b): acos of a float32 near-unit dot product is off by 0.01°.
      const n = normalAt(c);
      const [ax, ay, az] = [tex.vertices[F * s + 3]!, tex.vertices[F * s + 4]!, tex.vertices[F * s + 5]!];
      const cross = Math.sqrt((ay * n[2]! - az * n[1]!) ** 2 + (az * n[0]! - ax * n[2]!) ** 2 + (ax * n[1]! - ay * n[0]!) ** 2);
      worst = Math.max(worst, (Math.atan2(cross, ax * n[0]! + ay * n[1]! + az * n[2]!) * 180) / Math.PI);
    }
    expect(worst).toBeLessThan(deg);
  }

  // The textured output with hard edges: catmark_cube_creases2 has UV seams and hard edges.
  test('textured and hard edges: one vertex per (position, normal side, uv), GPU = CPU, uniform and adaptive', {
    timeout: 300_000,
  }, async () => {
    const cage = parseObj(readFileSync(join(shapes, 'catmark_cube_creases2.obj'), 'utf8')).cage;
    const surface = prepareSurface(device, cage);
    try {
      const K = 4;
      await expectNoGpuErrors(device, async () => {
        const enc = device.createCommandEncoder();
        const e = surface.encode(enc, { segments: K, textured: true, hardEdges: true });
        expect(e.textured && e.hardEdges).toBe(true);
        device.queue.submit([enc.finish()]);
        await surface.ready();
      });
      const { mesh, uvs } = await surface.read();
      const cage3 = surface.texturedNormalCage!;
      expect(cage3.split).toBe(true);
      // The index stream is the textured normal cage's layout; its normals the CPU's to float32.
      const ev = new LimitEvaluator(surface.plan, cage.positions);
      const cpu = tessellateNormalsUniform(surface.plan, cage3, ev, K);
      const tex = (await surface.readTextured())!;
      expect(tex.indices).toEqual(cpu.normalTriangles);
      const count = cpu.normals.length / 3;
      expect(surface.texturedBuffers!.vertexCount).toBe(count);
      // More vertices than either split alone: the UVs' (seams) and the normals' (hard edges).
      const hard = (await surface.readHardEdges())!;
      expect(count).toBeGreaterThan(uvs!.uvs.length / 2);
      expect(count).toBeGreaterThan(hard.vertices.length / 6);
      // Each corner: the mesh's position, the UV stream's uv, the hard-edged output's normal (its side's).
      expectCornersAgree(
        tex,
        mesh,
        uvs!,
        (c) => Array.from(hard.vertices.subarray(6 * hard.indices[c]! + 3, 6 * hard.indices[c]! + 6)),
        3e-5, // measured 3.0e-6° (the two outputs' owner faces differ, float32)
      );
      // And weldShadedUVs, the CPU mirror, of the same inputs gives the same positions and uvs bit for bit.
      const want = weldShadedUVs(mesh, uvs!, cpu);
      for (const s of want.indices)
        for (const k of [0, 1, 2, 6, 7])
          expect(tex.vertices[TEXTURED_VERTEX_FLOATS * s + k]).toBe(want.vertices[TEXTURED_VERTEX_FLOATS * s + k]);
      // Without hardEdges: the plain textured output (one vertex per UV vertex).
      let enc = device.createCommandEncoder();
      surface.encode(enc, { segments: K, textured: true });
      device.queue.submit([enc.finish()]);
      expect(surface.texturedBuffers!.vertexCount).toBe(uvs!.uvs.length / 2);

      // Adaptive: the CPU's textured-normal-cage normals for the GPU's factors, welded on the GPU.
      await surface.measureBounds(2);
      enc = device.createCommandEncoder();
      surface.encodeAdaptive(enc, { ...surface.view(64, 48, { errorPx: 2 }).settings, cull: false });
      device.queue.submit([enc.finish()]);
      const a = await surface.read(undefined, { hardEdges: true });
      const b = (await surface.weldAdaptiveUVs({ hardEdges: true }))!;
      expect(b.triangleCount).toBe(a.mesh.triangles.length / 3);
      const atex = (await surface.readTextured())!;
      const n = a.normals!;
      expectCornersAgree(
        atex,
        a.mesh,
        a.uvs!,
        (c) => Array.from(n.normals.subarray(3 * n.normalTriangles[c]!, 3 * n.normalTriangles[c]! + 3)),
        1e-5, // measured 1.1e-6°: the same CPU normal, float32 of it
      );
      expect(b.vertexCount).toBeGreaterThan(n.normals.length / 3);
    } finally {
      surface.destroy();
    }
  });

  // A displaced hard-edged surface: the normal cage's passes displaced as the mesh's.
  test('displaced: split normals of the displaced surface, GPU = CPU, uniform and adaptive', { timeout: 300_000 }, async () => {
    const cage = parseObj(readFileSync(join(shapes, 'catmark_cube_creases2.obj'), 'utf8')).cage;
    const map = proceduralMap(64, 1);
    const surface = prepareSurface(device, cage, { displacement: { map, scale: 0.15 } });
    try {
      const K = 4;
      await expectNoGpuErrors(device, async () => {
        const enc = device.createCommandEncoder();
        const e = surface.encode(enc, { segments: K, hardEdges: true });
        expect(e.displaced && e.hardEdges).toBe(true);
        device.queue.submit([enc.finish()]);
        await surface.ready();
      });
      const { mesh, normals } = await surface.read(undefined, { hardEdges: true });
      const ev = new DisplacedEvaluator(new LimitEvaluator(surface.plan, cage.positions), new UVEvaluator(cage), map, { scale: 0.15 });
      const cpuMesh = tessellateUniform(surface.plan, surface.plan.base, ev, K);
      const cpu = tessellateNormalsUniform(surface.plan, surface.normalCage, ev, K);
      expect(normals!.normalTriangles).toEqual(cpu.normalTriangles);
      // The displaced GPU = CPU bounds of test/gpu/displacement.test.ts: 0.1° (ptex corners), positions float32.
      let worstDeg = 0;
      for (let i = 0; i < cpu.normals.length; i += 3)
        worstDeg = Math.max(worstDeg, (angle(normals!.normals, i, cpu.normals, i) * 180) / Math.PI);
      expect(worstDeg).toBeLessThan(0.1);
      // Positions (the mesh's own displacement pass): the displaced CPU surface's within 2.0e-5
      // measured (5.9e-6 × the diagonal; catmark_cube's are 1e-7: the creases lose digits), moved by the map.
      const flat = tessellateUniform(surface.plan, surface.plan.base, new LimitEvaluator(surface.plan, cage.positions), K).positions;
      let perr = 0;
      let moved = 0;
      for (let i = 0; i < mesh.positions.length; i++) {
        perr = Math.max(perr, Math.abs(mesh.positions[i]! - cpuMesh.positions[i]!));
        moved = Math.max(moved, Math.abs(mesh.positions[i]! - flat[i]!));
      }
      expect(perr).toBeLessThan(1e-4);
      expect(moved).toBeGreaterThan(0.05);
      // The weld: displaced positions, bit for bit the mesh's.
      const got = (await surface.readHardEdges())!;
      const want = weldNormals(mesh, normals!);
      expect(got.indices).toEqual(want.indices);
      expect(got.vertices).toEqual(want.vertices);

      // Adaptive: the CPU's split normals of the displaced surface for the GPU's factors.
      await surface.measureBounds(2);
      const enc = device.createCommandEncoder();
      surface.encodeAdaptive(enc, { ...surface.view(64, 48, { errorPx: 2 }).settings, cull: false });
      device.queue.submit([enc.finish()]);
      const a = await surface.read(undefined, { hardEdges: true });
      expect(a.normals!.normalTriangles.length).toBe(a.mesh.triangles.length);
      const b = (await surface.weldAdaptiveNormals())!;
      expect(b.triangleCount).toBe(a.mesh.triangles.length / 3);
      const aw = weldNormals(a.mesh, a.normals!);
      expect(aw.vertices.length / 6).toBeGreaterThan(a.mesh.positions.length / 3);
      const ag = (await surface.readHardEdges())!;
      expect(ag.indices).toEqual(aw.indices);
      // Against the GPU's own displaced normals at the unsplit vertices: the CPU's displaced field is the GPU's.
      let adaptiveDeg = 0;
      const perMesh = new Map<number, Set<number>>();
      for (let c = 0; c < a.mesh.triangles.length; c++)
        (perMesh.get(a.mesh.triangles[c]!) ?? perMesh.set(a.mesh.triangles[c]!, new Set()).get(a.mesh.triangles[c]!)!).add(
          a.normals!.normalTriangles[c]!,
        );
      for (let c = 0; c < a.mesh.triangles.length; c++) {
        const m = a.mesh.triangles[c]!;
        if (perMesh.get(m)!.size > 1) continue;
        adaptiveDeg = Math.max(
          adaptiveDeg,
          (angle(a.normals!.normals, 3 * a.normals!.normalTriangles[c]!, a.mesh.normals, 3 * m) * 180) / Math.PI,
        );
      }
      expect(adaptiveDeg).toBeLessThan(0.1);
    } finally {
      surface.destroy();
    }
  });

  test('no hard edge (semisharp creases): the mesh’s own buffers', async () => {
    const surface = prepareSurface(device, creasedCubeCage(2.5));
    try {
      const enc = device.createCommandEncoder();
      surface.encode(enc, { segments: 3, hardEdges: true });
      device.queue.submit([enc.finish()]);
      expect(surface.normalCage.split).toBe(false);
      expect(surface.hardEdgeBuffers!.vertices).toBe(surface.buffers.vertices);
      expect((await surface.read(undefined, { hardEdges: true })).normals).toBeNull();
    } finally {
      surface.destroy();
    }
  });

  // Two subdivisions (the mesh and its normal cage) and their adaptive pipelines: 65 s under load.
  test('adaptive: split normals for the GPU’s factors, triangle for triangle; their GPU weld', { timeout: 240_000 }, async () => {
    const surface = prepareSurface(device, sharpCube());
    try {
      await surface.measureBounds(2);
      const v = surface.view(64, 48, { errorPx: 2 });
      const enc = device.createCommandEncoder();
      surface.encodeAdaptive(enc, { ...v.settings, cull: false });
      device.queue.submit([enc.finish()]);
      const { mesh, normals } = await surface.read(undefined, { hardEdges: true });
      expect(normals!.normalTriangles.length).toBe(mesh.triangles.length);
      const want = weldNormals(mesh, normals!);
      expect(want.vertices.length / 6).toBeGreaterThan(mesh.positions.length / 3);
      // The GPU weld of the uploaded normals: weldNormals bit for bit on every vertex a triangle uses.
      const b = (await surface.weldAdaptiveNormals())!;
      expect(b.triangleCount).toBe(mesh.triangles.length / 3);
      const got = (await surface.readHardEdges())!;
      expect(got.indices).toEqual(want.indices);
      let differing = -1;
      for (const t of want.indices) {
        for (let k = 0; k < 6; k++) if (got.vertices[6 * t + k] !== want.vertices[6 * t + k]) differing = 6 * t + k;
      }
      expect(differing).toBe(-1);
    } finally {
      surface.destroy();
    }
  });
});
