/**
 * The USD text reader (src/mesh/usda.ts), the usdz root layer (src/mesh/usdz.ts) and the
 * format dispatch (src/mesh/formats.ts): the attribute mapping onto the cage, hierarchy and
 * --prim, time samples and --time, st interpolations, left-handed winding, and the located
 * errors for unsupported and malformed input.
 */
import { describe, expect, test } from 'vitest';
import { parseUsda } from '../../src/mesh/usda.js';
import { writeUsda } from '../../src/mesh/usdaWrite.js';
import { usdzRootLayer, writeUsdz } from '../../src/mesh/usdz.js';
import { readCage } from '../../src/mesh/formats.js';
import { cubeCage } from '../../src/mesh/builtin.js';
import { parseObj } from '../../src/mesh/obj.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { refinedCage } from '../../src/refine/output.js';
import { writeObj } from '../../src/mesh/obj.js';
import { thrown } from '../helpers.js';

const CUBE = `
        int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]
        int[] faceVertexIndices = [0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6, 6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4]
        point3f[] points = [(-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (-0.5, 0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, -0.5, -0.5), (0.5, -0.5, -0.5)]`;
const stage = (body: string, meta = '') => `#usda 1.0\n${meta}\ndef Mesh "Cube"\n{${CUBE}\n${body}\n}\n`;
const read = (text: string, opts = {}) => parseUsda(text, { file: 't.usda', ...opts });

