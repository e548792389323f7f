/**
 * USD text (`.usda`) reader for the subset that describes subdivision meshes: the layer's
 * prims and their hierarchy, `def Mesh` prims with UsdGeomMesh's subdivision attributes,
 * `primvars:st`, time samples and `xformOp:*` transforms. The meshes become one `Cage` (their
 * union, disjoint, in traversal order) plus a `parts` table saying which vertices and faces
 * belong to which prim. docs/formats.md has the attribute mapping and the known differences.
 *
 * Two passes: a recursive-descent parser turns the text into prim specs (properties keep
 * their declared type name, default value, time samples and metadata, each with its line),
 * then each defined Mesh is resolved at the requested time and mapped onto the cage exactly
 * as the OBJ reader maps OpenSubdiv's tags. Nothing is guessed: a value of the wrong type or
 * size, an unsupported scheme, a composition arc that would bring in geometry, all are
 * CcErrors with the file, line and prim path. Library code: no Node imports.
 */

import {
  type BoundaryInterpolation,
  type Cage,
  DEFAULT_OPTIONS,
  type FaceVaryingInterpolation,
  MAX_COORDINATE,
  type SubdivisionOptions,
  type TriangleSubdivision,
} from './cage.js';
import { CcError } from './errors.js';

// ---------------------------------------------------------------------------------------
// Public API

export interface UsdaParseOptions {
  /** File name for error messages (`file:line: ...`). */
  file?: string;
  /** Time code at which time-sampled attributes are read (`--time T`); default: the default value. */
  time?: number;
  /** Read only the Mesh prims at or below this prim path (`--prim /World/Body`). */
  prim?: string;
}

export interface UsdaWarning {
  line: number;
  message: string;
}

/** The stage's layer metadata that concerns geometry (reported, not applied to the points). */
export interface UsdStageInfo {
  /** `upAxis` ('Y' when not authored: USD's fallback). */
  upAxis: 'Y' | 'Z';
  upAxisAuthored: boolean;
  /** `metersPerUnit` (0.01 when not authored: USD's fallback). */
  metersPerUnit: number;
  metersPerUnitAuthored: boolean;
  defaultPrim?: string;
  startTimeCode?: number;
  endTimeCode?: number;
}

/** One Mesh prim's share of the merged cage. */
export interface CagePart {
  /** Prim path, e.g. `/World/Body`. */
  path: string;
  /** 1-based line of its `def`. */
  line: number;
  firstVertex: number;
  numVertices: number;
  firstFace: number;
  numFaces: number;
  /** Whether the prim brought texture coordinates. */
  hasUVs: boolean;
}

export interface UsdaParseResult {
  /** Every selected Mesh, transformed to world space, as one cage. */
  cage: Cage;
  parts: CagePart[];
  stage: UsdStageInfo;
  warnings: UsdaWarning[];
}

/**
 * Parses USD text into a cage (see the module comment). The text must start with `#usda 1.0`.
 *
 * Per Mesh: `points`, `faceVertexCounts`, `faceVertexIndices` (required), `subdivisionScheme`
 * (`catmullClark`; `loop`, `bilinear` and `none` are errors), `interpolateBoundary`,
 * `faceVaryingLinearInterpolation`, `triangleSubdivisionRule`, `creaseIndices` +
 * `creaseLengths` + `creaseSharpnesses` (chains; one sharpness per chain or per edge),
 * `cornerIndices` + `cornerSharpnesses`, `holeIndices`, `orientation`, `primvars:st` (or `st`)
 * with its `interpolation` and optional `:indices`, `xformOpOrder` with the `xformOp:*` it
 * names (on the mesh and its ancestors), and our extension `ccsubdiv:creaseMethod`.
 *
 * @throws CcError kind 'parse' (malformed text, values of the wrong type or count, unsupported
 *   schemes), 'geometry' (non-finite coordinates), 'option' (`prim` not found, or meshes that
 *   cannot share one cage).
 */
export function parseUsda(text: string, options: UsdaParseOptions = {}): UsdaParseResult {
  const file = options.file;
  if (options.time !== undefined && !Number.isFinite(options.time)) {
    throw new CcError('option', `time must be a finite number, got ${options.time}`);
  }
  const layer = new Parser(text, file).layer();
  return new StageReader(layer, file, options).read();
}

/** True when `bytes` start like a binary USD crate file (`PXR-USDC`). */
export function isUsdCrate(bytes: Uint8Array): boolean {
  const magic = 'PXR-USDC';
  if (bytes.length < magic.length) return false;
  for (let i = 0; i < magic.length; i++) if (bytes[i] !== magic.charCodeAt(i)) return false;
  return true;
}

/** The error for binary USD: we read text only, and say how to convert. */
export function crateError(file: string | undefined, what = 'binary USD (usdc crate)'): CcError {
  const name = file ?? 'in.usdc';
  const out = `${name.replace(/\.(usdc|usdz|usd)$/i, '')}.usda`;
  return new CcError(
    'parse',
    `${what} is not read by ccsubdiv (it reads USD text); convert it first: usdcat ${name} -o ${out}`,
    file !== undefined ? { file } : {},
  );
}

// ---------------------------------------------------------------------------------------
// Values

/** A parsed value: numbers, strings/tokens, arrays and tuples (JS arrays), dictionaries, None. */
type Value = number | string | boolean | null | Value[] | Tuple | Dict | Ref | NumArray;

/** A parenthesised tuple `(a, b, c)`: an array tagged so arrays and tuples stay apart. */
/**
 * A list of numbers or of equal-size tuples of numbers (`[1, 2]`, `[(0, 1, 2), ...]`), the bulk
 * of a mesh: parsed straight into a typed array instead of one object per element.
 */
class NumArray {
  constructor(
    readonly values: Float64Array,
    /** 0 for a list of numbers, else the tuple size. */
    readonly arity: number,
  ) {}
  get count(): number {
    return this.arity === 0 ? this.values.length : this.values.length / this.arity;
  }
}

class Tuple {
  constructor(readonly items: Value[]) {}
}
class Dict {
  constructor(readonly entries: Map<string, Value>) {}
}
/** `</path>`, `@asset@`, or a bare identifier (a token written without quotes). */
class Ref {
  constructor(
    readonly kind: 'path' | 'asset' | 'word',
    readonly text: string,
  ) {}
}

interface TimeSample {
  time: number;
  value: Value;
  line: number;
}

interface Property {
  name: string;
  line: number;
  /** Declared type name without `[]` (`point3f`, `int`, `token`; `rel` for relationships). */
  type: string;
  isArray: boolean;
  uniform: boolean;
  /** The default value (`= ...`); undefined when not authored, null when blocked (`None`). */
  value?: Value;
  valueLine: number;
  samples?: TimeSample[];
  metadata: Map<string, Value>;
}

interface PrimSpec {
  specifier: 'def' | 'over' | 'class';
  typeName: string;
  name: string;
  path: string;
  line: number;
  metadata: Map<string, Value>;
  /** Metadata keys written as list operations (`prepend references = ...`). */
  arcs: { key: string; line: number }[];
  properties: Map<string, Property>;
  children: PrimSpec[];
  /** Line of the first `variantSet` in the body, 0 when none. */
  variantLine: number;
}

interface Layer {
  metadata: Map<string, Value>;
  metadataLines: Map<string, number>;
  prims: PrimSpec[];
}

// ---------------------------------------------------------------------------------------
// Parser

const LF = 10,
  CR = 13,
  SPACE = 32,
  TAB = 9,
  HASH = 35;

function isIdentStart(c: number): boolean {
  return (c >= 65 && c <= 90) || (c >= 97 && c <= 122) || c === 95;
}
function isIdentChar(c: number): boolean {
  return isIdentStart(c) || (c >= 48 && c <= 57);
}
function isDigit(c: number): boolean {
  return c >= 48 && c <= 57;
}

/** Metadata that would bring in other layers or prims: not followed (an error on a read prim). */
const COMPOSITION_KEYS = new Set(['references', 'payload', 'inherits', 'specializes', 'subLayers']);
const LIST_OPS = new Set(['prepend', 'append', 'add', 'delete', 'reorder']);
const NUMBER_WORDS: Record<string, number> = { inf: Infinity, '-inf': -Infinity, nan: NaN };

class Parser {
  private p = 0;
  private line = 1;

  constructor(
    private readonly s: string,
    private readonly file: string | undefined,
  ) {
    if (s.charCodeAt(0) === 0xfeff) this.p = 1;
  }

  fail(detail: string, line = this.line): never {
    throw new CcError('parse', detail, this.file !== undefined ? { file: this.file, line } : { line });
  }

  // ---- characters

  /** Skips whitespace and `#` comments (to the end of the line). */
  private ws(): void {
    const s = this.s;
    for (;;) {
      const c = s.charCodeAt(this.p);
      if (c === LF) {
        this.line++;
        this.p++;
      } else if (c === SPACE || c === TAB || c === CR || c === 11 || c === 12) this.p++;
      else if (c === HASH) {
        while (this.p < s.length && s.charCodeAt(this.p) !== LF) this.p++;
      } else return;
    }
  }

