/**
 * The GPU passes (src/gpu/subdivision.ts, WGSL on SwiftShader in CI) against their CPU mirror:
 * the subdivision pass's points against DescentEvaluator's, the uniform tessellation against
 * tessellateUniform (same layout, index for index; positions to float32 rounding), the GPU's
 * own totals, animation, the triangle budget and the overflow guard.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { viewProjection } from '../../src/gpu/camera.js';
import {
  GpuSubdivision,
  type TessellationSettings,
  faceWorkgroupSize,
  ringDispatchMode,
  rowRunLength,
  writeWorkgroupSize,
} from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { requestNodeDevice } from '../../src/node/gpu.js';
import { renderToRgb } from '../../src/node/renderPng.js';
import { bounds, frameCamera } from '../../src/gpu/camera.js';
import { type Descent, RING_NORMAL_SLOT, RING_STRIDE, compileDescent, ringPointCount, ringSectorNormal } from '../../src/plan/descent.js';
import { NO_LINES } from '../../src/plan/lineRegions.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { bboxDiagonal } from '../helpers.js';
import { refusingDevice } from './device.js';

const skip = process.env.CCSUBDIV_NO_GPU === '1';
let device: GPUDevice;

beforeAll(async () => {
  if (skip) return;
  device = (await requestNodeDevice()).device;
});
afterAll(() => device?.destroy());

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
function shared(name: string): Cage {
  const file = join(shapes, name);
  return parseObj(readFileSync(file, 'utf8'), { file }).cage;
}

/** 1 for the point ids that hold a ring's unit normals (the EV's, and per sector e_i's and f_i's at the last block). */
function ringNormalSlots(d: Descent): Uint8Array {
  const slot = new Uint8Array(d.ringPointBase + d.numRingPoints);
  for (let r = 0; r < d.rings.length / RING_STRIDE; r++) {
    const n = d.rings[RING_STRIDE * r]!;
    const blocks = d.rings[RING_STRIDE * r + 2]!;
    const extra = d.ringPointBase + d.rings[RING_STRIDE * r + 4]! + blocks * (12 * n + 1);
    expect(extra - (d.ringPointBase + d.rings[RING_STRIDE * r + 4]!)).toBeLessThan(ringPointCount(n, blocks));
    slot[extra + RING_NORMAL_SLOT] = 1;
    for (let i = 0; i < n; i++) for (const k of [0, 1]) slot[extra + ringSectorNormal(n, i, k)] = 1;
  }
  return slot;
}

async function run(gpu: GpuSubdivision, K: number, extra: { noDegrade?: boolean; triangleInfo?: boolean } = {}) {
  device.pushErrorScope('validation');
  const enc = device.createCommandEncoder();
  const r = gpu.encode(enc, { segments: K, ...extra });
  device.queue.submit([enc.finish()]);
  const err = await device.popErrorScope();
  expect(err?.message ?? null).toBeNull();
  return r;
}

/** GPU vs CPU on one cage at K: identical triangles, positions within tolerance, points vs the mirror. */
async function compare(cage: Cage, K: number, finestLevel?: number) {
  const plan = buildPlan(cage, finestLevel === undefined ? {} : { finestLevel });
  const base = buildTopology(cage).level;
  const descent = compileDescent(plan);
  const gpu = new GpuSubdivision(device, plan, base, { descent });
  try {
    gpu.setCage(cage.positions);
    const r = await run(gpu, K);
    expect(r.degraded).toBe(false);
    const stats = await gpu.readStats();
    expect(stats).toEqual({ vertices: r.vertices, triangles: r.triangles, overflow: false });
    const got = await gpu.readTessellation();
    const want = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), K);
    expect(got.triangles).toEqual(want.triangles);
    const diag = bboxDiagonal(cage);
    let maxP = 0;
    let maxN = 0;
    for (let i = 0; i < want.positions.length; i += 3) {
      maxP = Math.max(
        maxP,
        Math.hypot(
          got.positions[i]! - want.positions[i]!,
          got.positions[i + 1]! - want.positions[i + 1]!,
          got.positions[i + 2]! - want.positions[i + 2]!,
        ),
      );
      const dotN =
        got.normals[i]! * want.normals[i]! + got.normals[i + 1]! * want.normals[i + 1]! + got.normals[i + 2]! * want.normals[i + 2]!;
      if (Math.hypot(want.normals[i]!, want.normals[i + 1]!, want.normals[i + 2]!) > 0.5) maxN = Math.max(maxN, 1 - dotN);
    }
    // Subdivision pass vs its mirror.
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const pts = await gpu.readPoints();
    let maxQ = 0;
    let maxSlotDeg = 0;
    const normalSlot = ringNormalSlots(descent);
    for (let q = 0; q < pts.length / 3; q++) {
      if (normalSlot[q]) {
        // Unit normals (the rings' limit normals), not positions: compared as angles.
        const dotN =
          pts[3 * q]! * mirror.points[3 * q]! + pts[3 * q + 1]! * mirror.points[3 * q + 1]! + pts[3 * q + 2]! * mirror.points[3 * q + 2]!;
        if (Math.hypot(mirror.points[3 * q]!, mirror.points[3 * q + 1]!, mirror.points[3 * q + 2]!) > 0.5)
          maxSlotDeg = Math.max(maxSlotDeg, (Math.acos(Math.min(1, dotN)) * 180) / Math.PI);
        continue;
      }
      for (let c = 0; c < 3; c++) maxQ = Math.max(maxQ, Math.abs(pts[3 * q + c]! - mirror.points[3 * q + c]!) / diag);
    }
    return {
      maxP: maxP / diag,
      maxQ,
      maxSlotDeg,
      maxNormalDeg: (Math.acos(1 - maxN) * 180) / Math.PI,
      vertices: r.vertices,
      triangles: r.triangles,
    };
  } finally {
    gpu.destroy();
  }
}

