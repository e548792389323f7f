/**
 * Wavefront OBJ reader and writer, with the `t` tag lines of OpenSubdiv's regression
 * shapes (creases, corners, holes, scheme options).
 *
 * The reader is a single pass over the text with a hand-written tokenizer: no regular
 * expressions and no per-vertex objects in the hot loop, data goes into typed arrays that
 * grow geometrically. Library code: no Node imports.
 */

import {
  type BoundaryInterpolation,
  type Cage,
  type CreasingMethod,
  DEFAULT_OPTIONS,
  FACE_VARYING_MODES,
  type SubdivisionOptions,
  type TriangleSubdivision,
} from './cage.js';
import { CcError } from './errors.js';
import { printable } from './fileKind.js';

/** Character codes. */
const SPACE = 32,
  TAB = 9,
  CR = 13,
  VTAB = 11,
  FF = 12,
  LF = 10;
const HASH = 35,
  SLASH = 47,
  MINUS = 45,
  PLUS = 43,
  DOT = 46,
  BACKSLASH = 92;
const LOWER_E = 101,
  UPPER_E = 69,
  LOWER_V = 118,
  LOWER_F = 102,
  LOWER_T = 116,
  LOWER_N = 110;

// ---------------------------------------------------------------------------------------
// Public API

/** Something the reader skipped but the caller may want to know about. */
export interface ObjWarning {
  /** 1-based line of the first occurrence. */
  line: number;
  message: string;
}

export interface ObjParseOptions {
  /** File name used in error messages (`file:line: ...`). */
  file?: string;
}

export interface ObjParseResult {
  cage: Cage;
  /** At most one warning per kind of ignored statement or tag, in order of first occurrence. */
  warnings: ObjWarning[];
  /**
   * The `facevaryinginterpolateboundary` tag (0..5, OpenSubdiv Far's `FVarLinearInterpolation`
   * order: none, corners-only, corners-plus1, corners-plus2, boundaries, all); absent when untagged.
   */
  faceVaryingInterpolation?: number;
}

export interface ObjWriteOptions {
  /** Significant digits for positions, uvs and normals (1..21). Default: shortest exact round trip. */
  precision?: number;
  /** Comment written at the top, one `# ` line per line of text. */
  header?: string;
  /**
   * Normals (x, y, z), written as `vn` lines and referenced as `v//n` / `v/t/n`: one per vertex,
   * or any number with `faceNormals`.
   */
  normals?: Float64Array;
  /**
   * Per face corner (parallel to `cage.faceVertices`): the 0-based index of its normal in
   * `normals` — split normals, such as hard edges (tess/hardEdges.ts), on shared positions.
   */
  faceNormals?: Uint32Array;
  /** Written as a `facevaryinginterpolateboundary` tag when given (0..5). */
  faceVaryingInterpolation?: number;
}

/**
 * Parses OBJ text into a cage.
 *
 * Statements: `v x y z [w]` (also `v x y z r g b [a]`: vertex colours, ignored), `vt u [v [w]]`,
 * `f` with corners `a`, `a/b`, `a//c`, `a/b/c` (1-based, negative = relative to the elements
 * defined so far, positive indices may refer forward and are range-checked at the end),
 * `t` tags in OpenSubdiv's syntax `t NAME nints/nfloats/nstrings ints... floats... strings...`.
 * `#` starts a comment anywhere on a line; a trailing `\` joins the next line (not on comment
 * lines); `\r\n` line ends and a leading byte order mark are fine.
 *
 * Ignored silently: comments, blank lines, `vn` (normals come from the limit surface; their
 * indices are still range-checked), `s`, `g`, `o`, `usemtl`, `mtllib`.
 * Ignored with one warning per keyword: every other statement (`vp`, `l`, `p`, `cstype`, ...),
 * hierarchical edit tags (`vertexedit`, `edgeedit`, `faceedit`: Hbr only, OpenSubdiv's Far
 * ignores them) and unknown tag names.
 *
 * UVs: when every face has texture indices, `cage.faceUVs` is set. When only some faces do,
 * the UVs are dropped (neither `uvs` nor `faceUVs` is set) with one warning naming the first
 * face line without them: geometry stays usable, and a partial UV layout cannot be subdivided.
 * `cage.uvs` is set whenever the file has `vt` lines (and UVs were not dropped).
 *
 * Tags that name nothing get one located warning each and are ignored, as OpenSubdiv's factory
 * ignores them: a crease on a vertex pair that is not an edge of the faces, a corner on a vertex
 * that does not exist, a crease, corner or hole tag without indices. Where OpenSubdiv's
 * regression harness refuses a tag (a crease or hole index out of range, value counts that do not
 * add up, an odd number of crease indices), so does this reader, naming the line.
 *
 * Tags as OpenSubdiv's regression harness reads them: `crease` (0-based vertex pairs, one
 * sharpness per pair or one for all), `corner` (0-based vertices, one sharpness each or one for
 * all), `hole` (0-based faces), `interpolateboundary` (0 none, 1 edge-and-corner, 2 edge-only),
 * `creasemethod` (`normal` | `chaikin`), `smoothtriangles` (`catmark` | `smooth`),
 * `facevaryinginterpolateboundary` (0..5, returned as `faceVaryingInterpolation`). Sharpness is
 * rounded to float32 and negative values are clamped to 0, as OpenSubdiv does. A repeated option
 * tag overrides the earlier one; crease, corner and hole tags accumulate.
 *
 * Faces repeating a vertex and non-manifold configurations are accepted: topology checks are
 * not the reader's job.
 *
 * Messages quote the file's text with NUL and control characters escaped (`\0`, `\x1b`).
 *
 * Empty text is an empty cage; a file's bytes are checked first by `decodeObjBytes`
 * (fileKind.ts), which names an empty, binary, compressed or UTF-16 file.
 *
 * @throws CcError kind 'parse' (malformed text, with file and line) or 'geometry' (NaN or
 *   infinite coordinate).
 */
