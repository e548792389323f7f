/**
 * Baked plans: a cage, its plan and its compiled descent (the tables GpuSubdivision uploads) in
 * one compact, versioned binary — the `.ccplan` file of `ccsubdiv plan`. Building the plan and
 * compiling the descent is the slow part of opening a large cage (seconds on Imrod in a
 * browser); loading a baked one is a copy of its arrays, and what the GPU then computes is
 * bit-identical (every array is stored as it is, the float64 weights included).
 *
 * Layout (little-endian throughout):
 *   0   8 bytes  magic "CCPLAN\r\n" (a text-mode transfer that rewrites line ends shows)
 *   8   u32      format version (PLAN_FORMAT_VERSION)
 *   12  u32      byte length of the header JSON
 *   16  u32      byte length of the whole file
 *   20  u32      CRC-32 of bytes [24, end)
 *   24  header   JSON, UTF-8: { library, parts: { cage, plan, base, descent } } (base: the
 *                plan's level-0 topology, `plan.base`), each part a record
 *                of fields: { a: typed-array name, o: byte offset, n: elements } or { v: value }
 *   …   arrays   each at an 8-byte aligned offset
 * A truncated, damaged or other-version file is a CcError of kind 'parse' naming the file.
 */
import { crc32 } from '../image/png.js';
import type { Cage } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type Descent, compileDescent } from './descent.js';
import { type Plan, type PlanOptions, buildPlan } from './plan.js';

/**
 * The format version this library writes and reads; files of any other are refused. 2: plan
 * stencils may name earlier points (shared rows), Plan.pointWaveOffsets; 3: inner cells of 13
 * words, Descent.meshFinestLevel; 4: inner cells of 14 words (the Gregory patch's first point)
 * and 26n extra points per ring (the sectors' Gregory patches); 5: stencil weights stored once
 * per distinct row (Plan.stencilWeightOffsets, stencilWeightRows), an array two parts share
 * stored once; 6: patch line sharpnesses likewise (patchSharpnessOffsets, patchSharpnessRows).
 */
export const PLAN_FORMAT_VERSION = 6;
const MAGIC = [0x43, 0x43, 0x50, 0x4c, 0x41, 0x4e, 0x0d, 0x0a]; // "CCPLAN\r\n"
const HEAD = 24;

/** What a `.ccplan` file holds: the cage (rest pose, creases, UVs), its plan and the compiled descent. */
export interface BakedPlan {
  cage: Cage;
  plan: Plan;
  descent: Descent;
}

/** Builds the plan and compiles the descent of `cage` (what serializePlan stores). */
export function bakePlan(cage: Cage, opts: PlanOptions = {}): BakedPlan {
  const plan = buildPlan(cage, opts);
  return { cage, plan, descent: compileDescent(plan) };
}

const ARRAY_TYPES = {
  Float64Array,
  Float32Array,
  Int32Array,
  Uint32Array,
  Int16Array,
  Uint16Array,
  Int8Array,
  Uint8Array,
} as const;
type ArrayName = keyof typeof ARRAY_TYPES;
type Field = { a: ArrayName; o: number; n: number } | { v: unknown };
type Part = Record<string, Field>;

const align8 = (n: number) => Math.ceil(n / 8) * 8;

/** The baked plan as bytes (`ccsubdiv plan` writes them to a `.ccplan` file). */
export function serializePlan(baked: BakedPlan, library = 'ccsubdiv'): Uint8Array {
  const arrays: { data: ArrayBufferView; at: number }[] = [];
  // An array two parts share (the descent's patch tables are the plan's when it adds no
  // patch) is stored once; both fields name it, and loadPlan gives them one array again.
  const stored = new Map<ArrayBufferView, Field>();
  let payload = 0;
  const part = (obj: object, name: string): Part => {
    const out: Part = {};
    for (const [key, value] of Object.entries(obj)) {
      if (value === undefined) continue;
      if (ArrayBuffer.isView(value)) {
        const type = value.constructor.name as ArrayName;
        if (!(type in ARRAY_TYPES))
          throw new CcError('option', `serializePlan: ${name}.${key} is a ${type}, which the format does not store`);
        const seen = stored.get(value);
        if (seen) {
          out[key] = seen;
          continue;
        }
        out[key] = { a: type, o: payload, n: (value as Uint8Array).length };
        stored.set(value, out[key]);
        arrays.push({ data: value, at: payload });
        payload = align8(payload + value.byteLength);
      } else if (
        value === null ||
        ['number', 'string', 'boolean'].includes(typeof value) ||
        (typeof value === 'object' && isPlain(value))
      ) {
        if (typeof value === 'number' && !Number.isFinite(value)) throw new CcError('option', `serializePlan: ${name}.${key} is ${value}`);
        out[key] = { v: value };
      } else {
        throw new CcError('option', `serializePlan: ${name}.${key} (${typeof value}) is not storable`);
      }
    }
    return out;
  };
  const { base, ...planTables } = baked.plan;
  const header = {
    library,
    parts: {
      cage: part(baked.cage, 'cage'),
      plan: part(planTables, 'plan'),
      base: part(base, 'base'),
      descent: part(baked.descent, 'descent'),
    },
  };
  const json = new TextEncoder().encode(JSON.stringify(header));
  const start = align8(HEAD + json.length);
  const total = start + payload;
  const bytes = new Uint8Array(total);
  const view = new DataView(bytes.buffer);
  bytes.set(MAGIC, 0);
  view.setUint32(8, PLAN_FORMAT_VERSION, true);
  view.setUint32(12, json.length, true);
  view.setUint32(16, total, true);
  bytes.set(json, HEAD);
  for (const { data, at } of arrays) bytes.set(new Uint8Array(data.buffer, data.byteOffset, data.byteLength), start + at);
  view.setUint32(20, crc32(bytes, HEAD, total), true);
  return bytes;
}