describe.skipIf(skip)('GPU = CPU mirror', () => {
  test.each(Object.keys(BUILTIN_CAGES))('built-in %s, K = 6', async (name) => {
    const r = await compare(BUILTIN_CAGES[name]!(), 6);
    expect(r.maxQ).toBeLessThan(1e-5);
    expect(r.maxP).toBeLessThan(1e-5);
    expect(r.maxNormalDeg).toBeLessThan(0.5); // float32: du × dv is ill-conditioned at a few degenerate corners
  });
  // Finest level 3: the ring iteration's innermost (bilinear) cells and every block are sampled at K = 16.
  test.each(['cube', 'pyramid'])('built-in %s, finest level 3, K = 16 (ring cells down to the innermost)', async (name) => {
    const r = await compare(BUILTIN_CAGES[name]!(), 16, 3);
    expect(r.maxQ).toBeLessThan(1e-5);
    expect(r.maxP).toBeLessThan(1e-5);
    expect(r.maxNormalDeg).toBeLessThan(0.5);
  });
  const sample = [
    'catmark_pole360.obj',
    'catmark_fan.obj',
    'catmark_chaikin1.obj',
    'catmark_nonman_bareverts.obj',
    'catmark_hole_test2.obj',
    'catmark_gregory_test8.obj',
    'catmark_edgecorner.obj',
  ];
  test.each(sample.filter((f) => existsSync(join(shapes, f))))('%s, K = 4', async (name) => {
    const r = await compare(shared(name), 4);
    console.log(
      `${name}: points ${r.maxQ.toExponential(1)}, positions ${r.maxP.toExponential(1)} × diagonal, normals ${r.maxNormalDeg.toFixed(3)}°, ring normals ${r.maxSlotDeg.toFixed(3)}°`,
    );
    // float32 sums: valence 360 means 721-term stencils, compounded over nine waves.
    expect(r.maxQ).toBeLessThan(5e-5);
    // The ring normals from float32 differences of the last block's points, 1/1024 of a face
    // apart: valence 360 makes its sectors 1° wide, 4° measured there, 0.01° elsewhere.
    expect(r.maxSlotDeg).toBeLessThan(name === 'catmark_pole360.obj' ? 6 : 0.5);
    expect(r.maxP).toBeLessThan(5e-5);
    // Corners without a normal of their own (smooth boundary corners, valence 2) take it 1/64
    // inside on both sides (VANISHING_STEP): 0.024° measured (catmark_nonman_bareverts), where
    // the Gregory patch's own du × dv there was float32 noise (180°).
    expect(r.maxNormalDeg).toBeLessThan(0.5);
  });
});

describe.skipIf(skip)('shared stencil rows (plan waves)', () => {
  test('a 200-gon in a fan of triangles: the plan waves before the derived points, GPU = CPU', async () => {
    const n = 200;
    const p: number[] = [];
    for (let i = 0; i < n; i++) p.push(Math.cos((2 * Math.PI * i) / n), Math.sin((2 * Math.PI * i) / n), i % 2 ? 0.1 : 0);
    p.push(0, 0, 1);
    const faces: number[][] = [Array.from({ length: n }, (_, i) => i)];
    for (let i = 0; i < n; i++) faces.push([n, (i + 1) % n, i]);
    const cage = makeCage(p, faces);
    // Shared rows (the n-gon's face point): stencils that name earlier plan points.
    expect(buildPlan(cage).pointWaveOffsets.length).toBeGreaterThan(2);
    const r = await compare(cage, 4);
    expect(r.maxQ).toBeLessThan(1e-5);
    expect(r.maxP).toBeLessThan(1e-5);
  });
});

describe.skipIf(skip)('threads per face', () => {
  test("the adapter's own choice, 64, 7 and 4 threads per face write the same output, uniform and adaptive", async () => {
    const cage = BUILTIN_CAGES.pyramid!(); // triangles, a quad and extraordinary vertices
    // Machinery, not depth: finest level 8 keeps the descent (and the test's time) small.
    const plan = buildPlan(cage, { finestLevel: 8 });
    const base = buildTopology(cage).level;
    const descent = compileDescent(plan);
    // The uniform and the adaptive writers (a close camera: factors from 2 to well past the threads).
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 320, 240);
    const outputs: {
      uniform: Awaited<ReturnType<GpuSubdivision['readTessellation']>>;
      adaptive: Awaited<ReturnType<GpuSubdivision['readTessellation']>>;
    }[] = [];
    // The adapter's default first (faceWorkgroupSize: 4 on an emulator, 64 on a GPU), then the rest.
    for (const faceThreads of [...new Set([faceWorkgroupSize(device), 64, 7, 4])]) {
      const gpu = new GpuSubdivision(device, plan, base, { descent, faceThreads });
      try {
        expect(gpu.faceThreads).toBe(faceThreads);
        gpu.setCage(cage.positions);
        await run(gpu, 10);
        const uniform = await gpu.readTessellation();
        const enc = device.createCommandEncoder();
        gpu.encodeAdaptive(enc, {
          viewProjection: viewProjection(camera, 320, 240),
          eye: camera.eye,
          width: 320,
          height: 240,
          errorPx: 0.2,
        });
        device.queue.submit([enc.finish()]);
        outputs.push({ uniform, adaptive: await gpu.readTessellation() });
      } finally {
        gpu.destroy();
      }
    }
    for (const mode of ['uniform', 'adaptive'] as const) {
      const first = outputs[0]![mode];
      expect(first.triangles.length).toBeGreaterThan(mode === 'uniform' ? 0 : 2000);
      for (const o of outputs.slice(1)) {
        expect(o[mode].triangles).toEqual(first.triangles);
        expect(o[mode].positions).toEqual(first.positions);
        expect(o[mode].normals).toEqual(first.normals);
      }
    }
    expect(() => new GpuSubdivision(device, plan, base, { descent, faceThreads: 3 })).toThrow(/faceThreads must be an integer from 4/);
  });
});

