/**
 * The output layout of `tessellateUniform` (src/tess/uniform.ts header: the contract with
 * the WGSL kernel): the static layout (owners, slots, ranks), which (ptex, u, v) fills every
 * output index (a stub evaluator that writes its arguments as the position), that every
 * triangle corner is the limit point of its own face's grid point (so an index off by one
 * anywhere shows), and closed 2-manifold counts on mixed cages with holes and n-gons.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator, evaluateLimit } from '../../src/eval/limit.js';
import { BUILTIN_CAGES, cubeCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { type Plan, buildPlan } from '../../src/plan/plan.js';
import { faceBlockOffsets, faceInteriorCount, tessLayout, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';

/** A pentagonal prism: two pentagons and five quads, closed. */
const PRISM = (() => {
  const lines: string[] = [];
  for (let z = 0; z < 2; z++) {
    for (let k = 0; k < 5; k++) lines.push(`v ${Math.cos((2 * Math.PI * k) / 5)} ${Math.sin((2 * Math.PI * k) / 5)} ${z * 1.3}`);
  }
  lines.push('f 5 4 3 2 1', 'f 6 7 8 9 10');
  for (let k = 0; k < 5; k++) {
    const a = k + 1;
    const b = ((k + 1) % 5) + 1;
    lines.push(`f ${a} ${b} ${b + 5} ${a + 5}`);
  }
  return `${lines.join('\n')}\n`;
})();

/** Mixed and open: quads, triangles and a pentagon, one quad tagged as a hole. */
const MIXED = `
v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0.3
v 2 1 0
v 0 2 0
v 1 2 0
v 2 2 0
v 3 1 0.2
v 3 2.5 0
v 1.5 3 0.4
f 1 2 5 4
f 2 3 6 5
f 4 5 8 7
f 5 6 9 8
f 3 10 6
f 6 10 11 12 9
f 9 12 8
t hole 1/0/0 2
`;

/**
 * Faces that repeat a vertex (each first of its vertices' faces where that matters): a quad
 * closing on a degenerate edge, a pentagon that visits a vertex twice, and a pentagon with a
 * degenerate edge (whose samples are one point on the limit surface, so only the index checks
 * below see which way the edge is numbered).
 */
const REPEATS: Record<string, string> = {
  'repeat-quad': 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\nf 2 5 3 2\nf 1 2 3 4\n',
  'repeat-pentagon': 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 2 3\n',
  'degenerate-pentagon': 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0.5\nf 1 2 3 4\nf 2 5 6 6 3\n',
};

function cageOf(name: string): Cage {
  if (REPEATS[name]) return parseObj(REPEATS[name]).cage;
  if (name === 'prism') return parseObj(PRISM).cage;
  if (name === 'prism-holed') return parseObj(`${PRISM}t hole 2/0/0 1 4\n`).cage;
  if (name === 'pyramid-holed') return parseObj(`${pyramidCageObj()}t hole 1/0/0 2\n`).cage;
  if (name === 'mixed') return parseObj(MIXED).cage;
  if (name === 'torus') return torusCage(4, 3);
  return BUILTIN_CAGES[name]!();
}

function pyramidCageObj(): string {
  const c = pyramidCage();
  const lines: string[] = [];
  for (let i = 0; i < c.positions.length; i += 3) lines.push(`v ${c.positions[i]} ${c.positions[i + 1]} ${c.positions[i + 2]}`);
  for (let f = 0; f + 1 < c.faceOffsets.length; f++) {
    lines.push(`f ${[...c.faceVertices.subarray(c.faceOffsets[f]!, c.faceOffsets[f + 1]!)].map((v) => v + 1).join(' ')}`);
  }
  return `${lines.join('\n')}\n`;
}

interface Setup {
  cage: Cage;
  plan: Plan;
  base: Level;
}

function setup(name: string): Setup {
  const cage = cageOf(name);
  return { cage, plan: buildPlan(cage), base: buildTopology(cage).level };
}

const isHole = (s: Setup, f: number) => s.plan.regionKind[s.plan.ptexRegionOffset[s.plan.facePtexOffset[f]!]!] === 0;
const corners = (s: Setup, f: number) => [...s.base.faceVertices.subarray(s.base.faceOffsets[f]!, s.base.faceOffsets[f + 1]!)];
const edgesOf = (s: Setup, f: number) => [...s.base.faceEdges.subarray(s.base.faceOffsets[f]!, s.base.faceOffsets[f + 1]!)];

