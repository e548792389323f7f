/**
 * Adaptive tessellation on the GPU (shaders/adaptive.wgsl) against its CPU mirrors: the
 * factors against adaptiveFactors (tess/factors.ts), the output against tessellateAdaptive
 * (tess/adaptive.ts) given the GPU's own factors — index for index — and the invariants:
 * closed cages stay closed indexed manifolds at seeded random cameras, off-screen faces emit
 * nothing, the triangle budget is never exceeded.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { compileDescent, regionPatch } from '../../src/plan/descent.js';
import { frameCamera, viewProjection, bounds, type Camera } from '../../src/gpu/camera.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import type { Cage } from '../../src/mesh/cage.js';
import { requestNodeDevice } from '../../src/node/gpu.js';
import { buildPlan } from '../../src/plan/plan.js';
import { ADAPTIVE_CONTROL, RECOUNT } from '../../src/gpu/layout.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { adaptiveFactors } from '../../src/tess/factors.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';

const skip = process.env.CCSUBDIV_NO_GPU === '1';
const SUZANNE = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'models', 'suzanne.obj');
const FAN = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv', 'catmark_fan.obj');
let device: GPUDevice;
beforeAll(async () => {
  if (skip) return;
  device = (await requestNodeDevice()).device;
});
afterAll(() => device?.destroy());

const W = 320;
const H = 240;

/** A seeded camera around the cage: random direction, distance 1.5–4 bounding radii. */
function randomCamera(cage: Cage, seed: number): Camera {
  let x = seed * 2654435761 + 1;
  const rnd = () => (x = (x * 1103515245 + 12345) >>> 0) / 2 ** 32;
  const box = bounds(cage.positions);
  const c = [0, 1, 2].map((i) => (box.min[i]! + box.max[i]!) / 2) as [number, number, number];
  const r = 0.5 * Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
  const th = 2 * Math.PI * rnd();
  const ph = Math.acos(2 * rnd() - 1);
  const d = r * (1.5 + 2.5 * rnd());
  const eye: [number, number, number] = [
    c[0] + d * Math.sin(ph) * Math.cos(th),
    c[1] + d * Math.cos(ph),
    c[2] + d * Math.sin(ph) * Math.sin(th),
  ];
  return frameCamera(box.min, box.max, W, H, { eye, target: c, fovDeg: 40 });
}

async function runAdaptive(gpu: GpuSubdivision, camera: Camera, extra: Record<string, number | boolean> = {}) {
  device.pushErrorScope('validation');
  const enc = device.createCommandEncoder();
  gpu.encodeAdaptive(enc, { viewProjection: viewProjection(camera, W, H), eye: camera.eye, width: W, height: H, ...extra });
  device.queue.submit([enc.finish()]);
  expect((await device.popErrorScope())?.message ?? null).toBeNull();
  return gpu.readStats();
}

function closedManifold(tris: Uint32Array): number {
  const directed = new Map<number, number>();
  const key = (a: number, b: number) => a * 0x100000 + b;
  for (let t = 0; t < tris.length; t += 3) {
    for (let k = 0; k < 3; k++) {
      const a = tris[t + k]!;
      const b = tris[t + ((k + 1) % 3)]!;
      directed.set(key(a, b), (directed.get(key(a, b)) ?? 0) + 1);
    }
  }
  let bad = 0;
  for (const [k, n] of directed) {
    const a = Math.floor(k / 0x100000);
    const b = k % 0x100000;
    if (n !== 1 || directed.get(key(b, a)) !== 1) bad++;
  }
  return bad;
}

const NO_CULL = { cullMargin: -1, backfaceCos: 2 };

