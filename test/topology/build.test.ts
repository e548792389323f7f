/**
 * Level 0 (src/topology/build.ts) on small hand-made cages: numbering, incidence, rotational
 * order, boundary and non-manifold tagging, and the errors and warnings on bad input.
 */
import { describe, expect, it } from 'vitest';
import { cubeCage, gridCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { Rule } from '../../src/rules/crease.js';
import { buildTopology, findEdge } from '../../src/topology/build.js';
import { type Level, edgeFaceCount, faceSize, vertexFaceCount, vertexValence } from '../../src/topology/level.js';
import { expectConsistent, thrown } from '../helpers.js';

const range = (a: Uint32Array | Uint16Array | Uint8Array | Float32Array, o: Uint32Array, i: number) =>
  Array.from(a.subarray(o[i]!, o[i + 1]!));
const faceEdges = (l: Level, f: number) => range(l.faceEdges, l.faceOffsets, f);
const vertexEdges = (l: Level, v: number) => range(l.vertexEdges, l.vertexEdgeOffsets, v);
const vertexFaces = (l: Level, v: number) => range(l.vertexFaces, l.vertexFaceOffsets, v);
const edgeFaces = (l: Level, e: number) => range(l.edgeFaces, l.edgeFaceOffsets, e);
const edgeVerts = (l: Level, e: number) => [l.edgeVertices[2 * e]!, l.edgeVertices[2 * e + 1]!];

/** Positions for n vertices (their values do not matter to topology). */
const pts = (n: number) => Array.from({ length: 3 * n }, (_, i) => i * 0.1);

/**
 * Rotational order at an ordered vertex: face i lies between edges i and i+1 — in face i,
 * edge i leaves the vertex and edge i+1 enters it.
 */
function expectRotationalOrder(l: Level, v: number): void {
  expect(l.vertexOrdered[v]).toBe(1);
  const fs = vertexFaces(l, v);
  const es = vertexEdges(l, v);
  const corners = range(l.vertexFaceCorner, l.vertexFaceOffsets, v);
  for (let i = 0; i < fs.length; i++) {
    const f = fs[i]!;
    const o = l.faceOffsets[f]!;
    const n = faceSize(l, f);
    const c = corners[i]!;
    expect(l.faceEdges[o + c]).toBe(es[i]);
    expect(l.faceEdges[o + ((c + n - 1) % n)]).toBe(es[(i + 1) % es.length]);
  }
}

describe('a single quad', () => {
  const quad = (boundary: Cage['options']['boundary']) =>
    buildTopology(makeCage([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], [[0, 1, 2, 3]], { options: { boundary } })).level;

  it('has 4 boundary edges, all infinitely sharp, numbered around the face', () => {
    const l = quad('edge-only');
    expect([l.numVertices, l.numFaces, l.numEdges]).toEqual([4, 1, 4]);
    expect(faceEdges(l, 0)).toEqual([0, 1, 2, 3]);
    expect([0, 1, 2, 3].map((e) => edgeVerts(l, e))).toEqual([
      [0, 1],
      [1, 2],
      [2, 3],
      [3, 0],
    ]);
    for (let e = 0; e < 4; e++) {
      expect(edgeFaceCount(l, e)).toBe(1);
      expect(l.edgeSharpness[e]).toBe(10);
    }
    expect(Array.from(l.edgeNonManifold)).toEqual([0, 0, 0, 0]);
    expectConsistent(l);
  });

  it('edge-only: the corners are crease vertices, not sharp', () => {
    const l = quad('edge-only');
    expect(Array.from(l.vertexRule)).toEqual([Rule.Crease, Rule.Crease, Rule.Crease, Rule.Crease]);
    expect(Array.from(l.vertexSharpness)).toEqual([0, 0, 0, 0]);
  });

  it('edge-and-corner: the corners are infinitely sharp corners', () => {
    const l = quad('edge-and-corner');
    expect(Array.from(l.vertexRule)).toEqual([Rule.Corner, Rule.Corner, Rule.Corner, Rule.Corner]);
    expect(Array.from(l.vertexSharpness)).toEqual([10, 10, 10, 10]);
  });

  it('orders each corner: the leading boundary edge first', () => {
    const l = quad('edge-only');
    for (let v = 0; v < 4; v++) expectRotationalOrder(l, v);
    expect(vertexEdges(l, 0)).toEqual([0, 3]); // 0→1 leaves vertex 0, 3→0 enters it
    expect(vertexEdges(l, 2)).toEqual([2, 1]);
  });
});

describe('a cube', () => {
  const l = buildTopology(cubeCage()).level;

  it('is closed: 8 vertices, 6 faces, 12 edges with 2 faces each', () => {
    expect([l.numVertices, l.numFaces, l.numEdges]).toEqual([8, 6, 12]);
    for (let e = 0; e < 12; e++) expect(edgeFaceCount(l, e)).toBe(2);
    for (let v = 0; v < 8; v++) {
      expect(vertexValence(l, v)).toBe(3);
      expect(vertexFaceCount(l, v)).toBe(3);
    }
    expect(l.edgeSharpness.every((s) => s === 0)).toBe(true);
    expect(l.vertexSharpness.every((s) => s === 0)).toBe(true);
    expect(Array.from(l.vertexRule).every((r) => r === Rule.Smooth)).toBe(true);
    expect(l.vertexNonManifold.every((x) => x === 0) && l.edgeNonManifold.every((x) => x === 0)).toBe(true);
    expectConsistent(l);
  });

  it('numbers edges in order of first appearance walking faces and corners', () => {
    // Face 0 is (0 3 2 1), face 1 (4 5 6 7), face 2 (0 1 5 4): its edge 0–1 is edge 3 again.
    expect(faceEdges(l, 0)).toEqual([0, 1, 2, 3]);
    expect(faceEdges(l, 1)).toEqual([4, 5, 6, 7]);
    expect(faceEdges(l, 2)).toEqual([3, 8, 4, 9]);
    expect(edgeVerts(l, 0)).toEqual([0, 3]);
    expect(edgeVerts(l, 3)).toEqual([1, 0]); // the direction of its first face
    expect(edgeVerts(l, 8)).toEqual([1, 5]);
    expect(edgeFaces(l, 3)).toEqual([0, 2]);
    expect(findEdge(l, 0, 1)).toBe(3);
    expect(findEdge(l, 1, 0)).toBe(3);
    expect(findEdge(l, 0, 6)).toBe(-1);
  });

  it('orders every vertex rotationally: consecutive faces share the edge between them', () => {
    for (let v = 0; v < 8; v++) {
      expectRotationalOrder(l, v);
      const fs = vertexFaces(l, v);
      const es = vertexEdges(l, v);
      for (let i = 0; i < 3; i++) {
        const shared = es[(i + 1) % 3]!;
        expect(edgeFaces(l, shared).sort()).toEqual([fs[i]!, fs[(i + 1) % 3]!].sort());
      }
    }
    // Vertex 0 is in faces 0, 2, 5. Start at face 0 (0 3 2 1) on the edge leaving the vertex,
    // 0→3 (edge 0); cross the edge entering it there, 1→0 (edge 3), into face 2 (0 1 5 4);
    // cross its entering edge 4→0 (edge 9) into face 5.
    expect(vertexFaces(l, 0)).toEqual([0, 2, 5]);
    expect(vertexEdges(l, 0)).toEqual([0, 3, 9]);
  });
});

describe('a fan of three quads around a boundary vertex', () => {
  // Centre 0; ring 1..7 counter-clockwise. The faces are listed out of rotational order.
  const P = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0, -1, 0, 0, -1, -1, 0, 0, -1, 0];
  const l = buildTopology(
    makeCage(P, [
      [0, 5, 6, 7],
      [0, 1, 2, 3],
      [0, 3, 4, 5],
    ]),
  ).level;

  it('starts at the leading boundary edge and walks counter-clockwise', () => {
    const e01 = findEdge(l, 0, 1);
    const e03 = findEdge(l, 0, 3);
    const e05 = findEdge(l, 0, 5);
    const e07 = findEdge(l, 0, 7);
    expect([e05, e07, e01, e03]).toEqual([0, 3, 4, 7]); // first appearance
    expect(vertexEdges(l, 0)).toEqual([e01, e03, e05, e07]);
    expect(vertexFaces(l, 0)).toEqual([1, 2, 0]);
    expectRotationalOrder(l, 0);
    expect(edgeFaceCount(l, e01)).toBe(1);
    expect(edgeFaceCount(l, e07)).toBe(1);
    expectConsistent(l);
  });

  it('the boundary centre is a crease vertex; the interior spokes stay smooth', () => {
    expect(l.vertexRule[0]).toBe(Rule.Crease);
    expect(l.edgeSharpness[findEdge(l, 0, 3)]).toBe(0);
    expect(l.edgeSharpness[findEdge(l, 0, 1)]).toBe(10);
    // Ring vertex 3 has two faces; vertex 2 one (a topological corner, edge-only: crease).
    expect(vertexFaceCount(l, 3)).toBe(2);
    expect(l.vertexRule[2]).toBe(Rule.Crease);
    for (let v = 0; v < 8; v++) expect(l.vertexOrdered[v]).toBe(1);
  });
});

