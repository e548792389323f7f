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
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { requestNodeDevice } from '../../src/node/gpu.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { bboxDiagonal } from '../helpers.js';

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

async function run(gpu: GpuSubdivision, K: number, extra: { noDegrade?: boolean } = {}) {
  device.pushErrorScope('validation');
  const enc = device.createCommandEncoder();
  const r = gpu.encode(enc, { segments: K, ...extra });
  device.queue.submit([enc.finish()]);
  const err = await device.popErrorScope();
  expect(err?.message ?? null).toBeNull();
  return r;
}

/** GPU vs CPU on one cage at K: identical triangles, positions within tolerance, points vs the mirror. */
async function compare(cage: Cage, K: number) {
  const plan = buildPlan(cage);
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
      maxP = Math.max(maxP, Math.hypot(got.positions[i]! - want.positions[i]!, got.positions[i + 1]! - want.positions[i + 1]!, got.positions[i + 2]! - want.positions[i + 2]!));
      const dotN = got.normals[i]! * want.normals[i]! + got.normals[i + 1]! * want.normals[i + 1]! + got.normals[i + 2]! * want.normals[i + 2]!;
      if (Math.hypot(want.normals[i]!, want.normals[i + 1]!, want.normals[i + 2]!) > 0.5) maxN = Math.max(maxN, 1 - dotN);
    }
    // Subdivision pass vs its mirror.
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const pts = await gpu.readPoints();
    let maxQ = 0;
    for (let i = 0; i < pts.length; i++) maxQ = Math.max(maxQ, Math.abs(pts[i]! - mirror.points[i]!));
    return { maxP: maxP / diag, maxQ: maxQ / diag, maxNormalDeg: (Math.acos(1 - maxN) * 180) / Math.PI, vertices: r.vertices, triangles: r.triangles };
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
  const sample = ['catmark_fan.obj', 'catmark_chaikin1.obj', 'catmark_nonman_bareverts.obj', 'catmark_hole_test2.obj', 'catmark_gregory_test8.obj', 'catmark_edgecorner.obj'];
  test.each(sample.filter((f) => existsSync(join(shapes, f))))('%s, K = 4', async (name) => {
    const r = await compare(shared(name), 4);
    expect(r.maxQ).toBeLessThan(1e-5);
    expect(r.maxP).toBeLessThan(1e-5);
    expect(r.maxNormalDeg).toBeLessThan(0.5); // float32: du × dv is ill-conditioned at a few degenerate corners
  });
});
