/**
 * Uniform tessellation (src/tess/uniform.ts): triangle and vertex counts, the indexed output
 * of a closed cage is a closed, consistently oriented 2-manifold (no welding needed), an
 * open cage gives a manifold with boundary, normals, holes and option errors.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { cubeCage, gridCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { buildPlan } from '../../src/plan/plan.js';
import { type Tessellation, faceBlockOffsets, tessLayout, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { thrown } from '../helpers.js';

function tessellate(cage: Cage, K: number): Tessellation {
  const plan = buildPlan(cage);
  return tessellateUniform(plan, buildTopology(cage).level, new LimitEvaluator(plan, cage.positions), K);
}

/** Triangles per ptex face side: K² for quads, (K/2)² for the ptex faces of other faces, × 2. */
function expectedTriangles(cage: Cage, K: number): number {
  let n = 0;
  for (let f = 0; f + 1 < cage.faceOffsets.length; f++) {
    const size = cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!;
    n += size === 4 ? 2 * K * K : size * 2 * (K / 2) ** 2;
  }
  return n;
}

interface EdgeUse {
  /** Undirected edges and how many triangles use each. */
  uses: Map<string, number>;
  /** Directed edges used more than once (inconsistent orientation or a fold). */
  repeatedDirected: number;
  /** Undirected edges used exactly twice whose two uses run the same way. */
  sameDirection: number;
}

function edgeUse(t: Tessellation): EdgeUse {
  const directed = new Map<string, number>();
  const uses = new Map<string, number>();
  const T = t.triangles;
  for (let i = 0; i < T.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const a = T[i + k]!;
      const b = T[i + ((k + 1) % 3)]!;
      directed.set(`${a}>${b}`, (directed.get(`${a}>${b}`) ?? 0) + 1);
      const key = a < b ? `${a}-${b}` : `${b}-${a}`;
      uses.set(key, (uses.get(key) ?? 0) + 1);
    }
  }
  let repeatedDirected = 0;
  for (const n of directed.values()) if (n > 1) repeatedDirected++;
  let sameDirection = 0;
  for (const [key, n] of uses) {
    if (n !== 2) continue;
    const [a, b] = key.split('-');
    if (directed.get(`${a}>${b}`) !== 1 || directed.get(`${b}>${a}`) !== 1) sameDirection++;
  }
  return { uses, repeatedDirected, sameDirection };
}

function expectBasics(t: Tessellation): void {
  const nV = t.positions.length / 3;
  expect(t.normals.length).toBe(t.positions.length);
  expect(t.triangles.length % 3).toBe(0);
  const used = new Uint8Array(nV);
  for (let i = 0; i < t.triangles.length; i += 3) {
    const [a, b, c] = [t.triangles[i]!, t.triangles[i + 1]!, t.triangles[i + 2]!];
    expect(a !== b && b !== c && a !== c).toBe(true); // no degenerate triangles
    for (const x of [a, b, c]) {
      expect(x).toBeLessThan(nV);
      used[x] = 1;
    }
  }
  expect(used.every((x) => x === 1)).toBe(true); // no stray vertices
  for (let i = 0; i < nV; i++) expect(Math.hypot(t.normals[3 * i]!, t.normals[3 * i + 1]!, t.normals[3 * i + 2]!)).toBeCloseTo(1, 12);
  for (const x of t.positions) expect(Number.isFinite(x)).toBe(true);
}

/** Each triangle's geometric normal agrees with its vertices' normals (counter-clockwise from outside). */
function expectFacingNormals(t: Tessellation): void {
  let bad = 0;
  const P = t.positions;
  const N = t.normals;
  for (let i = 0; i < t.triangles.length; i += 3) {
    const [a, b, c] = [t.triangles[i]!, t.triangles[i + 1]!, t.triangles[i + 2]!];
    const e1 = [0, 1, 2].map((k) => P[3 * b + k]! - P[3 * a + k]!);
    const e2 = [0, 1, 2].map((k) => P[3 * c + k]! - P[3 * a + k]!);
    const n = [e1[1]! * e2[2]! - e1[2]! * e2[1]!, e1[2]! * e2[0]! - e1[0]! * e2[2]!, e1[0]! * e2[1]! - e1[1]! * e2[0]!];
    const vn = [0, 1, 2].map((k) => N[3 * a + k]! + N[3 * b + k]! + N[3 * c + k]!);
    if (n[0]! * vn[0]! + n[1]! * vn[1]! + n[2]! * vn[2]! <= 0) bad++;
  }
  expect(bad).toBe(0);
}

