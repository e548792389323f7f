/**
 * USD conformance, part 2 (Pixar's library): test/conformance/usd_core_stages.py writes every
 * shared OpenSubdiv shape as .usda and .usdc through usd-core's UsdGeom.Mesh API (a test-time
 * dependency: `make test` installs it when `import pxr` fails), plus a features stage (an
 * Xform hierarchy with translate, rotateXYZ, scale, orient, transform, rotateZ and an inverted
 * scale op; time-sampled points and ops; crease chains with one sharpness per chain and per
 * edge) with the world-space points USD itself computes at the default time and at 0, 2.5, 10.
 *
 * Asserted: every .usda reads to the OBJ path's cage (positions and UVs rounded to float32, as
 * USD stores them) and refines identically at level 2; the features stage's points match
 * USD's to 1e-6 (relative to the size), its creases expand as USD defines chains, upAxis and
 * metersPerUnit are reported; every .usdc gets the clear error that names usdcat.
 */
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { beforeAll, describe, expect, test } from 'vitest';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { readCageFile } from '../../src/node/files.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { refinedCage } from '../../src/refine/output.js';
import { CcError } from '../../src/mesh/errors.js';
import { repoRoot } from './osdResult.js';

const shapesDir = join(repoRoot, '..', 'shared', 'meshes', 'opensubdiv');
const outDir = join(repoRoot, 'build', 'usd-core');
const names = existsSync(shapesDir)
  ? readdirSync(shapesDir)
      .filter((f) => f.endsWith('.obj'))
      .sort()
      .map((f) => f.slice(0, -4))
  : [];
const objCages = new Map<string, Cage>();

beforeAll(() => {
  const probe = spawnSync('python3', ['-c', 'import pxr'], { encoding: 'utf8' });
  if (probe.status !== 0)
    throw new Error("Pixar's usd-core Python package is missing (import pxr failed): run `make usd-deps` (or `pip install usd-core`)");
  mkdirSync(outDir, { recursive: true });
  const shapes = names.map((name) => {
    const c = parseObj(readFileSync(join(shapesDir, `${name}.obj`), 'utf8'), { file: name }).cage;
    objCages.set(name, c);
    return {
      name,
      points: Array.from(c.positions),
      counts: Array.from({ length: c.faceOffsets.length - 1 }, (_, f) => c.faceOffsets[f + 1]! - c.faceOffsets[f]!),
      indices: Array.from(c.faceVertices),
      creases: Array.from(c.creaseVertices),
      creaseSharpness: Array.from(c.creaseSharpness),
      corners: Array.from(c.cornerVertices),
      cornerSharpness: Array.from(c.cornerSharpness),
      holes: Array.from(c.holes),
      uvs: c.uvs && c.faceUVs ? Array.from(c.uvs) : null,
      uvIndices: c.faceUVs ? Array.from(c.faceUVs) : null,
      boundary: c.options.boundary,
      triangles: c.options.triangles,
      creasing: c.options.creasing,
      faceVarying: c.faceVarying ?? 'corners-plus1',
    };
  });
  writeFileSync(join(outDir, 'shapes.json'), JSON.stringify({ shapes }));
  const r = spawnSync('python3', [join(repoRoot, 'test', 'conformance', 'usd_core_stages.py'), join(outDir, 'shapes.json'), outDir], {
    encoding: 'utf8',
  });
  if (r.status !== 0) throw new Error(`usd_core_stages.py failed: ${r.stderr}`);
  console.log(r.stdout.trim());
}, 300_000);

/** The cage as USD holds it: float32 values; and +0 for −0, which the JSON handed to Python cannot carry. */
const f32 = (c: Cage): Cage => {
  const round = (x: number) => (x === 0 ? 0 : Math.fround(x));
  return { ...c, positions: c.positions.map(round), ...(c.uvs ? { uvs: c.uvs.map(round) } : {}) };
};

describe.each(names)('%s', (name) => {
  test('usd-core .usda: the OBJ path’s cage, the same level-2 refinement', () => {
    const ref = f32(objCages.get(name)!);
    const r = readCageFile(join(outDir, `${name}.usda`));
    expect(r.warnings).toEqual([]);
    expect(r.parts.map((p) => p.path)).toEqual(['/Shape']);
    expect(r.stage).toMatchObject({ upAxis: 'Y', metersPerUnit: 1, upAxisAuthored: true, metersPerUnitAuthored: true });
    const c = r.cage;
    for (const k of [
      'positions',
      'faceOffsets',
      'faceVertices',
      'creaseVertices',
      'creaseSharpness',
      'cornerVertices',
      'cornerSharpness',
      'holes',
      'options',
      'uvs',
      'faceUVs',
      'faceVarying',
    ] as const) {
      expect(c[k], k).toEqual(ref[k]);
    }
    expect(writeObj(refinedCage(refineUniform(c, 2), 2))).toBe(writeObj(refinedCage(refineUniform(ref, 2), 2)));
  });
  test('usd-core .usdc: the clear error naming usdcat', () => {
    const file = join(outDir, `${name}.usdc`);
    let err: unknown;
    try {
      readCageFile(file);
    } catch (e) {
      err = e;
    }
    expect(err).toBeInstanceOf(CcError);
    expect((err as CcError).message).toContain(`usdcat ${file} -o ${file.replace(/\.usdc$/, '.usda')}`);
  });
});

describe('features stage (hierarchy, ops, time samples, crease chains)', () => {
  const expected = () =>
    JSON.parse(readFileSync(join(outDir, 'features.json'), 'utf8')) as {
      upAxis: string;
      metersPerUnit: number;
      times: Record<string, Record<string, number[]>>;
      creases: Record<string, number[][]>;
    };
  test.each(['default', '0', '2.5', '10'])('time %s: world-space points as USD computes them', (label) => {
    const want = expected();
    const r = readCageFile(join(outDir, 'features.usda'), label === 'default' ? {} : { time: Number(label) });
    expect(r.stage).toMatchObject({ upAxis: want.upAxis, metersPerUnit: want.metersPerUnit });
    expect(r.parts.map((p) => p.path)).toEqual(['/World/Body', '/World/Arm']);
    for (const p of r.parts) {
      const pts = want.times[label]![p.path]!;
      const got = r.cage.positions.subarray(3 * p.firstVertex, 3 * (p.firstVertex + p.numVertices));
      expect(got.length).toBe(pts.length);
      const size = Math.max(...pts.map(Math.abs));
      let worst = 0;
      for (let i = 0; i < pts.length; i++) worst = Math.max(worst, Math.abs(got[i]! - pts[i]!) / size);
      expect(worst, `${p.path} at ${label}`).toBeLessThan(1e-6);
    }
  });
  test('crease chains: one sharpness per chain, and one per edge', () => {
    const want = expected();
    const r = readCageFile(join(outDir, 'features.usda'));
    const edges: number[][] = [];
    for (let i = 0; i < r.cage.creaseSharpness.length; i++)
      edges.push([r.cage.creaseVertices[2 * i]!, r.cage.creaseVertices[2 * i + 1]!, r.cage.creaseSharpness[i]!]);
    const arm = r.parts[1]!.firstVertex;
    expect(edges).toEqual([...want.creases['/World/Body']!, ...want.creases['/World/Arm']!.map(([a, b, s]) => [a! + arm, b! + arm, s!])]);
    expect(Array.from(r.cage.cornerVertices)).toEqual([arm]);
  });
  test('features.usdc: the clear error', () => {
    expect(() => readCageFile(join(outDir, 'features.usdc'))).toThrow(/binary USD \(usdc crate\) is not read by ccsubdiv.*usdcat/);
  });
});
