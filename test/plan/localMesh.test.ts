/**
 * Local meshes as small cages (src/plan/localMesh.ts): a plan's stored local mesh comes back
 * field by field (faces, crease and corner tags, zero or given positions, the options given),
 * and a neighbourhood of a level is numbered by first use with that level's edge and vertex
 * sharpness as its tags — checked by hand on a 3 × 3 grid.
 */
import { describe, expect, it } from 'vitest';
import { creasedCubeCage, pyramidCage } from '../../src/mesh/builtin.js';
import { type SubdivisionOptions, makeCage } from '../../src/mesh/cage.js';
import { neighbourhoodCage, planLocalCage } from '../../src/plan/localMesh.js';
import { buildPlan } from '../../src/plan/plan.js';
import { buildTopology } from '../../src/topology/build.js';

const OPTIONS: SubdivisionOptions = { boundary: 'edge-and-corner', creasing: 'chaikin', triangles: 'smooth' };

describe('planLocalCage', () => {
  it.each([
    ['creased cube', creasedCubeCage, true],
    ['pyramid', pyramidCage, false],
  ])("the %s's local meshes, each from its own ranges of the plan's tables", (_, make, tagged) => {
    const plan = buildPlan(make());
    const meshes = plan.localCenter.length;
    expect(meshes).toBeGreaterThan(2);
    let creased = 0;
    let cornered = 0;
    for (let m = 0; m < meshes; m++) {
      const v0 = plan.localVertexOffsets[m]!;
      const nv = plan.localVertexOffsets[m + 1]! - v0;
      const positions = Float64Array.from({ length: 3 * nv }, (_, i) => 0.25 * i - m);
      for (const P of [null, positions]) {
        const cage = planLocalCage(plan, m, P, OPTIONS);
        expect(Array.from(cage.positions)).toEqual(P ? Array.from(positions) : new Array(3 * nv).fill(0));
        expect(cage.options).toEqual(OPTIONS);
        const f0 = plan.localFaceOffsets[m]!;
        const f1 = plan.localFaceOffsets[m + 1]!;
        expect(cage.faceOffsets.length - 1).toBe(f1 - f0);
        for (let f = f0; f < f1; f++) {
          const a = plan.localFaceVertexOffsets[f]!;
          const b = plan.localFaceVertexOffsets[f + 1]!;
          const k = cage.faceOffsets[f - f0]!;
          expect(cage.faceOffsets[f - f0 + 1]! - k).toBe(b - a);
          expect(Array.from(cage.faceVertices.subarray(k, k + b - a))).toEqual(Array.from(plan.localFaceVertices.subarray(a, b)));
        }
        for (const x of cage.faceVertices) expect(x).toBeLessThan(nv);
        const c0 = plan.localCreaseOffsets[m]!;
        const c1 = plan.localCreaseOffsets[m + 1]!;
        expect(Array.from(cage.creaseVertices)).toEqual(Array.from(plan.localCreaseVertices.subarray(2 * c0, 2 * c1)));
        expect(Array.from(cage.creaseSharpness)).toEqual(Array.from(plan.localCreaseSharpness.subarray(c0, c1)));
        const k0 = plan.localCornerOffsets[m]!;
        const k1 = plan.localCornerOffsets[m + 1]!;
        expect(Array.from(cage.cornerVertices)).toEqual(Array.from(plan.localCornerVertices.subarray(k0, k1)));
        expect(Array.from(cage.cornerSharpness)).toEqual(Array.from(plan.localCornerSharpness.subarray(k0, k1)));
        if (c1 > c0) creased++;
        if (k1 > k0) cornered++;
      }
    }
    // The tables' ranges differ from mesh to mesh (a mix-up of meshes would show).
    expect(plan.localVertexOffsets[meshes]).toBeGreaterThan(plan.localVertexOffsets[1]!);
    expect(creased > 0).toBe(tagged);
    expect(cornered > 0).toBe(tagged);
  });
});