describe('non-manifold input is handled, not rejected', () => {
  it('three quads on one edge: the edge and its vertices are made infinitely sharp', () => {
    const { level: l } = buildTopology(
      makeCage(pts(8), [
        [0, 1, 2, 3],
        [1, 0, 4, 5],
        [1, 0, 6, 7],
      ]),
    );
    const e = findEdge(l, 0, 1);
    expect(edgeFaceCount(l, e)).toBe(3);
    expect(l.edgeNonManifold[e]).toBe(1);
    expect(l.edgeSharpness[e]).toBe(10);
    expect(Array.from(l.edgeNonManifold).reduce((a, b) => a + b, 0)).toBe(1);
    for (const v of [0, 1]) {
      expect(l.vertexNonManifold[v]).toBe(1);
      expect(l.vertexSharpness[v]).toBe(10);
      expect(l.vertexRule[v]).toBe(Rule.Corner);
      expect(l.vertexOrdered[v]).toBe(0);
    }
    for (let v = 2; v < 8; v++) expect(l.vertexNonManifold[v]).toBe(0);
    expectConsistent(l);
  });

  it('two faces with the same direction on a shared edge (opposite windings)', () => {
    const { level: l } = buildTopology(
      makeCage(pts(6), [
        [0, 1, 2, 3],
        [0, 1, 4, 5],
      ]),
    );
    const e = findEdge(l, 0, 1);
    expect(l.numEdges).toBe(7); // the shared edge is one edge with two faces
    expect(edgeFaceCount(l, e)).toBe(2);
    expect(l.edgeNonManifold[e]).toBe(1);
    expect(l.edgeSharpness[e]).toBe(10);
    expect([l.vertexNonManifold[0], l.vertexNonManifold[1]]).toEqual([1, 1]);
    expect([l.vertexSharpness[0], l.vertexSharpness[1]]).toEqual([10, 10]);
  });

  it('a face repeating a vertex: a degenerate edge, no throw, and it still refines', () => {
    const cage = makeCage([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], [[0, 1, 1, 2, 3]]);
    const { level: l } = buildTopology(cage);
    expect(l.numEdges).toBe(5);
    expect(edgeVerts(l, 1)).toEqual([1, 1]);
    expect(l.edgeNonManifold[1]).toBe(1);
    expect(l.edgeSharpness[1]).toBe(10);
    expect(l.vertexNonManifold[1]).toBe(1);
    expect(l.vertexRule[1]).toBe(Rule.Corner);
    expect(findEdge(l, 1, 1)).toBe(1);
    expectConsistent(l);
    const r = refineUniform(cage, 2);
    expect(r.levels[2]!.numFaces).toBe(20);
    expect(r.positions[2]!.every(Number.isFinite)).toBe(true);
  });

  it('a bowtie (two triangles sharing only a vertex): the vertex is a non-manifold corner', () => {
    const { level: l } = buildTopology(
      makeCage(pts(5), [
        [0, 1, 2],
        [0, 3, 4],
      ]),
    );
    expect(l.numEdges).toBe(6);
    expect(l.edgeNonManifold.every((x) => x === 0)).toBe(true);
    expect(vertexValence(l, 0)).toBe(4);
    expect(vertexFaceCount(l, 0)).toBe(2);
    expect(l.vertexNonManifold[0]).toBe(1);
    expect(l.vertexOrdered[0]).toBe(0);
    expect(l.vertexSharpness[0]).toBe(10);
    expect(l.vertexRule[0]).toBe(Rule.Corner);
    for (let v = 1; v < 5; v++) {
      expect(l.vertexNonManifold[v]).toBe(0);
      expect(l.vertexRule[v]).toBe(Rule.Crease);
    }
    expectConsistent(l);
  });

  it('an unused vertex has no incidence and does not disturb the others', () => {
    const { level: l } = buildTopology(makeCage([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 5, 5], [[0, 1, 2, 3]]));
    expect(l.numVertices).toBe(5);
    expect(vertexValence(l, 4)).toBe(0);
    expect(vertexFaceCount(l, 4)).toBe(0);
    expect(Array.from(l.vertexRule.subarray(0, 4))).toEqual([Rule.Crease, Rule.Crease, Rule.Crease, Rule.Crease]);
    expect(Array.from(l.vertexNonManifold.subarray(0, 4))).toEqual([0, 0, 0, 0]);
    expectConsistent(l);
  });
});

