/**
 * The UV cage (src/refine/faceVarying.ts): bad input names the file, line or face; the UV cage
 * splits vertices on seams only; the mode tag reaches the cage; the modes sharpen the values
 * OpenSubdiv's FVarLevel does on a small seam case; `all` is bilinear at every level; a bowtie
 * uv index gets the values OpenSubdiv 3.5 numbers (one of them per fan in `abab` order).
 */
import { describe, expect, it } from 'vitest';
import { UVEvaluator } from '../../src/eval/uv.js';
import { makeCage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import {
  bowtieUVs,
  buildUVCage,
  cornerUVs,
  faceVaryingFromCode,
  hasUVs,
  parseFaceVarying,
  refineUV,
} from '../../src/refine/faceVarying.js';
import { thrown } from '../helpers.js';

/** A 3×1 strip of quads; the middle quad's UVs are cut from the others' (two seams). */
const STRIP = `
v 0 0 0
v 1 0 0
v 2 0 0
v 3 0 0
v 0 1 0
v 1 1 0
v 2 1 0
v 3 1 0
vt 0 0
vt 0.3 0
vt 0.3 1
vt 0 1
vt 0.4 0
vt 0.6 0
vt 0.6 1
vt 0.4 1
vt 0.7 0
vt 1 0
vt 1 1
vt 0.7 1
f 1/1 2/2 6/3 5/4
f 2/5 3/6 7/7 6/8
f 3/9 4/10 8/11 7/12
`;

describe('bad input', () => {
  it('the reader: a face with uv indices on some corners, a uv index out of range', () => {
    expect(thrown(() => parseObj('v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3\n', { file: 'a.obj' })).message).toMatch(
      /a\.obj:5: .*texture indices on 2 of its 3 corners/,
    );
    expect(thrown(() => parseObj('v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/7\n', { file: 'b.obj' })).message).toMatch(
      /b\.obj:5: texture index 7 is out of range/,
    );
  });
  it('buildUVCage: no UVs, a short index list, an index out of range name the face', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    expect(thrown(() => buildUVCage(c)).message).toContain('no texture coordinates');
    expect(thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: new Uint32Array(2) })).message).toContain(
      'every corner needs one',
    );
    const e = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: Uint32Array.from([0, 0, 3]) }, { file: 'c.obj' }));
    expect(e.location).toMatchObject({ file: 'c.obj', face: 0 });
    expect(e.message).toContain('texture index 3 is out of range');
  });
  it('buildUVCage: an odd uv count, a non-finite uv; locations carry the file only when given', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    const odd = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(3), faceUVs: new Uint32Array(3) }, { file: 'd.obj' }));
    expect([odd.kind, odd.detail, odd.location]).toEqual([
      'topology',
      'cage.uvs has 3 numbers; 2 per texture coordinate are needed',
      { file: 'd.obj' },
    ]);
    const nan = thrown(() => buildUVCage({ ...c, uvs: Float64Array.of(0, 0, 1, Number.NaN), faceUVs: Uint32Array.of(0, 1, 0) }));
    expect([nan.kind, nan.detail, nan.location]).toStrictEqual(['geometry', 'texture coordinate 1 is not finite', {}]);
    // UVs without per-corner indices (or the reverse) are no UVs.
    expect(thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2) })).detail).toBe(
      'the cage has no texture coordinates (vt with per-corner indices)',
    );
    expect(thrown(() => buildUVCage({ ...c, faceUVs: new Uint32Array(3) })).kind).toBe('topology');
    const none = thrown(() => buildUVCage(c, { file: 'e.obj' }));
    expect([none.kind, none.location]).toEqual(['topology', { file: 'e.obj' }]);
    expect(none.detail).toBe('the cage has no texture coordinates (vt with per-corner indices)');
    const short = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: new Uint32Array(2) }));
    expect([short.kind, short.detail]).toEqual(['topology', '2 texture indices for 3 face corners; every corner needs one']);
    const range = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: Uint32Array.from([0, 1, 0]) }));
    expect([range.kind, range.detail, range.location]).toStrictEqual([
      'topology',
      'texture index 1 is out of range (the cage has 1 texture coordinates)',
      { face: 0 },
    ]);
    // The last index in range is accepted.
    expect(buildUVCage({ ...c, uvs: new Float64Array(4), faceUVs: Uint32Array.from([0, 1, 0]) }).cage.positions.length).toBe(9);
  });
  it('hasUVs: a complete layout with at least one uv', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    expect(hasUVs(c)).toBe(false);
    expect(hasUVs({ ...c, uvs: new Float64Array(2) })).toBe(false);
    expect(hasUVs({ ...c, faceUVs: new Uint32Array(3) })).toBe(false);
    expect(hasUVs({ ...c, uvs: new Float64Array(0), faceUVs: new Uint32Array(3) })).toBe(false);
    expect(hasUVs({ ...c, uvs: new Float64Array(2), faceUVs: new Uint32Array(3) })).toBe(true);
  });
  it('modes by number: 0..5 only, integers only', () => {
    expect([0, 1, 2, 3, 4, 5].map(faceVaryingFromCode)).toEqual([
      'none',
      'corners-only',
      'corners-plus1',
      'corners-plus2',
      'boundaries',
      'all',
    ]);
    for (const bad of [-1, 6, 1.5]) {
      const e = thrown(() => faceVaryingFromCode(bad));
      expect([e.kind, e.detail]).toEqual(['option', `face-varying interpolation must be an integer from 0 to 5, got ${bad}`]);
    }
    expect(parseFaceVarying('0')).toBe('none');
    for (const bad of ['6', '01', ' 1', 'all ']) {
      expect(thrown(() => parseFaceVarying(bad)).kind).toBe('option');
      expect(thrown(() => parseFaceVarying(bad)).detail).toBe(
        `face-varying interpolation must be one of none, corners-only, corners-plus1, corners-plus2, boundaries, all (or 0..5), got '${bad}'`,
      );
    }
  });
  it('modes by name and number', () => {
    expect(parseFaceVarying('corners-plus2')).toBe('corners-plus2');
    expect(parseFaceVarying('5')).toBe('all');
    expect(faceVaryingFromCode(0)).toBe('none');
    expect(thrown(() => parseFaceVarying('linear')).message).toContain('corners-plus1');
  });
});

