/**
 * CPU limit evaluation vs OpenSubdiv's Far::PatchTable (docs/architecture.md, Testing 2): adaptive
 * refinement at isolation level 10, Gregory-basis end caps, double precision — at the same
 * (ptex face, u, v) samples, a 9×9 grid per ptex face including edges and corners, for every
 * shape in ../shared/meshes/opensubdiv/ and every model in ../shared/meshes/models/
 * (discovered, never listed by hand).
 *
 * Asserted per shape: the same ptex faces and the same samples with and without surface;
 * max position error ≤ 1e-4 × bbox diagonal overall and ≤ 1e-6 where OpenSubdiv's patch is a
 * regular one; normals within 0.5° where both sides evaluate a regular patch (outside the
 * innermost irregular regions: OpenSubdiv's end caps and our innermost cells and irregular
 * corner points) and the normal is defined (du, dv not degenerate).
 * The table is printed and written to build/conformance/limit.json.
 */
import { existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { type LimitRow, compareLimit } from './compare.js';
import { repoRoot } from './osdResult.js';

const N = 9;
const sharedMeshes = join(repoRoot, '..', 'shared', 'meshes');
const files: string[] = [];
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (existsSync(dir)) for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}

/** Shapes we cannot match yet, with the OpenSubdiv option we do not support. Empty: all match. */
const UNSUPPORTED: Record<string, string> = {};

const rows: LimitRow[] = [];

test('the shared shapes are there', () => {
  expect(files.length, `no OBJ files under ${sharedMeshes}`).toBeGreaterThan(0);
});

describe.each(files.map((f) => [f.split('/').slice(-2).join('/'), f] as const))('%s', (name, file) => {
  test(`limit surface, ${N}×${N} per ptex face`, { timeout: 600_000 }, () => {
    if (UNSUPPORTED[name]) {
      rows.push({
        shape: name,
        samples: 0,
        maxError: NaN,
        maxRegularError: NaN,
        maxNormalDeg: NaN,
        normalsChecked: 0,
        ms: 0,
        ok: false,
        problem: UNSUPPORTED[name],
      });
      return;
    }
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const { row, problems } = compareLimit(name, file, cage, N);
    rows.push(row);
    expect(problems, name).toEqual([]);
  });
});

afterAll(() => {
  if (!rows.length) return;
  const dir = join(repoRoot, 'build', 'conformance');
  mkdirSync(dir, { recursive: true });
  writeFileSync(join(dir, 'limit.json'), JSON.stringify(rows, null, 1));
  const lines = ['shape | samples | max |Δp|/diag | on regular patches | max normal ° | result', '--- | ---: | ---: | ---: | ---: | ---'];
  for (const r of rows) {
    lines.push(
      `${r.shape} | ${r.samples} | ${r.maxError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.maxNormalDeg.toFixed(3)} | ${r.ok ? 'ok' : `FAIL: ${r.problem}`}`,
    );
  }
  console.log(
    `\nLimit surface conformance vs OpenSubdiv PatchTable: ${rows.length} shapes, ${rows.filter((r) => !r.ok).length} failing\n` +
      lines.join('\n'),
  );
});