describe('tags', () => {
  it('crease tags set edge sharpness (either vertex order); negative values clamp to 0', () => {
    const c = cubeCage();
    c.creaseVertices = Uint32Array.from([1, 0, 4, 5, 2, 3]);
    c.creaseSharpness = Float32Array.from([2.5, 10, -3]);
    const { level: l, warnings } = buildTopology(c);
    expect(warnings).toEqual([]);
    expect(l.edgeSharpness[findEdge(l, 0, 1)]).toBe(2.5);
    expect(l.edgeSharpness[findEdge(l, 4, 5)]).toBe(10);
    expect(l.edgeSharpness[findEdge(l, 2, 3)]).toBe(0);
    // Vertices 0, 1, 4, 5 each have one sharp edge: darts.
    expect([0, 1, 4, 5].map((v) => l.vertexRule[v])).toEqual([Rule.Dart, Rule.Dart, Rule.Dart, Rule.Dart]);
    expect(l.vertexRule[2]).toBe(Rule.Smooth);
  });

  it('a crease pair that is not an edge is a warning, not an error', () => {
    const c = cubeCage();
    c.creaseVertices = Uint32Array.from([0, 6, 0, 1]);
    c.creaseSharpness = Float32Array.from([3, 1]);
    const { level: l, warnings } = buildTopology(c);
    expect(warnings).toHaveLength(1);
    expect(warnings[0]).toMatch(/^crease 0: vertices 0 and 6 do not share an edge; ignored$/);
    expect(Array.from(l.edgeSharpness).filter((s) => s > 0)).toEqual([1]);
  });

  it('corner tags set vertex sharpness and make corners; holes flag faces', () => {
    const c = cubeCage();
    c.cornerVertices = Uint32Array.from([6]);
    c.cornerSharpness = Float32Array.from([0.5]);
    c.holes = Uint32Array.from([2]);
    const { level: l } = buildTopology(c);
    expect(l.vertexSharpness[6]).toBe(0.5);
    expect(l.vertexRule[6]).toBe(Rule.Corner);
    expect(Array.from(l.faceHole)).toEqual([0, 0, 1, 0, 0, 0]);
    // A hole does not open a boundary: its edges keep two faces and stay smooth.
    expect(l.edgeSharpness.every((s) => s === 0)).toBe(true);
  });
});