describe('the UV cage', () => {
  const { cage } = parseObj(`${STRIP}t facevaryinginterpolateboundary 1/0/0 4\n`);
  it('takes the mode from the tag, default corners-plus1', () => {
    expect(cage.faceVarying).toBe('boundaries');
    expect(buildUVCage(parseObj(STRIP).cage).mode).toBe('corners-plus1');
  });
  it('one vertex per (vertex, uv): seams split, the faces keep their order', () => {
    const uv = buildUVCage(cage);
    expect(uv.cage.positions.length / 3).toBe(12);
    expect(Array.from(uv.cage.faceOffsets)).toEqual(Array.from(cage.faceOffsets));
    expect(Array.from(uv.meshVertex)).toEqual([0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6]);
  });
  it('boundaries: every UV border value is a corner; none: none is', () => {
    expect(buildUVCage(cage, { mode: 'boundaries' }).sharpenedValues).toBe(12);
    expect(buildUVCage(cage, { mode: 'none' }).sharpenedValues).toBe(0);
    // corners-only: the values spanning one face (all twelve here).
    expect(buildUVCage(cage, { mode: 'corners-only' }).sharpenedValues).toBe(12);
  });
  it('all: bilinear at every level, and on the limit', () => {
    const uv = buildUVCage(cage, { mode: 'all' });
    const r = refineUV(uv, 3);
    const c = cornerUVs(r.levels[3]!, r.positions[3]!);
    // Face 1 maps [0,1]² bilinearly onto [0.4, 0.6] × [0, 1]: every refined corner stays inside.
    for (let k = 0; k < c.length; k += 2) expect(c[k + 1]!).toBeGreaterThanOrEqual(0);
    const ev = new UVEvaluator(cage, { mode: 'all' });
    const out = new Float64Array(6);
    ev.evaluate(1, 0.25, 0.5, out);
    expect(out[0]).toBeCloseTo(0.45, 14);
    expect(out[1]).toBeCloseTo(0.5, 14);
    expect(out[2]).toBeCloseTo(0.2, 14); // ∂u/∂s
  });
});

/**
 * A 2×2 grid of quads; the centre vertex (5) meets the faces in the order 0, 1, 3, 2, and its uv
 * index there is a, b, a, b (vt 1, 2, 1, 2): b in two fans separated by a's. Every other corner
 * has its own uv.
 */
