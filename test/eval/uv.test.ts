/**
 * Limit UVs (src/eval/uv.ts) by exact values: in mode `none` the UV cage is the mesh's topology
 * with the same rules, so UVs that are a linear function of the positions — (x, z) — have as
 * limit that function of the limit surface: the UV, ∂/∂u and ∂/∂v are the position's x and z
 * components, sample for sample, with the same sample kind. In mode `all` the UVs are bilinear
 * over each face's corners. The options reach the UV plan (finest level, progress), a hole has
 * no UVs, and `uvSamples` over the UV plan's own evaluator is `UVEvaluator.evaluate`.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator, buildUVPlan, uvSamples } from '../../src/eval/uv.js';
import { cubeCage, gridCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { buildPlan } from '../../src/plan/plan.js';
import { thrown } from '../helpers.js';

/** The cage with UV (x, z) at each vertex, one UV per vertex. */
function withXZ(cage: Cage): Cage {
  const n = cage.positions.length / 3;
  const uvs = new Float64Array(2 * n);
  for (let i = 0; i < n; i++) {
    uvs[2 * i] = cage.positions[3 * i]!;
    uvs[2 * i + 1] = cage.positions[3 * i + 2]!;
  }
  cage.uvs = uvs;
  cage.faceUVs = cage.faceVertices.slice();
  return cage;
}

const SITES: [number, number][] = [
  [0, 0],
  [1, 0],
  [1, 1],
  [0, 1],
  [0.5, 0.5],
  [0.3, 0.8],
  [0.01, 0.02],
  [0.999, 0.4],
  [1e-5, 0],
];

describe.each([
  ['torus', () => torusCage(8, 6)],
  ['cube', cubeCage],
  ['pyramid', pyramidCage],
])('%s, mode none, UV = (x, z): the limit UV is the limit point’s (x, z)', (_name, make) => {
  it('UV, ∂/∂u, ∂/∂v at every ptex face and sample, with the position’s sample kind', () => {
    const cage = withXZ(make());
    const pos = new LimitEvaluator(buildPlan(cage), cage.positions);
    const uvs = new UVEvaluator(cage, { mode: 'none' });
    expect(uvs.numPtexFaces).toBe(pos.numPtexFaces);
    const P = new Float64Array(12);
    const T = new Float64Array(6).fill(99);
    let worst = 0;
    for (let f = 0; f < pos.numPtexFaces; f++) {
      for (const [u, v] of SITES) {
        expect(pos.evaluate(f, u, v, P)).toBe(true);
        expect(uvs.evaluate(f, u, v, T)).toBe(true);
        expect(uvs.lastSampleKind).toBe(pos.lastSampleKind);
        const want = [P[0]!, P[2]!, P[3]!, P[5]!, P[6]!, P[8]!];
        for (let i = 0; i < 6; i++) worst = Math.max(worst, Math.abs(T[i]! - want[i]!));
      }
    }
    expect(worst).toBeLessThan(1e-12);
  });
});