describe.each([
  ['cube', cubeCage, 4, 2, 8 + 12 * 3 + 6 * 9],
  ['torus', () => torusCage(), 3, 0, 48 * 9],
  ['pyramid', pyramidCage, 4, 2, 5 + 8 * 3 + 9 + 4 * (1 + 3 * 1 + 3 * 1)], // per triangle: centre, 3 spokes × (K/2 − 1), 3 × (K/2 − 1)² inside
] as const)('%s, K = %i: a closed 2-manifold', (_name, make, K, euler, vertices) => {
  const cage = make();
  const t = tessellate(cage, K);

  it('has 2·Σ K² (or (K/2)²) triangles', () => {
    expect(t.triangles.length / 3).toBe(expectedTriangles(cage, K));
  });

  it('every undirected edge is used by exactly two triangles, in opposite directions', () => {
    const e = edgeUse(t);
    const counts = new Set(e.uses.values());
    expect([...counts]).toEqual([2]);
    expect(e.repeatedDirected).toBe(0);
    expect(e.sameDirection).toBe(0);
  });

  it(`V − E + F = ${euler}, and V counts cage vertices, edge samples, spokes and interiors once`, () => {
    const V = t.positions.length / 3;
    const E = edgeUse(t).uses.size;
    const F = t.triangles.length / 3;
    expect(V - E + F).toBe(euler);
    expect(V).toBe(vertices);
  });

  it('basics: indices in range, no degenerate triangles, unit normals, finite positions', () => expectBasics(t));

  it('triangles are counter-clockwise seen from outside (agree with the vertex normals)', () => expectFacingNormals(t));

  it('vertices lie on the limit surface: a shared vertex is evaluated once, at a ptex corner', () => {
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const out = new Float64Array(12);
    // Vertex 0 of the first triangle is corner (0, 0) of ptex face 0.
    ev.evaluate(0, 0, 0, out);
    const a = t.triangles[0]!;
    for (let c = 0; c < 3; c++) expect(t.positions[3 * a + c]).toBe(out[c]);
  });
});

describe('open and holed cages', () => {
  it('an open grid (K = 3): a manifold with boundary — boundary edges used once, 4·n·K of them', () => {
    const n = 4;
    const K = 3;
    const t = tessellate(gridCage(n), K);
    expectBasics(t);
    expectFacingNormals(t);
    expect(t.triangles.length / 3).toBe(n * n * K * K * 2);
    const e = edgeUse(t);
    let boundary = 0;
    for (const u of e.uses.values()) {
      expect(u === 1 || u === 2).toBe(true);
      if (u === 1) boundary++;
    }
    expect(boundary).toBe(4 * n * K);
    expect(e.repeatedDirected).toBe(0);
    expect(e.sameDirection).toBe(0);
    // A disc: V − E + F = 1; V is the (nK + 1)² grid.
    const V = t.positions.length / 3;
    expect(V).toBe((n * K + 1) ** 2);
    expect(V - e.uses.size + t.triangles.length / 3).toBe(1);
  });

  it('a hole emits nothing: the cube without its top is a disc with a 4K-edge boundary', () => {
    const cage = cubeCage();
    cage.holes = Uint32Array.of(1);
    const K = 4;
    const t = tessellate(cage, K);
    expectBasics(t);
    expect(t.triangles.length / 3).toBe(5 * K * K * 2);
    const e = edgeUse(t);
    expect([...e.uses.values()].filter((u) => u === 1)).toHaveLength(4 * K);
    expect(e.repeatedDirected).toBe(0);
    const V = t.positions.length / 3;
    expect(V - e.uses.size + t.triangles.length / 3).toBe(1);
  });

  it('a triangle hole in the pyramid: its three ptex faces emit nothing', () => {
    const cage = pyramidCage();
    cage.holes = Uint32Array.of(2);
    const K = 4;
    const t = tessellate(cage, K);
    expectBasics(t);
    expect(t.triangles.length / 3).toBe(expectedTriangles(cage, K) - 3 * 2 * (K / 2) ** 2);
    const e = edgeUse(t);
    expect([...e.uses.values()].filter((u) => u === 1)).toHaveLength(3 * K);
  });
});

describe('option errors', () => {
  it('odd K with triangles: an option error that says even', () => {
    for (const K of [1, 3, 5]) {
      const err = thrown(() => tessellate(pyramidCage(), K));
      expect(err.kind).toBe('option');
      expect(err.message).toContain('even');
    }
  });

  it('odd K is fine on an all-quad cage; K outside 1..1024 or fractional is an option error', () => {
    expect(tessellate(cubeCage(), 1).triangles.length / 3).toBe(12);
    for (const K of [0, -2, 1025, 2.5, NaN]) expect(thrown(() => tessellate(cubeCage(), K)).kind).toBe('option');
    expect(thrown(() => tessellate(cubeCage(), 1025)).detail).toBe('segments must be an integer from 1 to 1024, got 1025');
  });
});

describe('32-bit limits', () => {
  it('more than 2^32 vertices: faceBlockOffsets refuses (no allocation); just under, the exact offsets', () => {
    // A 64 × 64 grid at K = 1024: 4 225 cage vertices + 8 320 edges × 1 023 + 4 096 faces × 1 023² > 2^32.
    const cage = gridCage(64);
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const layout = tessLayout(plan, base);
    const e = thrown(() => faceBlockOffsets(layout, base, 1024));
    expect([e.kind, e.detail]).toEqual(['limit', 'tessellation with 1024 segments has more than 2^32 vertices']);
    expect(thrown(() => tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), 1024)).kind).toBe('limit');
    // K = 1000: 4 225 + 8 320·999 + 4 096·999² = 4 096 128 001 vertices, under 2^32: the exact offsets.
    const blocks = faceBlockOffsets(layout, base, 1000);
    expect(blocks[0]).toBe(4225 + 8320 * 999);
    expect(blocks[1]! - blocks[0]!).toBe(999 * 999);
    expect(blocks[4096]).toBe(4225 + 8320 * 999 + 4096 * 999 * 999);
  });
  it('more than 2^32 triangle indices: an error before anything is allocated', () => {
    // 729 quads at K = 1024: 3 · 729 · 2 · 1024² = 4.59·10⁹ indices, 763 M vertices.
    const cage = gridCage(27);
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const e = thrown(() => tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), 1024));
    expect([e.kind, e.detail]).toEqual(['limit', 'tessellation with 1024 segments has more than 2^32 triangle indices']);
  });
});
