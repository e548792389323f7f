/**
 * Displacement on the GPU (src/gpu/displacement.ts): after the uniform tessellation, the
 * displaced positions and normals equal DisplacedEvaluator's on the CPU index for index
 * (scalar with mid-level 0.5 and vector maps; a cube with UV seams and valence-3 corners):
 * positions within float32 rounding of the diagonal, normals within 0.05° away from ptex
 * corners and 0.1° on them (one-sided differences, step DisplacedEvaluator.CORNER_STEP, where
 * the limit's ptex derivatives vanish at extraordinary vertices: float32 keeps fewer digits).
 * And a displaced GPU render covers the pixels of a dense CPU reference render of the same view;
 * on a flat grid (exact displaced surface known) the GPU's vertices lie on it within the
 * bilinear raster's bound, its normals within the raster's slope error.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { DisplacedEvaluator } from '../../src/eval/displacement.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator, buildUVPlan } from '../../src/eval/uv.js';
import { GpuDisplacement } from '../../src/gpu/displacement.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, expectNoGpuErrors, proceduralMap, refusingDevice, testDevice } from './device.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
const TAU = 2 * Math.PI;

let device: GPUDevice;
beforeAll(async () => {
  if (NO_GPU) return;
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

describe.skipIf(NO_GPU)('GPU displacement = DisplacedEvaluator', () => {
  // The third: both cages' points over two storage bindings each (src/gpu/points.ts). The
  // second: the GpuDisplacement made after both cages' encodes, which stepped their rings only
  // as deep as their own grid reads (GpuSubdivision.ringStepsFor): its encode completes them.
  const cases: [string, number, boolean, number, boolean, boolean][] = [
    ['catmark_cube.obj', 6, false, 0.5, false, false],
    ['catmark_cube.obj', 4, true, 0, false, true],
    ['catmark_cube.obj', 4, false, 0.5, true, false],
    ['catmark_cube_creases1.obj', 4, true, 0, false, false],
    ['catmark_pyramid_creases1.obj', 4, true, 0, false, false],
  ];
  test.each(cases)(
    '%s, K = %d, vector %s, mid %d, points split %s, made after the encodes %s',
    async (name, K, vector, mid, split, late) => {
      const file = join(shapes, name);
      const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
      const plan = buildPlan(cage);
      const base = buildTopology(cage).level;
      const map = proceduralMap(64, vector ? 3 : 1);
      const scale = process.env.SCALE ? Number(process.env.SCALE) : 0.15;
      const t0 = performance.now();
      const cpu = tessellateUniform(
        plan,
        base,
        new DisplacedEvaluator(new LimitEvaluator(plan, cage.positions), new UVEvaluator(cage), map, { scale, vector, mid }),
        K,
      );
      const cpuMs = performance.now() - t0;
      const { uv, plan: uvPlan } = buildUVPlan(cage);
      const halves = (p: typeof plan) => {
        const d = compileDescent(p);
        return split
          ? { descent: d, maxPointsPerBinding: Math.ceil((p.numBaseVertices + d.ringPointBase + d.numRingPoints) / 2) + 1 }
          : { descent: d };
      };
      const mesh = new GpuSubdivision(device, plan, base, halves(plan));
      const uvGpu = new GpuSubdivision(device, uvPlan, buildTopology(uv.cage).level, halves(uvPlan));
      // Two halves of the points, or three bindings with the padding that keeps each ring in one.
      for (const g of [mesh, uvGpu]) {
        if (split) expect(g.pointBindings).toBeGreaterThanOrEqual(2);
        else expect(g.pointBindings).toBe(1);
      }
      const make = () => new GpuDisplacement(device, mesh, uvGpu, map, { scale, vector, mid });
      let disp = late ? undefined : make();
      try {
        const t = await expectNoGpuErrors(device, async () => {
          mesh.setCage(cage.positions);
          uvGpu.setCage(uv.cage.positions);
          const enc = device.createCommandEncoder();
          mesh.encode(enc, { segments: K });
          uvGpu.encode(enc, { segments: K });
          disp ??= make();
          disp.encode(enc);
          device.queue.submit([enc.finish()]);
          return mesh.readTessellation();
        });
        expect(Array.from(t.triangles)).toEqual(Array.from(cpu.triangles));
        expect(t.positions.length).toBe(cpu.positions.length);
        const lo = [Infinity, Infinity, Infinity],
          hi = [-Infinity, -Infinity, -Infinity];
        for (let i = 0; i < cpu.positions.length; i++) {
          lo[i % 3] = Math.min(lo[i % 3]!, cpu.positions[i]!);
          hi[i % 3] = Math.max(hi[i % 3]!, cpu.positions[i]!);
        }
        const diag = Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
        let perr = 0,
          nerr = 0,
          cornerErr = 0,
          moved = 0;
        for (let i = 0; i < cpu.positions.length / 3; i++) {
          let dot = 0;
          for (let c = 0; c < 3; c++) {
            perr = Math.max(perr, Math.abs(t.positions[3 * i + c]! - cpu.positions[3 * i + c]!));
            dot += t.normals[3 * i + c]! * cpu.normals[3 * i + c]!;
          }
          const e = (Math.acos(Math.min(1, dot)) * 180) / Math.PI;
          // Samples on ptex corners (on quads: the cage vertices): one-sided differences, step
          // DisplacedEvaluator.CORNER_STEP, where the limit's derivatives vanish (extraordinary vertices).
          if (i < mesh.layout.numUsedVertices) cornerErr = Math.max(cornerErr, e);
          else nerr = Math.max(nerr, e);
        }
        // The displacement really moved the surface (vs the smooth one).
        const smooth = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), K);
        for (let i = 0; i < smooth.positions.length; i++) moved = Math.max(moved, Math.abs(smooth.positions[i]! - t.positions[i]!));
        console.log(
          `${name} K=${K} ${vector ? 'vector' : 'scalar'}: ${cpu.positions.length / 3} vertices, position error ${(perr / diag).toExponential(2)} × diagonal, normal error ${nerr.toFixed(4)}° (at ptex corners ${cornerErr.toFixed(3)}°), moved ${moved.toFixed(3)} (CPU ${cpuMs.toFixed(0)} ms)`,
        );
        if (!process.env.SCALE) expect(moved).toBeGreaterThan(0.05);
        expect(perr / diag).toBeLessThan(2e-6);
        expect(nerr).toBeLessThan(0.05);
        expect(cornerErr).toBeLessThan(0.1);
      } finally {
        disp?.destroy();
        mesh.destroy();
        uvGpu.destroy();
      }
    },
    120_000,
  );
});

describe.skipIf(NO_GPU)('GPU displacement out of memory', () => {
  test('a refused scratch buffer is a gpu CcError naming it, from ready() and the next encode', async () => {
    const file = join(shapes, 'catmark_cube.obj');
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    const { uv, plan: uvPlan } = buildUVPlan(cage);
    const mesh = new GpuSubdivision(device, plan, buildTopology(cage).level);
    const uvGpu = new GpuSubdivision(device, uvPlan, buildTopology(uv.cage).level);
    const disp = new GpuDisplacement(refusingDevice(device, 'ccsubdiv displacement mapped'), mesh, uvGpu, proceduralMap(16, 1), {
      scale: 0.1,
    });
    try {
      await disp.ready(); // the map and uniforms were accepted
      mesh.setCage(cage.positions);
      uvGpu.setCage(uv.cage.positions);
      const enc = device.createCommandEncoder();
      mesh.encode(enc, { segments: 4 });
      uvGpu.encode(enc, { segments: 4 });
      disp.encode(enc); // makes the scratch, which the device refuses
      await expect(disp.ready()).rejects.toThrow(/out of memory: the device refused the displacement mapped buffer \(\d+ bytes\)/);
      expect(() => disp.encode(device.createCommandEncoder())).toThrow(/out of memory/);
    } finally {
      disp.destroy();
      mesh.destroy();
      uvGpu.destroy();
    }
  });
});

/** Covered pixels of the CPU raster (every non-white pixel) and of the GPU's black-on-white 4× MSAA image (render.test.ts). */
const cpuMask = (rgb: Uint8Array) =>
  Float64Array.from({ length: rgb.length / 3 }, (_, i) => (Math.min(rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!) < 255 ? 1 : 0));
