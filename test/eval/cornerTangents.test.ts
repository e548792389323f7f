/**
 * du and dv exactly on an irregular corner (the corner short cut) as the GPU evaluates them:
 * DescentEvaluator with exactCornerDerivatives off (evaluate.wgsl's cornerSample, FastSurface)
 * takes the plan's exact one-sided limit tangents there — a split cell's stored tangent points,
 * a ring's EV masks rotated to the sector — and they must point as OpenSubdiv's level-10
 * derivatives do (LimitEvaluator's second descent), with the same ratio |du| : |dv|: the
 * displacement's vector frame T ∝ V_v·∂P/∂u − V_u·∂P/∂v depends on both. The chords to the
 * neighbouring limit points used before were up to 100° off (catmark_bishop), 26° on
 * catmark_val2_foldover; the magnitudes are not compared (OpenSubdiv's scale like (2λ)^10).
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');

/** Angle in degrees between a[at..at+2] and b[at..at+2]. */
function angle(a: Float64Array, b: Float64Array, at: number): number {
  let dot = 0;
  let na = 0;
  let nb = 0;
  for (let c = 0; c < 3; c++) {
    dot += a[at + c]! * b[at + c]!;
    na += a[at + c]! ** 2;
    nb += b[at + c]! ** 2;
  }
  return (Math.acos(Math.min(1, Math.max(-1, dot / Math.sqrt(na * nb)))) * 180) / Math.PI;
}

const length = (a: Float64Array, at: number) => Math.hypot(a[at]!, a[at + 1]!, a[at + 2]!);

// Measured: direction at most 0.0060° (catmark_chaikin0), |log(ratio)| at most 2.0e-4
// (catmark_bishop); OpenSubdiv's level-10 derivatives are the limit's tangents up to the
// subdominant eigenvalues' decay over ten levels.
test.each([
  ['catmark_bishop.obj', 0.01, 1e-3],
  ['catmark_chaikin0.obj', 0.01, 1e-3],
  ['catmark_val2_foldover.obj', 0.01, 1e-3],
  ['catmark_pyramid_creases1.obj', 0.01, 1e-3],
  ['catmark_helmet.obj', 0.01, 1e-3],
  ['catmark_gregory_test1.obj', 0.01, 1e-3],
])('%s: the GPU short cut’s du, dv on every irregular corner point as OpenSubdiv’s', (name, maxDeg, maxLogRatio) => {
  const file = join(shapes, name);
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const plan = buildPlan(cage);
  const reference = new LimitEvaluator(plan, cage.positions);
  const gpuMirror = new DescentEvaluator(plan, compileDescent(plan), cage.positions);
  gpuMirror.exactCornerDerivatives = false;
  const want = new Float64Array(12);
  const got = new Float64Array(12);
  let corners = 0;
  let worstDeg = 0;
  let worstLogRatio = 0;
  for (let ptex = 0; ptex < reference.numPtexFaces; ptex++) {
    for (const [u, v] of [
      [0, 0],
      [1, 0],
      [1, 1],
      [0, 1],
    ] as const) {
      if (!reference.evaluate(ptex, u, v, want) || reference.lastSampleKind !== 2) continue; // 2: the corner short cut
      expect(gpuMirror.evaluate(ptex, u, v, got)).toBe(true);
      corners++;
      worstDeg = Math.max(worstDeg, angle(want, got, 3), angle(want, got, 6));
      const ratio = length(got, 3) / length(got, 6) / (length(want, 3) / length(want, 6));
      worstLogRatio = Math.max(worstLogRatio, Math.abs(Math.log(ratio)));
    }
  }
  console.log(
    `${name}: ${corners} irregular corner samples, du/dv direction ${worstDeg.toFixed(4)}°, |log ratio| ${worstLogRatio.toExponential(2)}`,
  );
  expect(corners).toBeGreaterThan(0);
  expect(worstDeg).toBeLessThan(maxDeg);
  expect(worstLogRatio).toBeLessThan(maxLogRatio);
});
