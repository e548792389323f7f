/**
 * The error measures of src/tess/error.ts held to exact values: `domainTriangles` lists the
 * (ptex, u, v) of every triangle the tessellators write (their corners' limit points, to
 * rounding), and `screenError` / `meshScreenError` give hand-computed pixels on a surface and
 * a projection simple enough to do by hand (S(u, v) = (u, v + u², 0), image = the xy plane),
 * with their skips (failed evaluations, points off screen or behind the eye), the per-vertex
 * corner count, Gauss-Newton for corners recorded elsewhere, and unlocated triangles.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { cubeCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { buildPlan } from '../../src/plan/plan.js';
import { type AdaptiveFactors, tessellateAdaptive } from '../../src/tess/adaptive.js';
import {
  type LocatedMesh,
  type SurfaceEvaluator,
  domainTriangles,
  locatedTessellation,
  meshScreenError,
  screenError,
} from '../../src/tess/error.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';

function setup(cage: Cage) {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  return { plan, base, ev: new LimitEvaluator(plan, cage.positions) };
}

/** Factors from a fixed sequence: edges 1..7 (even on a non-quad's edges), faces 2..6, face `culled` 0. */
function factors(s: ReturnType<typeof setup>, culled: number): AdaptiveFactors {
  const { base } = s;
  let x = 12345;
  const next = (n: number) => ((x = (x * 1103515245 + 12345) >>> 0) >>> 8) % n;
  const edge = new Uint32Array(base.numEdges);
  const even = new Uint8Array(base.numEdges);
  for (let f = 0; f < base.numFaces; f++) {
    const n = base.faceOffsets[f + 1]! - base.faceOffsets[f]!;
    for (let k = base.faceOffsets[f]!; k < base.faceOffsets[f + 1]!; k++) if (n !== 4) even[base.faceEdges[k]!] = 1;
  }
  for (let e = 0; e < base.numEdges; e++) edge[e] = even[e] ? 2 * (1 + next(3)) : 1 + next(7);
  const face = new Uint32Array(base.numFaces);
  for (let f = 0; f < base.numFaces; f++) face[f] = f === culled ? 0 : 2 + next(5);
  return { edge, face };
}

/** Largest distance between each written triangle corner and the limit point of its listed (ptex, u, v). */
function worstCorner(s: ReturnType<typeof setup>, t: { positions: Float64Array; triangles: Uint32Array }, dt: Float64Array): number {
  expect(dt.length).toBe(3 * t.triangles.length);
  const out = new Float64Array(12);
  let worst = 0;
  for (let c = 0; c < t.triangles.length; c++) {
    expect(s.ev.evaluate(dt[3 * c]!, dt[3 * c + 1]!, dt[3 * c + 2]!, out)).toBe(true);
    const x = t.triangles[c]!;
    for (let q = 0; q < 3; q++) worst = Math.max(worst, Math.abs(t.positions[3 * x + q]! - out[q]!));
  }
  return worst;
}

describe('domainTriangles: the (ptex, u, v) of every written triangle, in output order', () => {
  const cube = { ...cubeCage(), holes: Uint32Array.of(2) };
  const cases = [
    ['the cube with a hole', cube],
    ['the pyramid (triangles)', pyramidCage()],
    ['a torus', torusCage(4, 3)],
  ] as const;
  it.each(cases)('%s, uniform K = 2 and 4', (_name, cage) => {
    const s = setup(cage);
    for (const K of [2, 4]) {
      const t = tessellateUniform(s.plan, s.base, s.ev, K);
      expect(worstCorner(s, t, domainTriangles(s.plan, s.base, { segments: K }))).toBeLessThan(1e-12);
    }
  });
  it.each(cases)('%s, adaptive, face 1 culled', (_name, cage) => {
    const s = setup(cage);
    const F = factors(s, 1);
    const t = tessellateAdaptive(s.plan, s.base, s.ev, F);
    expect(worstCorner(s, t, domainTriangles(s.plan, s.base, { factors: F }))).toBeLessThan(1e-12);
  });
  it('adaptive: one quad of the cube at m = 3 with sides 1, 2, 3, 5 lists its 2·(m−2)² + Σ sides + 4(m−2) triangles', () => {
    const s = setup(cubeCage());
    const F = factors(s, -1);
    const o = s.base.faceOffsets[0]!;
    [1, 2, 3, 5].forEach((k, i) => (F.edge[s.base.faceEdges[o + i]!] = k));
    F.face[0] = 3;
    for (let f = 1; f < 6; f++) F.face[f] = 0;
    const dt = domainTriangles(s.plan, s.base, { factors: F });
    expect(dt.length / 9).toBe(2 + 11 + 4);
    // The interior's first cell comes first: (1/3, 1/3), (2/3, 1/3), (2/3, 2/3).
    expect(Array.from(dt.subarray(0, 9))).toEqual([0, 1 / 3, 1 / 3, 0, 2 / 3, 1 / 3, 0, 2 / 3, 2 / 3]);
  });
});

