/**
 * The textured output's weld (src/tess/uvWeld.ts): one vertex per UV vertex carrying its mesh
 * vertex's position and normal. Checked on the UV cube and on every shared shape with UVs,
 * uniform and adaptive: each UV vertex lies on exactly one mesh vertex (weldUVs would throw);
 * every welded triangle is the mesh's triangle in position and normal, with its corner's UV;
 * vertices are shared where the UV cage is continuous (far fewer than three per triangle) and
 * split only on seams (the cube's count), copies of one position bit-identical; mismatched input
 * is an error.
 */
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { parseObj } from '../../src/mesh/obj.js';
import { hasUVs } from '../../src/refine/faceVarying.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { type Tessellation, tessellateUniform } from '../../src/tess/uniform.js';
import { type UVTessellation, tessellateUVAdaptive, tessellateUVUniform } from '../../src/tess/uv.js';
import { TEXTURED_VERTEX_FLOATS, uvWeldable, weldUVs } from '../../src/tess/uvWeld.js';
import { buildTopology } from '../../src/topology/build.js';
import { UV_CUBE, mutationSample, thrown } from '../helpers.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');

/** The welded output against its two inputs, corner by corner; returns how many mesh vertices were split. */
function checkWeld(mesh: Tessellation, uv: UVTessellation): number {
  const w = weldUVs(mesh, uv);
  const F = TEXTURED_VERTEX_FLOATS;
  expect(w.vertices.length).toBe(F * (uv.uvs.length / 2));
  expect(Array.from(w.indices)).toEqual(Array.from(uv.uvTriangles));
  const copies = new Map<number, Set<number>>();
  for (let c = 0; c < mesh.triangles.length; c++) {
    const m = mesh.triangles[c]!;
    const t = w.indices[c]!;
    for (let k = 0; k < 3; k++) {
      expect(w.vertices[F * t + k]).toBe(Math.fround(mesh.positions[3 * m + k]!));
      expect(w.vertices[F * t + 3 + k]).toBe(Math.fround(mesh.normals[3 * m + k]!));
    }
    expect(w.vertices[F * t + 6]).toBe(Math.fround(uv.uvs[2 * t]!));
    expect(w.vertices[F * t + 7]).toBe(Math.fround(uv.uvs[2 * t + 1]!));
    const s = copies.get(m) ?? new Set<number>();
    s.add(t);
    copies.set(m, s);
  }
  // Welded where the UV topology is continuous: the cube test counts the splits (its seams).
  let split = 0;
  for (const s of copies.values()) if (s.size > 1) split++;
  expect(uv.uvs.length / 2).toBeLessThan(mesh.triangles.length); // far fewer vertices than corners
  return split;
}

describe('weldUVs', () => {
  const { cage } = parseObj(UV_CUBE);
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const ev = new LimitEvaluator(plan, cage.positions);
  const uvEv = new UVEvaluator(cage);
  const uvBase = buildTopology(uvEv.uv.cage).level;
  const uvLimit = new LimitEvaluator(uvEv.plan, uvEv.uv.cage.positions);

  it('the UV cube at K = 4: split on its 7 seams and 6 corners only', () => {
    const K = 4;
    const split = checkWeld(tessellateUniform(plan, base, ev, K), tessellateUVUniform(uvEv.plan, uvBase, uvLimit, K));
    expect(split).toBe(7 * (K - 1) + 6);
  });

  it('adaptive, the factors carried to the UV cage', () => {
    const edge = new Uint32Array(base.numEdges).map((_, e) => 1 + (e % 4));
    const face = new Uint32Array(base.numFaces).map((_, f) => (f === 2 ? 0 : 2 + f));
    const mesh = tessellateAdaptive(plan, base, ev, { edge, face });
    expect(checkWeld(mesh, tessellateUVAdaptive(uvEv.plan, uvBase, uvLimit, base, { edge, face }))).toBeGreaterThan(0);
  });

  it('refuses UVs that are not the tessellation of its UV cage', () => {
    const mesh = tessellateUniform(plan, base, ev, 2);
    const uv = tessellateUVUniform(uvEv.plan, uvBase, uvLimit, 2);
    expect(() => weldUVs(mesh, { ...uv, uvTriangles: uv.uvTriangles.subarray(3) })).toThrow(/triangles/);
    const crossed = uv.uvTriangles.slice();
    crossed[0] = crossed[1]!; // one UV vertex now on two mesh vertices
    expect(() => weldUVs(mesh, { ...uv, uvTriangles: crossed })).toThrow(/lies on mesh vertices/);
    const outOfRange = uv.uvTriangles.slice();
    outOfRange[5] = uv.uvs.length;
    expect(() => weldUVs(mesh, { ...uv, uvTriangles: outOfRange })).toThrow(/UV vertex \d+ of/);
  });
});

