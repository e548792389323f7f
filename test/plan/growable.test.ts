/**
 * Growable (src/plan/growable.ts), the builders' append-only tables: doubling while small, then
 * whole blocks of 64 MiB (never copied while growing); get/set/truncate across block
 * boundaries; toArray and take give exactly the entries pushed, and take leaves it empty.
 * PackedIds (src/plan/packedIds.ts), the builder's packed id lists: every id back, in order.
 *
 * The same paths at test size: a Growable whose blocks are shrunk to 2^bits entries after it is
 * built (`small`: the fields the constructor derives from the 64 MiB constant, set smaller), so
 * a block boundary is a few entries away. Under `make mutation` (CCSUBDIV_MUTATION=1) those are
 * what runs: the tests at the real 64 MiB push up to 68 M entries through instrumented code, a
 * minute and more per mutant (docs/robustness.md); elsewhere both run.
 */
import { describe, expect, it } from 'vitest';
import { Growable } from '../../src/plan/growable.js';
import { PackedIds } from '../../src/plan/packedIds.js';

/** Entries per block: 64 MiB of the kind. */
const blockOf = (ctor: { BYTES_PER_ELEMENT: number }) => 2 ** 26 / ctor.BYTES_PER_ELEMENT;
/** The full-size tests: not under `make mutation` (see above). */
const FULL_SIZE = process.env.CCSUBDIV_MUTATION !== '1';

type Inside = {
  bits: number;
  block: number;
  mask: number;
  blocks: ArrayLike<number>[];
  data: ArrayLike<number>;
  base: number;
  kind: number;
};
const inside = (g: Growable<never> | Growable<Int32ArrayConstructor> | object) => g as unknown as Inside;

/** A Growable of `ctor` whose blocks are 2^bits entries (its first block starts at `capacity` ≤ 2^bits). */
function small<C extends Int32ArrayConstructor | Uint32ArrayConstructor | Float64ArrayConstructor | Uint8ArrayConstructor>(
  ctor: C,
  bits: number,
  capacity: number,
): Growable<C> {
  const g = new Growable(ctor, capacity);
  const f = inside(g);
  f.bits = bits;
  f.block = 2 ** bits;
  f.mask = 2 ** bits - 1;
  return g;
}
const lengths = (g: object) => inside(g).blocks.map((b) => b.length);

