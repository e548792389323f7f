/** `topologyStats` (what `ccsubdiv info` reports) on built-in and hand-made cages. */
import { describe, expect, it } from 'vitest';
import { creasedCubeCage, cubeCage, gridCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { buildTopology } from '../../src/topology/build.js';
import { topologyStats } from '../../src/topology/stats.js';

const stats = (c: Cage) => topologyStats(buildTopology(c).level, c);

describe('topologyStats on built-in cages', () => {
  it('cube: closed manifold, 8 extraordinary vertices of valence 3', () => {
    expect(stats(cubeCage())).toEqual({
      vertices: 8,
      faces: 6,
      edges: 12,
      facesBySize: { 4: 6 },
      boundaryEdges: 0,
      boundaryLoops: 0,
      extraordinaryByValence: { 3: 8 },
      extraordinaryVertices: 8,
      semiSharpEdges: 0,
      infinitelySharpCreaseEdges: 0,
      corners: 0,
      holes: 0,
      nonManifoldEdges: 0,
      nonManifoldVertices: 0,
      unusedVertices: 0,
      components: 1,
      closedManifold: true,
      maxValence: 3,
    });
  });

  it('torus: regular everywhere, closed, one component', () => {
    const s = stats(torusCage(8, 6));
    expect([s.vertices, s.faces, s.edges]).toEqual([48, 48, 96]);
    expect(s.extraordinaryVertices).toBe(0);
    expect(s.extraordinaryByValence).toEqual({});
    expect(s.closedManifold).toBe(true);
    expect(s.components).toBe(1);
    expect(s.boundaryLoops).toBe(0);
    expect(s.maxValence).toBe(4);
  });

  it('grid n = 4: one boundary loop of 16 edges, no extraordinary vertices', () => {
    const s = stats(gridCage(4));
    expect([s.vertices, s.faces, s.edges]).toEqual([25, 16, 40]);
    expect(s.boundaryEdges).toBe(16);
    expect(s.boundaryLoops).toBe(1);
    // Boundary vertices with 2 faces and corners with 1 are regular.
    expect(s.extraordinaryVertices).toBe(0);
    expect(s.closedManifold).toBe(false);
    expect(s.components).toBe(1);
  });

  it('pyramid: faces by size {3: 4, 4: 1}; the base corners are valence 3, the apex regular', () => {
    const s = stats(pyramidCage());
    expect(s.facesBySize).toEqual({ 3: 4, 4: 1 });
    expect([s.vertices, s.faces, s.edges]).toEqual([5, 5, 8]);
    expect(s.extraordinaryByValence).toEqual({ 3: 4 });
    expect(s.closedManifold).toBe(true);
  });

  it('creased cube: 4 semisharp edges and 1 corner, still a closed manifold', () => {
    const s = stats(creasedCubeCage());
    expect(s.semiSharpEdges).toBe(4);
    expect(s.infinitelySharpCreaseEdges).toBe(0);
    expect(s.corners).toBe(1);
    expect(s.closedManifold).toBe(true);
    const inf = stats(creasedCubeCage(10));
    expect([inf.semiSharpEdges, inf.infinitelySharpCreaseEdges]).toEqual([0, 4]);
  });
});

describe('topologyStats on hand-made cages', () => {
  it('two separate quads: two components, two boundary loops; an unused vertex is counted apart', () => {
    const P = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 6, 1, 0, 5, 1, 0, 9, 9, 9];
    const s = stats(
      makeCage(P, [
        [0, 1, 2, 3],
        [4, 5, 6, 7],
      ]),
    );
    expect(s.components).toBe(2);
    expect(s.boundaryLoops).toBe(2);
    expect(s.boundaryEdges).toBe(8);
    expect(s.unusedVertices).toBe(1);
    expect(s.nonManifoldVertices).toBe(0); // an unused vertex is not reported as non-manifold
  });

  it('three quads on one edge: 1 non-manifold edge, 2 non-manifold vertices, not closed', () => {
    const P = Array.from({ length: 24 }, (_, i) => i);
    const s = stats(
      makeCage(P, [
        [0, 1, 2, 3],
        [1, 0, 4, 5],
        [1, 0, 6, 7],
      ]),
    );
    expect(s.nonManifoldEdges).toBe(1);
    expect(s.nonManifoldVertices).toBe(2);
    expect(s.closedManifold).toBe(false);
  });

  it('holes are counted once each, even when tagged twice', () => {
    const c = cubeCage();
    c.holes = Uint32Array.of(1, 3, 1);
    expect(stats(c).holes).toBe(2);
  });

  it('a valence-5 interior vertex is extraordinary; maxValence follows', () => {
    // A pentagonal fan closed into a "cone" is easiest as 5 triangles around vertex 0 plus a base.
    const P = [0, 0, 1];
    for (let i = 0; i < 5; i++) P.push(Math.cos((2 * Math.PI * i) / 5), Math.sin((2 * Math.PI * i) / 5), 0);
    const faces = [0, 1, 2, 3, 4].map((i) => [0, 1 + i, 1 + ((i + 1) % 5)]);
    faces.push([5, 4, 3, 2, 1]);
    const s = stats(makeCage(P, faces));
    expect(s.closedManifold).toBe(true);
    expect(s.maxValence).toBe(5);
    expect(s.extraordinaryByValence).toEqual({ 3: 5, 5: 1 });
    expect(s.facesBySize).toEqual({ 3: 5, 5: 1 });
  });
});