const gpuCoverage = (rgb: Uint8Array) =>
  Float64Array.from({ length: rgb.length / 3 }, (_, i) => {
    const v = Math.min(rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!);
    return v < 96 ? 1 : v < 160 ? 0.5 : 0;
  });
function iou(a: Float64Array, b: Float64Array): number {
  let inter = 0,
    union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += Math.min(a[i]!, b[i]!);
    union += Math.max(a[i]!, b[i]!);
  }
  return inter / union;
}

describe.skipIf(NO_GPU)('displaced render vs a dense CPU reference render', () => {
  test('catmark_cube, strong scalar bumps: GPU K = 8 vs CPU DisplacedEvaluator K = 24, same camera', async () => {
    const { SurfaceRenderer } = await import('../../src/gpu/render.js');
    const { frameCamera } = await import('../../src/gpu/camera.js');
    const { rasterize } = await import('../../src/node/raster.js');
    const { decodePng } = await import('./device.js');
    const W = 96,
      H = 72;
    const file = join(shapes, 'catmark_cube.obj');
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const map = proceduralMap(64, 1);
    const scale = 0.3;
    const dense = tessellateUniform(
      plan,
      base,
      new DisplacedEvaluator(new LimitEvaluator(plan, cage.positions), new UVEvaluator(cage), map, { scale }),
      24,
    );
    const { uv, plan: uvPlan } = buildUVPlan(cage);
    const mesh = new GpuSubdivision(device, plan, base);
    const uvGpu = new GpuSubdivision(device, uvPlan, buildTopology(uv.cage).level);
    const disp = new GpuDisplacement(device, mesh, uvGpu, map, { scale });
    const black = new SurfaceRenderer(device, { width: W, height: H, material: [0, 0, 0] });
    try {
      const lo = [Infinity, Infinity, Infinity] as [number, number, number],
        hi = [-Infinity, -Infinity, -Infinity] as [number, number, number];
      for (let i = 0; i < dense.positions.length; i++) {
        lo[i % 3] = Math.min(lo[i % 3]!, dense.positions[i]!);
        hi[i % 3] = Math.max(hi[i % 3]!, dense.positions[i]!);
      }
      const camera = frameCamera(lo, hi, W, H, { eye: [2.2, 1.5, 2.8] });
      const cpu = cpuMask(
        decodePng(
          rasterize(dense.positions, dense.normals, dense.triangles, {
            width: W,
            height: H,
            eye: camera.eye,
            target: camera.target,
            fovDeg: camera.fovDeg,
          }),
        ).rgb,
      );
      const draw = async (displaced: boolean) => {
        mesh.setCage(cage.positions);
        uvGpu.setCage(uv.cage.positions);
        const enc = device.createCommandEncoder();
        mesh.encode(enc, { segments: 8 });
        uvGpu.encode(enc, { segments: 8 });
        if (displaced) disp.encode(enc);
        device.queue.submit([enc.finish()]);
        black.render({ ...mesh.buffers }, { camera }, {});
        return gpuCoverage(await black.readPixels());
      };
      const withDisp = iou(await draw(true), cpu);
      const without = iou(await draw(false), cpu);
      console.log(
        `displaced render: coverage IoU ${withDisp.toFixed(4)} against the CPU reference (undisplaced GPU render: ${without.toFixed(4)})`,
      );
      expect(withDisp).toBeGreaterThan(0.95);
      expect(without).toBeLessThan(withDisp - 0.03);
    } finally {
      black.destroy();
      disp.destroy();
      mesh.destroy();
      uvGpu.destroy();
    }
  }, 120_000);
});

