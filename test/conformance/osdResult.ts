// Readers for the binary output of `osd_harness refine` and `osd_harness limit`
// (test/conformance/osd_harness.cpp) and helpers that build and run the harness.
//
// `refine` layout (little-endian, no padding):
//   char[4] "OSDR"; int32 version (=1); int32 numLevels
//   per level:
//     int32 level, numVertices, numFaces, numFaceVertexIndices
//     float64[numVertices*3] positions
//     int32[numFaces] faceSizes
//     int32[numFaceVertexIndices] faceVertices
//     uint8[numFaces] holes
//     int32 numEdges
//     int32[numEdges*2] edgeVertices
//     float32[numEdges] edgeSharpness
//     float32[numVertices] vertexSharpness
//
// `limit` layout (little-endian, no padding):
//   char[4] "OSDL"; int32 version (=1); int32 numPtexFaces; int32 N
//   per sample (numPtexFaces*N*N; ptex face by ptex face, then j (v) by i (u),
//   u = i/(N-1), v = j/(N-1)):
//     float64[3] P, float64[3] du, float64[3] dv, float64[3] normal
//     int8 found, int8 depth, int8 kind, int8 boundary    (100 bytes per sample)

import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

export interface OsdLevel {
  level: number;
  /** x,y,z per vertex (double precision, PrimvarRefinerReal<double>). */
  positions: Float64Array;
  faceSizes: Int32Array;
  faceVertices: Int32Array;
  /** 1 where TopologyLevel::IsFaceHole, else 0. */
  holes: Uint8Array;
  /** Two vertex indices per edge. */
  edgeVertices: Int32Array;
  edgeSharpness: Float32Array;
  vertexSharpness: Float32Array;
}

const MAGIC = 'OSDR';
const VERSION = 1;

const hostIsLittleEndian = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;

type TypedCtor<T> = {
  new (buffer: ArrayBuffer): T;
  new (length: number): T;
  readonly BYTES_PER_ELEMENT: number;
};

class Cursor {
  private readonly view: DataView;
  offset = 0;

  constructor(private readonly buf: Uint8Array) {
    this.view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  }

  private need(bytes: number, what: string): void {
    if (bytes < 0 || this.offset + bytes > this.buf.byteLength) {
      throw new Error(
        `osd result: truncated while reading ${what} at byte ${this.offset} ` +
          `(need ${bytes}, have ${this.buf.byteLength - this.offset})`,
      );
    }
  }

  int32(what: string): number {
    this.need(4, what);
    const v = this.view.getInt32(this.offset, true);
    this.offset += 4;
    return v;
  }

  count(what: string): number {
    const n = this.int32(what);
    if (n < 0) throw new Error(`osd result: negative ${what} (${n}) at byte ${this.offset - 4}`);
    return n;
  }

  bytes(n: number, what: string): Uint8Array {
    this.need(n, what);
    const out = this.buf.slice(this.offset, this.offset + n);
    this.offset += n;
    return out;
  }

  array<T extends Float64Array | Float32Array | Int32Array>(
    ctor: TypedCtor<T>,
    n: number,
    what: string,
    get: (view: DataView, byteOffset: number) => number,
  ): T {
    const size = ctor.BYTES_PER_ELEMENT;
    this.need(n * size, what);
    let out: T;
    if (hostIsLittleEndian) {
      // slice() copies into a fresh, aligned ArrayBuffer.
      const start = this.buf.byteOffset + this.offset;
      out = new ctor(this.buf.buffer.slice(start, start + n * size) as ArrayBuffer);
    } else {
      out = new ctor(n);
      for (let i = 0; i < n; i++) out[i] = get(this.view, this.offset + i * size);
    }
    this.offset += n * size;
    return out;
  }

  get remaining(): number {
    return this.buf.byteLength - this.offset;
  }
}

const f64 = (v: DataView, o: number) => v.getFloat64(o, true);
const f32 = (v: DataView, o: number) => v.getFloat32(o, true);
const i32 = (v: DataView, o: number) => v.getInt32(o, true);

