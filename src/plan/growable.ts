/**
 * An append-only typed array that doubles as it grows: plan tables reach hundreds of
 * millions of entries on million-face cages, past what a plain JS array may hold.
 */
type TypedCtor = Int32ArrayConstructor | Uint32ArrayConstructor | Float32ArrayConstructor | Float64ArrayConstructor | Uint8ArrayConstructor;
const KINDS: readonly TypedCtor[] = [Uint8Array, Uint32Array, Int32Array, Float32Array, Float64Array];

export class Growable<C extends TypedCtor> {
  private data: InstanceType<C>;
  length = 0;
  /** Which typed array (the order of KINDS): push stores through one site per kind. */
  private readonly kind: number;

  constructor(
    private readonly ctor: C,
    capacity = 1024,
  ) {
    this.data = new ctor(capacity) as InstanceType<C>;
    this.kind = KINDS.indexOf(ctor);
  }

  /**
   * Appends one value (the hot path: no rest-argument array). One store per array kind: a single
   * `data[i] = value` would see all five kinds and go megamorphic in V8 (the plan build and the
   * descent compile of a small cage spent 9–15% of their time in it).
   */
  push(value: number): void {
    if (this.length === this.data.length) this.grow(this.length + 1);
    const i = this.length++;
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

  private grow(need: number): void {
    const bigger = new this.ctor(Math.max(need, this.data.length * 2)) as InstanceType<C>;
    bigger.set(this.data as never);
    this.data = bigger;
  }

  /** Overwrites entry i (< length). */
  set(i: number, value: number): void {
    this.data[i] = value;
  }

  /** The filled part, as a typed array of exactly `length` (copied). */
  toArray(): InstanceType<C> {
    return this.data.slice(0, this.length) as InstanceType<C>;
  }
}