describe('Growable at test size (blocks of 8 entries)', () => {
  it('the first block doubles from its capacity up to a block, then whole blocks follow, none copied', () => {
    const g = small(Int32Array, 3, 1);
    const seen: number[][] = [];
    for (let i = 0; i < 29; i++) {
      g.push(10 * i - 3);
      if ([1, 2, 3, 5, 8, 9, 16, 17, 29].includes(i + 1)) seen.push(lengths(g));
    }
    expect(seen).toEqual([[1], [2], [4], [8], [8], [8, 8], [8, 8], [8, 8, 8], [8, 8, 8, 8]]);
    const second = inside(g).blocks[1];
    g.push(7);
    expect(inside(g).blocks[1]).toBe(second);
    expect(g.length).toBe(30);
    for (let i = 0; i < 29; i++) expect(g.get(i)).toBe(10 * i - 3);
    expect(g.get(29)).toBe(7);
    g.set(8, -1);
    g.set(7, -2);
    g.set(29, 5);
    const a = g.toArray();
    expect(a).toBeInstanceOf(Int32Array);
    expect(Array.from(a)).toEqual(Array.from({ length: 30 }, (_, i) => (i === 7 ? -2 : i === 8 ? -1 : i === 29 ? 5 : 10 * i - 3)));
    // toArray copies and keeps the entries.
    expect(g.length).toBe(30);
    expect(g.toArray()).toEqual(a);
  });

  it('take gives exactly the entries, block by block, and leaves one fresh first block', () => {
    for (const n of [0, 1, 8, 16, 17, 29]) {
      const g = small(Float64Array, 3, 2);
      for (let i = 0; i < n; i++) g.push(i + 0.5);
      const a = g.take();
      expect(a).toBeInstanceOf(Float64Array);
      expect(Array.from(a), `${n}`).toEqual(Array.from({ length: n }, (_, i) => i + 0.5));
      expect(g.length).toBe(0);
      expect(lengths(g)).toEqual([2]);
      expect(inside(g).base).toBe(0);
      g.push(-4);
      g.push(-5);
      g.push(-6);
      expect(Array.from(g.toArray())).toEqual([-4, -5, -6]);
    }
  });

  it('truncate drops the entries past n and the blocks past them; pushing goes on from there', () => {
    const g = small(Uint32Array, 3, 8);
    for (let i = 0; i < 29; i++) g.push(i);
    g.truncate(40);
    expect(g.length).toBe(29);
    expect(lengths(g)).toEqual([8, 8, 8, 8]);
    g.truncate(12);
    expect(g.length).toBe(12);
    expect(lengths(g)).toEqual([8, 8]);
    expect(inside(g).base).toBe(8);
    expect(inside(g).data).toBe(inside(g).blocks[1]);
    for (let i = 0; i < 6; i++) g.push(100 + i);
    expect(Array.from(g.toArray())).toEqual([...Array.from({ length: 12 }, (_, i) => i), 100, 101, 102, 103, 104, 105]);
    expect(lengths(g)).toEqual([8, 8, 8]);
    // To a block's end: that block is the last, and full.
    g.truncate(8);
    expect(lengths(g)).toEqual([8]);
    expect(inside(g).base).toBe(0);
    g.push(-1);
    expect(lengths(g)).toEqual([8, 8]);
    expect(Array.from(g.toArray())).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 4294967295]);
    g.truncate(0);
    expect(g.length).toBe(0);
    expect(lengths(g)).toEqual([8]);
    g.push(3);
    expect(Array.from(g.take())).toEqual([3]);
    // Within the first block: nothing to drop.
    const h = small(Uint32Array, 3, 8);
    for (let i = 0; i < 6; i++) h.push(i);
    h.truncate(2);
    expect(lengths(h)).toEqual([8]);
    expect(Array.from(h.toArray())).toEqual([0, 1]);
  });

  it('drain visits each block with its entries, in order, then it is empty; release empties it', () => {
    const visits = (g: Growable<Uint8ArrayConstructor>) => {
      const out: number[][] = [];
      g.drain((block, n) => out.push(Array.from(block.subarray(0, n))));
      expect(g.length).toBe(0);
      expect(lengths(g)).toEqual([4]);
      return out;
    };
    const g = small(Uint8Array, 3, 4);
    expect(visits(g)).toEqual([]);
    for (let i = 0; i < 21; i++) g.push(i);
    expect(visits(g)).toEqual([
      [0, 1, 2, 3, 4, 5, 6, 7],
      [8, 9, 10, 11, 12, 13, 14, 15],
      [16, 17, 18, 19, 20],
    ]);
    for (let i = 0; i < 16; i++) g.push(i);
    g.truncate(10);
    expect(visits(g)).toEqual([
      [0, 1, 2, 3, 4, 5, 6, 7],
      [8, 9],
    ]);
    for (let i = 0; i < 12; i++) g.push(i);
    g.release();
    expect(g.length).toBe(0);
    expect(lengths(g)).toEqual([4]);
    expect(inside(g).base).toBe(0);
    g.push(9);
    expect(Array.from(g.toArray())).toEqual([9]);
  });
});

