/**
 * The plan builder refines the cage a chunk of faces at a time (plan.ts, PlanOptions.chunkFaces:
 * its memory is one chunk's, not the whole cage's): the plan must not depend on it. Chunks of
 * one face — every face on a chunk's rim, the hardest case for the margin — give the plan of
 * the whole cage at once byte for byte, on shapes with creases (uniform and Chaikin), corners,
 * boundaries, holes, non-manifold edges and vertices, triangles and n-gons, and bilinear plans;
 * with a margin of one ring fewer than needed they do not (so the chunked build is what runs).
 * Cages whose stencils are shared rows fall back to the whole-cage build.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { CHUNK_MARGIN_RINGS, type Plan, type PlanOptions, buildPlan } from '../../src/plan/plan.js';

const shared = (name: string): Cage =>
  parseObj(readFileSync(fileURLToPath(new URL(`../../../shared/meshes/${name}`, import.meta.url)), 'utf8')).cage;

/** The names of the typed arrays of two plans that differ in type or bytes. */
function differingTables(a: Plan, b: Plan): string[] {
  const out: string[] = [];
  for (const [k, v] of Object.entries(a)) {
    if (!ArrayBuffer.isView(v)) continue;
    const w = (b as unknown as Record<string, ArrayBufferView>)[k]!;
    const same =
      w.constructor === v.constructor &&
      Buffer.from(v.buffer, v.byteOffset, v.byteLength).equals(Buffer.from(w.buffer, w.byteOffset, w.byteLength));
    if (!same) out.push(k);
  }
  return out;
}

const SHAPES = [
  'opensubdiv/catmark_chaikin0.obj',
  'opensubdiv/catmark_chaikin1.obj',
  'opensubdiv/catmark_cube_creases2.obj',
  'opensubdiv/catmark_cube_corner4.obj',
  'opensubdiv/catmark_edgecorner.obj',
  'opensubdiv/catmark_fan.obj',
  'opensubdiv/catmark_hole_test2.obj',
  'opensubdiv/catmark_nonman_edges.obj',
  'opensubdiv/catmark_nonman_verts.obj',
  'opensubdiv/catmark_pyramid_creases2.obj',
  'opensubdiv/catmark_smoothtris1.obj',
  'opensubdiv/catmark_val2_nonman.obj',
  'opensubdiv/catmark_gregory_test1.obj',
];
const VARIANTS: [string, PlanOptions][] = [
  ['default', {}],
  ['chaikin', { creasing: 'chaikin' }],
  ['smooth triangles', { triangles: 'smooth' }],
  ['edge-and-corner', { boundary: 'edge-and-corner' }],
  ['bilinear', { bilinear: true }],
];

describe('chunked plan build', () => {
  it.each(SHAPES)('%s: one-face chunks give the whole-cage plan, byte for byte', (name) => {
    const cage = shared(name);
    for (const [variant, opts] of VARIANTS) {
      const whole = buildPlan(cage, { ...opts, chunkFaces: Number.POSITIVE_INFINITY });
      for (const chunkFaces of [1, 3]) {
        expect(differingTables(whole, buildPlan(cage, { ...opts, chunkFaces })), `${variant}, chunks of ${chunkFaces}`).toEqual([]);
      }
    }
  });

  it('a model and the built-in cages: chunks of 1 and 100 faces give the whole-cage plan', () => {
    const cages: [string, Cage][] = [
      ['suzanne_tri', shared('models/suzanne_tri.obj')],
      ...Object.entries(BUILTIN_CAGES).map(([k, f]) => [k, f()] as [string, Cage]),
    ];
    for (const [name, cage] of cages) {
      const whole = buildPlan(cage, { chunkFaces: Number.POSITIVE_INFINITY });
      for (const chunkFaces of [1, 100])
        expect(differingTables(whole, buildPlan(cage, { chunkFaces })), `${name}, ${chunkFaces}`).toEqual([]);
    }
  });

  it('a margin of one ring fewer changes plans: the margin is what keeps them exact', () => {
    const cage = shared('opensubdiv/catmark_nonman_edges.obj');
    const whole = buildPlan(cage, { chunkFaces: Number.POSITIVE_INFINITY });
    expect(differingTables(whole, buildPlan(cage, { chunkFaces: 1, chunkMarginRings: 1 }))).toContain('stencilVertices');
    expect(CHUNK_MARGIN_RINGS).toBeGreaterThan(1);
  });

  it('shared rows (a 40-gon): the whole-cage build takes over, same plan, progress still rising', () => {
    const n = 40;
    const p: number[] = [];
    for (let i = 0; i < n; i++) p.push(Math.cos((2 * Math.PI * i) / n), Math.sin((2 * Math.PI * i) / n), i % 2 ? 0.1 : 0);
    p.push(0, 0, 1);
    const faces = [Array.from({ length: n }, (_, i) => i)];
    for (let i = 0; i < n; i++) faces.push([n, (i + 1) % n, i]);
    const cage = makeCage(p, faces);
    const calls: [string, number][] = [];
    const chunked = buildPlan(cage, { chunkFaces: 2, stencilShareAbove: 16, onProgress: (s, f) => void calls.push([s, f]) });
    const whole = buildPlan(cage, { chunkFaces: Number.POSITIVE_INFINITY, stencilShareAbove: 16 });
    expect(whole.pointWaveOffsets.length).toBeGreaterThan(2); // shared rows: more than one wave
    expect(differingTables(whole, chunked)).toEqual([]);
    for (const stage of ['plan', 'stencils']) {
      const f = calls.filter(([s]) => s === stage).map(([, x]) => x);
      for (let i = 1; i < f.length; i++) expect(f[i]!).toBeGreaterThanOrEqual(f[i - 1]!);
      expect(f[f.length - 1]).toBe(1);
    }
  });

  it('refuses a chunk size that is not a whole number of faces from 1', () => {
    for (const chunkFaces of [0, -3, 2.5, Number.NaN])
      expect(() => buildPlan(BUILTIN_CAGES.cube!(), { chunkFaces }), `${chunkFaces}`).toThrow(/chunk size/);
  });
});
