/**
 * Adaptive tessellation (src/tess/adaptive.ts, whose header is the contract with the WGSL
 * mirror): with constant factors it reproduces tessellateUniform's vertices exactly; with
 * random factors (fixed PRNG) the layout fills each index from the specified (ptex, u, v),
 * every triangle corner is its domain point, counts match the formulas, closed cages give
 * closed consistently oriented 2-manifolds, open and holed ones manifolds with the expected
 * boundary, shared edges are stitched to the same indices, and bad factors name the culprit.
 */
import { describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { BUILTIN_CAGES, cubeCage, gridCage, pyramidCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { type Plan, buildPlan } from '../../src/plan/plan.js';
import { type AdaptiveFactors, adaptiveCounts, adaptiveOutputSize, tessellateAdaptive } from '../../src/tess/adaptive.js';
import { type Tessellation, tessLayout, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';
import { thrown } from '../helpers.js';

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

function cageOf(name: string): Cage {
  if (name === 'prism') return parseObj(PRISM).cage;
  if (name === 'prism-holed') return parseObj(`${PRISM}t hole 2/0/0 1 4\n`).cage;
  if (name === 'mixed') return parseObj(MIXED).cage;
  if (name === 'cube-holed') {
    const c = cubeCage();
    c.holes = Uint32Array.of(1);
    return c;
  }
  if (name === 'pyramid-holed') {
    const c = pyramidCage();
    c.holes = Uint32Array.of(2);
    return c;
  }
  return BUILTIN_CAGES[name]!();
}

interface Setup {
  cage: Cage;
  plan: Plan;
  base: Level;
  ev: LimitEvaluator;
}

const setups = new Map<string, Setup>();
function setup(name: string): Setup {
  let s = setups.get(name);
  if (!s) {
    const cage = cageOf(name);
    const plan = buildPlan(cage);
    s = { cage, plan, base: buildTopology(cage).level, ev: new LimitEvaluator(plan, cage.positions) };
    setups.set(name, s);
  }
  return s;
}

const isHole = (s: Setup, f: number) => s.plan.regionKind[s.plan.ptexRegionOffset[s.plan.facePtexOffset[f]!]!] === 0;
const corners = (s: Setup, f: number) => [...s.base.faceVertices.subarray(s.base.faceOffsets[f]!, s.base.faceOffsets[f + 1]!)];
const edgesOf = (s: Setup, f: number) => [...s.base.faceEdges.subarray(s.base.faceOffsets[f]!, s.base.faceOffsets[f + 1]!)];

/** mulberry32: a small seeded PRNG. */
function prng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** Random valid factors: k ∈ 1..maxK (even, 2..maxK, on edges of non-hole non-quads), m ∈ 2..maxM; holes and unused edges get 0 (ignored). */
function randomFactors(s: Setup, seed: number, maxK = 7, maxM = 6): AdaptiveFactors {
  const rnd = prng(seed);
  const int = (lo: number, hi: number) => lo + Math.floor(rnd() * (hi - lo + 1));
  const { base } = s;
  const even = new Uint8Array(base.numEdges);
  const used = new Uint8Array(base.numEdges);
  const face = new Uint32Array(base.numFaces);
  for (let f = 0; f < base.numFaces; f++) {
    if (isHole(s, f)) continue;
    face[f] = int(2, maxM);
    for (const e of edgesOf(s, f)) {
      used[e] = 1;
      if (corners(s, f).length !== 4) even[e] = 1;
    }
  }
  const edge = new Uint32Array(base.numEdges);
  for (let e = 0; e < base.numEdges; e++) if (used[e]) edge[e] = even[e] ? 2 * int(1, maxK >> 1) : int(1, maxK);
  return { edge, face };
}

/** The factors that make adaptive coincide with uniform K: k_e = K, m_f = K (quads) or K/2. */
function uniformFactors(s: Setup, K: number): AdaptiveFactors {
  const face = new Uint32Array(s.base.numFaces);
  for (let f = 0; f < s.base.numFaces; f++) face[f] = corners(s, f).length === 4 ? K : K / 2;
  return { edge: new Uint32Array(s.base.numEdges).fill(K), face };
}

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
  return stub as typeof stub & LimitEvaluator;
}

type Uvp = [number, number, number];

/**
 * The spec's triangles in (ptex, u, v) of their own domain, for each non-hole face in order:
 * a second implementation of the pattern that knows nothing of output indices.
 */
function expectedTriangles(s: Setup, F: AdaptiveFactors): { tris: Uvp[][]; perFace: number[] } {
  const tris: Uvp[][] = [];
  const perFace: number[] = [];
  const domain = (ptex: number, m: number, sides: number[]) => {
    const P = (i: number, j: number): Uvp => [ptex, i / m, j / m];
    for (let j = 1; j <= m - 2; j++)
      for (let i = 1; i <= m - 2; i++) tris.push([P(i, j), P(i + 1, j), P(i + 1, j + 1)], [P(i, j), P(i + 1, j + 1), P(i, j + 1)]);
    for (let k = 0; k < 4; k++) {
      const sk = sides[k]!;
      const O = (a: number): Uvp =>
        k === 0 ? [ptex, a / sk, 0] : k === 1 ? [ptex, 1, a / sk] : k === 2 ? [ptex, (sk - a) / sk, 1] : [ptex, 0, (sk - a) / sk];
      const I = (b: number): Uvp => (k === 0 ? P(b + 1, 1) : k === 1 ? P(m - 1, b + 1) : k === 2 ? P(m - 1 - b, m - 1) : P(1, m - 1 - b));
      let a = 0;
      let b = 0;
      while (a < sk || b < m - 2) {
        if (b === m - 2 || (a < sk && (a + 1) * m <= (b + 2) * sk)) tris.push([O(a), O(a + 1), I(b)]), a++;
        else tris.push([O(a), I(b + 1), I(b)]), b++;
      }
    }
  };
  for (let f = 0; f < s.base.numFaces; f++) {
    if (isHole(s, f)) continue;
    const before = tris.length;
    const es = edgesOf(s, f);
    const n = es.length;
    const m = F.face[f]!;
    const p0 = s.plan.facePtexOffset[f]!;
    if (n === 4)
      domain(
        p0,
        m,
        es.map((e) => F.edge[e]!),
      );
    else for (let c = 0; c < n; c++) domain(p0 + c, m, [F.edge[es[c]!]! / 2, m, m, F.edge[es[(c + n - 1) % n]!]! / 2]);
    perFace.push(tris.length - before);
  }
  return { tris, perFace };
}

/** Vertex and triangle counts from the formulas, computed independently of the library. */
function expectedCounts(s: Setup, F: AdaptiveFactors): { vertices: number; triangles: number } {
  const L = tessLayout(s.plan, s.base);
  let vertices = L.numUsedVertices;
  for (let e = 0; e < s.base.numEdges; e++) if (L.edgeRank[e]! >= 0) vertices += F.edge[e]! - 1;
  let triangles = 0;
  const dom = (m: number, sides: number[]) => 2 * (m - 2) ** 2 + sides.reduce((x, sk) => x + sk + m - 2, 0);
  for (let f = 0; f < s.base.numFaces; f++) {
    if (isHole(s, f)) continue;
    const es = edgesOf(s, f);
    const n = es.length;
    const m = F.face[f]!;
    if (n === 4) {
      vertices += (m - 1) ** 2;
      triangles += dom(
        m,
        es.map((e) => F.edge[e]!),
      );
    } else {
      vertices += 1 + n * (m - 1) + n * (m - 1) ** 2;
      for (let c = 0; c < n; c++) triangles += dom(m, [F.edge[es[c]!]! / 2, m, m, F.edge[es[(c + n - 1) % n]!]! / 2]);
    }
  }
  return { vertices, triangles };
}

interface Manifold {
  /** Undirected edges used once (boundary). */
  boundary: number;
  /** Undirected edges used more than twice, or twice in the same direction. */
  bad: number;
  edges: number;
  degenerate: number;
  unusedVertices: number;
}

function manifold(t: Tessellation): Manifold {
  const V = t.positions.length / 3;
  const directed = new Map<number, number>();
  const used = new Uint8Array(V);
  const T = t.triangles;
  let degenerate = 0;
  for (let i = 0; i < T.length; i += 3) {
    const [a, b, c] = [T[i]!, T[i + 1]!, T[i + 2]!];
    if (a === b || b === c || a === c) degenerate++;
    used[a] = used[b] = used[c] = 1;
    for (const [p, q] of [
      [a, b],
      [b, c],
      [c, a],
    ] as const)
      directed.set(p * V + q, (directed.get(p * V + q) ?? 0) + 1);
  }
  let boundary = 0;
  let bad = 0;
  let edges = 0;
  for (const [key, count] of directed) {
    const p = Math.floor(key / V);
    const q = key % V;
    const back = directed.get(q * V + p) ?? 0;
    if (count !== 1 || back > 1) bad++;
    if (back === 0) boundary++, edges++;
    else if (p < q) edges++;
  }
  return { boundary, bad, edges, degenerate, unusedVertices: used.length - used.reduce((x, u) => x + u, 0) };
}

const ALL = ['cube', 'creased-cube', 'torus', 'pyramid', 'grid', 'prism', 'prism-holed', 'cube-holed', 'pyramid-holed', 'mixed'] as const;
const CLOSED = new Set(['cube', 'creased-cube', 'torus', 'pyramid', 'prism']);
const SEEDS = [1, 2, 3];

describe.each(ALL)('%s: constant factors reproduce uniform tessellation', (name) => {
  const s = setup(name);
  const quadsOnly = Array.from({ length: s.base.numFaces }, (_, f) => corners(s, f).length).every((n) => n === 4);
  for (const K of quadsOnly ? [2, 3, 5] : [4, 6]) {
    it(`K = ${K}: the same vertices (bit for bit) and the same counts`, () => {
      const u = tessellateUniform(s.plan, s.base, s.ev, K);
      const F = uniformFactors(s, K);
      const a = tessellateAdaptive(s.plan, s.base, s.ev, F);
      expect(a.positions).toEqual(u.positions);
      expect(a.normals).toEqual(u.normals);
      expect(a.triangles.length).toBe(u.triangles.length);
      // The boundary of every face's patch is the same polyline; only the inside differs.
      const mu = manifold(u);
      const ma = manifold(a);
      expect(ma).toEqual(mu);
    });
  }
});

describe.each(ALL)('%s: random factors', (name) => {
  const s = setup(name);
  const L = tessLayout(s.plan, s.base);
  const { base, plan } = s;

  for (const seed of SEEDS) {
    const F = randomFactors(s, seed);

    it(`seed ${seed}: each output index is written once, from the specified (ptex, u, v)`, () => {
      const stub = stubEvaluator();
      const t = tessellateAdaptive(plan, base, stub, F);
      const nOut = t.positions.length / 3;
      expect(stub.calls).toBe(nOut);
      const ids = new Set<number>();
      for (let i = 0; i < nOut; i++) ids.add(t.normals[3 * i]!);
      expect(ids.size).toBe(nOut);
      expect(ids.has(0)).toBe(false);
      const at = (index: number) => [t.positions[3 * index]!, t.positions[3 * index + 1]!, t.positions[3 * index + 2]!];
      const bad: string[] = [];
      const check = (index: number, want: number[], what: string) => {
        const got = at(index);
        if (got.some((x, i) => x !== want[i]) && bad.length < 5) bad.push(`${what} @${index}: got ${got}, want ${want}`);
      };

      for (let v = 0; v < base.numVertices; v++) {
        if (L.vertexSlot[v]! < 0) continue;
        const f = L.vertexOwner[v]!;
        const cs = corners(s, f);
        const k = cs.indexOf(v);
        const p0 = plan.facePtexOffset[f]!;
        check(L.vertexSlot[v]!, cs.length === 4 ? [p0, k === 1 || k === 2 ? 1 : 0, k >= 2 ? 1 : 0] : [p0 + k, 0, 0], `vertex ${v}`);
      }
      const B = L.numUsedVertices;
      let offset = 0;
      for (let e = 0; e < base.numEdges; e++) {
        if (L.edgeRank[e]! < 0) continue;
        const f = L.edgeOwner[e]!;
        const cs = corners(s, f);
        const n = cs.length;
        const k = edgesOf(s, f).indexOf(e);
        const p0 = plan.facePtexOffset[f]!;
        const K = F.edge[e]!;
        const h = K / 2;
        for (let sm = 1; sm < K; sm++) {
          const tk = base.edgeVertices[2 * e] === cs[k] ? sm : K - sm;
          let want: number[];
          if (n === 4)
            want = [
              [p0, tk / K, 0],
              [p0, 1, tk / K],
              [p0, (K - tk) / K, 1],
              [p0, 0, (K - tk) / K],
            ][k]!;
          else if (tk <= h) want = [p0 + k, tk / h, 0];
          else want = [p0 + ((k + 1) % n), 0, (K - tk) / h];
          check(B + offset + sm - 1, want, `edge ${e} sample ${sm}`);
        }
        offset += K - 1;
      }
      let block = B + offset;
      for (let f = 0; f < base.numFaces; f++) {
        if (!L.faceUsed[f]) continue;
        const n = corners(s, f).length;
        const p0 = plan.facePtexOffset[f]!;
        const m = F.face[f]!;
        const m1 = m - 1;
        if (n === 4) {
          for (let j = 1; j < m; j++)
            for (let i = 1; i < m; i++) check(block + (i - 1) + (j - 1) * m1, [p0, i / m, j / m], `face ${f} (${i}, ${j})`);
          block += m1 * m1;
        } else {
          check(block, [p0, 1, 1], `face ${f} centre`);
          for (let c = 0; c < n; c++) {
            for (let j = 1; j < m; j++) check(block + 1 + c * m1 + (j - 1), [p0 + c, 1, j / m], `face ${f} spoke ${c}`);
            for (let j = 1; j < m; j++) {
              for (let i = 1; i < m; i++)
                check(block + 1 + n * m1 + c * m1 * m1 + (i - 1) + (j - 1) * m1, [p0 + c, i / m, j / m], `face ${f}.${c} (${i}, ${j})`);
            }
          }
          block += 1 + n * m1 + n * m1 * m1;
        }
      }
      expect(bad).toEqual([]);
      expect(block).toBe(nOut);
    });

    it(`seed ${seed}: counts equal the formulas and adaptiveCounts' offsets`, () => {
      const t = tessellateAdaptive(plan, base, stubEvaluator(), F);
      const want = expectedCounts(s, F);
      expect({ vertices: t.positions.length / 3, triangles: t.triangles.length / 3 }).toEqual(want);
      expect(adaptiveOutputSize(L, base, F)).toEqual(want);
      const c = adaptiveCounts(L, base, F);
      const per = expectedTriangles(s, F).perFace;
      let q = 0;
      for (let f = 0; f < base.numFaces; f++) {
        expect(c.faceTriangles[f + 1]! - c.faceTriangles[f]!).toBe(L.faceUsed[f] ? per[q++] : 0);
      }
      expect(c.faceBlocks[0]).toBe(L.numUsedVertices + c.edgeOffsets[base.numEdges]!);
    });

    it(`seed ${seed}: every triangle corner is the limit point of its own domain point`, () => {
      const t = tessellateAdaptive(plan, base, s.ev, F);
      const want = expectedTriangles(s, F).tris;
      expect(t.triangles.length).toBe(3 * want.length);
      const sample = new Float64Array(12);
      let worst = 0;
      for (let q = 0; q < want.length; q++) {
        for (let k = 0; k < 3; k++) {
          const [ptex, u, v] = want[q]![k]!;
          s.ev.evaluate(ptex, u, v, sample);
          const x = t.triangles[3 * q + k]!;
          for (let c = 0; c < 3; c++) worst = Math.max(worst, Math.abs(t.positions[3 * x + c]! - sample[c]!));
        }
      }
      expect(worst).toBeLessThan(1e-9);
    });

    it(`seed ${seed}: ${CLOSED.has(name) ? 'a closed' : 'a'} consistently oriented 2-manifold, every vertex used, no degenerate triangle`, () => {
      const t = tessellateAdaptive(plan, base, stubEvaluator(), F);
      const mf = manifold(t);
      expect(mf.bad).toBe(0);
      expect(mf.degenerate).toBe(0);
      expect(mf.unusedVertices).toBe(0);
      // Boundary: k_e segments on each cage edge with one non-hole face.
      let boundary = 0;
      const faces = new Uint8Array(base.numEdges);
      for (let f = 0; f < base.numFaces; f++) if (!isHole(s, f)) for (const e of edgesOf(s, f)) faces[e]!++;
      for (let e = 0; e < base.numEdges; e++) if (faces[e] === 1) boundary += F.edge[e]!;
      expect(mf.boundary).toBe(boundary);
      if (CLOSED.has(name)) expect(boundary).toBe(0);
      // Euler characteristic of the used part of the cage.
      let usedFaces = 0;
      for (let f = 0; f < base.numFaces; f++) usedFaces += L.faceUsed[f]!;
      expect(t.positions.length / 3 - mf.edges + t.triangles.length / 3).toBe(L.numUsedVertices - L.numUsedEdges + usedFaces);
    });

    it(`seed ${seed}: a shared edge's samples exist once and both faces use exactly those indices`, () => {
      const t = tessellateAdaptive(plan, base, stubEvaluator(), F);
      const c = adaptiveCounts(L, base, F);
      const B = L.numUsedVertices;
      let samples = 0;
      for (let e = 0; e < base.numEdges; e++) if (L.edgeRank[e]! >= 0) samples += F.edge[e]! - 1;
      expect(c.faceBlocks[0]! - B).toBe(samples);
      // Edge-section indices referenced by each face, per edge.
      const edgeOfSample = new Int32Array(samples).fill(-1);
      for (let e = 0; e < base.numEdges; e++) {
        if (L.edgeRank[e]! < 0) continue;
        for (let i = 0; i < F.edge[e]! - 1; i++) {
          expect(edgeOfSample[c.edgeOffsets[e]! + i]).toBe(-1);
          edgeOfSample[c.edgeOffsets[e]! + i] = e;
        }
      }
      expect(edgeOfSample.indexOf(-1)).toBe(-1);
      const ownerOf = (x: number) => edgeOfSample[x - B]!;
      let shared = 0;
      for (let f = 0; f < base.numFaces; f++) {
        if (!L.faceUsed[f]) continue;
        const seen = new Map<number, Set<number>>();
        for (let i = 3 * c.faceTriangles[f]!; i < 3 * c.faceTriangles[f + 1]!; i++) {
          const x = t.triangles[i]!;
          if (x < B || x >= c.faceBlocks[0]!) continue;
          const e = ownerOf(x);
          if (!seen.has(e)) seen.set(e, new Set());
          seen.get(e)!.add(x);
        }
        const es = edgesOf(s, f);
        // A face references the samples of its own edges only, all of them.
        expect([...seen.keys()].every((e) => es.includes(e))).toBe(true);
        for (const e of es) {
          const want = Array.from({ length: F.edge[e]! - 1 }, (_, i) => B + c.edgeOffsets[e]! + i);
          expect([...(seen.get(e) ?? [])].sort((a, b) => a - b)).toEqual(want);
          if (L.edgeOwner[e] !== f) shared++;
        }
      }
      if (CLOSED.has(name)) expect(shared).toBe(base.numEdges);
    });
  }
});

function expectFacingNormals(t: Tessellation): void {
  let bad = 0;
  const P = t.positions;
  const N = t.normals;
  for (let i = 0; i < t.triangles.length; i += 3) {
    const [a, b, c] = [t.triangles[i]!, t.triangles[i + 1]!, t.triangles[i + 2]!];
    const e1 = [0, 1, 2].map((k) => P[3 * b + k]! - P[3 * a + k]!);
    const e2 = [0, 1, 2].map((k) => P[3 * c + k]! - P[3 * a + k]!);
    const n = [e1[1]! * e2[2]! - e1[2]! * e2[1]!, e1[2]! * e2[0]! - e1[0]! * e2[2]!, e1[0]! * e2[1]! - e1[1]! * e2[0]!];
    const vn = [0, 1, 2].map((k) => N[3 * a + k]! + N[3 * b + k]! + N[3 * c + k]!);
    if (n[0]! * vn[0]! + n[1]! * vn[1]! + n[2]! * vn[2]! <= 0) bad++;
  }
  expect(bad).toBe(0);
}

describe.each(['cube', 'pyramid', 'prism'] as const)('%s: triangles are counter-clockwise seen from outside', (name) => {
  const s = setup(name);
  for (const seed of [11, 12]) {
    it(`seed ${seed}`, () => expectFacingNormals(tessellateAdaptive(s.plan, s.base, s.ev, randomFactors(s, seed, 10, 8))));
  }
  it('extreme mismatch: k = 1 (or 2) on every edge, m = 9', () => {
    const F = randomFactors(s, 5);
    F.edge.fill(name === 'cube' ? 1 : 2);
    F.face.fill(9);
    expectFacingNormals(tessellateAdaptive(s.plan, s.base, s.ev, F));
  });
});

describe('factor validation', () => {
  const run = (name: string, edit: (F: AdaptiveFactors) => void) => {
    const s = setup(name);
    const F = randomFactors(s, 7);
    edit(F);
    return () => tessellateAdaptive(s.plan, s.base, stubEvaluator(), F);
  };

  it('k_e = 0 or > 4096: an option error naming the edge', () => {
    for (const k of [0, 4097]) {
      const err = thrown(run('cube', (F) => (F.edge[5] = k)));
      expect(err.kind).toBe('option');
      expect(err.location.edge).toBe(5);
      expect(err.message).toContain('edge 5');
    }
  });

  it('m_f = 1 or > 4096: an option error naming the face (0 means culled)', () => {
    for (const m of [1, 4097]) {
      const err = thrown(run('torus', (F) => (F.face[7] = m)));
      expect(err.kind).toBe('option');
      expect(err.location.face).toBe(7);
      expect(err.message).toContain('face 7');
    }
  });

  it('m_f = 0 culls the face: no interior, no triangles, its owned edge samples still evaluated', () => {
    const cage = BUILTIN_CAGES.cube!();
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const ev = new LimitEvaluator(plan, cage.positions);
    const edge = new Uint32Array(base.numEdges).fill(3);
    const all = tessellateAdaptive(plan, base, ev, { edge, face: new Uint32Array(base.numFaces).fill(3) });
    const face = new Uint32Array(base.numFaces).fill(3);
    face[0] = 0;
    const culled = tessellateAdaptive(plan, base, ev, { edge, face });
    // One face fewer: 2(m−2)² + 4(m−2) + 4·3 = 18 triangles and (m−1)² = 4 interior points.
    expect(culled.triangles.length / 3).toBe(all.triangles.length / 3 - 18);
    expect(culled.positions.length / 3).toBe(all.positions.length / 3 - 4);
    // Face 0 owns its edges' samples and corners: they are still there, at the same places.
    expect(Array.from(culled.positions.subarray(0, 3 * (8 + 12 * 2)))).toEqual(Array.from(all.positions.subarray(0, 3 * (8 + 12 * 2))));
  });

  it('an odd k_e on an edge of a triangle or n-gon: an option error that names the edge and says even', () => {
    const s = setup('pyramid');
    const e = edgesOf(s, 1)[2]!; // a side edge: two triangles
    const err = thrown(run('pyramid', (F) => (F.edge[e] = 3)));
    expect(err.kind).toBe('option');
    expect(err.location.edge).toBe(e);
    expect(err.message).toContain('even');
    const p = setup('prism');
    const pe = edgesOf(p, 0)[0]!; // a pentagon edge
    expect(thrown(run('prism', (F) => (F.edge[pe] = 5))).location.edge).toBe(pe);
  });

  it('odd k_e is fine on edges of quads only, also where the other face is a hole', () => {
    const s = setup('pyramid-holed'); // hole: triangle 2, whose base edge is shared with the quad
    const e = edgesOf(s, 2).find((x) => edgesOf(s, 0).includes(x))!;
    const F = randomFactors(s, 3);
    F.edge[e] = 3;
    const t = tessellateAdaptive(s.plan, s.base, stubEvaluator(), F);
    expect(t.triangles.length / 3).toBe(expectedCounts(s, F).triangles);
  });

  it('holes and unused edges are ignored', () => {
    const s = setup('cube-holed');
    const F = randomFactors(s, 4);
    expect(F.face[1]).toBe(0);
    const t = tessellateAdaptive(s.plan, s.base, stubEvaluator(), F);
    expect(t.triangles.length / 3).toBe(expectedCounts(s, F).triangles);
    const m = setup('mixed');
    const L = tessLayout(m.plan, m.base);
    const G = randomFactors(m, 4);
    expect(G.edge.some((k, e) => L.edgeRank[e]! < 0 && k === 0)).toBe(true);
    expect(() => tessellateAdaptive(m.plan, m.base, stubEvaluator(), G)).not.toThrow();
  });

  it('4096 is allowed: one edge of a single quad at 4096, the rest at 1, m = 2 → a fan of 4099 triangles', () => {
    const cage = gridCage(1);
    const plan = buildPlan(cage);
    const base = buildTopology(cage).level;
    const F = { edge: Uint32Array.of(4096, 1, 1, 1), face: Uint32Array.of(2) };
    const t = tessellateAdaptive(plan, base, stubEvaluator(), F);
    expect(t.triangles.length / 3).toBe(4099);
    expect(t.positions.length / 3).toBe(4 + 4095 + 1);
    expect(manifold(t)).toMatchObject({ bad: 0, degenerate: 0, unusedVertices: 0, boundary: 4099 });
  });

  it('factor arrays of the wrong length: option errors', () => {
    expect(thrown(run('cube', (F) => (F.edge = new Uint32Array(3).fill(2)))).kind).toBe('option');
    expect(thrown(run('cube', (F) => (F.face = new Uint32Array(7).fill(2)))).kind).toBe('option');
  });
});
