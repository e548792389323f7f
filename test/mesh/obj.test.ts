import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { thrown } from '../helpers.js';

const MESHES = fileURLToPath(new URL('../../../shared/meshes/', import.meta.url));
const SHAPE_DIRS = ['opensubdiv', 'models'].map((d) => join(MESHES, d));

function objFiles(dir: string): string[] {
  if (!existsSync(dir)) return [];
  return readdirSync(dir)
    .filter((f) => f.endsWith('.obj'))
    .sort();
}

function readShape(dir: string, name: string): string {
  return readFileSync(join(MESHES, dir, name), 'utf8');
}

function cage(text: string): Cage {
  return parseObj(text).cage;
}

/** Faces as plain arrays of 0-based indices. */
function faces(c: Cage, indices: Uint32Array = c.faceVertices): number[][] {
  const out: number[][] = [];
  for (let f = 0; f + 1 < c.faceOffsets.length; f++) {
    out.push(Array.from(indices.subarray(c.faceOffsets[f]!, c.faceOffsets[f + 1]!)));
  }
  return out;
}

const V4 = 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n';
const VT4 = 'vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n';
const VN1 = 'vn 0 0 1\n';

// ---------------------------------------------------------------------------------------

describe('parseObj: geometry', () => {
  it('reads positions exactly as float64 and faces 0-based', () => {
    const c = cage('v 0.1 -2.5e-3 1e21\nv 1 2 3\nv 0.30000000000000004 -0 4\nf 1 2 3\n');
    expect(Array.from(c.positions)).toEqual([0.1, -2.5e-3, 1e21, 1, 2, 3, 0.30000000000000004, -0, 4]);
    expect(Object.is(c.positions[7], -0)).toBe(true);
    expect(faces(c)).toEqual([[0, 1, 2]]);
    expect(Array.from(c.faceOffsets)).toEqual([0, 3]);
    expect(c.uvs).toBeUndefined();
    expect(c.faceUVs).toBeUndefined();
  });

  it('parses numbers like Number() does, digits beyond the fast path included', () => {
    const values = [
      '0',
      '-0.0',
      '+1.5',
      '.5',
      '5.',
      '1e5',
      '1E-5',
      '1.5e+3',
      '123456789012345678901234',
      '0.1234567890123456789',
      '-9007199254740993',
      '4.9e-324',
      '1.7976931348623157e308',
      '2.2250738585072014e-308',
      '0.000001',
      '1e-7',
      '0.999999999999999944488848768742172978818416595458984375',
    ];
    const text = values.map((x) => `v ${x} 0 0`).join('\n');
    const c = cage(text);
    values.forEach((x, i) => expect(Object.is(c.positions[3 * i], Number(x))).toBe(true));
  });

  it('ignores w and vertex colours', () => {
    const c = cage('v 1 2 3 0.5\nv 4 5 6 1 0 0\nv 7 8 9 1 0 0 1\nf 1 2 3');
    expect(Array.from(c.positions)).toEqual([1, 2, 3, 4, 5, 6, 7, 8, 9]);
  });

  it('reads vt with 1, 2 or 3 values (v defaults to 0)', () => {
    const c = cage(`${V4}vt 0.25\nvt 0.5 0.75\nvt 1 1 1\nf 1/1 2/2 3/3\n`);
    expect(Array.from(c.uvs!)).toEqual([0.25, 0, 0.5, 0.75, 1, 1]);
  });

  it('accepts every corner form', () => {
    const plain = cage(`${V4}f 1 2 3 4\n`);
    const withUV = cage(`${V4 + VT4}f 1/4 2/3 3/2 4/1\n`);
    const withN = cage(`${V4 + VN1}f 1//1 2//1 3//1 4//1\n`);
    const full = cage(`${V4 + VT4 + VN1}f 1/4/1 2/3/1 3/2/1 4/1/1\n`);
    for (const c of [plain, withUV, withN, full]) expect(faces(c)).toEqual([[0, 1, 2, 3]]);
    expect(plain.faceUVs).toBeUndefined();
    expect(withN.faceUVs).toBeUndefined();
    expect(Array.from(withUV.faceUVs!)).toEqual([3, 2, 1, 0]);
    expect(Array.from(full.faceUVs!)).toEqual([3, 2, 1, 0]);
    expect(Array.from(full.uvs!)).toEqual([0, 0, 1, 0, 1, 1, 0, 1]);
  });

  it('resolves negative indices against the elements defined so far', () => {
    const c = cage('v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf -3/-3 -2/-2 -1/-1\nv 0 1 0\nvt 0 1\nf 1/1 -2/-2 -1/-1\n');
    expect(faces(c)).toEqual([
      [0, 1, 2],
      [0, 2, 3],
    ]);
    expect(faces(c, c.faceUVs)).toEqual([
      [0, 1, 2],
      [0, 2, 3],
    ]);
  });

  it('accepts forward references', () => {
    const c = cage('f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n');
    expect(faces(c)).toEqual([[0, 1, 2]]);
  });

  it('reads n-gons of any size and mixed face sizes', () => {
    const n = 9;
    let text = '';
    for (let i = 0; i < n; i++) text += `v ${Math.cos(i)} ${Math.sin(i)} 0\n`;
    text += 'f 1 2 3\nf 1 2 3 4\nf 1 2 3 4 5\nf 1 2 3 4 5 6 7 8 9\n';
    const c = cage(text);
    expect(Array.from(c.faceOffsets)).toEqual([0, 3, 7, 12, 21]);
    expect(faces(c)[3]).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 8]);
  });

  it('keeps faces that repeat a vertex (OpenSubdiv accepts them)', () => {
    const c = cage(`${V4}f 1 2 1 3\nf 1 2 3\nf 3 2 1\nf 1 2 3\n`);
    expect(faces(c)[0]).toEqual([0, 1, 0, 2]);
    expect(c.faceOffsets.length).toBe(5);
  });

  it('handles CRLF, tabs, stray spaces, inline comments and a missing final newline', () => {
    const lf = '# c\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\nt crease 2/1/0 0 1 2\n';
    const crlf = lf.replace(/\n/g, '\r\n');
    const messy = '  # c\n\tv\t0 0 0  \nv 1 0 0 # comment\nv 0 1 0#x\n\nvt 0 0\nf 1/1\t2/1 3/1 # tri\n t crease 2/1/0 0 1 2';
    expect(cage(crlf)).toEqual(cage(lf));
    expect(cage(messy)).toEqual(cage(lf));
  });

  it('skips a byte order mark', () => {
    const r = parseObj('\ufeffv 1 2 3\nv 4 5 6\nv 7 8 9\nf 1 2 3\n');
    expect(r.cage.positions.length).toBe(9);
    expect(r.warnings).toEqual([]);
  });

  it('joins lines ending in a backslash', () => {
    const c = cage('v 0 0 \\\n 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 \\\r\n3 \\\n 4\nt crease 2/1/0 \\\n0 1 3\n');
    expect(Array.from(c.positions)).toEqual([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
    expect(faces(c)).toEqual([[0, 1, 2, 3]]);
    expect(Array.from(c.creaseVertices)).toEqual([0, 1]);
  });

  it('does not continue comment lines that end in a backslash', () => {
    const c = cage('# a comment \\\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n');
    expect(c.positions.length).toBe(9);
  });

  it('counts lines across continuations for later errors', () => {
    const e = thrown(() => parseObj('v 0 0 \\\n0\nv 1 \\\n0 \\\n 0\nv x 0 0\n', { file: 'c.obj' }));
    expect(e.message).toBe("c.obj:6: expected a number, got 'x' in 'v x y z [w]'");
    const e2 = thrown(() => parseObj('v 0 0 0\nf 1 \\\n 2\n', { file: 'c.obj' }));
    expect(e2.location).toEqual({ file: 'c.obj', line: 2 });
  });

  it('returns an empty cage for empty input', () => {
    const c = cage('');
    expect(c.positions.length).toBe(0);
    expect(Array.from(c.faceOffsets)).toEqual([0]);
    expect(c.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' });
  });
});

// ---------------------------------------------------------------------------------------

describe('parseObj: UVs', () => {
  it('drops UVs with one warning when only some faces have texture indices', () => {
    const r = parseObj(`${V4 + VT4}f 1/1 2/2 3/3\nf 1 3 4\nf 2 3 4\nf 1/1 3/3 4/4\n`);
    expect(r.cage.uvs).toBeUndefined();
    expect(r.cage.faceUVs).toBeUndefined();
    expect(faces(r.cage)).toEqual([
      [0, 1, 2],
      [0, 2, 3],
      [1, 2, 3],
      [0, 2, 3],
    ]);
    expect(r.warnings).toEqual([
      { line: 10, message: 'face without texture indices while 2 of 4 faces have them: texture coordinates dropped' },
    ]);
  });

  it('keeps vt values when no face references them', () => {
    const c = cage(`${V4 + VT4}f 1 2 3 4\n`);
    expect(Array.from(c.uvs!)).toEqual([0, 0, 1, 0, 1, 1, 0, 1]);
    expect(c.faceUVs).toBeUndefined();
  });
});

// ---------------------------------------------------------------------------------------

describe('parseObj: OpenSubdiv tags', () => {
  const base = 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 4\nf 2 5 6 3\n';

  it('defaults to OpenSubdiv regression options', () => {
    const r = parseObj(base);
    expect(r.cage.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' });
    expect(r.faceVaryingInterpolation).toBeUndefined();
    expect(r.cage.creaseVertices.length + r.cage.cornerVertices.length + r.cage.holes.length).toBe(0);
    expect(r.warnings).toEqual([]);
  });

  it('reads crease tags: one sharpness for all pairs, one per pair, float32, clamped at 0', () => {
    const c = cage(`${base}t crease 4/1/0 0 1 1 2 2.5\nt crease 6/3/0 2 3 3 0 1 4 0.1 -1 10\n`);
    expect(Array.from(c.creaseVertices)).toEqual([0, 1, 1, 2, 2, 3, 3, 0, 1, 4]);
    expect(c.creaseSharpness).toBeInstanceOf(Float32Array);
    expect(Array.from(c.creaseSharpness)).toEqual([2.5, 2.5, Math.fround(0.1), 0, 10]);
  });

  it('reads corner tags: one sharpness for all or one each', () => {
    const c = cage(`${base}t corner 2/1/0 0 4 3\nt corner 2/2/0 1 5 0.7 -2\n`);
    expect(Array.from(c.cornerVertices)).toEqual([0, 4, 1, 5]);
    expect(Array.from(c.cornerSharpness)).toEqual([3, 3, Math.fround(0.7), 0]);
  });

  it('reads hole tags (0-based face indices, accumulated)', () => {
    const c = cage(`${base}t hole 1/0/0 1\nt hole 2/0/0 0 1\n`);
    expect(Array.from(c.holes)).toEqual([1, 0, 1]);
  });

  it.each([
    [0, 'none'],
    [1, 'edge-and-corner'],
    [2, 'edge-only'],
  ] as const)('reads interpolateboundary %i as %s', (k, boundary) => {
    expect(cage(`${base}t interpolateboundary 1/0/0 ${k}\n`).options.boundary).toBe(boundary);
  });

  it('reads creasemethod and smoothtriangles', () => {
    expect(cage(`${base}t creasemethod 0/0/1 chaikin\n`).options.creasing).toBe('chaikin');
    expect(cage(`${base}t creasemethod 0/0/1 normal\n`).options.creasing).toBe('uniform');
    expect(cage(`${base}t smoothtriangles 0/0/1 smooth\n`).options.triangles).toBe('smooth');
    expect(cage(`${base}t smoothtriangles 0/0/1 catmark\n`).options.triangles).toBe('catmark');
  });

  it('lets a repeated option tag override the earlier one', () => {
    const c = cage(`${base}t interpolateboundary 1/0/0 0\nt interpolateboundary 1/0/0 1\n`);
    expect(c.options.boundary).toBe('edge-and-corner');
  });

  it('returns facevaryinginterpolateboundary without a warning', () => {
    for (let k = 0; k <= 5; k++) {
      const r = parseObj(`${base}t facevaryinginterpolateboundary 1/0/0 ${k}\n`);
      expect(r.faceVaryingInterpolation).toBe(k);
      expect(r.warnings).toEqual([]);
    }
  });

  it('accepts tags before the vertices and faces they name', () => {
    const c = cage(`t crease 2/1/0 0 1 1\nt hole 1/0/0 1\n${base}`);
    expect(Array.from(c.creaseVertices)).toEqual([0, 1]);
    expect(Array.from(c.holes)).toEqual([1]);
  });
});

// ---------------------------------------------------------------------------------------

describe('parseObj: warnings', () => {
  it('ignores vn, s, g, o, usemtl, mtllib and comments silently', () => {
    const r = parseObj(`# hi\nmtllib a.mtl\no thing\ng group\nusemtl red\ns 1\ns off\n${V4}${VN1}f 1//1 2//1 3//1\n`);
    expect(r.warnings).toEqual([]);
    expect(r.cage.faceOffsets.length).toBe(2);
  });

  it('reports each unknown statement once, with its first line and count', () => {
    const r = parseObj(`${V4}l 1 2\nvp 0.5\nl 2 3\ncstype bspline\nl 3 4\nf 1 2 3\n`);
    expect(r.warnings).toEqual([
      { line: 5, message: "unsupported 'l' statement ignored (3 times)" },
      { line: 6, message: "unsupported 'vp' statement ignored" },
      { line: 8, message: "unsupported 'cstype' statement ignored" },
    ]);
    expect(faces(r.cage)).toEqual([[0, 1, 2]]);
  });

  it('reports hierarchical edit tags and unknown tags once per name', () => {
    const r = parseObj(
      V4 +
        'f 1 2 3 4\n' +
        't vertexedit 1/1/3 0 1 add P value\n' +
        't faceedit 1/0/1 0 hole\n' +
        't vertexedit 1/1/3 0 1 add P value\n' +
        't edgeedit 1/1/3 0 1 set P sharpness\n' +
        't facevaryingpropagatecorners 1/0/0 1\n',
    );
    expect(r.warnings).toEqual([
      { line: 6, message: "hierarchical edit tag 'vertexedit' ignored (Hbr only; OpenSubdiv's Far ignores it) (2 times)" },
      { line: 7, message: "hierarchical edit tag 'faceedit' ignored (Hbr only; OpenSubdiv's Far ignores it)" },
      { line: 9, message: "hierarchical edit tag 'edgeedit' ignored (Hbr only; OpenSubdiv's Far ignores it)" },
      { line: 10, message: "unknown tag 'facevaryingpropagatecorners' ignored" },
    ]);
  });
});

// ---------------------------------------------------------------------------------------

describe('parseObj: errors name the file and line', () => {
  const cases: [string, string, 'parse' | 'geometry', string][] = [
    // geometry statements
    ['bad number', `${V4}v 1 2 abc\n`, 'parse', "m.obj:5: expected a number, got 'abc' in 'v x y z [w]'"],
    ['hex is not a number', 'v 0x10 0 0\n', 'parse', "m.obj:1: expected a number, got '0x10' in 'v x y z [w]'"],
    ['number with junk', 'v 1.5.2 0 0\n', 'parse', "m.obj:1: expected a number, got '1.5.2' in 'v x y z [w]'"],
    ['exponent without digits', 'v 1e 0 0\n', 'parse', "m.obj:1: expected a number, got '1e' in 'v x y z [w]'"],
    ['too few coordinates', 'v 1 2\n', 'parse', "m.obj:1: expected 3 coordinates in 'v x y z [w]', found 2"],
    ['too many coordinates', 'v 1 2 3 4 5 6 7 8\n', 'parse', "m.obj:1: too many values in 'v x y z [w]'"],
    ['NaN coordinate', `${V4}v nan 0 0\n`, 'geometry', "m.obj:5: coordinate 'nan' is not a finite number"],
    ['infinite coordinate', 'v 0 -inf 0\n', 'geometry', "m.obj:1: coordinate '-inf' is not a finite number"],
    ['overflowing coordinate', 'v 0 0 1e999\n', 'geometry', "m.obj:1: coordinate '1e999' is not a finite number"],
    ['NaN texture coordinate', 'vt NaN 0\n', 'geometry', "m.obj:1: coordinate 'NaN' is not a finite number"],
    ['empty vt', 'vt\n', 'parse', "m.obj:1: expected at least 1 coordinate in 'vt u [v [w]]', found none"],
    ['bad vt', 'vt 0 q\n', 'parse', "m.obj:1: expected a number, got 'q' in 'vt u [v [w]]'"],
    // faces
    ['face with 2 corners', `${V4}f 1 2\n`, 'parse', 'm.obj:5: face has 2 corners; a face needs at least 3'],
    ['empty face', `${V4}f\n`, 'parse', 'm.obj:5: face has 0 corners; a face needs at least 3'],
    ['index 0', `${V4}f 1 0 2\n`, 'parse', 'm.obj:5: vertex index 0 is invalid (OBJ indices start at 1)'],
    ['texture index 0', `${V4 + VT4}f 1/1 2/0 3/1\n`, 'parse', 'm.obj:9: texture index 0 is invalid (OBJ indices start at 1)'],
    [
      'index out of range',
      'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\n\nf 1 2 3 4\nf 5 6 7 9\nf 1 2 10\n',
      'parse',
      'm.obj:12: face index 9 is out of range (the file has 8 vertices)',
    ],
    [
      'relative index before the first vertex',
      'v 0 0 0\nv 1 0 0\nf -1 -2 -3\n',
      'parse',
      'm.obj:3: relative vertex index -3 reaches before the first element (2 defined so far)',
    ],
    ['huge index', `${V4}f 1 2 99999999999\n`, 'parse', 'm.obj:5: vertex index 99999999999 is out of range'],
    [
      'texture index out of range',
      `${V4}vt 0 0\nf 1/1 2/1 3/2\n`,
      'parse',
      'm.obj:6: texture index 2 is out of range (the file has 1 texture coordinate)',
    ],
    [
      'normal index out of range',
      `${V4 + VN1}f 1//1 2//1 3//4\n`,
      'parse',
      'm.obj:6: normal index 4 is out of range (the file has 1 normal)',
    ],
    ['corner with trailing slash', `${V4}f 1/ 2 3\n`, 'parse', "m.obj:5: malformed face corner '1/' (expected v, v/vt, v//vn or v/vt/vn)"],
    ['corner with empty normal', `${V4}f 1// 2 3\n`, 'parse', "m.obj:5: malformed face corner '1//' (expected v, v/vt, v//vn or v/vt/vn)"],
    [
      'corner with 4 parts',
      `${V4 + VT4 + VN1}f 1/1/1/1 2 3\n`,
      'parse',
      "m.obj:10: malformed face corner '1/1/1/1' (expected v, v/vt, v//vn or v/vt/vn)",
    ],
    ['corner not a number', `${V4}f 1 two 3\n`, 'parse', "m.obj:5: malformed face corner 'two' (expected v, v/vt, v//vn or v/vt/vn)"],
    ['corner with junk', `${V4}f 1 2x 3\n`, 'parse', "m.obj:5: malformed face corner '2x' (expected v, v/vt, v//vn or v/vt/vn)"],
    [
      'texture indices on some corners',
      `${V4 + VT4}f 1/1 2 3/3\n`,
      'parse',
      'm.obj:9: face has texture indices on 2 of its 3 corners; give them on all corners or none',
    ],
    // tags
    ['tag without name', 't\n', 'parse', "m.obj:1: expected 't NAME nints/nfloats/nstrings values...'"],
    ['tag without counts', 't crease\n', 'parse', "m.obj:1: tag 'crease': expected counts 'nints/nfloats/nstrings' after the name, got ''"],
    [
      'tag with bad counts',
      't crease 2/1 0 1 2\n',
      'parse',
      "m.obj:1: tag 'crease': expected counts 'nints/nfloats/nstrings' after the name, got '2/1'",
    ],
    ['too few tag values', `${V4}t crease 2/1/0 0 1\n`, 'parse', "m.obj:5: tag 'crease': counts 2/1/0 announce 3 values, found 2"],
    ['too many tag values', `${V4}t crease 2/1/0 0 1 2 3\n`, 'parse', "m.obj:5: tag 'crease': counts 2/1/0 announce 3 values, found 4"],
    ['non-integer tag index', `${V4}t crease 2/1/0 0 1.5 2\n`, 'parse', "m.obj:5: tag 'crease': expected an integer, got '1.5'"],
    ['non-numeric sharpness', `${V4}t crease 2/1/0 0 1 sharp\n`, 'parse', "m.obj:5: tag 'crease': expected a finite number, got 'sharp'"],
    ['infinite sharpness', `${V4}t corner 1/1/0 0 inf\n`, 'parse', "m.obj:5: tag 'corner': expected a finite number, got 'inf'"],
    [
      'odd crease index count',
      `${V4}t crease 3/1/0 0 1 2 5\n`,
      'parse',
      "m.obj:5: tag 'crease': expected pairs of vertex indices, got 3 indices (odd)",
    ],
    [
      'crease sharpness count',
      `${V4}t crease 6/2/0 0 1 1 2 2 3 1 2\n`,
      'parse',
      "m.obj:5: tag 'crease': expected 1 sharpness or one per edge (3), got 2",
    ],
    [
      'crease with strings',
      `${V4}t crease 2/1/1 0 1 2 x\n`,
      'parse',
      "m.obj:5: tag 'crease': unexpected value counts, expected 't crease 2n/(1 or n)/0 v0 v1 ... sharpness...'",
    ],
    [
      'corner sharpness count',
      `${V4}t corner 3/2/0 0 1 2 1 2\n`,
      'parse',
      "m.obj:5: tag 'corner': expected 1 sharpness or one per vertex (3), got 2",
    ],
    [
      'crease vertex out of range',
      `${V4}f 1 2 3 4\nt crease 2/1/0 3 4 1\n`,
      'parse',
      "m.obj:6: tag 'crease': vertex index 4 is out of range (the file has 4 vertices; tag indices are 0-based)",
    ],
    [
      'negative crease vertex',
      `${V4}f 1 2 3 4\nt crease 2/1/0 -1 0 1\n`,
      'parse',
      "m.obj:6: tag 'crease': vertex index -1 is out of range (tag indices are 0-based)",
    ],
    [
      'hole face out of range',
      `${V4}f 1 2 3 4\nt hole 2/0/0 0 1\n`,
      'parse',
      "m.obj:6: tag 'hole': face index 1 is out of range (the file has 1 face; tag indices are 0-based)",
    ],
    [
      'hole with floats',
      `${V4}f 1 2 3 4\nt hole 1/1/0 0 1\n`,
      'parse',
      "m.obj:6: tag 'hole': unexpected value counts, expected 't hole n/0/0 face...'",
    ],
    [
      'interpolateboundary value',
      't interpolateboundary 1/0/0 3\n',
      'parse',
      "m.obj:1: tag 'interpolateboundary': value 3 is invalid, expected 0 (none), 1 (edge-and-corner) or 2 (edge-only)",
    ],
    [
      'interpolateboundary counts',
      't interpolateboundary 2/0/0 1 1\n',
      'parse',
      "m.obj:1: tag 'interpolateboundary': expected 't interpolateboundary 1/0/0 K'",
    ],
    [
      'facevaryinginterpolateboundary value',
      't facevaryinginterpolateboundary 1/0/0 6\n',
      'parse',
      "m.obj:1: tag 'facevaryinginterpolateboundary': value 6 is invalid, expected an integer from 0 to 5",
    ],
    [
      'creasemethod value',
      't creasemethod 0/0/1 sharp\n',
      'parse',
      "m.obj:1: tag 'creasemethod': value 'sharp' is invalid, expected normal or chaikin",
    ],
    [
      'creasemethod counts',
      't creasemethod 1/0/0 1\n',
      'parse',
      "m.obj:1: tag 'creasemethod': expected 't creasemethod 0/0/1 normal or chaikin'",
    ],
    [
      'smoothtriangles value',
      't smoothtriangles 0/0/1 loop\n',
      'parse',
      "m.obj:1: tag 'smoothtriangles': value 'loop' is invalid, expected catmark or smooth",
    ],
    ['malformed unknown tag', 't mytag 1/0/0\n', 'parse', "m.obj:1: tag 'mytag': counts 1/0/0 announce 1 values, found 0"],
    // CRLF does not shift line numbers
    ['error after CRLF lines', 'v 0 0 0\r\nv 1 0 0\r\n\r\nv 1 x 0\r\n', 'parse', "m.obj:4: expected a number, got 'x' in 'v x y z [w]'"],
  ];

  it.each(cases)('%s', (_name, text, kind, message) => {
    const e = thrown(() => parseObj(text, { file: 'm.obj' }));
    expect(e.kind).toBe(kind);
    expect(e.message).toBe(message);
    expect(e.location.file).toBe('m.obj');
    expect(e.location.line).toBe(Number(message.split(':')[1]));
    expect(e.message).not.toContain('\n');
  });

  it('says "line N" without a file name', () => {
    const e = thrown(() => parseObj('v 0 0 0\nf 1 2\n'));
    expect(e.message).toBe('line 2: face has 2 corners; a face needs at least 3');
    expect(e.location).toEqual({ line: 2 });
    expect(e.detail).toBe('face has 2 corners; a face needs at least 3');
  });

  it('reports the first face that is out of range, not the largest index', () => {
    const e = thrown(() => parseObj(`${V4}f 1 2 5\nf 1 2 9\nv 0 0 1\nf 1 2 6\n`, { file: 'm.obj' }));
    expect(e.message).toBe('m.obj:6: face index 9 is out of range (the file has 5 vertices)');
  });
});

// ---------------------------------------------------------------------------------------

describe('writeObj', () => {
  it('writes positions, faces and tags in OpenSubdiv syntax', () => {
    const c = makeCage(
      [0, 0, 0, 1, 0, 0, 1, 1, 0, 0.1, 1, -0],
      [
        [0, 1, 2, 3],
        [0, 2, 1],
      ],
      {
        creaseVertices: Uint32Array.of(0, 1, 1, 2),
        creaseSharpness: Float32Array.of(0.1, 10),
        cornerVertices: Uint32Array.of(3),
        cornerSharpness: Float32Array.of(2.5),
        holes: Uint32Array.of(1),
        options: { boundary: 'edge-and-corner', creasing: 'chaikin', triangles: 'smooth' },
      },
    );
    expect(writeObj(c, { header: 'made by a test\n\nsecond line' })).toBe(
      [
        '# made by a test',
        '#',
        '# second line',
        'v 0 0 0',
        'v 1 0 0',
        'v 1 1 0',
        'v 0.1 1 -0',
        'f 1 2 3 4',
        'f 1 3 2',
        't crease 2/1/0 0 1 0.1',
        't crease 2/1/0 1 2 10',
        't corner 1/1/0 3 2.5',
        't hole 1/0/0 1',
        't interpolateboundary 1/0/0 1',
        't creasemethod 0/0/1 chaikin',
        't smoothtriangles 0/0/1 smooth',
        '',
      ].join('\n'),
    );
  });

  it('writes no option tags for the defaults, interpolateboundary 0 for none', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    expect(writeObj(c)).toBe('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n');
    c.options.boundary = 'none';
    expect(writeObj(c)).toContain('\nt interpolateboundary 1/0/0 0\n');
  });

  it('writes uvs, normals and the matching corner forms', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]], {
      uvs: Float64Array.of(0, 0, 1, 0, 0.5, 1),
      faceUVs: Uint32Array.of(2, 1, 0),
    });
    const normals = Float64Array.of(0, 0, 1, 0, 0, 1, 0, 0, 1);
    expect(writeObj(c)).toBe('v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0.5 1\nf 1/3 2/2 3/1\n');
    expect(writeObj(c, { normals })).toContain('vn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1/3/1 2/2/2 3/1/3\n');
    const plain = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    expect(writeObj(plain, { normals })).toContain('f 1//1 2//2 3//3\n');
    expect(cage(writeObj(c, { normals }))).toEqual(c);
  });

  it('rounds to a precision when asked', () => {
    const c = makeCage([Math.PI, -1 / 3, 123456.789], [], {});
    expect(writeObj(c, { precision: 4 })).toBe('v 3.142 -0.3333 123500\n');
  });

  it('writes facevaryinginterpolateboundary when given', () => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    const r = parseObj(writeObj(c, { faceVaryingInterpolation: 1 }));
    expect(r.faceVaryingInterpolation).toBe(1);
  });

  it('rejects non-finite positions and bad options', () => {
    const bad = makeCage([0, 0, 0, NaN, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    const e = thrown(() => writeObj(bad));
    expect(e.kind).toBe('geometry');
    expect(e.location).toEqual({ vertex: 1 });
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]]);
    expect(thrown(() => writeObj(c, { precision: 0 })).kind).toBe('option');
    expect(thrown(() => writeObj(c, { precision: 2.5 })).kind).toBe('option');
    expect(thrown(() => writeObj(c, { normals: new Float64Array(3) })).kind).toBe('option');
    expect(thrown(() => writeObj(c, { faceVaryingInterpolation: 6 })).kind).toBe('option');
  });
});