export function parseObj(text: string, options: ObjParseOptions = {}): ObjParseResult {
  const reader = new ObjReader(text, options.file);
  reader.run();
  return reader.finish();
}

/**
 * Writes a cage as OBJ text that `parseObj` (and OpenSubdiv's regression harness) reads back:
 * positions exactly by default (`String(x)` is the shortest round-trip form), `vt` and
 * `f a/b` when the cage has UVs, optional per-vertex `vn`, and the tags: one
 * `t crease 2/1/0 a b s` line per edge, one `t corner 1/1/0 v s` line per vertex, one `t hole`
 * line, and option tags only where they differ from the defaults (`interpolateboundary` unless
 * edge-only, `creasemethod chaikin`, `smoothtriangles smooth`). Sharpness is written as the
 * shortest decimal that reads back to the same float32.
 *
 * @throws CcError kind 'geometry' for a NaN or infinite position, 'option' for bad options.
 */
export function writeObj(cage: Cage, options: ObjWriteOptions = {}): string {
  const { precision, header, normals, faceNormals } = options;
  const faceVaryingInterpolation =
    options.faceVaryingInterpolation ?? (cage.faceVarying !== undefined ? FACE_VARYING_MODES.indexOf(cage.faceVarying) : undefined);
  if (precision !== undefined && !(Number.isInteger(precision) && precision >= 1 && precision <= 21)) {
    throw new CcError('option', `precision must be an integer from 1 to 21, got ${precision}`);
  }
  const nv = cage.positions.length / 3;
  if (faceNormals !== undefined) {
    if (normals === undefined || normals.length % 3 !== 0)
      throw new CcError('option', `faceNormals needs normals with 3 values each, got ${normals?.length ?? 'none'}`);
    if (faceNormals.length !== cage.faceVertices.length)
      throw new CcError('option', `faceNormals has ${faceNormals.length} entries but cage.faceVertices has ${cage.faceVertices.length}`);
    const numNormals = normals.length / 3;
    for (let k = 0; k < faceNormals.length; k++) {
      if (faceNormals[k]! >= numNormals)
        throw new CcError('option', `faceNormals[${k}] is ${faceNormals[k]}, past the ${numNormals} normals`);
    }
  } else if (normals !== undefined && normals.length !== cage.positions.length) {
    throw new CcError('option', `normals must hold 3 values per vertex (${cage.positions.length}), got ${normals.length}`);
  }
  if (
    faceVaryingInterpolation !== undefined &&
    !(Number.isInteger(faceVaryingInterpolation) && faceVaryingInterpolation >= 0 && faceVaryingInterpolation <= 5)
  ) {
    throw new CcError('option', `faceVaryingInterpolation must be an integer from 0 to 5, got ${faceVaryingInterpolation}`);
  }
  const round = precision === undefined ? null : precision;
  const w = new AsciiWriter();
  /** ` x` for each of `n` values from `a[i..]`, checked finite. */
  const numbers = (a: ArrayLike<number>, i: number, n: number, what: string, index: number): void => {
    for (let k = 0; k < n; k++) {
      let x = a[i + k]!;
      if (!Number.isFinite(x)) {
        throw new CcError('geometry', `${what} ${index} has a non-finite value (${x})`, what === 'vertex' ? { vertex: index } : {});
      }
      if (round !== null) x = Number(x.toPrecision(round));
      w.byte(SPACE);
      w.ascii(formatNumber(x));
    }
    w.byte(LF);
  };

  let head = '';
  if (header !== undefined) {
    for (const l of header.split(/\r?\n/)) head += l ? `# ${l}\n` : '#\n';
  }

  const P = cage.positions;
  for (let i = 0; i < nv; i++) {
    w.byte(LOWER_V);
    numbers(P, 3 * i, 3, 'vertex', i);
  }

  const uvs = cage.uvs;
  const faceUVs = uvs !== undefined ? cage.faceUVs : undefined;
  if (faceUVs !== undefined && faceUVs.length !== cage.faceVertices.length) {
    throw new CcError('option', `cage.faceUVs has ${faceUVs.length} entries but cage.faceVertices has ${cage.faceVertices.length}`);
  }
  if (uvs !== undefined) {
    for (let i = 0; i + 1 < uvs.length; i += 2) {
      w.ascii('vt');
      numbers(uvs, i, 2, 'texture coordinate', i / 2);
    }
  }
  if (normals !== undefined) {
    for (let i = 0, nn = normals.length / 3; i < nn; i++) {
      w.ascii('vn');
      numbers(normals, 3 * i, 3, 'normal', i);
    }
  }

  const off = cage.faceOffsets,
    fv = cage.faceVertices;
  const nf = off.length - 1;
  for (let f = 0; f < nf; f++) {
    w.byte(LOWER_F);
    for (let k = off[f]!, end = off[f + 1]!; k < end; k++) {
      const v = fv[k]! + 1;
      const n = faceNormals !== undefined ? faceNormals[k]! + 1 : v;
      w.byte(SPACE);
      w.uint(v);
      if (faceUVs !== undefined) {
        w.byte(SLASH);
        w.uint(faceUVs[k]! + 1);
        if (normals) {
          w.byte(SLASH);
          w.uint(n);
        }
      } else if (normals) {
        w.byte(SLASH);
        w.byte(SLASH);
        w.uint(n);
      }
    }
    w.byte(LF);
  }

  const cv = cage.creaseVertices,
    cs = cage.creaseSharpness;
  for (let i = 0; i < cs.length; i++) {
    w.ascii(`t crease 2/1/0 ${cv[2 * i]} ${cv[2 * i + 1]} ${formatFloat32(cs[i]!)}\n`);
  }
  const kv = cage.cornerVertices,
    ks = cage.cornerSharpness;
  for (let i = 0; i < ks.length; i++) w.ascii(`t corner 1/1/0 ${kv[i]} ${formatFloat32(ks[i]!)}\n`);
  if (cage.holes.length > 0) w.ascii(`t hole ${cage.holes.length}/0/0 ${cage.holes.join(' ')}\n`);

  const opts = cage.options;
  if (opts.boundary !== 'edge-only') {
    w.ascii(`t interpolateboundary 1/0/0 ${opts.boundary === 'none' ? 0 : 1}\n`);
  }
  if (opts.creasing === 'chaikin') w.ascii('t creasemethod 0/0/1 chaikin\n');
  if (opts.triangles === 'smooth') w.ascii('t smoothtriangles 0/0/1 smooth\n');
  if (faceVaryingInterpolation !== undefined) {
    w.ascii(`t facevaryinginterpolateboundary 1/0/0 ${faceVaryingInterpolation}\n`);
  }
  return head + w.text();
}

