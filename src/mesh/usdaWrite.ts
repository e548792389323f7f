/**
 * Cage → USD text: one `def Mesh` with UsdGeomMesh's subdivision attributes, the inverse of
 * parseUsda's mapping (docs/formats.md). Used by the conformance tests (every OBJ shape through
 * USD) and by `refine -o OUT.usda`. Library code: no Node imports.
 */
import { type Cage, FACE_VARYING_MODES, type FaceVaryingInterpolation } from './cage.js';
import { CcError } from './errors.js';

export interface UsdaWriteOptions {
  /** Prim name (default `Mesh`); the prim is `/<name>`, the layer's defaultPrim. */
  name?: string;
  /** UV interpolation to write (default: the cage's, else corners-plus1). */
  faceVarying?: FaceVaryingInterpolation;
  /** A comment for the layer's `doc`. */
  doc?: string;
  /** Write the points as point3f (USD's schema type; rounds to float32) instead of double precision. */
  float32?: boolean;
}

const BOUNDARY = { none: 'none', 'edge-only': 'edgeOnly', 'edge-and-corner': 'edgeAndCorner' } as const;
const FVAR: Record<FaceVaryingInterpolation, string> = {
  none: 'none',
  'corners-only': 'cornersOnly',
  'corners-plus1': 'cornersPlus1',
  'corners-plus2': 'cornersPlus2',
  boundaries: 'boundaries',
  all: 'all',
};

function num(x: number): string {
  if (!Number.isFinite(x)) throw new CcError('geometry', `non-finite value ${x} cannot be written to USD`);
  return x === 0 && 1 / x < 0 ? '-0' : String(x);
}

/** Shortest decimal that reads back (through Math.fround) to the same float32. */
function f32(x: number): string {
  if (x === 0) return num(x);
  for (let p = 1; p <= 9; p++) {
    const t = Number(x.toPrecision(p));
    if (Math.fround(t) === Math.fround(x)) return num(t);
  }
  return num(x);
}

/**
 * The USD text. Every option is written explicitly (USD's defaults differ from OpenSubdiv's
 * regression defaults: interpolateBoundary edgeAndCorner, not edgeOnly). Points are written
 * as `point3f[]` when `float32`, else as `point3d[]` with every float64 digit (our reader
 * accepts both; USD's schema says point3f, so tools may warn about point3d).
 * Creases become one 2-vertex chain per edge with one sharpness each.
 */
export function writeUsda(cage: Cage, options: UsdaWriteOptions = {}): string {
  const name = options.name ?? 'Mesh';
  if (!/^[A-Za-z_][A-Za-z0-9_]*$/.test(name)) throw new CcError('option', `invalid prim name '${name}'`);
  const out: string[] = [];
  const doc = options.doc !== undefined ? `    doc = ${JSON.stringify(options.doc)}\n` : '';
  out.push(`#usda 1.0\n(\n    defaultPrim = "${name}"\n${doc}    metersPerUnit = 1\n    upAxis = "Y"\n)\n\ndef Mesh "${name}"\n{\n`);
  const list = (a: ArrayLike<number>, fmt: (x: number) => string = num) => {
    const parts: string[] = new Array(a.length);
    for (let i = 0; i < a.length; i++) parts[i] = fmt(a[i]!);
    return `[${parts.join(', ')}]`;
  };
  const tuples = (a: ArrayLike<number>, k: number, fmt: (x: number) => string) => {
    const parts: string[] = [];
    for (let i = 0; i + k <= a.length; i += k) {
      const t: string[] = [];
      for (let j = 0; j < k; j++) t.push(fmt(a[i + j]!));
      parts.push(`(${t.join(', ')})`);
    }
    return `[${parts.join(', ')}]`;
  };
  const nf = cage.faceOffsets.length - 1;
  const counts = new Uint32Array(nf);
  for (let f = 0; f < nf; f++) counts[f] = cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!;
  const o = cage.options;
  out.push(`    uniform token subdivisionScheme = "catmullClark"\n`);
  out.push(`    uniform token interpolateBoundary = "${BOUNDARY[o.boundary]}"\n`);
  out.push(`    uniform token triangleSubdivisionRule = "${o.triangles === 'smooth' ? 'smooth' : 'catmullClark'}"\n`);
  if (o.creasing === 'chaikin') out.push(`    uniform token ccsubdiv:creaseMethod = "chaikin"\n`);
  const fvar = options.faceVarying ?? cage.faceVarying ?? 'corners-plus1';
  if (!FACE_VARYING_MODES.includes(fvar)) throw new CcError('option', `unknown face-varying mode '${fvar}'`);
  out.push(`    uniform token faceVaryingLinearInterpolation = "${FVAR[fvar]}"\n`);
  out.push(`    int[] faceVertexCounts = ${list(counts)}\n`);
  out.push(`    int[] faceVertexIndices = ${list(cage.faceVertices)}\n`);
  out.push(`    ${options.float32 ? 'point3f' : 'point3d'}[] points = ${tuples(cage.positions, 3, options.float32 ? f32 : num)}\n`);
  if (cage.creaseSharpness.length) {
    out.push(`    int[] creaseIndices = ${list(cage.creaseVertices)}\n`);
    out.push(`    int[] creaseLengths = ${list(new Uint32Array(cage.creaseSharpness.length).fill(2))}\n`);
    out.push(`    float[] creaseSharpnesses = ${list(cage.creaseSharpness, f32)}\n`);
  }
  if (cage.cornerSharpness.length) {
    out.push(`    int[] cornerIndices = ${list(cage.cornerVertices)}\n`);
    out.push(`    float[] cornerSharpnesses = ${list(cage.cornerSharpness, f32)}\n`);
  }
  if (cage.holes.length) out.push(`    int[] holeIndices = ${list(cage.holes)}\n`);
  if (cage.uvs && cage.faceUVs) {
    out.push(
      `    ${options.float32 ? 'texCoord2f' : 'texCoord2d'}[] primvars:st = ${tuples(cage.uvs, 2, options.float32 ? f32 : num)} (\n        interpolation = "faceVarying"\n    )\n`,
    );
    out.push(`    int[] primvars:st:indices = ${list(cage.faceUVs)}\n`);
  }
  out.push('}\n');
  return out.join('');
}
