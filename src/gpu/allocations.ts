/**
 * Buffers whose refusal for lack of memory is reported, not left as invalid buffers.
 *
 * WebGPU creates buffers synchronously and reports running out of memory only through an
 * error scope, after the fact; an unchecked refusal shows up later as validation errors about
 * an invalid buffer. `Allocations.create` wraps each buffer in an `out-of-memory` scope and
 * keeps the first refusal (which buffer, how many bytes), so its owner can throw a `gpu`
 * CcError naming it (`check`): once the scope has resolved, or after awaiting `settled`.
 * SwiftShader, for one, refuses a buffer of exactly its 1 GiB `maxBufferSize`.
 */
import { CcError } from '../mesh/errors.js';

export class Allocations {
  /** The first refusal, once its scope resolved: "the device refused the … buffer (N bytes)". */
  private refused: string | null = null;
  private pending: Promise<void>[] = [];

  constructor(private readonly device: GPUDevice) {}

  /** device.createBuffer in an out-of-memory error scope. */
  create(descriptor: GPUBufferDescriptor & { label: string }): GPUBuffer {
    this.device.pushErrorScope('out-of-memory');
    const buffer = this.device.createBuffer(descriptor);
    const what = `the device refused the ${descriptor.label.replace(/^ccsubdiv /, '')} buffer (${descriptor.size} bytes)`;
    this.pending.push(
      this.device.popErrorScope().then(
        (e) => {
          if (e && this.refused === null) this.refused = what;
        },
        () => {}, // a lost device is reported as lost
      ),
    );
    return buffer;
  }

  /** Throws the `gpu` CcError of the first refusal seen so far (naming the buffer), with what to do. */
  check(whatToDo: string): void {
    if (this.refused !== null) throw new CcError('gpu', `the GPU is out of memory: ${this.refused}; ${whatToDo}`);
  }

  /** Resolves once every buffer made so far was accepted or refused (then `check` reports it). */
  async settled(): Promise<void> {
    const pending = this.pending;
    this.pending = [];
    await Promise.all(pending);
  }
}
