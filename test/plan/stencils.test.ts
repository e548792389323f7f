/**
 * Stencils (src/plan/stencils.ts): every vertex of levels 1–3, as a weighted sum of cage
 * vertices, is the reference refiner's point (refine/uniform.ts) — on cages with creases, a
 * corner, triangles, a pentagon and a hexagon, both creasing methods and smooth triangles; with
 * shared rows (`shareAbove`) the rows resolve to the same points, each stencil is at most
 * `shareAbove` entries per term, and its wave is one past the waves of the rows it names. The
 * three appliers on hand-made tables, value by value.
 */
import { describe, expect, it } from 'vitest';
import { creasedCubeCage, pyramidCage } from '../../src/mesh/builtin.js';
import { type Cage, type SubdivisionOptions, makeCage } from '../../src/mesh/cage.js';
import { StencilBuilder, applyPlanStencils, applyStencilRows, stencilEntryWeights } from '../../src/plan/stencils.js';
import { refineUniform } from '../../src/refine/uniform.js';

/** A pentagon and a hexagon beside a quad and a triangle, domed, with a crease and a corner. */
function ngonCage(options: Partial<SubdivisionOptions> = {}): Cage {
  const positions = [
    0, 0, 0, 1, 0, 0.2, 2, 0, 0, 2.5, 1, 0.3, 2, 2, 0, 1, 2.2, 0.4, 0, 2, 0.1, -0.5, 1, 0.2, 3.5, 0.5, 0, 3.5, 1.8, 0.5, 1, 1, 0.9,
  ];
  const faces = [
    [0, 1, 10, 6, 7], // pentagon
    [1, 2, 3, 4, 5, 10], // hexagon
    [2, 8, 9, 3], // quad
    [10, 5, 6], // triangle
  ];
  return makeCage(positions, faces, {
    creaseVertices: Uint32Array.from([1, 10, 2, 3]),
    creaseSharpness: Float32Array.from([1.5, 10]),
    cornerVertices: Uint32Array.from([8]),
    cornerSharpness: Float32Array.from([2.2]),
    options,
  });
}

const CAGES: [string, () => Cage][] = [
  ['creased cube', () => creasedCubeCage()],
  ['pyramid, smooth triangles', () => ({ ...pyramidCage(), options: { ...pyramidCage().options, triangles: 'smooth' } })],
  ['n-gons', () => ngonCage()],
  ['n-gons, chaikin, edge-and-corner', () => ngonCage({ creasing: 'chaikin', boundary: 'edge-and-corner' })],
];

/** The point of (k, v) from its stencil: cage vertices, and shared rows resolved through their own stencils. */
function pointOf(
  b: StencilBuilder,
  k: number,
  v: number,
  cage: Float64Array,
  numBase: number,
  memo = new Map<string, number[]>(),
): number[] {
  const key = `${k} ${v}`;
  const known = memo.get(key);
  if (known) return known;
  const s = b.get(k, v);
  const p = [0, 0, 0];
  for (let i = 0; i < s.vertices.length; i++) {
    const src = s.vertices[i]!;
    const q =
      src < numBase
        ? [cage[3 * src]!, cage[3 * src + 1]!, cage[3 * src + 2]!]
        : pointOf(b, ...b.sharedKey(src - numBase), cage, numBase, memo);
    for (let c = 0; c < 3; c++) p[c]! += s.weights[i]! * q[c]!;
  }
  memo.set(key, p);
  return p;
}

