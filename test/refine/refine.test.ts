/**
 * Uniform refinement (src/refine/): topology of refined levels, positions computed by hand,
 * sharpness decay, holes, options and limits, and the refined level written back as a cage.
 */
import { describe, expect, it } from 'vitest';
import { creasedCubeCage, cubeCage, gridCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { interpolateLevel } from '../../src/refine/interpolate.js';
import { buildUVCage, refineUV } from '../../src/refine/faceVarying.js';
import { refinedCage } from '../../src/refine/output.js';
import { MAX_UNIFORM_LEVEL, refineUniform, surfaceFaces } from '../../src/refine/uniform.js';
import { Rule } from '../../src/rules/crease.js';
import { findEdge } from '../../src/topology/build.js';
import { type Level, edgeFaceCount, vertexFaceCount, vertexValence } from '../../src/topology/level.js';
import { expectConsistent, thrown } from '../helpers.js';

const pos = (P: Float64Array, v: number) => [P[3 * v]!, P[3 * v + 1]!, P[3 * v + 2]!];
const maxDiff = (a: Float64Array, b: Float64Array) => {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]! - b[i]!));
  return m;
};
const expectPoint = (p: number[], q: number[]) => {
  for (let c = 0; c < 3; c++) expect(p[c]).toBeCloseTo(q[c]!, 15);
};
const withCrease = (c: Cage, pairs: number[], sharpness: number[]): Cage => {
  c.creaseVertices = Uint32Array.from(pairs);
  c.creaseSharpness = Float32Array.from(sharpness);
  return c;
};
/** Vertices of a level touching an edge for which `pick(e)` holds. */
const verticesOfEdges = (l: Level, pick: (e: number) => boolean) => {
  const out = new Set<number>();
  for (let e = 0; e < l.numEdges; e++) if (pick(e)) out.add(l.edgeVertices[2 * e]!).add(l.edgeVertices[2 * e + 1]!);
  return [...out];
};

describe('cube, level 1, by hand', () => {
  const r = refineUniform(cubeCage(), 1);
  const L0 = r.levels[0]!;
  const P = r.positions[1]!;
  const nV = 8;
  const nF = 6;

  it('has V + F + E vertices, one quad per corner, corners + 2E edges', () => {
    const l = r.levels[1]!;
    expect([l.numVertices, l.numFaces, l.numEdges]).toEqual([8 + 6 + 12, 24, 24 + 24]);
    expect(P.length).toBe(3 * 26);
  });

  it('face points are the face centres', () => {
    expectPoint(pos(P, nV + 0), [0, 0, -0.5]); // face 0 (0 3 2 1), the bottom
    expectPoint(pos(P, nV + 1), [0, 0, 0.5]);
    expectPoint(pos(P, nV + 2), [0, -0.5, 0]);
  });

  it('edge points: ¼ of the two ends + ¼ of the two face points', () => {
    // Edge (−½,−½,−½)–(½,−½,−½) lies on faces 0 (centre (0,0,−½)) and 2 (centre (0,−½,0)):
    // ¼·(0,−1,−1) + ¼·(0,−½,−½) = (0, −0.375, −0.375).
    const e = findEdge(L0, 0, 1);
    expectPoint(pos(P, nV + nF + e), [0, -0.375, -0.375]);
  });

  it('vertex points: (n−2)/n·v + 1/n²·(Σ edge ends + Σ face points), n = 3', () => {
    // v = (−½,−½,−½); edge ends (½,−½,−½), (−½,½,−½), (−½,−½,½) sum to (−½,−½,−½); face
    // points (0,0,−½), (0,−½,0), (−½,0,0) sum to (−½,−½,−½). So
    // ⅓·(−½) + (1/9)·(−1) = −1/6 − 1/9 = −5/18 in each coordinate.
    expectPoint(pos(P, 0), [-5 / 18, -5 / 18, -5 / 18]);
    expectPoint(pos(P, 6), [5 / 18, 5 / 18, 5 / 18]);
  });

  it('the original vertices keep their indices, face points follow, then edge points', () => {
    // Child face 0 of face 0 (0 3 2 1) is (0, edge point of 0–3, face point, edge point of 1–0).
    const l = r.levels[1]!;
    expect(Array.from(l.faceVertices.subarray(0, 4))).toEqual([0, nV + nF + findEdge(L0, 0, 3), nV + 0, nV + nF + findEdge(L0, 1, 0)]);
  });
});