/** Parses the file written by `osd_harness refine`; throws on any malformed input. */
export function readOsdRefineResult(buf: Uint8Array): OsdLevel[] {
  const c = new Cursor(buf);
  const magic = String.fromCharCode(...c.bytes(4, 'magic'));
  if (magic !== MAGIC) throw new Error(`osd result: bad magic ${JSON.stringify(magic)} (expected "${MAGIC}")`);
  const version = c.int32('version');
  if (version !== VERSION) throw new Error(`osd result: unsupported version ${version} (expected ${VERSION})`);
  const numLevels = c.count('numLevels');

  const levels: OsdLevel[] = [];
  for (let l = 0; l < numLevels; l++) {
    const level = c.int32('level');
    const nv = c.count('numVertices');
    const nf = c.count('numFaces');
    const nfv = c.count('numFaceVertexIndices');
    const positions = c.array(Float64Array, nv * 3, 'positions', f64);
    const faceSizes = c.array(Int32Array, nf, 'faceSizes', i32);
    const faceVertices = c.array(Int32Array, nfv, 'faceVertices', i32);
    const holes = c.bytes(nf, 'holes');
    const ne = c.count('numEdges');
    const edgeVertices = c.array(Int32Array, ne * 2, 'edgeVertices', i32);
    const edgeSharpness = c.array(Float32Array, ne, 'edgeSharpness', f32);
    const vertexSharpness = c.array(Float32Array, nv, 'vertexSharpness', f32);

    let sum = 0;
    for (let i = 0; i < nf; i++) sum += faceSizes[i]!;
    if (sum !== nfv) {
      throw new Error(`osd result: level ${level}: face sizes sum to ${sum}, expected ${nfv}`);
    }
    levels.push({ level, positions, faceSizes, faceVertices, holes, edgeVertices, edgeSharpness, vertexSharpness });
  }
  if (c.remaining !== 0) throw new Error(`osd result: ${c.remaining} trailing bytes after ${numLevels} levels`);
  return levels;
}

/** Sample kinds of `osd_harness limit` (the `kind` byte). */
export const OsdPatchKind = {
  /** No patch: a hole, or a face OpenSubdiv gives no limit surface (e.g. boundary faces with boundary none). */
  none: 0,
  /** A regular B-spline patch (PatchDescriptor REGULAR), possibly with boundary edges. */
  regular: 1,
  /** An end cap around an extraordinary feature at the isolation level (GREGORY_BASIS). */
  endCap: 2,
  /** Any other patch type. */
  other: 3,
} as const;

/** The limit surface by Far::PatchTable, sampled on an N×N grid of every ptex face. */
export interface OsdLimitResult {
  ptexFaces: number;
  N: number;
  /** Samples toward each ptex corner (--corner-samples C): per face after its grid, corner by corner, (d, d) from it for d = 2^-1 .. 2^-C. */
  cornerSamples: number;
  /** x,y,z per sample; NaN where found is 0. Sample s = face*(N² + 4C) + j*N + i (u = i/(N-1), v = j/(N-1)), then the corner samples. */
  P: Float64Array;
  /** dP/du w.r.t. the ptex face's u, 3 per sample. */
  du: Float64Array;
  /** dP/dv w.r.t. the ptex face's v, 3 per sample. */
  dv: Float64Array;
  /** normalize(du × dv), 3 per sample; the zero vector where du × dv degenerates. */
  normal: Float64Array;
  /** 1 where a patch was found, else 0. */
  found: Uint8Array;
  /** PatchParam::GetDepth() of the patch (from the base face; ≥ 1 in sub-faces of non-quads), -1 if none. */
  depth: Int8Array;
  /** OsdPatchKind of the patch. */
  kind: Uint8Array;
  /** PatchParam::GetBoundary() of the patch: bit k set if patch edge k is a boundary / inf-sharp edge. */
  boundary: Uint8Array;
}

const LIMIT_MAGIC = 'OSDL';
const LIMIT_VERSION = 2;
const LIMIT_SAMPLE_BYTES = 12 * 8 + 4;

