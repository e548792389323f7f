/**
 * An append-only list of point or vertex ids, held packed while a builder fills it: each id as
 * the difference from the one before (zigzag, in 7-bit groups: LEB128), so an id near its
 * predecessor costs one or two bytes instead of four. A stencil's sources are the cage
 * vertices around one point, and a patch's 16 points are neighbours in the numbering, so the
 * plan builder's two largest tables (stencil sources, patch points: 920 bytes per face of the
 * scaling torus as u32) take about a third of that until they are done.
 *
 * Why: the builder's peak memory is its finished tables plus whatever it holds twice while
 * copying them out. A Growable's blocks and the exact-size copy `take` makes are both alive
 * until the next garbage collection, so the largest table counted twice (472 bytes per face at
 * 1 M faces). Packed, the transient is the small packed form, decoded once into the table at
 * its exact size.
 *
 * Ids are −1 (none: a patch point beyond an infinitely sharp line, kept as one byte and not a
 * difference) or whole numbers below 2^31.
 */
import { Growable } from './growable.js';

export class PackedIds {
  private readonly bytes = new Growable(Uint8Array, 4096);
  private last = 0;
  /** Ids pushed so far. */
  length = 0;

  push(id: number): void {
    this.length++;
    if (id === -1) {
      this.bytes.push(0);
      return;
    }
    const d = id - this.last;
    this.last = id;
    // Zigzag (0, −1, 1, −2 … → 0, 1, 2, 3 …), then + 1: byte 0 alone is −1.
    let z = (d >= 0 ? 2 * d : -2 * d - 1) + 1;
    while (z > 127) {
      this.bytes.push((z & 127) | 128);
      z = Math.floor(z / 128);
    }
    this.bytes.push(z);
  }

  /** The ids, decoded into a typed array of exactly `length`; the list is empty afterwards. */
  take<C extends Int32ArrayConstructor | Uint32ArrayConstructor>(ctor: C): InstanceType<C> {
    const out = new ctor(this.length) as InstanceType<C>;
    let at = 0;
    let last = 0;
    let z = 0;
    let scale = 1;
    this.bytes.drain((block, n) => {
      for (let i = 0; i < n; i++) {
        const b = block[i]!;
        z += (b & 127) * scale;
        if (b & 128) {
          scale *= 128;
          continue;
        }
        if (z === 0) out[at++] = -1;
        else {
          const u = z - 1;
          last += u % 2 === 0 ? u / 2 : -(u + 1) / 2;
          out[at++] = last;
        }
        z = 0;
        scale = 1;
      }
    });
    this.last = 0;
    this.length = 0;
    return out;
  }
}
