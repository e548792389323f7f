/**
 * The adaptive error bound held by a measure that shares no code with the tessellator's pattern
 * (issue 26 item 3): `meshScreenError` takes the triangles `tessellateAdaptive` actually wrote,
 * puts each in the (u, v) of one ptex face from the parameters its corners were evaluated at
 * (Gauss-Newton where a corner was evaluated on a neighbour), and compares the triangle with the
 * limit surface at ten barycentric sites, in pixels. Every shared shape and model, one seeded
 * camera each, at the 0.5 px target (issue 18 item 2) on a 200 × 150 view (small, to keep the
 * file's time fit for CI): the largest error ≤ 1.5× the target. The measure is shown to see a
 * pattern bug (a corner swapped for another vertex, a vertex moved off the surface) and factors
 * made for 4× the target. And the triangle saving the docs quote: adaptive against the fixed K
 * of the same accuracy that `ccsubdiv bench --mode both` finds (matchingFixedK).
 */
import { readFileSync, readdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { type Camera, bounds, viewProjection } from '../../src/gpu/camera.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { domainTriangles, locatedTessellation, matchingFixedK, meshScreenError, screenError } from '../../src/tess/error.js';
import { adaptiveFactors } from '../../src/tess/factors.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { mutationSample, seededCamera } from '../helpers.js';

const W = 200;
const H = 150;
const TARGET = 0.5;
const meshes = fileURLToPath(new URL('../../../shared/meshes/', import.meta.url));
const SHAPES = [
  ...readdirSync(`${meshes}opensubdiv`)
    .filter((f) => f.endsWith('.obj'))
    .sort()
    .map((f) => `opensubdiv/${f}`),
  'models/suzanne.obj',
  'models/bigguy.obj',
  'models/monsterfrog.obj',
  'models/imrod.obj',
];

/**
 * CCSUBDIV_FULL=1: the compile-time pathological (a valence-360 non-manifold pole, as in
 * test/gpu/shapes.test.ts), the five whose descent compile alone is 30–100 s on a loaded
 * 2-core machine (non-manifold edges irregular along their whole length, Imrod's 6 000 rings),
 * and `catmark_bishop`, whose 0.5 px tessellation is 353 k triangles on this view (170 s to
 * measure); the other shared shapes and three models run in `make test`.
 */
const SLOW = new Set([
  'opensubdiv/catmark_bishop.obj',
  'opensubdiv/catmark_nonman_quadpole360.obj',
  'opensubdiv/catmark_nonman_edges.obj',
  'opensubdiv/catmark_nonman_edge100.obj',
  'opensubdiv/catmark_val2_nonman.obj',
  'opensubdiv/catmark_nonman_quadpole64.obj',
  'models/imrod.obj',
]);
const full = process.env.CCSUBDIV_FULL === '1';

function setup(path: string) {
  const cage = parseObj(readFileSync(meshes + path, 'utf8')).cage;
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  return { cage, plan, base, layout: tessLayout(plan, base), de: new DescentEvaluator(plan, compileDescent(plan), cage.positions) };
}

function camera(cage: Cage, seed: number): Camera {
  return seededCamera(cage, seed, W, H);
}

/** Adaptive factors for `factorTarget`, the mesh tessellateAdaptive writes, and its error measured independently. */
function adaptiveError(s: ReturnType<typeof setup>, factorTarget: number) {
  const cam = camera(s.cage, 1);
  const vp = viewProjection(cam, W, H);
  const F = adaptiveFactors(s.plan, s.base, s.layout, s.de, {
    viewProjection: vp,
    eye: cam.eye,
    width: W,
    height: H,
    errorPx: factorTarget,
  });
  const { tess, mesh } = locatedTessellation(s.de, (recording) => tessellateAdaptive(s.plan, s.base, recording, F));
  return { vp, tess, mesh, error: meshScreenError(s.de, mesh, { viewProjection: vp, width: W, height: H }) };
}

function holdsTheBound(path: string): void {
  const { tess, error } = adaptiveError(setup(path), TARGET);
  expect(error.unlocated).toBe(0);
  if (tess.triangles.length) expect(error.samples).toBeGreaterThan(0);
  expect(error.max, `${path}: ${tess.triangles.length / 3} triangles`).toBeLessThanOrEqual(1.5 * TARGET);
}

describe('the adaptive error bound, measured on the written triangles', () => {
  // Under `make mutation` five of the fast ones: smooth, a boundary corner, a dart, face-varying
  // boundaries, Chaikin creases (test/helpers.ts).
  const measured = mutationSample(
    SHAPES.filter((p) => !SLOW.has(p)),
    ['cube', 'edgecorner', 'dart_edgecorner', 'fvar_bound1', 'chaikin2'].map((s) => `opensubdiv/catmark_${s}.obj`),
  );
  test.each(measured)('%s: largest on-screen error ≤ 1.5× the target', holdsTheBound, 300_000);
  // Reported as skipped, not left out, unless CCSUBDIV_FULL=1 runs them.
  test.skipIf(!full).each(SHAPES.filter((p) => SLOW.has(p)))('%s (slow to compile: CCSUBDIV_FULL=1)', holdsTheBound, 600_000);

  test('the measure sees weakened factors: made for 4× the target, they exceed 1.5× it', () => {
    // Factors for 4ε are about half those for ε (k ∝ 1/√ε): what a bound loose by 4 gives.
    for (const path of ['models/suzanne.obj', 'opensubdiv/catmark_dart_edgecorner.obj']) {
      const s = setup(path);
      expect(adaptiveError(s, 4 * TARGET).error.max, path).toBeGreaterThan(1.5 * TARGET);
    }
  }, 120_000);

  test('the measure follows a folded surface: on catmark_val2_foldover the error falls with density', () => {
    // Its sub-faces fold over each other in one plane, so a corner recorded on a neighbouring
    // sub-face is also on this one's other sheet, far away in (u, v): the triangle must be put in
    // the face that holds its corners in the smallest (u, v) triangle (the one it was written
    // in), or the measure compares it with the wrong sheet — 1.0, 1.05 and 1.09 px at factors
    // ×1, ×2, ×4, not converging. Measured now: 0.53, 0.25, 0.14 px.
    const s = setup('opensubdiv/catmark_val2_foldover.obj');
    const cam = camera(s.cage, 1);
    const view = { viewProjection: viewProjection(cam, W, H), width: W, height: H };
    const F = adaptiveFactors(s.plan, s.base, s.layout, s.de, { ...view, eye: cam.eye, errorPx: TARGET });
    const errorAt = (times: number) => {
      const edge = F.edge.map((e) => Math.min(64, times * e));
      const face = F.face.map((f) => Math.min(64, times * f));
      const { mesh } = locatedTessellation(s.de, (recording) => tessellateAdaptive(s.plan, s.base, recording, { ...F, edge, face }));
      return meshScreenError(s.de, mesh, view).max;
    };
    const [e1, e4] = [errorAt(1), errorAt(4)];
    expect(e1).toBeLessThanOrEqual(1.5 * TARGET);
    expect(e4).toBeLessThan(0.5 * e1);
  }, 120_000);

  test('the triangle saving: adaptive ≤ 40 % of the fixed K at the same accuracy (bench --mode both)', () => {
    // The docs' figure is `ccsubdiv bench --mode both`'s: the same function finds the K here.
    const s = setup('models/suzanne.obj');
    const { vp, tess } = adaptiveError(s, TARGET);
    const view = { viewProjection: vp, width: W, height: H };
    const factors = adaptiveFactors(s.plan, s.base, s.layout, s.de, {
      viewProjection: vp,
      eye: camera(s.cage, 1).eye,
      width: W,
      height: H,
      errorPx: TARGET,
    });
    const adaptiveMax = screenError(s.de, domainTriangles(s.plan, s.base, { factors }), view).max;
    const match = matchingFixedK(s.de, s.plan, s.base, view, adaptiveMax, 2);
    expect(match).not.toBeNull();
    const fixedTris = domainTriangles(s.plan, s.base, { segments: match!.segments }).length / 9;
    expect(match!.maxPx).toBeLessThanOrEqual(adaptiveMax);
    expect(tess.triangles.length / 3 / fixedTris).toBeLessThanOrEqual(0.4);
  }, 120_000);

  test('the measure sees a pattern bug: a corner swapped for a vertex of another face, a vertex off the surface', () => {
    const s = setup('models/suzanne.obj');
    const { vp, mesh, error } = adaptiveError(s, TARGET);
    const opts = { viewProjection: vp, width: W, height: H };
    // A triangle whose third corner is some vertex far along the output (another face's).
    const swapped = { ...mesh, triangles: mesh.triangles.slice() };
    const t = 3 * Math.floor(mesh.triangles.length / 6);
    swapped.triangles[t + 2] = mesh.triangles[(t + mesh.triangles.length / 2 + 2) % mesh.triangles.length]!;
    expect(meshScreenError(s.de, swapped, opts).max).toBeGreaterThan(10 * error.max);
    // One vertex written 5 % of the model's size off the surface, along each axis.
    const moved = { ...mesh, positions: mesh.positions.slice() };
    const v = mesh.triangles[t]!;
    const b = bounds(s.cage.positions);
    for (let q = 0; q < 3; q++) moved.positions[3 * v + q]! += 0.05 * (b.max[q]! - b.min[q]!);
    expect(meshScreenError(s.de, moved, opts).max).toBeGreaterThan(1.5 * TARGET);
  }, 60_000);
});
