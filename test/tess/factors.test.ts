/**
 * Adaptive factors on the CPU (tess/factors.ts) and the on-screen error they give
 * (tess/error.ts), at seeded cameras: the largest error stays within a stated multiple of the
 * target and the mean under it; a finer target never gives fewer triangles; faces off screen or
 * facing away are culled.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, test } from 'vitest';
import { curveWeights } from '../../src/eval/bspline.js';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { type Camera, bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { adaptiveOutputSize } from '../../src/tess/adaptive.js';
import { domainTriangles, screenError } from '../../src/tess/error.js';
import {
  type BoundedSurface,
  type FaceBounds,
  adaptiveFactors,
  allocateFaceBounds,
  boundFaces,
  cullSlopes,
  curveBound,
  edgeSampleParam,
  projectedNetBounds,
  ringNetSlot,
} from '../../src/tess/factors.js';
import { QUADRANT_CORNER, ringPatchLattice, ringSlotAround } from '../../src/plan/sectorRing.js';
import { displacementBound } from '../../src/eval/displacement.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { mutationSample, seededCamera } from '../helpers.js';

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
  return seededCamera(cage, seed, W, H);
}

describe('adaptive factors → on-screen error', () => {
  // Factors from bounds on the control nets (boundedFactors: a DescentEvaluator has them), the
  // cells at extraordinary vertices estimated from their own samples: the largest error measured
  // stays within 1.5× the target (1.2× at most today: the bound is exact for the nets'
  // projections, perspective and the estimated cells are not), the mean below it.
  test.each(['torus', 'cube', 'creased-cube', 'pyramid', 'grid'])('%s at five seeded cameras: largest error ≤ 1.5× the target', (name) => {
    const s = setup(BUILTIN_CAGES[name]!());
    for (let seed = 1; seed <= 5; seed++) {
      const cam = camera(s.cage, seed);
      const vp = viewProjection(cam, W, H);
      let last = 0;
      for (const errorPx of [2, 0.5]) {
        const F = adaptiveFactors(s.plan, s.base, s.layout, s.de, { viewProjection: vp, eye: cam.eye, width: W, height: H, errorPx });
        const e = screenError(s.de, domainTriangles(s.plan, s.base, { factors: F }), { viewProjection: vp, width: W, height: H });
        expect(e.max, `${name} seed ${seed} target ${errorPx}`).toBeLessThanOrEqual(1.5 * errorPx);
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
    const F = adaptiveFactors(s.plan, s.base, s.layout, s.de, {
      viewProjection: viewProjection(away, W, H),
      eye: away.eye,
      width: W,
      height: H,
    });
    expect(Array.from(F.face).every((m) => m === 0)).toBe(true);
    const G = adaptiveFactors(s.plan, s.base, s.layout, s.de, {
      viewProjection: viewProjection(cam, W, H),
      eye: cam.eye,
      width: W,
      height: H,
    });
    const culled = Array.from(G.face).filter((m) => m === 0).length;
    expect(culled).toBeGreaterThan(0); // the far side faces away
    expect(culled).toBeLessThan(s.base.numFaces);
    const none = adaptiveFactors(s.plan, s.base, s.layout, s.de, {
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

describe('factors from bounds: models and shared shapes', () => {
  const shared = (path: string) => fileURLToPath(new URL(`../../../shared/meshes/${path}`, import.meta.url));
  // The models (their patches bounded, their ring sectors estimated) and shared shapes with
  // infinitely sharp creases, semisharp corners and boundaries, at two seeded cameras each.
  // Under `make mutation` the three small shared shapes only (test/helpers.ts), here and below.
  const small = ['opensubdiv/catmark_cube_creases2.obj', 'opensubdiv/catmark_edgeonly.obj', 'opensubdiv/catmark_dart_edgecorner.obj'];
  test.each(
    mutationSample(
      [
        'models/bigguy.obj',
        'models/suzanne.obj',
        'opensubdiv/catmark_inf_crease0.obj',
        'opensubdiv/catmark_cube_creases2.obj',
        'opensubdiv/catmark_edgeonly.obj',
        'opensubdiv/catmark_dart_edgecorner.obj',
      ],
      small,
    ),
  )(
    '%s: largest on-screen error ≤ 1.5× the target',
    (path) => {
      const s = setup(parseObj(readFileSync(shared(path), 'utf8')).cage);
      for (let seed = 1; seed <= 2; seed++) {
        const cam = camera(s.cage, seed);
        const vp = viewProjection(cam, W, H);
        const F = adaptiveFactors(s.plan, s.base, s.layout, s.de, { viewProjection: vp, eye: cam.eye, width: W, height: H, errorPx: 0.5 });
        const e = screenError(s.de, domainTriangles(s.plan, s.base, { factors: F }), { viewProjection: vp, width: W, height: H });
        expect(e.max, `${path} seed ${seed}`).toBeLessThanOrEqual(0.75);
        expect(e.samples).toBeGreaterThan(0);
      }
    },
    120_000,
  );

  // boundFaces keeps state between its walks (each patch's bounds for its face's side walks,
  // the samples of the cells at extraordinary vertices per face): a face measured alone, in any
  // order, each right after the same face of a moved cage under another camera, must give the
  // bytes of one pass over all faces — what lets threads split the faces anyhow.
  test.each(
    mutationSample(['models/suzanne.obj', 'opensubdiv/catmark_fan.obj', 'opensubdiv/catmark_cube_creases2.obj'], small.slice(0, 1)),
  )(
    '%s: boundFaces face by face, interleaved with a moved cage and camera, gives one pass’s bytes',
    (path) => {
      const s = setup(parseObj(readFileSync(shared(path), 'utf8')).cage);
      const settings = (seed: number) => {
        const cam = camera(s.cage, seed);
        return { viewProjection: viewProjection(cam, W, H), eye: cam.eye, width: W, height: H, errorPx: 0.5 };
      };
      const a = settings(1);
      const b = settings(2);
      const nF = s.base.numFaces;
      const whole = allocateFaceBounds(s.base);
      boundFaces(s.plan, s.base, s.layout, s.de, a, 0, nF, whole);
      const split = allocateFaceBounds(s.base);
      const other = allocateFaceBounds(s.base);
      const moved = s.cage.positions.map((x, i) => x + 0.05 * Math.sin(i));
      const de2 = new DescentEvaluator(s.plan, s.de.descent, moved);
      for (let f = nF - 1; f >= 0; f--) {
        boundFaces(s.plan, s.base, s.layout, de2, b, f, f + 1, other);
        boundFaces(s.plan, s.base, s.layout, s.de, a, f, f + 1, split);
      }
      const bytes = (x: FaceBounds) => [x.face, x.faceFlags, x.side, x.sideLength, x.sideBehind].map((t) => Buffer.from(t.buffer));
      const [w, p] = [bytes(whole), bytes(split)];
      for (let k = 0; k < w.length; k++) expect(p[k]!.equals(w[k]!), `${path}: array ${k}`).toBe(true);
    },
    120_000,
  );

  test('curveBound bounds |C″| of crease curves: the polygon’s second difference when smooth, above the sampled |C″| when semisharp', () => {
    let x = 7;
    const rnd = () => (x = (x * 1103515245 + 12345) >>> 0) / 2 ** 32 - 0.5;
    const w = new Float64Array(4);
    const dw = new Float64Array(4);
    for (const [a, b] of [
      [0, 0],
      [10, 0],
      [0, 10],
      [2.5, 0],
      [0, 1.5],
      [0.5, 3],
      [4, 10],
      [10, 10],
    ] as const) {
      for (let trial = 0; trial < 20; trial++) {
        const q = Float64Array.from({ length: 8 }, rnd);
        const bound = curveBound(q, a, b);
        // |C″| sampled by second differences of the curve (curveWeights), step 2^−12.
        const h = 1 / 4096;
        const at = (t: number): [number, number] => {
          curveWeights(t, a, b, w, dw);
          let cx = 0;
          let cy = 0;
          for (let i = 0; i < 4; i++) (cx += w[i]! * q[2 * i]!), (cy += w[i]! * q[2 * i + 1]!);
          return [cx, cy];
        };
        let sampled = 0;
        for (let i = 1; i < 4096; i++) {
          const [x0, y0] = at((i - 1) * h);
          const [x1, y1] = at(i * h);
          const [x2, y2] = at((i + 1) * h);
          sampled = Math.max(sampled, Math.hypot(x0 - 2 * x1 + x2, y0 - 2 * y1 + y2) / (h * h));
        }
        expect(bound, `sharpness ${a}, ${b}`).toBeGreaterThanOrEqual(sampled * (1 - 1e-3) - 1e-6);
        if (a === 0 && b === 0) {
          const d2 = Math.max(
            Math.hypot(q[0]! - 2 * q[2]! + q[4]!, q[1]! - 2 * q[3]! + q[5]!),
            Math.hypot(q[2]! - 2 * q[4]! + q[6]!, q[3]! - 2 * q[5]! + q[7]!),
          );
          expect(bound).toBeCloseTo(d2, 12);
        }
      }
    }
  });

  // netLineBounds takes nets without a semisharp line by a shorter road (one root of the largest
  // squared second difference per direction, the pixel phantoms inline): it must give the
  // numbers of curveBound over the rows and columns and of the largest twist, bit for bit, for
  // smooth and infinitely sharp ends — and semisharp nets keep curveBound itself.
  test('the net bounds: curveBound over the rows and columns and the largest twist, bit for bit, whatever the sharpness', () => {
    let x = 11;
    const rnd = () => (x = (x * 1103515245 + 12345) >>> 0) / 2 ** 32;
    const out = new Float64Array(3);
    const line = new Float64Array(8);
    for (const sh of [
      [0, 0, 0, 0],
      [10, 0, 0, 0],
      [0, 10, 0, 10],
      [10, 10, 10, 10],
      [0, 0, 10, 0],
      [2.5, 0, 0, 0],
      [0, 0, 1.5, 10],
      [0.5, 3, 0, 0],
    ]) {
      for (let trial = 0; trial < 50; trial++) {
        const px = Float64Array.from({ length: 32 }, () => 1000 * rnd());
        projectedNetBounds(px, sh, out);
        let muu = 0;
        let mvv = 0;
        for (let r = 0; r < 4; r++) {
          for (let i = 0; i < 4; i++) (line[2 * i] = px[2 * (4 * r + i)]!), (line[2 * i + 1] = px[2 * (4 * r + i) + 1]!);
          muu = Math.max(muu, curveBound(line, sh[0]!, sh[1]!));
          for (let j = 0; j < 4; j++) (line[2 * j] = px[2 * (4 * j + r)]!), (line[2 * j + 1] = px[2 * (4 * j + r) + 1]!);
          mvv = Math.max(mvv, curveBound(line, sh[2]!, sh[3]!));
        }
        let muv = 0;
        for (let j = 0; j < 3; j++) {
          for (let i = 0; i < 3; i++) {
            const a = 2 * (4 * j + i);
            const tx = px[a + 10]! - px[a + 8]! - px[a + 2]! + px[a]!;
            const ty = px[a + 11]! - px[a + 9]! - px[a + 3]! + px[a + 1]!;
            muv = Math.max(muv, Math.sqrt(tx * tx + ty * ty));
          }
        }
        expect([...out], `sharpness ${sh}`).toEqual([muu, mvv, muv]);
      }
    }
  });

  // loadRingNet names a ring patch's points from a table made once (RING_NET_SLOTS): it must
  // name the slots ringSlotAround gives for ringPatchLattice's (a, b), for every corner, quadrant
  // off the EV, grid point, valence and sector.
  test('ringNetSlot: ringSlotAround of ringPatchLattice, every corner, quadrant, point, valence and sector', () => {
    const lattice = new Int32Array(32);
    let checked = 0;
    for (let n = 3; n <= 9; n++) {
      for (let i = 0; i < n; i++) {
        const im = (i + n - 1) % n;
        const ip = (i + 1) % n;
        const ip2 = (i + 2) % n;
        for (let k0 = 0; k0 < 4; k0++) {
          for (let q = 0; q < 4; q++) {
            // The quadrant at the EV is the next block's, never a patch of this one (ringLeafBound skips it).
            if (QUADRANT_CORNER[q] === k0) continue;
            ringPatchLattice(k0, q & 1, q >> 1, lattice);
            for (let g = 0; g < 16; g++) {
              const want = ringSlotAround(i, im, ip, ip2, lattice[2 * g]!, lattice[2 * g + 1]!);
              expect(ringNetSlot(k0, q & 1, q >> 1, g, i, im, ip, ip2), `n ${n} i ${i} k0 ${k0} q ${q} g ${g}`).toBe(want);
              checked++;
            }
          }
        }
      }
    }
    expect(checked).toBe(3 * 4 * 16 * 42);
  });

  // The factors read a side's length from the face that owns its edge alone (factorsFromBounds),
  // so boundFaces measures those lengths only: an owned side of a face in front of the eye has
  // its chord length, every other side 0 — quads, triangles and n-gons (a sub-face's sides 0 and
  // 3 are halves of two edges). The chords of a side's leaves join points of the projected edge
  // curve (to the perspective's difference, and at an extraordinary vertex the ring's last
  // sub-cell is estimated), so their sum lies about between the distance of the edge's projected
  // ends and the projected curve's length: within half and 1.5× of them here.
  test.each(
    mutationSample(
      ['models/suzanne.obj', 'opensubdiv/catmark_fan.obj', 'opensubdiv/catmark_smoothtris0.obj', 'opensubdiv/catmark_pyramid.obj'],
      ['opensubdiv/catmark_fan.obj'],
    ),
  )(
    '%s: side lengths measured where the face owns the edge, 0 elsewhere',
    (path) => {
      const s = setup(parseObj(readFileSync(shared(path), 'utf8')).cage);
      const cam = frameCamera(bounds(s.cage.positions).min, bounds(s.cage.positions).max, W, H);
      const vp = viewProjection(cam, W, H);
      const settings = { viewProjection: vp, eye: cam.eye, width: W, height: H, errorPx: 0.5 };
      const out = allocateFaceBounds(s.base);
      boundFaces(s.plan, s.base, s.layout, s.de, settings, 0, s.base.numFaces, out);
      const sample = new Float64Array(12);
      const pixel = (f: number, k: number, t: number): [number, number] => {
        const [p, u, v] = edgeSampleParam(s.plan, s.base, f, k, t);
        s.de.evaluate(p, u, v, sample);
        const [x, y, z] = [sample[0]!, sample[1]!, sample[2]!];
        const w = vp[3]! * x + vp[7]! * y + vp[11]! * z + vp[15]!;
        return [
          ((vp[0]! * x + vp[4]! * y + vp[8]! * z + vp[12]!) / w) * 0.5 * W,
          ((vp[1]! * x + vp[5]! * y + vp[9]! * z + vp[13]!) / w) * 0.5 * H,
        ];
      };
      let owned = 0;
      for (let f = 0; f < s.base.numFaces; f++) {
        if (!s.layout.faceUsed[f] || out.faceFlags[f]! & 1) continue;
        const o = s.base.faceOffsets[f]!;
        for (let k = 0; k < s.base.faceOffsets[f + 1]! - o; k++) {
          const len = out.sideLength[o + k]!;
          if (s.layout.edgeOwner[s.base.faceEdges[o + k]!] !== f) {
            expect(len, `${path} face ${f} side ${k}`).toBe(0);
            continue;
          }
          owned++;
          const [x0, y0] = pixel(f, k, 0);
          const [x1, y1] = pixel(f, k, 1);
          let arc = 0;
          for (let i = 0, [xa, ya] = [x0, y0]; i < 64; i++) {
            const [xb, yb] = pixel(f, k, (i + 1) / 64);
            arc += Math.hypot(xb - xa, yb - ya);
            [xa, ya] = [xb, yb];
          }
          expect(len, `${path} face ${f} side ${k}`).toBeGreaterThanOrEqual(0.5 * Math.hypot(x1 - x0, y1 - y0));
          expect(len, `${path} face ${f} side ${k}`).toBeLessThanOrEqual(1.5 * arc + 1e-9);
        }
      }
      expect(owned).toBeGreaterThan(4);
    },
    120_000,
  );
});
