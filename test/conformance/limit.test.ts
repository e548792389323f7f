/**
 * CPU limit evaluation vs OpenSubdiv's Far::PatchTable (docs/architecture.md, Testing 2): adaptive
 * refinement at isolation level 10, Gregory-basis end caps, double precision — at the same
 * (ptex face, u, v) samples, a 9×9 grid per ptex face including edges and corners, for every
 * shape in ../shared/meshes/opensubdiv/ and every model in ../shared/meshes/models/
 * (discovered, never listed by hand).
 *
 * Besides the grid, 12 samples toward each ptex face corner, (d, d) from it for d = 2^-1 …
 * 2^-12: into the innermost cells at extraordinary and feature vertices (compare.ts).
 *
 * Asserted per shape (compareLimit): the same ptex faces and the same samples with and without
 * surface; max position error ≤ 2e-6 × bbox diagonal on the grid, ≤ CORNER_POSITION_BOUND
 * (1e-6) toward the corners (our innermost cells, evaluated as OpenSubdiv's Gregory end caps,
 * against its end caps) and ≤ 1e-13 where both evaluate a regular patch; du and dv within 5e-9
 * (relative) there (LIMIT_BOUNDS); the normal at every sample where OpenSubdiv's du × dv does
 * not vanish within 2° — innermost cells included, no exclusions. Over all shapes and all
 * those samples: the 99.9th percentile of the normal errors ≤ 0.5°. The table is printed and
 * written to build/conformance/limit.json.
 */
import { existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { type LimitRow, compareLimit, quantile } from './compare.js';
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
/** Per shape: the normal errors of all its samples compared (innermost cells included). */
const normalErrors: Float64Array[] = [];

test('the shared shapes are there', () => {
  expect(files.length, `no OBJ files under ${sharedMeshes}`).toBeGreaterThan(0);
});

describe.each(files.map((f) => [f.split('/').slice(-2).join('/'), f] as const))('%s', (name, file) => {
  test(`limit surface, ${N}×${N} per ptex face`, { timeout: 1_200_000 }, () => {
    if (UNSUPPORTED[name]) {
      rows.push({
        shape: name,
        samples: 0,
        maxError: NaN,
        maxCornerError: NaN,
        maxRegularError: NaN,
        maxNormalDeg: NaN,
        p999NormalDeg: NaN,
        normalsChecked: 0,
        zeroNormals: 0,
        degenerateCapSamples: 0,
        maxDegenerateCapDeg: NaN,
        maxDerivativeError: NaN,
        maxInnerDerivativeError: NaN,
        innerNormalsChecked: 0,
        innerP999NormalDeg: NaN,
        innerMaxNormalDeg: NaN,
        innerTriaged: 0,
        innerOursVsExactDeg: NaN,
        innerOsdVsExactDeg: NaN,
        normalsByKind: {},
        ms: 0,
        ok: false,
        problem: UNSUPPORTED[name],
      });
      return;
    }
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const { row, problems, normalErrors: e } = compareLimit(name, file, cage, N);
    rows.push(row);
    normalErrors.push(e);
    expect(problems, name).toEqual([]);
  });
});

test('normals over all shapes: p99.9 ≤ 0.5°', () => {
  const all = new Float64Array(normalErrors.reduce((n, e) => n + e.length, 0));
  let at = 0;
  for (const e of normalErrors) {
    all.set(e, at);
    at += e.length;
  }
  expect(all.length).toBeGreaterThan(0);
  const p999 = quantile(all, 0.999);
  summary = { normals: all.length, p999Deg: p999, p99Deg: quantile(all, 0.99), maxDeg: all[all.length - 1]! };
  expect(p999).toBeLessThanOrEqual(0.5);
});

let summary: { normals: number; p999Deg: number; p99Deg: number; maxDeg: number } | null = null;

afterAll(() => {
  if (!rows.length) return;
  const dir = join(repoRoot, 'build', 'conformance');
  mkdirSync(dir, { recursive: true });
  writeFileSync(join(dir, 'limit.json'), JSON.stringify({ summary, rows }, null, 1));
  const lines = [
    'shape | samples | max |Δp|/diag grid | toward corners | on regular patches | normal ° p99.9 | max | inside innermost cells max | zero du×dv | result',
    '--- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---',
  ];
  for (const r of rows) {
    lines.push(
      `${r.shape} | ${r.samples} | ${r.maxError.toExponential(1)} | ${r.maxCornerError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.p999NormalDeg.toFixed(3)} | ${r.maxNormalDeg.toFixed(3)} | ${r.innerMaxNormalDeg.toFixed(3)} | ${r.zeroNormals} | ${r.ok ? 'ok' : `FAIL: ${r.problem}`}`,
    );
  }
  console.log(
    `\nLimit surface conformance vs OpenSubdiv PatchTable: ${rows.length} shapes, ${rows.filter((r) => !r.ok).length} failing; ${JSON.stringify(summary)}\n` +
      lines.join('\n'),
  );
});