/**
 * A JSON-only object (the subdivision options): plain objects and arrays of null, strings,
 * booleans, finite numbers and such objects — what JSON.stringify writes and JSON.parse gives
 * back as it was (a function or NaN inside would come back as null).
 */
function isPlain(v: object): boolean {
  if (!Array.isArray(v) && Object.getPrototypeOf(v) !== Object.prototype) return false;
  return Object.values(v).every(isJsonValue);
}

function isJsonValue(x: unknown): boolean {
  if (x === null || typeof x === 'string' || typeof x === 'boolean') return true;
  if (typeof x === 'number') return Number.isFinite(x);
  return typeof x === 'object' && isPlain(x);
}

export interface LoadPlanOptions {
  /** File name for error messages. */
  file?: string;
}

/**
 * Reads a baked plan (serializePlan's bytes, a `.ccplan` file's contents). Its arrays are
 * copies (aligned, owned by the result). Throws a CcError of kind 'parse', naming `file`, when
 * the bytes are not a plan file, were cut short or damaged, or are of another format version.
 */
export function loadPlan(bytes: Uint8Array, opts: LoadPlanOptions = {}): BakedPlan {
  const fail = (why: string): never => {
    throw new CcError('parse', why, opts.file !== undefined ? { file: opts.file } : {});
  };
  if (bytes.length < HEAD || MAGIC.some((b, i) => bytes[i] !== b)) fail('not a ccsubdiv plan file (.ccplan: no CCPLAN signature)');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const version = view.getUint32(8, true);
  if (version !== PLAN_FORMAT_VERSION)
    fail(
      `plan file format version ${version}, this ccsubdiv reads version ${PLAN_FORMAT_VERSION}: bake it again with this version (ccsubdiv plan)`,
    );
  const jsonLength = view.getUint32(12, true);
  const total = view.getUint32(16, true);
  if (bytes.length < total) fail(`truncated plan file: ${bytes.length} bytes of ${total}`);
  if (bytes.length > total) fail(`plan file has ${bytes.length - total} bytes after its end (${total} bytes): not one plan file`);
  if (HEAD + jsonLength > total) fail('damaged plan file: its header runs past the end');
  if (crc32(bytes, HEAD, total) !== view.getUint32(20, true)) fail('damaged plan file: checksum mismatch');
  let header: { parts?: Record<string, Part> };
  try {
    header = JSON.parse(new TextDecoder().decode(bytes.subarray(HEAD, HEAD + jsonLength))) as typeof header;
  } catch {
    return fail('damaged plan file: unreadable header');
  }
  const start = align8(HEAD + jsonLength);
  const loaded = new Map<string, ArrayBufferView>(); // by type, offset and length: one array per stored array
  const read = (name: string): Record<string, unknown> => {
    const p = header.parts?.[name];
    if (!p || typeof p !== 'object') return fail(`damaged plan file: no ${name} in its header`);
    const out: Record<string, unknown> = {};
    for (const [key, f] of Object.entries(p)) {
      if ('v' in f) {
        out[key] = f.v;
        continue;
      }
      // Own keys only: a name such as "toString" would otherwise find Object.prototype's.
      const Type = Object.hasOwn(ARRAY_TYPES, f.a) ? ARRAY_TYPES[f.a] : undefined;
      if (!Type || !Number.isInteger(f.o) || !Number.isInteger(f.n) || f.o < 0 || f.n < 0)
        return fail(`damaged plan file: bad entry ${name}.${key}`);
      const begin = start + f.o;
      const end = begin + f.n * Type.BYTES_PER_ELEMENT;
      if (end > total) return fail(`damaged plan file: ${name}.${key} runs past the end`);
      const id = `${f.a} ${f.o} ${f.n}`;
      const again = loaded.get(id);
      if (again) {
        out[key] = again;
        continue;
      }
      // A copy: the arrays are then aligned and independent of the caller's bytes.
      const copy = new Uint8Array(end - begin);
      copy.set(bytes.subarray(begin, end));
      out[key] = new Type(copy.buffer);
      loaded.set(id, out[key] as ArrayBufferView);
    }
    return out;
  };
  const plan = { ...read('plan'), base: read('base') } as unknown as Plan;
  return { cage: read('cage') as unknown as Cage, plan, descent: read('descent') as unknown as Descent };
}