// ---------------------------------------------------------------------------------------

/** Deterministic pseudo-random doubles covering many magnitudes and signs. */
function randomDoubles(n: number, seed: number): number[] {
  let s = seed >>> 0;
  const next = () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0), s / 2 ** 32);
  const out: number[] = [];
  for (let i = 0; i < n; i++) {
    const mag = 10 ** Math.floor(next() * 40 - 20);
    out.push((next() - 0.5) * mag + next() * 2 ** -30);
  }
  return out;
}

function roundTrip(c: Cage): Cage {
  return parseObj(writeObj(c)).cage;
}

describe('round trip', () => {
  it('keeps a cube with every kind of tag', () => {
    const c = makeCage(
      randomDoubles(24, 1),
      [
        [0, 1, 3, 2],
        [2, 3, 5, 4],
        [4, 5, 7, 6],
        [6, 7, 1, 0],
        [1, 7, 5, 3],
        [6, 0, 2, 4],
      ],
      {
        creaseVertices: Uint32Array.of(0, 1, 1, 3, 3, 2),
        creaseSharpness: Float32Array.of(0.1, 3.3333, 1e-7),
        cornerVertices: Uint32Array.of(0, 5),
        cornerSharpness: Float32Array.of(10, Math.PI),
        holes: Uint32Array.of(2, 4),
        options: { boundary: 'none', creasing: 'chaikin', triangles: 'smooth' },
      },
    );
    expect(roundTrip(c)).toEqual(c);
  });

  it.each(['none', 'edge-and-corner', 'edge-only'] as const)('keeps boundary %s', (boundary) => {
    const c = makeCage([0, 0, 0, 1, 0, 0, 0, 1, 0], [[0, 1, 2]], { options: { boundary } });
    expect(roundTrip(c).options).toEqual(c.options);
  });

  it('keeps random doubles bit for bit, -0 included', () => {
    const xs = randomDoubles(3000, 7);
    xs.push(-0, 0, Number.MIN_VALUE, Number.MAX_VALUE, -Number.EPSILON, 1e21, 1e-7, 5e-324);
    while (xs.length % 3) xs.push(1);
    const n = xs.length / 3;
    const fs: number[][] = [];
    for (let i = 0; i + 2 < n; i += 3) fs.push([i, i + 1, i + 2]);
    const c = makeCage(xs, fs, { uvs: Float64Array.from(randomDoubles(2 * n, 9)), faceUVs: Uint32Array.from(fs.flat()) });
    const back = roundTrip(c);
    expect(back).toEqual(c);
    for (let i = 0; i < xs.length; i++) expect(Object.is(back.positions[i], c.positions[i])).toBe(true);
  });

  it('keeps n-gons and uvs', () => {
    const n = 12;
    const pos: number[] = [];
    for (let i = 0; i < n; i++) pos.push(Math.cos((2 * Math.PI * i) / n), Math.sin((2 * Math.PI * i) / n), 0);
    pos.push(0, 0, 1);
    const ring = Array.from({ length: n }, (_, i) => i);
    const fans = ring.map((i) => [i, (i + 1) % n, n]);
    const c = makeCage(pos, [ring.slice().reverse(), ...fans], {
      uvs: Float64Array.from(pos.filter((_, i) => i % 3 !== 2)),
      faceUVs: Uint32Array.from([ring.slice().reverse(), ...fans].flat()),
    });
    expect(roundTrip(c)).toEqual(c);
  });

  it('stays close with a precision', () => {
    const c = makeCage(randomDoubles(30, 3), [[0, 1, 2]]);
    const back = parseObj(writeObj(c, { precision: 9 })).cage;
    back.positions.forEach((x, i) => expect(x).toBeCloseTo(c.positions[i]!, 8 - Math.log10(Math.abs(c.positions[i]!) + 1e-300)));
  });
});

