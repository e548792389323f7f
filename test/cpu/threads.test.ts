/**
 * The fast CPU tessellator on several threads (src/node/cpuThreads.ts): the same bytes with 1,
 * 2 and 3 threads — positions, normals and triangles, uniform and adaptive — and the same bytes
 * as the single-thread CpuTessellator; the adaptive factor pass with its faces measured on the
 * threads gives the single thread's factors; a new cage (setCage) reaches the workers, its ring
 * iteration split between the threads of the job that follows (a tessellation or the factor
 * pass) or run on the caller's thread when the points are read first (`surface`).
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { CpuThreads } from '../../src/node/cpuThreads.js';
import type { Tessellation } from '../../src/tess/uniform.js';

const shared = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const open: CpuThreads[] = [];
afterAll(async () => {
  for (const t of open) await t.close();
});

const bytes = (t: Tessellation) => [
  Buffer.from(t.positions.buffer, t.positions.byteOffset, t.positions.byteLength),
  Buffer.from(t.normals.buffer, t.normals.byteOffset, t.normals.byteLength),
  Buffer.from(t.triangles.buffer, t.triangles.byteOffset, t.triangles.byteLength),
];
function expectSameBytes(a: Tessellation, b: Tessellation, what: string) {
  const [pa, na, ta] = bytes(a);
  const [pb, nb, tb] = bytes(b);
  expect(pa!.equals(pb!), `${what}: positions`).toBe(true);
  expect(na!.equals(nb!), `${what}: normals`).toBe(true);
  expect(ta!.equals(tb!), `${what}: triangles`).toBe(true);
}

const cases: [string, () => Cage][] = [['built-in pyramid', BUILTIN_CAGES.pyramid!]];
const suzanne = join(shared, 'models', 'suzanne.obj');
if (existsSync(suzanne)) cases.push(['suzanne', () => parseObj(readFileSync(suzanne, 'utf8')).cage]);

describe('CPU threads: the same bytes whatever the thread count', () => {
  test.each(cases)('%s', { timeout: 300_000 }, async (_name, make) => {
    const cage = make();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const single = new CpuTessellator(plan, cage.positions, descent);
    // The caller's thread among the threads (CpuThreads' default), and the workers alone (CpuWorkers' default).
    const pools = [
      ...[1, 2, 3].map((threads) => new CpuThreads(plan, cage.positions, { descent, threads, minWorkPerThread: 0 })),
      ...[2, 3].map((threads) => new CpuThreads(plan, cage.positions, { descent, threads, minWorkPerThread: 0, callerWorks: false })),
    ];
    open.push(...pools);
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 400, 300);
    const settings = { viewProjection: viewProjection(camera, 400, 300), eye: camera.eye, width: 400, height: 300, errorPx: 0.5 };
    const factors = single.factors(settings);
    const want = single.uniform(6);
    const wantAdaptive = single.adaptive(factors);
    for (const [k, pool] of pools.entries()) {
      const got = await pool.uniform(6);
      expect(got.threads).toBe(pool.threads);
      expectSameBytes(got, want, `uniform, ${pool.threads} threads`);
      expectSameBytes(await pool.adaptive(factors), wantAdaptive, `adaptive, ${pool.threads} threads`);
      if (pool.threads > 1) {
        // Several ranges, claimed by the threads; without the caller's thread the workers ran them all.
        expect(pool.lastSplit.ranges, `ranges, ${pool.threads} threads`).toBeGreaterThan(1);
        if (k >= 3) expect(pool.lastSplit.callerRanges, 'the caller ran none').toBe(0);
      }
      // The factor pass with the faces measured on the threads: the same factors.
      const got2 = await pool.factors(settings);
      expect(got2.threads).toBe(pool.threads);
      expect(Array.from(got2.edge), `edge factors, ${pool.threads} threads`).toEqual(Array.from(factors.edge));
      expect(Array.from(got2.face), `face factors, ${pool.threads} threads`).toEqual(Array.from(factors.face));
    }
    // A moved cage: the workers read the new points.
    const moved = cage.positions.map((x, i) => x + 0.01 * Math.sin(i));
    single.setCage(moved);
    for (const pool of pools) pool.setCage(moved);
    const after = single.uniform(4);
    expect(Buffer.from(after.positions.buffer).equals(Buffer.from(single.uniform(4).positions.buffer))).toBe(true);
    for (const pool of pools) expectSameBytes(await pool.uniform(4), after, `moved, ${pool.threads} threads`);
    // The workers' factor pass reads the new points too.
    const movedFactors = single.factors(settings);
    for (const pool of pools) {
      const got = await pool.factors(settings);
      expect(Array.from(got.edge), `moved edge factors, ${pool.threads} threads`).toEqual(Array.from(movedFactors.edge));
      expect(Array.from(got.face), `moved face factors, ${pool.threads} threads`).toEqual(Array.from(movedFactors.face));
    }
    // Another cage whose first job is the factor pass (the rings on its threads), then the points read directly.
    const moved2 = cage.positions.map((x, i) => x - 0.02 * Math.cos(i));
    single.setCage(moved2);
    const points2 = Float64Array.from(single.surface.points);
    const factors2 = single.factors(settings);
    for (const pool of pools) {
      pool.setCage(moved2);
      const got = await pool.factors(settings);
      expect(Array.from(got.edge), `second cage's edge factors, ${pool.threads} threads`).toEqual(Array.from(factors2.edge));
      expect(Array.from(got.face), `second cage's face factors, ${pool.threads} threads`).toEqual(Array.from(factors2.face));
      expect(
        Buffer.from(pool.surface.points.buffer).equals(Buffer.from(points2.buffer)),
        `second cage's points, ${pool.threads} threads`,
      ).toBe(true);
      pool.setCage(moved); // its rings pending until the points are read
    }
    single.setCage(moved);
    for (const pool of pools) {
      expect(
        Buffer.from(pool.surface.points.buffer).equals(Buffer.from(single.surface.points.buffer)),
        `points read first, ${pool.threads} threads`,
      ).toBe(true);
    }
  });
});

describe('CPU output reuse (`into`)', () => {
  test('a previous frame’s arrays, filled with garbage, give the fresh output’s bytes in place', { timeout: 300_000 }, async () => {
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const single = new CpuTessellator(plan, cage.positions, descent);
    const pools = [1, 2].map((threads) => new CpuThreads(plan, cage.positions, { descent, threads, minWorkPerThread: 0 }));
    open.push(...pools);
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 400, 300);
    const settings = { viewProjection: viewProjection(camera, 400, 300), eye: camera.eye, width: 400, height: 300, errorPx: 0.5 };
    const factors = single.factors(settings);
    const garbage = <T extends Tessellation>(t: T): T => {
      t.positions.fill(Number.NaN);
      t.normals.fill(-7);
      t.triangles.fill(0xdeadbeef);
      return t;
    };
    const wantUniform = single.uniform(6);
    const wantAdaptive = single.adaptive(factors);
    // One thread: a larger previous output (K = 16) is reused for K = 6 and the adaptive output.
    const big = garbage(single.uniform(16));
    expect(big.positions.length).toBeGreaterThan(wantAdaptive.positions.length);
    const u = single.uniform(6, { into: big });
    expect(u.positions.buffer).toBe(big.positions.buffer);
    expect(u.triangles.buffer).toBe(big.triangles.buffer);
    expectSameBytes(u, wantUniform, 'uniform into a larger output');
    const a = single.adaptive(factors, { into: garbage(big) });
    expect(a.normals.buffer).toBe(big.normals.buffer);
    expectSameBytes(a, wantAdaptive, 'adaptive into the uniform output');
    // Too short: new arrays, the old ones untouched.
    const small = single.uniform(2);
    const before = Float64Array.from(small.positions);
    const fresh = single.uniform(6, { into: small });
    expect(fresh.positions.buffer).not.toBe(small.positions.buffer);
    expect(Array.from(small.positions)).toEqual(Array.from(before));
    expectSameBytes(fresh, wantUniform, 'uniform, into too short');
    for (const pool of pools) {
      const prev = garbage(await pool.uniform(16));
      const gotU = await pool.uniform(6, { into: prev });
      expect(gotU.positions.buffer, `${pool.threads} threads: reused`).toBe(prev.positions.buffer);
      expectSameBytes(gotU, wantUniform, `uniform into the previous output, ${pool.threads} threads`);
      const gotA = await pool.adaptive(factors, { into: garbage(prev) });
      expect(gotA.triangles.buffer).toBe(prev.triangles.buffer);
      expectSameBytes(gotA, wantAdaptive, `adaptive into the previous output, ${pool.threads} threads`);
    }
    // Several threads write only shared memory: a plain array is not reused there.
    const plain = garbage(single.uniform(8));
    const two = pools[1]!;
    const gotPlain = await two.uniform(6, { into: plain });
    expect(gotPlain.positions.buffer).not.toBe(plain.positions.buffer);
    expectSameBytes(gotPlain, wantUniform, 'uniform, 2 threads, into a plain array');
  });
});

describe('adaptive frames with the last frame’s factors', () => {
  test('factors changed in place give the new output; bad ones still fail', { timeout: 300_000 }, async () => {
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const single = new CpuTessellator(plan, cage.positions, descent);
    const pool = new CpuThreads(plan, cage.positions, { descent, threads: 2, minWorkPerThread: 0 });
    open.push(pool);
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 400, 300);
    const settings = { viewProjection: viewProjection(camera, 400, 300), eye: camera.eye, width: 400, height: 300, errorPx: 0.5 };
    const factors = single.factors(settings);
    const first = single.adaptive(factors);
    expectSameBytes(await pool.adaptive(factors), first, 'first frame, 2 threads');
    // The same arrays, changed: a face's factor and an edge's (even: the pyramid has triangles).
    factors.face[0] = factors.face[0]! + 2;
    factors.edge[0] = factors.edge[0]! + 2;
    const fresh = new CpuTessellator(plan, cage.positions, descent).adaptive({
      edge: Uint32Array.from(factors.edge),
      face: Uint32Array.from(factors.face),
    });
    expect(fresh.positions.length).toBeGreaterThan(first.positions.length);
    expectSameBytes(single.adaptive(factors), fresh, 'changed in place, 1 thread');
    expectSameBytes(await pool.adaptive(factors), fresh, 'changed in place, 2 threads');
    // Equal numbers in new arrays: the same output.
    expectSameBytes(single.adaptive({ edge: Uint32Array.from(factors.edge), face: Uint32Array.from(factors.face) }), fresh, 'copies');
    factors.face[0] = 1; // neither culled (0) nor a grid (≥ 2)
    expect(() => single.adaptive(factors)).toThrow(/face factor/);
    expect(() => pool.adaptive(factors)).toThrow(/face factor/);
  });
});

describe('how many threads a job takes', () => {
  test('a small first job starts no worker but uses those running; the next frames take the threads', { timeout: 300_000 }, async () => {
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const single = new CpuTessellator(plan, cage.positions, descent);
    const fresh = new CpuThreads(plan, cage.positions, { descent, threads: 2 });
    const warm = new CpuThreads(plan, cage.positions, { descent, threads: 2 });
    open.push(fresh, warm);
    // K = 80: about 77 000 vertices + triangles, two threads’ worth (25 000 each) but under 100 000.
    const small = await fresh.uniform(80);
    expect(small.positions.length / 3 + small.triangles.length / 3).toBeLessThan(100_000);
    expect(small.threads).toBe(1);
    // K = 128 starts the worker; K = 80 then runs on it beside the caller's thread, the same bytes.
    expect((await warm.uniform(128)).threads).toBe(2);
    const again = await warm.uniform(80);
    expect(again.threads).toBe(2);
    expect(warm.lastSplit.ranges).toBeGreaterThan(1);
    expectSameBytes(again, single.uniform(80), 'K = 80 on the running worker');
    expectSameBytes(small, single.uniform(80), 'K = 80 on one thread');
    // A renderer's second frame: the threads its work asks for, the worker started now.
    const second = await fresh.uniform(80);
    expect(second.threads).toBe(2);
    expectSameBytes(second, small, 'K = 80, the second frame on two threads');
  });
});
