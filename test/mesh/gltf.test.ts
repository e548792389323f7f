/**
 * glTF output (src/mesh/gltf.ts): the Khronos validator (gltf-validator) reports no error and
 * no warning on the GLB of every shared model (../shared/meshes/models, K = 2, with UVs where
 * the model has them) and on a .gltf + .bin pair; UV seams are split (one glTF vertex per
 * distinct position/UV pair) and nothing else is; u16 indices up to 65535 vertices, u32 past;
 * a two-prim stage gives two meshes whose triangles are each prim's own tessellation.
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
// @ts-expect-error: the package ships no type declarations
import validator from 'gltf-validator';
import { Document, WebIO } from '@gltf-transform/core';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { parseUsda } from '../../src/mesh/usda.js';
import { writeUsda } from '../../src/mesh/usdaWrite.js';
import { type GltfMeshData, splitTessellation, writeGlb, writeGltf } from '../../src/mesh/gltf.js';
import { buildPlan } from '../../src/plan/plan.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { buildTopology } from '../../src/topology/build.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { tessellateUVUniform } from '../../src/tess/uv.js';
import { buildUVPlan } from '../../src/eval/uv.js';
import { hasUVs } from '../../src/refine/faceVarying.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';

const modelsDir = join(__dirname, '..', '..', '..', 'shared', 'meshes', 'models');
const models = existsSync(modelsDir)
  ? readdirSync(modelsDir)
      .filter((f) => f.endsWith('.obj'))
      .sort()
  : [];

interface Report {
  issues: {
    numErrors: number;
    numWarnings: number;
    numInfos: number;
    messages: { code: string; message: string; severity: number; pointer?: string }[];
  };
}

async function validate(bytes: Uint8Array, resources: Record<string, Uint8Array> = {}): Promise<Report> {
  return validator.validateBytes(bytes, {
    maxIssues: 50,
    externalResourceFunction: (uri: string) =>
      resources[uri] ? Promise.resolve(resources[uri]) : Promise.reject(new Error(`no resource ${uri}`)),
  });
}

function problems(r: Report): string[] {
  return r.issues.messages.filter((m) => m.severity <= 1).map((m) => `${m.code} ${m.pointer ?? ''}: ${m.message}`);
}

function tessellate(cage: Cage, K: number) {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const mesh = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), K);
  // biome-ignore lint/suspicious/noImplicitAnyLet: typed by its one assignment below (tsc control flow)
  let uv;
  if (hasUVs(cage)) {
    const uvp = buildUVPlan(cage);
    uv = tessellateUVUniform(uvp.plan, buildTopology(uvp.uv.cage).level, new LimitEvaluator(uvp.plan, uvp.uv.cage.positions), K);
  }
  return { mesh, uv };
}

const whole = (cage: Cage, path = 'mesh') => [{ path, firstVertex: 0, numVertices: cage.positions.length / 3 }];

test('the shared models are there', () => {
  expect(models.length, `no OBJ files under ${modelsDir}`).toBeGreaterThan(0);
});

describe.each(models)('%s', (name) => {
  test('GLB: 0 errors, 0 warnings from the Khronos validator', { timeout: 300_000 }, async () => {
    const cage = parseObj(readFileSync(join(modelsDir, name), 'utf8'), { file: name }).cage;
    const { mesh, uv } = tessellate(cage, 2);
    const split = splitTessellation(cage, whole(cage, name), mesh, uv);
    const glb = await writeGlb(split.meshes);
    const report = await validate(glb);
    expect(problems(report)).toEqual([]);
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
    const m = split.meshes[0]!;
    expect(m.indices.length).toBe(mesh.triangles.length);
    if (uv) {
      // Welding: exactly the distinct (position, uv) pairs; UV seams split position vertices.
      const pairs = new Set<string>();
      for (let i = 0; i < mesh.triangles.length; i++) pairs.add(`${mesh.triangles[i]},${uv.uvTriangles[i]}`);
      expect(m.positions.length / 3).toBe(pairs.size);
      expect(m.uvs).toBeDefined();
    } else expect(m.positions.length / 3).toBe(new Set(mesh.triangles).size);
  });
});

test('.gltf + .bin: valid, and the JSON names the buffer file', async () => {
  const cage = BUILTIN_CAGES['creased-cube'] ? BUILTIN_CAGES['creased-cube']() : Object.values(BUILTIN_CAGES)[0]!();
  const { mesh } = tessellate(cage, 4);
  const split = splitTessellation(cage, whole(cage), mesh);
  const { json, bin } = await writeGltf(split.meshes, 'out.bin');
  expect(JSON.parse(json).buffers[0].uri).toBe('out.bin');
  const report = await validate(new TextEncoder().encode(json), { 'out.bin': bin });
  expect(problems(report)).toEqual([]);
  expect(report.issues.numWarnings).toBe(0);
});

test('indices: u16 up to 65535 vertices, u32 past (65535 is primitive restart)', async () => {
  const make = (n: number): GltfMeshData => {
    const positions = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) positions.set([i % 300, Math.floor(i / 300), (i * 7) % 5], 3 * i);
    const normals = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) normals[3 * i + 2] = 1;
    const indices = new Uint32Array(3 * (n - 2));
    for (let t = 0; t < n - 2; t++) indices.set([t, t + 1, t + 2], 3 * t);
    return { name: 'strip', positions, normals, indices: n <= 65535 ? Uint16Array.from(indices) : indices };
  };
  for (const [n, type] of [
    [65535, 5123],
    [65536, 5125],
  ] as const) {
    const glb = await writeGlb([make(n)]);
    const doc = await new WebIO().readBinary(glb);
    const acc = doc.getRoot().listMeshes()[0]!.listPrimitives()[0]!.getIndices()!;
    expect(acc.getComponentType()).toBe(type);
  }
  // The tessellation path picks the type from the part's vertex count.
  const cage = Object.values(BUILTIN_CAGES)[0]!();
  const { mesh } = tessellate(cage, 2);
  expect(splitTessellation(cage, whole(cage), mesh).meshes[0]!.indices).toBeInstanceOf(Uint16Array);
  expect(Document).toBeDefined();
});

test('several prims: one glTF mesh each, named by prim path, each its own tessellation', () => {
  const a = Object.values(BUILTIN_CAGES)[0]!();
  const b = Object.values(BUILTIN_CAGES)[1]!();
  const body = (t: string, name: string) => t.slice(t.indexOf(`def Mesh "${name}"`));
  const stage = `#usda 1.0\ndef Xform "World"\n{\n${body(writeUsda(a, { name: 'A' }), 'A')}\n${body(writeUsda(b, { name: 'B' }), 'B')}\n}\n`;
  const r = parseUsda(stage, { file: 'two.usda' });
  expect(r.parts.map((p) => p.path)).toEqual(['/World/A', '/World/B']);
  const both = tessellate(r.cage, 4);
  const split = splitTessellation(r.cage, r.parts, both.mesh);
  expect(split.meshes.map((m) => m.name)).toEqual(['/World/A', '/World/B']);
  for (const [i, cage] of [a, b].entries()) {
    const own = tessellate({ ...cage, options: r.cage.options }, 4).mesh;
    const m = split.meshes[i]!;
    expect(m.indices.length).toBe(own.triangles.length);
    // The same triangles (as position triples, in order).
    const tri = (P: ArrayLike<number>, I: ArrayLike<number>, t: number) =>
      [0, 1, 2].map((c) => [0, 1, 2].map((k) => Math.fround(P[3 * I[3 * t + c]! + k]!)).join(',')).join(' ');
    for (let t = 0; t < own.triangles.length / 3; t += 7) expect(tri(m.positions, m.indices, t)).toBe(tri(own.positions, own.triangles, t));
  }
});

test('the validator run is real: a non-unit normal is reported', async () => {
  const cage = Object.values(BUILTIN_CAGES)[0]!();
  const { mesh } = tessellate(cage, 2);
  const m = splitTessellation(cage, whole(cage), mesh).meshes[0]!;
  m.normals[0] = 2;
  const report = await validate(await writeGlb([m]));
  expect(report.issues.numErrors).toBeGreaterThan(0);
});