  private peek(): number {
    this.ws();
    return this.s.charCodeAt(this.p);
  }

  private eat(ch: string): boolean {
    if (this.peek() === ch.charCodeAt(0)) {
      this.p++;
      return true;
    }
    return false;
  }

  private expect(ch: string, what: string): void {
    if (!this.eat(ch)) this.fail(`expected '${ch}' ${what}, found ${this.describeNext()}`);
  }

  private describeNext(): string {
    this.ws();
    if (this.p >= this.s.length) return 'the end of the file';
    let e = this.p;
    while (e < this.s.length && e - this.p < 24 && !/\s/.test(this.s[e]!)) e++;
    return `'${this.s.slice(this.p, e)}'`;
  }

  /** An identifier, namespaced with `:` (`primvars:st:indices`); null when none is next. */
  private ident(): string | null {
    this.ws();
    const s = this.s;
    const start = this.p;
    if (!isIdentStart(s.charCodeAt(start))) return null;
    let p = start + 1;
    for (;;) {
      const c = s.charCodeAt(p);
      if (isIdentChar(c)) p++;
      else if (c === 58 && isIdentStart(s.charCodeAt(p + 1)))
        p += 2; // ':' followed by a name
      else break;
    }
    this.p = p;
    return s.slice(start, p);
  }

  private peekIdent(): string | null {
    const p = this.p,
      line = this.line;
    const id = this.ident();
    this.p = p;
    this.line = line;
    return id;
  }

  private needIdent(what: string): string {
    const id = this.ident();
    if (id === null) this.fail(`expected ${what}, found ${this.describeNext()}`);
    return id;
  }

  private string(): string {
    const s = this.s;
    const q = s[this.p]!;
    const triple = s.startsWith(q + q + q, this.p);
    const startLine = this.line;
    this.p += triple ? 3 : 1;
    let out = '';
    for (;;) {
      if (this.p >= s.length) this.fail('unterminated string', startLine);
      const c = s[this.p]!;
      if (c === '\\') {
        const n = s[this.p + 1];
        out += n === 'n' ? '\n' : n === 't' ? '\t' : n === 'r' ? '\r' : (n ?? '');
        this.p += 2;
        continue;
      }
      if (triple ? s.startsWith(q + q + q, this.p) : c === q) {
        this.p += triple ? 3 : 1;
        return out;
      }
      if (c === '\n') {
        if (!triple) this.fail('unterminated string (a newline inside a quoted string)', startLine);
        this.line++;
      }
      out += c;
      this.p++;
    }
  }

  private number(): number {
    const s = this.s;
    const start = this.p;
    let p = start;
    if (s[p] === '-' || s[p] === '+') p++;
    if (s.startsWith('inf', p) && !isIdentChar(s.charCodeAt(p + 3))) {
      this.p = p + 3;
      return s[start] === '-' ? -Infinity : Infinity;
    }
    if (s.startsWith('nan', p) && !isIdentChar(s.charCodeAt(p + 3))) {
      this.p = p + 3;
      return NaN;
    }
    while (isDigit(s.charCodeAt(p))) p++;
    if (s[p] === '.') {
      p++;
      while (isDigit(s.charCodeAt(p))) p++;
    }
    if (s[p] === 'e' || s[p] === 'E') {
      let q = p + 1;
      if (s[q] === '-' || s[q] === '+') q++;
      if (isDigit(s.charCodeAt(q))) {
        p = q;
        while (isDigit(s.charCodeAt(p))) p++;
      }
    }
    const t = s.slice(start, p);
    const x = Number(t);
    if (t === '' || t === '-' || t === '+' || t === '.' || Number.isNaN(x)) this.fail(`malformed number '${t || s[start]}'`);
    this.p = p;
    return x;
  }

  // ---- values

  /**
   * `[...]` of numbers or of equal-size number tuples into a NumArray; null (position
   * restored) when the list holds anything else, for the general parser.
   */
  private numArray(): NumArray | null {
    const s = this.s;
    const p0 = this.p,
      line0 = this.line;
    this.p++; // [
    let buf = new Float64Array(64);
    let n = 0;
    let arity = -1;
    const push = (x: number) => {
      if (n === buf.length) {
        const b = new Float64Array(buf.length * 2);
        b.set(buf);
        buf = b;
      }
      buf[n++] = x;
    };
    // A number starts here: a digit, sign or point, or the words inf / nan.
    const isNum = (c: number) =>
      isDigit(c) ||
      c === 45 ||
      c === 43 ||
      c === 46 ||
      ((c === 105 || c === 110) && (s.startsWith('inf', this.p) || s.startsWith('nan', this.p)));
    const giveUp = (): null => {
      this.p = p0;
      this.line = line0;
      return null;
    };
    for (;;) {
      let c = this.peek();
      if (c === 93 /* ] */) {
        this.p++;
        break;
      }
      if (c === 40 /* ( */) {
        this.p++;
        let k = 0;
        for (;;) {
          c = this.peek();
          if (!isNum(c)) return giveUp();
          push(this.number());
          k++;
          c = this.peek();
          if (c === 44) this.p++;
          else if (c === 41) {
            this.p++;
            break;
          } else return giveUp();
          if (this.peek() === 41) {
            this.p++;
            break;
          }
        }
        if (arity === -1) arity = k;
        else if (arity !== k) return giveUp(); // mixed sizes: the general parser reports them
      } else if (isNum(c)) {
        if (arity > 0) return giveUp();
        arity = 0;
        push(this.number());
      } else return giveUp();
      c = this.peek();
      if (c === 44) this.p++;
      else if (c !== 93) return giveUp();
    }
    return new NumArray(buf.slice(0, n), Math.max(arity, 0));
  }

  value(): Value {
    const c = this.peek();
    const s = this.s;
    if (c === 91 /* [ */) {
      const fast = this.numArray();
      if (fast) return fast;
      this.p++;
      const items: Value[] = [];
      while (!this.eat(']')) {
        items.push(this.value());
        if (!this.eat(',')) {
          this.expect(']', 'to close the list');
          break;
        }
      }
      return items;
    }
    if (c === 40 /* ( */) {
      this.p++;
      const items: Value[] = [];
      while (!this.eat(')')) {
        items.push(this.value());
        if (!this.eat(',')) {
          this.expect(')', 'to close the tuple');
          break;
        }
      }
      return new Tuple(items);
    }
    if (c === 123 /* { */) return this.dictionary();
    if (c === 34 || c === 39) return this.string();
    if (c === 64 /* @ */) {
      const triple = s.startsWith('@@@', this.p);
      const close = s.indexOf(triple ? '@@@' : '@', this.p + (triple ? 3 : 1));
      if (close < 0) this.fail('unterminated asset path');
      const text = s.slice(this.p + (triple ? 3 : 1), close);
      this.p = close + (triple ? 3 : 1);
      return new Ref('asset', text);
    }
    if (c === 60 /* < */) {
      const close = s.indexOf('>', this.p);
      if (close < 0) this.fail('unterminated path');
      const text = s.slice(this.p + 1, close);
      this.p = close + 1;
      return new Ref('path', text);
    }
    if (isDigit(c) || c === 45 || c === 43 || c === 46) return this.number();
    const id = this.ident();
    if (id === null) this.fail(`expected a value, found ${this.describeNext()}`);
    if (id === 'None') return null;
    if (id === 'true') return true;
    if (id === 'false') return false;
    if (id in NUMBER_WORDS) return NUMBER_WORDS[id]!;
    return new Ref('word', id);
  }

  /** `{ [type] key = value ... }` (metadata dictionaries, `variants = {...}`). */
  private dictionary(): Dict {
    this.expect('{', 'to open a dictionary');
    const entries = new Map<string, Value>();
    while (!this.eat('}')) {
      let key: string;
      const c = this.peek();
      if (c === 34 || c === 39) key = this.string();
      else {
        key = this.needIdent('a dictionary entry');
        if (this.eat('[')) this.expect(']', 'after the type name');
        const c2 = this.peek();
        if (c2 === 34 || c2 === 39) key = this.string();
        else if (c2 !== 61) key = this.needIdent('a dictionary key');
      }
      this.expect('=', `after dictionary key '${key}'`);
      entries.set(key, this.value());
      this.eat(';');
      this.eat(',');
    }
    return new Dict(entries);
  }

