/**
 * Face-varying UVs vs OpenSubdiv (issue 9): every shape in ../shared/meshes/opensubdiv/ and
 * ../shared/meshes/models/ whose OBJ has `vt` with per-corner indices (discovered, never listed
 * by hand), under its own `facevaryinginterpolateboundary` tag or our default (corners-plus1);
 * the shapes that carry the tag, and a set chosen for their features (seams meeting boundaries,
 * creases, semisharp creases, corners, triangles, non-manifold, bowtie UVs), in all six modes.
 *
 * Per shape and mode, through `osd_harness fvar`: the UV of every face corner of uniform levels
 * 1..3 (1..2 over 1,000 faces) against `PrimvarRefiner::InterpolateFaceVarying`, and the limit
 * UV at a 9×9 grid per ptex face (5×5 over 5,000 faces) against face-varying patches
 * (`EvaluateBasisFaceVarying`, isolation 10, Gregory-basis end caps, non-legacy fvar patches).
 * Bounds (UV units, compareFVar: 10× the worst measured or less): 4e-15 refined, 1e-14 on
 * OpenSubdiv's regular and linear patches, 8e-5 overall (end caps). The table goes to build/conformance/fvar.json (docs via write-doc.mjs).
 *
 * Bowtie UVs (one uv index used in two separate fans around a vertex: catmark_bishop,
 * catmark_car) run in all six modes and are held to the same bounds: the UV cage numbers the
 * values around a vertex as OpenSubdiv 3.5 does (`cornerSiblings` in src/refine/faceVarying.ts).
 */
import { existsSync, mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { FACE_VARYING_MODES } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { type FVarRow, compareFVar } from './compare.js';
import { repoRoot } from './osdResult.js';

const sharedMeshes = join(repoRoot, '..', 'shared', 'meshes');
const files: string[] = [];
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (existsSync(dir)) for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}
const withUV = files.filter((f) => /^vt\s/m.test(readFileSync(f, 'utf8')));

/** Run in all six modes besides the shapes that carry the tag and the catmark_fvar_* ones. */
const ALL_MODES = new Set([
  'catmark_bishop',
  'catmark_car',
  'catmark_chaikin1',
  'catmark_cube_creases1',
  'catmark_cube_corner2',
  'catmark_dart_edgeonly',
  'catmark_edgecorner',
  'catmark_edgenone',
  'catmark_nonman_edges',
  'catmark_nonman_verts',
  'catmark_pyramid_creases1',
  'catmark_smoothtris1',
  'catmark_torus_creases0',
  'catmark_val2_back2back',
]);

const rows: FVarRow[] = [];

test('the shared shapes with UVs are there', () => {
  expect(withUV.length, `no OBJ with vt under ${sharedMeshes}`).toBeGreaterThan(0);
});

describe.each(withUV.map((f) => [f.split('/').slice(-2).join('/'), f] as const))('%s', (name, file) => {
  const text = readFileSync(file, 'utf8');
  const base = name.split('/')[1]!.replace(/\.obj$/, '');
  const tagged = /^t\s+facevaryinginterpolateboundary/m.test(text);
  test('face-varying UVs', { timeout: 600_000 }, () => {
    const { cage } = parseObj(text, { file });
    expect(cage.faceUVs, `${name}: vt lines but no complete per-corner uv indices`).toBeDefined();
    const nF = cage.faceOffsets.length - 1;
    const levels = nF > 1000 ? 2 : 3;
    const N = nF > 5000 ? 5 : 9;
    const own = FACE_VARYING_MODES.indexOf(cage.faceVarying ?? 'corners-plus1');
    const modes = tagged || base.startsWith('catmark_fvar_') || ALL_MODES.has(base) ? [0, 1, 2, 3, 4, 5] : [own];
    const failures: string[] = [];
    for (const m of modes) {
      const { row, problems } = compareFVar(name, file, cage, m, levels, N);
      rows.push(row);
      if (problems.length) failures.push(`${row.mode}: ${problems.join('; ')}`);
    }
    expect(failures, name).toEqual([]);
  });
});

afterAll(() => {
  if (!rows.length) return;
  const dir = join(repoRoot, 'build', 'conformance');
  mkdirSync(dir, { recursive: true });
  writeFileSync(join(dir, 'fvar.json'), JSON.stringify(rows, null, 1));
  const lines = ['shape | mode | refined | limit | regular | result', '--- | --- | ---: | ---: | ---: | ---'];
  for (const r of rows) {
    lines.push(
      `${r.shape} | ${r.mode} | ${r.maxRefineError.toExponential(1)} | ${r.maxLimitError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.ok ? 'ok' : r.problem}`,
    );
  }
  console.log(
    `\nFace-varying UVs vs OpenSubdiv: ${rows.length} shape × mode runs, ${rows.filter((r) => !r.ok).length} failing\n${lines.join('\n')}`,
  );
});
