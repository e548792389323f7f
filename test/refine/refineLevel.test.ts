/**
 * refineTopology (src/refine/refineLevel.ts) checked whole, level by level: the child's incidence
 * against the child's own faces (every face corner, face edge and edge end listed exactly once,
 * at the right place), the numbering the file documents (child vertex, face and edge of each
 * parent element; the corner a child quad keeps), sharpness and rules of the halves of parent
 * edges, and the non-manifold flags, on cages with triangles, pentagons, boundaries, holes, a
 * non-manifold edge and a degenerate (repeated-vertex) edge.
 */
import { describe, expect, it } from 'vitest';
import { creasedCubeCage, cubeCage, gridCage, poleCage, pyramidCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { farEnd } from '../../src/refine/masks.js';
import { refineTopology } from '../../src/refine/refineLevel.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { Rule } from '../../src/rules/crease.js';
import { buildTopology } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';
import { expectConsistent } from '../helpers.js';

/** Every face corner in its vertex's list once, every face edge in its edge's list once, every edge end once. */
function expectComplete(l: Level): void {
  const bad: string[] = [];
  const note = (s: string) => {
    if (bad.length < 5) bad.push(s);
  };
  for (let f = 0; f < l.numFaces; f++) {
    const o = l.faceOffsets[f]!;
    for (let i = 0; i < l.faceOffsets[f + 1]! - o; i++) {
      const v = l.faceVertices[o + i]!;
      let n = 0;
      for (let k = l.vertexFaceOffsets[v]!; k < l.vertexFaceOffsets[v + 1]!; k++)
        if (l.vertexFaces[k] === f && l.vertexFaceCorner[k] === i) n++;
      if (n !== 1) note(`face ${f} corner ${i}: listed ${n}× at vertex ${v}`);
      const e = l.faceEdges[o + i]!;
      n = 0;
      for (let k = l.edgeFaceOffsets[e]!; k < l.edgeFaceOffsets[e + 1]!; k++) if (l.edgeFaces[k] === f && l.edgeFaceEdge[k] === i) n++;
      if (n !== 1) note(`face ${f} edge ${i}: listed ${n}× at edge ${e}`);
    }
  }
  for (let e = 0; e < l.numEdges; e++) {
    for (let end = 0; end < 2; end++) {
      const v = l.edgeVertices[2 * e + end]!;
      let n = 0;
      for (let k = l.vertexEdgeOffsets[v]!; k < l.vertexEdgeOffsets[v + 1]!; k++)
        if (l.vertexEdges[k] === e && l.vertexEdgeEnd[k] === end) n++;
      if (n !== 1) note(`edge ${e} end ${end}: listed ${n}× at vertex ${v}`);
    }
  }
  expect(bad).toEqual([]);
}

/** An open fan: a pentagon, two triangles and a quad around vertex 0, with a boundary. */
const mixedCage = (): Cage =>
  makeCage(
    [0, 0, 0, 1, 0, 0, 1.2, 0.8, 0.1, 0.3, 1.3, 0, -0.7, 1, 0.2, -1, 0, 0, -0.5, -1, 0.1, 0.5, -1, 0, 2, 0.2, 0.3],
    [
      [0, 1, 8, 2, 3],
      [0, 3, 4],
      [0, 4, 5],
      [0, 5, 6, 7],
      [0, 7, 1],
    ],
  );
/** Three quads on edge 0–1 (non-manifold), and a face repeating vertex 4 (a degenerate edge). */
const nonManifoldCage = (): Cage =>
  makeCage(
    [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, -1, 0, 1, -1, 0, 2, 2, 2],
    [
      [0, 1, 2, 3],
      [1, 0, 4, 5],
      [1, 0, 6, 7],
      [2, 8, 8, 3],
    ],
  );
const holedCube = (): Cage => {
  const c = cubeCage();
  c.holes = Uint32Array.of(2);
  return c;
};

/** [name, cage, whether buildTopology of a child's faces is the same level: not where a degenerate
 * edge's two halves join the same two vertices (built again, they are one edge with four faces)]. */
const CAGES: [string, () => Cage, boolean][] = [
  ['cube', cubeCage, true],
  ['pyramid (triangles)', pyramidCage, true],
  ['mixed open fan (pentagon, triangles)', mixedCage, true],
  ['grid (boundary)', () => gridCage(2), true],
  ['creased cube', () => creasedCubeCage(1.5), true],
  ['holed cube', holedCube, true],
  ['non-manifold and degenerate edges', nonManifoldCage, false],
  ['pole of valence 20', () => poleCage(20), true],
];

describe.each(CAGES)('%s: every level', (_, make, rebuildable) => {
  const r = refineUniform(make(), 3);
  it('lists each face corner, face edge and edge end exactly once, consistently', () => {
    for (const l of r.levels.slice(1)) {
      expectConsistent(l);
      expectComplete(l);
    }
  });

  it('numbers children as OpenSubdiv: vertices, face points, edge points; faces per corner; edges per corner, then halves', () => {
    for (let k = 1; k < r.levels.length; k++) {
      const p = r.levels[k - 1]!;
      const c = r.levels[k]!;
      const nV = p.numVertices;
      const nF = p.numFaces;
      const nC = p.faceVertices.length;
      for (let f = 0; f < nF; f++) {
        const o = p.faceOffsets[f]!;
        const n = p.faceOffsets[f + 1]! - o;
        for (let j = 0; j < n; j++) {
          // Child face o + j: the corner (at index j of a quad's child, 0 otherwise), the next
          // edge's point, the face point, the previous edge's point.
          const r0 = n === 4 ? j : 0;
          const at = (i: number) => c.faceVertices[4 * (o + j) + ((r0 + i) & 3)]!;
          const jPrev = (j + n - 1) % n;
          expect([at(0), at(1), at(2), at(3)]).toEqual([
            p.faceVertices[o + j],
            nV + nF + p.faceEdges[o + j]!,
            nV + f,
            nV + nF + p.faceEdges[o + jPrev]!,
          ]);
          expect(c.faceHole[o + j]).toBe(p.faceHole[f]);
          // Child edge o + j joins the face point to corner j's next edge point.
          expect([c.edgeVertices[2 * (o + j)], c.edgeVertices[2 * (o + j) + 1]]).toEqual([nV + f, nV + nF + p.faceEdges[o + j]!]);
        }
      }
      for (let e = 0; e < p.numEdges; e++) {
        for (let end = 0; end < 2; end++) {
          const h = nC + 2 * e + end;
          expect([c.edgeVertices[2 * h], c.edgeVertices[2 * h + 1]]).toEqual([nV + nF + e, p.edgeVertices[2 * e + end]]);
          expect(c.edgeNonManifold[h]).toBe(p.edgeNonManifold[e]);
        }
      }
      // Interior edges: smooth and manifold.
      for (let h = 0; h < nC; h++) expect([c.edgeSharpness[h], c.edgeNonManifold[h]]).toEqual([0, 0]);
      // Non-manifold vertices: parents' stay, edge points of non-manifold edges, never face points.
      expect(Array.from(c.vertexNonManifold)).toEqual([
        ...Array.from(p.vertexNonManifold),
        ...new Array(nF).fill(0),
        ...Array.from(p.edgeNonManifold),
      ]);
    }
  });

  it.skipIf(!rebuildable)('has the edges and non-manifold flags the level built from its own faces has', () => {
    // buildTopology numbers edges in order of first appearance: matched through the face corners.
    for (let k = 1; k < r.levels.length; k++) {
      const c = r.levels[k]!;
      const faces = Array.from({ length: c.numFaces }, (_, f) =>
        Array.from(c.faceVertices.subarray(c.faceOffsets[f]!, c.faceOffsets[f + 1]!)),
      );
      const rebuilt = buildTopology(makeCage(new Float64Array(3 * c.numVertices), faces)).level;
      expect(rebuilt.numEdges).toBe(c.numEdges);
      const toRebuilt = new Int32Array(c.numEdges).fill(-1);
      for (let i = 0; i < c.faceEdges.length; i++) {
        const e = c.faceEdges[i]!;
        if (toRebuilt[e]! < 0) toRebuilt[e] = rebuilt.faceEdges[i]!;
        expect(toRebuilt[e]).toBe(rebuilt.faceEdges[i]);
      }
      expect(new Set(toRebuilt).size).toBe(c.numEdges);
      for (let e = 0; e < c.numEdges; e++) expect(c.edgeNonManifold[e]).toBe(rebuilt.edgeNonManifold[toRebuilt[e]!]);
      expect(Array.from(c.vertexNonManifold)).toEqual(Array.from(rebuilt.vertexNonManifold));
    }
  });
});

describe('a crease through a pole of valence 20 (more edges than the 16 the scratch buffers start with)', () => {
  // Spokes 0 → rim 2i are the centre's edges, in order of first appearance: the creased
  // spokes 17 and 18 lie past the first 16 entries.
  const spoke = (i: number) => 1 + 2 * i;
  const cage = (a: number, b: number, creasing: 'uniform' | 'chaikin') => {
    const c = poleCage(20);
    c.creaseVertices = Uint32Array.of(0, spoke(17), 0, spoke(18));
    c.creaseSharpness = Float32Array.of(a, b);
    c.options.creasing = creasing;
    return c;
  };
  const f32 = Math.fround;
  const P = (c: Cage, v: number) => [c.positions[3 * v]!, c.positions[3 * v + 1]!, c.positions[3 * v + 2]!];

  it('the creased spokes are past index 16 of the centre', () => {
    const l = buildTopology(cage(2.5, 1.5, 'chaikin')).level;
    const sharpAt = [];
    for (let k = l.vertexEdgeOffsets[0]!; k < l.vertexEdgeOffsets[1]!; k++) if (l.edgeSharpness[l.vertexEdges[k]!]! > 0) sharpAt.push(k);
    expect(sharpAt).toEqual([17, 18]);
  });

  it('Chaikin: each half at the centre averages in the other spoke; at the rim, the plain decrement', () => {
    const c = cage(2.5, 1.5, 'chaikin');
    const p = buildTopology(c).level;
    const child = refineTopology(p, 'chaikin');
    const half = (e: number, v: number) => child.edgeSharpness[p.faceVertices.length + 2 * e + (p.edgeVertices[2 * e] === v ? 0 : 1)];
    const ea = p.vertexEdges[17]!;
    const eb = p.vertexEdges[18]!;
    // 0.75·2.5 + 0.25·1.5 − 1 = 1.25 and 0.75·1.5 + 0.25·2.5 − 1 = 0.75; the rim ends have no other semisharp edge.
    expect([half(ea, 0), half(eb, 0), half(ea, spoke(17)), half(eb, spoke(18))]).toEqual([1.25, 0.75, 1.5, 0.5]);
    expect(child.vertexRule[0]).toBe(Rule.Crease);
    // No other edge picks up sharpness: the four halves are the only semisharp child edges.
    expect(Array.from(child.edgeSharpness).filter((s) => s > 0 && s < 10)).toHaveLength(4);
  });

  it.each(['uniform', 'chaikin'] as const)('%s: the centre moves by the crease rule, ¾·v + ⅛·(both crease neighbours)', (creasing) => {
    const c = cage(2.5, 1.5, creasing);
    const r = refineUniform(c, 1);
    const [v, a, b] = [P(c, 0), P(c, spoke(17)), P(c, spoke(18))];
    for (let k = 0; k < 3; k++) expect(r.positions[1]![k]).toBeCloseTo(0.75 * v[k]! + 0.125 * (a[k]! + b[k]!), 15);
  });

  it('Chaikin 1.2 and 0.2: both halves at the centre turn smooth; the centre is 0.7·crease + 0.3·smooth', () => {
    const c = cage(1.2, 0.2, 'chaikin');
    const r = refineUniform(c, 1);
    const l = r.levels[0]!;
    // Smooth: (n − 2)/n·v + 1/n²·(Σ edge ends + Σ face points), n = 20.
    const n = 20;
    const smooth = [0, 1, 2].map((k) => {
      let ends = 0;
      for (let i = 0; i < n; i++) ends += c.positions[3 * spoke(i) + k]!;
      let faces = 0;
      for (let f = 0; f < n; f++) {
        let s = 0;
        for (let j = l.faceOffsets[f]!; j < l.faceOffsets[f + 1]!; j++) s += c.positions[3 * l.faceVertices[j]! + k]!;
        faces += s / 4;
      }
      return ((n - 2) / n) * c.positions[k]! + (ends + faces) / (n * n);
    });
    const crease = [0, 1, 2].map(
      (k) => 0.75 * c.positions[k]! + 0.125 * (c.positions[3 * spoke(17) + k]! + c.positions[3 * spoke(18) + k]!),
    );
    const w = f32(f32(f32(1.2) + f32(0.2)) / 2);
    expect(r.levels[1]!.vertexRule[0]).toBe(Rule.Smooth);
    for (let k = 0; k < 3; k++) expect(r.positions[1]![k]).toBeCloseTo(w * crease[k]! + (1 - w) * smooth[k]!, 14);
  });
});

describe('sharp-edge counts saturate', () => {
  it('a vertex with 256 infinitely sharp edges stays a corner (the count does not wrap around)', () => {
    const c = poleCage(256);
    const pairs: number[] = [];
    for (let i = 0; i < 256; i++) pairs.push(0, 1 + 2 * i);
    c.creaseVertices = Uint32Array.from(pairs);
    c.creaseSharpness = new Float32Array(256).fill(10);
    const child = refineTopology(buildTopology(c).level, 'uniform');
    expect(child.vertexRule[0]).toBe(Rule.Corner);
  });
});

describe('farEnd', () => {
  it('is the other vertex of the k-th vertex-edge entry, from either end', () => {
    const l = buildTopology(cubeCage()).level;
    for (let v = 0; v < l.numVertices; v++) {
      for (let k = l.vertexEdgeOffsets[v]!; k < l.vertexEdgeOffsets[v + 1]!; k++) {
        const e = l.vertexEdges[k]!;
        const other = l.edgeVertices[2 * e + 1 - l.vertexEdgeEnd[k]!]!;
        expect(farEnd(l, v, k)).toBe(other);
        expect(other).not.toBe(v);
      }
    }
  });
});