describe.skipIf(skip)('the flat uniform writers', () => {
  test.each(['pyramid', 'catmark_hole_test2.obj'])(
    "the adapter's writer workgroup (writeWorkgroupSize), 1, 7 and 256 threads write the same output (%s: sub-faces, holes)",
    async (name) => {
      const cage = name.endsWith('.obj') ? shared(name) : BUILTIN_CAGES[name]!();
      const plan = buildPlan(cage, { finestLevel: 8 });
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const outputs: Awaited<ReturnType<GpuSubdivision['readTessellation']>>[] = [];
      for (const writeThreads of [...new Set([writeWorkgroupSize(device), 1, 7, 256])]) {
        const gpu = new GpuSubdivision(device, plan, base, { descent, writeThreads });
        try {
          expect(gpu.writeThreads).toBe(writeThreads);
          gpu.setCage(cage.positions);
          await run(gpu, 6);
          outputs.push(await gpu.readTessellation());
        } finally {
          gpu.destroy();
        }
      }
      // The CPU mirror, index for index.
      const cpu = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), 6);
      expect(outputs[0]!.triangles).toEqual(cpu.triangles);
      for (const o of outputs.slice(1)) {
        expect(o.triangles).toEqual(outputs[0]!.triangles);
        expect(o.positions).toEqual(outputs[0]!.positions);
        expect(o.normals).toEqual(outputs[0]!.normals);
      }
      expect(() => new GpuSubdivision(device, plan, base, { descent, writeThreads: 0 })).toThrow(/writeThreads must be an integer from 1/);
    },
  );

  test('a static frame records count, scan, finish, markBlocks and six writers; triangleInfo only when asked for', async () => {
    const c = BUILTIN_CAGES.cube!();
    const gpu = new GpuSubdivision(device, buildPlan(c), buildTopology(c).level);
    try {
      gpu.setCage(c.positions);
      await run(gpu, 4); // the subdivision pass, and the buffers sized
      const triangles = gpu.outputSize(4).triangles;
      const plain = await countDispatches(gpu, { segments: 4 });
      // The cube's 6 faces: 4·6 + 1 counts, one scan block.
      expect(plain).toEqual({ 'ccsubdiv tessellation': 1 + 1 + 1 + 1 + 6 });
      const untouched = new Uint32Array(await readBuffer(gpu.buffers.triangleInfo, 4 * triangles));
      // Never written: as created (zero; every code written has a hidden diagonal, so is not).
      expect(untouched.every((w) => w === 0)).toBe(true);
      const without = await gpu.readTessellation();
      expect(await countDispatches(gpu, { segments: 4, triangleInfo: true })).toEqual({ 'ccsubdiv tessellation': 11 });
      const info = new Uint32Array(await readBuffer(gpu.buffers.triangleInfo, 4 * triangles));
      // Every triangle's code: the cube's faces are Subdiv-1 ring sections (code 5) with the factor K
      // and one of the two hidden diagonals.
      for (const w of info) {
        expect(w & 7).toBe(5);
        expect((w >>> 8) & 255).toBe(4);
        expect([2, 3]).toContain((w >>> 3) & 3);
      }
      const withInfo = await gpu.readTessellation();
      expect(withInfo.triangles).toEqual(without.triangles);
      expect(withInfo.positions).toEqual(without.positions);
    } finally {
      gpu.destroy();
    }
  });
});

/** The dispatches (direct and indirect) one encode records, per compute pass label. */
async function countDispatches(gpu: GpuSubdivision, settings: TessellationSettings): Promise<Record<string, number>> {
  const enc = device.createCommandEncoder();
  const counts: Record<string, number> = {};
  const counting = new Proxy(enc, {
    get(target, key) {
      if (key === 'beginComputePass') {
        return (descriptor: GPUComputePassDescriptor) => {
          const pass = target.beginComputePass(descriptor);
          const label = descriptor.label ?? '';
          counts[label] = 0;
          return new Proxy(pass, {
            get(p, k) {
              const v = Reflect.get(p, k) as unknown;
              if (typeof v !== 'function') return v;
              if (k === 'dispatchWorkgroups' || k === 'dispatchWorkgroupsIndirect') counts[label]!++;
              return (v as (...a: unknown[]) => unknown).bind(p);
            },
          });
        };
      }
      const v = Reflect.get(target, key) as unknown;
      return typeof v === 'function' ? (v as (...a: unknown[]) => unknown).bind(target) : v;
    },
  });
  device.pushErrorScope('validation');
  gpu.encode(counting, settings);
  device.queue.submit([enc.finish()]);
  expect((await device.popErrorScope())?.message ?? null).toBeNull();
  return counts;
}