  /** `( key = value \n ... )`: metadata; bare strings are `doc`. */
  private metadata(arcs?: { key: string; line: number }[]): Map<string, Value> {
    const out = new Map<string, Value>();
    if (!this.eat('(')) return out;
    while (!this.eat(')')) {
      const c = this.peek();
      if (c === 34 || c === 39) {
        out.set('doc', this.string());
        continue;
      }
      const line = this.line;
      let key = this.needIdent('a metadata field or )');
      let listOp = false;
      if (LIST_OPS.has(key)) {
        const next = this.peekIdent();
        if (next !== null) {
          key = this.needIdent('a metadata field');
          listOp = true;
        }
      }
      if (this.eat('=')) out.set(key, this.value());
      else out.set(key, true);
      if (arcs && (listOp || COMPOSITION_KEYS.has(key))) arcs.push({ key, line });
      this.eat(';');
    }
    return out;
  }

  // ---- layer, prims, properties

  layer(): Layer {
    const s = this.s;
    const header = /^#usda[ \t]+([0-9.]+)/.exec(s.slice(this.p, this.p + 40));
    if (!header) {
      if (s.startsWith('PXR-USDC', this.p)) throw crateError(this.file);
      this.fail("not a USD text file: the first line must be '#usda 1.0'", 1);
    }
    while (this.p < s.length && s.charCodeAt(this.p) !== LF) this.p++;
    const metadataLines = new Map<string, number>();
    const metadata = new Map<string, Value>();
    if (this.peek() === 40) {
      // Remember each field's line (for errors about upAxis and the like).
      this.p++;
      while (!this.eat(')')) {
        const c = this.peek();
        if (c === 34 || c === 39) {
          metadata.set('doc', this.string());
          continue;
        }
        const line = this.line;
        let key = this.needIdent('a layer metadata field or )');
        if (LIST_OPS.has(key) && this.peekIdent() !== null) key = this.needIdent('a metadata field');
        this.expect('=', `after layer metadata '${key}'`);
        metadata.set(key, this.value());
        metadataLines.set(key, line);
        this.eat(';');
      }
    }
    const prims: PrimSpec[] = [];
    const names = new Set<string>();
    for (;;) {
      this.ws();
      if (this.p >= s.length) break;
      prims.push(this.prim('', names));
    }
    return { metadata, metadataLines, prims };
  }

  private prim(parentPath: string, siblings: Set<string>): PrimSpec {
    const line = this.line;
    const spec = this.ident();
    if (spec !== 'def' && spec !== 'over' && spec !== 'class') {
      this.fail(`expected a prim ('def', 'over' or 'class'), found ${spec !== null ? `'${spec}'` : this.describeNext()}`);
    }
    let typeName = '';
    if (this.peek() !== 34 && this.peek() !== 39) typeName = this.needIdent('a prim type name or the prim name in quotes');
    const c = this.peek();
    if (c !== 34 && c !== 39) this.fail(`expected the prim name in quotes, found ${this.describeNext()}`);
    const name = this.string();
    if (!/^[A-Za-z_][A-Za-z0-9_]*$/.test(name)) this.fail(`invalid prim name '${name}'`);
    if (siblings.has(name)) this.fail(`duplicate prim '${name}' under ${parentPath || '/'}`);
    siblings.add(name);
    const path = `${parentPath}/${name}`;
    const arcs: { key: string; line: number }[] = [];
    const metadata = this.metadata(arcs);
    const prim: PrimSpec = {
      specifier: spec,
      typeName,
      name,
      path,
      line,
      metadata,
      arcs,
      properties: new Map(),
      children: [],
      variantLine: 0,
    };
    this.expect('{', `to open the body of prim ${path}`);
    this.body(prim);
    return prim;
  }

  /** Prim body up to and including its closing `}`. */
  private body(prim: PrimSpec): void {
    const childNames = new Set<string>();
    for (;;) {
      if (this.eat('}')) return;
      this.ws();
      if (this.p >= this.s.length) this.fail(`prim ${prim.path} (line ${prim.line}) is not closed: missing '}'`);
      const line = this.line;
      const word = this.peekIdent();
      if (word === 'def' || word === 'over' || word === 'class') {
        prim.children.push(this.prim(prim.path, childNames));
      } else if (word === 'variantSet') {
        this.ident();
        if (prim.variantLine === 0) prim.variantLine = line;
        this.value(); // its name
        this.expect('=', 'after the variant set name');
        this.expect('{', 'to open the variant set');
        while (!this.eat('}')) {
          this.value(); // variant name
          this.metadata();
          this.expect('{', 'to open the variant');
          // Variant bodies are parsed (so errors are found) and not used.
          this.body({ ...prim, path: prim.path, properties: new Map(), children: [], metadata: new Map(), arcs: [] });
        }
      } else if (word === 'reorder') {
        this.ident();
        this.needIdent("'nameChildren' or 'properties'");
        this.expect('=', 'after reorder');
        this.value();
      } else {
        this.property(prim);
      }
      this.eat(';');
    }
  }

  private property(prim: PrimSpec): void {
    const line = this.line;
    let word = this.needIdent('a property, a child prim or }');
    let listOp = false;
    if (LIST_OPS.has(word)) {
      listOp = true;
      word = this.needIdent('a property after the list operation');
    }
    if (word === 'custom') word = this.needIdent('a property type after custom');
    let uniform = false;
    if (word === 'uniform' || word === 'varying' || word === 'config') {
      uniform = word === 'uniform';
      word = this.needIdent('a property type');
    }
    if (word === 'rel') {
      const name = this.needIdent('the relationship name');
      let value: Value | undefined;
      if (this.s.charCodeAt(this.p) === 46) {
        this.p++;
        this.needIdent('a relationship field');
      }
      if (this.eat('=')) value = this.value();
      const metadata = this.metadata();
      prim.properties.set(name, {
        name,
        line,
        type: 'rel',
        isArray: false,
        uniform,
        ...(value !== undefined ? { value } : {}),
        valueLine: line,
        metadata,
      });
      return;
    }
    if (listOp) this.fail(`list operation '${word}' on an attribute: only relationships and metadata take list operations`);
    const type = word;
    let isArray = false;
    if (this.s.charCodeAt(this.p) === 91 /* [ right after the type */) {
      this.p++;
      this.expect(']', `after '${type}['`);
      isArray = true;
    }
    const name = this.needIdent(`the attribute name after '${type}${isArray ? '[]' : ''}'`);
    let field = '';
    if (this.s.charCodeAt(this.p) === 46 /* . */) {
      this.p++;
      field = this.needIdent(`a field after '${name}.'`);
      if (field !== 'timeSamples' && field !== 'connect' && field !== 'default' && field !== 'spline') {
        this.fail(`unknown attribute field '${name}.${field}'`);
      }
    }
    const existing = prim.properties.get(name);
    const prop: Property = existing ?? { name, line, type, isArray, uniform, valueLine: line, metadata: new Map() };
    if (existing && (existing.type !== type || existing.isArray !== isArray)) {
      this.fail(
        `attribute '${name}' of prim ${prim.path} declared again with another type (line ${existing.line}: ${existing.type}${existing.isArray ? '[]' : ''})`,
      );
    }
    if (field === 'timeSamples') {
      this.expect('=', `after '${name}.timeSamples'`);
      prop.samples = this.timeSamples(name);
    } else if (field === 'connect' || field === 'spline') {
      this.expect('=', `after '${name}.${field}'`);
      this.value();
      if (field === 'spline')
        this.fail(`attribute '${name}' of prim ${prim.path}: splines are not supported (bake them to time samples)`, line);
    } else if (this.eat('=')) {
      if (existing?.value !== undefined)
        this.fail(`attribute '${name}' of prim ${prim.path} has two default values (line ${existing.valueLine})`);
      prop.valueLine = this.line;
      prop.value = this.value();
    }
    for (const [k, v] of this.metadata()) prop.metadata.set(k, v);
    prim.properties.set(name, prop);
  }

  private timeSamples(name: string): TimeSample[] {
    this.expect('{', `to open the time samples of '${name}'`);
    const out: TimeSample[] = [];
    while (!this.eat('}')) {
      const line = this.line;
      const c = this.peek();
      if (!(isDigit(c) || c === 45 || c === 43 || c === 46))
        this.fail(`expected a time code in the time samples of '${name}', found ${this.describeNext()}`);
      const time = this.number();
      if (!Number.isFinite(time)) this.fail(`time code ${time} of '${name}' is not finite`);
      this.expect(':', 'after the time code');
      const valueLine = this.line;
      const value = this.value();
      if (out.length && out[out.length - 1]!.time >= time) {
        const dup = out.find((t) => t.time === time);
        if (dup) this.fail(`time code ${time} of '${name}' appears twice (line ${dup.line})`, line);
      }
      out.push({ time, value, line: valueLine });
      if (!this.eat(',')) {
        this.expect('}', 'to close the time samples');
        break;
      }
    }
    out.sort((a, b) => a.time - b.time);
    return out;
  }
}

// ---------------------------------------------------------------------------------------
// Stage: traversal, value resolution, mesh mapping