// ---------------------------------------------------------------------------------------
// Writer helpers

/**
 * Output buffer of ASCII bytes: millions of short line strings would spend most of the
 * time in the garbage collector; bytes plus one decode at the end do not.
 */
class AsciiWriter {
  private buf = new Uint8Array(1 << 16);
  private n = 0;

  private reserve(k: number): void {
    if (this.n + k <= this.buf.length) return;
    const b = new Uint8Array(Math.max(this.n + k, this.buf.length * 2));
    b.set(this.buf.subarray(0, this.n));
    this.buf = b;
  }

  byte(c: number): void {
    this.reserve(1);
    this.buf[this.n++] = c;
  }

  /** `s` must be ASCII (numbers, keywords). */
  ascii(s: string): void {
    this.reserve(s.length);
    const b = this.buf;
    let n = this.n;
    for (let i = 0; i < s.length; i++) b[n++] = s.charCodeAt(i);
    this.n = n;
  }

  /** Integer in 0 .. 2^32 in decimal. */
  uint(v: number): void {
    let digits = 1;
    for (let t = v; t >= 10; t = (t / 10) >>> 0) digits++;
    this.reserve(digits);
    const b = this.buf;
    let n = this.n + digits;
    this.n = n;
    do {
      const q = (v / 10) >>> 0;
      b[--n] = 48 + v - 10 * q;
      v = q;
    } while (v > 0);
  }

  text(): string {
    return new TextDecoder().decode(this.buf.subarray(0, this.n));
  }
}

/** Shortest round-trip decimal; keeps the sign of -0 (`String(-0)` is "0"). */
function formatNumber(x: number): string {
  return x === 0 && 1 / x < 0 ? '-0' : String(x);
}

/** Shortest decimal that reads back (through `Math.fround`) to the same float32. */
function formatFloat32(x: number): string {
  if (!Number.isFinite(x)) return String(x);
  for (let p = 1; p <= 9; p++) {
    const t = Number(x.toPrecision(p));
    if (Math.fround(t) === x) return formatNumber(t);
  }
  return formatNumber(x);
}

// ---------------------------------------------------------------------------------------
// Reader

/** `ObjReader.ft` entry of a corner without a texture index. */
const NO_UV = 0xffffffff;

/** Result of `ObjReader.num()`. */
const END = 0,
  OK = 1,
  BAD = 2;

/** Exact powers of ten: m * 10^k and m / 10^k are correctly rounded for m < 2^53, k <= 22. */
const POW10 = Array.from({ length: 23 }, (_, i) => Number(`1e${i}`));

/** Statements skipped without a warning. */
const SILENT = new Set(['s', 'g', 'o', 'usemtl', 'mtllib']);
const EDIT_TAGS = new Set(['vertexedit', 'edgeedit', 'faceedit']);

const BOUNDARY: readonly BoundaryInterpolation[] = ['none', 'edge-and-corner', 'edge-only'];

const INT_RE = /^[+-]?\d+$/;
const FLOAT_RE = /^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$/;
const NONFINITE_RE = /^[+-]?(?:nan|inf|infinity)$/i;

function isSpace(c: number): boolean {
  return c === SPACE || c === TAB || c === CR || c === VTAB || c === FF;
}

function growF64(a: Float64Array, need: number): Float64Array<ArrayBuffer> {
  const b = new Float64Array(Math.max(need, a.length * 2));
  b.set(a);
  return b;
}

function growU32(a: Uint32Array, need: number): Uint32Array<ArrayBuffer> {
  const b = new Uint32Array(Math.max(need, a.length * 2));
  b.set(a);
  return b;
}

function plural(n: number, one: string, many: string): string {
  return `${n} ${n === 1 ? one : many}`;
}

/** A tag's index list whose range is checked once the whole file is read. */
interface RangeCheck {
  line: number;
  tag: string;
  what: 'vertex' | 'face';
  values: number[];
}

interface Ignored {
  line: number;
  count: number;
  kind: 'statement' | 'edit' | 'tag';
}

class ObjReader {
  private readonly text: string;
  private readonly file: string | undefined;

  /** The statement being parsed: `s[p..e)` (`s` is `text`, or a joined continuation line). */
  private s: string;
  private p = 0;
  private e = 0;
  /** 1-based line of the current statement (its first line when continued). */
  private line = 0;
  /** Value of the last `num()` that returned OK; start of the last token read. */
  private val = 0;
  private ts = 0;