describe('refined topology', () => {
  it('counts follow V′ = V + F + E, F′ = Σ corners, E′ = Σ corners + 2E (pyramid, mixed faces)', () => {
    const r = refineUniform(pyramidCage(), 3);
    const counts = r.levels.map((l) => [l.numVertices, l.numFaces, l.numEdges]);
    expect(counts).toEqual([
      [5, 5, 8],
      [18, 16, 32],
      [66, 64, 128],
      [258, 256, 512],
    ]);
    for (const l of r.levels.slice(1)) expect(l.faceOffsets[l.numFaces]).toBe(4 * l.numFaces); // all quads
  });

  it.each([
    ['cube', 2, cubeCage],
    ['torus', 0, () => torusCage(4, 3)],
    ['pyramid', 2, pyramidCage],
    ['creased cube', 2, () => creasedCubeCage()],
  ] as const)('%s stays a closed manifold at every level (Euler characteristic %i)', (_, chi, make) => {
    const r = refineUniform(make(), 3);
    for (const l of r.levels) {
      expectConsistent(l);
      expect(l.numVertices - l.numEdges + l.numFaces).toBe(chi);
      for (let e = 0; e < l.numEdges; e++) if (edgeFaceCount(l, e) !== 2) expect.fail(`edge ${e}: ${edgeFaceCount(l, e)} faces`);
      for (let v = 0; v < l.numVertices; v++) {
        if (vertexValence(l, v) !== vertexFaceCount(l, v)) expect.fail(`vertex ${v}: valence ≠ faces`);
      }
      expect(l.edgeNonManifold.every((x) => x === 0) && l.vertexNonManifold.every((x) => x === 0)).toBe(true);
    }
  });

  it('an open grid keeps one boundary loop whose length doubles per level', () => {
    const r = refineUniform(gridCage(2), 3);
    r.levels.forEach((l, k) => {
      expectConsistent(l);
      let boundary = 0;
      for (let e = 0; e < l.numEdges; e++) if (edgeFaceCount(l, e) === 1) boundary++;
      expect(boundary).toBe(8 * 2 ** k);
      // Boundary edges stay infinitely sharp, interior ones smooth.
      for (let e = 0; e < l.numEdges; e++) expect(l.edgeSharpness[e]).toBe(edgeFaceCount(l, e) === 1 ? 10 : 0);
    });
  });

  it('a non-manifold edge stays tagged: its halves are non-manifold and infinitely sharp', () => {
    const P = Array.from({ length: 24 }, (_, i) => (i * 7) % 5);
    const r = refineUniform(
      makeCage(P, [
        [0, 1, 2, 3],
        [1, 0, 4, 5],
        [1, 0, 6, 7],
      ]),
      2,
    );
    for (const l of r.levels.slice(1)) {
      expectConsistent(l);
      const nm = Array.from(l.edgeNonManifold).flatMap((x, e) => (x ? [e] : []));
      expect(nm.length).toBe(l === r.levels[1] ? 2 : 4);
      for (const e of nm) {
        expect(edgeFaceCount(l, e)).toBe(3);
        expect(l.edgeSharpness[e]).toBe(10);
      }
    }
    // Its two end vertices are infinitely sharp corners and do not move.
    expect(pos(r.positions[2]!, 0)).toEqual(pos(r.positions[0]!, 0));
    expect(pos(r.positions[2]!, 1)).toEqual(pos(r.positions[0]!, 1));
  });
});

