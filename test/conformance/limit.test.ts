/**
 * CPU limit evaluation vs OpenSubdiv's Far::PatchTable (DESIGN.md, Testing 2): adaptive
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
import { LimitEvaluator } from '../../src/eval/limit.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import { bboxDiagonal } from '../helpers.js';
import { repoRoot, runOsdLimit } from './osdResult.js';

const N = 9;
const sharedMeshes = join(repoRoot, '..', 'shared', 'meshes');
const files: string[] = [];
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (existsSync(dir)) for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}

/** Shapes we cannot match yet, with the OpenSubdiv option we do not support. Empty: all match. */
const UNSUPPORTED: Record<string, string> = {};

interface Row {
  shape: string;
  samples: number;
  maxError: number;
  maxRegularError: number;
  maxNormalDeg: number;
  normalsChecked: number;
  ms: number;
  ok: boolean;
  problem?: string;
}
const rows: Row[] = [];


test('the shared shapes are there', () => {
  expect(files.length, `no OBJ files under ${sharedMeshes}`).toBeGreaterThan(0);
});

describe.each(files.map((f) => [f.split('/').slice(-2).join('/'), f] as const))('%s', (name, file) => {
  test(`limit surface, ${N}×${N} per ptex face`, { timeout: 600_000 }, () => {
    if (UNSUPPORTED[name]) {
      rows.push({ shape: name, samples: 0, maxError: NaN, maxRegularError: NaN, maxNormalDeg: NaN, normalsChecked: 0, ms: 0, ok: false, problem: UNSUPPORTED[name] });
      return;
    }
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const { limit: osd } = runOsdLimit(file, N);
    const t0 = performance.now();
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const diag = bboxDiagonal(cage);
    const out = new Float64Array(12);
    const problems: string[] = [];
    if (osd.ptexFaces !== ev.numPtexFaces) problems.push(`${ev.numPtexFaces} ptex faces, OpenSubdiv ${osd.ptexFaces}`);
    let maxError = 0;
    let maxRegularError = 0;
    let maxNormalDeg = 0;
    let normalsChecked = 0;
    let worst = '';
    let mismatch = 0;
    for (let p = 0, k = 0; p < osd.ptexFaces && !problems.length; p++) {
      for (let j = 0; j < N; j++) {
        for (let i = 0; i < N; i++, k++) {
          const u = i / (N - 1);
          const v = j / (N - 1);
          const ok = ev.evaluate(p, u, v, out);
          if (ok !== (osd.found[k] === 1)) {
            mismatch++;
            continue;
          }
          if (!ok) continue;
          const e = Math.hypot(out[0]! - osd.P[3 * k]!, out[1]! - osd.P[3 * k + 1]!, out[2]! - osd.P[3 * k + 2]!) / diag;
          if (e > maxError) {
            maxError = e;
            worst = `ptex ${p} (${u}, ${v})`;
          }
          const regular = osd.kind[k] === 1;
          if (regular) maxRegularError = Math.max(maxRegularError, e);
          // Normals: where both evaluate a regular patch and du × dv is defined on OpenSubdiv's side.
          const du = Math.hypot(osd.du[3 * k]!, osd.du[3 * k + 1]!, osd.du[3 * k + 2]!);
          const dv = Math.hypot(osd.dv[3 * k]!, osd.dv[3 * k + 1]!, osd.dv[3 * k + 2]!);
          const nOsd = Math.hypot(osd.normal[3 * k]!, osd.normal[3 * k + 1]!, osd.normal[3 * k + 2]!);
          const degenerate = nOsd === 0 || Math.min(du, dv) <= 1e-9 * Math.max(du, dv) || Math.max(du, dv) <= 1e-12 * diag;
          if (regular && ev.lastSampleKind === 1 && !degenerate) {
            const dot = out[9]! * osd.normal[3 * k]! + out[10]! * osd.normal[3 * k + 1]! + out[11]! * osd.normal[3 * k + 2]!;
            maxNormalDeg = Math.max(maxNormalDeg, (Math.acos(Math.min(1, Math.max(-1, dot))) * 180) / Math.PI);
            normalsChecked++;
          }
        }
      }
    }
    if (mismatch) problems.push(`${mismatch} samples with surface on one side only`);
    if (!(maxError <= 1e-4)) problems.push(`max position error ${maxError.toExponential(2)} × diagonal at ${worst}`);
    if (!(maxRegularError <= 1e-6)) problems.push(`max error on regular patches ${maxRegularError.toExponential(2)} × diagonal`);
    if (!(maxNormalDeg <= 0.5)) problems.push(`max normal error ${maxNormalDeg.toFixed(3)}°`);
    const ms = performance.now() - t0;
    rows.push({ shape: name, samples: osd.ptexFaces * N * N, maxError, maxRegularError, maxNormalDeg, normalsChecked, ms, ok: !problems.length, ...(problems.length ? { problem: problems.join('; ') } : {}) });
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
    lines.push(`${r.shape} | ${r.samples} | ${r.maxError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.maxNormalDeg.toFixed(3)} | ${r.ok ? 'ok' : 'FAIL: ' + r.problem}`);
  }
  console.log(`\nLimit surface conformance vs OpenSubdiv PatchTable: ${rows.length} shapes, ${rows.filter((r) => !r.ok).length} failing\n` + lines.join('\n'));
});
