/**
 * The `.ccplan` format (src/plan/planFile.ts) byte by byte, on small cages, everything built
 * inside each test (a throwing mutant of the setup then fails a test, not the file's collection):
 * the fixed header's fields, the JSON header's parts, arrays at 8-byte aligned offsets holding
 * their bytes, an array two parts share stored once and loaded as one, values of every storable
 * kind; serializePlan's refusals and every loadPlan error word for word, with and without a file
 * name, at the boundaries of each check.
 */
import { describe, expect, it } from 'vitest';
import { crc32 } from '../../src/image/png.js';
import { pyramidCage } from '../../src/mesh/builtin.js';
import { type Cage, makeCage } from '../../src/mesh/cage.js';
import { CcError } from '../../src/mesh/errors.js';
import { type BakedPlan, PLAN_FORMAT_VERSION, bakePlan, loadPlan, serializePlan } from '../../src/plan/planFile.js';

const align8 = (n: number) => Math.ceil(n / 8) * 8;
const u32 = (b: Uint8Array, at: number) => new DataView(b.buffer, b.byteOffset, b.byteLength).getUint32(at, true);

/** A pyramid with UVs (so the cage's optional fields are stored too). */
function uvPyramid(): Cage {
  const p = pyramidCage();
  const faces: number[][] = [];
  for (let f = 0; f < p.faceOffsets.length - 1; f++)
    faces.push(Array.from(p.faceVertices.subarray(p.faceOffsets[f]!, p.faceOffsets[f + 1]!)));
  return makeCage(p.positions, faces, {
    uvs: Float64Array.from(Array.from({ length: 10 }, (_, i) => i / 8)),
    faceUVs: Uint32Array.from(p.faceVertices),
    faceVarying: 'corners-only',
  });
}

type Header = { library: string; parts: Record<string, Record<string, { a?: string; o?: number; n?: number; v?: unknown }>> };
function headerOf(bytes: Uint8Array): Header {
  return JSON.parse(new TextDecoder().decode(bytes.subarray(24, 24 + u32(bytes, 12)))) as Header;
}

/** The file with its header JSON replaced by `edit`'s (payload moved to the new start, length and checksum updated). */
function rewrite(bytes: Uint8Array, edit: (h: Header) => unknown): Uint8Array {
  const h = headerOf(bytes);
  const json = new TextEncoder().encode(JSON.stringify(edit(h) ?? h));
  const oldStart = align8(24 + u32(bytes, 12));
  const payload = bytes.subarray(oldStart);
  const start = align8(24 + json.length);
  const out = new Uint8Array(start + payload.length);
  out.set(bytes.subarray(0, 12));
  const view = new DataView(out.buffer);
  view.setUint32(12, json.length, true);
  view.setUint32(16, out.length, true);
  out.set(json, 24);
  out.set(payload, start);
  view.setUint32(20, crc32(out, 24, out.length), true);
  return out;
}

function errorOf(f: () => unknown): CcError {
  try {
    f();
  } catch (e) {
    if (e instanceof CcError) return e;
    throw e;
  }
  throw new Error('no error');
}

/** loadPlan's error for `bytes`: kind 'parse', the file named, and the same detail without one. */
function loadError(bytes: Uint8Array): string {
  const named = errorOf(() => loadPlan(bytes, { file: 'm.ccplan' }));
  const bare = errorOf(() => loadPlan(bytes));
  expect(named.kind).toBe('parse');
  expect(bare.kind).toBe('parse');
  expect(named.location).toStrictEqual({ file: 'm.ccplan' });
  expect(bare.location).toStrictEqual({});
  expect(named.message).toBe(`m.ccplan: ${bare.message}`);
  return bare.message;
}

