/**
 * The Catmull-Clark masks (src/rules/catmark.ts): partition of unity for every case, exact
 * weights where they are textbook values, and the semisharp blends between rules.
 */
import { describe, expect, it } from 'vitest';
import {
  type EdgeMask,
  VertexMask,
  VertexMaskScratch,
  cornerVertexMask,
  creaseVertexMask,
  edgeVertexMask,
  faceVertexWeight,
  limitVertexMask,
  smoothVertexMask,
  vertexVertexMask,
} from '../../src/rules/catmark.js';
import { Rule } from '../../src/rules/crease.js';

const EPS = 1e-14;

/** Sum of a vertex mask over a neighbourhood of `edges` incident edges and `faces` faces. */
function vertexSum(m: VertexMask, edges: number, faces: number): number {
  let s = m.vertex;
  if (m.hasEdgeWeights) for (let i = 0; i < edges; i++) s += m.edge[i]!;
  if (m.hasFaceWeights) for (let i = 0; i < faces; i++) s += m.face[i]!;
  return s;
}

/** Sum of an edge mask: two end vertices and `faces` face points. */
const edgeSum = (m: EdgeMask, faces: number) => 2 * m.vertexWeight + faces * m.faceWeight;

function edgeMask(sharpness: number, childRule: Rule, faces = 2, smoothTri = false, tri0 = false, tri1 = false): EdgeMask {
  return edgeVertexMask({ vertexWeight: NaN, faceWeight: NaN }, sharpness, childRule, faces, smoothTri, tri0, tri1);
}

describe('face points', () => {
  it.each([3, 4, 5, 8])('face of %i corners: the centroid', (n) => {
    expect(faceVertexWeight(n)).toBe(1 / n);
    expect(n * faceVertexWeight(n)).toBeCloseTo(1, 15);
  });
});

describe('edge point masks', () => {
  it('smooth interior edge: 1/4 on each end and each face point', () => {
    const m = edgeMask(0, Rule.Smooth);
    expect(m).toEqual({ vertexWeight: 0.25, faceWeight: 0.25 });
    expect(edgeSum(m, 2)).toBe(1);
  });

  it.each([1, 3, 5])('smooth edge with %i faces sums to 1 (non-manifold / boundary cases)', (n) => {
    const m = edgeMask(0, Rule.Smooth, n);
    expect(m.vertexWeight).toBe(0.25);
    expect(m.faceWeight).toBe(0.5 / n);
    expect(edgeSum(m, n)).toBeCloseTo(1, 15);
  });

  it('crease edge whose child is a crease: the midpoint', () => {
    for (const s of [0.3, 1, 2.5, 10]) {
      const m = edgeMask(s, Rule.Crease);
      expect(m).toEqual({ vertexWeight: 0.5, faceWeight: 0 });
      expect(edgeSum(m, 2)).toBe(1);
    }
  });

  it('a smooth edge is smooth whatever rule its child gets', () => {
    expect(edgeMask(0, Rule.Crease)).toEqual({ vertexWeight: 0.25, faceWeight: 0.25 });
  });

  it('semisharp 0.3 whose child is smooth: 0.3 · crease + 0.7 · smooth', () => {
    const m = edgeMask(0.3, Rule.Smooth);
    expect(m.vertexWeight).toBeCloseTo(0.3 * 0.5 + 0.7 * 0.25, 15); // 0.325
    expect(m.faceWeight).toBeCloseTo(0.7 * 0.25, 15); // 0.175
    expect(edgeSum(m, 2)).toBeCloseTo(1, 15);
    // Dart child: the same transition.
    expect(edgeMask(0.3, Rule.Dart)).toEqual(m);
  });

  it('the blend is by the raw parent sharpness (not clamped to 1)', () => {
    // Reachable with Chaikin creasing, where a child can become smooth from a parent above 1.
    const m = edgeMask(1.2, Rule.Smooth);
    expect(m.vertexWeight).toBeCloseTo(1.2 * 0.5 - 0.2 * 0.25, 15);
    expect(m.faceWeight).toBeCloseTo(-0.2 * 0.25, 15);
    expect(edgeSum(m, 2)).toBeCloseTo(1, 15);
  });

  it('smooth-triangle option: 0.47 on the face points of two triangles', () => {
    const m = edgeMask(0, Rule.Smooth, 2, true, true, true);
    expect(m.faceWeight).toBe(0.47);
    expect(m.vertexWeight).toBeCloseTo(0.03, 15);
    expect(edgeSum(m, 2)).toBeCloseTo(1, 15);
  });

  it('smooth-triangle option, one triangle: the average of 0.47 and 0.25', () => {
    for (const [t0, t1] of [
      [true, false],
      [false, true],
    ] as const) {
      const m = edgeMask(0, Rule.Smooth, 2, true, t0, t1);
      expect(m.faceWeight).toBeCloseTo(0.36, 15);
      expect(m.vertexWeight).toBeCloseTo(0.14, 15);
      expect(edgeSum(m, 2)).toBeCloseTo(1, 15);
    }
  });

  it('smooth-triangle option changes nothing between quads, on boundaries, or when off', () => {
    const plain = { vertexWeight: 0.25, faceWeight: 0.25 };
    expect(edgeMask(0, Rule.Smooth, 2, true, false, false)).toEqual(plain);
    expect(edgeMask(0, Rule.Smooth, 2, false, true, true)).toEqual(plain);
    expect(edgeMask(0, Rule.Smooth, 1, true, true, false)).toEqual({ vertexWeight: 0.25, faceWeight: 0.5 });
  });

  it('smooth-triangle option with a semisharp transition: blended, still sums to 1', () => {
    const m = edgeMask(0.3, Rule.Smooth, 2, true, true, true);
    expect(m.vertexWeight).toBeCloseTo(0.3 * 0.5 + 0.7 * 0.03, 15);
    expect(m.faceWeight).toBeCloseTo(0.7 * 0.47, 15);
    expect(edgeSum(m, 2)).toBeCloseTo(1, 15);
  });
});