/** Parses the file written by `osd_harness limit`; throws on any malformed input. */
export function readOsdLimitResult(buf: Uint8Array): OsdLimitResult {
  const c = new Cursor(buf);
  const magic = String.fromCharCode(...c.bytes(4, 'magic'));
  if (magic !== LIMIT_MAGIC) {
    throw new Error(`osd limit result: bad magic ${JSON.stringify(magic)} (expected "${LIMIT_MAGIC}")`);
  }
  const version = c.int32('version');
  if (version !== LIMIT_VERSION) {
    throw new Error(`osd limit result: unsupported version ${version} (expected ${LIMIT_VERSION})`);
  }
  const ptexFaces = c.count('numPtexFaces');
  const N = c.count('N');
  if (N < 2) throw new Error(`osd limit result: grid size N=${N} (expected >= 2)`);
  const cornerSamples = c.count('C');
  const S = ptexFaces * (N * N + 4 * cornerSamples);
  if (c.remaining !== S * LIMIT_SAMPLE_BYTES) {
    throw new Error(
      `osd limit result: ${c.remaining} bytes of samples, expected ${S * LIMIT_SAMPLE_BYTES} ` +
        `(${ptexFaces} ptex faces x (${N}x${N} + 4x${cornerSamples}) samples x ${LIMIT_SAMPLE_BYTES} bytes)`,
    );
  }
  const raw = c.bytes(S * LIMIT_SAMPLE_BYTES, 'samples');
  const view = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
  const P = new Float64Array(3 * S);
  const du = new Float64Array(3 * S);
  const dv = new Float64Array(3 * S);
  const normal = new Float64Array(3 * S);
  const found = new Uint8Array(S);
  const depth = new Int8Array(S);
  const kind = new Uint8Array(S);
  const boundary = new Uint8Array(S);
  for (let s = 0, o = 0; s < S; s++) {
    for (let k = 0; k < 3; k++, o += 8) P[3 * s + k] = view.getFloat64(o, true);
    for (let k = 0; k < 3; k++, o += 8) du[3 * s + k] = view.getFloat64(o, true);
    for (let k = 0; k < 3; k++, o += 8) dv[3 * s + k] = view.getFloat64(o, true);
    for (let k = 0; k < 3; k++, o += 8) normal[3 * s + k] = view.getFloat64(o, true);
    const f = view.getInt8(o);
    if (f !== 0 && f !== 1) throw new Error(`osd limit result: sample ${s}: found flag ${f} (expected 0 or 1)`);
    found[s] = f;
    depth[s] = view.getInt8(o + 1);
    const k = view.getInt8(o + 2);
    if (k < 0 || k > 3) throw new Error(`osd limit result: sample ${s}: patch kind ${k} (expected 0..3)`);
    kind[s] = k;
    boundary[s] = view.getUint8(o + 3);
    o += 4;
  }
  return { ptexFaces, N, cornerSamples, P, du, dv, normal, found, depth, kind, boundary };
}

/** Repository root, derived from this file's location (test/conformance/). */
export const repoRoot: string = fileURLToPath(new URL('../../', import.meta.url));
export const osdHarnessBinary: string = join(repoRoot, 'build', 'osd_harness');
const buildScript = join(repoRoot, 'test', 'conformance', 'build.sh');

let built = false;

function errorText(e: unknown): string {
  const err = e as { stderr?: Buffer | string; status?: number | null; message?: string };
  const stderr = err.stderr ? err.stderr.toString().trim() : '';
  return stderr || err.message || String(e);
}

/** Builds build/osd_harness via build.sh (a no-op when it is up to date). */
export function ensureOsdHarness(): string {
  if (!built) {
    try {
      execFileSync('sh', [buildScript], { cwd: repoRoot, stdio: ['ignore', 'pipe', 'pipe'] });
    } catch (e) {
      throw new Error(`osd_harness build failed: ${errorText(e)}`);
    }
    built = true;
  }
  return osdHarnessBinary;
}

/** Builds (if needed) and runs osd_harness with `args`; throws with its stderr on failure. */
export function runOsdHarness(args: string[]): { stdout: string } {
  const bin = ensureOsdHarness();
  try {
    const stdout = execFileSync(bin, args, {
      cwd: repoRoot,
      encoding: 'utf8',
      stdio: ['ignore', 'pipe', 'pipe'],
      maxBuffer: 64 * 1024 * 1024,
    });
    return { stdout };
  } catch (e) {
    const status = (e as { status?: number | null }).status;
    throw new Error(`osd_harness ${args.join(' ')} failed (exit ${status ?? '?'}): ${errorText(e)}`);
  }
}

/** Summary line printed by `osd_harness refine`. */
export interface OsdRefineSummary {
  levels: number;
  vertices: number[];
  faces: number[];
  edges: number[];
  warnings: string[];
  ignoredTags: string[];
  sdc: { scheme: string; boundary: string; creasing: string; triangles: string; fvarLinear: string };
  bytes: number;
}

/**
 * Runs `osd_harness refine objPath --level level [...extraArgs]` into a temporary
 * file and returns the parsed levels 1..level plus the JSON summary.
 */