describe('boundaries', () => {
  it('edge-only: a grid corner is cut by the crease rule, ¾·v + ⅛·(both boundary neighbours)', () => {
    const r = refineUniform(gridCage(4), 1);
    // (−½,0,−½) with neighbours (−¼,0,−½) and (−½,0,−¼): ¾·(−½) + ⅛·(−¾) = −0.46875.
    expectPoint(pos(r.positions[1]!, 0), [-0.46875, 0, -0.46875]);
  });

  it('edge-and-corner: corners stay, and every boundary vertex stays on the straight sides', () => {
    const r = refineUniform(gridCage(4), 3, { boundary: 'edge-and-corner' });
    expect(pos(r.positions[3]!, 0)).toEqual([-0.5, 0, -0.5]);
    for (let k = 1; k <= 3; k++) {
      const l = r.levels[k]!;
      const P = r.positions[k]!;
      for (let v = 0; v < l.numVertices; v++) expect(P[3 * v + 1]).toBe(0); // planar
      const onBoundary = verticesOfEdges(l, (e) => edgeFaceCount(l, e) === 1);
      expect(onBoundary.length).toBe(16 * 2 ** k);
      for (const v of onBoundary) {
        const [x, , z] = pos(P, v);
        const d = Math.min(Math.abs(0.5 - Math.abs(x!)), Math.abs(0.5 - Math.abs(z!)));
        expect(d).toBeLessThan(1e-15);
        expect(Math.max(Math.abs(x!), Math.abs(z!))).toBeLessThanOrEqual(0.5);
      }
    }
  });
});

