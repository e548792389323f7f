/**
 * An append-only typed array that doubles as it grows: plan tables reach hundreds of
 * millions of entries on million-face cages, past what a plain JS array may hold.
 */
type TypedCtor = Int32ArrayConstructor | Uint32ArrayConstructor | Float32ArrayConstructor | Float64ArrayConstructor | Uint8ArrayConstructor;

export class Growable<C extends TypedCtor> {
  private data: InstanceType<C>;
  length = 0;

  constructor(
    private readonly ctor: C,
    capacity = 1024,
  ) {
    this.data = new ctor(capacity) as InstanceType<C>;
  }

  /** Appends one value (the hot path: no rest-argument array). */
  push(value: number): void {
    if (this.length === this.data.length) this.grow(this.length + 1);
    this.data[this.length++] = value;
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
