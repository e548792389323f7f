/**
 * LimitEvaluator's bookkeeping by exact values (src/eval/limit.ts): a mesh's finest level
 * given per local mesh (`meshFinestLevel`) is the plan's finest level for that mesh — bit for bit
 * a plan built with it; the local-mesh cache (nothing rebuilt for a repeated sample, everything
 * after `setCage`, whose surface is a fresh evaluator's); `evaluateLimit`'s cache per positions
 * array; the normal at a corner whose tangents vanish, taken VANISHING_STEP inside; the errors
 * word for word. Every evaluator is built inside its test (a throw in describe-level setup
 * fails the file's collection, which Stryker's vitest runner 9.6 counts as survived).
 */
import { describe, expect, it } from 'vitest';
import { VANISHING_STEP } from '../../src/eval/descentEval.js';
import { LimitEvaluator, evaluateLimit } from '../../src/eval/limit.js';
import { cubeCage, gridCage, poleCage, pyramidCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { buildPlan } from '../../src/plan/plan.js';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseObj } from '../../src/mesh/obj.js';
import { repoRoot } from '../conformance/osdResult.js';
import { mutationSample, thrown } from '../helpers.js';

/** Grid samples and samples toward every corner (2^-1 … 2^-12), as the conformance test takes them. */
function sites(): [number, number][] {
  const s: [number, number][] = [];
  for (let j = 0; j < 5; j++) for (let i = 0; i < 5; i++) s.push([i / 4, j / 4]);
  for (let k = 1; k <= 12; k++) {
    const d = 2 ** -k;
    s.push([d, d], [1 - d, d], [1 - d, 1 - d], [d, 1 - d]);
  }
  return s;
}

/** Every sample of `a` and `b` equal bit for bit (and the same sample kinds). */
function expectSameSurface(a: LimitEvaluator, b: LimitEvaluator): void {
  expect(a.numPtexFaces).toBe(b.numPtexFaces);
  const x = new Float64Array(12);
  const y = new Float64Array(12);
  let differ = 0;
  for (let f = 0; f < a.numPtexFaces; f++) {
    for (const [u, v] of sites()) {
      expect(a.evaluate(f, u, v, x)).toBe(b.evaluate(f, u, v, y));
      expect(a.lastSampleKind).toBe(b.lastSampleKind);
      expect(a.lastSampleNearDegenerate).toBe(b.lastSampleNearDegenerate);
      for (let i = 0; i < 12; i++) if (!Object.is(x[i], y[i])) differ++;
    }
  }
  expect(differ).toBe(0);
}

const CAGES: [string, () => Cage][] = [
  ['cube', cubeCage],
  ['pyramid', pyramidCage],
  ['2 × 2 grid', () => gridCage(2)],
  ['pole of valence 5', () => poleCage(5)],
];

describe('meshFinestLevel', () => {
  // Under `make mutation` (CCSUBDIV_MUTATION=1) two of the four cages (test/helpers.ts mutationSample).
  const cages = mutationSample(CAGES, [CAGES[0]!, CAGES[2]!]);
  it.each(cages)('%s: level L for every local mesh is the plan built with finest level L', (_name, make) => {
    const cage = make();
    const plan = buildPlan(cage);
    const meshes = plan.localVertexOffsets.length - 1;
    expect(meshes).toBeGreaterThan(0);
    for (const L of [2, 4]) {
      const byMesh = new LimitEvaluator(plan, cage.positions, { meshFinestLevel: new Uint8Array(meshes).fill(L) });
      expectSameSurface(byMesh, new LimitEvaluator(buildPlan(cage, { finestLevel: L }), cage.positions));
    }
    const atPlan = new LimitEvaluator(plan, cage.positions, { meshFinestLevel: new Uint8Array(meshes).fill(plan.finestLevel) });
    expectSameSurface(atPlan, new LimitEvaluator(plan, cage.positions));
  });

  it('a shallower level changes the surface toward the corners (it is used)', () => {
    const cage = cubeCage();
    const plan = buildPlan(cage);
    const meshes = plan.localVertexOffsets.length - 1;
    const shallow = new LimitEvaluator(plan, cage.positions, { meshFinestLevel: new Uint8Array(meshes).fill(2) });
    const deep = new LimitEvaluator(plan, cage.positions);
    const a = new Float64Array(12);
    const b = new Float64Array(12);
    shallow.evaluate(0, 2 ** -6, 2 ** -6, a);
    deep.evaluate(0, 2 ** -6, 2 ** -6, b);
    expect(shallow.lastSampleKind).toBe(3);
    expect(deep.lastSampleKind).toBe(1);
    expect(Math.hypot(a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!)).toBeGreaterThan(1e-9);
  });

  it('one entry per local mesh, else an option error naming both counts', () => {
    const cage = cubeCage();
    const plan = buildPlan(cage);
    const meshes = plan.localVertexOffsets.length - 1;
    const e = thrown(() => new LimitEvaluator(plan, cage.positions, { meshFinestLevel: new Uint8Array(meshes + 1) }));
    expect(e.kind).toBe('option');
    expect(e.message).toBe(`meshFinestLevel has ${meshes + 1} entries, the plan ${meshes} local meshes`);
    thrown(() => new LimitEvaluator(plan, cage.positions, { meshFinestLevel: new Uint8Array(meshes - 1) }));
  });
});

