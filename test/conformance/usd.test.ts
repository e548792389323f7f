/**
 * USD conformance, part 1 (our converter): every shared OpenSubdiv shape, converted to USD text
 * by writeUsda at test time (nothing converted is committed) and read back by parseUsda, gives
 * the OBJ path's cage, the same refinement at levels 1–3 (positions, faces and refined UVs,
 * compared as the OBJ text refine writes) and bit-identical limit samples (position, normal)
 * on a 3×3 grid per ptex face (at most ~64 ptex faces per shape, spread evenly). Both point precisions are checked: point3d (exact, compared
 * with the OBJ path as read) and point3f (USD's schema type, compared with the OBJ path with
 * positions and UVs rounded to float32).
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { parseUsda } from '../../src/mesh/usda.js';
import { writeUsda } from '../../src/mesh/usdaWrite.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { refinedCage } from '../../src/refine/output.js';
import { buildUVCage, hasUVs, refineUV } from '../../src/refine/faceVarying.js';
import { buildPlan } from '../../src/plan/plan.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { repoRoot } from './osdResult.js';

const dir = join(repoRoot, '..', 'shared', 'meshes', 'opensubdiv');
const files = existsSync(dir)
  ? readdirSync(dir)
      .filter((f) => f.endsWith('.obj'))
      .sort()
  : [];

/** The refinement as text (positions exact, faces, UVs): one string to compare. */
function refinedText(cage: Cage, level: number): string {
  const r = refineUniform(cage, level);
  const uv = hasUVs(cage) ? refineUV(buildUVCage({ ...cage, options: r.options }), level) : undefined;
  return writeObj(refinedCage(r, level, uv));
}

function limitSamples(cage: Cage): Float64Array {
  const plan = buildPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  // A 3×3 grid (corners, edge midpoints, centre) on at most ~64 ptex faces spread over the
  // shape: the large non-manifold shapes' irregular evaluations cost a millisecond each.
  const G = 3;
  const stride = Math.ceil(ev.numPtexFaces / 64);
  const out = new Float64Array(Math.ceil(ev.numPtexFaces / stride) * G * G * 6);
  const s = new Float64Array(12);
  let k = 0;
  for (let p = 0; p < ev.numPtexFaces; p += stride) {
    for (let j = 0; j < G; j++) {
      for (let i = 0; i < G; i++) {
        const ok = ev.evaluate(p, i / (G - 1), j / (G - 1), s);
        for (const c of [0, 1, 2, 9, 10, 11]) out[k++] = ok ? s[c]! : NaN;
      }
    }
  }
  return out;
}

function float32Cage(cage: Cage): Cage {
  return { ...cage, positions: cage.positions.map(Math.fround), ...(cage.uvs ? { uvs: cage.uvs.map(Math.fround) } : {}) };
}

test('the shared shapes are there', () => {
  expect(files.length, `no OBJ files under ${dir}`).toBeGreaterThan(0);
});

describe.each(files)('%s', (name) => {
  const obj = parseObj(readFileSync(join(dir, name), 'utf8'), { file: name }).cage;
  test.each([
    ['point3d', false],
    ['point3f', true],
  ] as const)('through USD text (%s): the same cage', (_label, float32) => {
    const ref = float32 ? float32Cage(obj) : obj;
    const text = writeUsda(obj, { name: 'Shape', float32 });
    const r = parseUsda(text, { file: `${name}.usda` });
    expect(r.warnings).toEqual([]);
    expect(r.parts.map((p) => p.path)).toEqual(['/Shape']);
    const usd = r.cage;
    expect(usd.positions).toEqual(ref.positions);
    expect(usd.faceOffsets).toEqual(ref.faceOffsets);
    expect(usd.faceVertices).toEqual(ref.faceVertices);
    expect(usd.creaseVertices).toEqual(ref.creaseVertices);
    expect(usd.creaseSharpness).toEqual(ref.creaseSharpness);
    expect(usd.cornerVertices).toEqual(ref.cornerVertices);
    expect(usd.cornerSharpness).toEqual(ref.cornerSharpness);
    expect(usd.holes).toEqual(ref.holes);
    expect(usd.options).toEqual(ref.options);
    expect(usd.faceVarying).toEqual(ref.faceVarying);
    expect(usd.uvs).toEqual(ref.uvs);
    expect(usd.faceUVs).toEqual(ref.faceUVs);
  });
  test('through USD text: levels 1–3 and the limit samples', { timeout: 120_000 }, () => {
    const usd = parseUsda(writeUsda(obj, { name: 'Shape' }), { file: `${name}.usda` }).cage;
    for (const level of [1, 2, 3]) expect(refinedText(usd, level), `level ${level}`).toBe(refinedText(obj, level));
    expect(limitSamples(usd)).toEqual(limitSamples(obj));
  });
});