/** Every field of a loaded record: the same keys (undefined ones left out), arrays of the same type and bytes. */
function expectSame(a: object, b: object): void {
  const defined = Object.entries(a).filter(([, v]) => v !== undefined);
  expect(Object.keys(b).sort()).toEqual(defined.map(([k]) => k).sort());
  for (const [k, v] of defined) {
    const w = (b as Record<string, unknown>)[k];
    if (ArrayBuffer.isView(v)) {
      expect(w?.constructor, k).toBe(v.constructor);
      expect(Buffer.from((w as Uint8Array).buffer, (w as Uint8Array).byteOffset, (w as Uint8Array).byteLength)).toEqual(
        Buffer.from(v.buffer, v.byteOffset, v.byteLength),
      );
    } else expect(w, k).toEqual(v);
  }
}

describe('the .ccplan layout', () => {
  it('magic, version, header length, total length and CRC-32 of the rest; the header names the library and four parts', () => {
    const bytes = serializePlan(bakePlan(uvPyramid()), 'tester 1.0');
    expect(Array.from(bytes.subarray(0, 8))).toEqual([0x43, 0x43, 0x50, 0x4c, 0x41, 0x4e, 0x0d, 0x0a]);
    expect(PLAN_FORMAT_VERSION).toBe(6);
    expect(u32(bytes, 8)).toBe(6);
    expect(u32(bytes, 16)).toBe(bytes.length);
    expect(u32(bytes, 20)).toBe(crc32(bytes, 24, bytes.length));
    const h = headerOf(bytes);
    expect(h.library).toBe('tester 1.0');
    expect(Object.keys(h.parts)).toEqual(['cage', 'plan', 'base', 'descent']);
    expect(headerOf(serializePlan(bakePlan(uvPyramid()))).library).toBe('ccsubdiv');
    // Between the JSON and the first array: zero padding to a multiple of 8.
    const jsonEnd = 24 + u32(bytes, 12);
    const start = align8(jsonEnd);
    expect(Array.from(bytes.subarray(jsonEnd, start))).toEqual(new Array(start - jsonEnd).fill(0));
    expect(h.parts.cage!.options).toEqual({ v: { boundary: 'edge-only', creasing: 'uniform', triangles: 'catmark' } });
    expect(h.parts.cage!.faceVarying).toEqual({ v: 'corners-only' });
  });

  it('each array at an 8-byte aligned offset after the header, holding its bytes; arrays in order, none overlapping', () => {
    const baked = bakePlan(uvPyramid());
    const bytes = serializePlan(baked);
    const h = headerOf(bytes);
    const start = align8(24 + u32(bytes, 12));
    const { base, ...plan } = baked.plan;
    const records: Record<string, object> = { cage: baked.cage, plan, base, descent: baked.descent };
    // Stored arrays by (type, offset, length): one entry per array stored (a shared one once).
    const stored = new Map<string, [number, number]>();
    let arrays = 0;
    for (const [name, part] of Object.entries(h.parts)) {
      for (const [key, f] of Object.entries(part)) {
        const value = (records[name] as Record<string, unknown>)[key];
        if (!('a' in f)) {
          expect(f.v, `${name}.${key}`).toEqual(value);
          continue;
        }
        const v = value as Uint8Array;
        expect(f.a).toBe(v.constructor.name);
        expect(f.n).toBe(v.length);
        expect(f.o! % 8).toBe(0);
        const at = start + f.o!;
        expect(
          Buffer.from(bytes.subarray(at, at + v.byteLength)).equals(Buffer.from(v.buffer, v.byteOffset, v.byteLength)),
          `${name}.${key}`,
        ).toBe(true);
        stored.set(`${f.a} ${f.o} ${f.n}`, [f.o!, v.byteLength]);
        arrays++;
      }
    }
    expect(arrays).toBeGreaterThan(40);
    // End to end in the order stored, each at the next multiple of 8 (an empty one takes no room).
    const order = [...stored.values()].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
    let pos = 0;
    for (const [o, length] of order) {
      expect(o).toBe(pos);
      pos = align8(o + length);
    }
    expect(order.filter(([, length]) => length > 0).length).toBeGreaterThan(30);
    expect(bytes.length).toBe(start + pos);
  });

  it('round-trips the cage (UVs too), plan, base and descent; the loaded arrays are copies of their own', () => {
    const baked = bakePlan(uvPyramid());
    const bytes = serializePlan(baked);
    const back = loadPlan(bytes);
    expectSame(baked.cage, back.cage);
    const { base, ...plan } = baked.plan;
    const { base: backBase, ...backPlan } = back.plan;
    expectSame(plan, backPlan);
    expectSame(base, backBase);
    expectSame(baked.descent, back.descent);
    expect(back.cage.uvs).toEqual(baked.cage.uvs);
    // Not views of the bytes: aligned, and unchanged when the bytes change.
    expect(back.plan.stencilWeightRows.byteOffset).toBe(0);
    const before = Array.from(back.cage.positions);
    bytes.fill(0xee, 24);
    expect(Array.from(back.cage.positions)).toEqual(before);
    // The same plan gives the same bytes.
    expect(Buffer.from(serializePlan(bakePlan(uvPyramid()))).equals(Buffer.from(serializePlan(baked)))).toBe(true);
  });

  it('an array two parts share is stored once, and loaded as one array; distinct arrays stay distinct', () => {
    // The pyramid's descent adds no patch: its patch tables are the plan's own arrays.
    const baked = bakePlan(pyramidCage());
    const { base: _, ...plan } = baked.plan;
    const shared = Object.entries(baked.descent).filter(([k, v]) => ArrayBuffer.isView(v) && (plan as Record<string, unknown>)[k] === v);
    expect(shared.map(([k]) => k).sort()).toEqual(['patchPoints', 'patchSharpnessOffsets', 'patchSharpnessRows']);
    const bytes = serializePlan(baked);
    const h = headerOf(bytes);
    for (const [k] of shared) expect(h.parts.descent![k]).toEqual(h.parts.plan![k]);
    const back = loadPlan(bytes);
    for (const [k] of shared)
      expect((back.descent as unknown as Record<string, unknown>)[k]).toBe((back.plan as unknown as Record<string, unknown>)[k]);
    // Two equal-length arrays of one type in different places are two arrays.
    expect(back.plan.stencilOffsets).not.toBe(back.descent.pointOffsets);
    // Non-empty arrays are one array after loading exactly where they were one before.
    const arraysOf = (b: BakedPlan) =>
      [b.cage, b.plan, b.plan.base, b.descent].flatMap((r) => Object.values(r).filter((v) => ArrayBuffer.isView(v) && v.byteLength > 0));
    const before = arraysOf(baked);
    const after = arraysOf(back);
    expect(after.length).toBe(before.length);
    expect(new Set(after).size).toBeLessThan(after.length);
    for (let i = 0; i < before.length; i++) for (let j = 0; j < i; j++) expect(after[i] === after[j]).toBe(before[i] === before[j]);
    // Without the sharing the file would be larger by the shared arrays.
    const copied = serializePlan({ ...baked, descent: { ...baked.descent, patchPoints: baked.descent.patchPoints.slice() } });
    const payload = (b: Uint8Array) => b.length - align8(24 + u32(b, 12));
    expect(payload(copied)).toBe(payload(bytes) + align8(baked.descent.patchPoints.byteLength));
    const b2 = loadPlan(copied);
    expect(b2.descent.patchPoints).not.toBe(b2.plan.patchPoints);
    expect(b2.descent.patchPoints).toEqual(b2.plan.patchPoints);
  });

  it('stores null, strings, booleans, numbers and plain objects and arrays of them as values; skips undefined', () => {
    const baked = bakePlan(pyramidCage());
    const extra = {
      none: null,
      name: 'x',
      flag: false,
      zero: 0,
      negative: -2.5,
      list: [1, 'a', null, { deep: [true, { n: 3 }] }],
      nested: { a: { b: null, n: 1.5, s: 'x', t: true } },
      gone: undefined,
    };
    const bytes = serializePlan({ ...baked, cage: { ...baked.cage, ...extra } as unknown as Cage });
    const h = headerOf(bytes);
    expect('gone' in h.parts.cage!).toBe(false);
    const back = loadPlan(bytes).cage as unknown as Record<string, unknown>;
    for (const [k, v] of Object.entries(extra)) if (v !== undefined) expect(back[k], k).toEqual(v);
    expect('gone' in back).toBe(false);
  });
});

