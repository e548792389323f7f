/**
 * GPU times of the subdivision and tessellation passes from `timestamp-query` (only when the
 * device has the feature): the passes write four timestamps into a query set, resolved and
 * read back at most a few times a second, one read-back in flight, never waited on in a frame.
 * No CPU time ever stands in for these numbers: without the feature there are none.
 */
import type { PassTimestampWrites } from 'ccsubdiv';

const INTERVAL_MS = 250;
/** How far back the rolling plot's samples go. */
export const HISTORY_MS = 10_000;

/** One read-back: when it arrived (performance.now()) and the passes' GPU milliseconds (null: that pass did not run). */
export interface PassSample {
  t: number;
  subdivisionMs: number | null;
  tessellationMs: number | null;
}

export class PassTimer {
  /** Last measured GPU milliseconds (null: not measured yet). */
  subdivisionMs: number | null = null;
  tessellationMs: number | null = null;
  /** The samples of the last HISTORY_MS, oldest first (the stats' rolling plot). */
  readonly history: PassSample[] = [];
  private readonly querySet: GPUQuerySet;
  private readonly resolveBuffer: GPUBuffer;
  private readonly readBuffer: GPUBuffer;
  private busy = false;
  private sampling = false;
  private last = -Infinity;

  /** A timer, or null when the device has no 'timestamp-query'. */
  static create(device: GPUDevice): PassTimer | null {
    return device.features.has('timestamp-query') ? new PassTimer(device) : null;
  }

  private constructor(device: GPUDevice) {
    // Four timestamps: subdivision begin, end, tessellation begin, end.
    this.querySet = device.createQuerySet({ label: 'viewer pass timestamps', type: 'timestamp', count: 4 });
    // Where resolveQuerySet writes them (a query-resolve buffer cannot be mapped).
    this.resolveBuffer = device.createBuffer({
      label: 'viewer timestamps resolved',
      size: 32,
      usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC,
    });
    // Mappable copy for the read-back.
    this.readBuffer = device.createBuffer({
      label: 'viewer timestamps read-back',
      size: 32,
      usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST,
    });
  }

  /** Forget the last numbers (new model): the next frame is sampled. */
  reset(): void {
    this.subdivisionMs = null;
    this.tessellationMs = null;
    this.last = -Infinity;
    this.history.length = 0;
  }

  /** This frame's timestampWrites, or undefined when no sample is due. */
  begin(now: number): PassTimestampWrites | undefined {
    this.sampling = !this.busy && now - this.last >= INTERVAL_MS;
    if (!this.sampling) return undefined;
    this.last = now;
    const q = this.querySet;
    return {
      subdivision: { querySet: q, beginningOfPassWriteIndex: 0, endOfPassWriteIndex: 1 },
      tessellation: { querySet: q, beginningOfPassWriteIndex: 2, endOfPassWriteIndex: 3 },
    };
  }

  /** After the passes, in the same encoder: resolve and copy for the read-back. */
  resolve(encoder: GPUCommandEncoder): void {
    if (!this.sampling) return;
    encoder.resolveQuerySet(this.querySet, 0, 4, this.resolveBuffer, 0);
    encoder.copyBufferToBuffer(this.resolveBuffer, 0, this.readBuffer, 0, 32);
  }

  /** After submit: read the sample; `subdivided` / `tessellated` say which passes ran this frame. */
  read(subdivided: boolean, tessellated: boolean, done: () => void): void {
    if (!this.sampling) return;
    this.sampling = false;
    this.busy = true;
    this.readBuffer.mapAsync(GPUMapMode.READ).then(
      () => {
        const t = new BigInt64Array(this.readBuffer.getMappedRange().slice(0));
        this.readBuffer.unmap();
        this.busy = false;
        const ms = (a: bigint, b: bigint) => (b >= a ? Number(b - a) / 1e6 : null);
        if (subdivided) this.subdivisionMs = ms(t[0]!, t[1]!);
        if (tessellated) this.tessellationMs = ms(t[2]!, t[3]!);
        const at = performance.now();
        this.history.push({
          t: at,
          subdivisionMs: subdivided ? ms(t[0]!, t[1]!) : null,
          tessellationMs: tessellated ? ms(t[2]!, t[3]!) : null,
        });
        while (this.history.length && this.history[0]!.t < at - HISTORY_MS) this.history.shift();
        done();
      },
      () => {
        this.busy = false; // device lost: nothing to read
      },
    );
  }

  destroy(): void {
    this.querySet.destroy();
    this.resolveBuffer.destroy();
    this.readBuffer.destroy();
  }
}