/** An evaluator that writes (ptex, u, v) as the position and a call counter as the normal's x. */
function stubEvaluator() {
  const stub = {
    calls: 0,
    evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
      out[0] = ptex;
      out[1] = u;
      out[2] = v;
      out[9] = ++stub.calls;
      out[10] = 0;
      out[11] = 0;
      return true;
    },
  };
  return stub;
}

const NAMES = [
  'cube',
  'creased-cube',
  'torus',
  'pyramid',
  'grid',
  'prism',
  'prism-holed',
  'pyramid-holed',
  'mixed',
  'repeat-quad',
  'repeat-pentagon',
  'degenerate-pentagon',
] as const;

describe.each(NAMES)('%s: static layout', (name) => {
  const s = setup(name);
  const L = tessLayout(s.plan, s.base);

  it('owners are the lowest non-hole face, slots and ranks count the used entries in order', () => {
    const { base } = s;
    const vOwner = new Int32Array(base.numVertices).fill(-1);
    const eOwner = new Int32Array(base.numEdges).fill(-1);
    for (let f = base.numFaces - 1; f >= 0; f--) {
      expect(L.faceUsed[f]).toBe(isHole(s, f) ? 0 : 1);
      if (isHole(s, f)) continue;
      for (const v of corners(s, f)) vOwner[v] = f;
      for (const e of edgesOf(s, f)) eOwner[e] = f;
    }
    expect([...L.vertexOwner]).toEqual([...vOwner]);
    expect([...L.edgeOwner]).toEqual([...eOwner]);
    let slot = 0;
    for (let v = 0; v < base.numVertices; v++) expect(L.vertexSlot[v]).toBe(vOwner[v]! >= 0 ? slot++ : -1);
    expect(L.numUsedVertices).toBe(slot);
    let rank = 0;
    for (let e = 0; e < base.numEdges; e++) expect(L.edgeRank[e]).toBe(eOwner[e]! >= 0 ? rank++ : -1);
    expect(L.numUsedEdges).toBe(rank);
    expect(L.vertexOwner).toBeInstanceOf(Int32Array);
    expect(L.edgeRank).toBeInstanceOf(Int32Array);
  });

  it.skipIf(!name.includes('holed') && name !== 'mixed')('holed cages really leave things unused', () => {
    expect(L.faceUsed.some((u) => u === 0)).toBe(true);
  });
});

function segmentsFor(s: Setup): number[] {
  const quadsOnly = Array.from({ length: s.base.numFaces }, (_, f) => corners(s, f).length).every((n) => n === 4);
  return quadsOnly ? [1, 2, 3, 4] : [2, 4, 6];
}