/** S(u, v) = (u, v + u², 0) with its derivatives; ptex `bad` fails. */
function surface(bad = -1): SurfaceEvaluator {
  return {
    evaluate(p, u, v, out) {
      if (p === bad) return false;
      out.fill(0);
      out[0] = u;
      out[1] = v + u * u;
      out[3] = 1;
      out[4] = 2 * u;
      out[7] = 1;
      return true;
    },
  };
}
/** Clip space = world / 4 (w = 1), 8 × 8 pixels: a world point (x, y) is pixel (x + 4, 4 − y). */
const FLAT = { viewProjection: [0.25, 0, 0, 0, 0, 0.25, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], width: 8, height: 8 };

describe('screenError: the limit surface against the triangle at its centroid and edge midpoints', () => {
  // Corners (0,0), (1,0), (0,1) of ptex 0. At barycentric (a, b, c) the triangle is at y = b + c,
  // the surface at y = c + b²: the error is b − b², in pixels here.
  const tri = [0, 0, 0, 0, 1, 0, 0, 0, 1];
  it('one triangle: max 1/4 (the midpoints with b = 1/2), mean (2/9 + 1/4 + 1/4 + 0) / 4', () => {
    const e = screenError(surface(), Float64Array.from(tri), FLAT);
    expect(e.samples).toBe(4);
    expect(e.max).toBeCloseTo(0.25, 15);
    expect(e.mean).toBeCloseTo((2 / 9 + 0.5) / 4, 15);
  });
  it('a triangle whose corner does not evaluate is skipped; no samples, mean 0', () => {
    const e = screenError(surface(3), Float64Array.from([...tri, 3, 0, 0, 3, 1, 0, 3, 0, 1]), FLAT);
    expect(e.samples).toBe(4);
    expect(screenError(surface(0), Float64Array.from(tri), FLAT)).toEqual({ max: 0, mean: 0, samples: 0 });
  });
  it('samples behind the eye or outside the image (10 % margin) are skipped', () => {
    // Clip x = x/4 + s at the sites' u (and the line's x) 1/3, 1/2, 1/2, 0; clip y = y/4 + t at the
    // line's y 2/3, 1/2, 1 (the largest), 1/2.
    const shifted = (s: number, t: number) => ({ ...FLAT, viewProjection: [0.25, 0, 0, 0, 0, 0.25, 0, 0, 0, 0, 1, 0, s, t, 0, 1] });
    const samples = (s: number, t: number) => screenError(surface(), Float64Array.from(tri), shifted(s, t)).samples;
    expect(samples(0.95, 0)).toBe(4); // x ≤ 1.075
    expect(samples(1, 0)).toBe(2); // the two at u = 1/2: 1.125
    expect(samples(-1.12, 0)).toBe(3); // the one at u = 0: −1.12
    expect(samples(0, 0.9)).toBe(3); // the line at y = 1: 1.15
    expect(samples(0, -1.12)).toBe(4); // the surface's lowest y is 1/4 (b = 1/2, c = 0): −1.0575
    expect(samples(0, -1.2)).toBe(3); // … −1.1375, and the line's there (1/2) −1.075: that site leaves
    // w = 0 (≤ 1e-9): behind the eye.
    const behind = { ...FLAT, viewProjection: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0] };
    expect(screenError(surface(), Float64Array.from(tri), behind).samples).toBe(0);
  });
  it('a general projection: the same as projecting each point by hand', () => {
    const M = [0.9, 0.1, 0.05, 0.2, -0.2, 1.1, 0.1, 0.3, 0.3, -0.1, 1.2, 0.1, 0.05, -0.1, 0.2, 1.4];
    const o = { viewProjection: M, width: 640, height: 480 };
    const px = (x: number, y: number, z: number) => {
      const w = M[3]! * x + M[7]! * y + M[11]! * z + M[15]!;
      return [
        ((M[0]! * x + M[4]! * y + M[8]! * z + M[12]!) / w) * 320 + 320,
        240 - ((M[1]! * x + M[5]! * y + M[9]! * z + M[13]!) / w) * 240,
      ];
    };
    const S = (u: number, v: number) => [u, v + u * u, 0] as const;
    const sites = [
      [1 / 3, 1 / 3, 1 / 3],
      [0.5, 0.5, 0],
      [0, 0.5, 0.5],
      [0.5, 0, 0.5],
    ];
    const d = sites.map(([, b, c]) => {
      const [p, q] = [px(...S(b!, c!)), px(b!, b! + c!, 0)];
      return Math.hypot(p[0]! - q[0]!, p[1]! - q[1]!);
    });
    const e = screenError(surface(), Float64Array.from(tri), o);
    expect(e.samples).toBe(4);
    expect(e.max).toBeCloseTo(Math.max(...d), 10);
    expect(e.mean).toBeCloseTo(d.reduce((x, y) => x + y) / 4, 10);
  });
});

