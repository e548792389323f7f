/**
 * Hard edges (src/tess/hardEdges.ts): the normal cage splits a cage vertex into its sides and
 * the crease edges per face; the mesh's layout on it, evaluated by the mesh's evaluator, is a
 * normal index stream triangle for triangle the mesh's. Checked: (a) each triangle corner's
 * normal is the one-sided limit normal of that triangle's ptex face at that corner's sample
 * (LimitEvaluator) — where the shared normal of the position mesh is not (the test would see a
 * soft hard edge); (b) the positions stay one closed indexed mesh and the welded vertices copy
 * them bit for bit; (c) semisharp creases and corners keep one normal; adaptive output carries
 * the mesh's factors; OBJ and glTF write the split normals.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { DisplacedEvaluator } from '../../src/eval/displacement.js';
import { UVEvaluator, buildUVPlan } from '../../src/eval/uv.js';
import { creasedCubeCage, cubeCage, torusCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { splitTessellation } from '../../src/mesh/gltf.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import { type AdaptiveFactors, tessellateAdaptive } from '../../src/tess/adaptive.js';
import {
  type NormalTessellation,
  normalCage,
  tessellateNormalsAdaptive,
  tessellateNormalsUniform,
  weldNormals,
} from '../../src/tess/hardEdges.js';
import { type Tessellation, tessellateUniform } from '../../src/tess/uniform.js';
import { tessellateUVAdaptive, tessellateUVUniform } from '../../src/tess/uv.js';
import { weldShadedUVs } from '../../src/tess/uvWeld.js';
import { buildTopology } from '../../src/topology/build.js';
import { proceduralMap } from '../gpu/device.js';

const SHARED = '../shared/meshes/opensubdiv';
/**
 * Largest angle (rad) between a displaced corner's normal and its own face's displaced normal
 * there, split or unsplit vertex alike: the displaced normal comes from one-sided differences
 * inside the owner face (DisplacedEvaluator.CORNER_STEP), which the faces of one side see from
 * their own directions — measured at K = 4 on catmark_cube_creases2: split 0.23 / 0.34, unsplit
 * 0.25 / 0.32 (scalar / vector map), against 2.9 / 2.1 for the shared normal at the split ones.
 */
const SPLIT_DISPLACED = 0.4;

/** The cube with every edge infinitely sharp: every cage vertex a corner of three sides. */
function sharpCube(): Cage {
  const c = cubeCage();
  const { level } = buildTopology(c);
  c.creaseVertices = level.edgeVertices.slice();
  c.creaseSharpness = new Float32Array(level.numEdges).fill(10);
  return c;
}

function shared(name: string): Cage {
  return parseObj(readFileSync(`${SHARED}/${name}.obj`, 'utf8')).cage;
}

/** (ptex, u, v) of every triangle corner of a uniform tessellation of an all-quad cage without holes. */
function cornerSamples(numFaces: number, K: number): Float64Array {
  const out = new Float64Array(3 * 6 * K * K * numFaces);
  let w = 0;
  for (let f = 0; f < numFaces; f++) {
    for (let j = 0; j < K; j++) {
      for (let i = 0; i < K; i++) {
        const a = [i, j];
        const b = [i + 1, j];
        const c = [i + 1, j + 1];
        const d = [i, j + 1];
        for (const p of [a, b, c, a, c, d]) {
          out[w++] = f;
          out[w++] = p[0]! / K;
          out[w++] = p[1]! / K;
        }
      }
    }
  }
  return out;
}

const angle = (a: ArrayLike<number>, i: number, b: ArrayLike<number>, j: number): number => {
  const [ax, ay, az] = [a[i]!, a[i + 1]!, a[i + 2]!];
  const [bx, by, bz] = [b[j]!, b[j + 1]!, b[j + 2]!];
  const d = ax * bx + ay * by + az * bz;
  return Math.atan2(Math.hypot(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx), d);
};