describe.each(NAMES)('%s: which (ptex, u, v) fills each output index', (name) => {
  const s = setup(name);
  const L = tessLayout(s.plan, s.base);
  const { base, plan } = s;
  for (const K of segmentsFor(s)) {
    it(`K = ${K}`, () => {
      const M = K / 2;
      const stub = stubEvaluator();
      const t = tessellateUniform(plan, base, stub as unknown as LimitEvaluator, K);
      const nOut = t.positions.length / 3;
      // Every output index written exactly once: one call per index, all call ids distinct and set.
      expect(stub.calls).toBe(nOut);
      const ids = new Set<number>();
      for (let i = 0; i < nOut; i++) ids.add(t.normals[3 * i]!);
      expect(ids.size).toBe(nOut);
      expect(ids.has(0)).toBe(false);
      const at = (index: number) => [t.positions[3 * index]!, t.positions[3 * index + 1]!, t.positions[3 * index + 2]!];

      // 1. Vertex section.
      for (let v = 0; v < base.numVertices; v++) {
        if (L.vertexSlot[v]! < 0) continue;
        const f = L.vertexOwner[v]!;
        const cs = corners(s, f);
        const k = cs.indexOf(v);
        const p0 = plan.facePtexOffset[f]!;
        const want = cs.length === 4 ? [p0, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0] : [p0 + k, 0, 0];
        expect(at(L.vertexSlot[v]!)).toEqual(want);
      }

      // 2. Edge section: sample s at fraction s/K from edgeVertices[2e].
      const B = L.numUsedVertices;
      for (let e = 0; e < base.numEdges; e++) {
        if (L.edgeRank[e]! < 0) continue;
        const f = L.edgeOwner[e]!;
        const cs = corners(s, f);
        const n = cs.length;
        const k = edgesOf(s, f).indexOf(e);
        const p0 = plan.facePtexOffset[f]!;
        for (let sm = 1; sm < K; sm++) {
          const tk = base.edgeVertices[2 * e] === cs[k] ? sm : K - sm; // steps from corner k
          let want: number[];
          if (n === 4)
            want = [
              [p0, tk / K, 0],
              [p0, 1, tk / K],
              [p0, (K - tk) / K, 1],
              [p0, 0, (K - tk) / K],
            ][k]!;
          else if (tk <= M) want = [p0 + k, tk / M, 0];
          else want = [p0 + ((k + 1) % n), 0, (K - tk) / M];
          expect(at(B + L.edgeRank[e]! * (K - 1) + sm - 1)).toEqual(want);
        }
      }

      // 3. Face blocks: contiguous, in face order, each point from its own face.
      const blocks = faceBlockOffsets(L, base, K);
      let next = B + L.numUsedEdges * (K - 1);
      for (let f = 0; f < base.numFaces; f++) {
        expect(blocks[f]).toBe(next);
        if (!L.faceUsed[f]) continue;
        const n = corners(s, f).length;
        const p0 = plan.facePtexOffset[f]!;
        const block = next;
        next += faceInteriorCount(n, K);
        if (n === 4) {
          for (let j = 1; j < K; j++)
            for (let i = 1; i < K; i++) expect(at(block + (i - 1) + (j - 1) * (K - 1))).toEqual([p0, i / K, j / K]);
        } else {
          expect(at(block)).toEqual([p0, 1, 1]);
          for (let c = 0; c < n; c++) {
            for (let j = 1; j < M; j++) expect(at(block + 1 + c * (M - 1) + (j - 1))).toEqual([p0 + c, 1, j / M]);
            for (let j = 1; j < M; j++) {
              for (let i = 1; i < M; i++) {
                expect(at(block + 1 + n * (M - 1) + c * (M - 1) ** 2 + (i - 1) + (j - 1) * (M - 1))).toEqual([p0 + c, i / M, j / M]);
              }
            }
          }
        }
      }
      expect(blocks[base.numFaces]).toBe(nOut);
      expect(next).toBe(nOut);
    });
  }
});

/** For each triangle in output order: its face's ptex face and the (u, v) of its three corners. */
function expectedTriangleCorners(s: Setup, K: number): Array<Array<[number, number, number]>> {
  const out: Array<Array<[number, number, number]>> = [];
  const cells = (ptex: number, G: number) => {
    for (let j = 0; j < G; j++) {
      for (let i = 0; i < G; i++) {
        const p = (a: number, b: number): [number, number, number] => [ptex, a / G, b / G];
        out.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)], [p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
      }
    }
  };
  for (let f = 0; f < s.base.numFaces; f++) {
    if (isHole(s, f)) continue;
    const n = corners(s, f).length;
    const p0 = s.plan.facePtexOffset[f]!;
    if (n === 4) cells(p0, K);
    else for (let c = 0; c < n; c++) cells(p0 + c, K / 2);
  }
  return out;
}

describe.each(NAMES)('%s: geometry of the output', (name) => {
  const s = setup(name);
  const L = tessLayout(s.plan, s.base);
  const ev = new LimitEvaluator(s.plan, s.cage.positions);
  const sample = new Float64Array(12);
  const tol = 1e-9;

  it('the vertex section holds each used cage vertex limit point (the same from every incident face)', () => {
    const K = 4;
    const t = tessellateUniform(s.plan, s.base, ev, K);
    for (let f = 0; f < s.base.numFaces; f++) {
      if (isHole(s, f)) continue;
      const cs = corners(s, f);
      const p0 = s.plan.facePtexOffset[f]!;
      cs.forEach((v, k) => {
        const r =
          cs.length === 4
            ? evaluateLimit(s.plan, s.cage.positions, p0, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0)
            : evaluateLimit(s.plan, s.cage.positions, p0 + k, 0, 0);
        const slot = L.vertexSlot[v]!;
        for (let c = 0; c < 3; c++) expect(Math.abs(t.positions[3 * slot + c]! - r!.position[c]!)).toBeLessThan(tol);
      });
    }
  });

  for (const K of segmentsFor(s)) {
    it(`K = ${K}: every output index is used by a triangle, no triangle repeats an index`, () => {
      const t = tessellateUniform(s.plan, s.base, stubEvaluator() as unknown as LimitEvaluator, K);
      const used = new Uint8Array(t.positions.length / 3);
      const T = t.triangles;
      let degenerate = 0;
      for (let i = 0; i < T.length; i += 3) {
        if (T[i] === T[i + 1] || T[i + 1] === T[i + 2] || T[i] === T[i + 2]) degenerate++;
        used[T[i]!] = used[T[i + 1]!] = used[T[i + 2]!] = 1;
      }
      // At K = 1 a quad's two triangles are its corners: one repeats a vertex the face repeats.
      const repeats = Array.from({ length: s.base.numFaces }, (_, f) => corners(s, f)).some((cs) => new Set(cs).size < cs.length);
      if (K > 1 || !repeats) expect(degenerate).toBe(0);
      expect(used.indexOf(0)).toBe(-1);
    });

    it(`K = ${K}: every triangle corner is the limit point of its own face's grid point`, () => {
      const t = tessellateUniform(s.plan, s.base, ev, K);
      const want = expectedTriangleCorners(s, K);
      expect(t.triangles.length).toBe(3 * want.length);
      let worst = 0;
      for (let q = 0; q < want.length; q++) {
        for (let k = 0; k < 3; k++) {
          const [ptex, u, v] = want[q]![k]!;
          ev.evaluate(ptex, u, v, sample);
          const x = t.triangles[3 * q + k]!;
          for (let c = 0; c < 3; c++) worst = Math.max(worst, Math.abs(t.positions[3 * x + c]! - sample[c]!));
        }
      }
      expect(worst).toBeLessThan(tol);
    });
  }
});