describe('vertex point masks', () => {
  it.each([3, 4, 5, 6, 7, 8, 9, 10, 11, 12])('smooth valence %i: (n−2)/n on v, 1/n² on each edge end and face point, sum 1', (n) => {
    const m = new VertexMask(4); // smaller than n for n > 4: must grow
    smoothVertexMask(m, n);
    expect(m.vertex).toBeCloseTo((n - 2) / n, 15);
    expect(m.hasEdgeWeights && m.hasFaceWeights).toBe(true);
    for (let i = 0; i < n; i++) {
      expect(m.edge[i]).toBeCloseTo(1 / (n * n), 15);
      expect(m.face[i]).toBeCloseTo(1 / (n * n), 15);
    }
    expect(Math.abs(vertexSum(m, n, n) - 1)).toBeLessThan(EPS);
  });

  it('smooth valence 4: exactly 1/2, 1/16, 1/16', () => {
    const m = new VertexMask();
    smoothVertexMask(m, 4);
    expect(m.vertex).toBe(0.5);
    expect(Array.from(m.edge.subarray(0, 4))).toEqual([1 / 16, 1 / 16, 1 / 16, 1 / 16]);
    expect(Array.from(m.face.subarray(0, 4))).toEqual([1 / 16, 1 / 16, 1 / 16, 1 / 16]);
  });

  it('VertexMask.reserve grows and keeps at least the requested room', () => {
    const m = new VertexMask(2);
    m.reserve(3);
    expect(m.edge.length).toBeGreaterThanOrEqual(3);
    expect(m.face.length).toBe(m.edge.length);
    m.reserve(40);
    expect(m.edge.length).toBeGreaterThanOrEqual(40);
  });

  it('crease: 3/4 on v, 1/8 on the two crease ends, 0 elsewhere, no face weights', () => {
    const m = new VertexMask();
    m.edge.fill(99); // stale values must be cleared
    creaseVertexMask(m, 5, 1, 3);
    expect(m.vertex).toBe(0.75);
    expect(Array.from(m.edge.subarray(0, 5))).toEqual([0, 0.125, 0, 0.125, 0]);
    expect(m.hasFaceWeights).toBe(false);
    expect(vertexSum(m, 5, 4)).toBe(1);
  });

  it('corner: the vertex itself', () => {
    const m = new VertexMask();
    smoothVertexMask(m, 4); // leave stale flags set
    cornerVertexMask(m);
    expect(m.vertex).toBe(1);
    expect(m.hasEdgeWeights || m.hasFaceWeights).toBe(false);
    expect(vertexSum(m, 4, 4)).toBe(1);
  });
});

