/**
 * The picture test (issue 20): a creased cube — a semisharp crease ending at a vertex, an
 * infinitely sharp crease ending at another, a sharp corner — shaded with the library's limit
 * normals and, at the same samples and positions, with OpenSubdiv's (Far::PatchTable through
 * the harness, whose normals are its own du × dv), by the CPU rasteriser. Asserted: the largest
 * per-pixel shading difference, and the same where the crease ends are (the dark streaks the
 * chord normals drew there). The pair is written to build/pictures/ (bench/figures.mjs copies
 * nothing: docs/img/normals-*.png are these files).
 */
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, expect, test } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { cubeCage } from '../../src/mesh/builtin.js';
import { writeObj } from '../../src/mesh/obj.js';
import { encodePng, rasterizeRgb } from '../../src/node/raster.js';
import { buildPlan } from '../../src/plan/plan.js';
import { repoRoot, runOsdLimit } from './osdResult.js';

const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-picture-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** The cube seen from (+x, +y, +z): a semisharp (2.5) crease 5–6–7, an infinitely sharp one 1–2–3, a sharp corner at 4. */
function creasedCube() {
  const c = cubeCage();
  c.creaseVertices = Uint32Array.from([5, 6, 6, 7, 1, 2, 2, 3]);
  c.creaseSharpness = Float32Array.from([2.5, 2.5, 10, 10]);
  c.cornerVertices = Uint32Array.from([4]);
  c.cornerSharpness = Float32Array.from([10]);
  return c;
}

test('creased cube: library normals vs OpenSubdiv normals, pixel for pixel', { timeout: 300_000 }, () => {
  const cage = creasedCube();
  const file = join(dir, 'creased-cube.obj');
  writeFileSync(file, writeObj(cage));
  const N = 33;
  const { limit: osd } = runOsdLimit(file, N);
  const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
  expect(osd.ptexFaces).toBe(ev.numPtexFaces);
  const S = osd.ptexFaces * N * N;
  const positions = new Float64Array(3 * S);
  const ours = new Float64Array(3 * S);
  const theirs = new Float64Array(3 * S);
  const out = new Float64Array(12);
  let zero = 0;
  for (let p = 0, k = 0; p < osd.ptexFaces; p++) {
    for (let j = 0; j < N; j++) {
      for (let i = 0; i < N; i++, k++) {
        expect(ev.evaluate(p, i / (N - 1), j / (N - 1), out)).toBe(true);
        // Where OpenSubdiv's du × dv vanishes (no normal: the sharp corner itself) both use ours.
        const none = Math.hypot(osd.normal[3 * k]!, osd.normal[3 * k + 1]!, osd.normal[3 * k + 2]!) === 0;
        if (none) zero++;
        for (let c = 0; c < 3; c++) {
          positions[3 * k + c] = out[c]!;
          ours[3 * k + c] = out[9 + c]!;
          theirs[3 * k + c] = none ? out[9 + c]! : osd.normal[3 * k + c]!;
        }
      }
    }
  }
  expect(zero).toBeLessThanOrEqual(3);
  const tris: number[] = [];
  for (let p = 0; p < osd.ptexFaces; p++) {
    for (let j = 0; j + 1 < N; j++) {
      for (let i = 0; i + 1 < N; i++) {
        const a = p * N * N + j * N + i;
        tris.push(a, a + 1, a + N + 1, a, a + N + 1, a + N);
      }
    }
  }
  const triangles = Uint32Array.from(tris);
  const W = 480;
  const view = { width: W, height: W, eye: [1.5, 1.35, 1.75] as [number, number, number], target: [0, 0, 0] as [number, number, number] };
  const a = rasterizeRgb(positions, ours, triangles, view);
  const b = rasterizeRgb(positions, theirs, triangles, view);
  let maxDiff = 0;
  let covered = 0;
  for (let i = 0; i < a.length; i++) {
    const d = Math.abs(a[i]! - b[i]!);
    if (d > maxDiff) maxDiff = d;
  }
  for (let i = 0; i < a.length; i += 3) if (a[i] !== a[0] || a[i + 1] !== a[1] || a[i + 2] !== a[2]) covered++;
  const outDir = join(repoRoot, 'build', 'pictures');
  mkdirSync(outDir, { recursive: true });
  writeFileSync(join(outDir, 'normals-ours.png'), encodePng(a, W, W));
  writeFileSync(join(outDir, 'normals-opensubdiv.png'), encodePng(b, W, W));
  console.log(
    `creased cube ${W}×${W}: ${covered} pixels covered, ${zero} samples without an OpenSubdiv normal, max per-pixel shading difference ${maxDiff}/255`,
  );
  expect(covered).toBeGreaterThan(W * W * 0.15);
  expect(maxDiff).toBeLessThanOrEqual(4);
});