describe('meshScreenError: written triangles against the reference surface at ten sites', () => {
  /** Vertices at S(u, v) of ptex 0, recorded there (or −1: not recorded). */
  const mesh = (uvs: number[][], triangles: number[], recorded = uvs.map(() => 0)): LocatedMesh => ({
    positions: Float64Array.from(uvs.flatMap(([u, v]) => [u!, v! + u! * u!, 0])),
    triangles: Uint32Array.from(triangles),
    ptex: Int32Array.from(recorded),
    uv: Float64Array.from(uvs.flat()),
  });
  // Error b − b² at (a, b, c): corners 0; midpoints 1/4, 1/4, 0; centroid 2/9; (4,1,1)/6 sites 5/36, 2/9, 5/36.
  const ONE = 0.25 + 0.25 + 2 / 9 + 5 / 36 + 2 / 9 + 5 / 36;
  it('one triangle: ten samples, max 1/4 at the first midpoint, mean (sum of the ten) / 10', () => {
    const e = meshScreenError(
      surface(),
      mesh(
        [
          [0, 0],
          [1, 0],
          [0, 1],
        ],
        [0, 1, 2],
      ),
      FLAT,
    );
    expect(e.samples).toBe(10);
    expect(e.unlocated).toBe(0);
    expect(e.worst).toBe(0);
    expect(e.max).toBeCloseTo(0.25, 15);
    expect(e.mean).toBeCloseTo(ONE / 10, 15);
  });
  it('a second triangle sharing two corners measures only its new corner; worst names the worse triangle', () => {
    // Triangle 1: (1,0), (1,1), (0,1): at (a, b, c) u = a + b, and the error is u − u².
    const m = mesh(
      [
        [0, 0],
        [1, 0],
        [0, 1],
        [1, 1],
      ],
      [0, 1, 2, 1, 3, 2],
    );
    const e = meshScreenError(surface(), m, FLAT);
    expect(e.samples).toBe(10 + 7 + 1);
    expect(e.unlocated).toBe(0);
    // Its sites: midpoints 0, 1/4, 1/4; centroid 2/9; (4,1,1)/6: 5/36, 5/36, 2/9 — triangle 0's sum.
    expect(e.max).toBeCloseTo(0.25, 15);
    expect(e.mean).toBeCloseTo((2 * ONE) / 18, 15);
    expect(e.worst).toBe(0);
  });
  it('a corner recorded on no face is found on the others’ face by Gauss-Newton', () => {
    const recorded = meshScreenError(
      surface(),
      mesh(
        [
          [0, 0],
          [0.7, 0.1],
          [0.2, 0.9],
        ],
        [0, 1, 2],
      ),
      FLAT,
    );
    const found = meshScreenError(
      surface(),
      mesh(
        [
          [0, 0],
          [0.7, 0.1],
          [0.2, 0.9],
        ],
        [0, 1, 2],
        [0, -1, 0],
      ),
      FLAT,
    );
    expect(found.samples).toBe(10);
    expect(found.max).toBeCloseTo(recorded.max, 9);
    expect(found.mean).toBeCloseTo(recorded.mean, 9);
    // Two corners unrecorded: found from the one left.
    const two = meshScreenError(
      surface(),
      mesh(
        [
          [0, 0],
          [0.7, 0.1],
          [0.2, 0.9],
        ],
        [0, 1, 2],
        [-1, -1, 0],
      ),
      FLAT,
    );
    expect(two.max).toBeCloseTo(recorded.max, 9);
  });
  it('a triangle with no recorded corner is unlocated; one whose face fails is skipped', () => {
    const e = meshScreenError(
      surface(),
      mesh(
        [
          [0, 0],
          [1, 0],
          [0, 1],
        ],
        [0, 1, 2],
        [-1, -1, -1],
      ),
      FLAT,
    );
    expect([e.unlocated, e.samples, e.max, e.mean, e.worst]).toEqual([1, 0, 0, 0, -1]);
    const failed = meshScreenError(
      surface(0),
      mesh(
        [
          [0, 0],
          [1, 0],
          [0, 1],
        ],
        [0, 1, 2],
      ),
      FLAT,
    );
    expect([failed.unlocated, failed.samples]).toEqual([0, 0]);
  });
  it('a written vertex off the surface: its corner sample is the distance', () => {
    const m = mesh(
      [
        [0, 0],
        [1, 0],
        [0, 1],
      ],
      [0, 1, 2],
    );
    m.positions[7] += 0.5; // vertex 2 (0, 1) moved up by 0.5, still recorded at (0, 1)
    const e = meshScreenError(surface(), m, FLAT);
    expect(e.max).toBeCloseTo(0.5, 15);
  });
});