describe('vertexVertexMask: rules and transitions', () => {
  const run = (
    edges: number,
    faces: number,
    pRule: Rule,
    cRule: Rule,
    pVertex: number,
    cVertex: number,
    pEdges: number[],
    cEdges: number[],
    chaikin = false,
  ) => {
    const m = new VertexMask();
    vertexVertexMask(
      m,
      new VertexMaskScratch(),
      edges,
      faces,
      pRule,
      cRule,
      pVertex,
      cVertex,
      Float32Array.from(pEdges),
      Float32Array.from(cEdges),
      chaikin,
    );
    return m;
  };

  it('smooth and dart parents get the smooth mask whatever the child rule', () => {
    for (const p of [Rule.Smooth, Rule.Dart]) {
      const m = run(5, 5, p, Rule.Smooth, 0, 0, [0.5, 0, 0, 0, 0], [0, 0, 0, 0, 0]);
      expect(m.vertex).toBeCloseTo(3 / 5, 15);
      expect(m.edge[0]).toBeCloseTo(1 / 25, 15);
      expect(m.face[4]).toBeCloseTo(1 / 25, 15);
    }
  });

  it('crease → crease: the crease mask on the parent crease ends', () => {
    const m = run(4, 4, Rule.Crease, Rule.Crease, 0, 0, [0, 10, 0, 2], [0, 10, 0, 1]);
    expect(m.vertex).toBe(0.75);
    expect(Array.from(m.edge.subarray(0, 4))).toEqual([0, 0.125, 0, 0.125]);
    expect(m.hasFaceWeights).toBe(false);
  });

  it('corner → corner: the vertex itself', () => {
    const m = run(3, 3, Rule.Corner, Rule.Corner, 10, 10, [0, 0, 0], [0, 0, 0]);
    expect(m.vertex).toBe(1);
    expect(vertexSum(m, 3, 3)).toBe(1);
  });

  it('corner (vertex sharpness 0.7) → smooth: 0.7 · corner + 0.3 · smooth', () => {
    const m = run(4, 4, Rule.Corner, Rule.Smooth, 0.7, 0, [0, 0, 0, 0], [0, 0, 0, 0]);
    const w = Math.fround(0.7); // the fractional weight is computed in float32
    expect(m.vertex).toBeCloseTo(w * 1 + (1 - w) * 0.5, 15); // 0.85
    expect(m.hasEdgeWeights && m.hasFaceWeights).toBe(true);
    for (let i = 0; i < 4; i++) {
      expect(m.edge[i]).toBeCloseTo((1 - w) / 16, 15);
      expect(m.face[i]).toBeCloseTo((1 - w) / 16, 15);
    }
    expect(Math.abs(vertexSum(m, 4, 4) - 1)).toBeLessThan(EPS);
  });

  it('crease of two 0.5 edges → smooth: half crease, half smooth', () => {
    const m = run(4, 4, Rule.Crease, Rule.Smooth, 0, 0, [0.5, 0, 0.5, 0], [0, 0, 0, 0]);
    expect(m.vertex).toBe(0.5 * 0.75 + 0.5 * 0.5);
    expect(Array.from(m.edge.subarray(0, 4))).toEqual([0.0625 + 0.5 / 16, 0.5 / 16, 0.0625 + 0.5 / 16, 0.5 / 16]);
    expect(Array.from(m.face.subarray(0, 4))).toEqual([0.5 / 16, 0.5 / 16, 0.5 / 16, 0.5 / 16]);
    expect(Math.abs(vertexSum(m, 4, 4) - 1)).toBeLessThan(EPS);
  });

  it('corner (vertex 0.4, two infinite edges) → crease: 0.4 · corner + 0.6 · crease', () => {
    const m = run(4, 4, Rule.Corner, Rule.Crease, 0.4, 0, [0, 10, 0, 10], [0, 10, 0, 10]);
    const w = Math.fround(0.4);
    expect(m.vertex).toBeCloseTo(w + (1 - w) * 0.75, 15);
    expect(m.edge[1]).toBeCloseTo((1 - w) * 0.125, 15);
    expect(m.edge[3]).toBeCloseTo((1 - w) * 0.125, 15);
    expect(m.edge[0]).toBe(0);
    expect(m.hasFaceWeights).toBe(false);
    expect(Math.abs(vertexSum(m, 4, 4) - 1)).toBeLessThan(EPS);
  });

  it('the child crease mask uses the child’s crease ends', () => {
    // Three sharp edges (corner) of which edge 0 (0.5) decays: the child crease is edges 1, 3.
    const m = run(4, 4, Rule.Corner, Rule.Crease, 0, 0, [0.5, 10, 0, 10], [0, 10, 0, 10]);
    expect(m.vertex).toBeCloseTo(0.5 * 1 + 0.5 * 0.75, 15);
    expect(Array.from(m.edge.subarray(0, 4))).toEqual([0, 0.0625, 0, 0.0625]);
    expect(Math.abs(vertexSum(m, 4, 4) - 1)).toBeLessThan(EPS);
  });

  it('chaikin uses the child sharpness for the fractional weight', () => {
    // Parent edges 1.2 and 0.2 → both children smooth under Chaikin: weight min(1, 0.7) = 0.7.
    const p = [Math.fround(1.2), 0, Math.fround(0.2), 0];
    const m = run(4, 4, Rule.Crease, Rule.Smooth, 0, 0, p, [0, 0, 0, 0], true);
    const w = Math.fround(Math.fround(p[0]! + p[2]!) / 2);
    expect(m.vertex).toBeCloseTo(w * 0.75 + (1 - w) * 0.5, 15);
    // Uniform: only the 0.2 edge (≤ 1) counts: weight 0.2.
    const u = run(4, 4, Rule.Crease, Rule.Smooth, 0, 0, p, [0, 0, 0, 0], false);
    expect(u.vertex).toBeCloseTo(Math.fround(0.2) * 0.75 + (1 - Math.fround(0.2)) * 0.5, 15);
  });

  it('every blended mask sums to 1 (valence 3..8)', () => {
    for (let n = 3; n <= 8; n++) {
      const p = new Array<number>(n).fill(0);
      const c = new Array<number>(n).fill(0);
      p[0] = 0.3;
      p[2] = 0.6;
      expect(Math.abs(vertexSum(run(n, n, Rule.Crease, Rule.Smooth, 0, 0, p, c), n, n) - 1)).toBeLessThan(EPS);
      expect(Math.abs(vertexSum(run(n, n, Rule.Corner, Rule.Smooth, 0.9, 0, p, c), n, n) - 1)).toBeLessThan(EPS);
    }
  });
});