const BOUNDARY: Record<string, BoundaryInterpolation> = { none: 'none', edgeOnly: 'edge-only', edgeAndCorner: 'edge-and-corner' };
const FVAR: Record<string, FaceVaryingInterpolation> = {
  none: 'none',
  cornersOnly: 'corners-only',
  cornersPlus1: 'corners-plus1',
  cornersPlus2: 'corners-plus2',
  boundaries: 'boundaries',
  all: 'all',
};
const TRIANGLES: Record<string, TriangleSubdivision> = { catmullClark: 'catmark', smooth: 'smooth' };

/** Row-vector 4×4 (USD's convention: p' = p · M, translation in the last row), row-major. */
type Mat4 = Float64Array;

function identity(): Mat4 {
  const m = new Float64Array(16);
  m[0] = m[5] = m[10] = m[15] = 1;
  return m;
}

function mul(a: Mat4, b: Mat4): Mat4 {
  const o = new Float64Array(16);
  for (let i = 0; i < 4; i++) {
    for (let j = 0; j < 4; j++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[4 * i + k]! * b[4 * k + j]!;
      o[4 * i + j] = s;
    }
  }
  return o;
}

function isIdentity(m: Mat4): boolean {
  for (let i = 0; i < 16; i++) if (m[i] !== (i % 5 === 0 ? 1 : 0)) return false;
  return true;
}

/** Inverse by Gauss-Jordan with partial pivoting; null when singular. */
function invert(m: Mat4): Mat4 | null {
  const a = Float64Array.from(m);
  const inv = identity();
  for (let c = 0; c < 4; c++) {
    let piv = c;
    for (let r = c + 1; r < 4; r++) if (Math.abs(a[4 * r + c]!) > Math.abs(a[4 * piv + c]!)) piv = r;
    const pv = a[4 * piv + c]!;
    if (pv === 0 || !Number.isFinite(pv)) return null;
    for (let k = 0; k < 4; k++) {
      [a[4 * c + k], a[4 * piv + k]] = [a[4 * piv + k]!, a[4 * c + k]!];
      [inv[4 * c + k], inv[4 * piv + k]] = [inv[4 * piv + k]!, inv[4 * c + k]!];
    }
    for (let k = 0; k < 4; k++) {
      a[4 * c + k]! /= pv;
      inv[4 * c + k]! /= pv;
    }
    for (let r = 0; r < 4; r++) {
      if (r === c) continue;
      const f = a[4 * r + c]!;
      if (f === 0) continue;
      for (let k = 0; k < 4; k++) {
        a[4 * r + k]! -= f * a[4 * c + k]!;
        inv[4 * r + k]! -= f * inv[4 * c + k]!;
      }
    }
  }
  return inv;
}

function det3(m: Mat4): number {
  return m[0]! * (m[5]! * m[10]! - m[6]! * m[9]!) - m[1]! * (m[4]! * m[10]! - m[6]! * m[8]!) + m[2]! * (m[4]! * m[9]! - m[5]! * m[8]!);
}

/** Rotation about one axis by `deg` degrees, row-vector form (counter-clockwise, right-handed). */
function rotation(axis: 0 | 1 | 2, deg: number): Mat4 {
  const m = identity();
  const r = (deg * Math.PI) / 180;
  const c = Math.cos(r),
    s = Math.sin(r);
  const i = (axis + 1) % 3,
    j = (axis + 2) % 3;
  // Column form: R[i][i] = c, R[i][j] = -s, R[j][i] = s, R[j][j] = c; row form is its transpose.
  m[4 * i + i] = c;
  m[4 * i + j] = s;
  m[4 * j + i] = -s;
  m[4 * j + j] = c;
  return m;
}

/** Unit quaternion (w, x, y, z) as a row-vector rotation matrix. */
function quatMatrix(w: number, x: number, y: number, z: number): Mat4 {
  const n = Math.hypot(w, x, y, z) || 1;
  w /= n;
  x /= n;
  y /= n;
  z /= n;
  const m = identity();
  // Column form R, stored transposed.
  m[0] = 1 - 2 * (y * y + z * z);
  m[4] = 2 * (x * y - w * z);
  m[8] = 2 * (x * z + w * y);
  m[1] = 2 * (x * y + w * z);
  m[5] = 1 - 2 * (x * x + z * z);
  m[9] = 2 * (y * z - w * x);
  m[2] = 2 * (x * z - w * y);
  m[6] = 2 * (y * z + w * x);
  m[10] = 1 - 2 * (x * x + y * y);
  return m;
}

/** The three single-axis rotations of `rotateABC`, applied A first (row-vector product A·B·C). */
const EULER_ORDERS: Record<string, [0 | 1 | 2, 0 | 1 | 2, 0 | 1 | 2]> = {
  rotateXYZ: [0, 1, 2],
  rotateXZY: [0, 2, 1],
  rotateYXZ: [1, 0, 2],
  rotateYZX: [1, 2, 0],
  rotateZXY: [2, 0, 1],
  rotateZYX: [2, 1, 0],
};

const FLOAT_TYPES = new Set([
  'float',
  'half',
  'point3f',
  'vector3f',
  'normal3f',
  'color3f',
  'float2',
  'float3',
  'float4',
  'texCoord2f',
  'texCoord2h',
  'quatf',
  'quath',
  'half2',
  'half3',
  'point3h',
  'vector3h',
  'normal3h',
  'color3h',
]);
const DOUBLE_TYPES = new Set([
  'double',
  'point3d',
  'vector3d',
  'normal3d',
  'color3d',
  'double2',
  'double3',
  'double4',
  'texCoord2d',
  'quatd',
  'matrix4d',
  'timecode',
]);
const INT_TYPES = new Set(['int', 'uint', 'int64', 'uint64', 'uchar']);
const STRING_TYPES = new Set(['token', 'string']);

/** Components per element of a type name (`point3f` 3, `texCoord2f` 2, `matrix4d` 16). */
function arity(type: string): number {
  if (type === 'matrix4d') return 16;
  if (type.startsWith('quat')) return 4;
  const m = /(\d)[fdh]?$/.exec(type);
  if (m && !INT_TYPES.has(type)) return Number(m[1]);
  return 1;
}

class StageReader {
  private readonly warnings: UsdaWarning[] = [];
  private readonly warned = new Set<string>();
  private readonly time: number | undefined;

  constructor(
    private readonly layer: Layer,
    private readonly file: string | undefined,
    private readonly options: UsdaParseOptions,
  ) {
    this.time = options.time;
  }

  private fail(detail: string, line: number, prim?: string, kind: 'parse' | 'geometry' | 'option' = 'parse'): never {
    const msg = prim !== undefined ? `prim ${prim}: ${detail}` : detail;
    throw new CcError(kind, msg, this.file !== undefined ? { file: this.file, line } : { line });
  }

  private warn(key: string, line: number, message: string): void {
    if (this.warned.has(key)) return;
    this.warned.add(key);
    this.warnings.push({ line, message });
  }

  read(): UsdaParseResult {
    const stage = this.stageInfo();
    const meshes: { prim: PrimSpec; world: Mat4 }[] = [];
    const all: string[] = [];
    let selectedFound = this.options.prim === undefined;
    const want = this.options.prim;
    if (want !== undefined && !/^\/[A-Za-z_][A-Za-z0-9_]*(\/[A-Za-z_][A-Za-z0-9_]*)*$/.test(want)) {
      throw new CcError(
        'option',
        `--prim must be an absolute prim path like /World/Mesh, got '${want}'`,
        this.file !== undefined ? { file: this.file } : {},
      );
    }
    const visit = (prim: PrimSpec, parent: Mat4, defined: boolean, selected: boolean): void => {
      const active = prim.metadata.get('active') !== false;
      const isDefined = defined && prim.specifier === 'def' && active;
      if (prim.specifier === 'def' && defined && !active)
        this.warn(`inactive${prim.path}`, prim.line, `prim ${prim.path} is inactive (active = false): skipped with its children`);
      for (const arc of prim.arcs) {
        if (COMPOSITION_KEYS.has(arc.key) && isDefined) {
          this.fail(
            `composition arc '${arc.key}' is not supported (ccsubdiv reads one self-contained layer; flatten the stage first: usdcat --flatten in.usd -o out.usda)`,
            arc.line,
            prim.path,
          );
        }
      }
      if (prim.variantLine && isDefined) {
        this.warn(
          `variant${prim.path}`,
          prim.variantLine,
          `prim ${prim.path}: variant sets are not applied (flatten the stage first: usdcat --flatten in.usd -o out.usda)`,
        );
      }
      const here = selected || prim.path === want;
      if (prim.path === want) selectedFound = true;
      const world = isDefined ? this.worldTransform(prim, parent) : parent;
      if (isDefined && prim.typeName === 'Mesh') {
        all.push(prim.path);
        if (here) meshes.push({ prim, world });
      }
      for (const c of prim.children) visit(c, world, isDefined, here);
    };
    for (const p of this.layer.prims) visit(p, identity(), true, want === undefined);
    if (!selectedFound) {
      throw new CcError(
        'option',
        `no prim ${want} in the stage (its meshes: ${all.length ? all.join(', ') : 'none'})`,
        this.file !== undefined ? { file: this.file } : {},
      );
    }
    if (meshes.length === 0) {
      const where = want !== undefined ? ` at or below ${want}` : '';
      throw new CcError(
        'parse',
        `no defined Mesh prim${where} in the stage${want !== undefined && all.length ? ` (its meshes: ${all.join(', ')})` : ''}`,
        this.file !== undefined ? { file: this.file } : {},
      );
    }
    const parts = meshes.map((m) => this.mesh(m.prim, m.world));
    return this.merge(parts, stage);
  }