describe.each(['cube', 'creased-cube', 'torus', 'pyramid', 'prism'] as const)('%s: closed cage → closed indexed 2-manifold', (name) => {
  const s = setup(name);
  const L = tessLayout(s.plan, s.base);
  for (const K of segmentsFor(s)) {
    it(`K = ${K}: counts, no degenerate triangles, every edge in two triangles of opposite direction`, () => {
      const ev = stubEvaluator();
      const t = tessellateUniform(s.plan, s.base, ev as unknown as LimitEvaluator, K);
      const M = K / 2;
      let blocks = 0;
      let tris = 0;
      for (let f = 0; f < s.base.numFaces; f++) {
        const n = corners(s, f).length;
        blocks += n === 4 ? (K - 1) ** 2 : 1 + n * (M - 1) + n * (M - 1) ** 2;
        tris += n === 4 ? 2 * K * K : n * 2 * M * M;
      }
      const V = t.positions.length / 3;
      expect(L.numUsedVertices).toBe(s.base.numVertices);
      expect(L.numUsedEdges).toBe(s.base.numEdges);
      expect(V).toBe(s.base.numVertices + s.base.numEdges * (K - 1) + blocks);
      expect(t.triangles.length / 3).toBe(tris);
      const directed = new Map<number, number>();
      const used = new Uint8Array(V);
      const T = t.triangles;
      for (let i = 0; i < T.length; i += 3) {
        const [a, b, c] = [T[i]!, T[i + 1]!, T[i + 2]!];
        expect(a !== b && b !== c && a !== c).toBe(true);
        used[a] = used[b] = used[c] = 1;
        for (const [p, q] of [
          [a, b],
          [b, c],
          [c, a],
        ] as const)
          directed.set(p * V + q, (directed.get(p * V + q) ?? 0) + 1);
      }
      expect(used.every((u) => u === 1)).toBe(true);
      let bad = 0;
      for (const [key, count] of directed) {
        const p = Math.floor(key / V);
        const q = key % V;
        if (count !== 1 || directed.get(q * V + p) !== 1) bad++;
      }
      expect(bad).toBe(0);
      // Euler characteristic of a sphere (0 for the torus).
      const E = directed.size / 2;
      expect(V - E + t.triangles.length / 3).toBe(name === 'torus' ? 0 : 2);
    });
  }
});

describe('options', () => {
  it('holes need no even K check of their own: the cube with a hole still takes odd K', () => {
    const cage = cubeCage();
    cage.holes = Uint32Array.of(0);
    const plan = buildPlan(cage);
    const t = tessellateUniform(plan, buildTopology(cage).level, new LimitEvaluator(plan, cage.positions), 3);
    expect(t.triangles.length / 3).toBe(5 * 2 * 9);
  });

  it('faceInteriorCount: quads (K−1)², others 1 + n(M−1) + n(M−1)²', () => {
    expect(faceInteriorCount(4, 1)).toBe(0);
    expect(faceInteriorCount(4, 5)).toBe(16);
    expect(faceInteriorCount(3, 2)).toBe(1);
    expect(faceInteriorCount(5, 6)).toBe(1 + 10 + 20);
  });
});