describe('mode all: bilinear UVs over each face', () => {
  const cage = gridCage(3);
  const n = cage.positions.length / 3;
  // UVs scrambled per vertex so that no face is a parallelogram in UV.
  const uvs = new Float64Array(2 * n);
  for (let i = 0; i < 2 * n; i++) uvs[i] = ((i * 7919) % 101) / 101;
  cage.uvs = uvs;
  cage.faceUVs = cage.faceVertices.slice();
  // Built inside the tests: a mutant that throws in describe-level setup would fail the file's
  // collection, which Stryker's vitest runner (9.6) counts as survived (stryker-js issue 6150).
  const make = () => new UVEvaluator(cage, { mode: 'all' });

  it('is flagged linear and built as a bilinear plan', () => {
    const ev = make();
    expect(ev.uv.linear).toBe(true);
    expect(ev.uv.mode).toBe('all');
  });

  it('UV and its derivatives are the bilinear interpolation of the corner UVs', () => {
    const ev = make();
    const T = new Float64Array(6);
    let worst = 0;
    for (let f = 0; f < 9; f++) {
      const c = Array.from(cage.faceVertices.subarray(4 * f, 4 * f + 4), (v) => [uvs[2 * v]!, uvs[2 * v + 1]!]);
      for (const [u, v] of SITES) {
        expect(ev.evaluate(f, u, v, T)).toBe(true);
        for (let k = 0; k < 2; k++) {
          const [a, b, d, e] = [c[0]![k]!, c[1]![k]!, c[2]![k]!, c[3]![k]!];
          const val = (1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * d + (1 - u) * v * e;
          const du = (1 - v) * (b - a) + v * (d - e);
          const dv = (1 - u) * (e - a) + u * (d - b);
          worst = Math.max(worst, Math.abs(T[k]! - val), Math.abs(T[2 + k]! - du), Math.abs(T[4 + k]! - dv));
        }
        expect(ev.lastSampleKind).toBe(1);
      }
    }
    expect(worst).toBeLessThan(1e-13);
  });
});

describe('options, holes, uvSamples', () => {
  it('finestLevel and onProgress reach the UV plan; without them the plan’s default level', () => {
    const cage = withXZ(cubeCage());
    const stages = new Set<string>();
    const { plan } = buildUVPlan(cage, { mode: 'none', finestLevel: 4, onProgress: (stage) => stages.add(stage) });
    expect(plan.finestLevel).toBe(4);
    expect(stages.size).toBeGreaterThan(0);
    expect(buildUVPlan(cage, { mode: 'none' }).plan.finestLevel).toBe(buildPlan(cage).finestLevel);
    expect(new UVEvaluator(cage, { mode: 'none', finestLevel: 3 }).plan.finestLevel).toBe(3);
  });

  it('a hole has no UVs: false and NaNs, kind 0; its neighbour evaluates', () => {
    const cage = withXZ(cubeCage());
    cage.holes = Uint32Array.of(2);
    const ev = new UVEvaluator(cage, { mode: 'none' });
    const T = new Float64Array(6);
    expect(ev.evaluate(2, 0.5, 0.5, T)).toBe(false);
    expect(Array.from(T).every(Number.isNaN)).toBe(true);
    expect(ev.lastSampleKind).toBe(0);
    expect(ev.evaluate(1, 0.5, 0.5, T)).toBe(true);
    expect(ev.lastSampleKind).toBe(1);
  });

  it('uvSamples over the UV plan’s evaluator gives UVEvaluator.evaluate’s numbers and result', () => {
    const cage = withXZ(cubeCage());
    cage.holes = Uint32Array.of(4);
    const ev = new UVEvaluator(cage, { mode: 'none' });
    const samples = uvSamples(new LimitEvaluator(ev.plan, ev.uv.cage.positions));
    const a = new Float64Array(6);
    const b = new Float64Array(6);
    for (let f = 0; f < 6; f++) {
      for (const [u, v] of SITES) {
        const okA = ev.evaluate(f, u, v, a);
        expect(samples.evaluate(f, u, v, b)).toBe(okA);
        expect(okA).toBe(f !== 4);
        if (okA) expect(Array.from(b)).toEqual(Array.from(a));
      }
    }
  });
});

describe('the UV plan as built', () => {
  it('mode all is the bilinear plan of the UV cage (levels 0 and 1 only), not its Catmull-Clark plan', () => {
    // The pyramid's triangles: a Catmull-Clark plan (even of an all-sharp cage) builds level 2
    // around them, the bilinear one stops at level 1, so the two plans differ.
    const cage = withXZ(pyramidCage());
    const { uv, plan } = buildUVPlan(cage, { mode: 'all' });
    expect(uv.linear).toBe(true);
    expect(plan).toEqual(buildPlan(uv.cage, { bilinear: true }));
    expect(plan.stencilOffsets.length).toBeLessThan(buildPlan(uv.cage).stencilOffsets.length);
    // Mode none: the Catmull-Clark plan, at the finest level asked for.
    const none = buildUVPlan(cage, { mode: 'none', finestLevel: 5 });
    expect(none.plan).toEqual(buildPlan(none.uv.cage, { bilinear: false, finestLevel: 5 }));
  });

  it('an error of the UV cage’s own topology names the file (a UV beyond ±1e150, mode all)', () => {
    // validateUVs checks that UVs are finite; the UV cage's positions (u, v, 0) are then held to
    // the mesh's coordinate limit by buildPlan, which names the file uv.ts passes on. (Mode all:
    // the other modes meet the limit first in buildUVCage's own buildTopology, which is not
    // given the file — src/refine, noted in docs/robustness.md.)
    const cage = withXZ(cubeCage());
    cage.uvs![2] = 1e200;
    const e = thrown(() => buildUVPlan(cage, { mode: 'all', file: 'cube.obj' }));
    expect(e.kind).toBe('geometry');
    expect(e.location.file).toBe('cube.obj');
    expect(e.message).toMatch(/^cube\.obj: vertex \d+: position \(1e\+200, /);
    expect(thrown(() => new UVEvaluator(cage, { mode: 'all', file: 'cube.obj' })).location.file).toBe('cube.obj');
    expect(thrown(() => buildUVPlan(cage, { mode: 'all' })).location.file).toBeUndefined();
  });
});