  private pos = new Float64Array(3 * 1024);
  private nPos = 0;
  private uv = new Float64Array(2 * 256);
  private nUv = 0;
  private nNormals = 0;

  private fOff = new Uint32Array(1024);
  private fLine = new Uint32Array(1024);
  private nFaces = 0;
  private fv = new Uint32Array(4096);
  /** Per-corner uv indices, allocated when the first face with uvs appears. */
  private ft: Uint32Array | null = null;
  private nCorners = 0;
  private facesWithUV = 0;
  private firstFaceWithoutUV = 0;
  /** Largest positive (1-based) index seen; forward references are checked at the end. */
  private maxV = 0;
  private maxT = 0;
  private maxN = 0;
  private maxNLine = 0;

  private creaseVertices: number[] = [];
  private creaseSharpness: number[] = [];
  /** Line of each crease pair's and corner's tag (for the warnings of those that name nothing). */
  private creaseLines: number[] = [];
  private cornerVertices: number[] = [];
  private cornerSharpness: number[] = [];
  private cornerLines: number[] = [];
  /** Located warnings of tags that name nothing (OpenSubdiv warns and ignores them). */
  private tagWarnings: ObjWarning[] = [];
  private holes: number[] = [];
  private rangeChecks: RangeCheck[] = [];
  private options: SubdivisionOptions = { ...DEFAULT_OPTIONS };
  private fvarInterpolation: number | undefined = undefined;
  private ignored = new Map<string, Ignored>();

  constructor(text: string, file: string | undefined) {
    this.text = text;
    this.s = text;
    this.file = file;
  }

  private fail(detail: string, line = this.line, kind: 'parse' | 'geometry' = 'parse'): never {
    // Tokens quoted in messages may hold any byte of the file: NUL and control bytes escaped.
    throw new CcError(kind, printable(detail, 400), this.file !== undefined ? { file: this.file, line } : { line });
  }

  run(): void {
    const text = this.text;
    const n = text.length;
    let lineNo = 0;
    let p = text.charCodeAt(0) === 0xfeff ? 1 : 0; // UTF-8 byte order mark
    while (p < n) {
      lineNo++;
      let nl = text.indexOf('\n', p);
      if (nl < 0) nl = n;
      const bs = continuation(text, p, nl);
      if (bs < 0) {
        this.s = text;
        this.p = p;
        this.e = nl;
        this.line = lineNo;
        this.statement();
        p = nl + 1;
        continue;
      }
      // Continued line: join the pieces (backslash replaced by a space) and parse the copy.
      const first = lineNo;
      let joined = `${text.slice(p, bs)} `;
      p = nl + 1;
      while (p < n) {
        lineNo++;
        nl = text.indexOf('\n', p);
        if (nl < 0) nl = n;
        const b = continuation(text, p, nl);
        joined += b < 0 ? text.slice(p, nl) : `${text.slice(p, b)} `;
        p = nl + 1;
        if (b < 0) break;
      }
      this.s = joined;
      this.p = 0;
      this.e = joined.length;
      this.line = first;
      this.statement();
    }
    this.s = text;
  }

  private statement(): void {
    const s = this.s,
      e = this.e;
    let p = this.p;
    while (p < e && isSpace(s.charCodeAt(p))) p++;
    if (p >= e) return;
    const c0 = s.charCodeAt(p);
    if (c0 === HASH) return;
    const k0 = p;
    while (p < e && !isSpace(s.charCodeAt(p))) p++;
    this.p = p;
    const len = p - k0;
    if (len === 1) {
      if (c0 === LOWER_V) return this.vertex();
      if (c0 === LOWER_F) return this.face();
      if (c0 === LOWER_T) return this.tag();
    } else if (len === 2 && c0 === LOWER_V) {
      const c1 = s.charCodeAt(k0 + 1);
      if (c1 === LOWER_T) return this.texcoord();
      if (c1 === LOWER_N) {
        this.nNormals++;
        return;
      }
    }
    const keyword = s.slice(k0, p);
    if (!SILENT.has(keyword)) this.ignore(`'${printable(keyword, 40)}' statement`, 'statement');
  }

  private ignore(key: string, kind: Ignored['kind']): void {
    const seen = this.ignored.get(key);
    if (seen) seen.count++;
    else this.ignored.set(key, { line: this.line, count: 1, kind });
  }

  /**
   * Reads the next whitespace-separated token as a number into `this.val`. Returns END when
   * the statement has no more tokens, BAD when the token is not a decimal number (overflow to
   * ±Infinity is OK: callers check finiteness). Fast path: Clinger's exact case
   * (≤ 15 significant digits, |exponent| ≤ 22); otherwise `Number()` of the token.
   */
  private num(): number {
    const s = this.s,
      e = this.e;
    let p = this.p;
    let c = 0;
    while (p < e && isSpace((c = s.charCodeAt(p)))) p++;
    if (p >= e || c === HASH) {
      this.p = e;
      return END;
    }
    const start = p;
    this.ts = start;
    let neg = false;
    if (c === MINUS) {
      neg = true;
      p++;
    } else if (c === PLUS) p++;
    let m = 0,
      sig = 0,
      exp = 0,
      digits = 0,
      d = 0;
    while (p < e && (d = s.charCodeAt(p) - 48) >= 0 && d <= 9) {
      if (m !== 0 || d !== 0) sig++;
      m = m * 10 + d;
      digits++;
      p++;
    }
    if (p < e && s.charCodeAt(p) === DOT) {
      p++;
      while (p < e && (d = s.charCodeAt(p) - 48) >= 0 && d <= 9) {
        if (m !== 0 || d !== 0) sig++;
        m = m * 10 + d;
        exp--;
        digits++;
        p++;
      }
    }
    let ok = digits > 0;
    if (ok && p < e && ((c = s.charCodeAt(p)) === LOWER_E || c === UPPER_E)) {
      p++;
      let eneg = false;
      c = s.charCodeAt(p);
      if (p < e && c === MINUS) {
        eneg = true;
        p++;
      } else if (p < e && c === PLUS) p++;
      let x = 0,
        xd = 0;
      while (p < e && (d = s.charCodeAt(p) - 48) >= 0 && d <= 9) {
        x = x * 10 + d;
        xd++;
        p++;
      }
      if (xd === 0) ok = false;
      exp += eneg ? -x : x;
    }
    if (p < e && !isSpace((c = s.charCodeAt(p))) && c !== HASH) ok = false;
    if (!ok) {
      while (p < e && !isSpace(s.charCodeAt(p))) p++;
      this.p = p;
      return BAD;
    }
    this.p = p;
    let v: number;
    if (m === 0) v = 0;
    else if (sig <= 15 && exp >= -22 && exp <= 22) v = exp < 0 ? m / POW10[-exp]! : m * POW10[exp]!;
    else {
      this.val = Number(s.slice(start, p));
      return OK;
    }
    this.val = neg ? -v : v;
    return OK;
  }