  private stageInfo(): UsdStageInfo {
    const md = this.layer.metadata;
    const line = (k: string) => this.layer.metadataLines.get(k) ?? 1;
    const up = md.get('upAxis');
    let upAxis: 'Y' | 'Z' = 'Y';
    if (up !== undefined) {
      const t = typeof up === 'string' ? up : up instanceof Ref && up.kind === 'word' ? up.text : '';
      if (t !== 'Y' && t !== 'Z') this.fail(`upAxis must be "Y" or "Z", got ${show(up)}`, line('upAxis'));
      upAxis = t;
    }
    const mpu = md.get('metersPerUnit');
    if (mpu !== undefined && !(typeof mpu === 'number' && mpu > 0 && Number.isFinite(mpu))) {
      this.fail(`metersPerUnit must be a positive number, got ${show(mpu)}`, line('metersPerUnit'));
    }
    const info: UsdStageInfo = {
      upAxis,
      upAxisAuthored: up !== undefined,
      metersPerUnit: typeof mpu === 'number' ? mpu : 0.01,
      metersPerUnitAuthored: mpu !== undefined,
    };
    const dp = md.get('defaultPrim');
    if (typeof dp === 'string') info.defaultPrim = dp;
    const st = md.get('startTimeCode');
    if (typeof st === 'number') info.startTimeCode = st;
    const et = md.get('endTimeCode');
    if (typeof et === 'number') info.endTimeCode = et;
    if (md.has('subLayers')) {
      this.fail(
        'subLayers are not supported (ccsubdiv reads one self-contained layer; flatten the stage first: usdcat --flatten in.usd -o out.usda)',
        line('subLayers'),
      );
    }
    return info;
  }

  // ---- value resolution

  /**
   * The property's value at the requested time: with `time`, its time samples (linear
   * between samples for floating-point types, held otherwise; held before the first and after
   * the last) or, without samples, its default. Without `time`: the default; an attribute
   * with samples and no default is read at the stage's startTimeCode (else its first sample),
   * with a warning naming the time used.
   */
  private resolve(prim: PrimSpec, prop: Property): { value: Value; line: number } | undefined {
    const samples = prop.samples;
    let t = this.time;
    if (!samples || samples.length === 0) {
      if (prop.value === undefined || prop.value === null) return undefined;
      return { value: prop.value, line: prop.valueLine };
    }
    if (t === undefined) {
      if (prop.value !== undefined && prop.value !== null) return { value: prop.value, line: prop.valueLine };
      const start = this.layer.metadata.get('startTimeCode');
      t = typeof start === 'number' ? start : samples[0]!.time;
      this.warn(
        `time${prim.path}.${prop.name}`,
        prop.line,
        `prim ${prim.path}: '${prop.name}' has time samples and no default value: read at time ${t} (${typeof start === 'number' ? "the stage's startTimeCode" : 'its first sample'}); pass a time to choose another`,
      );
    }
    let i = 0;
    while (i < samples.length && samples[i]!.time <= t) i++;
    // samples[i - 1].time <= t < samples[i].time
    if (i === 0) return sampleValue(samples[0]!);
    const a = samples[i - 1]!;
    if (a.time === t || i === samples.length) return sampleValue(a);
    const b = samples[i]!;
    const lerpable = FLOAT_TYPES.has(prop.type) || DOUBLE_TYPES.has(prop.type);
    if (!lerpable || a.value === null || b.value === null) return sampleValue(a);
    const w = (t - a.time) / (b.time - a.time);
    const va = flattenNumbers(a.value),
      vb = flattenNumbers(b.value);
    if (va === null || vb === null || va.length !== vb.length) return sampleValue(a);
    if (prop.type.startsWith('quat') && va.length === 4) return { value: new Tuple(slerp(va, vb, w)), line: a.line };
    const out: number[] = new Array(va.length);
    for (let k = 0; k < va.length; k++) out[k] = va[k]! + (vb[k]! - va[k]!) * w;
    return { value: rebuild(a.value, out), line: a.line };
  }

  private prop(prim: PrimSpec, name: string): Property | undefined {
    const p = prim.properties.get(name);
    if (p && p.type === 'rel') this.fail(`'${name}' must be an attribute, not a relationship`, p.line, prim.path);
    return p;
  }

  /** A typed array attribute's flat numbers, checked: type family, arity, element count. */
  private numbers(
    prim: PrimSpec,
    name: string,
    want: { types: Set<string> | 'int'; arity?: number; array?: boolean },
  ): { values: number[]; line: number; prop: Property } | undefined {
    const p = this.prop(prim, name);
    if (!p) return undefined;
    const isInt = want.types === 'int';
    const typeOk = isInt ? INT_TYPES.has(p.type) : (want.types as Set<string>).has(p.type);
    const array = want.array ?? true;
    if (!typeOk || p.isArray !== array || (want.arity !== undefined && arity(p.type) !== want.arity)) {
      this.fail(
        `'${name}' has type ${p.type}${p.isArray ? '[]' : ''}, expected ${describeTypes(want.types, want.arity, array)}`,
        p.line,
        prim.path,
      );
    }
    const r = this.resolve(prim, p);
    if (!r) return undefined;
    const k = arity(p.type);
    const values: number[] = [];
    const bad: (detail: string) => never = (detail) => this.fail(`'${name}': ${detail}`, r.line, prim.path);
    const scalar = (x: Value, at: string): number => {
      if (typeof x !== 'number') bad(`${at} is ${show(x)}, expected a number`);
      if (isInt && !Number.isInteger(x)) bad(`${at} is ${x}, expected an integer`);
      return FLOAT_TYPES.has(p.type) ? Math.fround(x) : x;
    };
    const element = (x: Value, at: string): void => {
      if (k === 1) {
        values.push(scalar(x, at));
        return;
      }
      if (p.type === 'matrix4d') {
        if (!(x instanceof Tuple) || x.items.length !== 4) bad(`${at} must be a matrix ((a, b, c, d), ... 4 rows)`);
        x.items.forEach((row, i) => {
          if (!(row instanceof Tuple) || row.items.length !== 4) bad(`${at} row ${i} must be a tuple of 4 numbers`);
          for (const y of row.items) values.push(scalar(y, at));
        });
        return;
      }
      if (!(x instanceof Tuple) || x.items.length !== k) bad(`${at} is ${show(x)}, expected a tuple of ${k} numbers`);
      for (const y of x.items) values.push(scalar(y, at));
    };
    const v = r.value;
    if (array && v instanceof NumArray && p.type !== 'matrix4d') {
      const width = v.arity === 0 ? 1 : v.arity;
      if (v.count > 0 && width !== k) {
        bad(
          `element 0 is ${v.arity === 0 ? String(v.values[0]) : `a tuple of ${v.arity}`}, expected ${k === 1 ? 'a number' : `a tuple of ${k} numbers`}`,
        );
      }
      const f = FLOAT_TYPES.has(p.type);
      for (let i = 0; i < v.values.length; i++) {
        const x = v.values[i]!;
        if (isInt && !Number.isInteger(x)) bad(`element ${Math.floor(i / width)} is ${x}, expected an integer`);
        values.push(f ? Math.fround(x) : x);
      }
    } else if (array) {
      if (!Array.isArray(v)) bad(`expected a list [...], got ${show(v)}`);
      v.forEach((x, i) => element(x, `element ${i}`));
    } else element(v, 'the value');
    return { values, line: r.line, prop: p };
  }

  private token(prim: PrimSpec, name: string, allowed: readonly string[]): { value: string; line: number } | undefined {
    const p = this.prop(prim, name);
    if (!p) return undefined;
    if (!STRING_TYPES.has(p.type) || p.isArray)
      this.fail(`'${name}' has type ${p.type}${p.isArray ? '[]' : ''}, expected token`, p.line, prim.path);
    const r = this.resolve(prim, p);
    if (!r) return undefined;
    const v = r.value;
    if (typeof v !== 'string') this.fail(`'${name}' is ${show(v)}, expected a quoted token`, r.line, prim.path);
    if (!allowed.includes(v))
      this.fail(`'${name}' is "${v}", expected one of ${allowed.map((a) => `"${a}"`).join(', ')}`, r.line, prim.path);
    return { value: v, line: r.line };
  }

  // ---- transforms