describe.skipIf(skip)('rows of one-patch faces', () => {
  test.each(['catmark_edgecorner.obj', 'cube', 'pyramid'])(
    "the adapter's row run (rowRunLength), runs of 1 and 3 points and whole rows, with 4 and 64 threads, write the same output, uniform and adaptive (%s: one-patch faces with sharp lines; quarters of ring cells, K = 8; sub-faces of triangles, K = 16)",
    async (name) => {
      const cage = name.endsWith('.obj') ? shared(name) : BUILTIN_CAGES[name]!();
      // Machinery, not depth: finest level 8 keeps the descent (and the test's time) small.
      const plan = buildPlan(cage, { finestLevel: 8 });
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const mirror = new DescentEvaluator(plan, descent, cage.positions);
      if (name === 'cube') expect(descent.ringPatchFirst).toBeLessThan(descent.patchPoints.length / 16);
      else if (name === 'pyramid') expect(plan.ptexRootLevel.some((r, p) => r === 1 && descent.lineRegions[2 * p] !== NO_LINES)).toBe(true);
      else expect(plan.ptexDepth.some((d, p) => d === 0 && mirror.regionPatch(p, 0, 0) >= 0)).toBe(true);
      const box = bounds(cage.positions);
      const camera = frameCamera(box.min, box.max, 320, 240);
      const outputs: Awaited<ReturnType<GpuSubdivision['readTessellation']>>[][] = [];
      for (const [faceThreads, rowRun] of [
        [4, undefined],
        [4, 1],
        [4, 3],
        [64, 3],
        [64, 1 << 16],
      ] as const) {
        // The flat writers (uniform and adaptive) with the same thread counts.
        const gpu = new GpuSubdivision(device, plan, base, { descent, faceThreads, rowRun, writeThreads: faceThreads });
        try {
          expect(gpu.rowRun).toBe(rowRun ?? rowRunLength(device));
          gpu.setCage(cage.positions);
          await run(gpu, name === 'pyramid' ? 16 : 8);
          const uniform = await gpu.readTessellation();
          const enc = device.createCommandEncoder();
          gpu.encodeAdaptive(enc, {
            viewProjection: viewProjection(camera, 320, 240),
            eye: camera.eye,
            width: 320,
            height: 240,
            errorPx: 0.1,
          });
          device.queue.submit([enc.finish()]);
          outputs.push([uniform, await gpu.readTessellation()]);
        } finally {
          gpu.destroy();
        }
      }
      for (const mode of [0, 1]) {
        const first = outputs[0]![mode]!;
        expect(first.triangles.length).toBeGreaterThan(mode === 0 ? 0 : 2000);
        for (const o of outputs.slice(1)) {
          expect(o[mode]!.triangles).toEqual(first.triangles);
          expect(o[mode]!.positions).toEqual(first.positions);
          expect(o[mode]!.normals).toEqual(first.normals);
        }
      }
      expect(() => new GpuSubdivision(device, plan, base, { descent, rowRun: 0 })).toThrow(/rowRun must be a positive integer/);
    },
  );
});