describe('limit position masks (limitVertexMask)', () => {
  const ends = new Int32Array(2);
  const limit = (rule: Rule, edges: number, faces: number, sharp: number[] = []) => {
    const m = new VertexMask();
    m.edge.fill(NaN);
    m.face.fill(NaN);
    limitVertexMask(
      m,
      rule,
      edges,
      faces,
      Float64Array.from({ length: edges }, (_, i) => sharp[i] ?? 0),
      ends,
    );
    return m;
  };

  it.each([3, 5, 6, 9])('smooth valence %i: Halstead et al. n/(n+5), 4/(n(n+5)) per edge, 1/(n(n+5)) per face', (n) => {
    for (const rule of [Rule.Smooth, Rule.Dart]) {
      const m = limit(rule, n, n);
      expect(m.vertex).toBeCloseTo(n / (n + 5), 15);
      expect(m.hasEdgeWeights && m.hasFaceWeights).toBe(true);
      for (let i = 0; i < n; i++) {
        expect(m.edge[i]).toBeCloseTo(4 / (n * (n + 5)), 15);
        expect(m.face[i]).toBeCloseTo(1 / (n * (n + 5)), 15);
      }
      expect(vertexSum(m, n, n)).toBeCloseTo(1, 14);
      expect(Number.isNaN(m.edge[n] ?? 0)).toBe(m.edge.length > n); // nothing written past the valence
    }
  });

  it('smooth valence 4: exactly 4/9, 1/9 and 1/36', () => {
    const m = limit(Rule.Smooth, 4, 4);
    expect([m.vertex, ...m.edge.subarray(0, 4), ...m.face.subarray(0, 4)]).toEqual([
      4 / 9,
      ...Array(4).fill(1 / 9),
      ...Array(4).fill(1 / 36),
    ]);
  });

  it('smooth valence 2: the vertex itself, as OpenSubdiv treats it (a corner)', () => {
    const m = limit(Rule.Smooth, 2, 2);
    expect(m.vertex).toBe(1);
    expect(m.hasEdgeWeights || m.hasFaceWeights).toBe(false);
  });

  it.each([
    [4, [1, 0, 1, 0], [0, 2]],
    [5, [0, 3, 0, 0, 2.5], [1, 4]],
    [3, [2, 2, 0], [0, 1]],
  ])('crease at valence %i: 2/3 on the vertex, 1/6 on each crease end, nothing on faces', (n, sharp, crease) => {
    const m = limit(Rule.Crease, n, n, sharp);
    expect(m.vertex).toBe(2 / 3);
    expect(m.hasEdgeWeights).toBe(true);
    expect(m.hasFaceWeights).toBe(false);
    for (let i = 0; i < n; i++) expect(m.edge[i]).toBe(crease.includes(i) ? 1 / 6 : 0);
    expect(vertexSum(m, n, n)).toBeCloseTo(1, 15);
  });

  it('corner: the vertex itself', () => {
    const m = limit(Rule.Corner, 4, 4, [1, 1, 1, 1]);
    expect(m.vertex).toBe(1);
    expect(m.hasEdgeWeights || m.hasFaceWeights).toBe(false);
  });
});