/** The first `n` words of a GPU buffer. */
async function readWords(buffer: GPUBuffer, n: number): Promise<Uint32Array> {
  const staging = device.createBuffer({ size: Math.max(4, 4 * n), usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const enc = device.createCommandEncoder();
  enc.copyBufferToBuffer(buffer, 0, staging, 0, Math.max(4, 4 * n));
  device.queue.submit([enc.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const words = new Uint32Array(staging.getMappedRange().slice(0, 4 * n));
  staging.destroy();
  return words;
}

describe.skipIf(skip)('adaptive tessellation on the GPU', () => {
  test.each(['cube', 'creased-cube', 'torus', 'pyramid'])(
    '%s: GPU = CPU (factors, layout, positions) at seeded cameras; closed',
    async (name) => {
      const cage = BUILTIN_CAGES[name]!();
      const plan = buildPlan(cage);
      const base = buildTopology(cage).level;
      const gpu = new GpuSubdivision(device, plan, base, { maxAdaptiveTriangles: 1 << 18 });
      const ev = new LimitEvaluator(plan, cage.positions);
      // The GPU's own surface: its factors come from bounds on these control nets (boundedFactors).
      const nets = new DescentEvaluator(plan, compileDescent(plan), cage.positions);
      const layout = tessLayout(plan, base);
      try {
        gpu.setCage(cage.positions);
        for (let seed = 1; seed <= 3; seed++) {
          const camera = randomCamera(cage, seed + name.length * 7);
          // `cull: false` (the library's --no-cull) is NO_CULL on the GPU: the CPU's factors below take NO_CULL.
          const stats = await runAdaptive(gpu, camera, { cull: false, errorPx: 0.5 });
          expect(stats.overflow).toBe(false);
          const got = await gpu.readTessellation();
          const factors = await gpu.readFactors();
          // Factors: the CPU metric in float64, the GPU's in float32 — identical here (issue 26 item 1).
          const cpu = adaptiveFactors(plan, base, layout, nets, {
            viewProjection: viewProjection(camera, W, H),
            eye: camera.eye,
            width: W,
            height: H,
            ...NO_CULL,
          });
          expect(Array.from(factors.edge)).toEqual(Array.from(cpu.edge));
          expect(Array.from(factors.face)).toEqual(Array.from(cpu.face));
          // Output: index for index the CPU's with the GPU's factors.
          const want = tessellateAdaptive(plan, base, ev, factors);
          expect(got.triangles).toEqual(want.triangles);
          let maxP = 0;
          for (let i = 0; i < want.positions.length; i++) maxP = Math.max(maxP, Math.abs(got.positions[i]! - want.positions[i]!));
          expect(maxP).toBeLessThan(1e-4);
          expect(closedManifold(got.triangles)).toBe(0);
          expect(stats.triangles).toBe(got.triangles.length / 3);
        }
      } finally {
        gpu.destroy();
      }
    },
    180_000,
  );

  // The descent's level-10 cells at catmark_fan's non-manifold vertices: without LEAF_CELLS (on
  // either side) their float32 second differences times N² gave the GPU factors of 5–7 where
  // the CPU's float64 gave 1–2; now a ceil at a float32/float64 boundary is all that differs.
  test.skipIf(!existsSync(FAN))(
    'catmark_fan: GPU and CPU factors within 1 (leaf cells no finer than LEAF_CELLS)',
    { timeout: 180_000 },
    async () => {
      const { cage } = parseObj(readFileSync(FAN, 'utf8'), { file: FAN });
      const plan = buildPlan(cage);
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const gpu = new GpuSubdivision(device, plan, base, { descent, maxAdaptiveTriangles: 1 << 18 });
      try {
        gpu.setCage(cage.positions);
        const box = bounds(cage.positions);
        const camera = frameCamera(box.min, box.max, W, H);
        await runAdaptive(gpu, camera, { cull: false, errorPx: 1 });
        const got = await gpu.readFactors();
        const cpu = adaptiveFactors(plan, base, tessLayout(plan, base), new DescentEvaluator(plan, descent, cage.positions), {
          viewProjection: viewProjection(camera, W, H),
          eye: camera.eye,
          width: W,
          height: H,
          errorPx: 1,
          ...NO_CULL,
        });
        let most = 0;
        for (let e = 0; e < cpu.edge.length; e++) most = Math.max(most, Math.abs(got.edge[e]! - cpu.edge[e]!));
        for (let f = 0; f < cpu.face.length; f++) most = Math.max(most, Math.abs(got.face[f]! - cpu.face[f]!));
        expect(most).toBeLessThanOrEqual(1);
      } finally {
        gpu.destroy();
      }
    },
  );

  test('a finer error target gives more triangles; faces behind the camera or off screen emit nothing', async () => {
    const cage = BUILTIN_CAGES.torus!();
    const plan = buildPlan(cage);
    const gpu = new GpuSubdivision(device, plan, buildTopology(cage).level, { maxAdaptiveTriangles: 1 << 18 });
    try {
      gpu.setCage(cage.positions);
      const camera = randomCamera(cage, 5);
      const coarse = await runAdaptive(gpu, camera, { errorPx: 2 });
      const fine = await runAdaptive(gpu, camera, { errorPx: 0.25 });
      expect(fine.triangles).toBeGreaterThan(coarse.triangles);
      const away: Camera = {
        ...camera,
        target: [2 * camera.eye[0] - camera.target[0], 2 * camera.eye[1] - camera.target[1], 2 * camera.eye[2] - camera.target[2]],
      };
      const none = await runAdaptive(gpu, away, {});
      expect(none.triangles).toBe(0);
    } finally {
      gpu.destroy();
    }
  });

  // The second count round runs only when the budget step scales (finishAdaptive passes its grids
  // on, else zeros): with a budget that binds its grids are the CPU's, with one that does not none.
  test('the triangle budget is never exceeded: factors are scaled down on the GPU, or nothing is drawn', async () => {
    const cage = BUILTIN_CAGES.torus!();
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    for (const budget of [1 << 22, 20_000, 3_000, 50]) {
      const gpu = new GpuSubdivision(device, plan, base, { maxAdaptiveTriangles: budget });
      try {
        gpu.setCage(cage.positions);
        const stats = await runAdaptive(gpu, randomCamera(cage, 9), { errorPx: 0.05, ...NO_CULL });
        const recount = await readWords((gpu as unknown as { adaptive: { recountArgs: GPUBuffer } }).adaptive.recountArgs, RECOUNT.WORDS);
        const args = recount.subarray(RECOUNT.ARGS, RECOUNT.ARGS + 3 * RECOUNT.DISPATCHES);
        const grids = recount.subarray(RECOUNT.GRIDS, RECOUNT.GRIDS + 3 * RECOUNT.DISPATCHES);
        expect(grids[0]).toBeGreaterThan(0);
        expect(Array.from(args)).toEqual(budget === 1 << 22 ? new Array(args.length).fill(0) : Array.from(grids));
        if (budget === 1 << 22) expect(stats.triangles).toBeGreaterThan(20_000);
        if (stats.overflow) {
          const d = new Uint32Array((await gpu.readTessellation()).triangles);
          expect(d.length).toBe(0);
        } else {
          expect(stats.triangles).toBeLessThanOrEqual(budget);
          const got = await gpu.readTessellation();
          expect(closedManifold(got.triangles)).toBe(0);
        }
        if (budget === 20_000) expect(stats.overflow).toBe(false);
      } finally {
        gpu.destroy();
      }
    }
  });

  // The flat writers (a thread per point, a thread per triangle: the strip walk's state in closed
  // form) against tessellateAdaptive on faces of every kind: triangles and n-gons (sub-faces,
  // spokes, the centre), creases, holes, culled faces whose edge samples neighbours use.
  test.each([
    ['catmark_pyramid_creases2.obj', true],
    ['catmark_hole_test2.obj', true],
    ['catmark_smoothtris1.obj', false],
    ['catmark_nonman_verts.obj', true],
  ] as const)('%s: the flat writers give the CPU output index for index (culled: %s)', { timeout: 180_000 }, async (file, cull) => {
    const path = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv', file);
    if (!existsSync(path)) return;
    const { cage } = parseObj(readFileSync(path, 'utf8'), { file: path });
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const gpu = new GpuSubdivision(device, plan, base, { maxAdaptiveTriangles: 1 << 18 });
    try {
      gpu.setCage(cage.positions);
      const camera = randomCamera(cage, file.length);
      const stats = await runAdaptive(gpu, camera, { cull, errorPx: 0.25 });
      const factors = await gpu.readFactors();
      // (hole_test2's camera culls faces: their owned edge samples are still written for the neighbours.)
      if (file === 'catmark_hole_test2.obj')
        expect(Array.from(factors.face).some((m, f) => m === 0 && base.faceOffsets[f + 1]! > base.faceOffsets[f]!)).toBe(true);
      const got = await gpu.readTessellation();
      const want = tessellateAdaptive(plan, base, new LimitEvaluator(plan, cage.positions), factors);
      expect(stats.triangles).toBeGreaterThan(100);
      expect(got.triangles).toEqual(want.triangles);
      let maxP = 0;
      for (let i = 0; i < want.positions.length; i++) maxP = Math.max(maxP, Math.abs(got.positions[i]! - want.positions[i]!));
      expect(maxP).toBeLessThan(1e-3);
    } finally {
      gpu.destroy();
    }
  });

  test('triangleInfo is written only when asked for; an adaptive frame records 12 + 4L dispatches', async () => {
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const gpu = new GpuSubdivision(device, plan, base, { maxAdaptiveTriangles: 1 << 16 });
    try {
      gpu.setCage(cage.positions);
      const camera = randomCamera(cage, 5);
      const settings = { viewProjection: viewProjection(camera, W, H), eye: camera.eye, width: W, height: H, cull: false, errorPx: 0.5 };
      // A frame at 2 px with the codes written; the info buffer (not writable from the host) keeps them.
      await runAdaptive(gpu, camera, { cull: false, errorPx: 2, triangleInfo: true });
      const coarse = await gpu.readStats();
      const info = gpu.buffers.triangleInfo;
      const codes = await readWords(info, coarse.triangles);
      expect(codes.every((w) => ((w >> 8) & 255) >= 2)).toBe(true);
      // Count the dispatches of one frame: the factors 5 (patch leaves, estimated and ring leaves, edges, faces),
      // two rounds of count + prefix sum (2L − 1, over faces, edges and faces again) + finish, the
      // budget step (the second round's dispatches are indirect: no work unless it scales), the
      // triangles' face table, the 3 writers (points in stored patches, other points, triangles).
      const counts: Record<string, number> = {};
      const enc = device.createCommandEncoder();
      const counting = new Proxy(enc, {
        get(target, key) {
          if (key === 'beginComputePass') {
            return (d: GPUComputePassDescriptor) => {
              const pass = target.beginComputePass(d);
              counts[d.label ?? ''] = 0;
              return new Proxy(pass, {
                get(p, k) {
                  const v = Reflect.get(p, k) as unknown;
                  if (typeof v !== 'function') return v;
                  if (k === 'dispatchWorkgroups' || k === 'dispatchWorkgroupsIndirect') counts[d.label ?? '']!++;
                  return (v as (...a: unknown[]) => unknown).bind(p);
                },
              });
            };
          }
          const v = Reflect.get(target, key) as unknown;
          return typeof v === 'function' ? (v as (...a: unknown[]) => unknown).bind(target) : v;
        },
      });
      gpu.encodeAdaptive(counting, settings);
      device.queue.submit([enc.finish()]);
      const L = 2 * base.numFaces + base.numEdges <= 1024 ? 1 : 2;
      expect(counts).toEqual({ 'ccsubdiv adaptive tessellation': 12 + 4 * L });
      // That frame (0.5 px: other factors, other codes) did not write them.
      const stats = await gpu.readStats();
      expect(stats.triangles).toBeGreaterThan(coarse.triangles);
      expect(await readWords(info, coarse.triangles)).toEqual(codes);
      const enc2 = device.createCommandEncoder();
      gpu.encodeAdaptive(enc2, { ...settings, triangleInfo: true });
      device.queue.submit([enc2.finish()]);
      const written = await readWords(info, stats.triangles);
      const faceFactors = new Set(Array.from((await gpu.readFactors()).face));
      // Each triangle's code carries its face's interior factor in bits 8–15: this frame's, not the coarse one's.
      expect(written.every((w) => faceFactors.has((w >> 8) & 255))).toBe(true);
      expect(written.subarray(0, coarse.triangles)).not.toEqual(codes);
    } finally {
      gpu.destroy();
    }
  });

  // Suzanne's extraordinary cells (valence 3 and 5): most are estimated on one level, their
  // sides read from their face grid (leafEstimates), the valence-3 sectors sampled again
  // (leafEstimatesDeep). A wrong grid index changes some of these 1,505 factors.
  // The points writers' split (adaptive.wgsl facePatchSplit): the face blocks' points in
  // stored-patch regions go to writeAdaptivePatchPoints (that patch alone), the rest through
  // evaluatePtex. Suzanne has both (ring sections, triangles' sub-faces, whole-patch quads).
  test.skipIf(!existsSync(SUZANNE))(
    'suzanne: the patch points writer takes exactly the points in stored-patch regions; GPU = CPU',
    { timeout: 180_000 },
    async () => {
      const { cage } = parseObj(readFileSync(SUZANNE, 'utf8'), { file: SUZANNE });
      const plan = buildPlan(cage);
      const base = buildTopology(cage).level;
      const descent = compileDescent(plan);
      const gpu = new GpuSubdivision(device, plan, base, { descent, maxAdaptiveTriangles: 1 << 18 });
      try {
        gpu.setCage(cage.positions);
        const box = bounds(cage.positions);
        const camera = frameCamera(box.min, box.max, W, H);
        await runAdaptive(gpu, camera, { cull: false, errorPx: 0.5 });
        const factors = await gpu.readFactors();
        const layout = tessLayout(plan, base);
        // The face blocks' interior grid points (i, j)/m whose region (regionPoint's, in float32) is a stored patch.
        let want = 0;
        for (let f = 0; f < base.numFaces; f++) {
          const m = factors.face[f]!;
          if (!layout.faceUsed[f] || m === 0) continue;
          const n = base.faceOffsets[f + 1]! - base.faceOffsets[f]!;
          for (let c = 0; c < (n === 4 ? 1 : n); c++) {
            const p = plan.facePtexOffset[f]! + c;
            const nr = 1 << plan.ptexDepth[p]!;
            const region = (i: number) => Math.min(nr - 1, Math.floor(Math.fround(i / m) * nr));
            for (let j = 1; j < m; j++) for (let i = 1; i < m; i++) if (regionPatch(plan, descent, p, region(i), region(j)) >= 0) want++;
          }
        }
        const adaptive = (gpu as unknown as { adaptive: { factors: GPUBuffer } }).adaptive;
        const words = await readWords(adaptive.factors, base.numEdges + base.numFaces + ADAPTIVE_CONTROL.WORDS);
        const control = words.subarray(base.numEdges + base.numFaces);
        expect(control[ADAPTIVE_CONTROL.PATCH_POINTS]).toBe(want);
        expect(want).toBeGreaterThan(control[ADAPTIVE_CONTROL.FACE_BLOCKS]! / 2);
        expect(want).toBeLessThan(control[ADAPTIVE_CONTROL.FACE_BLOCKS]!);
        // Both writers' points: index for index the CPU's tessellation with the GPU's factors.
        const got = await gpu.readTessellation();
        const cpu = tessellateAdaptive(plan, base, new LimitEvaluator(plan, cage.positions), factors);
        expect(got.triangles).toEqual(cpu.triangles);
        let maxP = 0;
        let maxN = 0;
        for (let i = 0; i < cpu.positions.length; i++) {
          maxP = Math.max(maxP, Math.abs(got.positions[i]! - cpu.positions[i]!));
          maxN = Math.max(maxN, Math.abs(got.normals[i]! - cpu.normals[i]!));
        }
        const diag = Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
        expect(maxP / diag).toBeLessThan(5e-5);
        expect(maxN).toBeLessThan(1e-2);
      } finally {
        gpu.destroy();
      }
    },
  );

  // Suzanne's extraordinary cells (valence 3 and 5): the ring sectors bounded on their ring's
  // patches (leafRings: loadRingNet's lattice, the level walk), the cells with no net estimated,
  // their sides read from their face grid (leafEstimates). A wrong lattice point or grid index
  // changes some of these 1,505 factors.
  test.skipIf(!existsSync(SUZANNE))("suzanne: the leaf-cell factors are the CPU bound's", { timeout: 180_000 }, async () => {
    const { cage } = parseObj(readFileSync(SUZANNE, 'utf8'), { file: SUZANNE });
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const descent = compileDescent(plan);
    const gpu = new GpuSubdivision(device, plan, base, { descent, maxAdaptiveTriangles: 1 << 18 });
    try {
      gpu.setCage(cage.positions);
      const box = bounds(cage.positions);
      const camera = frameCamera(box.min, box.max, W, H);
      await runAdaptive(gpu, camera, { errorPx: 0.5 });
      const got = await gpu.readFactors();
      const cpu = adaptiveFactors(plan, base, tessLayout(plan, base), new DescentEvaluator(plan, descent, cage.positions), {
        viewProjection: viewProjection(camera, W, H),
        eye: camera.eye,
        width: W,
        height: H,
        errorPx: 0.5,
      });
      let differ = 0;
      for (let e = 0; e < cpu.edge.length; e++) differ += got.edge[e] === cpu.edge[e] ? 0 : 1;
      for (let f = 0; f < cpu.face.length; f++) differ += got.face[f] === cpu.face[f] ? 0 : 1;
      // float32 on the GPU, float64 on the CPU: equal on this view.
      expect(differ).toBe(0);
    } finally {
      gpu.destroy();
    }
  });
});
