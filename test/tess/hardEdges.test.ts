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
import { creasedCubeCage, cubeCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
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
import type { Level } from '../../src/topology/level.js';
import { proceduralMap } from '../gpu/device.js';
import { thrown } from '../helpers.js';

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
  return allSharp(cubeCage());
}

/** A cage with every edge infinitely sharp. */
function allSharp(c: Cage): Cage {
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

/**
 * The normal cage's sides and edges as the header of src/tess/hardEdges.ts defines them, derived
 * corner by corner without its union-find: two face corners at v are one side when a soft
 * (finite, manifold) edge at v runs between their faces with the same UV vertex at v, and v is
 * not a corner (infinite vertex sharpness, non-manifold, or three or more hard edges); sides are
 * numbered by mesh vertex, then by first corner; edges in order of first corner, a hard edge or a
 * UV seam once per corner, a soft one whole, its ends those of its first corner.
 */
function expectedNormalCage(base: Level, uv?: Level) {
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const nC = fv.length;
  const faceOfCorner = new Uint32Array(nC);
  for (let f = 0; f < base.numFaces; f++) for (let k = fo[f]!; k < fo[f + 1]!; k++) faceOfCorner[k] = f;
  const nextCorner = (k: number) => {
    const f = faceOfCorner[k]!;
    return k + 1 < fo[f + 1]! ? k + 1 : fo[f]!;
  };
  const hard = (e: number) => base.edgeSharpness[e]! >= 10 || base.edgeNonManifold[e] === 1;
  const isCorner = (v: number) => {
    if (base.vertexSharpness[v]! >= 10 || base.vertexNonManifold[v] === 1) return true;
    let n = 0;
    for (let e = 0; e < base.numEdges; e++) if ((base.edgeVertices[2 * e] === v || base.edgeVertices[2 * e + 1] === v) && hard(e)) n++;
    return n >= 3;
  };
  // The corners of each edge (from the face loops) and its two faces' corners at each end.
  const cornersOf = new Map<number, number[]>();
  for (let k = 0; k < nC; k++) cornersOf.set(base.faceEdges[k]!, [...(cornersOf.get(base.faceEdges[k]!) ?? []), k]);
  const atEnd = (k: number, v: number) => (fv[k] === v ? k : nextCorner(k));
  const uvAt = (k: number) => (uv ? uv.faceVertices[k]! : 0);
  const seam = new Uint8Array(base.numEdges);
  const joined: [number, number][] = [];
  for (const [e, ks] of cornersOf) {
    if (ks.length !== 2 || hard(e)) continue;
    for (const v of [base.edgeVertices[2 * e]!, base.edgeVertices[2 * e + 1]!]) {
      const a = atEnd(ks[0]!, v);
      const b = atEnd(ks[1]!, v);
      if (uvAt(a) !== uvAt(b)) seam[e] = 1;
      else if (!isCorner(v)) joined.push([a, b]);
    }
  }
  // Sides: connected components of the joins, by flooding from each corner in order.
  const component = new Int32Array(nC).fill(-1);
  const rank = new Int32Array(nC);
  const sidesAt = new Uint32Array(base.numVertices);
  for (let k = 0; k < nC; k++) {
    if (component[k]! >= 0) continue;
    component[k] = k;
    rank[k] = sidesAt[fv[k]!]!++;
    for (let grew = true; grew; ) {
      grew = false;
      for (const [a, b] of joined) {
        if (component[a] === k && component[b]! < 0) component[b] = k;
        else if (component[b] === k && component[a]! < 0) component[a] = k;
        else continue;
        grew = true;
      }
    }
  }
  const firstSide = new Uint32Array(base.numVertices + 1);
  for (let v = 0; v < base.numVertices; v++) firstSide[v + 1] = firstSide[v]! + sidesAt[v]!;
  const faceVertices = Uint32Array.from({ length: nC }, (_, k) => firstSide[fv[k]!]! + rank[component[k]!]!);
  const faceEdges = new Uint32Array(nC).fill(0xffffffff);
  const edgeVertices: number[] = [];
  const meshEdge: number[] = [];
  for (let k = 0; k < nC; k++) {
    if (faceEdges[k] !== 0xffffffff) continue;
    const e = base.faceEdges[k]!;
    const whole = !hard(e) && !seam[e];
    for (const q of whole ? cornersOf.get(e)! : [k]) faceEdges[q] = meshEdge.length;
    edgeVertices.push(faceVertices[k]!, faceVertices[nextCorner(k)]!);
    meshEdge.push(e);
  }
  return { numVertices: firstSide[base.numVertices]!, faceVertices, faceEdges, edgeVertices, meshEdge };
}

/**
 * The normal cage's incidence tables point where they claim (test/helpers.ts expectConsistent),
 * except that a face edge's ends are compared by mesh vertex: a soft edge keeps the ends of its
 * first corner, and at a split end the other face's side differs (the header: harmless).
 */
function expectConsistentOverMesh(l: Level, meshVertex: Uint32Array): void {
  const bad: string[] = [];
  expect(l.vertexFaceOffsets.length).toBe(l.numVertices + 1);
  expect(l.vertexEdgeOffsets.length).toBe(l.numVertices + 1);
  expect(l.edgeFaceOffsets.length).toBe(l.numEdges + 1);
  expect(l.vertexFaceOffsets[l.numVertices]).toBe(l.faceVertices.length);
  expect(l.vertexEdgeOffsets[l.numVertices]).toBe(2 * l.numEdges);
  expect(l.edgeFaceOffsets[l.numEdges]).toBe(l.faceVertices.length);
  for (let v = 0; v < l.numVertices; v++) {
    for (let k = l.vertexFaceOffsets[v]!; k < l.vertexFaceOffsets[v + 1]!; k++)
      if (l.faceVertices[l.faceOffsets[l.vertexFaces[k]!]! + l.vertexFaceCorner[k]!] !== v) bad.push(`vertex ${v}: corner ${k}`);
    for (let k = l.vertexEdgeOffsets[v]!; k < l.vertexEdgeOffsets[v + 1]!; k++)
      if (l.edgeVertices[2 * l.vertexEdges[k]! + l.vertexEdgeEnd[k]!] !== v) bad.push(`vertex ${v}: edge end ${k}`);
  }
  for (let e = 0; e < l.numEdges; e++)
    for (let k = l.edgeFaceOffsets[e]!; k < l.edgeFaceOffsets[e + 1]!; k++)
      if (l.faceEdges[l.faceOffsets[l.edgeFaces[k]!]! + l.edgeFaceEdge[k]!] !== e) bad.push(`edge ${e}: face edge ${k}`);
  for (let f = 0; f < l.numFaces; f++) {
    const o = l.faceOffsets[f]!;
    const n = l.faceOffsets[f + 1]! - o;
    for (let i = 0; i < n; i++) {
      const e = l.faceEdges[o + i]!;
      const ends = [meshVertex[l.edgeVertices[2 * e]!], meshVertex[l.edgeVertices[2 * e + 1]!]].sort();
      const corners = [meshVertex[l.faceVertices[o + i]!], meshVertex[l.faceVertices[o + ((i + 1) % n)]!]].sort();
      if (ends.join() !== corners.join()) bad.push(`face ${f} edge ${i}`);
    }
  }
  expect(bad.slice(0, 5)).toEqual([]);
}

/** A 2 × 1 × 1 box split by an inner wall: the wall's four edges have three faces (non-manifold), their vertices five faces and four edges — an interior non-manifold crease, which keeps its finite sharpness. */
function twoRoomBox(): Cage {
  const p: number[] = [];
  for (let z = 0; z < 2; z++) for (let y = 0; y < 2; y++) for (let x = 0; x < 3; x++) p.push(x, y, z);
  const v = (x: number, y: number, z: number) => x + 3 * y + 6 * z;
  const faces: number[][] = [];
  for (let x = 0; x < 2; x++) {
    faces.push([v(x, 0, 0), v(x, 1, 0), v(x + 1, 1, 0), v(x + 1, 0, 0)]); // z = 0
    faces.push([v(x, 0, 1), v(x + 1, 0, 1), v(x + 1, 1, 1), v(x, 1, 1)]); // z = 1
    faces.push([v(x, 0, 0), v(x + 1, 0, 0), v(x + 1, 0, 1), v(x, 0, 1)]); // y = 0
    faces.push([v(x, 1, 0), v(x, 1, 1), v(x + 1, 1, 1), v(x + 1, 1, 0)]); // y = 1
  }
  faces.push([v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)]);
  faces.push([v(2, 0, 0), v(2, 1, 0), v(2, 1, 1), v(2, 0, 1)]);
  faces.push([v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)]); // the wall
  return makeCage(p, faces);
}