/** Largest angle between each corner's normal (split, or the mesh's shared one) and its own face's limit normal there. */
function cornerErrors(
  cage: Cage,
  K: number,
): { split: number; shared: number; mesh: Tessellation; normals: NormalTessellation; ev: LimitEvaluator } {
  const plan = buildPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  const mesh = tessellateUniform(plan, plan.base, ev, K);
  const normals = tessellateNormalsUniform(plan, normalCage(plan.base), ev, K);
  const samples = cornerSamples(plan.base.numFaces, K);
  const s = new Float64Array(12);
  let split = 0;
  let sharedErr = 0;
  for (let c = 0; c < mesh.triangles.length; c++) {
    ev.evaluate(samples[3 * c]!, samples[3 * c + 1]!, samples[3 * c + 2]!, s);
    split = Math.max(split, angle(normals.normals, 3 * normals.normalTriangles[c]!, s, 9));
    sharedErr = Math.max(sharedErr, angle(mesh.normals, 3 * mesh.triangles[c]!, s, 9));
  }
  return { split, shared: sharedErr, mesh, normals, ev };
}

/** Every undirected edge of the triangles used exactly twice, in opposite directions: closed as indexed. */
function expectClosed(triangles: Uint32Array): void {
  const seen = new Map<string, number>();
  for (let t = 0; t < triangles.length; t += 3) {
    for (let c = 0; c < 3; c++) {
      const a = triangles[t + c]!;
      const b = triangles[t + ((c + 1) % 3)]!;
      const key = `${a},${b}`;
      seen.set(key, (seen.get(key) ?? 0) + 1);
    }
  }
  let bad = 0;
  for (const [key, n] of seen) {
    const [a, b] = key.split(',');
    if (n !== 1 || seen.get(`${b},${a}`) !== 1) bad++;
  }
  expect(bad).toBe(0);
}

describe('normal cage', () => {
  it('splits every corner of the sharp cube into its three faces and every edge in two', () => {
    const base = buildTopology(sharpCube()).level;
    const n = normalCage(base);
    expect(n.split).toBe(true);
    expect(n.level.numVertices).toBe(24);
    expect(n.level.numEdges).toBe(24);
    for (let s = 0; s < n.level.numVertices; s++) expect(n.level.vertexFaceOffsets[s + 1]! - n.level.vertexFaceOffsets[s]!).toBe(1);
  });

  it('keeps semisharp creases and finite corners whole', () => {
    for (const cage of [creasedCubeCage(2.5), creasedCubeCage(9.9), shared('catmark_cube_corner2')]) {
      const base = buildTopology(cage).level;
      const n = normalCage(base);
      expect(n.split).toBe(false);
      expect(n.level.faceVertices).toEqual(base.faceVertices);
      expect(n.level.faceEdges).toEqual(base.faceEdges);
    }
  });

  it('splits an infinitely sharp crease line into its two sides, a corner into its faces', () => {
    // catmark_cube_creases2: 11 edges at 10 and edge 3–5 at 0.1; vertices 3 and 5 are crease
    // vertices (two sides), the other six corners (three sharp edges: one side per face).
    const base = buildTopology(shared('catmark_cube_creases2')).level;
    const n = normalCage(base);
    const sides = new Uint32Array(base.numVertices);
    for (const v of n.meshVertex) sides[v]!++;
    expect(Array.from(sides)).toEqual([3, 3, 3, 2, 3, 2, 3, 3]);
    // The semisharp edge 3–5 is one normal-cage edge (both its faces on one side at each end).
    const e35 = Array.from({ length: base.numEdges }, (_, e) => e).find((e) => {
      const a = base.edgeVertices[2 * e]!;
      const b = base.edgeVertices[2 * e + 1]!;
      return (a === 3 && b === 5) || (a === 5 && b === 3);
    })!;
    expect(Array.from(n.meshEdge).filter((e) => e === e35).length).toBe(1);
    // A corner vertex of valence 3: catmark_cube_corner4 (vertex 0 at 10).
    const c4 = normalCage(buildTopology(shared('catmark_cube_corner4')).level);
    expect(c4.level.numVertices).toBe(8 + 2);
    // Its three edges are smooth: each stays one edge (one normal along its interior samples).
    expect(c4.level.numEdges).toBe(12);
  });
});