describe('Growable at its real sizes, without filling a block', () => {
  it('each kind: 64 MiB blocks, its own store (values converted as the kind stores them)', () => {
    const cases = [
      [Uint8Array, [300, -1, 7.9], [44, 255, 7]],
      [Uint32Array, [-1, 2 ** 32 + 5, 3.5], [4294967295, 5, 3]],
      [Int32Array, [-1, 2 ** 31, 3.5], [-1, -(2 ** 31), 3]],
      [Float32Array, [0.1, 1e40, -2], [Math.fround(0.1), Number.POSITIVE_INFINITY, -2]],
      [Float64Array, [0.1, 1e40, -2], [0.1, 1e40, -2]],
    ] as const;
    for (const [ctor, put, want] of cases) {
      const g = new Growable(ctor as Float64ArrayConstructor);
      const f = inside(g);
      expect(f.block, ctor.name).toBe(blockOf(ctor));
      expect(f.bits).toBe(Math.log2(blockOf(ctor)));
      expect(f.mask).toBe(blockOf(ctor) - 1);
      expect(lengths(g)).toEqual([1024]);
      for (const v of put) g.push(v);
      const a = g.toArray();
      expect(a).toBeInstanceOf(ctor);
      expect(Array.from(a)).toEqual(want);
      expect(g.get(2)).toBe(want[2]);
    }
  });

  it('the first block doubles up to 1 MiB, then becomes a whole 64 MiB block', () => {
    const g = new Growable(Float64Array, 1000);
    expect(lengths(g)).toEqual([1000]);
    for (let i = 0; i < 1000; i++) g.push(i);
    g.push(-1);
    expect(lengths(g)).toEqual([2000]);
    while (g.length < 128_000) g.push(g.length);
    expect(lengths(g)).toEqual([128_000]);
    // 256,000 entries would be 2,048,000 bytes, past 1 MiB: the block.
    g.push(5);
    expect(lengths(g)).toEqual([blockOf(Float64Array)]);
    expect(g.get(128_000)).toBe(5);
    expect(g.get(1000)).toBe(-1);
    expect(g.get(127_999)).toBe(127_999);
    // A capacity past 1 MiB starts at 1 MiB; none at all, at 1 entry.
    expect(lengths(new Growable(Uint8Array, 1 << 22))).toEqual([1 << 20]);
    expect(lengths(new Growable(Float64Array, 1 << 20))).toEqual([1 << 17]);
    expect(lengths(new Growable(Int32Array, 0))).toEqual([1]);
    const one = new Growable(Int32Array, 0);
    one.push(1);
    one.push(2);
    expect(lengths(one)).toEqual([2]);
    // Exactly 1 MiB doubled from half of it is still the doubling range.
    const half = new Growable(Uint8Array, 1 << 19);
    for (let i = 0; i <= 1 << 19; i++) half.push(i);
    expect(lengths(half)).toEqual([1 << 20]);
  });
});

describe('Growable', () => {
  it.skipIf(!FULL_SIZE)('holds every entry across blocks, by push, get and set', () => {
    const g = new Growable(Int32Array, 4);
    const BLOCK = blockOf(Int32Array);
    const n = 2 * BLOCK + 12345;
    for (let i = 0; i < n; i++) g.push(i * 3 - 7);
    expect(g.length).toBe(n);
    for (const i of [0, 3, 4, BLOCK - 1, BLOCK, BLOCK + 1, 2 * BLOCK, n - 1]) expect(g.get(i)).toBe(i * 3 - 7);
    g.set(BLOCK + 5, -1);
    g.set(2, 99);
    const a = g.toArray();
    expect(a).toBeInstanceOf(Int32Array);
    expect(a.length).toBe(n);
    expect(a[BLOCK + 5]).toBe(-1);
    expect(a[2]).toBe(99);
    expect(a[n - 1]).toBe((n - 1) * 3 - 7);
    expect(a[BLOCK]).toBe(BLOCK * 3 - 7);
  });

  it.skipIf(!FULL_SIZE)('truncates back into an earlier block and grows again from there', () => {
    const g = new Growable(Float64Array);
    const BLOCK = blockOf(Float64Array);
    for (let i = 0; i < BLOCK + 10; i++) g.push(i + 0.5);
    g.truncate(BLOCK - 3);
    expect(g.length).toBe(BLOCK - 3);
    for (let i = 0; i < 5; i++) g.push(-i);
    expect(g.length).toBe(BLOCK + 2);
    const a = g.toArray();
    expect(a[BLOCK - 4]).toBe(BLOCK - 4 + 0.5);
    expect(Array.from(a.subarray(BLOCK - 3))).toEqual([-0, -1, -2, -3, -4]);
    g.truncate(BLOCK);
    g.push(7);
    expect(g.get(BLOCK)).toBe(7);
  });

  it.skipIf(!FULL_SIZE)('take hands over the entries and leaves it empty and usable', () => {
    const g = new Growable(Uint8Array);
    const BLOCK = blockOf(Uint8Array);
    for (let i = 0; i < BLOCK + 3; i++) g.push(i & 255);
    const a = g.take();
    expect(a.length).toBe(BLOCK + 3);
    expect(a[BLOCK + 2]).toBe((BLOCK + 2) & 255);
    expect(g.length).toBe(0);
    expect(g.toArray().length).toBe(0);
    g.push(5);
    expect(Array.from(g.take())).toEqual([5]);
  });
});