describe('creases', () => {
  it('an infinitely sharp loop stays in its plane, and follows the B-spline of its polygon', () => {
    const r = refineUniform(creasedCubeCage(10), 5);
    // Level 1: the crease corner (½,½,½) → ¾·(½,½) + ⅛·((−½,½) + (½,−½)) = (0.375, 0.375).
    expectPoint(pos(r.positions[1]!, 6), [0.375, 0.375, 0.5]);
    for (let k = 1; k <= 5; k++) {
      const l = r.levels[k]!;
      const onCrease = verticesOfEdges(l, (e) => l.edgeSharpness[e] === 10);
      expect(onCrease.length).toBe(4 * 2 ** k);
      for (const v of onCrease) expect(r.positions[k]![3 * v + 2]).toBe(0.5);
    }
    // The cubic B-spline's limit at a control point: (a + 4v + b)/6 = (⅓, ⅓); the error
    // shrinks by 4 per level (1/6 at level 0).
    const [x, y] = pos(r.positions[5]!, 6);
    expect(Math.abs(x! - 1 / 3)).toBeLessThan((1 / 6) * 4 ** -5 * 1.01);
    expect(Math.abs(y! - 1 / 3)).toBeLessThan((1 / 6) * 4 ** -5 * 1.01);
  });

  it('semisharp 2 decays: level 1 halves have 1, level 2 are smooth; rules follow', () => {
    const r = refineUniform(creasedCubeCage(2), 3);
    const sharpEdges = (k: number) => Array.from(r.levels[k]!.edgeSharpness).filter((s) => s > 0);
    expect(sharpEdges(0)).toEqual([2, 2, 2, 2]);
    expect(sharpEdges(1)).toEqual(new Array(8).fill(1));
    expect(sharpEdges(2)).toEqual([]);
    // The tagged corner (vertex 0, sharpness 3) decays 3 → 2 → 1 → 0.
    expect(r.levels.map((l) => l.vertexSharpness[0])).toEqual([3, 2, 1, 0]);
    expect(r.levels.map((l) => l.vertexRule[0])).toEqual([Rule.Corner, Rule.Corner, Rule.Corner, Rule.Smooth]);
    // A top vertex is a crease while its edges are sharp.
    expect(r.levels.map((l) => l.vertexRule[4])).toEqual([Rule.Crease, Rule.Crease, Rule.Smooth, Rule.Smooth]);
  });

  it('sharpness 2 is exactly as sharp as infinite for two levels, then smooths', () => {
    const a = refineUniform(creasedCubeCage(2), 3);
    const b = refineUniform(creasedCubeCage(10), 3);
    expect(maxDiff(a.positions[1]!, b.positions[1]!)).toBe(0);
    expect(maxDiff(a.positions[2]!, b.positions[2]!)).toBe(0);
    expect(maxDiff(a.positions[3]!, b.positions[3]!)).toBeGreaterThan(1e-3);
  });

  it('sharpness 0.5 at level 1 is the average of smooth and infinitely sharp', () => {
    const half = refineUniform(creasedCubeCage(0.5), 1).positions[1]!;
    const smooth = refineUniform(creasedCubeCage(0), 1).positions[1]!;
    const sharp = refineUniform(creasedCubeCage(10), 1).positions[1]!;
    const avg = half.map((_, i) => 0.5 * (smooth[i]! + sharp[i]!));
    expect(maxDiff(half, avg)).toBeLessThan(1e-15);
    expect(maxDiff(smooth, sharp)).toBeGreaterThan(0.01); // the test is not vacuous
  });

  it('a corner of sharpness 0.5 turns smooth with weight 0.5: halfway between the corner and the smooth point', () => {
    const c = cubeCage();
    c.cornerVertices = Uint32Array.of(6);
    c.cornerSharpness = Float32Array.of(0.5);
    const r = refineUniform(c, 1);
    expect([r.levels[0]!.vertexRule[6], r.levels[1]!.vertexRule[6]]).toEqual([Rule.Corner, Rule.Smooth]);
    // ½·½ + ½·5/18 = 7/18 in each coordinate.
    expectPoint(pos(r.positions[1]!, 6), [7 / 18, 7 / 18, 7 / 18]);
  });

  it('a sharp corner stays put while sharp, then moves', () => {
    const c = cubeCage();
    c.cornerVertices = Uint32Array.of(6);
    c.cornerSharpness = Float32Array.of(2);
    const r = refineUniform(c, 3);
    expect(pos(r.positions[1]!, 6)).toEqual([0.5, 0.5, 0.5]);
    expect(pos(r.positions[2]!, 6)).toEqual([0.5, 0.5, 0.5]); // 1 → 0 with weight 1: still the corner
    expect(pos(r.positions[3]!, 6)[0]).toBeLessThan(0.5);
  });

  it('chaikin and uniform agree at level 1 and differ at level 2 where unequal semisharp edges meet', () => {
    // Edges 4–5 (1.5) and 5–6 (0.5) meet at vertex 5.
    const mk = () => withCrease(cubeCage(), [4, 5, 5, 6], [1.5, 0.5]);
    const u = refineUniform(mk(), 2);
    const c = refineUniform(mk(), 2, { creasing: 'chaikin' });
    expect(c.options.creasing).toBe('chaikin');
    expect(maxDiff(u.positions[1]!, c.positions[1]!)).toBe(0);
    expect(maxDiff(u.positions[2]!, c.positions[2]!)).toBeGreaterThan(1e-3);
    // The halves of edge 4–5: uniform 0.5 and 0.5; Chaikin 0.5 at vertex 4 (the only
    // semisharp edge there) and 0.75·1.5 + 0.25·0.5 − 1 = 0.25 at vertex 5.
    const L0 = u.levels[0]!;
    const e = findEdge(L0, 4, 5);
    const half = (r: typeof u, end: number) => r.levels[1]!.edgeSharpness[L0.faceVertices.length + 2 * e + end]!;
    const end4 = L0.edgeVertices[2 * e] === 4 ? 0 : 1;
    expect([half(u, end4), half(u, 1 - end4)]).toEqual([0.5, 0.5]);
    expect([half(c, end4), half(c, 1 - end4)]).toEqual([0.5, 0.25]);
    // The cage's own tag selects Chaikin as the override does.
    const tagged = mk();
    tagged.options.creasing = 'chaikin';
    expect(maxDiff(refineUniform(tagged, 2).positions[2]!, c.positions[2]!)).toBe(0);
  });
});

describe('a crease vertex right after vertices blending crease and smooth', () => {
  // Top loop 4–5 (0.5), 5–6, 6–7, 7–4 (2): vertices 4 and 5 turn from crease to dart (their
  // masks carry face weights), 6 and 7 stay creases, whose masks have none: ¾·v + ⅛·(neighbours).
  it('gets the plain crease mask', () => {
    const c = withCrease(cubeCage(), [4, 5, 5, 6, 6, 7, 7, 4], [0.5, 2, 2, 2]);
    const r = refineUniform(c, 1);
    expect(r.levels[0]!.vertexRule[5]).toBe(Rule.Crease);
    expect(r.levels[1]!.vertexRule[5]).toBe(Rule.Dart);
    const v = (i: number) => pos(c.positions, i);
    expectPoint(
      pos(r.positions[1]!, 6),
      [0, 1, 2].map((k) => 0.75 * v(6)[k]! + 0.125 * (v(5)[k]! + v(7)[k]!)),
    );
    expectPoint(
      pos(r.positions[1]!, 7),
      [0, 1, 2].map((k) => 0.75 * v(7)[k]! + 0.125 * (v(6)[k]! + v(4)[k]!)),
    );
  });
});