describe.skipIf(skip)('the point buffer over several storage bindings', () => {
  test('points split into 3–4 chunks (rings kept whole; on the creased cube a boundary inside the derived points; on the cube rings whose block patches are line regions) give the same points and output, uniform and adaptive, the rings in a dispatch per block or in one', async () => {
    // The cube: its rings' block patches (line regions, plan/lineRegions.ts) read ring points that the split moves.
    for (const name of ['pyramid', 'catmark_cube_creases1.obj', 'cube']) {
      const cage = name.endsWith('.obj') ? shared(name) : BUILTIN_CAGES[name]!();
      // Machinery, not depth: finest level 8 keeps the rings (and the test's time) small.
      const plan = buildPlan(cage, { finestLevel: 8 });
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const total = plan.numBaseVertices + descent.ringPointBase + descent.numRingPoints;
      const box = bounds(cage.positions);
      const camera = frameCamera(box.min, box.max, 320, 240);
      const results: {
        points: Float32Array;
        uniform: Awaited<ReturnType<GpuSubdivision['readTessellation']>>;
        adaptive: Awaited<ReturnType<GpuSubdivision['readTessellation']>>;
      }[] = [];
      // One binding; then a third of the points per binding (plus one, so that no chunk ends at a
      // section's end), the rings by the adapter's default (ringDispatchMode) and in one dispatch.
      const configs = [
        {},
        { maxPointsPerBinding: Math.ceil(total / 3) + 1 },
        {
          maxPointsPerBinding: Math.ceil(total / 3) + 1,
          ringDispatch: ringDispatchMode(device) === 'one' ? ('per-block' as const) : ('one' as const),
        },
      ];
      for (const config of configs) {
        const { maxPointsPerBinding } = config as { maxPointsPerBinding?: number };
        const gpu = new GpuSubdivision(device, plan, base, { descent, ...config });
        expect(gpu.ringDispatch).toBe((config as { ringDispatch?: string }).ringDispatch ?? ringDispatchMode(device));
        try {
          gpu.setCage(cage.positions);
          // K = 8: the quarters of ring cells go by lines (their patches' ring points moved with the rings).
          await run(gpu, 8);
          const uniform = await gpu.readTessellation();
          const points = await gpu.readPoints();
          device.pushErrorScope('validation');
          const enc = device.createCommandEncoder();
          gpu.encodeAdaptive(enc, {
            viewProjection: viewProjection(camera, 320, 240),
            eye: camera.eye,
            width: 320,
            height: 240,
            errorPx: 2,
          });
          device.queue.submit([enc.finish()]);
          expect((await device.popErrorScope())?.message ?? null).toBeNull();
          results.push({ points, uniform, adaptive: await gpu.readTessellation() });
          // 3 chunks' worth of points, or 4 with the padding that keeps each ring in one chunk.
          if (maxPointsPerBinding) expect(gpu.pointBindings).toBeGreaterThanOrEqual(3);
          else expect(gpu.pointBindings).toBe(1);
        } finally {
          gpu.destroy();
        }
      }
      const [one, ...others] = results as [(typeof results)[0], ...typeof results];
      expect(one.points.length).toBe(3 * (total - plan.numBaseVertices));
      for (const split of others) {
        expect(split.points).toEqual(one.points);
        for (const mode of ['uniform', 'adaptive'] as const) {
          expect(one[mode].triangles.length, `${name} ${mode}`).toBeGreaterThan(0);
          expect(split[mode].triangles).toEqual(one[mode].triangles);
          expect(split[mode].positions).toEqual(one[mode].positions);
          expect(split[mode].normals).toEqual(one[mode].normals);
        }
      }
      // The split is real: rings in several chunks, and on the creased cube the first boundary among the derived points.
      expect(descent.numRingPoints, name).toBeGreaterThan(Math.ceil(total / 3) + 1);
      if (name === 'cube') expect(descent.ringPatchRing.length).toBeGreaterThan(0);
      if (name.endsWith('.obj'))
        expect(
          plan.numBaseVertices + descent.numPlanPoints < Math.ceil(total / 3) + 1 &&
            Math.ceil(total / 3) + 1 < plan.numBaseVertices + descent.ringPointBase,
        ).toBe(true);
    }
  }, 240_000);

  test('more chunks than the device has storage bindings for, or a ring larger than one, is a clear gpu error', () => {
    // Finest level 8: rings small enough that 400 points per binding (a valence-3 ring with its Gregory cells: 340) fit each one.
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage, { finestLevel: 8 });
    const base = buildTopology(cage).level;
    const descent = compileDescent(plan);
    const total = plan.numBaseVertices + descent.ringPointBase + descent.numRingPoints;
    // The first ring laid out (a valence-3 one) and its size, as the layout counts it.
    const firstRing = descent.ringThreads[0]!;
    const firstRingPoints = ringPointCount(descent.rings[RING_STRIDE * firstRing]!, descent.rings[RING_STRIDE * firstRing + 2]!);
    expect(descent.rings[RING_STRIDE * firstRing]).toBe(3);
    expect(firstRingPoints).toBeGreaterThan(100);
    expect(firstRingPoints).toBeLessThan(400);
    expect(device.limits.maxStorageBuffersPerShaderStage).toBeLessThan(7 + total / 400);
    expect(() => new GpuSubdivision(device, plan, base, { maxPointsPerBinding: 400 })).toThrow(
      /points buffer needs \d+ bytes, \d+ storage bindings of at most 6400 bytes: .* more than this device allows per shader stage/,
    );
    expect(() => new GpuSubdivision(device, plan, base, { maxPointsPerBinding: 100 })).toThrow(
      `a ring of valence 3 needs ${firstRingPoints} points, more than one storage binding of this device holds (100)`,
    );
  });
});