export function runOsdRefine(objPath: string, level: number, extraArgs: string[] = []): { levels: OsdLevel[]; summary: OsdRefineSummary } {
  const dir = mkdtempSync(join(tmpdir(), 'osd-harness-'));
  try {
    const out = join(dir, 'refine.bin');
    const { stdout } = runOsdHarness(['refine', objPath, '--level', String(level), '-o', out, ...extraArgs]);
    const summary = JSON.parse(stdout) as OsdRefineSummary;
    return { levels: readOsdRefineResult(new Uint8Array(readFileSync(out))), summary };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/** Summary line printed by `osd_harness limit`. */
export interface OsdLimitSummary {
  file: string;
  ptexFaces: number;
  N: number;
  samples: number;
  found: number;
  /** Isolation level used (the requested one, clamped to 10). */
  isolation: number;
  requestedIsolation: number;
  maxLevel: number;
  endCap: string;
  patchPrecision: string;
  legacySharpCorners: boolean;
  /** Patch count per PatchDescriptor type name, e.g. { REGULAR: 648, GREGORY_BASIS: 24 }. */
  patchesByType: Record<string, number>;
  numPatches: number;
  refinedVertices: number;
  localPoints: number;
  samplesByKind: { none: number; regular: number; endCap: number; other: number };
  /** Samples whose normal is the zero vector (du, dv parallel within 1e-6 or zero). */
  zeroNormals: number;
  maxDepth: number;
  ptexFacesWithoutSurface: number;
  ptexFacesPartlyWithoutSurface: number;
  ms: { patchTable: number; vertices: number; samples: number };
  sdc: { scheme: string; boundary: string; creasing: string; triangles: string; fvarLinear: string };
  osdVersion: number;
  warnings: string[];
  ignoredTags: string[];
}

/**
 * Runs `osd_harness limit objPath --grid N [...extraArgs]` (e.g. `--isolation 6`,
 * `--boundary none`) into a temporary file and returns the samples plus the JSON summary.
 */
export function runOsdLimit(objPath: string, N: number, extraArgs: string[] = []): { limit: OsdLimitResult; summary: OsdLimitSummary } {
  const dir = mkdtempSync(join(tmpdir(), 'osd-harness-'));
  try {
    const out = join(dir, 'limit.bin');
    const { stdout } = runOsdHarness(['limit', objPath, '--grid', String(N), '-o', out, ...extraArgs]);
    const summary = JSON.parse(stdout) as OsdLimitSummary;
    return { limit: readOsdLimitResult(new Uint8Array(readFileSync(out))), summary };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

/**
 * `osd_harness fvar` (face-varying UVs): uniform refinement of the UV channel and its limit
 * at a G×G grid per ptex face. Layout (little-endian, no padding):
 *   char[4] "OSDF"; int32 version (=1); int32 numLevels; int32 numPtexFaces; int32 G
 *   per level: int32 level, int32 numFaceVertexIndices, float64[2 * that] u, v per face corner
 *   per sample: float64[2] u, v; int8 kind (0 none, 1 regular, 2 irregular, 3 linear)
 */
export interface OsdFVarResult {
  /** levels[l-1]: u, v per face corner of level l. */
  levels: Float64Array[];
  ptexFaces: number;
  N: number;
  uv: Float64Array;
  kind: Int8Array;
}

export function readOsdFVarResult(buf: Uint8Array): OsdFVarResult {
  const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  const magic = String.fromCharCode(buf[0]!, buf[1]!, buf[2]!, buf[3]!);
  if (magic !== 'OSDF') throw new Error(`osd fvar result: bad magic '${magic}'`);
  let o = 4;
  const i32 = () => {
    const v = view.getInt32(o, true);
    o += 4;
    return v;
  };
  if (i32() !== 1) throw new Error('osd fvar result: unsupported version');
  const numLevels = i32();
  const ptexFaces = i32();
  const N = i32();
  const levels: Float64Array[] = [];
  for (let l = 1; l <= numLevels; l++) {
    if (i32() !== l) throw new Error(`osd fvar result: level ${l} out of order`);
    const n = i32();
    const a = new Float64Array(2 * n);
    for (let k = 0; k < 2 * n; k++, o += 8) a[k] = view.getFloat64(o, true);
    levels.push(a);
  }
  const S = ptexFaces * N * N;
  const uv = new Float64Array(2 * S);
  const kind = new Int8Array(S);
  for (let s = 0; s < S; s++) {
    uv[2 * s] = view.getFloat64(o, true);
    uv[2 * s + 1] = view.getFloat64(o + 8, true);
    kind[s] = view.getInt8(o + 16);
    o += 17;
  }
  if (o !== buf.byteLength) throw new Error(`osd fvar result: ${buf.byteLength - o} trailing bytes`);
  return { levels, ptexFaces, N, uv, kind };
}

/** Runs `osd_harness fvar objPath --level L --grid N --fvar M [...extraArgs]`. */
export function runOsdFVar(
  objPath: string,
  level: number,
  N: number,
  mode: number,
  extraArgs: string[] = [],
): { fvar: OsdFVarResult; summary: { sdc: { fvarLinear: string }; samplesByKind: Record<string, number>; warnings: string[] } } {
  const dir = mkdtempSync(join(tmpdir(), 'osd-harness-'));
  try {
    const out = join(dir, 'fvar.bin');
    const { stdout } = runOsdHarness([
      'fvar',
      objPath,
      '--level',
      String(level),
      '--grid',
      String(N),
      '--fvar',
      String(mode),
      '-o',
      out,
      ...extraArgs,
    ]);
    return { fvar: readOsdFVarResult(new Uint8Array(readFileSync(out))), summary: JSON.parse(stdout) };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