describe('mapping', () => {
  test('USD defaults: edgeAndCorner, cornersPlus1, catmark, uniform creasing', () => {
    const r = read(stage(''));
    expect(r.cage.options).toEqual({ boundary: 'edge-and-corner', creasing: 'uniform', triangles: 'catmark' });
    expect(r.cage.faceVarying).toBeUndefined();
    expect(r.stage).toMatchObject({ upAxis: 'Y', upAxisAuthored: false, metersPerUnit: 0.01, metersPerUnitAuthored: false });
    expect(r.parts).toEqual([{ path: '/Cube', line: 3, firstVertex: 0, numVertices: 8, firstFace: 0, numFaces: 6, hasUVs: false }]);
  });
  test('options, creases (chains, per chain / per edge), corners, holes', () => {
    const r = read(
      stage(
        `
      uniform token interpolateBoundary = "edgeOnly"
      uniform token triangleSubdivisionRule = "smooth"
      uniform token faceVaryingLinearInterpolation = "boundaries"
      int[] creaseIndices = [0, 1, 3, 2, 4, 5]
      int[] creaseLengths = [4, 2]
      float[] creaseSharpnesses = [1, 2, 3, -1]
      int[] cornerIndices = [6, 7]
      float[] cornerSharpnesses = [10, 0.1]
      int[] holeIndices = [5]`,
        '(\n upAxis = "Z"\n metersPerUnit = 1\n)',
      ),
    );
    expect(r.cage.options).toEqual({ boundary: 'edge-only', creasing: 'uniform', triangles: 'smooth' });
    expect(Array.from(r.cage.creaseVertices)).toEqual([0, 1, 1, 3, 3, 2, 4, 5]);
    expect(Array.from(r.cage.creaseSharpness)).toEqual([1, 2, 3, 0]);
    expect(Array.from(r.cage.cornerVertices)).toEqual([6, 7]);
    expect(Array.from(r.cage.cornerSharpness)).toEqual([10, Math.fround(0.1)]);
    expect(Array.from(r.cage.holes)).toEqual([5]);
    expect(r.stage).toMatchObject({ upAxis: 'Z', metersPerUnit: 1 });
    const perChain = read(stage(`int[] creaseIndices = [0, 1, 3]\nint[] creaseLengths = [3]\nfloat[] creaseSharpnesses = [2.5]`));
    expect(Array.from(perChain.cage.creaseSharpness)).toEqual([2.5, 2.5]);
  });
  test('primvars:st faceVarying indexed / unindexed, vertex, uniform; plain st', () => {
    const idx = Array.from({ length: 24 }, (_, k) => k % 4).join(', ');
    const fv = read(
      stage(
        `texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1)] (\n interpolation = "faceVarying"\n)\nint[] primvars:st:indices = [${idx}]`,
      ),
    );
    expect(Array.from(fv.cage.faceUVs!)).toEqual(Array.from({ length: 24 }, (_, k) => k % 4));
    expect(Array.from(fv.cage.uvs!)).toEqual([0, 0, 1, 0, 1, 1, 0, 1]);
    const flat = Array.from({ length: 24 }, (_, k) => `(${k}, 0)`).join(', ');
    const un = read(stage(`float2[] primvars:st = [${flat}] (interpolation = "faceVarying")`));
    expect(Array.from(un.cage.faceUVs!)).toEqual(Array.from({ length: 24 }, (_, k) => k));
    const vert = read(stage(`texCoord2f[] st = [(0,0),(1,0),(0,1),(1,1),(0,2),(1,2),(0,3),(1,3)] (interpolation = "vertex")`));
    expect(vert.cage.faceUVs).toEqual(vert.cage.faceVertices);
    expect(vert.cage.faceVarying).toBe('none');
    const uni = read(stage(`texCoord2f[] primvars:st = [(0,0),(1,0),(0,1),(1,1),(0,2),(1,2)] (interpolation = "uniform")`));
    expect(Array.from(uni.cage.faceUVs!)).toEqual(Array.from({ length: 24 }, (_, k) => k >> 2));
    expect(uni.cage.faceVarying).toBe('all');
  });
  test('leftHanded: faces reversed keeping the first corner, st with them; the same surface as the right-handed cage', () => {
    const right = cubeCage();
    const rev = Array.from(right.faceVertices);
    for (let f = 0; f + 1 < right.faceOffsets.length; f++) {
      const o = right.faceOffsets[f]!,
        n = right.faceOffsets[f + 1]! - o;
      const face = rev.slice(o, o + n);
      for (let i = 1; i < n; i++) rev[o + i] = face[n - i]!;
    }
    const text = writeUsda({ ...right, faceVertices: Uint32Array.from(rev) }).replace(
      'def Mesh "Mesh"\n{\n',
      'def Mesh "Mesh"\n{\n    uniform token orientation = "leftHanded"\n',
    );
    const left = read(text).cage;
    expect(left.faceVertices).toEqual(right.faceVertices);
    expect(writeObj(refinedCage(refineUniform(left, 2), 2))).toBe(
      writeObj(refinedCage(refineUniform({ ...right, options: left.options }, 2), 2)),
    );
  });
  test('hierarchy, xformOps, several meshes, --prim, inactive and class prims skipped', () => {
    const text = `#usda 1.0
def Xform "World"
{
    double3 xformOp:translate = (10, 0, 0)
    float xformOp:rotateZ = 90
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:rotateZ"]
    def Mesh "A"
    {${CUBE}
    }
    def Xform "G"
    {
        def Mesh "B"
        {${CUBE}
            float3 xformOp:scale = (2, 2, 2)
            uniform token[] xformOpOrder = ["!resetXformStack!", "xformOp:scale"]
        }
    }
    def Mesh "Off" (
        active = false
    )
    {${CUBE}
    }
}
class Mesh "Template"
{${CUBE}
}
`;
    const r = read(text);
    expect(r.parts.map((p) => p.path)).toEqual(['/World/A', '/World/G/B']);
    expect(r.warnings.map((w) => w.message)).toEqual([expect.stringMatching(/\/World\/Off is inactive/)]);
    // A: rotate 90° about z, then translate: (0.5, -0.5, 0.5) -> (10.5, 0.5, 0.5).
    const p = r.cage.positions;
    expect([p[3], p[4], p[5]].map((x) => Math.round(x! * 1e12) / 1e12)).toEqual([10.5, 0.5, 0.5]);
    // B resets the stack: just scaled.
    expect(Array.from(p.subarray(27, 30))).toEqual([1, -1, 1]);
    expect(r.cage.faceVertices[24]).toBe(8);
    const b = read(text, { prim: '/World/G' });
    expect(b.parts.map((q) => q.path)).toEqual(['/World/G/B']);
    expect(thrown(() => read(text, { prim: '/World/Nope' })).message).toMatch(
      /no prim \/World\/Nope in the stage \(its meshes: \/World\/A, \/World\/G\/B\)/,
    );
  });
  test('a mirroring transform flips the winding (the surface faces outward)', () => {
    const r = read(
      `#usda 1.0\ndef Mesh "M"\n{${CUBE}\nfloat3 xformOp:scale = (-1, 1, 1)\nuniform token[] xformOpOrder = ["xformOp:scale"]\n}\n`,
    );
    expect(Array.from(r.cage.faceVertices.subarray(0, 4))).toEqual([0, 2, 3, 1]);
  });
  test('time samples: default, --time (linear, held at the ends), startTimeCode with a warning', () => {
    const pts = (s: number) => `[${[...Array(8)].map((_, i) => `(${s * (i % 2)}, ${(i >> 1) % 2}, ${i >> 2})`).join(', ')}]`;
    const text = `#usda 1.0\n(\n startTimeCode = 2\n)\ndef Mesh "M"\n{\nint[] faceVertexCounts = [4, 4, 4, 4, 4, 4]\nint[] faceVertexIndices = [0, 1, 3, 2, 2, 3, 7, 6, 6, 7, 5, 4, 4, 5, 1, 0, 1, 5, 7, 3, 4, 0, 2, 6]\npoint3f[] points.timeSamples = {\n 0: ${pts(1)},\n 4: ${pts(3)},\n}\n}\n`;
    const x1 = (t?: number) => read(text, t === undefined ? {} : { time: t }).cage.positions[3]!;
    expect([x1(-5), x1(0), x1(1), x1(4), x1(9)]).toEqual([1, 1, 1.5, 3, 3]);
    const d = read(text);
    expect(d.cage.positions[3]).toBe(2);
    expect(d.warnings[0]!.message).toMatch(/has time samples and no default value: read at time 2 \(the stage's startTimeCode\)/);
  });
  test('usdz: a stored zip whose first entry is the text root layer', () => {
    const layer = new TextEncoder().encode(stage(''));
    const z = writeUsdz([
      { name: 'root.usda', data: layer },
      { name: 'tex.png', data: new Uint8Array(10) },
    ]);
    expect(usdzRootLayer(z).name).toBe('root.usda');
    const r = readCage('pack.usdz', z);
    expect(r.parts.map((p) => p.path)).toEqual(['/Cube']);
    const crate = writeUsdz([{ name: 'root.usdc', data: new TextEncoder().encode('PXR-USDC\0\0\0\0') }]);
    expect(thrown(() => readCage('pack.usdz', crate)).message).toMatch(
      /root layer root\.usdc is binary USD.*usdcat pack\.usdz -o pack\.usda/,
    );
  });
  test('formats: OBJ by extension, usdc refused with the usdcat command, unknown extensions', () => {
    const obj = new TextEncoder().encode('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n');
    expect(readCage('a.obj', obj).parts[0]!.path).toBe('a.obj');
    expect(thrown(() => readCage('a.obj', obj, { time: 1 })).message).toMatch(/--time is for USD stages/);
    expect(thrown(() => readCage('in.usdc', new Uint8Array(8))).message).toBe(
      'in.usdc: binary USD (usdc crate) is not read by ccsubdiv (it reads USD text); convert it first: usdcat in.usdc -o in.usda',
    );
    expect(thrown(() => readCage('in.usd', new TextEncoder().encode('PXR-USDC'))).message).toMatch(/usdcat in\.usd -o in\.usda/);
    expect(thrown(() => readCage('a.ply', obj)).message).toMatch(/unknown cage format '\.ply'/);
    expect(parseObj('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n').cage.faceVertices.length).toBe(3);
  });
});

describe('errors name the file, line and prim', () => {
  const cases: [string, string, RegExp][] = [
    ['no header', 'def Mesh "M" {}', /^t\.usda:1: not a USD text file/],
    [
      'loop',
      stage('uniform token subdivisionScheme = "loop"'),
      /^t\.usda:\d+: prim \/Cube: subdivisionScheme "loop" \(loop subdivision\) is not supported/,
    ],
    ['bilinear', stage('uniform token subdivisionScheme = "bilinear"'), /subdivisionScheme "bilinear"/],
    ['none', stage('uniform token subdivisionScheme = "none"'), /subdivisionScheme "none" \(a polygonal mesh/],
    [
      'bad token',
      stage('uniform token interpolateBoundary = "sometimes"'),
      /prim \/Cube: 'interpolateBoundary' is "sometimes", expected one of "none", "edgeOnly", "edgeAndCorner"/,
    ],
    [
      'index range',
      stage('').replace('2, 4]', '2, 40]'),
      /^t\.usda:6: prim \/Cube: 'faceVertexIndices' element 23 is 40, out of range \(8 points\)/,
    ],
    [
      'count sum',
      stage('').replace('[4, 4, 4, 4, 4, 4]', '[4, 4, 4, 4, 4, 3]'),
      /'faceVertexIndices' has 24 entries but 'faceVertexCounts' adds up to 23/,
    ],
    ['small face', stage('').replace('[4, 4, 4, 4, 4, 4]', '[4, 4, 4, 4, 2, 6]'), /face 4 needs at least 3 vertices/],
    [
      'wrong type',
      stage('').replace('int[] faceVertexCounts', 'float[] faceVertexCounts'),
      /'faceVertexCounts' has type float\[\], expected int\[\]/,
    ],
    ['not a tuple', stage('').replace('(0.5, -0.5, -0.5)]', '0.5]'), /'points': element 7 is 0\.5, expected a tuple of 3 numbers/],
    [
      'crease count',
      stage('int[] creaseIndices = [0, 1, 3]\nint[] creaseLengths = [3]\nfloat[] creaseSharpnesses = [1, 2, 3]'),
      /'creaseSharpnesses' has 3 values: expected one per crease \(1\) or one per crease edge \(2\)/,
    ],
    ['crease missing', stage('int[] creaseIndices = [0, 1]'), /missing creaseLengths, creaseSharpnesses/],
    [
      'corner count',
      stage('int[] cornerIndices = [0, 1]\nfloat[] cornerSharpnesses = [1]'),
      /'cornerSharpnesses' has 1 values for 2 cornerIndices/,
    ],
    ['hole range', stage('int[] holeIndices = [6]'), /'holeIndices' element 0 is 6, out of range \(6 faces\)/],
    [
      'st count',
      stage('texCoord2f[] primvars:st = [(0, 0), (1, 0)]'),
      /'primvars:st' has 2 values, expected one per constant value \(1\) for interpolation "constant" \(no interpolation metadata: USD reads it as "constant"\)/,
    ],
    [
      'st indices',
      stage('texCoord2f[] primvars:st = [(0, 0)] (interpolation = "vertex")\nint[] primvars:st:indices = [0, 0, 0, 0, 0, 0, 0, 3]'),
      /'primvars:st:indices' element 7 is 3, out of range \(1 values\)/,
    ],
    ['unclosed', `#usda 1.0\ndef Mesh "M"\n{${CUBE}\n`, /prim \/M \(line 2\) is not closed/],
    ['garbage', stage('int[] x = [1, 2'), /expected '\]' to close the list/],
    ['no mesh', '#usda 1.0\ndef Xform "W"\n{\n}\n', /no defined Mesh prim in the stage/],
    [
      'reference',
      `#usda 1.0\ndef Mesh "M" (\n references = @other.usda@\n)\n{${CUBE}\n}\n`,
      /^t\.usda:3: prim \/M: composition arc 'references' is not supported.*usdcat --flatten/,
    ],
    [
      'missing op',
      stage('uniform token[] xformOpOrder = ["xformOp:translate"]'),
      /'xformOpOrder' names 'xformOp:translate', which the prim does not have/,
    ],
    ['nan point', stage('').replace('(-0.5, -0.5, 0.5)', '(nan, -0.5, 0.5)'), /'points' element 0 is \(NaN, -0.5, 0.5\): not finite/],
    ['duplicate prim', `#usda 1.0\ndef Mesh "M"\n{${CUBE}\n}\ndef Mesh "M"\n{${CUBE}\n}\n`, /duplicate prim 'M'/],
  ];
  test.each(cases)('%s', (_name, text, pattern) => {
    const e = thrown(() => read(text));
    expect(e.message).toMatch(pattern);
    expect(e.location.file).toBe('t.usda');
  });
  test('several meshes with different options: an error suggesting --prim', () => {
    const text = `#usda 1.0\ndef Mesh "A"\n{${CUBE}\n}\ndef Mesh "B"\n{${CUBE}\nuniform token interpolateBoundary = "none"\n}\n`;
    expect(thrown(() => read(text)).message).toMatch(/prims \/A and \/B differ in interpolateBoundary.*--prim/);
    expect(read(text, { prim: '/B' }).cage.options.boundary).toBe('none');
  });
});