describe('split normals', () => {
  for (const [name, cage] of [
    ['the sharp cube', sharpCube()],
    ['catmark_cube_creases2', shared('catmark_cube_creases2')],
    ['catmark_cube_corner4', shared('catmark_cube_corner4')],
  ] as const) {
    it(`${name}: every corner has its own face's one-sided limit normal; positions shared and closed`, () => {
      const K = 4;
      const r = cornerErrors(cage, K);
      expect(r.split).toBeLessThan(1e-9);
      // The shared normal of the position mesh is one side's only: off by a right angle-ish on the other.
      expect(r.shared).toBeGreaterThan(0.3);
      expectClosed(r.mesh.triangles);
      const welded = weldNormals(r.mesh, r.normals);
      expect(welded.indices).toEqual(r.normals.normalTriangles);
      // Split vertices: several normal vertices on one mesh vertex, positions bit-identical copies.
      const perMesh = new Map<number, Set<number>>();
      for (let c = 0; c < r.mesh.triangles.length; c++) {
        const m = r.mesh.triangles[c]!;
        const t = r.normals.normalTriangles[c]!;
        if (!perMesh.has(m)) perMesh.set(m, new Set());
        perMesh.get(m)!.add(t);
        for (let k = 0; k < 3; k++) expect(welded.vertices[6 * t + k]).toBe(Math.fround(r.mesh.positions[3 * m + k]!));
      }
      expect([...perMesh.values()].some((s) => s.size >= 2)).toBe(true);
    });
  }

  it('a corner whose sector has two faces (three sharp edges of four): each face its own normal', () => {
    // The torus is curved at every vertex: at a corner the one-sided normals of two faces
    // joined by a soft edge differ (chord tangents), so the corner splits per face, not per sector.
    const cage = torusCage();
    const { level } = buildTopology(cage);
    const k0 = level.vertexEdgeOffsets[0]!;
    const sharp = [0, 1, 2].map((i) => level.vertexEdges[k0 + i]!);
    cage.creaseVertices = Uint32Array.from(sharp.flatMap((e) => [level.edgeVertices[2 * e]!, level.edgeVertices[2 * e + 1]!]));
    cage.creaseSharpness = new Float32Array(3).fill(10);
    const n = normalCage(buildTopology(cage).level);
    expect(Array.from(n.meshVertex).filter((v) => v === 0).length).toBe(4);
    const r = cornerErrors(cage, 2);
    expect(r.split).toBeLessThan(1e-9);
  });

  it('semisharp: the normal stream is the mesh’s own (one normal per position)', () => {
    const cage = creasedCubeCage(2.5);
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const mesh = tessellateUniform(plan, plan.base, ev, 6);
    const n = tessellateNormalsUniform(plan, normalCage(plan.base), ev, 6);
    expect(n.normalTriangles).toEqual(mesh.triangles);
    expect(n.normals).toEqual(mesh.normals);
  });

  it('adaptive: the mesh’s factors on the normal cage; at uniform factors the uniform normals', () => {
    const cage = shared('catmark_cube_creases2');
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const nc = normalCage(plan.base);
    const K = 4;
    const uniformFactors: AdaptiveFactors = {
      edge: new Uint32Array(plan.base.numEdges).fill(K),
      face: new Uint32Array(plan.base.numFaces).fill(K),
    };
    const a = tessellateNormalsAdaptive(plan, nc, ev, uniformFactors);
    const u = tessellateNormalsUniform(plan, nc, ev, K);
    expect(a.normals).toEqual(u.normals); // the vertices are uniform's bit for bit (adaptive.ts header); the strips differ
    // Uneven factors: the weld holds (every normal vertex on one mesh vertex) and the split positions agree.
    const factors: AdaptiveFactors = {
      edge: Uint32Array.from({ length: plan.base.numEdges }, (_, e) => 1 + (e % 5)),
      face: Uint32Array.from({ length: plan.base.numFaces }, (_, f) => 2 + (f % 4)),
    };
    const mesh = tessellateAdaptive(plan, plan.base, ev, factors);
    const n = tessellateNormalsAdaptive(plan, nc, ev, factors);
    expect(n.normalTriangles.length).toBe(mesh.triangles.length);
    const w = weldNormals(mesh, n);
    expect(w.vertices.length / 6).toBe(n.normals.length / 3);
    expect(n.normals.length).toBeGreaterThan(mesh.normals.length);
    expectClosed(mesh.triangles);
  });

  it('OBJ writes v//vn with a normal index per corner, glTF one vertex per (position, normal)', () => {
    const cage = sharpCube();
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const mesh = tessellateUniform(plan, plan.base, ev, 1);
    const n = tessellateNormalsUniform(plan, normalCage(plan.base), ev, 1);
    const faces: number[][] = [];
    for (let t = 0; t < mesh.triangles.length; t += 3) faces.push([mesh.triangles[t]!, mesh.triangles[t + 1]!, mesh.triangles[t + 2]!]);
    const text = writeObj(makeCage(mesh.positions, faces), { normals: n.normals, faceNormals: n.normalTriangles });
    const lines = text.split('\n');
    expect(lines.filter((l) => l.startsWith('v ')).length).toBe(8);
    expect(lines.filter((l) => l.startsWith('vn ')).length).toBe(24);
    const f0 = lines.find((l) => l.startsWith('f '))!;
    const [, ...corners] = f0.split(' ');
    expect(corners.map((c) => c.split('//').map(Number))).toEqual(
      [0, 1, 2].map((c) => [mesh.triangles[c]! + 1, n.normalTriangles[c]! + 1]),
    );
    const parts = [{ path: '/cube', firstVertex: 0, numVertices: 8 }];
    const g = splitTessellation(cage, parts, mesh, undefined, n);
    expect(g.meshes[0]!.positions.length / 3).toBe(24);
    expect(splitTessellation(cage, parts, mesh).meshes[0]!.positions.length / 3).toBe(8);
  });
});

