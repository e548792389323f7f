/**
 * An append-only typed array: plan tables reach hundreds of millions of entries on
 * million-face cages, past what a plain JS array may hold. Small, it doubles as it grows;
 * from BLOCK entries on it grows by whole blocks instead, so that growing never copies (a
 * doubling array held up to three times its final size at once: the old buffer, the new one,
 * and the exact copy `toArray` returns), and `take` hands the entries over block by block,
 * freeing each as it goes: at most one block of slack on top of the result.
 */
type TypedCtor = Int32ArrayConstructor | Uint32ArrayConstructor | Float32ArrayConstructor | Float64ArrayConstructor | Uint8ArrayConstructor;
const KINDS: readonly TypedCtor[] = [Uint8Array, Uint32Array, Int32Array, Float32Array, Float64Array];

/** Entries per block once grown: 2^20 (8 MB of float64). */
const BLOCK_BITS = 20;
const BLOCK = 1 << BLOCK_BITS;
const BLOCK_MASK = BLOCK - 1;

export class Growable<C extends TypedCtor> {
  /** Blocks 0 … n − 1: block 0 doubles up to BLOCK entries, later ones are BLOCK long. */
  private blocks: InstanceType<C>[];
  /** The last block, and the index of its first entry. */
  private data: InstanceType<C>;
  private base = 0;
  length = 0;
  /** Which typed array (the order of KINDS): push stores through one site per kind. */
  private readonly kind: number;

  constructor(
    private readonly ctor: C,
    private readonly capacity = 1024,
  ) {
    this.data = new ctor(Math.min(capacity, BLOCK)) as InstanceType<C>;
    this.blocks = [this.data];
    this.kind = KINDS.indexOf(ctor);
  }

  /**
   * Appends one value (the hot path: no rest-argument array). One store per array kind: a single
   * `data[i] = value` would see all five kinds and go megamorphic in V8 (the plan build and the
   * descent compile of a small cage spent 9–15% of their time in it).
   */
  push(value: number): void {
    if (this.length - this.base === this.data.length) this.grow();
    const i = this.length++ - this.base;
    switch (this.kind) {
      case 0:
        (this.data as Uint8Array)[i] = value;
        break;
      case 1:
        (this.data as Uint32Array)[i] = value;
        break;
      case 2:
        (this.data as Int32Array)[i] = value;
        break;
      case 3:
        (this.data as Float32Array)[i] = value;
        break;
      default:
        (this.data as Float64Array)[i] = value;
    }
  }

  private grow(): void {
    if (this.data.length < BLOCK) {
      const bigger = new this.ctor(Math.min(BLOCK, this.data.length * 2)) as InstanceType<C>;
      bigger.set(this.data as never);
      this.data = bigger;
      this.blocks[0] = bigger;
    } else {
      this.base += BLOCK;
      this.data = new this.ctor(BLOCK) as InstanceType<C>;
      this.blocks.push(this.data);
    }
  }

  /** Entry i (< length). */
  get(i: number): number {
    return this.blocks[i >>> BLOCK_BITS]![i & BLOCK_MASK]!;
  }

  /** Overwrites entry i (< length). */
  set(i: number, value: number): void {
    this.blocks[i >>> BLOCK_BITS]![i & BLOCK_MASK] = value;
  }

  /** Drops the entries from n on (n ≤ length): a compile step rolled back. */
  truncate(n: number): void {
    this.length = Math.min(this.length, n);
    const keep = Math.max(1, Math.ceil(this.length / BLOCK));
    if (keep < this.blocks.length && this.blocks.length > 1) {
      this.blocks.length = keep;
      this.data = this.blocks[keep - 1]!;
      this.base = (keep - 1) * BLOCK;
    }
  }

  /** The filled part, as a typed array of exactly `length` (copied). */
  toArray(): InstanceType<C> {
    const out = new this.ctor(this.length) as InstanceType<C>;
    for (let b = 0; b < this.blocks.length; b++) {
      const from = b * BLOCK;
      const n = Math.min(this.length - from, this.blocks[b]!.length);
      if (n <= 0) break;
      out.set(this.blocks[b]!.subarray(0, n) as never, from);
    }
    return out;
  }

  /**
   * The filled part, as `toArray`, freeing each block once copied: the Growable is empty
   * afterwards. What the builders call on their finished tables, so that a table is never
   * held twice over.
   */
  take(): InstanceType<C> {
    const out = new this.ctor(this.length) as InstanceType<C>;
    for (let b = 0; b < this.blocks.length; b++) {
      const from = b * BLOCK;
      const n = Math.min(this.length - from, this.blocks[b]!.length);
      if (n > 0) out.set(this.blocks[b]!.subarray(0, n) as never, from);
      this.blocks[b] = undefined as never; // freed now, not when the last block is copied
    }
    this.data = new this.ctor(Math.min(this.capacity, BLOCK)) as InstanceType<C>;
    this.blocks = [this.data];
    this.base = 0;
    this.length = 0;
    return out;
  }
}