describe('StencilBuilder', () => {
  it.each(CAGES)('%s: every vertex of levels 1–3 is the refiner’s point', (_, make) => {
    const cage = make();
    const r = refineUniform(cage, 3);
    for (const shareAbove of [Number.POSITIVE_INFINITY, 3]) {
      const b = new StencilBuilder(r.levels, r.options, { shareAbove });
      const numBase = r.levels[0]!.numVertices;
      // Visited in an order that is not the levels' (finest first), so stencils build their terms' own on demand.
      for (let k = 3; k >= 1; k--) {
        const want = r.positions[k]!;
        for (let v = r.levels[k]!.numVertices - 1; v >= 0; v--) {
          const p = pointOf(b, k, v, cage.positions, numBase);
          for (let c = 0; c < 3; c++)
            expect(Math.abs(p[c]! - want[3 * v + c]!), `level ${k} vertex ${v} share ${shareAbove}`).toBeLessThan(1e-13);
        }
      }
      // Level 0: the vertex itself.
      expect(b.get(0, 4)).toEqual({ vertices: Uint32Array.of(4), weights: Float64Array.of(1) });
      expect(b.wave(0, 4)).toBe(0);
      if (shareAbove === Number.POSITIVE_INFINITY) expect(b.numShared).toBe(0);
    }
  });

  it('stencils list their sources once each, ascending, with weights summing to 1; appendTo gives the same', () => {
    const cage = ngonCage();
    const r = refineUniform(cage, 2);
    const b = new StencilBuilder(r.levels, r.options);
    for (let k = 1; k <= 2; k++) {
      for (let v = 0; v < r.levels[k]!.numVertices; v++) {
        const s = b.get(k, v);
        for (let i = 1; i < s.vertices.length; i++) expect(s.vertices[i]!).toBeGreaterThan(s.vertices[i - 1]!);
        expect(Math.abs(s.weights.reduce((a, w) => a + w, 0) - 1)).toBeLessThan(1e-14);
        const vs: number[] = [];
        const ws: number[] = [];
        b.appendTo(k, v, vs, ws);
        expect(vs).toEqual(Array.from(s.vertices));
        expect(ws).toEqual(Array.from(s.weights));
        // A copy: changing it changes nothing in the builder.
        s.weights.fill(7);
        expect(Array.from(b.get(k, v).weights)).toEqual(ws);
      }
    }
    const vs: number[] = [];
    const ws: number[] = [];
    b.appendTo(0, 9, vs, ws);
    expect([vs, ws]).toEqual([[9], [1]]);
  });

  it('the hexagon’s face point: 1/6 of each corner; its level-1 corner: the vertex rule over its faces and edges', () => {
    const cage = ngonCage();
    const r = refineUniform(cage, 1);
    const b = new StencilBuilder(r.levels, r.options);
    const nV = r.levels[0]!.numVertices;
    const face = b.get(1, nV + 1);
    expect(Array.from(face.vertices)).toEqual([1, 2, 3, 4, 5, 10]);
    for (const w of face.weights) expect(w).toBe(1 / 6);
    // Vertex 9: a boundary vertex of the quad only (the edge-only boundary rule: 3/4, 1/8, 1/8).
    const corner = b.get(1, 9);
    expect(Array.from(corner.vertices)).toEqual([3, 8, 9]);
    expect(Array.from(corner.weights)).toEqual([0.125, 0.125, 0.75]);
  });

  it('a crease vertex: only the crease neighbours and itself, no entry of weight 0 for its smooth edges', () => {
    // A 4 × 4 grid with an infinitely sharp line through row 2: vertex (2, 2) = 12 takes the crease rule.
    const positions: number[] = [];
    for (let j = 0; j <= 4; j++) for (let i = 0; i <= 4; i++) positions.push(i, j, 0);
    const faces: number[][] = [];
    for (let j = 0; j < 4; j++) for (let i = 0; i < 4; i++) faces.push([5 * j + i, 5 * j + i + 1, 5 * j + i + 6, 5 * j + i + 5]);
    const cage = makeCage(positions, faces, {
      creaseVertices: Uint32Array.from([10, 11, 11, 12, 12, 13, 13, 14]),
      creaseSharpness: Float32Array.from([10, 10, 10, 10]),
    });
    const r = refineUniform(cage, 1);
    const s = new StencilBuilder(r.levels, r.options).get(1, 12);
    expect(Array.from(s.vertices)).toEqual([11, 12, 13]);
    expect(Array.from(s.weights)).toEqual([0.125, 0.75, 0.125]);
  });

  it('shared rows: a stencil above shareAbove entries is named once, as a source past the cage vertices, in a later wave', () => {
    const cage = ngonCage();
    const r = refineUniform(cage, 3);
    const shareAbove = 4;
    const b = new StencilBuilder(r.levels, r.options, { shareAbove });
    const numBase = r.levels[0]!.numVertices;
    const plain = new StencilBuilder(r.levels, r.options);
    let named = 0;
    for (let k = 1; k <= 3; k++) {
      for (let v = 0; v < r.levels[k]!.numVertices; v++) {
        const s = b.get(k, v);
        let wave = 0;
        for (const src of s.vertices) {
          if (src < numBase) continue;
          named++;
          const [sk, sv] = b.sharedKey(src - numBase);
          // A shared row is a stencil of more than shareAbove entries.
          expect(plain.get(sk, sv).vertices.length).toBeGreaterThan(shareAbove);
          expect(b.get(sk, sv).vertices.length).toBeGreaterThan(shareAbove);
          // Of a coarser level (copied along with a small stencil that named it), or of this level's face points.
          const facePoint = sv >= r.levels[k - 1]!.numVertices && sv < r.levels[k - 1]!.numVertices + r.levels[k - 1]!.numFaces;
          expect(sk < k || (sk === k && facePoint), `${k} ${sk} ${sv}`).toBe(true);
          wave = Math.max(wave, b.wave(sk, sv) + 1);
        }
        expect(b.wave(k, v), `level ${k} vertex ${v}`).toBe(wave);
        // The stencils that name no shared row are the plain ones.
        if (wave === 0) expect(s).toEqual(plain.get(k, v));
      }
    }
    expect(b.numShared).toBeGreaterThan(1);
    expect(named).toBeGreaterThan(b.numShared);
    // Each shared row is named by one index: keys distinct.
    const keys = new Set(Array.from({ length: b.numShared }, (_, i) => b.sharedKey(i).join(' ')));
    expect(keys.size).toBe(b.numShared);
  });

  it('many stencils and entries: the builder’s tables grow (a 20 × 20 grid to level 2)', () => {
    const n = 20;
    const positions: number[] = [];
    for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) positions.push(i, j, Math.sin(i + 2 * j));
    const faces: number[][] = [];
    for (let j = 0; j < n; j++)
      for (let i = 0; i < n; i++) faces.push([j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i]);
    const cage = makeCage(positions, faces);
    const r = refineUniform(cage, 2);
    const b = new StencilBuilder(r.levels, r.options);
    const want = r.positions[2]!;
    for (let v = 0; v < r.levels[2]!.numVertices; v++) {
      const p = pointOf(b, 2, v, cage.positions, r.levels[0]!.numVertices);
      for (let c = 0; c < 3; c++) expect(Math.abs(p[c]! - want[3 * v + c]!)).toBeLessThan(1e-13);
    }
  });

  it('a pole of 60 faces with shared rows: the accumulator grows past the cage vertices', () => {
    const n = 60;
    const positions = [0, 0, 1];
    for (let k = 0; k < 2 * n; k++) positions.push(Math.cos((Math.PI * k) / n), Math.sin((Math.PI * k) / n), 0);
    const faces: number[][] = [];
    for (let k = 0; k < n; k++) faces.push([0, 1 + 2 * k, 2 + 2 * k, 1 + ((2 * k + 2) % (2 * n))]);
    const cage = makeCage(positions, faces);
    const r = refineUniform(cage, 2);
    const b = new StencilBuilder(r.levels, r.options, { shareAbove: 2 });
    const numBase = r.levels[0]!.numVertices;
    for (let k = 1; k <= 2; k++) {
      const want = r.positions[k]!;
      for (let v = 0; v < r.levels[k]!.numVertices; v++) {
        const p = pointOf(b, k, v, cage.positions, numBase);
        for (let c = 0; c < 3; c++) expect(Math.abs(p[c]! - want[3 * v + c]!)).toBeLessThan(1e-13);
      }
    }
    expect(b.numShared).toBeGreaterThan(numBase);
  });
});