/** S(u, v) = (u + v², v + u², u·v): off every triangle in x, y and z, with its derivatives. */
const CURVED: SurfaceEvaluator = {
  evaluate(_p, u, v, out) {
    out.fill(0);
    out.set([u + v * v, v + u * u, u * v, 1, 2 * u, v, 2 * v, 1, u]);
    return true;
  },
};
const curved = (u: number, v: number) => [u + v * v, v + u * u, u * v] as const;
/** A projection with every term set (w varies with x, y and z), 640 × 480 pixels. */
const GENERAL = {
  viewProjection: [0.9, 0.1, 0.05, 0.2, -0.2, 1.1, 0.1, 0.3, 0.3, -0.1, 1.2, 0.1, 0.05, -0.1, 0.2, 1.4],
  width: 640,
  height: 480,
};
/** Pixel of a world point under GENERAL, by hand. */
function generalPixel(x: number, y: number, z: number): [number, number] {
  const M = GENERAL.viewProjection;
  const w = M[3]! * x + M[7]! * y + M[11]! * z + M[15]!;
  return [((M[0]! * x + M[4]! * y + M[8]! * z + M[12]!) / w) * 320 + 320, 240 - ((M[1]! * x + M[5]! * y + M[9]! * z + M[13]!) / w) * 240];
}
/** Distance in pixels between S at barycentric (a, b, c) of the (u, v) triangle and the chord's point there. */
function siteError(uv: number[][], [a, b, c]: readonly number[]): number {
  const u = a! * uv[0]![0]! + b! * uv[1]![0]! + c! * uv[2]![0]!;
  const v = a! * uv[0]![1]! + b! * uv[1]![1]! + c! * uv[2]![1]!;
  const corners = uv.map(([cu, cv]) => curved(cu!, cv!));
  const chord = [0, 1, 2].map((q) => a! * corners[0]![q]! + b! * corners[1]![q]! + c! * corners[2]![q]!);
  const p = generalPixel(...curved(u, v));
  const l = generalPixel(chord[0]!, chord[1]!, chord[2]!);
  return Math.hypot(p[0] - l[0], p[1] - l[1]);
}

