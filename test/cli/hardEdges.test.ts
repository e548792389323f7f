/**
 * `ccsubdiv tessellate` on a hard-edged cage (catmark_cube_creases2: infinitely sharp edges, one
 * semisharp): the OBJ keeps one `v` per position (the closed indexed mesh of the layout) and
 * writes `vn` split along the hard edges, `f v/vt/vn` with a normal index per corner that is a
 * different normal on the two sides of a sharp edge; `--shared-normals` writes the old one
 * normal per position. Needs `npm run build` (dist/cli/main.js), as test/cli/cli.test.ts.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, describe, expect, it } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';

const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));
const CREASES2 = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/catmark_cube_creases2.obj', import.meta.url));
const tmp = mkdtempSync(join(tmpdir(), 'ccsubdiv-hard-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

function tessellate(out: string, ...extra: string[]): { text: string; stdout: string } {
  const r = spawnSync(process.execPath, [CLI, 'tessellate', CREASES2, '--segments', '4', '-o', out, '--backend', 'cpu', ...extra], {
    encoding: 'utf8',
    timeout: 120_000,
  });
  expect(r.status, r.stderr).toBe(0);
  return { text: readFileSync(out, 'utf8'), stdout: r.stdout };
}

/** Per face corner: the 1-based normal index of each `f` line's corners, and the vn lines. */
function normalIndices(text: string): { corners: number[][]; vn: number[][] } {
  const corners: number[][] = [];
  const vn: number[][] = [];
  for (const l of text.split('\n')) {
    if (l.startsWith('vn ')) vn.push(l.slice(3).split(' ').map(Number));
    if (l.startsWith('f '))
      corners.push(
        l
          .slice(2)
          .split(' ')
          .flatMap((c) => [Number(c.split('/')[0]), Number(c.split('/')[2])]),
      );
  }
  return { corners, vn };
}

describe('tessellate: hard edges', () => {
  it('split vn on shared positions; --shared-normals one per position', () => {
    const split = tessellate(join(tmp, 'split.obj'));
    const shared = tessellate(join(tmp, 'shared.obj'), '--shared-normals');
    const a = parseObj(split.text).cage;
    const b = parseObj(shared.text).cage;
    // Same positions and triangles: only the normals differ.
    expect(a.positions).toEqual(b.positions);
    expect(a.faceVertices).toEqual(b.faceVertices);
    const s = normalIndices(split.text);
    const o = normalIndices(shared.text);
    expect(o.vn.length).toBe(a.positions.length / 3);
    expect(s.vn.length).toBeGreaterThan(o.vn.length);
    expect(split.stdout).toContain(`${s.vn.length} normals (split along hard edges)`);
    // Some position carries two normals at a right angle-ish (the two sides of a sharp edge).
    const normalsAt = new Map<number, Set<number>>();
    for (const f of s.corners)
      for (let k = 0; k < f.length; k += 2) (normalsAt.get(f[k]!) ?? normalsAt.set(f[k]!, new Set()).get(f[k]!)!).add(f[k + 1]!);
    let widest = 0;
    for (const set of normalsAt.values()) {
      const ns = [...set].map((i) => s.vn[i - 1]!);
      for (const p of ns)
        for (const q of ns) widest = Math.max(widest, Math.acos(Math.min(1, p[0]! * q[0]! + p[1]! * q[1]! + p[2]! * q[2]!)));
    }
    expect(widest).toBeGreaterThan(0.5);
  });
});

describe('tessellate: hard edges of a displaced surface', () => {
  it('--displacement splits vn too: one v per position, each side its own displaced normal', async () => {
    const { encodePfm } = await import('../../src/node/displacementMap.js');
    const R = 32;
    const data = new Float32Array(R * R).map((_, i) => 0.5 + 0.5 * Math.sin((2 * Math.PI * 3 * (i % R)) / R));
    const map = join(tmp, 'bumps.pfm');
    writeFileSync(map, encodePfm({ width: R, height: R, channels: 1, data }));
    const disp = ['--displacement', map, '--displacement-scale', '0.2'];
    const split = tessellate(join(tmp, 'disp-split.obj'), ...disp);
    const shared = tessellate(join(tmp, 'disp-shared.obj'), ...disp, '--shared-normals');
    const a = parseObj(split.text).cage;
    const b = parseObj(shared.text).cage;
    expect(a.positions).toEqual(b.positions);
    expect(a.faceVertices).toEqual(b.faceVertices);
    const s = normalIndices(split.text);
    const o = normalIndices(shared.text);
    expect(o.vn.length).toBe(a.positions.length / 3);
    expect(s.vn.length).toBeGreaterThan(o.vn.length);
    expect(split.stdout).toContain(`${s.vn.length} normals (split along hard edges)`);
    // The displaced surface: positions moved from the undisplaced one's.
    const flat = parseObj(tessellate(join(tmp, 'flat.obj')).text).cage;
    let moved = 0;
    for (let i = 0; i < a.positions.length; i++) moved = Math.max(moved, Math.abs(a.positions[i]! - flat.positions[i]!));
    expect(moved).toBeGreaterThan(0.05);
  });
});

describe('render: hard edges', () => {
  const skipGpu = process.env.CCSUBDIV_NO_GPU === '1';
  const render = (out: string, ...extra: string[]) => {
    const r = spawnSync(process.execPath, [CLI, 'render', CREASES2, '--size', '96x96', '-o', out, ...extra], {
      encoding: 'utf8',
      timeout: 240_000,
    });
    expect(r.status, r.stderr).toBe(0);
    return { png: readFileSync(out), stdout: r.stdout };
  };
  it.skipIf(skipGpu)('--adaptive draws split normals too; --shared-normals does not', { timeout: 600_000 }, () => {
    const split = render(join(tmp, 'split.png'), '--adaptive', '--error-px', '1');
    const shared = render(join(tmp, 'shared.png'), '--adaptive', '--error-px', '1', '--shared-normals');
    expect(split.stdout).toContain('normals split along hard edges');
    expect(shared.stdout).not.toContain('normals split');
    // The same triangles (the line's count), shaded differently along the hard edges.
    expect(split.stdout.match(/(\d+) triangles/)![1]).toBe(shared.stdout.match(/(\d+) triangles/)![1]);
    expect(split.png.equals(shared.png)).toBe(false);
  });
});