  /** The prim's local transform (its xformOpOrder) composed with its parent's. */
  private worldTransform(prim: PrimSpec, parent: Mat4): Mat4 {
    const orderProp = prim.properties.get('xformOpOrder');
    for (const name of prim.properties.keys()) {
      if (name.startsWith('xformOp:') && !orderProp) {
        this.warn(
          `xform${prim.path}`,
          prim.properties.get(name)!.line,
          `prim ${prim.path}: '${name}' is not listed in an xformOpOrder: not applied (as USD does)`,
        );
        break;
      }
    }
    if (!orderProp) return parent;
    if (orderProp.type !== 'token' || !orderProp.isArray)
      this.fail(`'xformOpOrder' has type ${orderProp.type}${orderProp.isArray ? '[]' : ''}, expected token[]`, orderProp.line, prim.path);
    const r = this.resolve(prim, orderProp);
    if (!r) return parent;
    if (r.value instanceof NumArray && r.value.count === 0) return parent; // []
    if (!Array.isArray(r.value)) this.fail(`'xformOpOrder' must be a list of tokens, got ${show(r.value)}`, r.line, prim.path);
    let local = identity();
    let reset = false;
    const order = r.value;
    order.forEach((entry, i) => {
      if (typeof entry !== 'string') this.fail(`'xformOpOrder' element ${i} is ${show(entry)}, expected a quoted token`, r.line, prim.path);
      if (entry === '!resetXformStack!') {
        if (i !== 0) this.fail(`'!resetXformStack!' must come first in xformOpOrder`, r.line, prim.path);
        reset = true;
        return;
      }
      const invert_ = entry.startsWith('!invert!');
      const opName = invert_ ? entry.slice(8) : entry;
      const m = /^xformOp:([A-Za-z]+)(?::[A-Za-z0-9_:]+)?$/.exec(opName);
      if (!m) this.fail(`'xformOpOrder' element ${i} '${entry}' is not an xformOp name`, r.line, prim.path);
      const op = this.prop(prim, opName);
      if (!op) this.fail(`'xformOpOrder' names '${opName}', which the prim does not have`, r.line, prim.path);
      let mat = this.opMatrix(prim, opName, m[1]!);
      if (invert_) {
        const inv = invert(mat);
        if (!inv) this.fail(`'${opName}' is singular and cannot be inverted (!invert!)`, op.line, prim.path);
        mat = inv;
      }
      // Ops apply last to first to a point: p · M_last · ... · M_first (row vectors).
      local = mul(mat, local);
    });
    return reset ? local : mul(local, parent);
  }

  private opMatrix(prim: PrimSpec, name: string, kind: string): Mat4 {
    const vec3 = new Set(['float3', 'double3', 'half3']);
    const scalarT = new Set(['float', 'double', 'half']);
    const get = (types: Set<string>, k: number, array = false): number[] => {
      const r = this.numbers(prim, name, { types, arity: k, array });
      if (!r) this.fail(`'${name}' has no value`, prim.properties.get(name)!.line, prim.path);
      return r.values;
    };
    if (kind === 'translate') {
      const [x, y, z] = get(vec3, 3);
      const m = identity();
      m[12] = x!;
      m[13] = y!;
      m[14] = z!;
      return m;
    }
    if (kind === 'scale') {
      const [x, y, z] = get(vec3, 3);
      const m = identity();
      m[0] = x!;
      m[5] = y!;
      m[10] = z!;
      return m;
    }
    if (kind === 'rotateX' || kind === 'rotateY' || kind === 'rotateZ') {
      const [a] = get(scalarT, 1);
      return rotation(kind === 'rotateX' ? 0 : kind === 'rotateY' ? 1 : 2, a!);
    }
    const euler = EULER_ORDERS[kind];
    if (euler) {
      const a = get(vec3, 3);
      // Angles are given per axis (x, y, z); the first axis of the name applies first.
      let m = identity();
      for (const axis of euler) m = mul(m, rotation(axis, a[axis]!));
      return m;
    }
    if (kind === 'orient') {
      const [w, x, y, z] = get(new Set(['quatf', 'quatd', 'quath']), 4);
      return quatMatrix(w!, x!, y!, z!);
    }
    if (kind === 'transform') {
      const v = get(new Set(['matrix4d']), 16);
      return Float64Array.from(v);
    }
    return this.fail(
      `xformOp type '${kind}' is not supported (translate, scale, rotateX/Y/Z, rotateXYZ and the other orders, orient, transform are)`,
      prim.properties.get(name)!.line,
      prim.path,
    );
  }

  // ---- mesh

