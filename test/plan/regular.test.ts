/**
 * Regular patches (src/plan/regular.ts) on hand-built grids: which vertices are regular (every
 * case of `isRegularVertex`'s rule: interior with its opposite edges equally sharp and at most
 * one semisharp line, boundary, corner by rule, the vertex's own sharpness), also on refined
 * levels, whose edges are in no rotational order; the 4 × 4 grid of a quad, whatever corner its
 * neighbours start at, from the grid's geometry; line sharpness and grid completeness; clean
 * rings; the 2-ring, 3-ring and pole neighbourhoods against breadth-first searches written here.
 */
import { describe, expect, it } from 'vitest';
import { cubeCage, poleCage, pyramidCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import {
  POLE_VALENCE,
  anchorNeighbourhood,
  faceNeighbourhood,
  gatherGrid,
  gridComplete,
  irregularCorners,
  isRegularPatch,
  isRegularVertex,
  lineSharpness,
  poleNear,
  poleNeighbourhood,
  ringIsClean,
} from '../../src/plan/regular.js';
import { refineTopology } from '../../src/refine/refineLevel.js';
import { buildTopology } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';

/** Vertex (i, j) of an n × n grid of quads: (n + 1)·j + i, at (i, j, 0). */
const at = (n: number, i: number, j: number) => (n + 1) * j + i;

/**
 * An n × n grid of quads, face (i, j) = n·j + i counter-clockwise from +z, its corner list
 * started at corner `(i + 2j) mod 4` (so that neighbours start at different corners); creases as
 * [i0, j0, i1, j1, sharpness] between grid vertices; corners as [i, j, sharpness].
 */
function grid(
  n: number,
  creases: number[][] = [],
  corners: number[][] = [],
  boundary: 'edge-only' | 'edge-and-corner' = 'edge-only',
  rotate = true,
): Cage {
  const positions: number[] = [];
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) positions.push(i, j, 0);
  const faces: number[][] = [];
  for (let j = 0; j < n; j++) {
    for (let i = 0; i < n; i++) {
      const q = [at(n, i, j), at(n, i + 1, j), at(n, i + 1, j + 1), at(n, i, j + 1)];
      const r = rotate ? (i + 2 * j) % 4 : 0;
      faces.push([...q.slice(r), ...q.slice(0, r)]);
    }
  }
  return makeCage(positions, faces, {
    creaseVertices: Uint32Array.from(creases.flatMap(([a, b, c, d]) => [at(n, a!, b!), at(n, c!, d!)])),
    creaseSharpness: Float32Array.from(creases.map((c) => c[4]!)),
    cornerVertices: Uint32Array.from(corners.map(([i, j]) => at(n, i!, j!))),
    cornerSharpness: Float32Array.from(corners.map((c) => c[2]!)),
    options: { boundary },
  });
}
const levelOf = (cage: Cage): Level => buildTopology(cage).level;
/** A full grid line of crease edges: row j (horizontal) or column i, from 0 to n. */
const row = (n: number, j: number, s: number) => Array.from({ length: n }, (_, i) => [i, j, i + 1, j, s]);
const col = (n: number, i: number, s: number) => Array.from({ length: n }, (_, j) => [i, j, i, j + 1, s]);
/** Which vertices of a level are regular, as a string of 0/1 per grid row (top row last). */
function regularMap(lv: Level, n: number): string[] {
  const rows: string[] = [];
  for (let j = 0; j <= n; j++) {
    let s = '';
    for (let i = 0; i <= n; i++) s += isRegularVertex(lv, at(n, i, j)) ? '1' : '0';
    rows.push(s);
  }
  return rows;
}