describe('neighbourhoodCage', () => {
  /** A 3 × 3 grid of quads: vertex (i, j) is 4j + i at (i, j, ij/2); face (i, j) is 3j + i. */
  function grid() {
    const positions: number[] = [];
    for (let j = 0; j < 4; j++) for (let i = 0; i < 4; i++) positions.push(i, j, (i * j) / 2);
    const faces: number[][] = [];
    for (let j = 0; j < 3; j++) for (let i = 0; i < 3; i++) faces.push([4 * j + i, 4 * j + i + 1, 4 * j + i + 5, 4 * j + i + 4]);
    const cage = makeCage(positions, faces, {
      // A crease inside the neighbourhood (5–6) and one outside it (2–3); a corner in it (5) and outside (15).
      creaseVertices: Uint32Array.from([5, 6, 2, 3]),
      creaseSharpness: Float32Array.from([2, 3]),
      cornerVertices: Uint32Array.from([5, 15]),
      cornerSharpness: Float32Array.from([1.5, 4]),
    });
    return { P: cage.positions, level: buildTopology(cage).level };
  }
  const sortedCreases = (v: Uint32Array, s: Float32Array) =>
    Array.from(s, (x, k) => [Math.min(v[2 * k]!, v[2 * k + 1]!), Math.max(v[2 * k]!, v[2 * k + 1]!), x]).sort(
      (a, b) => a[0]! - b[0]! || a[1]! - b[1]!,
    );

  it('numbers vertices by first use, keeps the sharp edges and vertices among its faces, copies positions', () => {
    const { P, level } = grid();
    // Faces (1, 1) then (0, 0): [5, 6, 10, 9] and [0, 1, 5, 4].
    const { cage, localOf, faceOf } = neighbourhoodCage(level, [4, 0], P, OPTIONS);
    expect([...localOf]).toEqual([
      [5, 0],
      [6, 1],
      [10, 2],
      [9, 3],
      [0, 4],
      [1, 5],
      [4, 6],
    ]);
    expect([...faceOf]).toEqual([
      [4, 0],
      [0, 1],
    ]);
    expect(Array.from(cage.faceOffsets)).toEqual([0, 4, 8]);
    expect(Array.from(cage.faceVertices)).toEqual([0, 1, 2, 3, 4, 5, 0, 6]);
    // Level vertices 5, 6, 10, 9, 0, 1, 4 at (i, j, ij/2).
    expect(Array.from(cage.positions)).toEqual([1, 1, 0.5, 2, 1, 1, 2, 2, 2, 1, 2, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0]);
    // The crease 5–6 and the two boundary edges of face (0, 0) (0–1, 4–0: infinitely sharp, 10);
    // not 2–3, whose faces are not in it.
    expect(sortedCreases(cage.creaseVertices, cage.creaseSharpness)).toEqual([
      [0, 1, 2],
      [4, 5, 10],
      [4, 6, 10],
    ]);
    expect(Array.from(cage.cornerVertices)).toEqual([0]);
    expect(Array.from(cage.cornerSharpness)).toEqual([1.5]);
    expect(cage.options).toEqual(OPTIONS);
  });

  it('without positions: zeros, the same topology and tags', () => {
    const { P, level } = grid();
    const a = neighbourhoodCage(level, [4, 0], P, OPTIONS).cage;
    const b = neighbourhoodCage(level, [4, 0], null, OPTIONS).cage;
    expect(Array.from(b.positions)).toEqual(new Array(21).fill(0));
    expect(b.faceVertices).toEqual(a.faceVertices);
    expect(b.creaseVertices).toEqual(a.creaseVertices);
    expect(b.cornerSharpness).toEqual(a.cornerSharpness);
  });

  it('a neighbourhood away from the boundary: one crease, the corner at 5 and the one at 15 (its last vertex)', () => {
    const { P, level } = grid();
    // Faces (1, 2) and (2, 2): [9, 10, 14, 13], [10, 11, 15, 14].
    const { cage, localOf } = neighbourhoodCage(level, [7, 8], P, OPTIONS);
    expect([...localOf.keys()]).toEqual([9, 10, 14, 13, 11, 15]);
    expect(Array.from(cage.cornerVertices)).toEqual([5]);
    expect(Array.from(cage.cornerSharpness)).toEqual([4]);
    // Only boundary edges are sharp here: 13–14, 14–15, 15–11.
    expect(sortedCreases(cage.creaseVertices, cage.creaseSharpness)).toEqual([
      [2, 3, 10],
      [2, 5, 10],
      [4, 5, 10],
    ]);
    expect(Array.from(cage.positions.subarray(15, 18))).toEqual([3, 3, 4.5]);
  });
});