  /** The token started at `this.ts`, for messages. */
  private token(): string {
    let p = this.ts;
    const s = this.s,
      e = this.e;
    while (p < e && !isSpace(s.charCodeAt(p))) p++;
    const t = s.slice(this.ts, p);
    return t.length > 40 ? `${t.slice(0, 37)}...` : t;
  }

  /** Reads up to `max` numbers of a `v` / `vt` statement into `out`; returns how many. */
  private coordinates(out: number[], max: number, syntax: string): number {
    let k = 0;
    for (;;) {
      const r = this.num();
      if (r === END) return k;
      if (k === max) this.fail(`too many values in '${syntax}'`);
      if (r === BAD) {
        const t = this.token();
        if (NONFINITE_RE.test(t)) this.fail(`coordinate '${t}' is not a finite number`, this.line, 'geometry');
        this.fail(`expected a number, got '${t}' in '${syntax}'`);
      }
      if (!Number.isFinite(this.val)) {
        this.fail(`coordinate '${this.token()}' is not a finite number`, this.line, 'geometry');
      }
      out[k++] = this.val;
    }
  }

  private readonly scratch: number[] = [0, 0, 0, 0, 0, 0, 0];

  private vertex(): void {
    const c = this.scratch;
    const k = this.coordinates(c, 7, 'v x y z [w]');
    if (k < 3) this.fail(`expected 3 coordinates in 'v x y z [w]', found ${k}`);
    if (this.nPos + 3 > this.pos.length) this.pos = growF64(this.pos, this.nPos + 3);
    const P = this.pos,
      i = this.nPos;
    P[i] = c[0]!;
    P[i + 1] = c[1]!;
    P[i + 2] = c[2]!;
    this.nPos = i + 3;
  }

  private texcoord(): void {
    const c = this.scratch;
    const k = this.coordinates(c, 3, 'vt u [v [w]]');
    if (k < 1) this.fail(`expected at least 1 coordinate in 'vt u [v [w]]', found none`);
    if (this.nUv + 2 > this.uv.length) this.uv = growF64(this.uv, this.nUv + 2);
    this.uv[this.nUv] = c[0]!;
    this.uv[this.nUv + 1] = k > 1 ? c[1]! : 0;
    this.nUv += 2;
  }

  /** Signed decimal integer at `this.p`, stopping at the first non-digit; NaN without digits. */
  private int(): number {
    const s = this.s,
      e = this.e;
    let p = this.p;
    let neg = false;
    let c = p < e ? s.charCodeAt(p) : 0;
    if (c === MINUS) {
      neg = true;
      p++;
    } else if (c === PLUS) p++;
    const d0 = p;
    let v = 0;
    while (p < e && (c = s.charCodeAt(p) - 48) >= 0 && c <= 9) {
      v = v * 10 + c;
      p++;
    }
    this.p = p;
    if (p === d0) return NaN;
    return neg ? -v : v;
  }

  /** 0-based index for a 1-based or negative OBJ index into `count` elements defined so far. */
  private resolve(i: number, count: number, what: string): number {
    if (i > 0) {
      // Larger than any Uint32 index: out of range whatever the file holds.
      if (i > 0xffffffff) this.fail(`${what} index ${i} is out of range`);
      return i - 1;
    }
    if (i === 0) this.fail(`${what} index 0 is invalid (OBJ indices start at 1)`);
    if (count + i < 0) {
      this.fail(`relative ${what} index ${i} reaches before the first element (${count} defined so far)`);
    }
    return count + i;
  }

  private badCorner(start: number): never {
    this.ts = start;
    this.fail(`malformed face corner '${this.token()}' (expected v, v/vt, v//vn or v/vt/vn)`);
  }