describe('the local-mesh cache and setCage', () => {
  it('a repeated sample builds nothing', () => {
    const cage = cubeCage();
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const out = new Float64Array(12);
    expect(ev.numPtexFaces).toBe(6);
    expect(new LimitEvaluator(buildPlan(pyramidCage()), pyramidCage().positions).numPtexFaces).toBe(13);
    expect(ev.localVerticesBuilt).toBe(0);
    ev.evaluate(0, 0.01, 0.01, out);
    const once = ev.localVerticesBuilt;
    expect(once).toBeGreaterThan(0);
    ev.evaluate(0, 0.01, 0.01, out);
    ev.evaluate(0, 0.01, 0.01, out);
    expect(ev.localVerticesBuilt).toBe(once);
  });

  it('setCage drops the cached meshes: the moved cage’s surface, as a fresh evaluator gives it', () => {
    const cage = pyramidCage();
    const plan = buildPlan(cage);
    const ev = new LimitEvaluator(plan, cage.positions);
    const out = new Float64Array(12);
    for (let f = 0; f < ev.numPtexFaces; f++) ev.evaluate(f, 0.001, 0.002, out);
    const built = ev.localVerticesBuilt;
    const moved = cage.positions.map((x, i) => x * (1 + 0.1 * (i % 3)) + 0.05 * Math.sin(i));
    ev.setCage(moved);
    expectSameSurface(ev, new LimitEvaluator(plan, moved));
    expect(ev.localVerticesBuilt).toBeGreaterThan(built);
  });

  it('positions of the wrong length: an option error naming both counts (constructor and setCage)', () => {
    const cage = cubeCage();
    const plan = buildPlan(cage);
    const msg = 'the plan is for 8 vertices, got positions for 7';
    expect(thrown(() => new LimitEvaluator(plan, new Float64Array(21))).message).toBe(msg);
    const ev = new LimitEvaluator(plan, cage.positions);
    const e = thrown(() => ev.setCage(new Float64Array(21)));
    expect([e.kind, e.message]).toEqual(['option', msg]);
  });
});

describe('evaluate: arguments', () => {
  it('a sample outside the ptex faces or the unit square: an option error with the sample', () => {
    const cage = cubeCage();
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const out = new Float64Array(12);
    for (const [p, u, v] of [
      [-1, 0.5, 0.5],
      [6, 0.5, 0.5],
      [1.5, 0.5, 0.5],
      [0, -0.01, 0.5],
      [0, 1.01, 0.5],
      [0, 0.5, -0.01],
      [0, 0.5, 1.01],
      [0, Number.NaN, 0.5],
      [0, 0.5, Number.NaN],
    ] as const) {
      const e = thrown(() => ev.evaluate(p, u, v, out));
      expect([e.kind, e.message]).toEqual(['option', `sample (${p}, ${u}, ${v}) is outside the ptex faces [0, 6) × [0,1]²`]);
    }
    // The edges of the ranges are inside.
    for (const [p, u, v] of [
      [0, 0, 0],
      [5, 1, 1],
      [5, 0, 1],
    ] as const)
      expect(ev.evaluate(p, u, v, out)).toBe(true);
  });
});

describe('evaluateLimit', () => {
  it('caches an evaluator per positions array: the same array is the surface it was first given', () => {
    const cage = cubeCage();
    const plan = buildPlan(cage);
    const P = cage.positions.slice();
    const first = evaluateLimit(plan, P, 1, 0.3, 0.4)!;
    P.fill(0); // in place: the cached evaluator keeps the surface it computed (documented)
    expect(evaluateLimit(plan, P, 1, 0.3, 0.4)).toEqual(first);
    // A new array is a new surface.
    const flat = evaluateLimit(plan, new Float64Array(24), 1, 0.3, 0.4)!;
    expect(flat.position).toEqual([0, 0, 0]);
    // A second plan of the same cage has its own cache.
    expect(evaluateLimit(buildPlan(cage), P, 1, 0.3, 0.4)!.position).toEqual([0, 0, 0]);
  });
});