describe.skipIf(NO_GPU)('GPU displaced vertices on the exact displaced surface', () => {
  test('flat grid (limit = plane z = 0, limit UV = xy), K = 8: P + s·h(U, V)·N and the height field normal', async () => {
    const { makeCage } = await import('../../src/mesh/cage.js');
    const n = 4;
    const pos: number[] = [];
    const uvs: number[] = [];
    for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) pos.push(i / n, j / n, 0), uvs.push(i / n, j / n);
    const faces: number[][] = [];
    for (let j = 0; j < n; j++)
      for (let i = 0; i < n; i++) faces.push([j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i]);
    const cage = makeCage(pos, faces, { faceVarying: 'none' });
    cage.uvs = Float64Array.from(uvs);
    cage.faceUVs = Uint32Array.from(faces.flat());
    const h = (U: number, V: number) => 0.5 + 0.25 * Math.sin(TAU * U) * Math.cos(TAU * V);
    const hU = (U: number, V: number) => 0.25 * TAU * Math.cos(TAU * U) * Math.cos(TAU * V);
    const hV = (U: number, V: number) => -0.25 * TAU * Math.sin(TAU * U) * Math.sin(TAU * V);
    const R = 256;
    const data = new Float32Array(R * R);
    for (let y = 0; y < R; y++) for (let x = 0; x < R; x++) data[y * R + x] = h((x + 0.5) / R, 1 - (y + 0.5) / R);
    const s = 0.3;
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const { uv, plan: uvPlan } = buildUVPlan(cage);
    const mesh = new GpuSubdivision(device, plan, base);
    const uvGpu = new GpuSubdivision(device, uvPlan, buildTopology(uv.cage).level);
    const disp = new GpuDisplacement(device, mesh, uvGpu, { width: R, height: R, channels: 1, data }, { scale: s });
    try {
      mesh.setCage(cage.positions);
      uvGpu.setCage(uv.cage.positions);
      const enc = device.createCommandEncoder();
      mesh.encode(enc, { segments: 8 });
      uvGpu.encode(enc, { segments: 8 });
      disp.encode(enc);
      device.queue.submit([enc.finish()]);
      const t = await mesh.readTessellation();
      const smooth = await (async () => {
        const e = device.createCommandEncoder();
        mesh.encode(e, { segments: 8 });
        device.queue.submit([e.finish()]);
        return mesh.readTessellation();
      })();
      // The grid's corner cage vertices (one face): ∂P/∂u ∥ ∂P/∂v there, no normal to compare.
      const faceCount = new Map<number, number>();
      for (const v of base.faceVertices) faceCount.set(v, (faceCount.get(v) ?? 0) + 1);
      const singular = new Set<number>();
      for (const [v, c] of faceCount) if (c === 1) singular.add(mesh.layout.vertexSlot[v]!);
      const bound = (2 * (0.25 * TAU * TAU)) / (8 * R * R); // bilinear raster: Δ²/8 · (|h_UU| + |h_VV|)
      let perr = 0,
        ndeg = 0;
      for (let i = 0; i < t.positions.length / 3; i++) {
        const X = smooth.positions[3 * i]!,
          Y = smooth.positions[3 * i + 1]!;
        perr = Math.max(
          perr,
          Math.abs(t.positions[3 * i]! - X),
          Math.abs(t.positions[3 * i + 1]! - Y),
          Math.abs(t.positions[3 * i + 2]! - s * h(X, Y)),
        );
        if (singular.has(i)) continue;
        const e = [-s * hU(X, Y), -s * hV(X, Y), 1];
        const len = Math.hypot(e[0]!, e[1]!, e[2]!);
        const dot = (t.normals[3 * i]! * e[0]! + t.normals[3 * i + 1]! * e[1]! + t.normals[3 * i + 2]! * e[2]!) / len;
        ndeg = Math.max(ndeg, (Math.acos(Math.min(1, dot)) * 180) / Math.PI);
      }
      const slopeDeg = ((s * 0.25 * TAU * TAU) / R) * (180 / Math.PI);
      console.log(
        `exact displaced surface: GPU position error ${perr.toExponential(2)} (raster bound ${(s * bound).toExponential(2)}), normal error ${ndeg.toFixed(3)}° (raster slope bound ${slopeDeg.toFixed(3)}°)`,
      );
      expect(perr).toBeLessThan(s * bound + 1e-6);
      expect(ndeg).toBeLessThan(slopeDeg + 0.05);
    } finally {
      disp.destroy();
      mesh.destroy();
      uvGpu.destroy();
    }
  }, 120_000);
});
