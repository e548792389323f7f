/**
 * Growable (src/plan/growable.ts), the builders' append-only tables: doubling while small, then
 * whole blocks of 64 MiB (never copied while growing); get/set/truncate across block
 * boundaries; toArray and take give exactly the entries pushed, and take leaves it empty.
 * PackedIds (src/plan/packedIds.ts), the builder's packed id lists: every id back, in order.
 */
import { describe, expect, it } from 'vitest';
import { Growable } from '../../src/plan/growable.js';
import { PackedIds } from '../../src/plan/packedIds.js';

/** Entries per block: 64 MiB of the kind. */
const blockOf = (ctor: { BYTES_PER_ELEMENT: number }) => 2 ** 26 / ctor.BYTES_PER_ELEMENT;

describe('Growable', () => {
  it('holds every entry across blocks, by push, get and set', () => {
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

  it('truncates back into an earlier block and grows again from there', () => {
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

  it('take hands over the entries and leaves it empty and usable', () => {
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

  it('packs neighbouring ids into a byte or two, across the 64 MiB blocks of its bytes', () => {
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
