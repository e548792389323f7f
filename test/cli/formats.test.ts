/**
 * The CLI's formats (src/mesh/formats.ts in, node/files.ts writeMeshFile out), run as users run
 * it (`node dist/cli/main.js`, build first): a USD stage in (--prim, --time, the stage report),
 * glTF/GLB out with one mesh per prim, refine to .usda, and the errors: an unknown -o
 * extension, binary USD, a malformed stage, each one line with exit 1.
 */
import { type SpawnSyncReturns, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { WebIO } from '@gltf-transform/core';
import { cubeCage, pyramidCage } from '../../src/mesh/builtin.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { writeUsda } from '../../src/mesh/usdaWrite.js';
import { parseUsda } from '../../src/mesh/usda.js';

const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));
let tmp = '';
beforeAll(() => {
  if (!existsSync(CLI)) throw new Error(`${CLI} is missing: run \`make build\` first`);
  tmp = mkdtempSync(join(tmpdir(), 'ccsubdiv-formats-'));
});
afterAll(() => {
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

function cli(...args: string[]): SpawnSyncReturns<string> {
  const r = spawnSync(process.execPath, [CLI, ...args], { encoding: 'utf8', cwd: tmp, timeout: 120_000 });
  if (r.error) throw r.error;
  return r;
}

function oneLineFailure(r: SpawnSyncReturns<string>): string {
  expect(r.status).toBe(1);
  const lines = r.stderr.split('\n').filter((l) => l !== '');
  expect(lines).toHaveLength(1);
  expect(r.stderr).not.toMatch(/^\s+at /m);
  return lines[0]!;
}

/** Two prims under /World: the cube (translated) and the pyramid. */
function twoPrimStage(): string {
  const body = (t: string, name: string) => t.slice(t.indexOf(`def Mesh "${name}"`));
  const cube = body(writeUsda(cubeCage(), { name: 'Cube' }), 'Cube').replace(
    '{\n',
    '{\n    double3 xformOp:translate = (5, 0, 0)\n    uniform token[] xformOpOrder = ["xformOp:translate"]\n',
  );
  const pyramid = body(writeUsda({ ...pyramidCage(), options: cubeCage().options }, { name: 'Pyramid' }), 'Pyramid');
  return `#usda 1.0\n(\n    upAxis = "Z"\n    metersPerUnit = 0.01\n)\ndef Xform "World"\n{\n${cube}\n${pyramid}\n}\n`;
}

describe('USD in', () => {
  it('info: the stage report and the meshes; --prim picks one', () => {
    const f = join(tmp, 'two.usda');
    writeFileSync(f, twoPrimStage());
    const r = cli('info', f);
    expect(r.status).toBe(0);
    expect(r.stderr).toContain('USD stage, upAxis Z, metersPerUnit 0.01; 2 meshes: /World/Cube, /World/Pyramid');
    expect(r.stdout).toMatch(/meshes +\/World\/Cube \(8 vertices, 6 faces\), \/World\/Pyramid/);
    const one = cli('info', f, '--prim', '/World/Pyramid', '--json');
    expect(one.status).toBe(0);
    expect(JSON.parse(one.stdout).meshes.map((m: { path: string }) => m.path)).toEqual(['/World/Pyramid']);
  });
  it('refine a .usda to .obj and to .usda: the same refinement as the OBJ input', () => {
    const obj = join(tmp, 'cube.obj');
    writeFileSync(obj, writeObj(cubeCage()));
    const usda = join(tmp, 'cube.usda');
    writeFileSync(usda, writeUsda(parseObj(writeObj(cubeCage())).cage));
    expect(cli('refine', obj, '--level', '2', '-o', 'a.obj').status).toBe(0);
    expect(cli('refine', usda, '--level', '2', '-o', 'b.obj').status).toBe(0);
    const strip = (t: string) => t.replace(/^#.*\n/gm, '');
    expect(strip(readFileSync(join(tmp, 'b.obj'), 'utf8'))).toBe(strip(readFileSync(join(tmp, 'a.obj'), 'utf8')));
    expect(cli('refine', usda, '--level', '1', '-o', 'c.usda').status).toBe(0);
    expect(parseUsda(readFileSync(join(tmp, 'c.usda'), 'utf8')).cage.faceOffsets.length - 1).toBe(24);
    expect(oneLineFailure(cli('refine', usda, '--level', '1', '-o', 'c.glb'))).toMatch(
      /c\.glb: unknown output format '\.glb' for a cage: write \.obj or \.usda/,
    );
  });
  it('errors: malformed stage (file:line: prim), binary USD (usdcat), --time on OBJ, a bad --time', () => {
    const bad = join(tmp, 'bad.usda');
    writeFileSync(
      bad,
      twoPrimStage().replace('uniform token subdivisionScheme = "catmullClark"', 'uniform token subdivisionScheme = "loop"'),
    );
    expect(oneLineFailure(cli('info', bad))).toMatch(
      /^ccsubdiv: .*bad\.usda:\d+: prim \/World\/Cube: subdivisionScheme "loop" \(loop subdivision\) is not supported/,
    );
    const crate = join(tmp, 'in.usdc');
    writeFileSync(crate, 'PXR-USDC\0\0\0\0');
    expect(oneLineFailure(cli('info', crate))).toContain(`usdcat ${crate} -o ${join(tmp, 'in.usda')}`);
    const obj = join(tmp, 'c.obj');
    writeFileSync(obj, writeObj(cubeCage()));
    expect(oneLineFailure(cli('info', obj, '--time', '1'))).toMatch(/--time is for USD stages/);
    const r = cli('info', join(tmp, 'two.usda'), '--time', 'soon');
    expect(r.status).toBe(2);
  });
});

describe('glTF out', () => {
  it('-o out.glb: one mesh per prim named by path; -o out.gltf writes the .bin beside it', async () => {
    const f = join(tmp, 'two.usda');
    writeFileSync(f, twoPrimStage());
    const r = cli('tessellate', f, '--segments', '4', '--backend', 'cpu', '-o', 'out.glb');
    expect(r.status, r.stderr).toBe(0);
    expect(r.stdout).toMatch(/out\.glb: \d+ vertices, \d+ triangles, 2 meshes/);
    const doc = await new WebIO().readBinary(new Uint8Array(readFileSync(join(tmp, 'out.glb'))));
    expect(
      doc
        .getRoot()
        .listNodes()
        .map((n) => n.getName()),
    ).toEqual(['/World/Cube', '/World/Pyramid']);
    const cubeTris = doc.getRoot().listMeshes()[0]!.listPrimitives()[0]!.getIndices()!.getCount() / 3;
    expect(cubeTris).toBe(6 * 2 * 16);
    // The cube is translated by x = 5: all its vertices are at x > 4.
    const pos = doc.getRoot().listMeshes()[0]!.listPrimitives()[0]!.getAttribute('POSITION')!;
    expect(pos.getMin([0, 0, 0])[0]).toBeGreaterThan(4);
    const g = cli('tessellate', f, '--segments', '2', '--backend', 'cpu', '-o', 'out.gltf');
    expect(g.status, g.stderr).toBe(0);
    expect(JSON.parse(readFileSync(join(tmp, 'out.gltf'), 'utf8')).buffers[0].uri).toBe('out.bin');
    expect(existsSync(join(tmp, 'out.bin'))).toBe(true);
  });
  it('an unknown -o extension is an error, before any work', () => {
    const obj = join(tmp, 'c.obj');
    writeFileSync(obj, writeObj(cubeCage()));
    expect(oneLineFailure(cli('tessellate', obj, '--segments', '2', '--backend', 'cpu', '-o', 'out.ply'))).toMatch(
      /out\.ply: unknown output format '\.ply': write \.obj, \.gltf, \.glb/,
    );
    expect(existsSync(join(tmp, 'out.ply'))).toBe(false);
  });
});