describe('errors off the plane, under a general projection', () => {
  const uv = [
    [0.1, 0.2],
    [0.9, 0.3],
    [0.4, 0.8],
  ];
  const triangle = Float64Array.from(uv.flatMap(([u, v]) => [0, u!, v!]));
  it('screenError: the four sites, projected by hand', () => {
    const d = [
      [1 / 3, 1 / 3, 1 / 3],
      [0.5, 0.5, 0],
      [0, 0.5, 0.5],
      [0.5, 0, 0.5],
    ].map((site) => siteError(uv, site));
    const e = screenError(CURVED, triangle, GENERAL);
    expect(e.samples).toBe(4);
    expect(e.max).toBeCloseTo(Math.max(...d), 9);
    expect(e.mean).toBeCloseTo(d.reduce((x, y) => x + y) / 4, 9);
    expect(Math.min(...d)).toBeGreaterThan(0.5); // every site is off in pixels, not only in y
  });
  it('meshScreenError: the ten sites, projected by hand, and one unrecorded corner found by Gauss-Newton', () => {
    const sites = [
      [1, 0, 0],
      [0, 1, 0],
      [0, 0, 1],
      [0.5, 0.5, 0],
      [0, 0.5, 0.5],
      [0.5, 0, 0.5],
      [1 / 3, 1 / 3, 1 / 3],
      [4 / 6, 1 / 6, 1 / 6],
      [1 / 6, 4 / 6, 1 / 6],
      [1 / 6, 1 / 6, 4 / 6],
    ];
    const d = sites.map((site) => siteError(uv, site));
    const located = (recorded: number[]): LocatedMesh => ({
      positions: Float64Array.from(uv.flatMap(([u, v]) => curved(u!, v!))),
      triangles: Uint32Array.of(0, 1, 2),
      ptex: Int32Array.from(recorded),
      uv: Float64Array.from(uv.flat()),
    });
    for (const recorded of [
      [0, 0, 0],
      [0, -1, 0],
    ]) {
      const e = meshScreenError(CURVED, located(recorded), GENERAL);
      expect(e.samples).toBe(10);
      expect(e.max).toBeCloseTo(Math.max(...d), 7);
      expect(e.mean).toBeCloseTo(d.reduce((x, y) => x + y) / 10, 7);
    }
    // A corner written off the surface along its normal, unrecorded: Gauss-Newton finds the
    // foot of that normal (its nearest point), so the measure is the recorded one's.
    const [u1, v1] = uv[1]!;
    const su = [1, 2 * u1!, v1!];
    const sv = [2 * v1!, 1, u1!];
    const n = [su[1]! * sv[2]! - su[2]! * sv[1]!, su[2]! * sv[0]! - su[0]! * sv[2]!, su[0]! * sv[1]! - su[1]! * sv[0]!];
    const len = Math.hypot(n[0]!, n[1]!, n[2]!);
    const lifted = (recorded: number[]) => {
      const m = located(recorded);
      for (let q = 0; q < 3; q++) m.positions[3 + q] += (0.01 * n[q]!) / len;
      return m;
    };
    const want = meshScreenError(CURVED, lifted([0, 0, 0]), GENERAL);
    const found = meshScreenError(CURVED, lifted([0, -1, 0]), GENERAL);
    expect(Math.abs(want.mean - d.reduce((x, y) => x + y) / 10)).toBeGreaterThan(0.03); // the lift shows (0.061 px)
    expect(found.max).toBeCloseTo(want.max, 7);
    expect(found.mean).toBeCloseTo(want.mean, 7);
    // A corner written off the surface by (0.01, −0.02, 0.03): its sample is that offset projected.
    const m = located([0, 0, 0]);
    m.positions.set([m.positions[3]! + 0.01, m.positions[4]! - 0.02, m.positions[5]! + 0.03], 3);
    const off = generalPixel(m.positions[3]!, m.positions[4]!, m.positions[5]!);
    const on = generalPixel(...curved(0.9, 0.3));
    expect(meshScreenError(CURVED, m, GENERAL).max).toBeGreaterThanOrEqual(Math.hypot(off[0] - on[0], off[1] - on[1]) - 1e-9);
  });
  it('meshScreenError skips what leaves the image (10 % margin) or lies behind the eye', () => {
    // FLAT shifted: clip x = x/4 + s, y = y/4 + t, w = 1. The flat triangle (0,0), (1,0), (0,1) of S(u, v) = (u, v + u², 0):
    // its ten sites' surface points have x = u ∈ {0, 1, 1/2, 1/3, 2/3, 1/6}, y ≤ 1.
    const tri: LocatedMesh = {
      positions: Float64Array.from([0, 0, 0, 1, 1, 0, 0, 1, 0]),
      triangles: Uint32Array.of(0, 1, 2),
      ptex: Int32Array.of(0, 0, 0),
      uv: Float64Array.of(0, 0, 1, 0, 0, 1),
    };
    const shifted = (s: number, t: number) => ({ ...FLAT, viewProjection: [0.25, 0, 0, 0, 0, 0.25, 0, 0, 0, 0, 1, 0, s, t, 0, 1] });
    const samples = (s: number, t: number) => meshScreenError(surface(), tri, shifted(s, t)).samples;
    expect(samples(0, 0)).toBe(10);
    expect(samples(0.85, 0)).toBe(10); // x/4 + 0.85 ≤ 1.1
    // Both points of a site have x = b (the site's second barycentric): clip x = b/4 + s.
    expect(samples(0.9, 0)).toBe(9); // b > 0.8: corner 1
    expect(samples(0.95, 0)).toBe(8); // b > 0.6: corner 1 and (1/6, 4/6, 1/6)
    expect(samples(1, 0)).toBe(6); // b > 0.4: also the midpoints (½, ½, 0) and (0, ½, ½)
    expect(samples(-1.12, 0)).toBe(7); // b < 0.08: corners 0 and 2, the midpoint (½, 0, ½)
    // y: the surface's c + b², the chord's b + c, largest (1) at corners 1 and 2 and the chord of (0, ½, ½).
    expect(samples(0, 0.84)).toBe(10);
    expect(samples(0, 0.86)).toBe(7);
    expect(meshScreenError(surface(), tri, { ...FLAT, viewProjection: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0] }).samples).toBe(0);
  });
});