describe.skipIf(skip)('ring steps a frame needs', () => {
  test('coarse grids step the rings no deeper than they read: each K around the powers of two gives the bytes of the full pass, and one step fewer does not (each run on a fresh buffer, whose unstepped blocks are zeros)', async () => {
    // The cube's rings are cage vertices (regions of quads); the pyramid's also the centres of
    // triangles (sub-faces, S = K/2); the creased cube's also rings deep in local meshes.
    const cases = [
      ['cube', [1, 2, 3, 4, 5, 7, 8, 9, 16, 17]],
      ['pyramid', [2, 4, 6, 8, 10, 16, 18]],
      ['creased-cube', [3, 4, 6, 9]],
    ] as const;
    for (const [name, Ks] of cases) {
      const cage = BUILTIN_CAGES[name]!();
      const plan = buildPlan(cage);
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const full = new GpuSubdivision(device, plan, base, { descent });
      full.requireFullRings();
      full.setCage(cage.positions);
      const fullSteps = descent.ringStepThreads.length;
      let short = 0;
      let stepped = 0;
      let tight = 0;
      const fresh = async (K: number, fewer: number) => {
        const gpu = new GpuSubdivision(device, plan, base, { descent });
        try {
          const steps = gpu.ringStepsFor(K);
          // A test hook: this object's frames step `fewer` less than they need.
          Object.assign(gpu, { ringStepsFor: () => steps - fewer });
          gpu.setCage(cage.positions);
          await run(gpu, K);
          return { steps, out: await gpu.readTessellation() };
        } finally {
          gpu.destroy();
        }
      };
      try {
        for (const K of Ks) {
          await run(full, K);
          const want = await full.readTessellation();
          const { steps, out: got } = await fresh(K, 0);
          expect(got.triangles, `${name} K = ${K}`).toEqual(want.triangles);
          expect(got.positions, `${name} K = ${K} (${steps} steps)`).toEqual(want.positions);
          expect(got.normals, `${name} K = ${K}`).toEqual(want.normals);
          if (steps < fullSteps) short++;
          if (steps > 0) {
            stepped++;
            const less = (await fresh(K, 1)).out;
            if (less.positions.some((x, i) => x !== want.positions[i])) tight++;
          }
        }
      } finally {
        full.destroy();
      }
      // The saving is real (coarse grids step less than the full pass), and the steps are no more than needed.
      expect(short, name).toBeGreaterThan(Ks.length / 2);
      expect(stepped, name).toBeGreaterThan(Ks.length / 2);
      expect(tight, name).toBe(stepped);
    }
  }, 240_000);

  test('points read after a short pass, and an adaptive frame after a uniform one, get every block (the pass runs again in full)', async () => {
    const cage = BUILTIN_CAGES.cube!();
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const descent = compileDescent(plan);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 320, 240);
    const adaptive = async (gpu: GpuSubdivision) => {
      const enc = device.createCommandEncoder();
      gpu.encodeAdaptive(enc, { viewProjection: viewProjection(camera, 320, 240), eye: camera.eye, width: 320, height: 240, errorPx: 0.5 });
      device.queue.submit([enc.finish()]);
      return gpu.readTessellation();
    };
    const fresh = () => {
      const gpu = new GpuSubdivision(device, plan, base, { descent });
      gpu.setCage(cage.positions);
      return gpu;
    };
    const [a, b, c] = [fresh(), fresh(), fresh()];
    try {
      await run(a, 2);
      const pts = await a.readPoints();
      // Points as positions; the rings' normal slots (unit vectors) as angles, as in compare().
      const normalSlot = ringNormalSlots(descent);
      let maxQ = 0;
      let maxSlotDeg = 0;
      for (let q = 0; q < pts.length / 3; q++) {
        if (normalSlot[q]) {
          const dotN =
            pts[3 * q]! * mirror.points[3 * q]! + pts[3 * q + 1]! * mirror.points[3 * q + 1]! + pts[3 * q + 2]! * mirror.points[3 * q + 2]!;
          maxSlotDeg = Math.max(maxSlotDeg, (Math.acos(Math.min(1, dotN)) * 180) / Math.PI);
          continue;
        }
        for (let c = 0; c < 3; c++) maxQ = Math.max(maxQ, Math.abs(pts[3 * q + c]! - mirror.points[3 * q + c]!));
      }
      console.log(`points after a short pass: ${maxQ.toExponential(1)}, ring normals ${maxSlotDeg.toFixed(4)}°`);
      expect(maxQ).toBeLessThan(1e-5); // 7e-8 measured
      // float32 differences of points 2^-10 apart at finest level 10: 0.02° measured (4.5e-5 as components).
      expect(maxSlotDeg).toBeLessThan(0.1);
      await run(b, 2);
      const after = await adaptive(b);
      const alone = await adaptive(c);
      expect(alone.triangles.length).toBeGreaterThan(0);
      expect(after.triangles).toEqual(alone.triangles);
      expect(after.positions).toEqual(alone.positions);
    } finally {
      for (const g of [a, b, c]) g.destroy();
    }
  });
});