describe('the appliers', () => {
  it('applyStencilRows: row i at dst[3(at + i)], in place reading earlier rows', () => {
    const src = Float64Array.from([1, 2, 3, 10, 20, 30, -1, 0, 5]);
    const dst = new Float64Array(18).fill(9);
    applyStencilRows([0, 2, 3, 3], [0, 1, 2], [0.5, 0.25, 2], src, dst, 1);
    // Rows 1, 2, 3 (the last empty: zeros); nothing written before or after them.
    expect(Array.from(dst)).toEqual([9, 9, 9, 3, 6, 9, -2, 0, 10, 0, 0, 0, 9, 9, 9, 9, 9, 9]);
    // In place: row 1 reads the point row 0 wrote (point 3).
    const pts = Float64Array.from([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 7, 7, 7]);
    applyStencilRows([0, 3, 5], [0, 1, 2, 3, 0], [0.5, 0.25, 0.25, 2, -1], pts, pts, 3);
    expect(Array.from(pts.subarray(9))).toEqual([0.5, 0.25, 0.25, 0, 0.5, 0.5, 7, 7, 7]);
    applyStencilRows([0], [], [], src, dst);
    applyStencilRows([], [], [], src, dst);
  });

  it('applyPlanStencils: cage sources below numBase, earlier points above; weights through shared rows', () => {
    const cage = Float64Array.from([1, 0, 2, 0, 2, -4]);
    const points = new Float64Array(12).fill(5);
    applyPlanStencils(
      {
        numBaseVertices: 2,
        stencilOffsets: Uint32Array.from([0, 2, 4, 5]),
        stencilVertices: Uint32Array.from([0, 1, 2, 1, 3]),
        // Row 0 and row 1 share the weights [0.5, 0.5]; row 2 reads weight 3.
        stencilWeightOffsets: Uint32Array.from([0, 0, 2]),
        stencilWeightRows: Float64Array.from([0.5, 0.5, 3]),
      },
      cage,
      points,
    );
    // Point 0 = (cage 0 + cage 1) / 2; point 1 = (point 0 + cage 1) / 2; point 2 = 3 · point 1.
    expect(Array.from(points)).toEqual([0.5, 1, -1, 0.25, 1.5, -2.5, 0.75, 4.5, -7.5, 5, 5, 5]);
  });

  it('stencilEntryWeights: one weight per entry, the shared rows expanded', () => {
    const w = stencilEntryWeights({
      stencilOffsets: Uint32Array.from([0, 2, 2, 5]),
      stencilWeightOffsets: Uint32Array.from([3, 0, 0]),
      stencilWeightRows: Float64Array.from([0.25, 0.5, 0.25, 0.6, 0.4]),
    });
    expect(Array.from(w)).toEqual([0.6, 0.4, 0.25, 0.5, 0.25]);
    expect(
      stencilEntryWeights({
        stencilOffsets: new Uint32Array(0),
        stencilWeightOffsets: new Uint32Array(0),
        stencilWeightRows: new Float64Array(0),
      }).length,
    ).toBe(0);
    expect(
      stencilEntryWeights({
        stencilOffsets: Uint32Array.from([0]),
        stencilWeightOffsets: new Uint32Array(0),
        stencilWeightRows: new Float64Array(0),
      }).length,
    ).toBe(0);
  });
});
