/**
 * An append-only typed array: plan tables reach hundreds of millions of entries on
 * million-face cages, past what a plain JS array may hold. Small, it doubles as it grows (up to
 * DOUBLING_BYTES); then it grows by whole blocks of 64 MiB instead, so that growing never
 * copies (a doubling array held up to three times its final size at once: the old buffer, the
 * new one, and the exact copy `toArray` returns), and `take` hands the entries over block by
 * block, freeing each as it goes.
 *
 * Why blocks of 64 MiB: resident memory, not just live bytes. A block's pages become resident
 * only when written, so the unwritten rest of the last block costs address space, not memory.
 * And an allocation that size is always its own mapping (glibc's malloc maps anything above
 * 32 MiB, its largest mmap threshold), given back to the system when freed. Blocks of a few MiB
 * came from the malloc heap once its threshold had risen, and the heap kept their pages after
 * `take` freed them: the plan builder's peak resident set was 1 KB per cage face above its live
 * tables at 200 k faces.
 */
type TypedCtor = Int32ArrayConstructor | Uint32ArrayConstructor | Float32ArrayConstructor | Float64ArrayConstructor | Uint8ArrayConstructor;
const KINDS: readonly TypedCtor[] = [Uint8Array, Uint32Array, Int32Array, Float32Array, Float64Array];

/** Bytes per block once grown: 2^26, above glibc's largest mmap threshold (32 MiB). */
const BLOCK_BYTES_LOG2 = 26;
/** Up to this many bytes the first block doubles; past it, it becomes a whole block. */
const DOUBLING_BYTES = 1 << 20;

export class Growable<C extends TypedCtor> {
  /** Blocks 0 … n − 1: block 0 doubles up to DOUBLING_BYTES then is `block` entries long, as later ones are. */
  private blocks: InstanceType<C>[];
  /** Entries per block (2^bits: 64 MiB of this kind) and their index mask. */
  private readonly bits: number;
  private readonly block: number;
  private readonly mask: number;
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
    this.bits = BLOCK_BYTES_LOG2 - Math.log2(ctor.BYTES_PER_ELEMENT);
    this.block = 2 ** this.bits;
    this.mask = this.block - 1;
    this.data = new ctor(this.firstSize()) as InstanceType<C>;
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

  /** The first block's first size: `capacity`, within the doubling range. */
  private firstSize(): number {
    return Math.max(1, Math.min(this.capacity, DOUBLING_BYTES / this.ctor.BYTES_PER_ELEMENT, this.block));
  }

  private grow(): void {
    if (this.data.length < this.block) {
      const doubled = this.data.length * 2;
      const bigger = new this.ctor(doubled * this.ctor.BYTES_PER_ELEMENT > DOUBLING_BYTES ? this.block : doubled) as InstanceType<C>;
      bigger.set(this.data as never);
      this.data = bigger;
      this.blocks[0] = bigger;
    } else {
      this.base += this.block;
      this.data = new this.ctor(this.block) as InstanceType<C>;
      this.blocks.push(this.data);
    }
  }

  /** Entry i (< length). */
  get(i: number): number {
    return this.blocks[i >>> this.bits]![i & this.mask]!;
  }

  /** Overwrites entry i (< length). */
  set(i: number, value: number): void {
    this.blocks[i >>> this.bits]![i & this.mask] = value;
  }

  /** Drops the entries from n on (n ≤ length): a compile step rolled back. */
  truncate(n: number): void {
    this.length = Math.min(this.length, n);
    const keep = Math.max(1, Math.ceil(this.length / this.block));
    if (keep < this.blocks.length && this.blocks.length > 1) {
      this.blocks.length = keep;
      this.data = this.blocks[keep - 1]!;
      this.base = (keep - 1) * this.block;
    }
  }

  /** Empties it and lets its blocks go (a working table no longer needed: not held through the copies that follow). */
  release(): void {
    this.data = new this.ctor(this.firstSize()) as InstanceType<C>;
    this.blocks = [this.data];
    this.base = 0;
    this.length = 0;
  }

  /**
   * Hands the filled part to `visit` block by block, in order (each block's first `n`
   * entries), letting each go once visited: the Growable is empty afterwards. For a reader
   * that turns the entries into something else (PackedIds decoding into its table).
   */
  drain(visit: (block: InstanceType<C>, n: number) => void): void {
    for (let b = 0; b < this.blocks.length; b++) {
      const n = Math.min(this.length - b * this.block, this.blocks[b]!.length);
      if (n > 0) visit(this.blocks[b]!, n);
      this.blocks[b] = undefined as never;
    }
    this.release();
  }

  /** The filled part, as a typed array of exactly `length` (copied). */
  toArray(): InstanceType<C> {
    const out = new this.ctor(this.length) as InstanceType<C>;
    for (let b = 0; b < this.blocks.length; b++) {
      const from = b * this.block;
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
      const from = b * this.block;
      const n = Math.min(this.length - from, this.blocks[b]!.length);
      if (n > 0) out.set(this.blocks[b]!.subarray(0, n) as never, from);
      this.blocks[b] = undefined as never; // freed now, not when the last block is copied
    }
    this.data = new this.ctor(this.firstSize()) as InstanceType<C>;
    this.blocks = [this.data];
    this.base = 0;
    this.length = 0;
    return out;
  }
}