describe('serializePlan refuses what it cannot store', () => {
  const refusal = (field: Record<string, unknown>, part: 'cage' | 'plan' | 'base' | 'descent' = 'cage'): string => {
    const baked = bakePlan(pyramidCage());
    const b = (part === 'base'
      ? { ...baked, plan: { ...baked.plan, base: { ...baked.plan.base, ...field } } }
      : { ...baked, [part]: { ...baked[part], ...field } }) as unknown as BakedPlan;
    const e = errorOf(() => serializePlan(b));
    expect(e.kind).toBe('option');
    return e.message;
  };

  it('typed arrays of another kind, non-finite numbers, functions and objects that are not plain JSON', () => {
    expect(refusal({ w: new Uint8ClampedArray(2) })).toBe('serializePlan: cage.w is a Uint8ClampedArray, which the format does not store');
    expect(refusal({ w: new BigInt64Array(1) }, 'descent')).toBe(
      'serializePlan: descent.w is a BigInt64Array, which the format does not store',
    );
    expect(refusal({ x: Number.NaN }, 'plan')).toBe('serializePlan: plan.x is NaN');
    expect(refusal({ x: Number.POSITIVE_INFINITY })).toBe('serializePlan: cage.x is Infinity');
    expect(refusal({ x: Number.NEGATIVE_INFINITY })).toBe('serializePlan: cage.x is -Infinity');
    expect(refusal({ f: () => 1 })).toBe('serializePlan: cage.f (function) is not storable');
    expect(refusal({ m: new Map() })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: Object.create(null) })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: [1, new Map()] })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: [[1, [new Date(0)]]] })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: { a: { b: new Date(0) } } })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: { a: () => 0 } })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ s: Symbol('s') })).toBe('serializePlan: cage.s (symbol) is not storable');
    expect(refusal({ s: 1n })).toBe('serializePlan: cage.s (bigint) is not storable');
    // One value that is not plain among plain ones; a function or a non-finite number inside an
    // array or object (JSON would write null for it: silently another value).
    expect(refusal({ m: { a: 1, b: new Date(0) } })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: [1, () => 0] })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: [[Number.NaN]] })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: { a: { b: Number.POSITIVE_INFINITY } } })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: [Symbol('s')] })).toBe('serializePlan: cage.m (object) is not storable');
    expect(refusal({ m: { u: undefined } })).toBe('serializePlan: cage.m (object) is not storable');
    // The base level's fields are named as base's.
    expect(refusal({ m: new Map() }, 'base')).toBe('serializePlan: base.m (object) is not storable');
  });
});

