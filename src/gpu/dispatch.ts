/**
 * What every GPU pass here shares: the dispatch grid for a count of workgroups, compute pass
 * descriptors, bind group layout entries, and GpuResources — buffers made against the device's
 * binding limit in out-of-memory scopes (allocations.ts), uploads and read backs.
 */
import { CcError } from '../mesh/errors.js';
import { Allocations } from './allocations.js';

/** Threads per workgroup of the one-thread-per-item kernels (`@workgroup_size(64)`). */
export const WORKGROUP = 64;
/** The most workgroups along one dimension of a dispatch (WebGPU's default limit). */
export const MAX_GROUPS_X = 65535;

/** A 2D dispatch grid for `groups` workgroups (x ≤ 65535). */
export function grid(groups: number): [number, number] {
  const x = Math.max(1, Math.min(groups, MAX_GROUPS_X));
  return [x, Math.max(1, Math.ceil(groups / x))];
}

/** The grid of one thread per item for `items` items (at least one workgroup). */
export function threadGrid(items: number): [number, number] {
  return grid(Math.ceil(Math.max(1, items) / WORKGROUP));
}

/**
 * GPU timestamps of the passes an encode records (the device needs the feature
 * 'timestamp-query'), written into the caller's query set at the given indices.
 */
export interface PassTimestampWrites {
  /** The subdivision pass: recorded only when the cage changed (setCage) since the last encode. */
  subdivision?: GPUComputePassTimestampWrites;
  /** The tessellation pass: not recorded when nothing fits (uniform, `segments: 0`). */
  tessellation?: GPUComputePassTimestampWrites;
}

/** A compute pass descriptor, with timestamp writes only when given (leaves the descriptor as before otherwise). */
export function passDescriptor(label: string, timestampWrites?: GPUComputePassTimestampWrites): GPUComputePassDescriptor {
  return timestampWrites ? { label, timestampWrites } : { label };
}

/** A compute-stage buffer entry of a bind group layout. */
export function bufferLayoutEntry(binding: number, type: GPUBufferBindingType): GPUBindGroupLayoutEntry {
  return { binding, visibility: GPUShaderStage.COMPUTE, buffer: { type } };
}

/**
 * Buffers of one owner (a GpuSubdivision): each checked against `maxBinding` (the device's
 * storage binding and buffer size limits, or a test's smaller one) and made in an out-of-memory
 * error scope, so a refusal is reported by `allocations.check` naming the buffer.
 */
export class GpuResources {
  readonly allocations: Allocations;

  constructor(
    readonly device: GPUDevice,
    readonly maxBinding: number,
  ) {
    this.allocations = new Allocations(device);
  }

  createBuffer(label: string, size: number, usage: GPUBufferUsageFlags): GPUBuffer {
    const bytes = Math.max(16, Math.ceil(size / 4) * 4);
    if (bytes > this.maxBinding) {
      throw new CcError(
        'gpu',
        `the ${label} buffer needs ${bytes} bytes, more than this device allows in one storage binding (${this.maxBinding}); ` +
          'the cage is too large for this device',
      );
    }
    // Out of memory is an error scope, not an exception: its refusal is kept for the owner's check.
    return this.allocations.create({ label: `ccsubdiv ${label}`, size: bytes, usage });
  }

  /** A storage buffer holding `data`. */
  upload(label: string, data: Uint32Array<ArrayBuffer> | Float32Array<ArrayBuffer>): GPUBuffer {
    const buffer = this.createBuffer(label, data.byteLength, GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST);
    this.device.queue.writeBuffer(buffer, 0, data);
    return buffer;
  }

  /** The first `bytes` of `buffer` (a COPY_SRC buffer), through a staging buffer. */
  async read(buffer: GPUBuffer, bytes: number): Promise<ArrayBuffer> {
    if (bytes === 0) return new ArrayBuffer(0);
    const size = Math.ceil(bytes / 4) * 4;
    const usage = GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST;
    const staging = this.device.createBuffer({ label: 'ccsubdiv readback', size, usage });
    const enc = this.device.createCommandEncoder();
    enc.copyBufferToBuffer(buffer, 0, staging, 0, size);
    this.device.queue.submit([enc.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const out = staging.getMappedRange().slice(0, bytes);
    staging.unmap();
    staging.destroy();
    return out;
  }
}