describe('PackedIds', () => {
  it('gives back every id in order: −1, 0, far jumps both ways, the largest id', () => {
    const ids = [0, 0, -1, 5, 4, 2 ** 31 - 1, 0, -1, -1, 2 ** 31 - 1, 127, 128, 63, 64, -1, 1 << 20, (1 << 20) - 64];
    let seed = 7;
    for (let i = 0; i < 5000; i++) {
      seed = (seed * 1103515245 + 12345) % 2 ** 31;
      ids.push(seed % 3 === 0 ? -1 : seed % 2 ** (1 + (i % 31)));
    }
    const p = new PackedIds();
    for (const id of ids) p.push(id);
    expect(p.length).toBe(ids.length);
    const out = p.take(Int32Array);
    expect(out).toBeInstanceOf(Int32Array);
    expect(Array.from(out)).toEqual(ids);
    expect(p.length).toBe(0);
    p.push(3);
    expect(Array.from(p.take(Uint32Array))).toEqual([3]);
    expect(new PackedIds().take(Uint32Array).length).toBe(0);
  });

  it('decodes an id whose bytes straddle a block boundary of its byte table (blocks of 16 bytes)', () => {
    const ids = [0, 1, 200, 70_000, -1, 2 ** 31 - 1, 3, 2 ** 31 - 2, -1, -1, 5, 4, 1 << 20, 16_000, 300, 2 ** 30];
    for (let i = 0; i < 200; i++) ids.push((i * 7919) % 50_000);
    const p = new PackedIds();
    const bytes = small(Uint8Array, 4, 16);
    (p as unknown as { bytes: unknown }).bytes = bytes;
    for (const id of ids) p.push(id);
    expect(bytes.length).toBeGreaterThan(20 * 16);
    expect(Array.from(p.take(Int32Array))).toEqual(ids);
    expect(p.length).toBe(0);
    // Emptied and restarted from 0: the next id is not a difference from the last one.
    p.push(70_000);
    expect(Array.from(p.take(Uint32Array))).toEqual([70_000]);
  });

  it('one byte per id within ±63 of the last, two within ±8191, five for the largest jump; −1 one byte', () => {
    // The first id is a difference from 0.
    const sizes = (ids: number[]) => {
      const p = new PackedIds();
      for (const id of ids) p.push(id);
      return (p as unknown as { bytes: Growable<Uint8ArrayConstructor> }).bytes.length;
    };
    expect(sizes([63])).toBe(1);
    expect(sizes([64])).toBe(2);
    expect(sizes([100, 37])).toBe(3);
    expect(sizes([100, 36])).toBe(4);
    expect(sizes([8191])).toBe(2);
    expect(sizes([8192])).toBe(3);
    expect(sizes([-1, -1, 5, -1])).toBe(4);
    // −1 is no difference: the id after it is near the one before it (one byte, not two for each).
    expect(sizes([1000, -1, 1001])).toBe(4);
    expect(sizes([2 ** 31 - 1, 0])).toBe(10);
    const p = new PackedIds();
    for (const id of [63, 64, 0, 2 ** 31 - 1]) p.push(id);
    // Zigzag + 1 of the differences 63, 1, −64, 2^31 − 1: 127; 3; 128 (two groups); 2^32 − 1 (five), low groups first.
    expect(Array.from((p as unknown as { bytes: Growable<Uint8ArrayConstructor> }).bytes.toArray())).toEqual([
      127, 3, 128, 1, 255, 255, 255, 255, 15,
    ]);
  });

  it.skipIf(!FULL_SIZE)('packs neighbouring ids into a byte or two, across the 64 MiB blocks of its bytes', () => {
    // Ids a few thousand apart take two bytes each: 34 M of them fill more than one block.
    const p = new PackedIds();
    const n = 34_000_000;
    for (let i = 0; i < n; i++) p.push((i & 1) * 4000 + (i >> 1));
    expect((p as unknown as { bytes: Growable<Uint8ArrayConstructor> }).bytes.length).toBe(2 * n - 1);
    const out = p.take(Uint32Array);
    expect(out.length).toBe(n);
    for (const i of [0, 1, 2, 33_554_431, 33_554_432, 33_554_433, n - 1]) expect(out[i]).toBe((i & 1) * 4000 + (i >> 1));
  });
});
