/**
 * The fast CPU tessellator (src/cpu/) against the mirrors and the oracle: the same triangles,
 * index for index, as tessellateUniform / tessellateAdaptive (the layout contract the GPU's
 * writers follow too) over the descent mirror, and the same positions and normals as the
 * reference LimitEvaluator to the descent's documented tolerance (test/eval/descent.test.ts:
 * 1e-12 × the diagonal, 1e-4° where the normal is well defined) — on the built-in cages, shared
 * shapes with creases, boundaries, holes, triangles and n-gons, and a model.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { adaptiveFactors } from '../../src/tess/factors.js';
import { type Tessellation, tessLayout, tessellateUniform } from '../../src/tess/uniform.js';
import { frameCamera, viewProjection, bounds } from '../../src/gpu/camera.js';
import { bboxDiagonal, thrown } from '../helpers.js';

const shared = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const SHAPES = [
  'opensubdiv/catmark_cube_creases2.obj',
  'opensubdiv/catmark_edgecorner.obj',
  'opensubdiv/catmark_hole_test1.obj',
  'opensubdiv/catmark_pole8.obj',
  'opensubdiv/catmark_tri_tet.obj',
  'opensubdiv/catmark_nonquads.obj',
  'opensubdiv/catmark_fvar_bound1.obj',
  'opensubdiv/catmark_nonman_edge100.obj',
  'models/suzanne.obj',
];

function cages(): [string, () => Cage][] {
  const out: [string, () => Cage][] = Object.entries(BUILTIN_CAGES).map(([k, f]) => [`built-in ${k}`, f]);
  for (const name of SHAPES) {
    const file = join(shared, name);
    if (existsSync(file)) out.push([name, () => parseObj(readFileSync(file, 'utf8'), { file }).cage]);
  }
  // Stencils that name earlier plan points (shared rows, src/plan/stencils.ts): the plan's waves.
  out.push([
    'a 200-gon in a fan of triangles (shared stencil rows)',
    () => {
      const n = 200;
      const p: number[] = [];
      for (let i = 0; i < n; i++) p.push(Math.cos((2 * Math.PI * i) / n), Math.sin((2 * Math.PI * i) / n), i % 2 ? 0.1 : 0);
      p.push(0, 0, 1);
      const faces: number[][] = [Array.from({ length: n }, (_, i) => i)];
      for (let i = 0; i < n; i++) faces.push([n, (i + 1) % n, i]);
      return makeCage(p, faces);
    },
  ]);
  return out;
}

/** Largest position difference / diagonal, largest normal angle (degrees, where both are unit). */
function difference(a: Tessellation, b: Tessellation, diag: number): { pos: number; deg: number } {
  let pos = 0;
  let deg = 0;
  for (let i = 0; i < a.positions.length; i += 3) {
    pos = Math.max(
      pos,
      Math.hypot(a.positions[i]! - b.positions[i]!, a.positions[i + 1]! - b.positions[i + 1]!, a.positions[i + 2]! - b.positions[i + 2]!) /
        diag,
    );
    const c = a.normals[i]! * b.normals[i]! + a.normals[i + 1]! * b.normals[i + 1]! + a.normals[i + 2]! * b.normals[i + 2]!;
    const la = Math.hypot(a.normals[i]!, a.normals[i + 1]!, a.normals[i + 2]!);
    const lb = Math.hypot(b.normals[i]!, b.normals[i + 1]!, b.normals[i + 2]!);
    if (la > 0.5 && lb > 0.5) deg = Math.max(deg, (Math.acos(Math.min(1, c / (la * lb))) * 180) / Math.PI);
  }
  return { pos, deg };
}

describe('fast CPU tessellator = the mirrors (indices) = the reference (surface)', () => {
  test.each(cages())('%s', { timeout: 300_000 }, (name, make) => {
    const cage = make();
    const plan = buildPlan(cage);
    const descent = compileDescent(plan);
    const fast = new CpuTessellator(plan, cage.positions, descent);
    const mirror = new DescentEvaluator(plan, descent, cage.positions);
    const ref = new LimitEvaluator(plan, cage.positions);
    const diag = bboxDiagonal(cage);
    const quadsOnly = plan.faceKind.every((k) => k <= 3);
    const Ks = name.startsWith('models/') ? [6] : quadsOnly ? [1, 2, 3, 5, 8] : [2, 4, 6];
    for (const K of Ks) {
      const got = fast.uniform(K);
      const want = tessellateUniform(plan, plan.base, mirror, K);
      expect(Array.from(got.triangles), `${name} K = ${K}: triangles`).toEqual(Array.from(want.triangles));
      expect(got.positions.length).toBe(want.positions.length);
      const m = difference(got, want, diag);
      expect(m.pos, `${name} K = ${K}: positions vs mirror`).toBeLessThan(1e-12);
      expect(m.deg, `${name} K = ${K}: normals vs mirror`).toBeLessThan(1e-4);
      if (K <= 5 || name.startsWith('models/')) {
        const r = difference(got, tessellateUniform(plan, plan.base, ref, K), diag);
        expect(r.pos, `${name} K = ${K}: positions vs reference`).toBeLessThan(1e-12);
      }
    }
    // Adaptive: the factors of the framed view (1 px at 320×240), from the fast surface and from the mirror.
    const layout = tessLayout(plan, plan.base);
    const box = bounds(cage.positions);
    const camera = frameCamera(box.min, box.max, 320, 240);
    const settings = { viewProjection: viewProjection(camera, 320, 240), eye: camera.eye, width: 320, height: 240, errorPx: 1 };
    const factors = adaptiveFactors(plan, plan.base, layout, mirror, settings);
    const ours = fast.factors(settings);
    let differ = 0;
    for (let e = 0; e < factors.edge.length; e++) if (factors.edge[e] !== ours.edge[e]) differ++;
    for (let f = 0; f < factors.face.length; f++) if (factors.face[f] !== ours.face[f]) differ++;
    expect(differ, `${name}: factors differing from the mirror's`).toBeLessThanOrEqual(1);
    const got = fast.adaptive(factors);
    const want = tessellateAdaptive(plan, plan.base, mirror, factors);
    expect(Array.from(got.triangles), `${name} adaptive: triangles`).toEqual(Array.from(want.triangles));
    const m = difference(got, want, diag);
    expect(m.pos, `${name} adaptive: positions`).toBeLessThan(1e-12);
    expect(m.deg, `${name} adaptive: normals`).toBeLessThan(1e-4);
  });

  test('bad segments and factors: the same errors as the reference tessellators', () => {
    const cage = BUILTIN_CAGES.pyramid!();
    const plan = buildPlan(cage);
    const fast = new CpuTessellator(plan, cage.positions);
    expect(thrown(() => fast.uniform(3)).message).toMatch(/even/);
    expect(thrown(() => fast.uniform(0)).message).toMatch(/1 to 1024/);
    const bad = { edge: new Uint32Array(plan.base.numEdges).fill(3), face: new Uint32Array(plan.base.numFaces).fill(4) };
    expect(thrown(() => fast.adaptive(bad)).message).toMatch(/even/);
  });
});