  private mesh(prim: PrimSpec, world: Mat4): MeshData {
    const path = prim.path;
    const lineOf = (name: string) => prim.properties.get(name)?.line ?? prim.line;
    const scheme = this.token(prim, 'subdivisionScheme', ['catmullClark', 'loop', 'bilinear', 'none']);
    if (scheme && scheme.value !== 'catmullClark') {
      const why = scheme.value === 'none' ? 'a polygonal mesh, not a subdivision surface' : `${scheme.value} subdivision`;
      this.fail(`subdivisionScheme "${scheme.value}" (${why}) is not supported: ccsubdiv subdivides catmullClark only`, scheme.line, path);
    }
    const pts = this.numbers(prim, 'points', { types: new Set([...FLOAT_TYPES, ...DOUBLE_TYPES]), arity: 3 });
    if (!pts) this.fail(`Mesh has no 'points'${prim.properties.has('points') ? ' value at this time' : ''}`, lineOf('points'), path);
    const counts = this.numbers(prim, 'faceVertexCounts', { types: 'int' });
    const indices = this.numbers(prim, 'faceVertexIndices', { types: 'int' });
    if (!counts) this.fail(`Mesh has no 'faceVertexCounts'`, lineOf('faceVertexCounts'), path);
    if (!indices) this.fail(`Mesh has no 'faceVertexIndices'`, lineOf('faceVertexIndices'), path);
    const nv = pts.values.length / 3;
    const nf = counts.values.length;
    const faceOffsets = new Uint32Array(nf + 1);
    for (let f = 0; f < nf; f++) {
      const n = counts.values[f]!;
      if (n < 3) this.fail(`'faceVertexCounts' element ${f} is ${n}: face ${f} needs at least 3 vertices`, counts.line, path);
      faceOffsets[f + 1] = faceOffsets[f]! + n;
    }
    const nc = faceOffsets[nf]!;
    if (indices.values.length !== nc) {
      this.fail(`'faceVertexIndices' has ${indices.values.length} entries but 'faceVertexCounts' adds up to ${nc}`, indices.line, path);
    }
    const faceVertices = new Uint32Array(nc);
    for (let k = 0; k < nc; k++) {
      const v = indices.values[k]!;
      if (v < 0 || v >= nv) this.fail(`'faceVertexIndices' element ${k} is ${v}, out of range (${nv} points)`, indices.line, path);
      faceVertices[k] = v;
    }
    const orientation = this.token(prim, 'orientation', ['rightHanded', 'leftHanded']);
    const leftHanded = orientation?.value === 'leftHanded';

    const positions = new Float64Array(pts.values.length);
    const M = world;
    const identityXf = isIdentity(M);
    for (let i = 0; i < nv; i++) {
      const x = pts.values[3 * i]!,
        y = pts.values[3 * i + 1]!,
        z = pts.values[3 * i + 2]!;
      if (!(Math.abs(x) <= MAX_COORDINATE && Math.abs(y) <= MAX_COORDINATE && Math.abs(z) <= MAX_COORDINATE)) {
        throw new CcError(
          'geometry',
          `prim ${path}: 'points' element ${i} is (${x}, ${y}, ${z}): not finite or beyond ±${MAX_COORDINATE}`,
          this.file !== undefined ? { file: this.file, line: pts.line, vertex: i } : { line: pts.line, vertex: i },
        );
      }
      if (identityXf) {
        positions[3 * i] = x;
        positions[3 * i + 1] = y;
        positions[3 * i + 2] = z;
      } else {
        positions[3 * i] = x * M[0]! + y * M[4]! + z * M[8]! + M[12]!;
        positions[3 * i + 1] = x * M[1]! + y * M[5]! + z * M[9]! + M[13]!;
        positions[3 * i + 2] = x * M[2]! + y * M[6]! + z * M[10]! + M[14]!;
      }
    }
    if (!identityXf) {
      const w = M[3]! !== 0 || M[7]! !== 0 || M[11]! !== 0 || M[15]! !== 1;
      if (w)
        this.fail(`the prim's transform is projective (its last column is not (0, 0, 0, 1)): not supported`, lineOf('xformOpOrder'), path);
      for (let i = 0; i < positions.length; i++) {
        if (!(Math.abs(positions[i]!) <= MAX_COORDINATE)) {
          throw new CcError(
            'geometry',
            `prim ${path}: point ${Math.floor(i / 3)} is not finite after the prim's transform`,
            this.file !== undefined ? { file: this.file, line: prim.line, vertex: Math.floor(i / 3) } : { line: prim.line },
          );
        }
      }
    }
    // Winding: left-handed faces, and transforms that mirror, are reversed keeping the first
    // corner (OpenSubdiv's convention), so the cage is counter-clockwise in world space.
    const mirrored = !identityXf && det3(M) < 0;
    const flip = leftHanded !== mirrored;
    const reorder = (per: Uint32Array): void => {
      for (let f = 0; f < nf; f++) {
        const o = faceOffsets[f]!,
          n = faceOffsets[f + 1]! - o;
        for (let a = 1, b = n - 1; a < b; a++, b--) {
          const t = per[o + a]!;
          per[o + a] = per[o + b]!;
          per[o + b] = t;
        }
      }
    };
    if (flip) reorder(faceVertices);

    // Options.
    const options: SubdivisionOptions = { ...DEFAULT_OPTIONS, boundary: 'edge-and-corner' };
    const ib = this.token(prim, 'interpolateBoundary', Object.keys(BOUNDARY));
    if (ib) options.boundary = BOUNDARY[ib.value]!;
    const tr = this.token(prim, 'triangleSubdivisionRule', Object.keys(TRIANGLES));
    if (tr) options.triangles = TRIANGLES[tr.value]!;
    const cm = this.token(prim, 'ccsubdiv:creaseMethod', ['uniform', 'chaikin']);
    if (cm) options.creasing = cm.value === 'chaikin' ? 'chaikin' : 'uniform';
    const fvl = this.token(prim, 'faceVaryingLinearInterpolation', Object.keys(FVAR));
    let faceVarying: FaceVaryingInterpolation = fvl ? FVAR[fvl.value]! : 'corners-plus1';
    if (prim.properties.has('faceVaryingInterpolateBoundary')) {
      this.warn(
        `fvib${path}`,
        lineOf('faceVaryingInterpolateBoundary'),
        `prim ${path}: 'faceVaryingInterpolateBoundary' is deprecated and ignored (use faceVaryingLinearInterpolation)`,
      );
    }

    // Creases: chains of creaseLengths[i] vertices, consecutive pairs are edges.
    const creaseVertices: number[] = [];
    const creaseSharpness: number[] = [];
    const ci = this.numbers(prim, 'creaseIndices', { types: 'int' });
    const cl = this.numbers(prim, 'creaseLengths', { types: 'int' });
    const cs = this.numbers(prim, 'creaseSharpnesses', { types: new Set(['float', 'double', 'half']), arity: 1 });
    if (ci || cl || cs) {
      const line = (ci ?? cl ?? cs)!.line;
      if (!ci || !cl || !cs) {
        const missing = [!ci && 'creaseIndices', !cl && 'creaseLengths', !cs && 'creaseSharpnesses'].filter(Boolean).join(', ');
        this.fail(`creases need creaseIndices, creaseLengths and creaseSharpnesses together; missing ${missing}`, line, path);
      }
      let total = 0,
        edges = 0;
      cl.values.forEach((n, i) => {
        if (n < 2) this.fail(`'creaseLengths' element ${i} is ${n}: a crease chain needs at least 2 vertices`, cl.line, path);
        total += n;
        edges += n - 1;
      });
      if (total !== ci.values.length)
        this.fail(`'creaseIndices' has ${ci.values.length} entries but 'creaseLengths' adds up to ${total}`, ci.line, path);
      const perEdge = cs.values.length === edges && cs.values.length !== cl.values.length;
      if (cs.values.length !== cl.values.length && cs.values.length !== edges) {
        this.fail(
          `'creaseSharpnesses' has ${cs.values.length} values: expected one per crease (${cl.values.length}) or one per crease edge (${edges})`,
          cs.line,
          path,
        );
      }
      for (const v of ci.values) if (v < 0 || v >= nv) this.fail(`'creaseIndices' holds ${v}, out of range (${nv} points)`, ci.line, path);
      let k = 0,
        e = 0;
      cl.values.forEach((n, chain) => {
        for (let j = 0; j + 1 < n; j++, e++) {
          creaseVertices.push(ci.values[k + j]!, ci.values[k + j + 1]!);
          creaseSharpness.push(sharpness(cs.values[perEdge ? e : chain]!));
        }
        k += n;
      });
    }
    const cornerVertices: number[] = [];
    const cornerSharpness: number[] = [];
    const ki = this.numbers(prim, 'cornerIndices', { types: 'int' });
    const ks = this.numbers(prim, 'cornerSharpnesses', { types: new Set(['float', 'double', 'half']), arity: 1 });
    if (ki || ks) {
      if (!ki || !ks) this.fail(`corners need cornerIndices and cornerSharpnesses together`, (ki ?? ks)!.line, path);
      if (ki.values.length !== ks.values.length)
        this.fail(`'cornerSharpnesses' has ${ks.values.length} values for ${ki.values.length} cornerIndices (one each)`, ks.line, path);
      ki.values.forEach((v, i) => {
        if (v < 0 || v >= nv) this.fail(`'cornerIndices' element ${i} is ${v}, out of range (${nv} points)`, ki.line, path);
        cornerVertices.push(v);
        cornerSharpness.push(sharpness(ks.values[i]!));
      });
    }
    const holes: number[] = [];
    const hi = this.numbers(prim, 'holeIndices', { types: 'int' });
    if (hi) {
      hi.values.forEach((f, i) => {
        if (f < 0 || f >= nf) this.fail(`'holeIndices' element ${i} is ${f}, out of range (${nf} faces)`, hi.line, path);
        holes.push(f);
      });
    }

    // Texture coordinates.
    let uvs: Float64Array | undefined;
    let faceUVs: Uint32Array | undefined;
    const stName = prim.properties.has('primvars:st') ? 'primvars:st' : prim.properties.has('st') ? 'st' : null;
    if (stName) {
      const st = this.numbers(prim, stName, {
        types: new Set(['texCoord2f', 'texCoord2d', 'texCoord2h', 'float2', 'double2', 'half2']),
        arity: 2,
      });
      if (st) {
        const sp = st.prop;
        const interp = sp.metadata.get('interpolation') ?? 'constant';
        if (typeof interp !== 'string' || !['constant', 'uniform', 'varying', 'vertex', 'faceVarying'].includes(interp)) {
          this.fail(
            `'${stName}' has interpolation ${show(interp)}, expected "constant", "uniform", "varying", "vertex" or "faceVarying"`,
            sp.line,
            path,
          );
        }
        const es = sp.metadata.get('elementSize');
        if (es !== undefined && es !== 1) this.fail(`'${stName}' has elementSize ${show(es)}: only 1 is supported`, sp.line, path);
        const nValues = st.values.length / 2;
        const idx = this.numbers(prim, `${stName}:indices`, { types: 'int' });
        const elements = interp === 'faceVarying' ? nc : interp === 'uniform' ? nf : interp === 'constant' ? 1 : nv;
        const what =
          interp === 'faceVarying' ? 'face-vertex' : interp === 'uniform' ? 'face' : interp === 'constant' ? 'constant value' : 'point';
        if (idx) {
          if (idx.values.length !== elements)
            this.fail(
              `'${stName}:indices' has ${idx.values.length} entries, expected one per ${what} (${elements}) for interpolation "${interp}"`,
              idx.line,
              path,
            );
          idx.values.forEach((v, i) => {
            if (v < 0 || v >= nValues)
              this.fail(`'${stName}:indices' element ${i} is ${v}, out of range (${nValues} values)`, idx.line, path);
          });
        } else {
          if (nValues !== elements) {
            const hint = !sp.metadata.has('interpolation') ? ' (no interpolation metadata: USD reads it as "constant")' : '';
            this.fail(
              `'${stName}' has ${nValues} values, expected one per ${what} (${elements}) for interpolation "${interp}"${hint}`,
              st.line,
              path,
            );
          }
        }
        // Element e (a face-vertex, face, point or the one constant) → its value.
        const valueAt = (e: number) => (idx ? idx.values[e]! : e);
        faceUVs = new Uint32Array(nc);
        for (let f = 0; f < nf; f++) {
          for (let k = faceOffsets[f]!; k < faceOffsets[f + 1]!; k++) {
            const e = interp === 'faceVarying' ? k : interp === 'uniform' ? f : interp === 'constant' ? 0 : indices.values[k]!;
            faceUVs[k] = valueAt(e);
          }
        }
        if (interp === 'faceVarying' && flip) reorder(faceUVs);
        if (interp !== 'faceVarying' && interp !== 'vertex') faceVarying = 'all';
        else if (interp === 'vertex') faceVarying = 'none';
        uvs = new Float64Array(st.values.length);
        for (let i = 0; i < st.values.length; i++) {
          const u = st.values[i]!;
          if (!(Math.abs(u) <= MAX_COORDINATE)) this.fail(`'${stName}' element ${i >> 1} is not finite`, st.line, path, 'geometry');
          uvs[i] = u;
        }
      }
    }
    return {
      path,
      line: prim.line,
      positions,
      faceOffsets,
      faceVertices,
      creaseVertices,
      creaseSharpness,
      cornerVertices,
      cornerSharpness,
      holes,
      options,
      faceVarying,
      ...(uvs && faceUVs ? { uvs, faceUVs } : {}),
    };
  }