describe('split normals of a displaced surface', () => {
  // catmark_cube_creases2 with UVs, displaced by test/gpu/device.ts's procedural map.
  const cage = shared('catmark_cube_creases2');
  const plan = buildPlan(cage);
  for (const vector of [false, true]) {
    it(`${vector ? 'vector' : 'scalar'} map: each corner its own side's displaced normal; positions the displaced mesh's`, () => {
      const K = 4;
      const ev = new DisplacedEvaluator(
        new LimitEvaluator(plan, cage.positions),
        new UVEvaluator(cage),
        proceduralMap(64, vector ? 3 : 1),
        {
          scale: 0.15,
          vector,
        },
      );
      const mesh = tessellateUniform(plan, plan.base, ev, K);
      const normals = tessellateNormalsUniform(plan, normalCage(plan.base), ev, K);
      expect(normals.normalTriangles.length).toBe(mesh.triangles.length);
      const samples = cornerSamples(plan.base.numFaces, K);
      const s = new Float64Array(12);
      // Mesh vertices carrying more than one normal vertex: the split ones.
      const sides = new Map<number, Set<number>>();
      for (let c = 0; c < mesh.triangles.length; c++)
        (sides.get(mesh.triangles[c]!) ?? sides.set(mesh.triangles[c]!, new Set()).get(mesh.triangles[c]!)!).add(
          normals.normalTriangles[c]!,
        );
      let split = 0;
      let sharedErr = 0;
      let soft = 0;
      for (let c = 0; c < mesh.triangles.length; c++) {
        ev.evaluate(samples[3 * c]!, samples[3 * c + 1]!, samples[3 * c + 2]!, s);
        const e = angle(normals.normals, 3 * normals.normalTriangles[c]!, s, 9);
        if (sides.get(mesh.triangles[c]!)!.size < 2) soft = Math.max(soft, e);
        else {
          split = Math.max(split, e);
          sharedErr = Math.max(sharedErr, angle(mesh.normals, 3 * mesh.triangles[c]!, s, 9));
        }
      }
      // Each side's normal is its owner face's displaced normal (one-sided differences from
      // inside that face): the other faces of the side see it as closely at the split vertices
      // as all faces of an unsplit vertex see theirs; the shared normal is the other side's.
      expect(split).toBeLessThan(SPLIT_DISPLACED);
      expect(soft).toBeLessThan(SPLIT_DISPLACED);
      expect(sharedErr).toBeGreaterThan(1);
      expectClosed(mesh.triangles);
      const welded = weldNormals(mesh, normals);
      for (let c = 0; c < mesh.triangles.length; c++) {
        const m = mesh.triangles[c]!;
        const t = normals.normalTriangles[c]!;
        for (let k = 0; k < 3; k++) expect(welded.vertices[6 * t + k]).toBe(Math.fround(mesh.positions[3 * m + k]!));
      }
    });
  }
});