/** The torus with `count` of vertex 0's edges infinitely sharp. */
function torusWithSharp(count: number): Cage {
  return withSharp(torusCage(), count);
}

/** `cage` with `count` of vertex 0's edges infinitely sharp. */
function withSharp(cage: Cage, count: number): Cage {
  const { level } = buildTopology(cage);
  const k0 = level.vertexEdgeOffsets[0]!;
  const sharp = Array.from({ length: count }, (_, i) => level.vertexEdges[k0 + i]!);
  cage.creaseVertices = Uint32Array.from(sharp.flatMap((e) => [level.edgeVertices[2 * e]!, level.edgeVertices[2 * e + 1]!]));
  cage.creaseSharpness = new Float32Array(count).fill(10);
  return cage;
}

describe('normal cage, table by table', () => {
  const cases: [string, Cage, boolean][] = [
    ['the sharp cube', sharpCube(), false],
    ['the pyramid, every edge sharp (triangles after a quad)', allSharp(pyramidCage()), false],
    ['the pyramid, a crease through vertex 0', withSharp(pyramidCage(), 2), false],
    ['catmark_cube_creases2', shared('catmark_cube_creases2'), false],
    ['catmark_cube_creases2 with its UVs', shared('catmark_cube_creases2'), true],
    ['catmark_cube_corner4', shared('catmark_cube_corner4'), false],
    ['the torus, one sharp edge (a dart at each end)', torusWithSharp(1), false],
    ['the torus, three sharp edges at a vertex', torusWithSharp(3), false],
    ['a box with an inner wall (non-manifold)', twoRoomBox(), false],
    ['the cube with a hole', { ...cubeCage(), holes: Uint32Array.of(2) }, false],
  ];
  for (const [name, cage, textured] of cases) {
    it(`${name}: sides, edges and copied tags as the header defines them`, () => {
      const base = buildTopology(cage).level;
      const uv = textured ? buildUVPlan(cage).plan.base : undefined;
      const n = normalCage(base, uv);
      const want = expectedNormalCage(base, uv);
      const l = n.level;
      expect(l.numVertices).toBe(want.numVertices);
      expect(Array.from(l.faceVertices)).toEqual(Array.from(want.faceVertices));
      expect(Array.from(l.faceEdges)).toEqual(Array.from(want.faceEdges));
      expect(Array.from(l.edgeVertices)).toEqual(want.edgeVertices);
      expect(Array.from(n.meshEdge)).toEqual(want.meshEdge);
      expect(l.numEdges).toBe(want.meshEdge.length);
      expect(l.numFaces).toBe(base.numFaces);
      expect(l.faceOffsets).toEqual(base.faceOffsets);
      expect(l.faceHole).toEqual(base.faceHole);
      for (let k = 0; k < base.faceVertices.length; k++) expect(n.meshVertex[l.faceVertices[k]!]).toBe(base.faceVertices[k]);
      for (let s = 0; s < l.numVertices; s++) {
        const v = n.meshVertex[s]!;
        expect([l.vertexSharpness[s], l.vertexRule[s], l.vertexNonManifold[s]]).toEqual([
          base.vertexSharpness[v],
          base.vertexRule[v],
          base.vertexNonManifold[v],
        ]);
      }
      for (let e = 0; e < l.numEdges; e++) {
        const m = n.meshEdge[e]!;
        expect([l.edgeSharpness[e], l.edgeNonManifold[e]]).toEqual([base.edgeSharpness[m], base.edgeNonManifold[m]]);
      }
      expectConsistentOverMesh(l, n.meshVertex);
      const split = want.numVertices !== base.numVertices || want.meshEdge.length !== base.numEdges;
      expect(n.split).toBe(split);
    });
  }

  it('split: a corner of soft edges splits vertices only, a lone sharp edge edges only', () => {
    const corner = normalCage(buildTopology(shared('catmark_cube_corner4')).level);
    expect([corner.split, corner.level.numVertices, corner.level.numEdges]).toEqual([true, 10, 12]);
    const dart = buildTopology(torusWithSharp(1)).level;
    const d = normalCage(dart);
    expect([d.split, d.level.numVertices, d.level.numEdges]).toEqual([true, dart.numVertices, dart.numEdges + 1]);
    // An unused cage vertex has no side: not a split.
    const cube = cubeCage();
    const extra = makeCage(
      [...cube.positions, 5, 5, 5],
      Array.from({ length: 6 }, (_, f) => Array.from(cube.faceVertices.subarray(cube.faceOffsets[f]!, cube.faceOffsets[f + 1]!))),
    );
    const e = normalCage(buildTopology(extra).level);
    expect([e.split, e.level.numVertices]).toEqual([false, 8]);
  });

  it('refuses a UV cage of other faces or other corners, by kind and count', () => {
    const strip = buildTopology(
      makeCage(
        [0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 3, 1, 0],
        [
          [0, 1, 5, 4],
          [1, 2, 6, 5],
          [2, 3, 7, 6],
        ],
      ),
    ).level;
    // Four triangles: the same 12 corners over other faces.
    const tris = buildTopology(
      makeCage(
        [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0],
        [
          [0, 1, 2],
          [1, 3, 2],
          [0, 2, 1],
          [1, 2, 3],
        ],
      ),
    ).level;
    const a = thrown(() => normalCage(strip, tris));
    expect(a.kind).toBe('option');
    expect(a.message).toContain('the UV cage has 12 face corners, the mesh 12: build it from the same cage');
    // Three triangles: the same three faces, 9 corners.
    const three = buildTopology(
      makeCage(
        [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0],
        [
          [0, 1, 2],
          [1, 3, 2],
          [0, 2, 3],
        ],
      ),
    ).level;
    expect(thrown(() => normalCage(strip, three)).message).toContain('the UV cage has 9 face corners, the mesh 12');
  });
});

