/**
 * Reference refiner vs OpenSubdiv's Far::TopologyRefiner + PrimvarRefiner (docs/architecture.md,
 * Testing 1). Every shape in ../shared/meshes/opensubdiv/ and every model in
 * ../shared/meshes/models/ is discovered (never listed by hand), refined to levels 1–3
 * (and 4 under 1,000 faces) under its own tags and once more with its boundary mode
 * switched, and compared level by level: vertex, face and edge counts, the faces and edges
 * themselves (our numbering is OpenSubdiv's, so they compare index for index), hole flags,
 * edge and vertex sharpness, and positions within 1e-14 × the cage's bounding-box diagonal
 * (REFINE_POSITION_BOUND: float64 rounding only).
 * The table is printed and written to build/conformance/refine.json.
 */
import { mkdirSync, readFileSync, readdirSync, writeFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import type { BoundaryInterpolation } from '../../src/mesh/cage.js';
import { bboxDiagonal } from '../helpers.js';
import { type RefineRow, compareRefine } from './compare.js';
import { repoRoot } from './osdResult.js';

const sharedMeshes = join(repoRoot, '..', 'shared', 'meshes');
const shapeDirs = ['opensubdiv', 'models'];

/** Shapes we cannot match yet, with the OpenSubdiv option we do not support. Empty: all match. */
const UNSUPPORTED: Record<string, string> = {};

const rows: RefineRow[] = [];

function discover(): string[] {
  const files: string[] = [];
  for (const d of shapeDirs) {
    const dir = join(sharedMeshes, d);
    if (!existsSync(dir)) continue;
    for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
  }
  return files;
}

const switched = (b: BoundaryInterpolation): BoundaryInterpolation => (b === 'edge-only' ? 'edge-and-corner' : 'edge-only');

const files = discover();

test('the shared shapes are there', () => {
  expect(files.length, `no OBJ files under ${sharedMeshes}/{${shapeDirs.join(',')}}`).toBeGreaterThan(0);
});

describe.each(files.map((f) => [f.split('/').slice(-2).join('/'), f] as const))('%s', (name, file) => {
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const maxLevel = cage.faceOffsets.length - 1 < 1000 ? 4 : 3;
  const diag = bboxDiagonal(cage);
  const modes: BoundaryInterpolation[] = [cage.options.boundary, switched(cage.options.boundary)];

  test.each(modes)(`boundary %s, levels 1–${maxLevel}`, { timeout: 600_000 }, (boundary) => {
    if (UNSUPPORTED[name]) {
      rows.push({
        shape: name,
        boundary,
        level: 0,
        vertices: 0,
        faces: 0,
        maxError: NaN,
        relError: NaN,
        ok: false,
        problem: UNSUPPORTED[name],
      });
      return;
    }
    const { problems, rows: levelRows } = compareRefine(name, file, cage, maxLevel, boundary, diag);
    rows.push(...levelRows);
    expect(problems, `${name} (boundary ${boundary})`).toEqual([]);
  });
});

afterAll(() => {
  if (!rows.length) return;
  const out = join(repoRoot, 'build', 'conformance');
  mkdirSync(out, { recursive: true });
  writeFileSync(join(out, 'refine.json'), JSON.stringify(rows, null, 1));
  const lines = ['shape | boundary | level | verts | faces | max |Δp| / diag | result', '--- | --- | ---: | ---: | ---: | ---: | ---'];
  for (const r of rows) {
    lines.push(
      `${r.shape} | ${r.boundary} | ${r.level} | ${r.vertices} | ${r.faces} | ${r.relError.toExponential(1)} | ${r.ok ? 'ok' : `FAIL: ${r.problem}`}`,
    );
  }
  const failed = rows.filter((r) => !r.ok).length;
  console.log(
    `\nRefinement conformance vs OpenSubdiv: ${rows.length} shape × boundary × level rows, ${failed} failing\n${lines.join('\n')}`,
  );
});
