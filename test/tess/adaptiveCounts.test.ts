/**
 * src/tess/adaptive.ts at its edges (issue 26 item 6: what its mutation run showed unheld):
 * the factor errors word for word, the 4096 bounds, the 32-bit limits of `adaptiveCounts` at and
 * one past them, holes' factors never read (not even to size scratch space), a culled face
 * followed by others, and faces that repeat a vertex or an edge (each output index written once).
 */
import { describe, expect, it } from 'vitest';
import type { LimitEvaluator } from '../../src/eval/limit.js';
import { cubeCage, gridCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { buildPlan } from '../../src/plan/plan.js';
import {
  type AdaptiveFactors,
  MAX_ADAPTIVE_FACTOR,
  adaptiveCounts,
  domainTriangleCount,
  tessellateAdaptive,
  validateAdaptiveFactors,
} from '../../src/tess/adaptive.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { thrown } from '../helpers.js';

const MAX_INDEX = 0xffffffff;

function setup(cage: Cage) {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  return { plan, base, layout: tessLayout(plan, base) };
}

/** Writes (ptex, u, v) as the position and the call's number as the normal's x. */
function recorder() {
  const rec = {
    calls: 0,
    evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
      out[0] = ptex;
      out[1] = u;
      out[2] = v;
      out[9] = rec.calls++;
      out[10] = 0;
      out[11] = 0;
      return true;
    },
  };
  return rec as typeof rec & LimitEvaluator;
}

const factors = (nE: number, nF: number, k: number, m: number): AdaptiveFactors => ({
  edge: new Uint32Array(nE).fill(k),
  face: new Uint32Array(nF).fill(m),
});

describe('factor errors, word for word', () => {
  const s = setup(cubeCage());
  const validate = (F: Partial<AdaptiveFactors> & Record<string, unknown>) => () =>
    validateAdaptiveFactors(s.layout, s.base, { ...factors(12, 6, 2, 2), ...F } as AdaptiveFactors);

  it('arrays of the wrong length or kind say what they got', () => {
    const cases: [Record<string, unknown>, string][] = [
      [{ edge: new Uint32Array(3) }, 'edge factors must be a Uint32Array with one entry per edge (12), got 3 entries'],
      [{ face: new Uint32Array(7) }, 'face factors must be a Uint32Array with one entry per face (6), got 7 entries'],
      [{ edge: new Float32Array(12) }, 'edge factors must be a Uint32Array with one entry per edge (12), got Float32Array'],
      [{ face: Array(6).fill(2) }, 'face factors must be a Uint32Array with one entry per face (6), got Array'],
      [{ edge: null }, 'edge factors must be a Uint32Array with one entry per edge (12), got null'],
      [{ face: undefined }, 'face factors must be a Uint32Array with one entry per face (6), got undefined'],
      [{ edge: Object.create(null) }, 'edge factors must be a Uint32Array with one entry per edge (12), got object'],
    ];
    for (const [F, message] of cases) {
      const e = thrown(validate(F));
      expect(e.kind).toBe('option');
      expect(e.detail).toBe(message);
    }
  });

  it('a bad face or edge factor: the range in the message, the element in the location', () => {
    const face = new Uint32Array(6).fill(2);
    face[4] = 1;
    let e = thrown(validate({ face }));
    expect(e.detail).toBe(`face factor must be 0 (culled) or from 2 to ${MAX_ADAPTIVE_FACTOR}, got 1`);
    expect(e.location).toEqual({ face: 4 });
    const edge = new Uint32Array(12).fill(2);
    edge[9] = MAX_ADAPTIVE_FACTOR + 1;
    e = thrown(validate({ edge }));
    expect(e.detail).toBe(`edge factor must be from 1 to ${MAX_ADAPTIVE_FACTOR}, got ${MAX_ADAPTIVE_FACTOR + 1}`);
    expect(e.location).toEqual({ edge: 9 });
  });

  it(`${MAX_ADAPTIVE_FACTOR} is a valid face factor, and 0 (culled)`, () => {
    const face = new Uint32Array(6).fill(2);
    face[2] = MAX_ADAPTIVE_FACTOR;
    face[3] = 0;
    expect(validate({ face })).not.toThrow();
  });
});

describe('adaptiveCounts at the 32-bit limits', () => {
  it('edge samples alone past 2^32 − 1: the same limit error, before any face is counted', () => {
    const s = setup(cubeCage());
    const F = factors(12, 6, 0x20000000, 2); // 12 × (2^29 − 1) > 2^32
    const e = thrown(() => adaptiveCounts(s.layout, s.base, F));
    expect(e.kind).toBe('limit');
    expect(e.detail).toBe('adaptive tessellation has more than 2^32 vertices');
  });

  it('vertices: 2^32 − 1 in all is allowed, one more is a limit error (faces culled: edge samples only)', () => {
    const s = setup(cubeCage());
    // 12 edges' samples (k − 1 each) + 8 cage vertices = 2^32 − 1.
    const F = factors(12, 6, 357913941, 0);
    F.edge[0] = 357913941 + 7;
    const c = adaptiveCounts(s.layout, s.base, F);
    expect(c.vertices).toBe(MAX_INDEX);
    expect(c.triangles).toBe(0);
    expect(c.edgeOffsets[12]).toBe(MAX_INDEX - 8);
    expect(Array.from(c.faceBlocks)).toEqual(Array(7).fill(MAX_INDEX));
    F.edge[5]++;
    const e = thrown(() => adaptiveCounts(s.layout, s.base, F));
    expect(e.kind).toBe('limit');
    expect(e.detail).toBe('adaptive tessellation has more than 2^32 vertices');
  });

  it('triangle indices: 3·T = 2^32 − 1 is allowed, one triangle more is a limit error', () => {
    const s = setup(gridCage(1));
    // One quad, m = 2: its triangles are the sum of its four side factors.
    const F = { edge: Uint32Array.of(MAX_INDEX / 3 - 3, 1, 1, 1), face: Uint32Array.of(2) };
    const c = adaptiveCounts(s.layout, s.base, F);
    expect(3 * c.triangles).toBe(MAX_INDEX);
    expect(c.vertices).toBe(4 + MAX_INDEX / 3 - 4 + 1);
    F.edge[1] = 2;
    const e = thrown(() => adaptiveCounts(s.layout, s.base, F));
    expect(e.kind).toBe('limit');
    expect(e.detail).toBe('adaptive tessellation has more than 2^32 triangle indices');
  });
});

