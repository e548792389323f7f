/**
 * Adaptive factors on the CPU (tess/factors.ts) and the on-screen error they give
 * (tess/error.ts), at seeded cameras: the largest error stays within a stated multiple of the
 * target and the mean under it; a finer target never gives fewer triangles; faces off screen or
 * facing away are culled.
 */
import { describe, expect, test } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { type Camera, bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { adaptiveOutputSize } from '../../src/tess/adaptive.js';
import { domainTriangles, screenError } from '../../src/tess/error.js';
import { type BoundedSurface, adaptiveFactors, cullSlopes } from '../../src/tess/factors.js';
import { displacementBound } from '../../src/eval/displacement.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';

const W = 400;
const H = 300;

function setup(cage: Cage) {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  return {
    cage,
    plan,
    base,
    layout: tessLayout(plan, base),
    ev: new LimitEvaluator(plan, cage.positions),
    de: new DescentEvaluator(plan, compileDescent(plan), cage.positions),
  };
}

function camera(cage: Cage, seed: number): Camera {
  let x = seed * 7919 + 13;
  const rnd = () => (x = (x * 1103515245 + 12345) >>> 0) / 2 ** 32;
  const b = bounds(cage.positions);
  const c = [0, 1, 2].map((i) => (b.min[i]! + b.max[i]!) / 2) as [number, number, number];
  const r = 0.5 * Math.hypot(b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]);
  const th = 2 * Math.PI * rnd();
  const ph = Math.acos(2 * rnd() - 1);
  const d = r * (1.6 + 2 * rnd());
  return frameCamera(b.min, b.max, W, H, {
    eye: [c[0] + d * Math.sin(ph) * Math.cos(th), c[1] + d * Math.cos(ph), c[2] + d * Math.sin(ph) * Math.sin(th)],
    target: c,
    fovDeg: 45,
  });
}