describe("boundary 'none'", () => {
  it('faces touching a boundary vertex become holes', () => {
    const c = gridCage(3);
    c.options.boundary = 'none';
    const { level: l } = buildTopology(c);
    // Only the centre face of a 3 × 3 grid has no boundary vertex.
    expect(Array.from(l.faceHole)).toEqual([1, 1, 1, 1, 0, 1, 1, 1, 1]);
    // Boundaries are still infinitely sharp.
    expect(l.edgeSharpness[findEdge(l, 0, 1)]).toBe(10);
  });

  it('a quad whose boundary edges are all tagged infinitely sharp stays', () => {
    const mk = (pairs: number[]) =>
      makeCage([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], [[0, 1, 2, 3]], {
        creaseVertices: Uint32Array.from(pairs),
        creaseSharpness: new Float32Array(pairs.length / 2).fill(10),
        options: { boundary: 'none' },
      });
    const kept = buildTopology(mk([0, 1, 1, 2, 2, 3, 3, 0])).level;
    expect(Array.from(kept.faceHole)).toEqual([0]);
    // 'none' does not sharpen topological corners (only edge-and-corner does): creases.
    expect(Array.from(kept.vertexSharpness)).toEqual([0, 0, 0, 0]);
    expect(Array.from(kept.vertexRule)).toEqual([Rule.Crease, Rule.Crease, Rule.Crease, Rule.Crease]);
    // Three of four tagged: vertices 3 and 0 still have an untagged boundary edge.
    expect(Array.from(buildTopology(mk([0, 1, 1, 2, 2, 3])).level.faceHole)).toEqual([1]);
    // Semisharp tags do not count.
    const semi = mk([0, 1, 1, 2, 2, 3, 3, 0]);
    semi.creaseSharpness.fill(9.5);
    expect(Array.from(buildTopology(semi).level.faceHole)).toEqual([1]);
  });

  it('a closed cage has no holes', () => {
    const c = cubeCage();
    c.options.boundary = 'none';
    expect(buildTopology(c).level.faceHole.every((h) => h === 0)).toBe(true);
  });
});

