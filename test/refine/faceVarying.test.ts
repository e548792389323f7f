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
    expect([nan.kind, nan.detail, nan.location]).toEqual(['geometry', 'texture coordinate 1 is not finite', {}]);
    const none = thrown(() => buildUVCage(c, { file: 'e.obj' }));
    expect([none.kind, none.location]).toEqual(['topology', { file: 'e.obj' }]);
    expect(none.detail).toBe('the cage has no texture coordinates (vt with per-corner indices)');
    const short = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: new Uint32Array(2) }));
    expect(short.detail).toBe('2 texture indices for 3 face corners; every corner needs one');
    const range = thrown(() => buildUVCage({ ...c, uvs: new Float64Array(2), faceUVs: Uint32Array.from([0, 1, 0]) }));
    expect([range.detail, range.location]).toEqual(['texture index 1 is out of range (the cage has 1 texture coordinates)', { face: 0 }]);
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