describe('weldUVs and uvWeldable, word for word', () => {
  const { cage } = parseObj(UV_CUBE);
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const uvEv = new UVEvaluator(cage);
  const uvBase = buildTopology(uvEv.uv.cage).level;
  const mesh = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), 2);
  const uv = tessellateUVUniform(uvEv.plan, uvBase, new LimitEvaluator(uvEv.plan, uvEv.uv.cage.positions), 2);
  const nMesh = mesh.positions.length / 3;
  const nUV = uv.uvs.length / 2;
  const error = (m: Tessellation, u: UVTessellation) => {
    const e = thrown(() => weldUVs(m, u));
    return [e.kind, e.detail];
  };

  it('the errors: other triangle counts, an index one past the end (either stream), a UV vertex on two mesh vertices', () => {
    const nT = mesh.triangles.length / 3;
    expect(error(mesh, { ...uv, uvTriangles: uv.uvTriangles.subarray(3) })).toEqual([
      'option',
      `UV weld: the mesh has ${nT} triangles, its UVs ${nT - 1}`,
    ]);
    const pastMesh = mesh.triangles.slice();
    pastMesh[4] = nMesh;
    expect(error({ ...mesh, triangles: pastMesh }, uv)).toEqual([
      'option',
      `UV weld: triangle 1 uses vertex ${nMesh} of ${nMesh} and UV vertex ${uv.uvTriangles[4]} of ${nUV}`,
    ]);
    const pastUV = uv.uvTriangles.slice();
    pastUV[7] = nUV;
    expect(error(mesh, { ...uv, uvTriangles: pastUV })).toEqual([
      'option',
      `UV weld: triangle 2 uses vertex ${mesh.triangles[7]} of ${nMesh} and UV vertex ${nUV} of ${nUV}`,
    ]);
    // Corner 4 (triangle 1) takes the UV vertex of corner 0, which lies on another mesh vertex.
    const crossed = uv.uvTriangles.slice();
    crossed[4] = crossed[0]!;
    expect(mesh.triangles[4]).not.toBe(mesh.triangles[0]);
    expect(error(mesh, { ...uv, uvTriangles: crossed })).toEqual([
      'option',
      `UV weld: UV vertex ${crossed[0]} lies on mesh vertices ${mesh.triangles[0]} and ${mesh.triangles[4]} (triangle 1)`,
    ]);
  });

  it('a UV vertex no triangle uses is zeros; the indices are a copy', () => {
    const extra = { uvs: Float64Array.from([...uv.uvs, 0.5, 0.5]), uvTriangles: uv.uvTriangles };
    const w = weldUVs(mesh, extra);
    expect(Array.from(w.vertices.subarray(TEXTURED_VERTEX_FLOATS * nUV))).toEqual(new Array(TEXTURED_VERTEX_FLOATS).fill(0));
    expect(w.indices).not.toBe(uv.uvTriangles);
    expect(Array.from(w.indices)).toEqual(Array.from(uv.uvTriangles));
  });

  it('uvWeldable: other faces, a UV vertex on two mesh vertices, each with its reason', () => {
    expect(uvWeldable(base, uvBase)).toEqual({ ok: true });
    const two = buildTopology(parseObj('v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n').cage).level;
    expect(uvWeldable(base, two)).toEqual({ ok: false, reason: 'the UV cage has other faces than the mesh' });
    // Two quads over four vertices each: the "UV cage" joins mesh vertices 4 and 0 (corner 4 of face 1).
    const apart = buildTopology(
      parseObj('v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 3 1 0\nv 2 1 0\nf 1 2 3 4\nf 5 6 7 8\n').cage,
    ).level;
    const joined = buildTopology(
      parseObj('v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 3 0 0\nv 3 1 0\nv 2 1 0\nf 1 2 3 4\nf 1 5 6 7\n').cage,
    ).level;
    expect(uvWeldable(apart, joined)).toEqual({
      ok: false,
      reason: 'UV-cage vertex 0 lies on mesh vertices 0 and 4, which the surface keeps apart',
    });
  });
});

/** The shared shapes whose UV cage joins what the mesh keeps apart (non-manifold vertices). */
const NOT_WELDABLE = new Set(['catmark_nonman_edges.obj']);

describe('weldUVs on every shared shape with UVs (uniform K = 4)', () => {
  const files = readdirSync(shapes).filter((f) => f.endsWith('.obj'));
  const withUVs = files.filter((f) => {
    const { cage } = parseObj(readFileSync(join(shapes, f), 'utf8'), { file: f });
    return hasUVs(cage);
  });
  it('has shapes to weld', () => expect(withUVs.length).toBeGreaterThan(20));
  // Its own limit, as the conformance tests set theirs: catmark_car takes 32 s alone at load 9, more beside another file.
  // Under `make mutation` a few fast shapes, the one not weldable among them (test/helpers.ts).
  const welded = mutationSample(withUVs, [
    'catmark_pyramid.obj',
    'catmark_flap.obj',
    'catmark_fvar_bound3.obj',
    'catmark_val2_back2back.obj',
    'catmark_hole_test4.obj',
    'catmark_gregory_test2.obj',
    'catmark_cube_creases2.obj',
    'catmark_nonman_edges.obj',
  ]);
  it.each(welded)('%s', { timeout: 300_000 }, (f) => {
    const { cage } = parseObj(readFileSync(join(shapes, f), 'utf8'), { file: f });
    const plan = buildPlan(cage);
    const mesh = tessellateUniform(plan, plan.base, new LimitEvaluator(plan, cage.positions), 4);
    const uvEv = new UVEvaluator(cage);
    const uv = tessellateUVUniform(uvEv.plan, uvEv.plan.base, new LimitEvaluator(uvEv.plan, uvEv.uv.cage.positions), 4);
    // The cage-level test (what GpuSurface asks) says exactly when the output can be welded.
    const weldable = uvWeldable(plan.base, uvEv.plan.base);
    if (weldable.ok) checkWeld(mesh, uv);
    else expect(() => weldUVs(mesh, uv)).toThrow(/lies on mesh vertices/);
    expect(weldable.ok).toBe(!NOT_WELDABLE.has(f));
  });
});