describe('errors', () => {
  const P4 = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0];

  it('a face index out of range names the face', () => {
    const e = thrown(() =>
      buildTopology(
        makeCage(P4, [
          [0, 1, 2],
          [0, 2, 4],
        ]),
      ),
    );
    expect(e.kind).toBe('topology');
    expect(e.location).toEqual({ face: 1 });
    expect(e.message).toBe('face 1: vertex index 4 is out of range (the mesh has 4 vertices)');
  });

  it('errors carry the file when given', () => {
    const e = thrown(() =>
      buildTopology(
        makeCage(P4, [
          [0, 1, 2],
          [0, 2, 7],
        ]),
        { file: 'in.obj' },
      ),
    );
    expect(e.location).toEqual({ file: 'in.obj', face: 1 });
    expect(e.message.startsWith('in.obj: face 1: ')).toBe(true);
  });

  it('a NaN or infinite position names the vertex', () => {
    const p = P4.slice();
    p[7] = NaN;
    const e = thrown(() => buildTopology(makeCage(p, [[0, 1, 2, 3]])));
    expect(e.kind).toBe('geometry');
    expect(e.location).toEqual({ vertex: 2 });
    expect(e.detail).toMatch(/not finite/);
    p[7] = 1;
    p[9] = -Infinity;
    expect(thrown(() => buildTopology(makeCage(p, [[0, 1, 2, 3]]))).location).toEqual({ vertex: 3 });
  });

  it('a position too large for the arithmetic (a fuzzed 1e308 overflowed the descent to NaN) names the vertex', () => {
    const p = P4.slice();
    p[4] = -1e308;
    const e = thrown(() => buildTopology(makeCage(p, [[0, 1, 2, 3]])));
    expect(e.kind).toBe('geometry');
    expect(e.location).toEqual({ vertex: 1 });
    expect(e.detail).toMatch(/too large \(beyond ±1e\+150/);
    p[4] = 1e150; // the bound itself is accepted
    expect(() => buildTopology(makeCage(p, [[0, 1, 2, 3]]))).not.toThrow();
  });

  it('a face with fewer than 3 corners is rejected, naming it', () => {
    const e = thrown(() =>
      buildTopology(
        makeCage(P4, [
          [0, 1, 2],
          [2, 3],
        ]),
      ),
    );
    expect(e.kind).toBe('topology');
    expect(e.location).toEqual({ face: 1 });
    expect(e.detail).toBe('face has 2 corners; at least 3 are needed');
    expect(thrown(() => buildTopology(makeCage(P4, [[0]]))).detail).toBe('face has 1 corner; at least 3 are needed');
  });

  it('a cage without faces is rejected', () => {
    expect(thrown(() => buildTopology(makeCage(P4, []))).kind).toBe('topology');
  });

  it('corner, crease and hole tags out of range are rejected, naming the tag', () => {
    const corner = thrown(() =>
      buildTopology(makeCage(P4, [[0, 1, 2, 3]], { cornerVertices: Uint32Array.of(4), cornerSharpness: Float32Array.of(1) })),
    );
    expect(corner.kind).toBe('topology');
    expect(corner.detail).toBe('corner 0 names vertex 4, out of range (the mesh has 4 vertices)');
    expect(corner.location).toEqual({});

    const crease = thrown(() =>
      buildTopology(makeCage(P4, [[0, 1, 2, 3]], { creaseVertices: Uint32Array.of(0, 1, 2, 4), creaseSharpness: Float32Array.of(1, 1) })),
    );
    expect(crease.detail).toBe('crease 1 names vertex 4, out of range (the mesh has 4 vertices)');

    const hole = thrown(() => buildTopology(makeCage(P4, [[0, 1, 2, 3]], { holes: Uint32Array.of(1) }), { file: 'h.obj' }));
    expect(hole.kind).toBe('topology');
    expect(hole.detail).toBe('hole 0 names face 1, out of range (the mesh has 1 faces)');
    expect(hole.location).toEqual({ file: 'h.obj' });
  });
});