describe('adaptive factors → on-screen error', () => {
  // The bound is an estimate from samples (times ERROR_SAFETY): the largest error measured on
  // smooth shapes is within 3× the target; on the creased cube up to 5.3× (at its valence-3
  // corners next to the semisharp creases, where the curvature sits in a band narrower than the
  // samples: the worst triangle is the one at the corner), so 6× there; the mean below the
  // target everywhere.
  const within: Record<string, number> = { torus: 3, cube: 3, 'creased-cube': 6, pyramid: 3 };
  test.each(Object.keys(within))('%s at five seeded cameras', (name) => {
    const s = setup(BUILTIN_CAGES[name]!());
    for (let seed = 1; seed <= 5; seed++) {
      const cam = camera(s.cage, seed);
      const vp = viewProjection(cam, W, H);
      let last = 0;
      for (const errorPx of [2, 0.5]) {
        const F = adaptiveFactors(s.plan, s.base, s.layout, s.ev, { viewProjection: vp, eye: cam.eye, width: W, height: H, errorPx });
        const e = screenError(s.de, domainTriangles(s.plan, s.base, { factors: F }), { viewProjection: vp, width: W, height: H });
        expect(e.max, `${name} seed ${seed} target ${errorPx}`).toBeLessThanOrEqual(within[name]! * errorPx);
        expect(e.mean).toBeLessThanOrEqual(errorPx);
        const tris = adaptiveOutputSize(s.layout, s.base, F).triangles;
        expect(tris).toBeGreaterThanOrEqual(last);
        last = tris;
        // One factor per edge, even on edges of triangles and n-gons.
        for (let f = 0; f < s.base.numFaces; f++) {
          const n = s.base.faceOffsets[f + 1]! - s.base.faceOffsets[f]!;
          if (n !== 4)
            for (let k = s.base.faceOffsets[f]!; k < s.base.faceOffsets[f + 1]!; k++) expect(F.edge[s.base.faceEdges[k]!]! % 2).toBe(0);
        }
      }
    }
  });

  test('a camera looking away culls every face; a camera inside the torus hole culls some', () => {
    const s = setup(BUILTIN_CAGES.torus!());
    const cam = camera(s.cage, 3);
    const away: Camera = {
      ...cam,
      target: [2 * cam.eye[0] - cam.target[0], 2 * cam.eye[1] - cam.target[1], 2 * cam.eye[2] - cam.target[2]],
    };
    const F = adaptiveFactors(s.plan, s.base, s.layout, s.ev, {
      viewProjection: viewProjection(away, W, H),
      eye: away.eye,
      width: W,
      height: H,
    });
    expect(Array.from(F.face).every((m) => m === 0)).toBe(true);
    const G = adaptiveFactors(s.plan, s.base, s.layout, s.ev, {
      viewProjection: viewProjection(cam, W, H),
      eye: cam.eye,
      width: W,
      height: H,
    });
    const culled = Array.from(G.face).filter((m) => m === 0).length;
    expect(culled).toBeGreaterThan(0); // the far side faces away
    expect(culled).toBeLessThan(s.base.numFaces);
    const none = adaptiveFactors(s.plan, s.base, s.layout, s.ev, {
      viewProjection: viewProjection(cam, W, H),
      eye: cam.eye,
      width: W,
      height: H,
      cullMargin: -1,
      backfaceCos: 2,
    });
    expect(Array.from(none.face).every((m) => m >= 2)).toBe(true);
  });

  test('displaced surfaces: the frustum test grows the smooth samples by the bound (0: the plain test, bit for bit; culls less as it grows)', () => {
    const s = setup(BUILTIN_CAGES.torus!());
    const cam = camera(s.cage, 3);
    // Looking past the torus: the faces near the edge of the view are culled by the frustum alone.
    const t = cam.target;
    const off: Camera = { ...cam, target: [t[0] + 0.9 * (t[0] - cam.eye[0]) + 1.2, t[1] + 0.6, t[2]], fovDeg: 30 };
    const settings = { viewProjection: viewProjection(off, W, H), eye: off.eye, width: W, height: H, backfaceCos: 2 };
    const bounded = (bound: number): BoundedSurface => ({ evaluate: (p, u, v, o) => s.ev.evaluate(p, u, v, o), positions: s.ev, bound });
    const plain = adaptiveFactors(s.plan, s.base, s.layout, s.ev, settings);
    const zero = adaptiveFactors(s.plan, s.base, s.layout, bounded(0), settings);
    expect(Array.from(zero.face)).toEqual(Array.from(plain.face));
    expect(Array.from(zero.edge)).toEqual(Array.from(plain.edge));
    const culled = (F: { face: Uint32Array }) => Array.from(F.face).filter((m) => m === 0).length;
    const counts = [0, 0.05, 0.2, 1, 100].map((b) => culled(adaptiveFactors(s.plan, s.base, s.layout, bounded(b), settings)));
    expect(counts[0]).toBeGreaterThan(0);
    for (let i = 1; i < counts.length; i++) expect(counts[i]).toBeLessThanOrEqual(counts[i - 1]!);
    expect(counts.at(-1)).toBe(0); // a bound larger than the scene keeps everything
    expect(counts[2]).toBeLessThan(counts[0]!);
    // The plane functions' Lipschitz constants: the identity view-projection gives 1 + k·0 per plane.
    expect(cullSlopes([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], 0.1)).toEqual([1, 1, 0, 1]);
  });

  test('displacementBound: |scale| × max |value − mid| (scalar), |scale| × the longest vector (vector)', () => {
    const scalar = { width: 2, height: 2, channels: 1, data: Float32Array.of(0.25, 0.5, 1, 0.375) };
    expect(displacementBound(scalar, { scale: -2, mid: 0.5 })).toBeCloseTo(1, 12);
    expect(displacementBound(scalar, {})).toBeCloseTo(1, 12);
    const vector = { width: 2, height: 1, channels: 3, data: Float32Array.of(0.3, 0.4, 0, 0, 0, -0.5) };
    expect(displacementBound(vector, { vector: true, scale: 3 })).toBeCloseTo(1.5, 6);
  });
});
