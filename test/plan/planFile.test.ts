/**
 * Baked plans (src/plan/planFile.ts): serializePlan → loadPlan gives back every array and value
 * of the cage, plan and descent, bit for bit; a truncated, damaged, extended or other-version
 * file and a non-plan file are clear 'parse' errors naming the file; on the GPU a
 * GpuSubdivision from the loaded plan (no plan build, no descent compile) writes bit-identical
 * output; `ccsubdiv plan` writes such a file.
 */
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { creasedCubeCage } from '../../src/mesh/builtin.js';
import { CcError } from '../../src/mesh/errors.js';
import { writeObj } from '../../src/mesh/obj.js';
import { readPlanFile } from '../../src/node/planFile.js';
import { PLAN_FORMAT_VERSION, bakePlan, loadPlan, serializePlan } from '../../src/plan/planFile.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, testDevice } from '../gpu/device.js';

const SHARED = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));
/** The built CLI (`npm run build` first, as `make test` does), its exit status. */
const main = async (args: string[]): Promise<number> =>
  spawnSync(process.execPath, [CLI, ...args], { encoding: 'utf8', timeout: 60_000 }).status ?? -1;
const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-planfile-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

function expectSameRecord(a: object, b: object): void {
  expect(Object.keys(b).sort()).toEqual(
    Object.keys(a)
      .filter((k) => (a as Record<string, unknown>)[k] !== undefined)
      .sort(),
  );
  for (const [k, v] of Object.entries(a)) {
    if (v === undefined) continue;
    const w = (b as Record<string, unknown>)[k];
    if (ArrayBuffer.isView(v)) {
      expect(w?.constructor, k).toBe(v.constructor);
      expect(
        Buffer.from((w as Uint8Array).buffer, (w as Uint8Array).byteOffset, (w as Uint8Array).byteLength).equals(
          Buffer.from(v.buffer, v.byteOffset, v.byteLength),
        ),
        k,
      ).toBe(true);
    } else {
      expect(w, k).toEqual(v);
    }
  }
}

const errorOf = (f: () => unknown): CcError => {
  try {
    f();
  } catch (e) {
    if (e instanceof CcError) return e;
    throw e;
  }
  throw new Error('no error');
};

describe('plan files', () => {
  const baked = bakePlan(creasedCubeCage());
  const bytes = serializePlan(baked);

  it('round-trips the cage, plan and descent bit for bit', () => {
    const back = loadPlan(bytes);
    expectSameRecord(baked.cage, back.cage);
    expectSameRecord(baked.plan, back.plan);
    expectSameRecord(baked.descent, back.descent);
    // Deterministic: the same plan gives the same bytes.
    expect(Buffer.from(serializePlan(bakePlan(creasedCubeCage()))).equals(Buffer.from(bytes))).toBe(true);
  });

  it('refuses truncated, damaged, extended, other-version and non-plan files with a clear error', () => {
    const file = { file: 'model.ccplan' };
    const truncated = errorOf(() => loadPlan(bytes.subarray(0, bytes.length - 100), file));
    expect(truncated.kind).toBe('parse');
    expect(truncated.message).toMatch(/^model\.ccplan: truncated plan file: \d+ bytes of \d+/);
    expect(errorOf(() => loadPlan(bytes.subarray(0, 10), file)).message).toMatch(/model\.ccplan: not a ccsubdiv plan file/);
    const damaged = bytes.slice();
    damaged[damaged.length - 9]! ^= 0x10;
    expect(errorOf(() => loadPlan(damaged, file)).message).toBe('model.ccplan: damaged plan file: checksum mismatch');
    const other = bytes.slice();
    new DataView(other.buffer).setUint32(8, PLAN_FORMAT_VERSION + 1, true);
    expect(errorOf(() => loadPlan(other, file)).message).toMatch(
      new RegExp(`format version ${PLAN_FORMAT_VERSION + 1}, this ccsubdiv reads version ${PLAN_FORMAT_VERSION}`),
    );
    const longer = new Uint8Array(bytes.length + 4);
    longer.set(bytes);
    expect(errorOf(() => loadPlan(longer, file)).message).toMatch(/4 bytes after its end/);
    expect(errorOf(() => loadPlan(new TextEncoder().encode('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'), file)).message).toMatch(
      /not a ccsubdiv plan file/,
    );
  });

  it('ccsubdiv plan writes a file that readPlanFile loads', async () => {
    const obj = join(dir, 'cube.obj');
    writeFileSync(obj, writeObj(creasedCubeCage()));
    const out = join(dir, 'cube.ccplan');
    expect(await main(['plan', obj, '-o', out])).toBe(0);
    const loaded = readPlanFile(out);
    expect(loaded.plan.numBaseVertices).toBe(8);
    expect(readFileSync(out).length).toBeGreaterThan(1000);
    // Never over an existing file without --force.
    expect(await main(['plan', obj, '-o', out])).toBe(1);
    expect(await main(['plan', obj, '-o', out, '--force'])).toBe(0);
    expect(await main(['plan', obj])).toBe(2); // no -o: a usage error
    const missing = errorOf(() => readPlanFile(join(dir, 'nope.ccplan')));
    expect(missing.message).toMatch(/nope\.ccplan: no such file/);
  });
});

describe.skipIf(NO_GPU)('a loaded plan on the GPU', () => {
  it('gives bit-identical output to the plan it was baked from (Big Guy)', async () => {
    const { readObjFile } = await import('../../src/node/files.js');
    const { cage } = readObjFile(join(SHARED, 'models', 'bigguy.obj'));
    const baked = bakePlan(cage);
    const loaded = loadPlan(serializePlan(baked));
    const d = await testDevice();
    const outputs: [ArrayBuffer, ArrayBuffer][] = [];
    for (const b of [baked, loaded]) {
      const gpu = new GpuSubdivision(d.device, b.plan, buildTopology(b.cage).level, { descent: b.descent });
      gpu.setCage(b.cage.positions);
      const enc = d.device.createCommandEncoder();
      gpu.encode(enc, { segments: 4 });
      d.device.queue.submit([enc.finish()]);
      const t = await gpu.readTessellation();
      outputs.push([new Float64Array([...t.positions, ...t.normals]).buffer, t.triangles.buffer as ArrayBuffer]);
      gpu.destroy();
    }
    expect(Buffer.from(outputs[1]![0]).equals(Buffer.from(outputs[0]![0]))).toBe(true);
    expect(Buffer.from(outputs[1]![1]).equals(Buffer.from(outputs[0]![1]))).toBe(true);
    d.device.destroy();
  });
});