  private face(): void {
    const s = this.s,
      e = this.e;
    const nVerts = this.nPos / 3,
      nUvs = this.nUv / 2;
    let n = 0,
      withUV = 0;
    let c = 0;
    for (;;) {
      let p = this.p;
      while (p < e && isSpace((c = s.charCodeAt(p)))) p++;
      if (p >= e || c === HASH) break;
      const start = p;
      this.p = p;
      // v | v/t | v//n | v/t/n
      const vi = this.int();
      if (Number.isNaN(vi)) this.badCorner(start);
      let ti = NaN;
      if (this.p < e && s.charCodeAt(this.p) === SLASH) {
        this.p++;
        let withNormal = this.p < e && s.charCodeAt(this.p) === SLASH;
        if (!withNormal) {
          ti = this.int();
          if (Number.isNaN(ti)) this.badCorner(start);
          withNormal = this.p < e && s.charCodeAt(this.p) === SLASH;
        }
        if (withNormal) {
          this.p++;
          const ni = this.int();
          if (Number.isNaN(ni)) this.badCorner(start);
          this.normalIndex(ni);
        }
      }
      if (this.p < e && !isSpace((c = s.charCodeAt(this.p))) && c !== HASH) this.badCorner(start);

      const k = this.nCorners;
      if (k === this.fv.length) {
        this.fv = growU32(this.fv, k + 1);
        if (this.ft) this.ft = growU32(this.ft, this.fv.length);
      }
      if (vi > this.maxV) this.maxV = vi;
      this.fv[k] = this.resolve(vi, nVerts, 'vertex');
      if (!Number.isNaN(ti)) {
        if (!this.ft) this.ft = new Uint32Array(this.fv.length).fill(NO_UV, 0, k);
        if (ti > this.maxT) this.maxT = ti;
        this.ft[k] = this.resolve(ti, nUvs, 'texture');
        withUV++;
      } else if (this.ft) this.ft[k] = NO_UV;
      this.nCorners = k + 1;
      n++;
    }
    if (n < 3) this.fail(`face has ${plural(n, 'corner', 'corners')}; a face needs at least 3`);
    if (withUV !== 0 && withUV !== n) {
      this.fail(`face has texture indices on ${withUV} of its ${n} corners; give them on all corners or none`);
    }
    const f = this.nFaces;
    if (f + 2 > this.fOff.length) {
      this.fOff = growU32(this.fOff, f + 2);
      this.fLine = growU32(this.fLine, this.fOff.length);
    }
    this.fOff[f + 1] = this.nCorners;
    this.fLine[f] = this.line;
    this.nFaces = f + 1;
    if (withUV) this.facesWithUV++;
    else if (this.firstFaceWithoutUV === 0) this.firstFaceWithoutUV = this.line;
  }

  private normalIndex(ni: number): void {
    if (ni > this.maxN) {
      this.maxN = ni;
      this.maxNLine = this.line;
    }
    this.resolve(ni, this.nNormals, 'normal');
  }

  // ---- tags

  /** Remaining tokens of the statement (tags are rare enough for strings). */
  private tokens(): string[] {
    const s = this.s,
      e = this.e;
    const out: string[] = [];
    let p = this.p;
    for (;;) {
      let c = 0;
      while (p < e && isSpace((c = s.charCodeAt(p)))) p++;
      if (p >= e || c === HASH) break;
      const t0 = p;
      while (p < e && !isSpace((c = s.charCodeAt(p))) && c !== HASH) p++;
      out.push(s.slice(t0, p));
    }
    this.p = e;
    return out;
  }

  private tag(): void {
    const tok = this.tokens();
    if (tok.length === 0) this.fail(`expected 't NAME nints/nfloats/nstrings values...'`);
    const name = tok[0]!;
    const counts = tok.length > 1 ? /^(\d+)\/(\d+)\/(\d+)$/.exec(tok[1]!) : null;
    if (!counts) {
      this.fail(`tag '${name}': expected counts 'nints/nfloats/nstrings' after the name, got '${tok[1] ?? ''}'`);
    }
    const ni = Number(counts[1]),
      nf = Number(counts[2]),
      ns = Number(counts[3]);
    const nvals = tok.length - 2;
    if (nvals !== ni + nf + ns) {
      this.fail(`tag '${name}': counts ${tok[1]} announce ${ni + nf + ns} values, found ${nvals}`);
    }
    const ints: number[] = [],
      floats: number[] = [];
    for (let i = 0; i < ni; i++) {
      const t = tok[2 + i]!;
      if (!INT_RE.test(t)) this.fail(`tag '${name}': expected an integer, got '${t}'`);
      ints.push(Number(t));
    }
    for (let i = 0; i < nf; i++) {
      const t = tok[2 + ni + i]!;
      const x = FLOAT_RE.test(t) ? Number(t) : NaN;
      if (!Number.isFinite(x)) this.fail(`tag '${name}': expected a finite number, got '${t}'`);
      floats.push(x);
    }
    const strings = tok.slice(2 + ni + nf);

    switch (name) {
      case 'crease': {
        this.expectCounts(name, ns === 0, 't crease 2n/(1 or n)/0 v0 v1 ... sharpness...');
        if (ni % 2 !== 0) this.fail(`tag 'crease': expected pairs of vertex indices, got ${ni} indices (odd)`);
        const pairs = ni / 2;
        if (nf !== 1 && nf !== pairs) {
          this.fail(`tag 'crease': expected 1 sharpness or one per edge (${pairs}), got ${nf}`);
        }
        if (pairs === 0) return this.namesNothing(name, 'vertex pairs');
        this.checkIndices(name, 'vertex', ints);
        for (let i = 0; i < pairs; i++) {
          this.creaseVertices.push(ints[2 * i]!, ints[2 * i + 1]!);
          this.creaseSharpness.push(sharpness(floats[nf === 1 ? 0 : i]!));
          this.creaseLines.push(this.line);
        }
        return;
      }
      case 'corner': {
        this.expectCounts(name, ns === 0, 't corner n/(1 or n)/0 v... sharpness...');
        if (ni === 0) return this.namesNothing(name, 'vertices');
        if (nf !== 1 && nf !== ni) this.fail(`tag 'corner': expected 1 sharpness or one per vertex (${ni}), got ${nf}`);
        // Range checked at the end: OpenSubdiv's factory warns about a corner that names no vertex and ignores it.
        for (let i = 0; i < ni; i++) {
          this.cornerVertices.push(ints[i]!);
          this.cornerSharpness.push(sharpness(floats[nf === 1 ? 0 : i]!));
          this.cornerLines.push(this.line);
        }
        return;
      }
      case 'hole':
        this.expectCounts(name, nf === 0 && ns === 0, 't hole n/0/0 face...');
        if (ni === 0) return this.namesNothing(name, 'faces');
        this.checkIndices(name, 'face', ints);
        for (const f of ints) this.holes.push(f);
        return;
      case 'interpolateboundary': {
        const k = this.optionInt(name, ni, nf, ns, ints, 2, '0 (none), 1 (edge-and-corner) or 2 (edge-only)');
        this.options.boundary = BOUNDARY[k]!;
        return;
      }
      case 'facevaryinginterpolateboundary':
        this.fvarInterpolation = this.optionInt(name, ni, nf, ns, ints, 5, 'an integer from 0 to 5');
        return;
      case 'creasemethod':
        this.options.creasing = this.optionString<CreasingMethod>(name, ni, nf, ns, strings, {
          normal: 'uniform',
          chaikin: 'chaikin',
        });
        return;
      case 'smoothtriangles':
        this.options.triangles = this.optionString<TriangleSubdivision>(name, ni, nf, ns, strings, {
          catmark: 'catmark',
          smooth: 'smooth',
        });
        return;
      default:
        if (EDIT_TAGS.has(name)) this.ignore(name, 'edit');
        else this.ignore(name, 'tag');
    }
  }

