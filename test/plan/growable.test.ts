/**
 * Growable (src/plan/growable.ts), the builders' append-only tables: doubling while small, then
 * whole blocks of 64 MiB (never copied while growing); get/set/truncate across block
 * boundaries; toArray and take give exactly the entries pushed, and take leaves it empty.
 */
import { describe, expect, it } from 'vitest';
import { Growable } from '../../src/plan/growable.js';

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