describe.skipIf(skip)('GPU budgets and animation', () => {
  const cage = () => BUILTIN_CAGES['creased-cube']!();

  test('a triangle budget lowers K; the output stays a closed manifold and matches the CPU at that K', async () => {
    const c = cage();
    const plan = buildPlan(c);
    const base = buildTopology(c).level;
    const full = new GpuSubdivision(device, plan, base).outputSize(16).triangles;
    const gpu = new GpuSubdivision(device, plan, base, { maxTriangles: Math.floor(full / 3) });
    try {
      gpu.setCage(c.positions);
      const r = await run(gpu, 16);
      expect(r.degraded).toBe(true);
      expect(r.segments).toBeLessThan(16);
      expect(r.triangles).toBeLessThanOrEqual(Math.floor(full / 3));
      expect(gpu.outputSize(r.segments + 1).triangles).toBeGreaterThan(Math.floor(full / 3)); // the largest K that fits
      expect(await gpu.readStats()).toEqual({ vertices: r.vertices, triangles: r.triangles, overflow: false });
      const mesh = await gpu.readTessellation();
      expectClosedManifold(mesh.triangles, r.vertices);
      const want = tessellateUniform(plan, base, new LimitEvaluator(plan, c.positions), r.segments);
      expect(mesh.triangles).toEqual(want.triangles);
    } finally {
      gpu.destroy();
    }
  });

  test('device buffer limits lower K too; nothing fits → nothing is recorded and the draw is empty', async () => {
    const c = cage();
    const plan = buildPlan(c);
    const base = buildTopology(c).level;
    const probe = new GpuSubdivision(device, plan, base);
    const bytes = probe.outputSize(8).vertices * 24 + 16;
    probe.destroy();
    const gpu = new GpuSubdivision(device, plan, base, { maxBufferBytes: Math.max(bytes, 1 << 18) });
    try {
      gpu.setCage(c.positions);
      const r = await run(gpu, 64);
      expect(r.degraded).toBe(true);
      expect(r.vertices * 24).toBeLessThanOrEqual(Math.max(bytes, 1 << 18));
      const none = new GpuSubdivision(device, plan, base, { maxTriangles: 1 });
      try {
        none.setCage(c.positions);
        const z = await run(none, 4);
        expect(z).toEqual({ segments: 0, vertices: 0, triangles: 0, degraded: true });
        const args = new Uint32Array(await readBuffer(none.buffers.drawArgs, 16));
        expect(args[0]).toBe(0);
      } finally {
        none.destroy();
      }
    } finally {
      gpu.destroy();
    }
  });

  test('the GPU guard: output larger than the buffers is never written and draws nothing', async () => {
    const c = cage();
    const plan = buildPlan(c);
    const base = buildTopology(c).level;
    const gpu = new GpuSubdivision(device, plan, base);
    try {
      gpu.setCage(c.positions);
      await run(gpu, 2); // allocates buffers for K = 2
      const before = new Uint8Array(await readBuffer(gpu.buffers.indices, gpu.outputSize(2).triangles * 12));
      const r = await run(gpu, 12, { noDegrade: true }); // far too big for them
      expect(r.segments).toBe(12);
      const stats = await gpu.readStats();
      expect(stats).toEqual({ vertices: gpu.outputSize(12).vertices, triangles: gpu.outputSize(12).triangles, overflow: true });
      expect(new Uint32Array(await readBuffer(gpu.buffers.drawArgs, 16))[0]).toBe(0);
      expect(new Uint8Array(await readBuffer(gpu.buffers.indices, before.length))).toEqual(before);
    } finally {
      gpu.destroy();
    }
  });

  test('setCage: a moved cage gives the CPU surface of the moved cage (the subdivision pass reruns)', async () => {
    const c = cage();
    const plan = buildPlan(c);
    const base = buildTopology(c).level;
    const gpu = new GpuSubdivision(device, plan, base);
    try {
      gpu.setCage(c.positions);
      await run(gpu, 4);
      const moved = c.positions.map((x, i) => x * (1 + 0.3 * Math.sin(i)));
      gpu.setCage(moved);
      await run(gpu, 4);
      const got = await gpu.readTessellation();
      const want = tessellateUniform(plan, base, new LimitEvaluator(plan, moved), 4);
      let max = 0;
      for (let i = 0; i < want.positions.length; i++) max = Math.max(max, Math.abs(got.positions[i]! - want.positions[i]!));
      expect(max).toBeLessThan(1e-5);
      // Static: without setCage, encode skips the subdivision pass and the output stays.
      await run(gpu, 4);
      const again = await gpu.readTessellation();
      expect(again.positions).toEqual(got.positions);
    } finally {
      gpu.destroy();
    }
  });

  test('timestampWrites: the passes write GPU timestamps when asked (subdivision only when the cage changed)', async (ctx) => {
    if (!device.features.has('timestamp-query')) ctx.skip(); // the adapter has no timestamps: reported as skipped
    const c = cage();
    const plan = buildPlan(c);
    const base = buildTopology(c).level;
    const gpu = new GpuSubdivision(device, plan, base);
    const querySet = device.createQuerySet({ type: 'timestamp', count: 4 });
    const resolve = device.createBuffer({
      size: 32,
      usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST,
    });
    const writes = (querySet: GPUQuerySet) => ({
      subdivision: { querySet, beginningOfPassWriteIndex: 0, endOfPassWriteIndex: 1 },
      tessellation: { querySet, beginningOfPassWriteIndex: 2, endOfPassWriteIndex: 3 },
    });
    const timestampWrites = writes(querySet);
    const frame = async (encode: (enc: GPUCommandEncoder) => void, qs = querySet) => {
      device.pushErrorScope('validation');
      const enc = device.createCommandEncoder();
      enc.clearBuffer(resolve);
      encode(enc);
      enc.resolveQuerySet(qs, 0, 4, resolve, 0);
      device.queue.submit([enc.finish()]);
      expect((await device.popErrorScope())?.message ?? null).toBeNull();
      return new BigUint64Array(await readBuffer(resolve, 32));
    };
    try {
      gpu.setCage(c.positions);
      const t = await frame((enc) => gpu.encode(enc, { segments: 4, timestampWrites }));
      expect(t[1]! >= t[0]! && t[3]! >= t[2]! && t[2]! > 0n).toBe(true);
      gpu.setCage(c.positions);
      const eye = [0, 0, 4];
      const a = await frame((enc) =>
        gpu.encodeAdaptive(enc, {
          viewProjection: viewProjection({ eye: [0, 0, 4], target: [0, 0, 0], fovDeg: 45 }, 64, 64),
          eye,
          width: 64,
          height: 64,
          timestampWrites,
        }),
      );
      expect(a[1]! >= a[0]! && a[3]! >= a[2]! && a[2]! > 0n).toBe(true);
      expect((await gpu.readStats()).triangles).toBeGreaterThan(0);
      // The cage did not change: no subdivision pass, so a fresh query set's first two stay unwritten (0).
      const fresh = device.createQuerySet({ type: 'timestamp', count: 4 });
      const s = await frame((enc) => gpu.encode(enc, { segments: 4, timestampWrites: writes(fresh) }), fresh);
      fresh.destroy();
      expect([s[0], s[1], s[2]! > 0n]).toEqual([0n, 0n, true]);
    } finally {
      gpu.destroy();
      querySet.destroy();
      resolve.destroy();
    }
  });

  test('a buffer the device refuses for lack of memory is a gpu CcError naming it, from ready() and every later call', async () => {
    const c = BUILTIN_CAGES.torus!();
    const plan = buildPlan(c);
    const refusing = refusingDevice(device, 'ccsubdiv plan table');
    const gpu = new GpuSubdivision(refusing, plan, buildTopology(c).level);
    try {
      await expect(gpu.ready()).rejects.toThrow(/out of memory: the device refused the plan table buffer \(\d+ bytes\)/);
      expect(() => gpu.setCage(c.positions)).toThrow(/out of memory/);
      expect(() => gpu.encode(device.createCommandEncoder(), { segments: 2 })).toThrow(/out of memory/);
      await expect(gpu.readTessellation()).rejects.toThrow(/out of memory/);
    } finally {
      gpu.destroy();
    }
  });

  test('a position past float32 range is a geometry error from setCage, naming the vertex', () => {
    const c = BUILTIN_CAGES.torus!();
    const plan = buildPlan(c);
    const gpu = new GpuSubdivision(device, plan, buildTopology(c).level);
    try {
      const p = Float64Array.from(c.positions);
      p[3 * 5 + 1] = 1e39; // fine in double precision (the CPU path), infinite in float32
      expect(() => gpu.setCage(p)).toThrow(/vertex 5: vertex 5's position \(.*1e\+39.*\) is not finite in float32/);
    } finally {
      gpu.destroy();
    }
  });

  test('a cage bigger than the device allows is a clear error, not a validation error', () => {
    const c = BUILTIN_CAGES.torus!();
    const plan = buildPlan(c);
    expect(() => new GpuSubdivision(device, plan, buildTopology(c).level, { maxBufferBytes: 64 })).toThrow(/more than this device allows/);
  });
});

describe.skipIf(skip)('colour modes of the GPU output', () => {
  test('triangles in ring regions carry their ring level: deeper toward the extraordinary vertex', async () => {
    const c = BUILTIN_CAGES.cube!();
    const gpu = new GpuSubdivision(device, buildPlan(c), buildTopology(c).level);
    try {
      gpu.setCage(c.positions);
      const r = await run(gpu, 16, { triangleInfo: true });
      const info = new Uint32Array(await readBuffer(gpu.buffers.triangleInfo, 4 * r.triangles));
      const levels = new Set<number>();
      for (const w of info) if ((w & 7) === 5) levels.add((w >>> 16) & 15);
      // K = 16 on a ring section of a Subdiv-1 face (level 1): samples reach 3 halvings.
      // A ring region's root cell always splits: its triangles start at level 1.
      expect(Math.max(...levels)).toBeGreaterThanOrEqual(3);
      expect(Math.min(...levels)).toBe(1);
      for (const w of info) expect((w >>> 8) & 255).toBe(16);
    } finally {
      gpu.destroy();
    }
  });

  test("'factors' shows the tessellation factor (K = 2 blue, K = 32 red); 'normals' the normal (facing the eye: blue)", async () => {
    const c = BUILTIN_CAGES.cube!();
    const plan = buildPlan(c);
    const gpu = new GpuSubdivision(device, plan, buildTopology(c).level);
    try {
      gpu.setCage(c.positions);
      const centre = async (K: number, colorMode: 'factors' | 'normals') => {
        await run(gpu, K, { triangleInfo: colorMode === 'factors' });
        const box = bounds((await gpu.readTessellation()).positions);
        const rgb = await renderToRgb(device, { ...gpu.buffers, bounds: box }, { width: 32, height: 24, colorMode });
        const at = 3 * (12 * 32 + 16);
        return [rgb[at]!, rgb[at + 1]!, rgb[at + 2]!];
      };
      const low = await centre(2, 'factors');
      const high = await centre(32, 'factors');
      expect(low[2]).toBeGreaterThan(low[0]!); // blue end
      expect(high[0]).toBeGreaterThan(high[2]!); // red end
      const n = await centre(4, 'normals');
      expect(n[2]).toBeGreaterThan(200); // normal ≈ +Z (toward the default eye) → (128, 128, 255)
      expect(Math.abs(n[0]! - 128)).toBeLessThan(40);
    } finally {
      gpu.destroy();
    }
  });
});

describe.skipIf(skip)('device loss', () => {
  test('is reported by every later call as a CcError naming what to do, never a crash', async () => {
    const own = (await requestNodeDevice()).device;
    const c = BUILTIN_CAGES.cube!();
    const gpu = new GpuSubdivision(own, buildPlan(c), buildTopology(c).level);
    gpu.setCage(c.positions);
    own.destroy();
    await own.lost;
    await new Promise((r) => setTimeout(r, 0));
    expect(gpu.lostReason).toMatch(/destroyed/);
    expect(() => gpu.encode(own.createCommandEncoder(), { segments: 2 })).toThrow(/device was lost .*new GpuSubdivision/);
    expect(() => gpu.setCage(c.positions)).toThrow(/device was lost/);
  });
});

async function readBuffer(buffer: GPUBuffer, bytes: number): Promise<ArrayBuffer> {
  const size = Math.max(4, Math.ceil(bytes / 4) * 4);
  const staging = device.createBuffer({ size, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const enc = device.createCommandEncoder();
  enc.copyBufferToBuffer(buffer, 0, staging, 0, size);
  device.queue.submit([enc.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const out = staging.getMappedRange().slice(0);
  staging.destroy();
  return out;
}

/** Every undirected edge in exactly two triangles, once in each direction; every vertex used. */
function expectClosedManifold(tris: Uint32Array, nv: number): void {
  const directed = new Map<string, number>();
  const used = new Uint8Array(nv);
  for (let t = 0; t < tris.length; t += 3) {
    for (let k = 0; k < 3; k++) {
      const a = tris[t + k]!;
      const b = tris[t + ((k + 1) % 3)]!;
      used[a] = 1;
      directed.set(`${a},${b}`, (directed.get(`${a},${b}`) ?? 0) + 1);
    }
  }
  let bad = 0;
  for (const [key, n] of directed) {
    const [a, b] = key.split(',');
    if (n !== 1 || directed.get(`${b},${a}`) !== 1) bad++;
  }
  expect(bad).toBe(0);
  expect(used.every((u) => u === 1)).toBe(true);
}