const BOWTIE = `
v 0 0 0
v 1 0 0
v 2 0 0
v 0 1 0
v 1 1 0
v 2 1 0
v 0 2 0
v 1 2 0
v 2 2 0
vt 0.5 0.4
vt 0.5 0.6
vt 0 0
vt 0.4 0
vt 0 0.4
vt 0.6 0
vt 1 0
vt 1 0.4
vt 0 0.6
vt 0.4 1
vt 0 1
vt 1 0.6
vt 1 1
vt 0.6 1
f 1/3 2/4 5/1 4/5
f 2/6 3/7 6/8 5/2
f 4/9 5/2 8/10 7/11
f 5/1 6/12 9/13 8/14
`;

describe('bowtie UVs: a uv index in two separate fans around a vertex (OpenSubdiv 3.5)', () => {
  const { cage } = parseObj(BOWTIE);
  const centre = (mode: 'none' | 'corners-only') => {
    const uv = buildUVCage(cage, { mode });
    const ws = [...uv.meshVertex.keys()].filter((w) => uv.meshVertex[w] === 4);
    const r = refineUV(uv, 1);
    const at = (w: number) => [r.positions[1]![3 * w]!, r.positions[1]![3 * w + 1]!];
    return { uv, ws, at };
  };
  it('the centre has three values: a (in two fans), b in face 1, b in face 2', () => {
    const { uv, ws } = centre('none');
    expect(ws.map((w) => uv.uvIndex[w])).toEqual([0, 1, 1]);
    // a's span is disjoint (two fans): tagged a corner even in none; each b spans one face.
    expect(cornerTags(uv)).toEqual(['4/0']);
    // a is left in two fans: the one bowtie value of the UV cage.
    expect(bowtieUVs(uv)).toBe(1);
  });
  it('none: a stays (a corner); each b is a crease with the end values of its own face', () => {
    const { ws, at } = centre('none');
    const [a, b1, b2] = ws as [number, number, number];
    expect(at(a)).toEqual([0.5, 0.4]);
    // 3/4 b + 1/8 of the two neighbours in the face: (0.6, 0) and (1, 0.4); (0, 0.6) and (0.4, 1).
    expect(at(b1)[0]).toBeCloseTo(0.575, 15);
    expect(at(b1)[1]).toBeCloseTo(0.5, 15);
    expect(at(b2)[0]).toBeCloseTo(0.425, 15);
    expect(at(b2)[1]).toBeCloseTo(0.65, 15);
  });
  it('corners-only: each b spans one face, a corner', () => {
    const { ws, at } = centre('corners-only');
    expect(ws.map(at)).toEqual([
      [0.5, 0.4],
      [0.5, 0.6],
      [0.5, 0.6],
    ]);
  });
});