describe('loadPlan refuses what is not one whole plan file of this version', () => {
  it('no signature: too short, another file, one byte of the signature off', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    const no = 'not a ccsubdiv plan file (.ccplan: no CCPLAN signature)';
    expect(loadError(bytes.subarray(0, 23))).toBe(no);
    expect(loadError(new TextEncoder().encode('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n'))).toBe(no);
    for (const i of [0, 3, 7]) {
      const b = bytes.slice();
      b[i]! ^= 1;
      expect(loadError(b), `byte ${i}`).toBe(no);
    }
    // 24 bytes with the signature get as far as the length check.
    expect(loadError(bytes.slice(0, 24))).toBe(`truncated plan file: 24 bytes of ${bytes.length}`);
  });

  it('another version, cut short, extended: each named with its numbers', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    for (const v of [PLAN_FORMAT_VERSION - 1, PLAN_FORMAT_VERSION + 1]) {
      const b = bytes.slice();
      new DataView(b.buffer).setUint32(8, v, true);
      expect(loadError(b)).toBe(
        `plan file format version ${v}, this ccsubdiv reads version ${PLAN_FORMAT_VERSION}: bake it again with this version (ccsubdiv plan)`,
      );
    }
    expect(loadError(bytes.subarray(0, bytes.length - 1))).toBe(`truncated plan file: ${bytes.length - 1} bytes of ${bytes.length}`);
    const longer = new Uint8Array(bytes.length + 3);
    longer.set(bytes);
    expect(loadError(longer)).toBe(`plan file has 3 bytes after its end (${bytes.length} bytes): not one plan file`);
    // A subarray of a larger buffer is read at its own offset.
    const inside = new Uint8Array(bytes.length + 16);
    inside.set(bytes, 8);
    expect(loadPlan(inside.subarray(8, 8 + bytes.length)).plan.numBaseVertices).toBe(5);
  });

  it('a header that runs past the end; up to the end it is read (and is then no JSON)', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    const past = bytes.slice();
    new DataView(past.buffer).setUint32(12, bytes.length - 23, true);
    expect(loadError(past)).toBe('damaged plan file: its header runs past the end');
    const toEnd = bytes.slice();
    new DataView(toEnd.buffer).setUint32(12, bytes.length - 24, true);
    expect(loadError(toEnd)).toBe('damaged plan file: unreadable header');
  });

  it('a checksum mismatch anywhere after the fixed header; an unreadable header', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    for (const at of [24, 30, bytes.length - 1]) {
      const b = bytes.slice();
      b[at]! ^= 0x40;
      expect(loadError(b), `byte ${at}`).toBe('damaged plan file: checksum mismatch');
    }
    const b = bytes.slice();
    b[24] = 0x7b + 1; // '|' for '{'
    new DataView(b.buffer).setUint32(20, crc32(b, 24, b.length), true);
    expect(loadError(b)).toBe('damaged plan file: unreadable header');
  });

  it('a part missing from the header, or not a record, names the part (read plan, base, cage, descent)', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    expect(loadError(rewrite(bytes, () => ({ library: 'x' })))).toBe('damaged plan file: no plan in its header');
    for (const part of ['plan', 'base', 'cage', 'descent']) {
      expect(loadError(rewrite(bytes, (h) => void delete h.parts[part]))).toBe(`damaged plan file: no ${part} in its header`);
      expect(loadError(rewrite(bytes, (h) => void ((h.parts as Record<string, unknown>)[part] = 7)))).toBe(
        `damaged plan file: no ${part} in its header`,
      );
    }
    // The header rewritten as it was loads.
    expect(loadPlan(rewrite(bytes, () => undefined)).plan.numBaseVertices).toBe(5);
  });

  it('an array entry of an unknown type, a fractional or negative offset or length, or past the end: named by part and field', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    const entry = (edit: (f: { a?: string; o?: number; n?: number }) => void) =>
      loadError(rewrite(bytes, (h) => edit(h.parts.descent!.cells!)));
    for (const edit of [
      (f: { a?: string }) => void (f.a = 'BigInt64Array'),
      (f: { a?: string }) => void (f.a = 'toString'),
      (f: { o?: number }) => void (f.o = 0.5),
      (f: { o?: number }) => void (f.o = -8),
      (f: { n?: number }) => void (f.n = 2.5),
      (f: { n?: number }) => void (f.n = -1),
      (f: { o?: number }) => void (f.o = '8' as unknown as number),
    ])
      expect(entry(edit)).toBe('damaged plan file: bad entry descent.cells');
    expect(entry((f) => void (f.n = f.n! + 10_000))).toBe('damaged plan file: descent.cells runs past the end');
  });

  it('an array that ends exactly at the end of the file loads; one element more runs past it', () => {
    const bytes = serializePlan(bakePlan(pyramidCage()));
    const h = headerOf(bytes);
    const start = align8(24 + u32(bytes, 12));
    // Point the cage's holes (an empty Uint32Array) at the last 8 bytes of the payload.
    const o = bytes.length - start - 8;
    const at = (n: number) => rewrite(bytes, (x) => void (x.parts.cage!.holes = { a: 'Uint32Array', o, n }));
    expect(h.parts.cage!.holes).toMatchObject({ a: 'Uint32Array', n: 0 });
    const back = loadPlan(at(2)).cage;
    expect(Array.from(back.holes)).toEqual(Array.from(new Uint32Array(bytes.slice(-8).buffer)));
    expect(loadError(at(3))).toBe('damaged plan file: cage.holes runs past the end');
  });
});