describe('chaikin: an edge that turns smooth at one end only', () => {
  // Edge 4–5 (1.2) meets edge 5–6 (0.2) at vertex 5 = (½,−½,½). Chaikin: the half of 4–5 at
  // vertex 5 gets 0.75·1.2 + 0.25·0.2 − 1 < 0 → smooth, the half at vertex 4 (no other
  // semisharp edge) 1.2 − 1 = 0.2; both halves of 5–6 are smooth. So vertex 5 goes crease →
  // smooth with the weight of both decaying edges, (1.2 + 0.2)/2 = 0.7; uniform decay counts
  // only edges ≤ 1: weight 0.2 (and the child is a dart, whose mask is the smooth one).
  // Crease point: ¾·(½,−½,½) + ⅛·((−½,−½,½) + (½,½,½)) = (0.375, −0.375, 0.5);
  // smooth point: the cube's (5/18, −5/18, 5/18).
  const C = [0.375, -0.375, 0.5];
  const S = [5 / 18, -5 / 18, 5 / 18];
  const mk = () => withCrease(cubeCage(), [4, 5, 5, 6], [1.2, 0.2]);
  const f32 = Math.fround;
  it.each([
    ['chaikin', f32(f32(f32(1.2) + f32(0.2)) / 2)],
    ['uniform', f32(0.2)],
  ] as const)('%s: vertex 5 at level 1 is w·crease + (1 − w)·smooth, w = %f', (creasing, w) => {
    const r = refineUniform(mk(), 1, { creasing });
    expectPoint(
      pos(r.positions[1]!, 5),
      [0, 1, 2].map((k) => w * C[k]! + (1 - w) * S[k]!),
    );
  });
});

describe('holes', () => {
  const holed = () => {
    const c = cubeCage();
    c.holes = Uint32Array.of(0);
    return c;
  };

  it('descend to every child face and only to them', () => {
    const r = refineUniform(holed(), 2);
    expect(Array.from(r.levels[1]!.faceHole).flatMap((h, f) => (h ? [f] : []))).toEqual([0, 1, 2, 3]);
    expect(Array.from(r.levels[2]!.faceHole).flatMap((h, f) => (h ? [f] : []))).toEqual(Array.from({ length: 16 }, (_, i) => i));
    expect(surfaceFaces(r.levels[2]!).length).toBe(96 - 16);
    expect(Array.from(surfaceFaces(r.levels[2]!))).toEqual(Array.from({ length: 80 }, (_, i) => 16 + i));
  });

  it('do not change positions: a hole only removes faces', () => {
    expect(maxDiff(refineUniform(holed(), 2).positions[2]!, refineUniform(cubeCage(), 2).positions[2]!)).toBe(0);
  });
});