  private namesNothing(name: string, what: string): void {
    this.tagWarnings.push({ line: this.line, message: `tag '${name}' names no ${what}; ignored` });
  }

  private expectCounts(name: string, ok: boolean, syntax: string): void {
    if (!ok) this.fail(`tag '${name}': unexpected value counts, expected '${syntax}'`);
  }

  private checkIndices(tag: string, what: 'vertex' | 'face', values: number[]): void {
    for (const v of values) {
      if (v < 0) this.fail(`tag '${tag}': ${what} index ${v} is out of range (tag indices are 0-based)`);
    }
    if (values.length > 0) this.rangeChecks.push({ line: this.line, tag, what, values });
  }

  private optionInt(name: string, ni: number, nf: number, ns: number, ints: number[], max: number, expected: string): number {
    if (ni !== 1 || nf !== 0 || ns !== 0) this.fail(`tag '${name}': expected 't ${name} 1/0/0 K'`);
    const k = ints[0]!;
    if (k < 0 || k > max) this.fail(`tag '${name}': value ${k} is invalid, expected ${expected}`);
    return k;
  }

  private optionString<T>(name: string, ni: number, nf: number, ns: number, strings: string[], values: Record<string, T>): T {
    const names = Object.keys(values).join(' or ');
    if (ni !== 0 || nf !== 0 || ns !== 1) this.fail(`tag '${name}': expected 't ${name} 0/0/1 ${names}'`);
    const v = strings[0]!;
    if (!Object.hasOwn(values, v)) {
      this.fail(`tag '${name}': value '${v}' is invalid, expected ${names}`);
    }
    return values[v]!;
  }

  // ---- end of file

  finish(): ObjParseResult {
    const nVerts = this.nPos / 3,
      nUvs = this.nUv / 2,
      nFaces = this.nFaces;
    const faceVertices = this.fv.slice(0, this.nCorners);
    const faceOffsets = this.fOff.slice(0, nFaces + 1);

    if (this.maxV > nVerts) {
      this.outOfRange(faceVertices, faceOffsets, nVerts, 'face', nVerts === 1 ? 'vertex' : 'vertices');
    }
    if (this.ft && this.maxT > nUvs) {
      const things = nUvs === 1 ? 'texture coordinate' : 'texture coordinates';
      this.outOfRange(this.ft.subarray(0, this.nCorners), faceOffsets, nUvs, 'texture', things);
    }
    if (this.maxN > this.nNormals) {
      this.fail(`normal index ${this.maxN} is out of range (the file has ${plural(this.nNormals, 'normal', 'normals')})`, this.maxNLine);
    }
    for (const rc of this.rangeChecks) {
      const count = rc.what === 'vertex' ? nVerts : nFaces;
      for (const v of rc.values) {
        if (v >= count) {
          this.fail(
            `tag '${rc.tag}': ${rc.what} index ${v} is out of range (the file has ${rc.what === 'vertex' ? plural(count, 'vertex', 'vertices') : plural(count, 'face', 'faces')}; tag indices are 0-based)`,
            rc.line,
          );
        }
      }
    }

    const warnings: ObjWarning[] = [...this.tagWarnings];
    const corners = this.cornersThatExist(nVerts, warnings);
    const creases = this.creasesOnEdges(nVerts, faceVertices, faceOffsets, warnings);
    for (const [key, w] of this.ignored) {
      const times = w.count > 1 ? ` (${w.count} times)` : '';
      const what =
        w.kind === 'statement'
          ? `unsupported ${key} ignored`
          : w.kind === 'edit'
            ? `hierarchical edit tag '${key}' ignored (Hbr only; OpenSubdiv's Far ignores it)`
            : `unknown tag '${key}' ignored`;
      warnings.push({ line: w.line, message: what + times });
    }

    const cage: Cage = {
      positions: this.pos.slice(0, this.nPos),
      faceOffsets,
      faceVertices,
      creaseVertices: Uint32Array.from(creases.vertices),
      creaseSharpness: Float32Array.from(creases.sharpness),
      cornerVertices: Uint32Array.from(corners.vertices),
      cornerSharpness: Float32Array.from(corners.sharpness),
      holes: Uint32Array.from(this.holes),
      options: this.options,
    };
    const partialUV = this.facesWithUV > 0 && this.facesWithUV < nFaces;
    if (partialUV) {
      warnings.push({
        line: this.firstFaceWithoutUV,
        message: `face without texture indices while ${this.facesWithUV} of ${nFaces} faces have them: texture coordinates dropped`,
      });
    } else if (this.nUv > 0) {
      cage.uvs = this.uv.slice(0, this.nUv);
      if (this.ft && nFaces > 0) cage.faceUVs = this.ft.slice(0, this.nCorners);
    }
    for (const w of warnings) w.message = printable(w.message, 300);
    warnings.sort((a, b) => a.line - b.line);

    const result: ObjParseResult = { cage, warnings };
    if (this.fvarInterpolation !== undefined) {
      result.faceVaryingInterpolation = this.fvarInterpolation;
      cage.faceVarying = FACE_VARYING_MODES[this.fvarInterpolation]!;
    }
    return result;
  }