describe('the textured normal cage (hard edges and UV seams both)', () => {
  // catmark_cube_creases2: UV seams, infinitely sharp and semisharp creases.
  const cage = shared('catmark_cube_creases2');
  const plan = buildPlan(cage);
  const uv = buildUVPlan(cage);
  const ev = new LimitEvaluator(plan, cage.positions);
  const uvEv = new LimitEvaluator(uv.plan, uv.uv.cage.positions);

  it('is exactly the (normal side, UV vertex) pairs of the corners, uniform and adaptive', () => {
    const nc = normalCage(plan.base);
    const tc = normalCage(plan.base, uv.plan.base);
    expect(tc.split).toBe(true);
    const edge = Uint32Array.from({ length: plan.base.numEdges }, (_, i) => 1 + ((5 * i) % 4));
    const factors: AdaptiveFactors = { edge, face: Uint32Array.from({ length: plan.base.numFaces }, (_, i) => 2 + (i % 3)) };
    for (const K of [1, 3, 4]) {
      const normals = tessellateNormalsUniform(plan, nc, ev, K);
      const both = tessellateNormalsUniform(plan, tc, ev, K);
      const uvs = tessellateUVUniform(uv.plan, uv.plan.base, uvEv, K);
      const cases = [
        { normals, both, uvs: uvs.uvTriangles },
        {
          normals: tessellateNormalsAdaptive(plan, nc, ev, factors),
          both: tessellateNormalsAdaptive(plan, tc, ev, factors),
          uvs: tessellateUVAdaptive(uv.plan, uv.plan.base, uvEv, plan.base, factors).uvTriangles,
        },
      ];
      for (const c of cases) {
        // Each textured-normal vertex is one (normal vertex, UV vertex) pair, and each pair one vertex.
        const pairOf = new Map<number, string>();
        const vertexOf = new Map<string, number>();
        for (let k = 0; k < c.both.normalTriangles.length; k++) {
          const v = c.both.normalTriangles[k]!;
          const pair = `${c.normals.normalTriangles[k]}/${c.uvs[k]}`;
          expect(pairOf.get(v) ?? pair, `K = ${K} corner ${k}`).toBe(pair);
          expect(vertexOf.get(pair) ?? v, `K = ${K} corner ${k}`).toBe(v);
          pairOf.set(v, pair);
          vertexOf.set(pair, v);
          // Its normal is its side's.
          const a = c.normals.normalTriangles[k]!;
          let dot = 0;
          for (let i = 0; i < 3; i++) dot += c.normals.normals[3 * a + i]! * c.both.normals[3 * v + i]!;
          expect(dot).toBeGreaterThan(1 - 1e-12);
        }
      }
    }
    // More than either split alone.
    const K = 4;
    const count = (t: NormalTessellation) => new Set(t.normalTriangles).size;
    expect(count(tessellateNormalsUniform(plan, tc, ev, K))).toBeGreaterThan(count(tessellateNormalsUniform(plan, nc, ev, K)));
    expect(count(tessellateNormalsUniform(plan, tc, ev, K))).toBeGreaterThan(
      new Set(tessellateUVUniform(uv.plan, uv.plan.base, uvEv, K).uvTriangles).size,
    );
  });

  it('weldShadedUVs: position of the mesh vertex, normal of its side, uv of its UV vertex; refuses what does not correspond', () => {
    const K = 3;
    const tc = normalCage(plan.base, uv.plan.base);
    const mesh = tessellateUniform(plan, plan.base, ev, K);
    const uvs = tessellateUVUniform(uv.plan, uv.plan.base, uvEv, K);
    const normals = tessellateNormalsUniform(plan, tc, ev, K);
    const w = weldShadedUVs(mesh, uvs, normals);
    expect(w.indices).toEqual(normals.normalTriangles);
    for (let c = 0; c < mesh.triangles.length; c++) {
      const s = w.indices[c]!;
      const m = mesh.triangles[c]!;
      const t = uvs.uvTriangles[c]!;
      for (let k = 0; k < 3; k++) expect(w.vertices[8 * s + k]).toBe(Math.fround(mesh.positions[3 * m + k]!));
      for (let k = 0; k < 3; k++) expect(w.vertices[8 * s + 3 + k]).toBe(Math.fround(normals.normals[3 * s + k]!));
      for (let k = 0; k < 2; k++) expect(w.vertices[8 * s + 6 + k]).toBe(Math.fround(uvs.uvs[2 * t + k]!));
    }
    // The plain normal cage's normals are not split by the seams: a vertex on two UV vertices.
    expect(() => weldShadedUVs(mesh, uvs, tessellateNormalsUniform(plan, normalCage(plan.base), ev, K))).toThrow(
      /textured weld: normal \d+ lies on mesh vertices/,
    );
    expect(() => weldShadedUVs(mesh, { uvs: uvs.uvs, uvTriangles: uvs.uvTriangles.slice(3) }, normals)).toThrow(/triangles/);
  });

  it('refuses a UV cage of other faces', () => {
    expect(() => normalCage(plan.base, buildTopology(torusCage()).level)).toThrow(/face corners/);
  });
});
