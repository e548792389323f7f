/**
 * The point buffer in one or more storage bindings.
 *
 * GpuSubdivision's point buffer (the cage, the plan's points, the derived points and the ring
 * points, one vec4<f32> each) is the largest buffer it holds: about 1.6 KB per face of a
 * triangle-heavy cage, so a million faces pass SwiftShader's 1 GiB `maxStorageBufferBindingSize`
 * (and WebGPU's default of 128 MiB at about 80 k faces). Past the device's limit the points are
 * split into *chunks* of `chunkPoints` points, one GPUBuffer and one storage binding each, and
 * every shader that reads or writes points goes through `pointAt(i)` / `setPointAt(i, v)`,
 * which this module declares in WGSL for the chunk count at hand. With one chunk (every cage
 * that fits one binding) the accessors are the plain array access they replace, so nothing
 * changes for them.
 *
 * Binding numbers: chunk 0 keeps the shader's own binding of `points`; chunk k ≥ 1 is
 * `POINT_CHUNK_BINDING + k − 1` in the same group (no shader uses bindings that high). Each
 * extra chunk costs one storage buffer per shader stage: the tessellation's writer already
 * binds 8, so C chunks need 7 + C (GpuSubdivision checks the device's
 * `maxStorageBuffersPerShaderStage`).
 */
import { CcError } from '../mesh/errors.js';

/** Binding of chunk 1 (chunk k at POINT_CHUNK_BINDING + k − 1); chunk 0 keeps the shader's binding. */
export const POINT_CHUNK_BINDING = 32;

/** Bytes per point (vec4<f32>). */
export const POINT_BYTES = 16;

export class PointBuffers {
  /** Chunk k holds points [k·chunkPoints, (k + 1)·chunkPoints). */
  readonly buffers: GPUBuffer[] = [];

  /**
   * @param numPoints points in all
   * @param chunkPoints the most points one binding holds
   * @param create makes one chunk's buffer (label, bytes)
   */
  constructor(
    readonly numPoints: number,
    readonly chunkPoints: number,
    create: (label: string, bytes: number) => GPUBuffer,
  ) {
    if (!(Number.isInteger(chunkPoints) && chunkPoints >= 1)) throw new CcError('option', `points per binding must be a positive integer, got ${chunkPoints}`);
    const chunks = Math.max(1, Math.ceil(numPoints / chunkPoints));
    for (let k = 0; k < chunks; k++) {
      const n = Math.min(chunkPoints, numPoints - k * chunkPoints);
      this.buffers.push(create(chunks === 1 ? 'points' : `points ${k + 1}/${chunks}`, POINT_BYTES * Math.max(1, n)));
    }
  }

  get chunks(): number {
    return this.buffers.length;
  }

  /** The binding of chunk k when chunk 0 is at `binding`. */
  static bindingOf(binding: number, k: number): number {
    return k === 0 ? binding : POINT_CHUNK_BINDING + k - 1;
  }

  /**
   * WGSL for a module whose `points` are at `binding`: the chunks' declarations and
   * `fn pointAt(i: u32) -> vec4f` (and, read_write, `fn setPointAt(i: u32, v: vec4f)`).
   */
  wgsl(binding: number, access: 'read' | 'read_write'): string {
    const C = this.chunks;
    const name = (k: number) => (k === 0 ? 'points' : `points${k}`);
    const lines = [`// The point buffer in ${C} storage binding${C > 1 ? 's' : ''} of up to ${this.chunkPoints} points (src/gpu/points.ts).`];
    for (let k = 0; k < C; k++) lines.push(`@group(0) @binding(${PointBuffers.bindingOf(binding, k)}) var<storage, ${access}> ${name(k)}: array<vec4f>;`);
    // Chunk k of point i: the last test needs no comparison (ids past the end are the shader's bug either way).
    const select = (body: (k: number, index: string) => string) => {
      const out: string[] = [];
      for (let k = 0; k < C; k++) {
        const index = k === 0 ? 'i' : `i - ${k * this.chunkPoints}u`;
        if (k < C - 1) out.push(`  if (i < ${(k + 1) * this.chunkPoints}u) { ${body(k, index)} }`);
        else out.push(`  ${body(k, index)}`);
      }
      return out;
    };
    lines.push('fn pointAt(i: u32) -> vec4f {', ...select((k, index) => `return ${name(k)}[${index}];`), '}');
    if (access === 'read_write') lines.push('fn setPointAt(i: u32, v: vec4f) {', ...select((k, index) => `${name(k)}[${index}] = v;${k < C - 1 ? ' return;' : ''}`), '}');
    return lines.join('\n') + '\n';
  }

  /** Bind group entries of the chunks, chunk 0 at `binding`. */
  entries(binding: number): GPUBindGroupEntry[] {
    return this.buffers.map((buffer, k) => ({ binding: PointBuffers.bindingOf(binding, k), resource: { buffer } }));
  }

  /** Bind group layout entries of the chunks (compute stage), chunk 0 at `binding`. */
  layoutEntries(binding: number, type: GPUBufferBindingType): GPUBindGroupLayoutEntry[] {
    return this.buffers.map((_, k) => ({ binding: PointBuffers.bindingOf(binding, k), visibility: GPUShaderStage.COMPUTE, buffer: { type } }));
  }

  /** Writes vec4 points (4 floats each) from point `first` on, across chunks. */
  write(queue: GPUQueue, first: number, data: Float32Array<ArrayBuffer>): void {
    const n = data.length / 4;
    for (let i = 0; i < n; ) {
      const k = Math.floor((first + i) / this.chunkPoints);
      const at = first + i - k * this.chunkPoints;
      const m = Math.min(n - i, this.chunkPoints - at);
      queue.writeBuffer(this.buffers[k]!, POINT_BYTES * at, data, 4 * i, 4 * m);
      i += m;
    }
  }

  /** Bytes of chunk k that hold points (the rest of a chunk's buffer is padding). */
  chunkBytes(k: number): number {
    return POINT_BYTES * Math.min(this.chunkPoints, this.numPoints - k * this.chunkPoints);
  }

  destroy(): void {
    for (const b of this.buffers) b.destroy();
  }
}