  /**
   * The corner tags' vertices that exist; one warning per tag line for those that do not (as
   * OpenSubdiv's factory: "Vertex 9 specified to be sharp does not exist", ignored).
   */
  private cornersThatExist(nVerts: number, warnings: ObjWarning[]): { vertices: number[]; sharpness: number[] } {
    const cv = this.cornerVertices,
      cs = this.cornerSharpness,
      lines = this.cornerLines;
    const vertices: number[] = [],
      sharpness: number[] = [];
    const missing = new Map<number, number[]>();
    for (let i = 0; i < cv.length; i++) {
      const v = cv[i]!;
      if (v >= 0 && v < nVerts) {
        vertices.push(v);
        sharpness.push(cs[i]!);
      } else {
        const list = missing.get(lines[i]!);
        if (list) list.push(v);
        else missing.set(lines[i]!, [v]);
      }
    }
    for (const [line, vs] of missing) {
      const what = vs.length === 1 ? `vertex ${vs[0]} does not exist` : `vertices ${listed(vs)} do not exist`;
      warnings.push({
        line,
        message: `tag 'corner': ${what} (the file has ${plural(nVerts, 'vertex', 'vertices')}; tag indices are 0-based); ignored`,
      });
    }
    return { vertices, sharpness };
  }

  /**
   * The crease tags' vertex pairs that are edges of the faces; one warning per tag line for those
   * that are not (as OpenSubdiv's factory: "Edge 0 specified to be sharp does not exist", ignored).
   * Linear: only face edges between vertices that some crease names are hashed.
   */
  private creasesOnEdges(
    nVerts: number,
    fv: Uint32Array,
    off: Uint32Array,
    warnings: ObjWarning[],
  ): { vertices: number[]; sharpness: number[] } {
    const cv = this.creaseVertices,
      cs = this.creaseSharpness,
      lines = this.creaseLines;
    if (cs.length === 0) return { vertices: cv, sharpness: cs };
    const named = new Uint8Array(nVerts);
    for (const v of cv) named[v] = 1;
    const edges = new Set<string>();
    const nf = off.length - 1;
    for (let f = 0; f < nf; f++) {
      const a0 = off[f]!,
        a1 = off[f + 1]!;
      for (let k = a0; k < a1; k++) {
        const a = fv[k]!,
          b = fv[k + 1 < a1 ? k + 1 : a0]!;
        if (named[a] && named[b]) edges.add(a < b ? `${a} ${b}` : `${b} ${a}`);
      }
    }
    const vertices: number[] = [],
      sharpness: number[] = [];
    const missing = new Map<number, string[]>();
    for (let i = 0; i < cs.length; i++) {
      const a = cv[2 * i]!,
        b = cv[2 * i + 1]!;
      if (a !== b && edges.has(a < b ? `${a} ${b}` : `${b} ${a}`)) {
        vertices.push(a, b);
        sharpness.push(cs[i]!);
      } else {
        const list = missing.get(lines[i]!);
        if (list) list.push(`${a} ${b}`);
        else missing.set(lines[i]!, [`${a} ${b}`]);
      }
    }
    for (const [line, pairs] of missing) {
      const what =
        pairs.length === 1
          ? `vertices ${pairs[0]!.replace(' ', ' and ')} share no edge`
          : `${pairs.length} vertex pairs share no edge (${listed(pairs)})`;
      warnings.push({ line, message: `tag 'crease': ${what}; ignored` });
    }
    return { vertices, sharpness };
  }

  /** Reports the first face (in file order) with an index `>= count` (there is one). */
  private outOfRange(idx: Uint32Array, off: Uint32Array, count: number, what: string, things: string): never {
    let k = 0;
    while (idx[k]! < count || idx[k] === NO_UV) k++;
    let f = 0;
    while (off[f + 1]! <= k) f++;
    this.fail(`${what} index ${idx[k]! + 1} is out of range (the file has ${count} ${things})`, this.fLine[f]!);
  }
}

/** Up to 4 items, then "and N more". */
function listed(items: readonly (number | string)[]): string {
  const head = items.slice(0, 4).join(', ');
  return items.length > 4 ? `${head} and ${items.length - 4} more` : head;
}

/** Tag sharpness as OpenSubdiv stores it: float32, negative clamped to 0. */
function sharpness(x: number): number {
  return Math.max(0, Math.fround(x));
}

/**
 * Index of the trailing backslash of a line `text[p..nl)` that continues on the next line,
 * or -1. Trailing whitespace after the backslash is allowed; comment lines never continue.
 */
function continuation(text: string, p: number, nl: number): number {
  let q = nl - 1;
  while (q >= p && isSpace(text.charCodeAt(q))) q--;
  if (q < p || text.charCodeAt(q) !== BACKSLASH) return -1;
  let h = p;
  while (h < q && isSpace(text.charCodeAt(h))) h++;
  return text.charCodeAt(h) === HASH ? -1 : q;
}