describe('weldNormals', () => {
  // Two triangles over four mesh vertices; the normal stream splits vertex 2 in two.
  const mesh = {
    positions: Float64Array.from([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 1]),
    normals: new Float64Array(12),
    triangles: Uint32Array.from([0, 1, 2, 0, 2, 3]),
  } as unknown as Tessellation;
  const normals: NormalTessellation = {
    normals: Float64Array.from([0, 0, 1, 0, 1, 0, 1, 0, 0, 0.6, 0.8, 0, 0, 0.8, 0.6, 9, 9, 9]),
    normalTriangles: Uint32Array.from([0, 1, 2, 0, 3, 4]),
  };

  it('copies each normal vertex its mesh position and its own normal; an unused one stays zero', () => {
    const w = weldNormals(mesh, normals);
    expect(Array.from(w.vertices)).toEqual(
      Array.from(
        Float32Array.from([
          ...[0, 0, 0, 0, 0, 1],
          ...[1, 0, 0, 0, 1, 0],
          ...[1, 1, 0, 1, 0, 0],
          ...[1, 1, 0, 0.6, 0.8, 0],
          ...[0, 1, 1, 0, 0.8, 0.6],
          ...[0, 0, 0, 0, 0, 0],
        ]),
      ),
    );
    expect(Array.from(w.indices)).toEqual([0, 1, 2, 0, 3, 4]);
    expect(w.indices).not.toBe(normals.normalTriangles);
  });

  it('refuses streams that do not correspond, word for word', () => {
    const bad = (normalTriangles: number[], triangles = mesh.triangles) =>
      thrown(() =>
        weldNormals({ ...mesh, triangles } as Tessellation, {
          normals: normals.normals,
          normalTriangles: Uint32Array.from(normalTriangles),
        }),
      );
    let e = bad([0, 1, 2]);
    expect([e.kind, e.message]).toEqual(['option', 'normal weld: the mesh has 2 triangles, its normals 1']);
    e = bad([0, 1, 2, 0, 3, 6]);
    expect([e.kind, e.message]).toEqual(['option', 'normal weld: triangle 1 uses vertex 3 of 4 and normal 6 of 6']);
    e = bad([0, 1, 2, 0, 3, 4], Uint32Array.from([0, 1, 2, 0, 2, 4]));
    expect([e.kind, e.message]).toEqual(['option', 'normal weld: triangle 1 uses vertex 4 of 4 and normal 4 of 6']);
    e = bad([0, 1, 2, 0, 3, 2]);
    expect([e.kind, e.message]).toEqual(['option', 'normal weld: normal 2 lies on mesh vertices 2 and 3 (triangle 1)']);
  });
});
