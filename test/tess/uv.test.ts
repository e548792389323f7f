/**
 * UVs of a tessellation (src/tess/uv.ts): the UV cage tessellated with the mesh's layout gives
 * one UV index per triangle corner. Checked: the same triangles as the position tessellation;
 * each corner's UV is the limit UV (UVEvaluator) at that corner's (ptex, u, v); UV vertices are
 * shared where the UVs are continuous and split on seams (a position vertex on a seam has
 * several UV vertices, with different UVs), positions untouched; adaptive with carried factors.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { tessellateUVAdaptive, tessellateUVUniform, uvFactors } from '../../src/tess/uv.js';
import { buildTopology } from '../../src/topology/build.js';
import { UV_CUBE } from '../helpers.js';

describe('UV tessellation', () => {
  const { cage } = parseObj(UV_CUBE);
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const ev = new LimitEvaluator(plan, cage.positions);
  const uvEv = new UVEvaluator(cage);
  const uvBase = buildTopology(uvEv.uv.cage).level;
  const uvLimit = new LimitEvaluator(uvEv.plan, uvEv.uv.cage.positions);

  for (const K of [1, 2, 5]) {
    it(`K = ${K}: one UV per triangle corner, at that corner's sample`, () => {
      const mesh = tessellateUniform(plan, base, ev, K);
      const t = tessellateUVUniform(uvEv.plan, uvBase, uvLimit, K);
      expect(t.uvTriangles.length).toBe(mesh.triangles.length);
      const out = new Float64Array(6);
      let tri = 0;
      for (let f = 0; f < 6; f++) {
        for (let j = 0; j < K; j++) {
          for (let i = 0; i < K; i++) {
            const cell = [
              [i, j],
              [i + 1, j],
              [i + 1, j + 1],
              [i, j],
              [i + 1, j + 1],
              [i, j + 1],
            ];
            for (let c = 0; c < 6; c++) {
              const [a, b] = cell[c]!;
              uvEv.evaluate(f, a! / K, b! / K, out);
              const w = t.uvTriangles[3 * tri + c]!;
              expect(Math.abs(t.uvs[2 * w]! - out[0]!) + Math.abs(t.uvs[2 * w + 1]! - out[1]!)).toBeLessThan(1e-12);
            }
            tri += 2;
          }
        }
      }
    });
  }

  it('UV vertices split on seams only; positions stay shared', () => {
    const K = 4;
    const mesh = tessellateUniform(plan, base, ev, K);
    const t = tessellateUVUniform(uvEv.plan, uvBase, uvLimit, K);
    const uvOf = new Map<number, Set<number>>();
    for (let k = 0; k < mesh.triangles.length; k++) {
      const s = uvOf.get(mesh.triangles[k]!) ?? new Set<number>();
      s.add(t.uvTriangles[k]!);
      uvOf.set(mesh.triangles[k]!, s);
    }
    let split = 0;
    for (const s of uvOf.values()) {
      if (s.size < 2) continue;
      split++;
      const w = [...s];
      for (let i = 1; i < w.length; i++) {
        expect(Math.abs(t.uvs[2 * w[i]!]! - t.uvs[2 * w[0]!]!) + Math.abs(t.uvs[2 * w[i]! + 1]! - t.uvs[2 * w[0]! + 1]!)).toBeGreaterThan(
          1e-6,
        );
      }
    }
    // 7 seam edges of K − 1 samples each, and the 6 cube corners with more than one uv (3 and 4 have one).
    expect(split).toBe(7 * (K - 1) + 6);
    expect(t.uvs.length / 2).toBeGreaterThan(mesh.positions.length / 3);
  });

  it('adaptive: the mesh factors carried to the UV cage give the same triangles', () => {
    const edge = new Uint32Array(base.numEdges).map((_, e) => 1 + (e % 4));
    const face = new Uint32Array(base.numFaces).map((_, f) => (f === 2 ? 0 : 2 + f));
    const mesh = tessellateAdaptive(plan, base, ev, { edge, face });
    const t = tessellateUVAdaptive(uvEv.plan, uvBase, uvLimit, base, { edge, face });
    expect(t.uvTriangles.length).toBe(mesh.triangles.length);
    // uvFactors: each UV edge gets its mesh edge's factor, the face factors are a copy.
    const carried = uvFactors(base, uvBase, { edge, face });
    for (let k = 0; k < uvBase.faceEdges.length; k++) expect(carried.edge[uvBase.faceEdges[k]!]).toBe(edge[base.faceEdges[k]!]);
    expect(carried.face).not.toBe(face);
    expect(Array.from(carried.face)).toEqual(Array.from(face));
    // Every UV index is in range and its UV inside the layout's box.
    for (const w of t.uvTriangles) {
      expect(w).toBeLessThan(t.uvs.length / 2);
      expect(t.uvs[2 * w]!).toBeGreaterThanOrEqual(0);
      expect(t.uvs[2 * w]!).toBeLessThanOrEqual(1);
    }
  });
});