describe('locatedTessellation and meshScreenError on a written mesh', () => {
  // Every site projected by hand: clip = 0.3·world + (0, 0, 0, 1 + 0.05 z), 200 × 200 pixels.
  const CAMERA = { viewProjection: [0.3, 0, 0, 0, 0, 0.3, 0, 0, 0, 0, 0.3, 0.05, 0, 0, 0, 1], width: 200, height: 200 };
  const project = (p: ArrayLike<number>): [number, number] => {
    const w = 1 + 0.05 * p[2]!;
    return [((0.3 * p[0]!) / w) * 100 + 100, 100 - ((0.3 * p[1]!) / w) * 100];
  };
  const SITES = [
    [0.5, 0.5, 0],
    [0, 0.5, 0.5],
    [0.5, 0, 0.5],
    [1 / 3, 1 / 3, 1 / 3],
    [4 / 6, 1 / 6, 1 / 6],
    [1 / 6, 4 / 6, 1 / 6],
    [1 / 6, 1 / 6, 4 / 6],
  ];
  // A strip of three quads, bent: its shared edges run across the strip, so every triangle has a
  // corner that only its own face evaluates (the face meshScreenError locates it in). The cube
  // at K = 2: in the corner cell at a cube corner all three corners lie on ptex edges that other
  // faces wrote last, so no corner names the triangle's face; the faces around the corners do.
  const strip = makeCage(
    [0, 0, 0, 1, 0, 0.4, 2, 0, -0.3, 3, 0, 0.2, 0, 1, 0.3, 1, 1, -0.2, 2, 1, 0.5, 3, 1, 0],
    [
      [0, 1, 5, 4],
      [1, 2, 6, 5],
      [2, 3, 7, 6],
    ],
  );
  const cases = [
    ['a bent strip, uniform K = 2', strip, () => ({ segments: 2 }) as const],
    ['a bent strip, uniform K = 3', strip, () => ({ segments: 3 }) as const],
    ['the cube, uniform K = 2 (corner cells: no corner recorded on its own face)', cubeCage(), () => ({ segments: 2 }) as const],
    [
      'a bent strip, adaptive',
      strip,
      (s: ReturnType<typeof setup>) =>
        ({
          factors: { edge: Uint32Array.from({ length: s.base.numEdges }, (_, e) => 1 + (e % 4)), face: Uint32Array.of(3, 4, 5) },
        }) as const,
    ],
  ] as const;
  it.each(cases)('%s: each vertex where it was evaluated; the error at the seven inner sites, each corner once', (_name, cage, mode) => {
    const s = setup(cage);
    const m = mode(s);
    const run = (ev: SurfaceEvaluator) =>
      'segments' in m
        ? tessellateUniform(s.plan, s.base, ev as LimitEvaluator, m.segments)
        : tessellateAdaptive(s.plan, s.base, ev as LimitEvaluator, m.factors);
    const { tess, mesh } = locatedTessellation(s.ev, run);
    const direct = run(s.ev);
    expect(tess.positions).toEqual(direct.positions);
    expect(mesh.triangles).toBe(tess.triangles);
    expect(mesh.positions).toBe(tess.positions);
    const out = new Float64Array(12);
    const n = tess.positions.length / 3;
    expect(mesh.ptex.length).toBe(n);
    expect(mesh.uv.length).toBe(2 * n);
    for (let i = 0; i < n; i++) {
      expect(mesh.ptex[i]).toBeGreaterThanOrEqual(0);
      expect(s.ev.evaluate(mesh.ptex[i]!, mesh.uv[2 * i]!, mesh.uv[2 * i + 1]!, out)).toBe(true);
      expect(Array.from(out.subarray(0, 3))).toEqual(Array.from(tess.positions.subarray(3 * i, 3 * i + 3)));
    }
    // The reference, from each triangle's own domain (domainTriangles, checked above against the
    // written corners): the seven inner sites, and a zero per (vertex, ptex face) for the corners.
    const dt = domainTriangles(s.plan, s.base, m);
    const T = tess.triangles;
    const P = tess.positions;
    let max = 0;
    let sum = 0;
    let count = 0;
    const worstOf = new Float64Array(T.length / 3);
    const corners = new Set<string>();
    for (let t = 0; t < T.length / 3; t++) {
      const p = dt[9 * t]!;
      for (let k = 0; k < 3; k++) corners.add(`${T[3 * t + k]}/${p}`);
      for (const [a, b, c] of SITES) {
        const u = a! * dt[9 * t + 1]! + b! * dt[9 * t + 4]! + c! * dt[9 * t + 7]!;
        const v = a! * dt[9 * t + 2]! + b! * dt[9 * t + 5]! + c! * dt[9 * t + 8]!;
        expect(s.ev.evaluate(p, u, v, out)).toBe(true);
        const chord = [0, 1, 2].map((q) => a! * P[3 * T[3 * t]! + q]! + b! * P[3 * T[3 * t + 1]! + q]! + c! * P[3 * T[3 * t + 2]! + q]!);
        const [x0, y0] = project(out);
        const [x1, y1] = project(chord);
        const d = Math.hypot(x0 - x1, y0 - y1);
        worstOf[t] = Math.max(worstOf[t]!, d);
        max = Math.max(max, d);
        sum += d;
        count++;
      }
    }
    const e = meshScreenError(s.ev, mesh, CAMERA);
    expect(e.unlocated).toBe(0);
    expect(e.samples).toBe(count + corners.size);
    expect(e.max).toBeCloseTo(max, 9);
    expect(e.mean).toBeCloseTo(sum / e.samples, 9);
    // The worst triangle: one whose own error is the largest (the cube's symmetric ones tie to rounding).
    expect(worstOf[e.worst]).toBeCloseTo(max, 9);
    expect(max).toBeGreaterThan(0.1);
  });
  it('a written vertex the evaluator never returned keeps ptex −1', () => {
    const s = setup(strip);
    const { mesh } = locatedTessellation(s.ev, (r) => {
      const t = tessellateUniform(s.plan, s.base, r as LimitEvaluator, 1);
      return { positions: Float64Array.from([...t.positions, 9, 9, 9]), triangles: t.triangles };
    });
    const n = mesh.positions.length / 3;
    expect(n).toBe(9);
    expect(mesh.ptex[n - 1]).toBe(-1);
    expect(Array.from(mesh.uv.subarray(2 * n - 2))).toEqual([0, 0]);
    expect(Array.from(mesh.ptex.subarray(0, n - 1)).every((p) => p >= 0)).toBe(true);
  });
});