describe('refineUniform: levels, options and limits', () => {
  it('level 0 returns the cage itself', () => {
    const cage = cubeCage();
    const r = refineUniform(cage, 0);
    expect(r.levels).toHaveLength(1);
    expect(r.positions).toHaveLength(1);
    expect(r.positions[0]).toBe(cage.positions);
    expect(r.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' });
    // Written back: the same faces (vertices renumbered in order of first use).
    const back = refinedCage(r, 0);
    expect(Array.from(back.faceOffsets)).toEqual(Array.from(cage.faceOffsets));
    for (let k = 0; k < cage.faceVertices.length; k++) {
      expect(pos(back.positions, back.faceVertices[k]!)).toEqual(pos(cage.positions, cage.faceVertices[k]!));
    }
  });

  it.each([-1, 1.5, NaN, MAX_UNIFORM_LEVEL + 1])('level %f is an option error', (level) => {
    const e = thrown(() => refineUniform(cubeCage(), level));
    expect(e.kind).toBe('option');
    expect(e.message).toContain(`from 0 to ${MAX_UNIFORM_LEVEL}`);
  });

  it('maxFaces is checked before any work, naming the file', () => {
    // Level 3 of the cube: 24 · 4² = 384 faces.
    expect(refineUniform(cubeCage(), 3, { maxFaces: 384 }).levels[3]!.numFaces).toBe(384);
    const e = thrown(() => refineUniform(cubeCage(), 3, { maxFaces: 383, file: 'c.obj' }));
    expect(e.kind).toBe('limit');
    expect(e.location).toEqual({ file: 'c.obj' });
    expect(e.detail).toContain('384 faces');
    expect(thrown(() => refineUniform(cubeCage(), 0, { maxFaces: 5 })).kind).toBe('limit');
    // Level 0 counts faces, not corners / 4 (the pyramid: 5 faces, 16 corners).
    expect(refineUniform(pyramidCage(), 0, { maxFaces: 5 }).levels).toHaveLength(1);
    expect(thrown(() => refineUniform(pyramidCage(), 0, { maxFaces: 4 })).detail).toContain(
      'level 0 would make 5 faces, more than the limit of 4',
    );
    // Level 1: one quad per corner (16); level 2: 64.
    expect(thrown(() => refineUniform(pyramidCage(), 2, { maxFaces: 63 })).detail).toContain('level 2 would make 64 faces');
    expect(thrown(() => refineUniform(pyramidCage(), 0, { maxFaces: 4 })).location).toStrictEqual({});
    // The default limit (2^25) refuses level 12 of a cube (~10^8 faces) at once.
    const t0 = performance.now();
    expect(thrown(() => refineUniform(cubeCage(), MAX_UNIFORM_LEVEL)).kind).toBe('limit');
    expect(performance.now() - t0).toBeLessThan(100);
  });

  it('topology errors name the file given', () => {
    const e = thrown(() => refineUniform(makeCage([0, 0, 0], [[0, 0]]), 1, { file: 'bad.obj' }));
    expect(e.location).toEqual({ file: 'bad.obj', face: 0 });
    // Without a file, no file key at all (not one set to undefined).
    expect(thrown(() => refineUniform(makeCage([0, 0, 0], [[0, 0]]), 1)).location).toStrictEqual({ face: 0 });
  });

  it('smooth triangles change a mesh with triangles, not an all-quad mesh', () => {
    const p0 = refineUniform(pyramidCage(), 2);
    const p1 = refineUniform(pyramidCage(), 2, { triangles: 'smooth' });
    expect(p1.options.triangles).toBe('smooth');
    expect(maxDiff(p0.positions[1]!, p1.positions[1]!)).toBeGreaterThan(1e-3);
    const c0 = refineUniform(cubeCage(), 2);
    const c1 = refineUniform(cubeCage(), 2, { triangles: 'smooth' });
    expect(maxDiff(c0.positions[2]!, c1.positions[2]!)).toBe(0);
    // Face points and the base (quad) vertex-only parts agree; only edge points next to a
    // triangle move at level 1: the edge between two triangles (1 0 4) and (0 3 4), 0–4.
    const L0 = p0.levels[0]!;
    const ep = 5 + 5 + findEdge(L0, 0, 4);
    // 0.03·(v0 + v4) + 0.47·(f1 + f4) against ¼ of each.
    const v = (i: number) => pos(pyramidCage().positions, i);
    const fp = (a: number, b: number, c: number) => [0, 1, 2].map((k) => (v(a)[k]! + v(b)[k]! + v(c)[k]!) / 3);
    const f1 = fp(1, 0, 4);
    const f4 = fp(0, 3, 4);
    const expected = [0, 1, 2].map((k) => 0.03 * (v(0)[k]! + v(4)[k]!) + 0.47 * (f1[k]! + f4[k]!));
    const got = pos(p1.positions[1]!, ep);
    for (let k = 0; k < 3; k++) expect(got[k]).toBeCloseTo(expected[k]!, 14);
    // Edge 0–1 between the base quad (0 1 2 3) and the triangle (1 0 4): face weights ½(0.47 + ¼)
    // = 0.36 each, 0.14 on each end; the quad's point is the origin.
    const mixed = pos(p1.positions[1]!, 5 + 5 + findEdge(L0, 0, 1));
    const f0 = fp(1, 0, 4);
    for (let k = 0; k < 3; k++) expect(mixed[k]).toBeCloseTo(0.14 * (v(0)[k]! + v(1)[k]!) + 0.36 * f0[k]!, 14);
    // The cage's own option does the same as the override.
    const tagged = pyramidCage();
    tagged.options.triangles = 'smooth';
    expect(maxDiff(refineUniform(tagged, 2).positions[2]!, p1.positions[2]!)).toBe(0);
  });

  it('interpolates any primvar dimension with the same masks (affine invariance)', () => {
    const r = refineUniform(creasedCubeCage(0.7), 2, { creasing: 'chaikin' });
    const x = Float64Array.from({ length: 8 }, (_, v) => r.positions[0]![3 * v]!);
    const one = new Float64Array(8).fill(1);
    const opts = { creasing: 'chaikin', triangles: 'catmark' } as const;
    const x1 = interpolateLevel(r.levels[0]!, r.levels[1]!, x, 1, opts);
    const one1 = interpolateLevel(r.levels[0]!, r.levels[1]!, one, 1, opts);
    for (let v = 0; v < r.levels[1]!.numVertices; v++) {
      expect(x1[v]).toBeCloseTo(r.positions[1]![3 * v]!, 15);
      expect(one1[v]).toBeCloseTo(1, 14); // every mask is a partition of unity
    }
  });
});

describe('refinedCage', () => {
  it('carries the remaining sharpness as tags (creased cube 2.5 → 1.5 at level 1)', () => {
    const r = refineUniform(creasedCubeCage(2.5), 1);
    const c = refinedCage(r, 1);
    expect(c.positions.length / 3).toBe(26);
    expect(c.faceOffsets.length - 1).toBe(24);
    expect(Array.from(c.creaseSharpness)).toEqual(new Array(8).fill(1.5));
    for (let i = 0; i < c.creaseVertices.length; i++) expect(c.positions[3 * c.creaseVertices[i]! + 2]).toBe(0.5);
    expect(Array.from(c.cornerSharpness)).toEqual([2]);
    expect(pos(c.positions, c.cornerVertices[0]!)).toEqual([-0.5, -0.5, -0.5]);
    expect(c.options).toEqual(r.options);
  });

  it('describes the same surface: refining it once equals the next level (up to numbering)', () => {
    const sorted = (P: Float64Array) =>
      Array.from({ length: P.length / 3 }, (_, v) => pos(P, v)).sort((a, b) => a[0]! - b[0]! || a[1]! - b[1]! || a[2]! - b[2]!);
    for (const creasing of ['uniform', 'chaikin'] as const) {
      const cage = withCrease(creasedCubeCage(2.5), [4, 5, 5, 6, 6, 7, 7, 4, 0, 1], [2.5, 2.5, 1.3, 2.5, 0.6]);
      cage.options.creasing = creasing;
      const r = refineUniform(cage, 2);
      const again = refineUniform(refinedCage(r, 1), 1);
      const a = sorted(r.positions[2]!);
      const b = sorted(again.positions[1]!);
      expect(b.length).toBe(a.length);
      for (let i = 0; i < a.length; i++) for (let k = 0; k < 3; k++) expect(Math.abs(a[i]![k]! - b[i]![k]!)).toBeLessThan(1e-12);
    }
  });

  it('drops hole faces and the vertices only they use', () => {
    const c = cubeCage();
    c.holes = Uint32Array.of(0);
    const out = refinedCage(refineUniform(c, 1), 1);
    expect(out.faceOffsets.length - 1).toBe(20);
    expect(out.positions.length / 3).toBe(25); // the face point of the hole is gone
    expect(out.holes.length).toBe(0);
  });

  it('writes the refined UVs of the faces it keeps, each UV-cage vertex once in order of first use', () => {
    // Three quads in a row, the middle one cut off in UV (two seams) and the last one a hole.
    const P = [0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 3, 1, 0];
    const faces = [
      [0, 1, 5, 4],
      [1, 2, 6, 5],
      [2, 3, 7, 6],
    ];
    const uvs = Float64Array.from([0, 0, 0.3, 0, 0.3, 1, 0, 1, 0.4, 0, 0.6, 0, 0.6, 1, 0.4, 1]);
    const faceUVs = Uint32Array.from([0, 1, 2, 3, 4, 5, 6, 7, 1, 4, 7, 2]);
    const cage = makeCage(P, faces, { uvs, faceUVs, holes: Uint32Array.of(2) });
    const r = refineUniform(cage, 1);
    const uvR = refineUV(buildUVCage(cage, { mode: 'all' }), 1);
    const out = refinedCage(r, 1, uvR);
    const ul = uvR.levels[1]!;
    const UP = uvR.positions[1]!;
    // 8 written quads; per face, the UV cage's 9 refined vertices: 18 in all (no UV shared across the seam).
    expect(out.faceOffsets.length - 1).toBe(8);
    expect(out.faceUVs!.length).toBe(32);
    expect(out.uvs!.length).toBe(2 * 18);
    const seen: number[] = [];
    for (let k = 0; k < 32; k++) {
      const w = ul.faceVertices[k]!; // the written faces are the first 8 (the hole's children come last)
      if (!seen.includes(w)) seen.push(w);
      expect(out.faceUVs![k]).toBe(seen.indexOf(w));
      expect([out.uvs![2 * out.faceUVs![k]!], out.uvs![2 * out.faceUVs![k]! + 1]]).toEqual([UP[3 * w], UP[3 * w + 1]]);
    }
    // Bilinear: face 1's centre is the middle of its UV rectangle.
    const fp1 = uvR.levels[0]!.numVertices + 1;
    expect([UP[3 * fp1], UP[3 * fp1 + 1]]).toEqual([0.5, 0.5]);
    expect(out.uvs).toBeInstanceOf(Float64Array);
    expect(out.faceUVs).toBeInstanceOf(Uint32Array);
    expect(refinedCage(r, 1).uvs).toBeUndefined();
  });

  it('writes a crease or corner only where its vertices are kept (vertex 0 is kept as 0)', () => {
    const c = withCrease(cubeCage(), [0, 1, 0, 3], [1.5, 2]);
    const back = refinedCage(refineUniform(c, 0), 0);
    // Face 0 (0 3 2 1) renumbers 0 3 2 1 → 0 1 2 3; edge 0–3 comes first (as 0→3), then 1→0.
    expect(Array.from(back.creaseVertices)).toEqual([0, 1, 3, 0]);
    expect(Array.from(back.creaseSharpness)).toEqual([2, 1.5]);
    // Two holes sharing the crease 1–5: vertex 1 is in no kept face, 5 is (the triangle).
    const P = [0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 3, 1, 0, 0.5, 2, 0];
    const holed = makeCage(
      P,
      [
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [4, 5, 8],
      ],
      {
        holes: Uint32Array.of(0, 1),
        creaseVertices: Uint32Array.of(1, 5),
        creaseSharpness: Float32Array.of(3),
        cornerVertices: Uint32Array.of(0, 8),
        cornerSharpness: Float32Array.of(2, 4),
      },
    );
    const out = refinedCage(refineUniform(holed, 0), 0);
    expect(out.positions.length / 3).toBe(3);
    expect(Array.from(out.creaseVertices)).toEqual([]);
    expect(Array.from(out.cornerVertices)).toEqual([2]);
    expect(Array.from(out.cornerSharpness)).toEqual([4]);
  });

  it('drops unused vertices and does not write boundary sharpness as tags', () => {
    const r = refineUniform(makeCage([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 5, 5], [[0, 1, 2, 3]]), 1);
    const out = refinedCage(r, 1);
    expect(out.positions.length / 3).toBe(9);
    expect(Array.from(out.positions).includes(5)).toBe(false);
    expect(out.creaseVertices.length).toBe(0);
  });
});