describe('what tessellateAdaptive reads', () => {
  it('domainTriangleCount (the WGSL domainTriangles mirror): 2(m − 2)² + Σ (s_k + m − 2)', () => {
    const spec = (m: number, s: number[]) => 2 * (m - 2) ** 2 + s.reduce((x, k) => x + k + m - 2, 0);
    for (const [m, s] of [
      [2, [1, 1, 1, 1]],
      [5, [3, 6, 2, 4]],
      [9, [1, 17, 4, 64]],
    ] as [number, number[]][]) {
      expect(domainTriangleCount(m, s[0]!, s[1]!, s[2]!, s[3]!)).toBe(spec(m, s));
    }
    expect(domainTriangleCount(5, 3, 6, 2, 4)).toBe(45);
  });

  it("a hole's factors are not validated: an out-of-range one is ignored", () => {
    const cage = cubeCage();
    cage.holes = Uint32Array.of(1);
    const s = setup(cage);
    const F = factors(12, 6, 2, 3);
    F.face[1] = 5000; // past MAX_ADAPTIVE_FACTOR: an option error on any other face
    const t = tessellateAdaptive(s.plan, s.base, recorder(), F);
    expect(t.triangles.length / 3).toBe(5 * (2 + 4 + 8));
  });

  it('a culled face before others: the others keep their own triangles, in order', () => {
    const s = setup(cubeCage());
    const F = factors(12, 6, 3, 4);
    F.edge[2] = 5;
    const all = tessellateAdaptive(s.plan, s.base, recorder(), F);
    F.face[0] = 0;
    const culled = tessellateAdaptive(s.plan, s.base, recorder(), F);
    // As (ptex, u, v) triples (the recorder's positions), face 0's 2·2² + 4·2 + Σ k triangles come
    // first in the full output; the rest is the culled output exactly.
    let first = 16;
    for (let k = 0; k < 4; k++) first += F.edge[s.base.faceEdges[k]!]!;
    expect(first).toBeGreaterThan(28); // edge 2 (k = 5) is one of face 0's
    const corners = (t: typeof all, from: number) =>
      Array.from(t.triangles.subarray(3 * from), (i) => Array.from(t.positions.subarray(3 * i, 3 * i + 3)));
    expect(culled.triangles.length / 3).toBe(all.triangles.length / 3 - first);
    expect(corners(culled, 0)).toEqual(corners(all, first));
  });

  it('a culled triangle or n-gon: its owned corners and edge samples, no centre, no triangles', () => {
    const s = setup(
      makeCage(
        [0, 0, 0, 1, 0, 0, 2, 1, 0, 1, 2, 0, 0, 1, 0, 3, 3, 0],
        [
          [0, 1, 2, 3, 4],
          [1, 5, 2],
        ],
      ),
    );
    const full = tessellateAdaptive(s.plan, s.base, recorder(), factors(s.base.numEdges, 2, 4, 3));
    const corners = (t: typeof full, from: number, to: number) =>
      Array.from(t.triangles.subarray(3 * from, 3 * to), (i) => Array.from(t.positions.subarray(3 * i, 3 * i + 3)));
    // m = 3: the pentagon 5·(2·1² + 6·3 − 8) + 5·4 = 80 triangles, the triangle 3·12 + 3·4 = 48.
    expect(full.triangles.length / 3).toBe(128);
    for (const [culled, kept] of [
      [0, [80, 128]],
      [1, [0, 80]],
    ] as const) {
      const F = factors(s.base.numEdges, 2, 4, 3);
      F.face[culled] = 0;
      const ev = recorder();
      const t = tessellateAdaptive(s.plan, s.base, ev, F);
      expect(ev.calls, `face ${culled} culled`).toBe(t.positions.length / 3);
      expect(corners(t, 0, t.triangles.length / 3)).toEqual(corners(full, kept[0], kept[1]));
    }
  });

  const positions = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, -1, 0, 1, -1, 0, 2, 2, 2, 3, 3, 0];
  const repeats: [string, number[][]][] = [
    [
      'a quad repeating a vertex (a degenerate edge)',
      [
        [0, 1, 2, 3],
        [1, 0, 4, 5],
        [1, 0, 6, 7],
        [2, 8, 8, 3],
      ],
    ],
    ['a quad repeating a vertex and its edges', [[0, 1, 0, 2]]],
    [
      'a pentagon repeating a vertex',
      [
        [0, 1, 2],
        [0, 2, 9, 0, 4],
      ],
    ],
  ];
  it.each(repeats)('%s: every output index written exactly once', (_, faces) => {
    const s = setup(makeCage(positions, faces));
    const ev = recorder();
    const t = tessellateAdaptive(s.plan, s.base, ev, factors(s.base.numEdges, s.base.numFaces, 4, 3));
    const V = t.positions.length / 3;
    expect(ev.calls).toBe(V);
    const order = Array.from({ length: V }, (_, i) => t.normals[3 * i]!).sort((a, b) => a - b);
    expect(order).toEqual(Array.from({ length: V }, (_, i) => i));
  });
});