describe('the UV cage of two quads without a seam, field by field', () => {
  // 3 — 4 — 5
  // |   |   |    faces (0 1 4 3) and (1 2 5 4); uv index = vertex index, UV = position / 2;
  // 0 — 1 — 2    crease 1–4 (2.5), corner 0 (3), face 1 a hole.
  const cage = makeCage(
    [0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0],
    [
      [0, 1, 4, 3],
      [1, 2, 5, 4],
    ],
    {
      uvs: Float64Array.from([0, 0, 0.5, 0, 1, 0, 0, 0.5, 0.5, 0.5, 1, 0.5]),
      faceUVs: Uint32Array.from([0, 1, 4, 3, 1, 2, 5, 4]),
      creaseVertices: Uint32Array.of(1, 4),
      creaseSharpness: Float32Array.of(2.5),
      cornerVertices: Uint32Array.of(0),
      cornerSharpness: Float32Array.of(3),
      holes: Uint32Array.of(1),
    },
  );

  it('none: one UV vertex per vertex in order of first use; the mesh sharpness on every face-corner edge', () => {
    const uv = buildUVCage(cage, { mode: 'none' });
    expect([uv.mode, uv.linear, uv.sharpenedValues]).toEqual(['none', false, 0]);
    expect(Array.from(uv.meshVertex)).toEqual([0, 1, 4, 3, 2, 5]);
    expect(Array.from(uv.uvIndex)).toEqual([0, 1, 4, 3, 2, 5]);
    const c = uv.cage;
    expect(Array.from(c.faceVertices)).toEqual([0, 1, 2, 3, 1, 4, 5, 2]);
    expect(Array.from(c.faceOffsets)).toEqual([0, 4, 8]);
    expect(Array.from(c.positions)).toEqual([0, 0, 0, 0.5, 0, 0, 0.5, 0.5, 0, 0, 0.5, 0, 1, 0, 0, 1, 0.5, 0]);
    // Face 0's edges 0–1, 1–4, 4–3, 3–0, then face 1's 1–2, 2–5, 5–4, 4–1 (as UV vertices).
    expect(Array.from(c.creaseVertices)).toEqual([0, 1, 1, 2, 2, 3, 3, 0, 1, 4, 4, 5, 5, 2, 2, 1]);
    expect(Array.from(c.creaseSharpness)).toEqual([10, 2.5, 10, 10, 10, 10, 10, 2.5]);
    expect(Array.from(c.cornerVertices)).toEqual([0]);
    expect(Array.from(c.cornerSharpness)).toEqual([3]);
    expect(Array.from(c.holes)).toEqual([1]);
    expect(c.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' });
  });

  it("the options: overrides reach the mesh (edge-and-corner sharpens its corners) and the UV cage's rules", () => {
    const uv = buildUVCage(cage, { mode: 'none', boundary: 'edge-and-corner', creasing: 'chaikin', triangles: 'smooth' });
    expect(uv.cage.options).toEqual({ boundary: 'edge-only', creasing: 'chaikin', triangles: 'smooth' });
    // Mesh corners 0, 3, 2, 5 (one face each) are UV vertices 0, 3, 4, 5.
    expect(Array.from(uv.cage.cornerVertices)).toEqual([0, 3, 4, 5]);
    const own = { ...cage, options: { boundary: 'edge-and-corner', creasing: 'chaikin', triangles: 'smooth' } as const };
    expect(buildUVCage(own, { mode: 'none' }).cage).toEqual(uv.cage);
  });

  it('corners-only: the four one-face values become corners (10)', () => {
    const uv = buildUVCage(cage, { mode: 'corners-only' });
    expect(uv.sharpenedValues).toBe(4); // 0 was a corner (3): made infinitely sharp, so counted too
    expect(Array.from(uv.cage.cornerVertices)).toEqual([0, 3, 4, 5]);
    expect(Array.from(uv.cage.cornerSharpness)).toEqual([10, 10, 10, 10]);
  });

  it('all: every edge and value infinitely sharp, nothing counted as sharpened', () => {
    const uv = buildUVCage(cage, { mode: 'all' });
    expect([uv.linear, uv.sharpenedValues]).toEqual([true, 0]);
    expect(Array.from(uv.cage.creaseSharpness)).toEqual(new Array(8).fill(10));
    expect(Array.from(uv.cage.cornerVertices)).toEqual([0, 1, 2, 3, 4, 5]);
    expect(Array.from(uv.cage.cornerSharpness)).toEqual(new Array(6).fill(10));
  });

  it('errors in the mesh name the file given', () => {
    const bad = { ...cage, faceVertices: Uint32Array.from([0, 1, 4, 3, 1, 2, 9, 4]) };
    expect(thrown(() => buildUVCage(bad, { file: 'f.obj' })).location).toMatchObject({ file: 'f.obj' });
    expect(thrown(() => buildUVCage(bad)).location).not.toHaveProperty('file');
  });
});

/**
 * An n×n grid of unit quads: vertex (x, y) is y(n+1) + x, face (i, j) is jn + i with corners
 * (v, v+1, v+n+2, v+n+1) for v = j(n+1) + i. `uvOf(face, vertex)` gives each corner's uv index:
 * the vertex itself, or vertex + V·k for the k-th extra value of a seam vertex (V vertices).
 */
function gridCage(n: number, uvOf: (face: number, vertex: number) => number, extra: Parameters<typeof makeCage>[2] = {}) {
  const side = n + 1;
  const V = side * side;
  const positions: number[] = [];
  for (let y = 0; y <= n; y++) for (let x = 0; x <= n; x++) positions.push(x, y, 0);
  const faces: number[][] = [];
  for (let j = 0; j < n; j++)
    for (let i = 0; i < n; i++) {
      const v = j * side + i;
      faces.push([v, v + 1, v + side + 1, v + side]);
    }
  const faceUVs = faces.flatMap((f, fi) => f.map((v) => uvOf(fi, v)));
  const nUV = Math.max(...faceUVs) + 1;
  const uvs = new Float64Array(2 * nUV);
  for (let id = 0; id < nUV; id++) {
    const b = id % V;
    uvs[2 * id] = (b % side) / n + 0.01 * Math.floor(id / V);
    uvs[2 * id + 1] = Math.floor(b / side) / n;
  }
  return makeCage(positions, faces, { ...extra, uvs, faceUVs: Uint32Array.from(faceUVs) });
}

/** The UV cage's corner tags as "mesh vertex/uv index" (":s" when not infinitely sharp), in order. */
function cornerTags(uv: ReturnType<typeof buildUVCage>): string[] {
  const c = uv.cage;
  const tags = Array.from(c.cornerVertices, (w, i) => ({ v: uv.meshVertex[w]!, t: uv.uvIndex[w]!, s: c.cornerSharpness[i]! }));
  tags.sort((a, b) => a.v - b.v || a.t - b.t);
  return tags.map(({ v, t, s }) => `${v}/${t}${s === 10 ? '' : `:${s}`}`);
}

const MODES = ['none', 'corners-only', 'corners-plus1', 'corners-plus2', 'boundaries', 'all'] as const;
/** Corner tags and sharpened-value count per mode. */
function byMode(cage: ReturnType<typeof makeCage>) {
  return Object.fromEntries(
    MODES.map((mode) => {
      const uv = buildUVCage(cage, { mode });
      return [mode, { corners: cornerTags(uv), sharpened: uv.sharpenedValues }];
    }),
  );
}

/**
 * Hand-derived from FVarLevel::completeTopologyFromFaceValues' rules (the comment of
 * `cornerValues`) on 3×3 grids (vertices 0..15, faces 0..8; edge-only boundaries, so the mesh's
 * own corners 0, 3, 12, 15 are smooth): which values each mode makes corners.
 */
describe('face-varying modes: which values become corners', () => {
  const V = 16;
  const col = (f: number) => f % 3;
  const BOUNDARY = [0, 1, 2, 3, 4, 7, 8, 11, 12, 13, 14, 15];

  // A seam up the line x = 1 from the border (vertex 1) through vertex 5 to vertex 9, where it
  // ends inside (a dart). Faces of column ≥ 1 use a second value at 1 and 5.
  const dartUV = (f: number, v: number) => (col(f) >= 1 && (v === 1 || v === 5) ? v + V : v);
  const ONE_FACE = ['0/0', '1/1', '1/17', '3/3', '12/12', '15/15'];

  it('a seam ending inside (a dart): corners-plus2 and boundaries sharpen its end, the others keep it smooth', () => {
    const m = byMode(gridCage(3, dartUV));
    expect(m.none).toEqual({ corners: [], sharpened: 0 });
    // One-face values: the mesh's corners and the two values at the seam's border end.
    expect(m['corners-only']).toEqual({ corners: ONE_FACE, sharpened: 6 });
    expect(m['corners-plus1']).toEqual({ corners: ONE_FACE, sharpened: 6 });
    expect(m['corners-plus2']).toEqual({ corners: [...ONE_FACE.slice(0, 4), '9/9', '12/12', '15/15'], sharpened: 7 });
    // Every value on the mesh boundary and on the seam.
    const all = [...BOUNDARY.map((v) => `${v}/${v}`), '1/17', '5/5', '5/21', '9/9'];
    const key = (t: string) => t.split('/').map(Number) as [number, number];
    const order = (s: string[]) => [...s].sort((a, b) => key(a)[0] - key(b)[0] || key(a)[1] - key(b)[1]);
    expect(m.boundaries).toEqual({ corners: order(all), sharpened: 16 });
    expect(m.all.sharpened).toBe(0);
    expect(m.all.corners).toHaveLength(18);
  });

  it('three values at a vertex (a junction): corners-plus1/2 and boundaries sharpen all three', () => {
    // Vertex 5 has a value for face 0 (+16), one for face 1 (+32) and the plain one for faces
    // 3 and 4; the seams 1–5, 4–5 and 5–6 end at the border (1, 4) and inside (6, a dart).
    const cage = gridCage(3, (f, v) =>
      f === 0 && (v === 1 || v === 4 || v === 5) ? v + V : f === 1 && (v === 1 || v === 5) ? v + 2 * V : v,
    );
    const m = byMode(cage);
    expect(m.none).toEqual({ corners: [], sharpened: 0 });
    const oneFace = ['0/0', '1/17', '1/33', '3/3', '4/4', '4/20', '5/21', '5/37', '12/12', '15/15'];
    expect(m['corners-only']).toEqual({ corners: oneFace, sharpened: 10 });
    const junction = ['0/0', '1/17', '1/33', '3/3', '4/4', '4/20', '5/5', '5/21', '5/37', '12/12', '15/15'];
    expect(m['corners-plus1']).toEqual({ corners: junction, sharpened: 11 });
    expect(m['corners-plus2']).toEqual({ corners: [...junction.slice(0, 9), '6/6', '12/12', '15/15'], sharpened: 12 });
    expect(m.boundaries.sharpened).toBe(18); // 14 values on the border, 3 at 5, 1 at 6
    expect(m.boundaries.corners).toEqual(expect.arrayContaining(['5/5', '5/21', '5/37', '6/6', '4/20', '1/33']));
  });

  it('an infinitely sharp edge inside one span: that value is a corner in every mode, both are in corners-plus1/2', () => {
    // The dart seam, and edge 4–5 (inside the span of 5's first value, faces 0 and 3) at ∞.
    const cage = gridCage(3, dartUV, { creaseVertices: Uint32Array.of(4, 5), creaseSharpness: Float32Array.of(10) });
    const m = byMode(cage);
    expect(m.none).toEqual({ corners: ['5/5'], sharpened: 1 });
    expect(m['corners-only']).toEqual({ corners: [...ONE_FACE.slice(0, 3), '3/3', '5/5', '12/12', '15/15'], sharpened: 7 });
    expect(m['corners-plus1']).toEqual({ corners: [...ONE_FACE.slice(0, 4), '5/5', '5/21', '12/12', '15/15'], sharpened: 8 });
    expect(m['corners-plus2'].corners).toEqual([...ONE_FACE.slice(0, 4), '5/5', '5/21', '9/9', '12/12', '15/15']);
  });

  it('a semisharp edge inside one span: corners-plus1/2 give the other value its sharpness (dependent sharpness)', () => {
    const crease = (a: number, b: number, s: number) => ({ creaseVertices: Uint32Array.of(a, b), creaseSharpness: Float32Array.of(s) });
    // Edge 4–5 (2.5) is in the span of 5's first value: its second value (5/21) gets 2.5.
    const left = byMode(gridCage(3, dartUV, crease(4, 5, 2.5)));
    expect(left['corners-plus1']).toEqual({ corners: [...ONE_FACE.slice(0, 4), '5/21:2.5', '12/12', '15/15'], sharpened: 6 });
    expect(left['corners-plus2'].corners).toContain('5/21:2.5');
    expect(left['corners-only']).toEqual({ corners: ONE_FACE, sharpened: 6 });
    expect(left.none.corners).toEqual([]);
    expect(left.boundaries.corners).toEqual(expect.arrayContaining(['5/5', '5/21']));
    // Edge 5–6 (1.5) is in the span of the second value: the first (5/5) gets 1.5.
    const right = byMode(gridCage(3, dartUV, crease(5, 6, 1.5)));
    expect(right['corners-plus1'].corners).toEqual([...ONE_FACE.slice(0, 4), '5/5:1.5', '12/12', '15/15']);
    // Semisharp edges in both spans: neither value depends on the other.
    const both = gridCage(3, dartUV, { creaseVertices: Uint32Array.of(4, 5, 5, 6), creaseSharpness: Float32Array.of(2.5, 1.5) });
    expect(byMode(both)['corners-plus1'].corners).toEqual(ONE_FACE);
    // A corner tag on the vertex: the larger of the two sharpnesses.
    const tagged = gridCage(3, dartUV, { ...crease(4, 5, 2.5), cornerVertices: Uint32Array.of(5), cornerSharpness: Float32Array.of(4) });
    expect(byMode(tagged)['corners-plus1'].corners).toEqual([...ONE_FACE.slice(0, 4), '5/5:4', '5/21:4', '12/12', '15/15']);
  });

  it('a non-manifold seam vertex: every value is a corner, also in none (the mesh makes it one already)', () => {
    // Two quads over edge 0–1 and a third (a fin) over the same edge with its own values there.
    const cage = makeCage(
      [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, -1, 0, 0, -1, 0, 1, 0, 1, 0, 0, 1],
      [
        [0, 1, 2, 3],
        [1, 0, 5, 4],
        [0, 1, 6, 7],
      ],
      {
        uvs: Float64Array.from([0, 0.5, 1, 0.5, 1, 1, 0, 1, 1, 0, 0, 0, 0, 0.4, 1, 0.4, 1, 0, 0, 0]),
        faceUVs: Uint32Array.from([0, 1, 2, 3, 1, 0, 5, 4, 6, 7, 8, 9]),
      },
    );
    const uv = buildUVCage(cage, { mode: 'none' });
    expect(cornerTags(uv)).toEqual(['0/0', '0/6', '1/1', '1/7']);
    expect(uv.sharpenedValues).toBe(0);
    // The fin is its own piece of the UV cage; faces 0 and 1 share a manifold UV edge: no bowtie.
    expect(bowtieUVs(uv)).toBe(0);
  });

  it('three faces on one UV edge: its ends are non-manifold through that edge, not bowties', () => {
    const cage = makeCage(
      [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, -1, 0, 0, -1, 0, 1, 0, 1, 0, 0, 1],
      [
        [0, 1, 2, 3],
        [1, 0, 5, 4],
        [0, 1, 6, 7],
      ],
      {
        uvs: Float64Array.from([0, 0.5, 1, 0.5, 1, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1]),
        faceUVs: Uint32Array.from([0, 1, 2, 3, 1, 0, 5, 4, 0, 1, 6, 7]),
      },
    );
    expect(bowtieUVs(buildUVCage(cage, { mode: 'none' }))).toBe(0);
  });

  it('one value of an interior vertex spans one face: corners-plus2 sharpens its sibling too, either way round', () => {
    // The seam 1–5–4 cuts face 0 off at vertex 5 (its value is used first), or 5–6–…: the seam
    // 9–5–6 cuts face 4 off (the plain value, faces 0, 1, 3, comes first).
    const first = byMode(gridCage(3, (f, v) => (f === 0 && (v === 1 || v === 4 || v === 5) ? v + V : v)));
    expect(first['corners-plus1'].corners).toContain('5/21');
    expect(first['corners-plus1'].corners).not.toContain('5/5');
    expect(first['corners-plus2'].corners).toEqual(expect.arrayContaining(['5/5', '5/21']));
    const last = byMode(gridCage(3, (f, v) => (f === 4 && (v === 5 || v === 6 || v === 9) ? v + V : v)));
    expect(last['corners-plus1'].corners).toContain('5/21');
    expect(last['corners-plus1'].corners).not.toContain('5/5');
    expect(last['corners-plus2'].corners).toEqual(expect.arrayContaining(['5/5', '5/21']));
    expect(last['corners-only'].corners).not.toContain('5/5');
  });

  it("a semisharp edge at the next vertex's value is not the dart's (the two-value rule needs two values)", () => {
    // Vertex 10's value follows 9's in the value list; edge 10–11 (2) is in its span only.
    const m = byMode(gridCage(3, dartUV, { creaseVertices: Uint32Array.of(10, 11), creaseSharpness: Float32Array.of(2) }));
    expect(m['corners-plus1']).toEqual({ corners: ONE_FACE, sharpened: 6 });
  });

  it('only sharp edges become UV-cage creases (a smooth interior edge is none)', () => {
    const uv = buildUVCage(gridCage(3, dartUV), { mode: 'none' });
    // The 12 boundary edges (∞); the seam is smooth in the mesh: the UV cage's boundary there.
    expect(Array.from(uv.cage.creaseSharpness)).toEqual(new Array(12).fill(10));
  });

  it('edge-and-corner: the mesh already makes its one-face corners sharp, none adds them again', () => {
    const m = byMode(gridCage(3, dartUV, { options: { boundary: 'edge-and-corner' } }));
    expect(m.none).toEqual({ corners: ['0/0', '3/3', '12/12', '15/15'], sharpened: 0 });
    expect(m['corners-only']).toEqual({ corners: ONE_FACE, sharpened: 2 });
  });
});

describe('all: bilinear subdivision, exactly', () => {
  // A unit quad and a triangle on its right edge; uv = position.
  const cage = makeCage(
    [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0.5, 0],
    [
      [0, 1, 2, 3],
      [1, 4, 2],
    ],
    { uvs: Float64Array.from([0, 0, 1, 0, 1, 1, 0, 1, 2, 0.5]), faceUVs: Uint32Array.from([0, 1, 2, 3, 1, 4, 2]) },
  );
  it('level 1: the vertices, then the face centroids, then the edge midpoints', () => {
    const uv = buildUVCage(cage, { mode: 'all' });
    const r = refineUV(uv, 2);
    const l0 = r.levels[0]!;
    const p1 = r.positions[1]!;
    const xy = (p: Float64Array, i: number) => [p[3 * i]!, p[3 * i + 1]!, p[3 * i + 2]!];
    for (let v = 0; v < 5; v++) expect(xy(p1, v)).toEqual(xy(r.positions[0]!, v));
    expect(xy(p1, 5)).toEqual([0.5, 0.5, 0]);
    expect(xy(p1, 6)[0]).toBeCloseTo(4 / 3, 15);
    expect(xy(p1, 6)[1]).toBeCloseTo(0.5, 15);
    for (let e = 0; e < l0.numEdges; e++) {
      const [a, b] = [l0.edgeVertices[2 * e]!, l0.edgeVertices[2 * e + 1]!];
      const mid = [0, 1, 2].map((c) => 0.5 * r.positions[0]![3 * a + c]! + 0.5 * r.positions[0]![3 * b + c]!);
      expect(xy(p1, 7 + e)).toEqual(mid);
    }
    expect(p1.length).toBe(3 * (5 + 2 + l0.numEdges));
    // Level 2: a child quad's centroid is the mean of its four corners (each a level-1 point).
    const l1 = r.levels[1]!;
    const p2 = r.positions[2]!;
    for (let f = 0; f < l1.numFaces; f++) {
      const o = l1.faceOffsets[f]!;
      const n = l1.faceOffsets[f + 1]! - o;
      for (let c = 0; c < 2; c++) {
        let s = 0;
        for (let i = 0; i < n; i++) s += p1[3 * l1.faceVertices[o + i]! + c]!;
        expect(p2[3 * (l1.numVertices + f) + c]).toBeCloseTo(s / n, 15);
      }
    }
    // cornerUVs: (u, v) of every face corner of the level, in corner order.
    const c1 = cornerUVs(l1, p1);
    expect(c1.length).toBe(2 * l1.faceVertices.length);
    for (let k = 0; k < l1.faceVertices.length; k++) {
      expect([c1[2 * k], c1[2 * k + 1]]).toEqual(xy(p1, l1.faceVertices[k]!).slice(0, 2));
    }
  });
});

describe('sibling numbering (OpenSubdiv 3.5) beyond two values', () => {
  /** UV-cage vertices of mesh vertex 0 and their uv indices. */
  const valuesAt0 = (cage: ReturnType<typeof makeCage>) => {
    const uv = buildUVCage(cage, { mode: 'none' });
    return [...uv.meshVertex.keys()].filter((w) => uv.meshVertex[w] === 0).map((w) => uv.uvIndex[w]);
  };
  /** n triangles around vertex 0 (ring 1..n, closed fan); `uvAt0[i]` is triangle i's uv index at 0, ring vertex k has uv 10 + k. */
  const fan = (uvAt0: number[]) => {
    const n = uvAt0.length;
    const positions = [0, 0, 0];
    for (let k = 0; k < n; k++) positions.push(Math.cos((2 * Math.PI * k) / n), Math.sin((2 * Math.PI * k) / n), 0);
    const faces = uvAt0.map((_, i) => [0, 1 + i, 1 + ((i + 1) % n)]);
    const faceUVs = faces.flatMap((f, i) => f.map((v) => (v === 0 ? uvAt0[i]! : 10 + v)));
    return makeCage(positions, faces, { uvs: new Float64Array(2 * (11 + n)), faceUVs: Uint32Array.from(faceUVs) });
  };
  it('five values around a vertex: five siblings (a lookup that finds nothing makes a new one each time)', () => {
    expect(valuesAt0(fan([0, 1, 2, 3, 4]))).toEqual([0, 1, 2, 3, 4]);
  });
  it('a b c b around a vertex: from three values on the lookup is complete, b is one sibling in two fans', () => {
    expect(valuesAt0(fan([0, 1, 2, 1])).sort()).toEqual([0, 1, 2]);
  });
  it('a b a b at a non-manifold vertex (two fans of two quads): the complete lookup, two siblings', () => {
    // Fan 1: quads 0 and 1 over edge 0–3; fan 2: quads 2 and 3 over edge 0–8, on the other side.
    const cage = makeCage(
      [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0, -1, 0, 0, 0, -1, 0.5, 1, -1, 0.5, 1, 0, 0.5, 1, 1, 0.5, 0, 1, 0.5],
      [
        [0, 1, 2, 3],
        [0, 3, 4, 5],
        [0, 6, 7, 8],
        [0, 8, 9, 10],
      ],
      {
        uvs: new Float64Array(2 * 20),
        faceUVs: Uint32Array.from([0, 11, 12, 13, 1, 13, 14, 15, 0, 16, 17, 18, 1, 18, 19, 10]),
      },
    );
    expect(valuesAt0(cage)).toEqual([0, 1]);
  });
});