  // ---- several meshes, one cage

  private merge(meshes: MeshData[], stage: UsdStageInfo): UsdaParseResult {
    const first = meshes[0]!;
    for (const m of meshes) {
      for (const k of ['boundary', 'creasing', 'triangles'] as const) {
        if (m.options[k] !== first.options[k]) {
          throw new CcError(
            'option',
            `prims ${first.path} and ${m.path} differ in ${k === 'boundary' ? 'interpolateBoundary' : k === 'triangles' ? 'triangleSubdivisionRule' : 'crease method'} (${first.options[k]} vs ${m.options[k]}): one cage has one set of options; pick one prim with --prim`,
            this.file !== undefined ? { file: this.file, line: m.line } : { line: m.line },
          );
        }
      }
    }
    const withUV = meshes.filter((m) => m.uvs);
    const keepUVs = withUV.length === meshes.length;
    if (withUV.length > 0 && !keepUVs) {
      const without = meshes.find((m) => !m.uvs)!;
      this.warnings.push({
        line: without.line,
        message: `prim ${without.path} has no texture coordinates while ${withUV.map((m) => m.path).join(', ')} do: texture coordinates dropped (pick one prim with --prim)`,
      });
    }
    if (keepUVs) {
      for (const m of meshes) {
        if (m.faceVarying !== first.faceVarying) {
          throw new CcError(
            'option',
            `prims ${first.path} and ${m.path} interpolate their texture coordinates differently (${first.faceVarying} vs ${m.faceVarying}); pick one prim with --prim`,
            this.file !== undefined ? { file: this.file, line: m.line } : { line: m.line },
          );
        }
      }
    }
    let nv = 0,
      nf = 0,
      nc = 0,
      nuv = 0,
      ncr = 0,
      nco = 0,
      nh = 0;
    for (const m of meshes) {
      nv += m.positions.length / 3;
      nf += m.faceOffsets.length - 1;
      nc += m.faceVertices.length;
      nuv += m.uvs ? m.uvs.length / 2 : 0;
      ncr += m.creaseSharpness.length;
      nco += m.cornerSharpness.length;
      nh += m.holes.length;
    }
    const cage: Cage = {
      positions: new Float64Array(3 * nv),
      faceOffsets: new Uint32Array(nf + 1),
      faceVertices: new Uint32Array(nc),
      creaseVertices: new Uint32Array(2 * ncr),
      creaseSharpness: new Float32Array(ncr),
      cornerVertices: new Uint32Array(nco),
      cornerSharpness: new Float32Array(nco),
      holes: new Uint32Array(nh),
      options: { ...first.options },
    };
    if (keepUVs) {
      cage.uvs = new Float64Array(2 * nuv);
      cage.faceUVs = new Uint32Array(nc);
      // Absent means corners-plus1 (USD's default): set only when it differs.
      if (first.faceVarying !== 'corners-plus1') cage.faceVarying = first.faceVarying;
    }
    const parts: CagePart[] = [];
    let v0 = 0,
      f0 = 0,
      c0 = 0,
      u0 = 0,
      cr0 = 0,
      co0 = 0,
      h0 = 0;
    for (const m of meshes) {
      const mv = m.positions.length / 3,
        mf = m.faceOffsets.length - 1;
      cage.positions.set(m.positions, 3 * v0);
      for (let f = 1; f <= mf; f++) cage.faceOffsets[f0 + f] = c0 + m.faceOffsets[f]!;
      for (let k = 0; k < m.faceVertices.length; k++) cage.faceVertices[c0 + k] = v0 + m.faceVertices[k]!;
      for (let i = 0; i < m.creaseVertices.length; i++) cage.creaseVertices[2 * cr0 + i] = v0 + m.creaseVertices[i]!;
      cage.creaseSharpness.set(m.creaseSharpness, cr0);
      for (let i = 0; i < m.cornerVertices.length; i++) cage.cornerVertices[co0 + i] = v0 + m.cornerVertices[i]!;
      cage.cornerSharpness.set(m.cornerSharpness, co0);
      for (let i = 0; i < m.holes.length; i++) cage.holes[h0 + i] = f0 + m.holes[i]!;
      if (keepUVs) {
        cage.uvs!.set(m.uvs!, 2 * u0);
        for (let k = 0; k < m.faceUVs!.length; k++) cage.faceUVs![c0 + k] = u0 + m.faceUVs![k]!;
        u0 += m.uvs!.length / 2;
      }
      parts.push({
        path: m.path,
        line: m.line,
        firstVertex: v0,
        numVertices: mv,
        firstFace: f0,
        numFaces: mf,
        hasUVs: m.uvs !== undefined,
      });
      v0 += mv;
      f0 += mf;
      c0 += m.faceVertices.length;
      cr0 += m.creaseSharpness.length;
      co0 += m.cornerSharpness.length;
      h0 += m.holes.length;
    }
    this.warnings.sort((a, b) => a.line - b.line);
    return { cage, parts, stage, warnings: this.warnings };
  }
}

interface MeshData {
  path: string;
  line: number;
  positions: Float64Array;
  faceOffsets: Uint32Array;
  faceVertices: Uint32Array;
  creaseVertices: number[];
  creaseSharpness: number[];
  cornerVertices: number[];
  cornerSharpness: number[];
  holes: number[];
  options: SubdivisionOptions;
  faceVarying: FaceVaryingInterpolation;
  uvs?: Float64Array;
  faceUVs?: Uint32Array;
}

// ---------------------------------------------------------------------------------------
// Helpers

/** Sharpness as OpenSubdiv stores it: float32, negative clamped to 0 (as the OBJ reader). */
function sharpness(x: number): number {
  return Math.max(0, Math.fround(x));
}

function sampleValue(s: TimeSample): { value: Value; line: number } | undefined {
  return s.value === null ? undefined : { value: s.value, line: s.line };
}

/** All numbers of a value (array of tuples, tuple, number), or null when something else is inside. */
function flattenNumbers(v: Value): number[] | null {
  const out: number[] = [];
  const walk = (x: Value): boolean => {
    if (typeof x === 'number') {
      out.push(x);
      return true;
    }
    if (x instanceof NumArray) {
      for (const y of x.values) out.push(y);
      return true;
    }
    if (Array.isArray(x)) return x.every(walk);
    if (x instanceof Tuple) return x.items.every(walk);
    return false;
  };
  return walk(v) ? out : null;
}

/** `template`'s shape filled with `numbers` in order. */
function rebuild(template: Value, numbers: number[]): Value {
  let i = 0;
  const walk = (x: Value): Value => {
    if (typeof x === 'number') return numbers[i++]!;
    if (x instanceof NumArray) {
      const out = new NumArray(Float64Array.from(numbers.slice(i, i + x.values.length)), x.arity);
      i += x.values.length;
      return out;
    }
    if (Array.isArray(x)) return x.map(walk);
    if (x instanceof Tuple) return new Tuple(x.items.map(walk));
    return x;
  };
  return walk(template);
}

function slerp(a: number[], b: number[], t: number): number[] {
  let dot = a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]! + a[3]! * b[3]!;
  const bb = dot < 0 ? b.map((x) => -x) : b;
  dot = Math.abs(dot);
  if (dot > 0.9995) return a.map((x, i) => x + (bb[i]! - x) * t);
  const th = Math.acos(Math.min(1, dot));
  const sa = Math.sin((1 - t) * th) / Math.sin(th),
    sb = Math.sin(t * th) / Math.sin(th);
  return a.map((x, i) => sa * x + sb * bb[i]!);
}

function describeTypes(types: Set<string> | 'int', k: number | undefined, array: boolean): string {
  const suffix = array ? '[]' : '';
  if (types === 'int') return `int${suffix}`;
  if (k === 3) return `point3f${suffix} (or another 3-component float/double type)`;
  if (k === 2) return `texCoord2f${suffix} (or float2${suffix}, double2${suffix})`;
  if (k === 4) return `quatf or quatd`;
  if (k === 16) return 'matrix4d';
  return `float${suffix} or double${suffix}`;
}

function show(v: Value | undefined): string {
  if (v === undefined) return 'nothing';
  if (v === null) return 'None';
  if (typeof v === 'string') return JSON.stringify(v);
  if (typeof v === 'number' || typeof v === 'boolean') return String(v);
  if (Array.isArray(v)) return `a list of ${v.length}`;
  if (v instanceof NumArray) return `a list of ${v.count}`;
  if (v instanceof Tuple) return `a tuple of ${v.items.length}`;
  if (v instanceof Dict) return 'a dictionary';
  return v.kind === 'word' ? v.text : v.kind === 'path' ? `<${v.text}>` : `@${v.text}@`;
}