describe('a corner whose one-sided tangents vanish (boundary corners with one face)', () => {
  it('its normal is the one VANISHING_STEP inside the face; position and derivatives its own', () => {
    const cage = gridCage(2);
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const corner = new Float64Array(12);
    const inside = new Float64Array(12);
    // Each ptex face of the 2 × 2 grid has one corner of the grid; find it as the corner with a
    // vanishing normal: its sample is flagged near-degenerate.
    let found = 0;
    for (let f = 0; f < 4; f++) {
      for (const [u, v] of [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ] as const) {
        expect(ev.evaluate(f, u, v, corner)).toBe(true);
        if (!ev.lastSampleNearDegenerate) continue;
        found++;
        const kind = ev.lastSampleKind;
        expect(kind).toBe(3);
        ev.evaluate(f, u + (0.5 - u) * VANISHING_STEP, v + (0.5 - v) * VANISHING_STEP, inside);
        expect(Array.from(corner.subarray(9, 12))).toEqual(Array.from(inside.subarray(9, 12)));
        expect(Math.hypot(...corner.subarray(9, 12))).toBeCloseTo(1, 12);
        // The corner's own position: the boundary curve's limit mask (1, 4, 1)/6 over the
        // corner and its two neighbours along the boundary (the face's edges at that corner).
        const fv = cage.faceVertices.subarray(4 * f, 4 * f + 4);
        const k = u === 0 ? (v === 0 ? 0 : 3) : v === 0 ? 1 : 2;
        const [c, a, b] = [fv[k]!, fv[(k + 1) & 3]!, fv[(k + 3) & 3]!];
        const P = cage.positions;
        const want = [0, 1, 2].map((x) => (P[3 * a + x]! + 4 * P[3 * c + x]! + P[3 * b + x]!) / 6);
        expect(Math.hypot(corner[0]! - want[0]!, corner[1]! - want[1]!, corner[2]! - want[2]!)).toBeLessThan(1e-14);
        expect(Math.hypot(corner[0]! - inside[0]!, corner[1]! - inside[1]!)).toBeGreaterThan(1e-5);
        // Flags and kind are the corner sample's, not the inside one's.
        ev.evaluate(f, u, v, corner);
        expect(ev.lastSampleKind).toBe(kind);
        expect(ev.lastSampleNearDegenerate).toBe(true);
      }
    }
    expect(found).toBe(4);
    // Away from the grid's corners nothing is near-degenerate.
    ev.evaluate(0, 0.5, 0.5, corner);
    expect(ev.lastSampleNearDegenerate).toBe(false);
  });
});

describe('lastSampleNearDegenerate', () => {
  const shared = (name: string) => {
    const file = join(repoRoot, '..', 'shared', 'meshes', 'opensubdiv', name);
    return parseObj(readFileSync(file, 'utf8'), { file }).cage;
  };

  it('set in an innermost cell with a corner without a one-sided normal, clear in one without', () => {
    const corner = 2 ** -12;
    // The 2 × 2 grid: ptex face f's grid corner is its corner with no other face.
    const grid = gridCage(2);
    const g = new LimitEvaluator(buildPlan(grid), grid.positions);
    const out = new Float64Array(12);
    let flagged = 0;
    for (let f = 0; f < 4; f++) {
      for (const [u, v] of [
        [corner, corner],
        [1 - corner, corner],
        [1 - corner, 1 - corner],
        [corner, 1 - corner],
      ] as const) {
        g.evaluate(f, u, v, out);
        if (g.lastSampleKind === 3 && g.lastSampleNearDegenerate) flagged++;
      }
    }
    expect(flagged).toBe(4); // one corner-ward sample per face
    // The cube: every corner has a one-sided normal, so no innermost cell is flagged.
    const cube = cubeCage();
    const c = new LimitEvaluator(buildPlan(cube), cube.positions);
    let cells = 0;
    for (let f = 0; f < 6; f++) {
      c.evaluate(f, corner, corner, out);
      expect(c.lastSampleKind).toBe(3);
      expect(c.lastSampleNearDegenerate).toBe(false);
      cells++;
    }
    expect(cells).toBe(6);
  });

  it('never set at an exact irregular corner (kind 2), and cleared by the next sample', () => {
    const cage = shared('catmark_gregory_test4.obj');
    const ev = new LimitEvaluator(buildPlan(cage), cage.positions);
    const out = new Float64Array(12);
    let exact = 0;
    for (let f = 0; f < ev.numPtexFaces; f++) {
      for (const [u, v] of [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ] as const) {
        ev.evaluate(f, u, v, out);
        if (ev.lastSampleKind !== 2) continue;
        exact++;
        expect(ev.lastSampleNearDegenerate).toBe(false);
      }
    }
    expect(exact).toBeGreaterThan(0);
    const grid = gridCage(2);
    const g = new LimitEvaluator(buildPlan(grid), grid.positions);
    const d = 2 ** -12;
    const flagged = (
      [
        [d, d],
        [1 - d, d],
        [1 - d, 1 - d],
        [d, 1 - d],
      ] as const
    ).filter(([u, v]) => (g.evaluate(0, u, v, out), g.lastSampleNearDegenerate));
    expect(flagged.length).toBe(1);
    g.evaluate(0, flagged[0]![0], flagged[0]![1], out);
    expect(g.lastSampleNearDegenerate).toBe(true);
    g.evaluate(0, 0.5, 0.5, out);
    expect(g.lastSampleKind).toBe(1);
    expect(g.lastSampleNearDegenerate).toBe(false);
  });
});