// ---------------------------------------------------------------------------------------

/** Rows of the Markdown tables documenting the shapes, keyed by file name without `.obj`. */
function documentedStats(): Map<string, string[]> {
  const rows = new Map<string, string[]>();
  const docs = [join(MESHES, 'opensubdiv', 'MANIFEST.md'), join(MESHES, 'models', 'SOURCES.md')];
  for (const doc of docs) {
    if (!existsSync(doc)) continue;
    for (const line of readFileSync(doc, 'utf8').split('\n')) {
      if (!line.startsWith('| ')) continue;
      const cells = line
        .split('|')
        .slice(1, -1)
        .map((s) => s.trim());
      const name = cells[0]!.replace(/`/g, '').replace(/\.obj$/, '');
      if (/^\d+$/.test(cells[1] ?? '')) rows.set(name, cells);
    }
  }
  return rows;
}

describe('shared meshes', () => {
  const files = SHAPE_DIRS.flatMap((dir) => objFiles(dir).map((f) => [dir.split(/[\\/]/).pop()!, f] as const));
  const stats = documentedStats();

  it('finds the shared shapes', () => {
    expect(files.length).toBeGreaterThanOrEqual(80);
  });

  it.each(files)('%s/%s reads and round-trips', (dir, file) => {
    const text = readShape(dir, file);
    const r = parseObj(text, { file });
    const c = r.cage;
    expect(c.faceOffsets.length).toBeGreaterThan(1);
    // Only the hierarchical-edit shapes have something to warn about.
    for (const w of r.warnings) expect(w.message).toMatch(/^hierarchical edit tag/);
    const written = writeObj(c);
    const back = parseObj(written, { file: 'rewritten.obj' });
    expect(back.cage).toEqual(c);
    expect(back.warnings).toEqual([]);
    expect(writeObj(back.cage)).toBe(written);

    // Documented counts (MANIFEST.md / SOURCES.md, measured on the same files).
    const row = stats.get(file.replace(/\.obj$/, ''));
    if (row) {
      expect(c.positions.length / 3).toBe(Number(row[1]));
      expect(c.faceOffsets.length - 1).toBe(Number(row[2]));
    }
  });

  it.each(files.filter(([d]) => d === 'opensubdiv'))('%s/%s matches the manifest tags and UVs', (dir, file) => {
    const row = stats.get(file.replace(/\.obj$/, ''));
    expect(row, `${file} has a row in MANIFEST.md`).toBeDefined();
    if (!row) return;
    const c = cage(readShape(dir, file));
    const count = (cell: string) => (cell === '–' ? 0 : Number(/^\d+/.exec(cell)![0]));
    expect(c.creaseSharpness.length).toBe(count(row[5]!));
    expect(c.cornerSharpness.length).toBe(count(row[6]!));
    expect(c.holes.length).toBe(count(row[7]!));
    const uv = row[10]!;
    if (uv === '–') expect(c.faceUVs).toBeUndefined();
    else expect(c.uvs!.length / 2).toBe(count(uv));
    const tags = row[9]!;
    expect(c.options.boundary).toBe(
      tags.includes('boundary=none') ? 'none' : tags.includes('boundary=edge-and-corner') ? 'edge-and-corner' : 'edge-only',
    );
    expect(c.options.creasing).toBe(tags.includes('creasemethod=chaikin') ? 'chaikin' : 'uniform');
    expect(c.options.triangles).toBe(tags.includes('smoothtriangles=smooth') ? 'smooth' : 'catmark');
  });

  const has = (dir: string, file: string) => existsSync(join(MESHES, dir, file));

  it.runIf(has('opensubdiv', 'catmark_cube.obj'))('catmark_cube: 8 vertices, 6 quads, 14 uvs', () => {
    const c = cage(readShape('opensubdiv', 'catmark_cube.obj'));
    expect(c.positions.length / 3).toBe(8);
    expect(c.faceOffsets.length - 1).toBe(6);
    expect(c.uvs!.length / 2).toBe(14);
    expect(faces(c)[0]).toEqual([0, 1, 3, 2]);
    // biome-ignore lint/suspicious/noApproximativeNumericConstant: the value the file spells out, not √2
    expect(Array.from(c.positions.subarray(0, 3))).toEqual([0, -1.414214, 1]);
  });

  it.runIf(has('models', 'bigguy.obj'))('bigguy: 1452 vertices, 1450 faces, 1754 uvs', () => {
    const c = cage(readShape('models', 'bigguy.obj'));
    expect(c.positions.length / 3).toBe(1452);
    expect(c.faceOffsets.length - 1).toBe(1450);
    expect(c.uvs!.length / 2).toBe(1754);
    expect(c.faceUVs!.length).toBe(1450 * 4);
  });

  it.runIf(has('models', 'armorguy.obj'))('armorguy: 10022 vertices, 8639 faces, 7101 crease edges', () => {
    const c = cage(readShape('models', 'armorguy.obj'));
    expect(c.positions.length / 3).toBe(10022);
    expect(c.faceOffsets.length - 1).toBe(8639);
    expect(c.creaseSharpness.length).toBe(7101);
    expect(c.uvs!.length / 2).toBe(12762);
    const hist = new Map<number, number>();
    for (const s of c.creaseSharpness) hist.set(s, (hist.get(s) ?? 0) + 1);
    expect(Object.fromEntries(hist)).toEqual({ 1: 54, 2: 253, 3: 5930, 4: 864 });
  });

  it.runIf(has('opensubdiv', 'catmark_square_hedit2.obj'))('catmark_square_hedit2 warns once per edit tag', () => {
    const r = parseObj(readShape('opensubdiv', 'catmark_square_hedit2.obj'));
    expect(r.warnings.map((w) => w.message.split("'")[1])).toEqual(['vertexedit', 'edgeedit']);
    expect(r.cage.options.boundary).toBe('edge-only');
  });

  it.runIf(has('opensubdiv', 'catmark_cubes_infsharp.obj'))('catmark_cubes_infsharp has face-varying interpolation 1', () => {
    expect(parseObj(readShape('opensubdiv', 'catmark_cubes_infsharp.obj')).faceVaryingInterpolation).toBe(1);
  });
});

// ---------------------------------------------------------------------------------------

describe('speed', () => {
  it('parses a 250k-vertex grid quickly (guards against accidental quadratic work)', () => {
    const n = 500;
    const parts: string[] = [];
    for (let j = 0; j < n; j++) {
      for (let i = 0; i < n; i++) parts.push(`v ${(i / n).toFixed(6)} ${(j / n).toFixed(6)} ${((i * j) % 7) / 7}\n`);
    }
    for (let j = 0; j + 1 < n; j++) {
      for (let i = 0; i + 1 < n; i++) {
        const a = j * n + i + 1;
        parts.push(`f ${a} ${a + 1} ${a + n + 1} ${a + n}\n`);
      }
    }
    const text = parts.join('');
    const t0 = performance.now();
    const c = cage(text);
    const ms = performance.now() - t0;
    expect(c.positions.length).toBe(3 * n * n);
    expect(c.faceOffsets.length - 1).toBe((n - 1) * (n - 1));
    expect(ms).toBeLessThan(5000);
  });
});