describe('isRegularVertex', () => {
  it('a smooth grid: interior and boundary vertices are regular; its corners only when sharpened by rule', () => {
    expect(regularMap(levelOf(grid(3)), 3)).toEqual(['0110', '1111', '1111', '0110']);
    expect(regularMap(levelOf(grid(3, [], [], 'edge-and-corner')), 3)).toEqual(['1111', '1111', '1111', '1111']);
    // A corner tag at a grid corner under edge-only is a corner by rule too (infinitely sharp); 9.9 is not.
    expect(
      regularMap(
        levelOf(
          grid(
            3,
            [],
            [
              [0, 0, 10],
              [3, 3, 9.9],
            ],
          ),
        ),
        3,
      ),
    ).toEqual(['1110', '1111', '1111', '0110']);
  });

  it('interior vertices: opposite edges equally sharp, at most one semisharp line, own sharpness only where two infinite lines cross', () => {
    const n = 4;
    const lines = (creases: number[][], corners: number[][] = []) => regularMap(levelOf(grid(n, creases, corners)), n);
    // A whole semisharp line: regular along it.
    expect(lines(row(n, 2, 2))).toEqual(['01110', '11111', '11111', '11111', '01110']);
    // Half a line: its end (2, 2) has unequal opposite edges.
    expect(lines(row(n, 2, 2).slice(0, 2))).toEqual(['01110', '11111', '11011', '11111', '01110']);
    // Unequal halves.
    expect(lines([...row(n, 2, 2).slice(0, 2), ...row(n, 2, 3).slice(2)])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    // Two semisharp lines crossing at (2, 2); two infinite ones; one of each.
    expect(lines([...row(n, 2, 2), ...col(n, 2, 3)])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    expect(lines([...row(n, 2, 2), ...col(n, 2, 2)])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    expect(lines([...row(n, 2, 10), ...col(n, 2, 10)])).toEqual(['01110', '11111', '11111', '11111', '01110']);
    expect(lines([...row(n, 2, 10), ...col(n, 2, 3)])).toEqual(['01110', '11111', '11111', '11111', '01110']);
    // Its own sharpness: irregular unless both lines through it are infinitely sharp.
    expect(lines([], [[2, 2, 1]])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    expect(lines(row(n, 2, 10), [[2, 2, 1]])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    expect(lines([...row(n, 2, 10), ...col(n, 2, 3)], [[2, 2, 1]])).toEqual(['01110', '11111', '11011', '11111', '01110']);
    expect(lines([...row(n, 2, 10), ...col(n, 2, 10)], [[2, 2, 1]])).toEqual(['01110', '11111', '11111', '11111', '01110']);
  });

  it('boundary vertices: any interior edge; their own sharpness only with an infinitely sharp interior edge', () => {
    const n = 3;
    const map = (creases: number[][], corners: number[][]) => regularMap(levelOf(grid(n, creases, corners)), n);
    // The column x = 1 as a semisharp line from the boundary vertex (1, 0) up.
    expect(map(col(n, 1, 2), [])).toEqual(['0110', '1111', '1111', '0110']);
    expect(map([], [[1, 0, 2]])).toEqual(['0010', '1111', '1111', '0110']);
    expect(map(col(n, 1, 2), [[1, 0, 2]])).toEqual(['0010', '1111', '1111', '0110']);
    expect(map(col(n, 1, 10), [[1, 0, 2]])).toEqual(['0110', '1111', '1111', '0110']);
  });

  it('not quads, valence other than 4, three faces at four edges, non-manifold: irregular', () => {
    // The pyramid's apex: four triangles around a valence-4 vertex whose opposite edges share no face.
    const pyramid = levelOf(pyramidCage());
    const apex = Array.from({ length: pyramid.numVertices }, (_, v) => v).find(
      (v) => pyramid.vertexFaceOffsets[v + 1]! - pyramid.vertexFaceOffsets[v]! === 4,
    )!;
    expect(isRegularVertex(pyramid, apex)).toBe(false);
    // The cube's corners: valence 3.
    const cube = levelOf(cubeCage());
    for (let v = 0; v < 8; v++) expect(isRegularVertex(cube, v)).toBe(false);
    // A 2 × 2 grid missing a face: its centre has 3 faces and 4 edges.
    const l = makeCage(
      [0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 0, 2, 0, 1, 2, 0],
      [
        [0, 1, 4, 3],
        [1, 2, 5, 4],
        [3, 4, 7, 6],
      ],
    );
    expect(isRegularVertex(levelOf(l), 4)).toBe(false);
    // A pentagon and two... a valence-4 vertex with a pentagon among its faces.
    const withPentagon = levelOf(
      makeCage(
        [0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 0, 2, 0, 1, 2, 0, 2, 2, 0, 2.5, 1.5, 0],
        [
          [0, 1, 4, 3],
          [1, 2, 5, 4],
          [3, 4, 7, 6],
          [4, 5, 9, 8, 7],
        ],
      ),
    );
    expect(isRegularVertex(withPentagon, 4)).toBe(false);
    // Two grids joined at one vertex (a bowtie): non-manifold, though each side is a grid corner.
    const bowtie = levelOf(
      makeCage(
        [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 1, 0, 2, 2, 0, 1, 2, 0],
        [
          [0, 1, 2, 3],
          [2, 4, 5, 6],
        ],
        { cornerVertices: Uint32Array.from([2]), cornerSharpness: Float32Array.from([10]) },
      ),
    );
    expect(bowtie.vertexNonManifold[2]).toBe(1);
    expect(isRegularVertex(bowtie, 2)).toBe(false);
  });

  it('the same answer whatever the order of its edges (refined levels keep none): every order of the centre’s four', () => {
    const n = 4;
    const c = at(n, 2, 2);
    const perms: number[][] = [];
    const permute = (done: number[], left: number[]) => {
      if (!left.length) perms.push(done);
      for (const x of left)
        permute(
          [...done, x],
          left.filter((y) => y !== x),
        );
    };
    permute([], [0, 1, 2, 3]);
    expect(perms.length).toBe(24);
    for (const [creases, corners, want] of [
      [[], [], true],
      [row(n, 2, 2), [], true],
      [col(n, 2, 2), [], true],
      [row(n, 2, 2).slice(0, 2), [], false],
      [col(n, 2, 2).slice(0, 2), [], false],
      [col(n, 2, 2).slice(2), [], false],
      [[...row(n, 2, 2), ...col(n, 2, 3)], [], false],
      [[...row(n, 2, 10), ...col(n, 2, 3)], [], true],
      [[...row(n, 2, 10), ...col(n, 2, 10)], [[2, 2, 1]], true],
      [row(n, 2, 10), [[2, 2, 1]], false],
    ] as [number[][], number[][], boolean][]) {
      const lv = levelOf(grid(n, creases, corners));
      expect(isRegularVertex(lv, c)).toBe(want);
      const e0 = lv.vertexEdgeOffsets[c]!;
      for (const p of perms) {
        const vertexEdges = lv.vertexEdges.slice();
        for (let i = 0; i < 4; i++) vertexEdges[e0 + i] = lv.vertexEdges[e0 + p[i]!]!;
        expect(isRegularVertex({ ...lv, vertexEdges }, c), `${JSON.stringify(creases)} order ${p}`).toBe(want);
      }
    }
  });

  it('a vertex the level marks non-manifold is not regular, whatever its faces', () => {
    const lv = levelOf(grid(3));
    const v = at(3, 1, 1);
    expect(isRegularVertex(lv, v)).toBe(true);
    expect(ringIsClean(levelOf(grid(4)), at(4, 2, 2))).toBe(true);
    const marked = lv.vertexNonManifold.slice();
    marked[v] = 1;
    expect(isRegularVertex({ ...lv, vertexNonManifold: marked }, v)).toBe(false);
    const g = levelOf(grid(4));
    const m2 = g.vertexNonManifold.slice();
    m2[at(4, 2, 2)] = 1;
    expect(ringIsClean({ ...g, vertexNonManifold: m2 }, at(4, 2, 2))).toBe(false);
  });

  it('a corner by rule needs two edges and one face: sharp corners of other shapes are not regular', () => {
    // The cube's corner 0 tagged infinitely sharp (valence 3, three faces).
    const cube = cubeCage();
    const sharpCube = levelOf({ ...cube, cornerVertices: Uint32Array.of(0), cornerSharpness: Float32Array.of(10) });
    expect(isRegularVertex(sharpCube, 0)).toBe(false);
    // Valence 2 inside: two quads sharing both edges at vertex 0, tagged infinitely sharp.
    const val2 = makeCage(
      [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 1, 1, 1, -1],
      [
        [0, 1, 3, 2],
        [0, 2, 4, 1],
      ],
      { cornerVertices: Uint32Array.of(0), cornerSharpness: Float32Array.of(10) },
    );
    const l2 = levelOf(val2);
    expect(l2.vertexEdgeOffsets[1]! - l2.vertexEdgeOffsets[0]!).toBe(2);
    expect(isRegularVertex(l2, 0)).toBe(false);
    // A valence-5 vertex (more than four faces).
    const five = levelOf(
      makeCage(
        [0, 0, 0, ...Array.from({ length: 10 }, (_, k) => [Math.cos((k * Math.PI) / 5), Math.sin((k * Math.PI) / 5), 0]).flat()],
        Array.from({ length: 5 }, (_, k) => [0, 1 + 2 * k, 2 + 2 * k, 1 + ((2 * k + 2) % 10)]),
      ),
    );
    expect(isRegularVertex(five, 0)).toBe(false);
    // Four edges but three faces (a concave boundary corner), even with every edge infinitely sharp.
    const lShape = makeCage(
      [0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 0, 2, 0, 1, 2, 0],
      [
        [0, 1, 4, 3],
        [1, 2, 5, 4],
        [3, 4, 7, 6],
      ],
      { creaseVertices: Uint32Array.from([1, 4, 3, 4]), creaseSharpness: Float32Array.from([10, 10]) },
    );
    const l = levelOf(lShape);
    expect(isRegularVertex(l, 4)).toBe(false);
    // In every order of its four edges (a refined level's need not start at a boundary edge).
    const e0 = l.vertexEdgeOffsets[4]!;
    for (const p of [
      [1, 2, 3, 0],
      [2, 3, 0, 1],
      [3, 0, 1, 2],
      [1, 0, 2, 3],
      [2, 0, 1, 3],
      [0, 2, 1, 3],
    ]) {
      const vertexEdges = l.vertexEdges.slice();
      for (let i = 0; i < 4; i++) vertexEdges[e0 + i] = l.vertexEdges[e0 + p[i]!]!;
      expect(isRegularVertex({ ...l, vertexEdges }, 4), `order ${p}`).toBe(false);
    }
  });

  it('a boundary vertex of four faces with every edge infinitely sharp: not regular, in any order of its five edges', () => {
    // A half fan: centre 0 on the boundary, spokes 1 … 5, outer corners 6 … 9; the three inner spokes creased.
    const positions = [0, 0, 0];
    for (let k = 0; k < 5; k++) positions.push(Math.cos((k * Math.PI) / 4), Math.sin((k * Math.PI) / 4), 0);
    for (let k = 0; k < 4; k++) positions.push(1.5 * Math.cos(((k + 0.5) * Math.PI) / 4), 1.5 * Math.sin(((k + 0.5) * Math.PI) / 4), 0);
    const faces = [0, 1, 2, 3].map((k) => [0, 1 + k, 6 + k, 2 + k]);
    const lv = levelOf(
      makeCage(positions, faces, {
        creaseVertices: Uint32Array.from([0, 2, 0, 3, 0, 4]),
        creaseSharpness: Float32Array.from([10, 10, 10]),
      }),
    );
    const e0 = lv.vertexEdgeOffsets[0]!;
    expect(lv.vertexEdgeOffsets[1]! - e0).toBe(5);
    const perms: number[][] = [];
    const permute = (done: number[], left: number[]) => {
      if (!left.length) perms.push(done);
      for (const x of left)
        permute(
          [...done, x],
          left.filter((y) => y !== x),
        );
    };
    permute([], [0, 1, 2, 3, 4]);
    for (const p of perms) {
      const vertexEdges = lv.vertexEdges.slice();
      for (let i = 0; i < 5; i++) vertexEdges[e0 + i] = lv.vertexEdges[e0 + p[i]!]!;
      expect(isRegularVertex({ ...lv, vertexEdges }, 0), `order ${p}`).toBe(false);
    }
  });

  it('an edge-only grid corner numbered just before an interior vertex is still not regular', () => {
    // A 2 × 2 grid: vertex 0 its corner (0, 0), vertex 1 its centre (1, 1), the rest around.
    const xy = [
      [0, 0],
      [1, 1],
      [1, 0],
      [2, 0],
      [2, 1],
      [2, 2],
      [1, 2],
      [0, 2],
      [0, 1],
    ];
    const id = (x: number, y: number) => xy.findIndex(([a, b]) => a === x && b === y);
    const faces: number[][] = [];
    for (let j = 0; j < 2; j++) for (let i = 0; i < 2; i++) faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
    const lv = levelOf(
      makeCage(
        xy.flatMap(([x, y]) => [x!, y!, 0]),
        faces,
      ),
    );
    expect(Array.from({ length: 9 }, (_, v) => isRegularVertex(lv, v))).toEqual([false, true, true, false, true, false, true, false, true]);
  });

  it('on refined levels (edges in no rotational order): the same rule', () => {
    // The cube refined twice: its 8 corners keep valence 3, every other vertex is a smooth valence-4 one.
    let cube = levelOf(cubeCage());
    cube = refineTopology(refineTopology(cube, 'uniform'), 'uniform');
    let regular = 0;
    for (let v = 0; v < cube.numVertices; v++) {
      const valence = cube.vertexEdgeOffsets[v + 1]! - cube.vertexEdgeOffsets[v]!;
      expect(isRegularVertex(cube, v)).toBe(valence === 4);
      if (valence === 4) regular++;
    }
    expect(regular).toBe(cube.numVertices - 8);
    // A 2 × 2 grid with a crease line refined: along the line regular, its halves equal; a half
    // line's end (the level-1 vertex at the crease's end) irregular.
    for (const [creases, irregularAtEnd] of [
      [row(2, 1, 3), false],
      [row(2, 1, 3).slice(0, 1), true],
    ] as const) {
      const base = levelOf(grid(2, creases as number[][], [], 'edge-and-corner', false));
      const l1 = refineTopology(base, 'uniform');
      // Level 1 keeps level 0's vertices first (OpenSubdiv's order: face, edge, vertex points) — find (1, 1)'s child by position-free means:
      // the only level-1 vertex with four sharp-or-not edges whose two opposite ones are both sharp, at the centre.
      let semisharp = 0;
      let irregular = 0;
      for (let v = 0; v < l1.numVertices; v++) {
        const e0 = l1.vertexEdgeOffsets[v]!;
        const e1 = l1.vertexEdgeOffsets[v + 1]!;
        let sharp = 0;
        for (let k = e0; k < e1; k++) if (l1.edgeSharpness[l1.vertexEdges[k]!]! > 0 && l1.edgeSharpness[l1.vertexEdges[k]!]! < 10) sharp++;
        if (e1 - e0 === 4 && sharp > 0) {
          semisharp++;
          if (!isRegularVertex(l1, v)) irregular++;
        }
      }
      expect(semisharp).toBeGreaterThan(0);
      expect(irregular).toBe(irregularAtEnd ? 1 : 0);
    }
  });
});

describe('the 4 × 4 grid of a quad', () => {
  /**
   * The grid of face f of an n × n grid cage from positions alone: corner 0 at slot (1, 1), u
   * toward corner 1, v toward corner 3; the vertex at each lattice point, or −1 off the grid.
   */
  function expectedGrid(cage: Cage, n: number, f: number): number[] {
    const o = cage.faceOffsets[f]!;
    const P = (v: number) => [cage.positions[3 * v]!, cage.positions[3 * v + 1]!];
    const [x0, y0] = P(cage.faceVertices[o]!);
    const [x1, y1] = P(cage.faceVertices[o + 1]!);
    const [x3, y3] = P(cage.faceVertices[o + 3]!);
    const out: number[] = [];
    for (let j = 0; j < 4; j++) {
      for (let i = 0; i < 4; i++) {
        const x = x0! + (i - 1) * (x1! - x0!) + (j - 1) * (x3! - x0!);
        const y = y0! + (i - 1) * (y1! - y0!) + (j - 1) * (y3! - y0!);
        out.push(x < 0 || y < 0 || x > n || y > n ? -1 : at(n, x, y));
      }
    }
    return out;
  }

  it('every face of a 4 × 4 grid whose faces start at every corner: the lattice around it, −1 off the boundary', () => {
    const n = 4;
    const cage = grid(n);
    const lv = levelOf(cage);
    const g = new Int32Array(16);
    for (let f = 0; f < n * n; f++) {
      g.fill(77);
      gatherGrid(lv, f, g);
      expect(Array.from(g), `face ${f}`).toEqual(expectedGrid(cage, n, f));
    }
    // Face (1, 1) = 5, started at its corner 3 ((1 + 2) mod 4): corner 0 is vertex (1, 2).
    gatherGrid(lv, 5, g);
    expect(g[5]).toBe(at(n, 1, 2));
  });

  it('across a triangle there is no grid; across a boundary nothing', () => {
    // A 3 × 1 strip whose right quad is split into two triangles.
    const cage = makeCage(
      [0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0, 3, 1, 0],
      [
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
      ],
    );
    const g = new Int32Array(16);
    gatherGrid(levelOf(cage), 1, g);
    expect(Array.from(g)).toEqual([-1, -1, -1, -1, 0, 1, 2, -1, 4, 5, 6, -1, -1, -1, -1, -1]);
  });

  it('lineSharpness: columns through edges 3 and 1, rows through edges 0 and 2', () => {
    const n = 3;
    // Face (1, 1) = 4, started at corner (1 + 2) mod 4 = 3: its edges 0..3 are x = 1, y = 1, x = 2, y = 2.
    const lv = levelOf(
      grid(n, [
        [1, 1, 1, 2, 1],
        [1, 1, 2, 1, 2],
        [2, 1, 2, 2, 3],
        [1, 2, 2, 2, 4],
      ]),
    );
    const s = new Float32Array(4);
    lineSharpness(lv, 4, s);
    // Its edge 0 runs from (1, 2) to (1, 1): x = 1 (sharpness 1); edge 1 y = 1 (2); edge 2 x = 2 (3); edge 3 y = 2 (4).
    expect(Array.from(s)).toEqual([4, 2, 1, 3]);
    lineSharpness(lv, 0, s);
    // Face 0 starts at corner 0: edges y = 0 (boundary), x = 1, y = 1, x = 0 (boundary).
    expect(Array.from(s)).toEqual([10, 0, 10, 0]);
  });

  it('gridComplete: every point needed, none beyond an infinitely sharp line', () => {
    const full = Int32Array.from({ length: 16 }, (_, i) => i);
    const smooth = new Float32Array(4);
    expect(gridComplete(full, smooth)).toBe(true);
    for (let slot = 0; slot < 16; slot++) {
      const g = full.slice();
      g[slot] = -1;
      expect(gridComplete(g, smooth), `slot ${slot}`).toBe(false);
      // Column 0, column 3, row 0, row 3 are not needed beyond lines 0..3.
      const i = slot % 4;
      const j = slot >> 2;
      for (let line = 0; line < 4; line++) {
        const s = new Float32Array(4);
        s[line] = 10;
        const freed = (line === 0 && i === 0) || (line === 1 && i === 3) || (line === 2 && j === 0) || (line === 3 && j === 3);
        expect(gridComplete(g, s), `slot ${slot} line ${line}`).toBe(freed);
        s[line] = 9.5;
        expect(gridComplete(g, s)).toBe(false);
      }
    }
  });

  it('isRegularPatch and irregularCorners on a grid: boundary faces with edge-only corners are not patches', () => {
    const n = 3;
    const lv = levelOf(grid(n));
    const patches = Array.from({ length: n * n }, (_, f) => (isRegularPatch(lv, f) ? 1 : 0));
    expect(patches).toEqual([0, 1, 0, 1, 1, 1, 0, 1, 0]);
    // Face 0 starts at corner 0: vertex (0, 0) is its corner 0; face 2 ((2, 0), started at corner 2): (3, 0) is its corner 3.
    expect(irregularCorners(lv, 0)).toEqual([0]);
    expect(irregularCorners(lv, 2)).toEqual([3]);
    expect(irregularCorners(lv, 4)).toEqual([]);
    const corners = levelOf(grid(n, [], [], 'edge-and-corner'));
    expect(Array.from({ length: n * n }, (_, f) => isRegularPatch(corners, f))).toEqual(new Array(9).fill(true));
    // A semisharp half line makes its end irregular, and the faces there no patches.
    const half = levelOf(grid(n, row(n, 1, 2).slice(0, 2), [], 'edge-and-corner'));
    expect(Array.from({ length: n * n }, (_, f) => (isRegularPatch(half, f) ? 1 : 0))).toEqual([1, 0, 0, 1, 0, 0, 1, 1, 1]);
    // Not a quad: none of the pyramid's faces (its base, its triangles).
    const pyramid = levelOf(pyramidCage());
    for (let f = 0; f < pyramid.numFaces; f++) expect(isRegularPatch(pyramid, f)).toBe(false);
    // The last face ((2, 2), started at corner 2: (3, 3) is its corner 0).
    expect(irregularCorners(lv, 8)).toEqual([0]);
  });
});

describe('rings and neighbourhoods', () => {
  it('ringIsClean: quads around, every other vertex of them regular', () => {
    // The cube refined once: each corner (valence 3) has a clean ring; refined twice, too.
    const l1 = refineTopology(levelOf(cubeCage()), 'uniform');
    const valence = (lv: Level, v: number) => lv.vertexFaceOffsets[v + 1]! - lv.vertexFaceOffsets[v]!;
    let evs = 0;
    for (let v = 0; v < l1.numVertices; v++) {
      if (valence(l1, v) !== 3) continue;
      evs++;
      expect(ringIsClean(l1, v)).toBe(true);
    }
    expect(evs).toBe(8);
    // At level 0 the cube's corners neighbour each other: not clean.
    const l0 = levelOf(cubeCage());
    for (let v = 0; v < 8; v++) expect(ringIsClean(l0, v)).toBe(false);
    // A grid's centre is clean, a vertex next to an edge-only corner not; the pyramid's apex has triangles.
    const g = levelOf(grid(4));
    expect(ringIsClean(g, at(4, 2, 2))).toBe(true);
    expect(ringIsClean(g, at(4, 1, 1))).toBe(false);
    const p = levelOf(pyramidCage());
    for (let v = 0; v < p.numVertices; v++) expect(ringIsClean(p, v)).toBe(false);
    // An unused vertex has no ring.
    const lone = levelOf(makeCage([...new Array(12).fill(0).map((_, i) => i % 3), 5, 5, 5], [[0, 1, 2, 3]]));
    expect(ringIsClean(lone, 4)).toBe(false);
  });

  it('ringIsClean at poles (valence above POLE_VALENCE): the same answer, asked again', () => {
    for (const n of [POLE_VALENCE - 1, POLE_VALENCE, POLE_VALENCE + 1, 24]) {
      const { level, centre } = wheel(n);
      const l1 = refineTopology(level, 'uniform');
      expect(ringIsClean(level, centre), `valence ${n}, level 0`).toBe(false);
      // Level 1: the centre's child has quads around it whose other corners are valence-4 interior points.
      const c = findCentreChild(l1, n);
      for (let k = 0; k < 2; k++) expect(ringIsClean(l1, c), `valence ${n}, level 1`).toBe(true);
    }
  });

  it('faceNeighbourhood and anchorNeighbourhood: faces within two rings, sorted, against a search by vertex steps', () => {
    const n = 8;
    const lv = levelOf(grid(n));
    const faceAt = (i: number, j: number) => n * j + i;
    const block = (i0: number, i1: number, j0: number, j1: number) => {
      const out: number[] = [];
      for (let j = j0; j <= j1; j++) for (let i = i0; i <= i1; i++) if (i >= 0 && j >= 0 && i < n && j < n) out.push(faceAt(i, j));
      return out.sort((a, b) => a - b);
    };
    // Around (4, 4): its faces (3..4)², their vertices (3..5)², those vertices' faces (2..5)².
    expect(faceNeighbourhood(lv, [at(n, 4, 4)])).toEqual(block(2, 5, 2, 5));
    expect(faceNeighbourhood(lv, [at(n, 0, 0)])).toEqual(block(0, 1, 0, 1));
    expect(faceNeighbourhood(lv, [at(n, 1, 1), at(n, 7, 7)])).toEqual([...block(0, 2, 0, 2), ...block(5, 7, 5, 7)].sort((a, b) => a - b));
    expect(faceNeighbourhood(lv, [])).toEqual([]);
    // The 3-ring: the 2-ring of every vertex of (4, 4)'s faces.
    expect(anchorNeighbourhood(lv, at(n, 4, 4))).toEqual(block(1, 6, 1, 6));
    expect(anchorNeighbourhood(lv, at(n, 8, 0))).toEqual(block(5, 7, 0, 2));
  });

  it('poleNear and poleNeighbourhood: a pole at a corner or one face away; its neighbourhood holds those cells’ 2-rings', () => {
    for (const n of [POLE_VALENCE, POLE_VALENCE + 1]) {
      const { level, centre } = wheel(n);
      const isPole = n > POLE_VALENCE;
      // A cell with the pole as a corner; one whose corner shares a face with it; one two faces away.
      const spoke = (k: number) => 1 + k;
      const rim = (k: number) => 1 + n + k;
      expect(poleNear(level, [centre, spoke(0), rim(0), spoke(1)])).toBe(isPole ? centre : -1);
      expect(poleNear(level, [rim(3), spoke(3)])).toBe(isPole ? centre : -1);
      if (!isPole) continue;
      const hood = poleNeighbourhood(level, centre);
      // Within two face steps of the pole: everything of the wheel, so all its faces.
      expect(hood).toEqual(Array.from({ length: level.numFaces }, (_, f) => f));
      for (let k = 0; k < n; k++) {
        for (const f of faceNeighbourhood(level, [spoke(k), rim(k)])) expect(hood).toContain(f);
      }
    }
    // Two poles (a spindle of one ring of quads): a corner that is a pole is the answer before a
    // pole that another corner shares a face with.
    const n = POLE_VALENCE + 1;
    const spindle = levelOf(poleCage(n, 1));
    const bottom = 1 + 4 * n;
    const ringVertex = (k: number, j: number) => 1 + 2 * n * k + j;
    expect(poleNear(spindle, [ringVertex(1, 0), 0])).toBe(0);
    expect(poleNear(spindle, [ringVertex(1, 0), ringVertex(0, 0)])).toBe(bottom);
    expect(poleNear(spindle, [ringVertex(0, 3), bottom])).toBe(bottom);
    // Two rings of quads: the middle ring's vertices share no face with a pole.
    const long = levelOf(poleCage(n, 2));
    for (let j = 0; j < 2 * n; j++) expect(poleNear(long, [ringVertex(1, j)]), `middle ${j}`).toBe(-1);
    // A pole on a long strip: two face steps reach only so far.
    const { level, centre, farthest } = wheelWithTail(POLE_VALENCE + 2, 6);
    // The strip's first free vertex shares a face with spoke 0, none with the pole.
    const firstFree = 1 + 2 * (POLE_VALENCE + 2);
    expect(poleNear(level, [firstFree])).toBe(-1);
    expect(poleNear(level, [firstFree, 1])).toBe(centre);
    expect(poleNear(level, [firstFree + 2, firstFree + 3])).toBe(-1);
    // The last strip face's corners: two faces from the pole (the next face in the list is the pole's).
    const last = 1 + 2 * (POLE_VALENCE + 2) + 2 * 5;
    expect(poleNear(level, [last, last + 1])).toBe(-1);
    const hood = new Set(poleNeighbourhood(level, centre));
    expect(hood.size).toBeLessThan(level.numFaces);
    expect(hood.has(farthest)).toBe(false);
    // By hand: vertices within two face steps of the pole, then faces within two rings of those.
    const near = new Set([centre]);
    for (let step = 0; step < 2; step++) {
      for (const v of [...near]) {
        for (let k = level.vertexFaceOffsets[v]!; k < level.vertexFaceOffsets[v + 1]!; k++) {
          const f = level.vertexFaces[k]!;
          for (let q = level.faceOffsets[f]!; q < level.faceOffsets[f + 1]!; q++) near.add(level.faceVertices[q]!);
        }
      }
    }
    expect([...hood].sort((a, b) => a - b)).toEqual(faceNeighbourhood(level, [...near]));
  });
});

/**
 * A wheel: a centre (vertex 0) of valence n, spokes 1 … n, rim vertices n + 1 … 2n between
 * them, quads (centre, spoke k, rim k, spoke k + 1); an open disk, edge-only boundary.
 */
function wheel(n: number): { level: Level; centre: number } {
  const positions: number[] = [0, 0, 0];
  for (let k = 0; k < n; k++) positions.push(Math.cos((2 * Math.PI * k) / n), Math.sin((2 * Math.PI * k) / n), 0);
  for (let k = 0; k < n; k++)
    positions.push(1.5 * Math.cos((2 * Math.PI * (k + 0.5)) / n), 1.5 * Math.sin((2 * Math.PI * (k + 0.5)) / n), 0);
  const faces: number[][] = [];
  for (let k = 0; k < n; k++) faces.push([0, 1 + k, 1 + n + k, 1 + ((k + 1) % n)]);
  return { level: levelOf(makeCage(positions, faces)), centre: 0 };
}
/** The level-1 vertex of valence n (the wheel's centre's child). */
function findCentreChild(l1: Level, n: number): number {
  for (let v = 0; v < l1.numVertices; v++) if (l1.vertexFaceOffsets[v + 1]! - l1.vertexFaceOffsets[v]! === n) return v;
  throw new Error('no centre');
}
/** The wheel with a strip of `length` quads off spoke 0 and rim 0; `farthest` its last face. */
function wheelWithTail(n: number, length: number): { level: Level; centre: number; farthest: number } {
  const positions: number[] = [0, 0, 0];
  for (let k = 0; k < n; k++) positions.push(Math.cos((2 * Math.PI * k) / n), Math.sin((2 * Math.PI * k) / n), 0);
  for (let k = 0; k < n; k++)
    positions.push(1.5 * Math.cos((2 * Math.PI * (k + 0.5)) / n), 1.5 * Math.sin((2 * Math.PI * (k + 0.5)) / n), 0);
  // The strip first, along the edge spoke 0 (vertex 1) – rim 0 (vertex 1 + n), outward, each
  // face listed from its outer corner: a face's next face in the list starts at a vertex it does
  // not have (the last strip face's next one at the pole).
  const faces: number[][] = [];
  let a = 1;
  let b = 1 + n;
  for (let s = 0; s < length; s++) {
    const c = positions.length / 3;
    positions.push(1 + s + 1, -0.5, 0, 1 + s + 1.5, 0.5, 0);
    faces.push([c, c + 1, b, a]);
    a = c;
    b = c + 1;
  }
  for (let k = 0; k < n; k++) faces.push([0, 1 + k, 1 + n + k, 1 + ((k + 1) % n)]);
  const level = levelOf(makeCage(positions, faces));
  return { level, centre: 0, farthest: length - 1 };
}
