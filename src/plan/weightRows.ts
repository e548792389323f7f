/**
 * Stencil weight rows stored once each. A stencil's weights depend only on the topology and
 * sharpness around its point (Catmull-Clark's masks), not on which vertices it names, so a cage
 * of a million faces has a few hundred distinct rows among millions of points (the scaling torus
 * of bench/scaling.mjs: 701 distinct rows, 7,488 weights, for 291,366 points and 2.5 M entries
 * at 21 k faces). The plan keeps one offset per point into the distinct rows
 * (Plan.stencilWeightOffsets) instead of one float64 per entry: 8 bytes an entry become 4 a point.
 *
 * Rows are equal when their weights are bit for bit equal (0 and −0 differ), so sharing them
 * changes no sum anywhere: every evaluator reads the very weights it read before.
 *
 * The same set, of float32 rows, stores the patches' line sharpnesses once each
 * (Plan.patchSharpnessRows): four per patch, and a cage has a handful of distinct fours (all
 * zero where nothing is creased), so 16 bytes a patch become 4.
 */
import { Growable } from './growable.js';

type RowCtor = Float64ArrayConstructor | Float32ArrayConstructor;

/** Open-addressing hash set of weight rows; `add` returns where a row's weights start in `take()`. */
export class WeightRows<C extends RowCtor = Float64ArrayConstructor> {
  private readonly weights: Growable<C>;
  /** Per distinct row: its first weight and its length. */
  private readonly starts = new Growable(Uint32Array);
  private readonly lengths = new Growable(Uint32Array);
  /** Slots: distinct row id + 1, 0 empty; a power of two, at most half full. */
  private slots = new Int32Array(1024);
  private readonly bits = new Float64Array(1);
  private readonly words = new Uint32Array(this.bits.buffer);
  /** A row's values as the table stores them (rounded to float32 for a float32 table), so equal means equal as stored. */
  private row: Float32Array | null;

  constructor(ctor: C = Float64Array as C) {
    this.weights = new Growable(ctor);
    this.row = ctor === Float32Array ? new Float32Array(16) : null;
  }

  /** The distinct rows so far. */
  get size(): number {
    return this.starts.length;
  }

  /** The offset of the row `w[0 .. n)` in the table (an existing equal row's, or a new one's). */
  add(values: ArrayLike<number>, n: number = values.length): number {
    const w = this.stored(values, n);
    const h = this.hash(w, n);
    const mask = this.slots.length - 1;
    for (let s = h & mask; ; s = (s + 1) & mask) {
      const id = this.slots[s]! - 1;
      if (id < 0) {
        const start = this.weights.length;
        for (let i = 0; i < n; i++) this.weights.push(w[i]!);
        this.starts.push(start);
        this.lengths.push(n);
        this.slots[s] = this.starts.length;
        if (2 * this.starts.length > this.slots.length) this.rehash();
        return start;
      }
      if (this.lengths.get(id) === n && this.equal(this.starts.get(id), w, n)) return this.starts.get(id);
    }
  }

  /** The distinct rows' weights, end to end (the builder hands them over; the table is spent). */
  take(): InstanceType<C> {
    return this.weights.take();
  }

  /** `values[0 .. n)` as the table would store them. */
  private stored(values: ArrayLike<number>, n: number): ArrayLike<number> {
    if (!this.row) return values;
    if (this.row.length < n) this.row = new Float32Array(n);
    for (let i = 0; i < n; i++) this.row[i] = values[i]!;
    return this.row;
  }

  private equal(start: number, w: ArrayLike<number>, n: number): boolean {
    for (let i = 0; i < n; i++) {
      const a = this.weights.get(start + i);
      const b = w[i]!;
      if (a !== b || (a === 0 && 1 / a !== 1 / b)) return false;
    }
    return true;
  }

  /** FNV-1a-like mix of the weights' bits (and the length). */
  private hash(w: ArrayLike<number>, n: number): number {
    let h = 0x811c9dc5 ^ n;
    for (let i = 0; i < n; i++) {
      this.bits[0] = w[i]!;
      h = Math.imul(h ^ this.words[0]!, 0x01000193);
      h = Math.imul(h ^ this.words[1]!, 0x01000193);
    }
    return (h ^ (h >>> 15)) >>> 0;
  }

  private rehash(): void {
    const slots = new Int32Array(this.slots.length * 2);
    const mask = slots.length - 1;
    const row: number[] = [];
    for (let id = 0; id < this.starts.length; id++) {
      row.length = 0;
      const start = this.starts.get(id);
      for (let i = 0; i < this.lengths.get(id); i++) row.push(this.weights.get(start + i));
      let s = this.hash(row, row.length) & mask;
      while (slots[s] !== 0) s = (s + 1) & mask;
      slots[s] = id + 1;
    }
    this.slots = slots;
  }
}
