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
 * The ring iteration, most of the subdivision pass, would pay for that choice on every access
 * (SwiftShader runs every side of it: at 100 k faces 2 chunks made the pass 1.8× slower, 3
 * chunks 2.6×), so the rings are laid out to avoid it (`ringLayout`): ring by ring in the
 * order of their threads, none across a chunk boundary (a ring that would be starts the next
 * chunk), so that the iteration runs one dispatch per chunk whose module reads and writes that
 * chunk's binding directly (`wgsl(…, ringChunk)`: `ringPointAt` / `setRingPointAt`).
 *
 * Binding numbers: chunk 0 keeps the shader's own binding of `points`; chunk k ≥ 1 is
 * `POINT_CHUNK_BINDING + k − 1` in the same group (no shader uses bindings that high). Each
 * extra chunk costs one storage buffer per shader stage: the tessellation's writer already
 * binds 8, so C chunks need 7 + C (GpuSubdivision checks the device's
 * `maxStorageBuffersPerShaderStage`).
 */
import { CcError } from '../mesh/errors.js';
import { type Descent, RING_STRIDE, ringPointCount } from '../plan/descent.js';

/** Binding of chunk 1 (chunk k at POINT_CHUNK_BINDING + k − 1); chunk 0 keeps the shader's binding. */
export const POINT_CHUNK_BINDING = 32;

/** Bytes per point (vec4<f32>). */
export const POINT_BYTES = 16;

/** Which chunks a module reaches directly (PointBuffers.wgsl). */
export interface PointView {
  /** pointAt / setPointAt reach this chunk only (absent: every chunk, choosing per point). */
  pointChunk?: number;
  /** ringPointAt / setRingPointAt, this chunk's. */
  ringChunk?: number;
}

export class PointBuffers {
  /** Chunk k holds points [k·chunkPoints, (k + 1)·chunkPoints). */
  readonly buffers: GPUBuffer[] = [];

  /**
   * @param numPoints points in all
   * @param chunkPoints the most points one binding holds (a positive integer)
   * @param create makes one chunk's buffer (label, bytes)
   */
  constructor(
    readonly numPoints: number,
    readonly chunkPoints: number,
    create: (label: string, bytes: number) => GPUBuffer,
  ) {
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
   * `fn pointAt(i: u32) -> vec4f` (and, read_write, `fn setPointAt(i: u32, v: vec4f)`), which
   * choose the chunk of point i; with `view.pointChunk`, they reach that chunk only (the caller
   * knows every point they see is there), and only the chunks the view names are declared; with
   * `view.ringChunk` (read_write) also `ringPointAt` / `setRingPointAt`, that chunk's only.
   */
  wgsl(binding: number, access: 'read' | 'read_write', view: PointView = {}): string {
    const C = this.chunks;
    const name = (k: number) => (k === 0 ? 'points' : `points${k}`);
    const index = (k: number) => (k === 0 ? 'i' : `i - ${k * this.chunkPoints}u`);
    const lines = [
      `// The point buffer in ${C} storage binding${C > 1 ? 's' : ''} of up to ${this.chunkPoints} points (src/gpu/points.ts).`,
    ];
    for (const k of this.chunksOf(view))
      lines.push(`@group(0) @binding(${PointBuffers.bindingOf(binding, k)}) var<storage, ${access}> ${name(k)}: array<vec4f>;`);
    if (view.pointChunk !== undefined) {
      const k = view.pointChunk;
      lines.push(`fn pointAt(i: u32) -> vec4f { return ${name(k)}[${index(k)}]; }`);
      if (access === 'read_write') lines.push(`fn setPointAt(i: u32, v: vec4f) { ${name(k)}[${index(k)}] = v; }`);
    } else {
      // Chunk k of point i: the last test needs no comparison (ids past the end are the shader's bug either way).
      const select = (body: (k: number) => string) => {
        const out: string[] = [];
        for (let k = 0; k < C; k++) out.push(k < C - 1 ? `  if (i < ${(k + 1) * this.chunkPoints}u) { ${body(k)} }` : `  ${body(k)}`);
        return out;
      };
      lines.push('fn pointAt(i: u32) -> vec4f {', ...select((k) => `return ${name(k)}[${index(k)}];`), '}');
      if (access === 'read_write')
        lines.push(
          'fn setPointAt(i: u32, v: vec4f) {',
          ...select((k) => `${name(k)}[${index(k)}] = v;${k < C - 1 ? ' return;' : ''}`),
          '}',
        );
    }
    if (view.ringChunk !== undefined) {
      const k = view.ringChunk;
      lines.push(`// The ring points of chunk ${k} (ringLayout: a ring's points are all in one chunk).`);
      lines.push(`fn ringPointAt(i: u32) -> vec4f { return ${name(k)}[${index(k)}]; }`);
      lines.push(`fn setRingPointAt(i: u32, v: vec4f) { ${name(k)}[${index(k)}] = v; }`);
    }
    return `${lines.join('\n')}\n`;
  }

  /** The chunks a view declares: every chunk, or those it names. */
  private chunksOf(view: PointView): number[] {
    if (view.pointChunk === undefined) return this.buffers.map((_, k) => k);
    return [...new Set([view.pointChunk, ...(view.ringChunk !== undefined ? [view.ringChunk] : [])])].sort((a, b) => a - b);
  }

  /**
   * Bind group entries of the chunks, chunk 0 at `binding`: every chunk, or the view's (of
   * those, the ones `used` lists: an entry point that reads only its ring chunk binds only it).
   */
  entries(binding: number, view: PointView = {}, used?: number[]): GPUBindGroupEntry[] {
    const ks = this.chunksOf(view).filter((k) => !used || used.includes(k));
    return ks.map((k) => ({ binding: PointBuffers.bindingOf(binding, k), resource: { buffer: this.buffers[k]! } }));
  }

  /** Bind group layout entries of the chunks (compute stage), chunk 0 at `binding`. */
  layoutEntries(binding: number, type: GPUBufferBindingType): GPUBindGroupLayoutEntry[] {
    return this.buffers.map((_, k) => ({
      binding: PointBuffers.bindingOf(binding, k),
      visibility: GPUShaderStage.COMPUTE,
      buffer: { type },
    }));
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
}

/** Where the rings' points go in the point buffer (PointBuffers' header). */
export interface RingLayout {
  /** Per ring, its first point relative to the descent's ringPointBase (the ring record's word 4 on the GPU). */
  first: Uint32Array;
  /** Points in all: cage, plan, derived, the rings and the padding that keeps each ring in one chunk. */
  numPoints: number;
  /** Per chunk k, its sector threads: [threadBegin[k], threadBegin[k + 1]) of the descent's ringThreads. */
  threadBegin: Uint32Array;
}

/**
 * The rings' points ring by ring in thread order (`Descent.ringThreads`: rings with more blocks
 * first), each ring within one chunk of `chunkPoints`: so chunk k's rings are one run of
 * threads, and a ring-iteration step, which runs a prefix of the threads, runs a run of them
 * in each chunk.
 */
export function ringLayout(d: Descent, numBase: number, chunkPoints: number): RingLayout {
  const numRings = d.rings.length / RING_STRIDE;
  const first = new Uint32Array(numRings);
  const base = numBase + d.ringPointBase; // global index of the first ring point
  const threadBegin: number[] = [0];
  let at = base;
  for (let th = 0; th < d.ringThreads.length; ) {
    const r = d.ringThreads[th]!;
    const n = d.rings[RING_STRIDE * r]!;
    const size = ringPointCount(n, d.rings[RING_STRIDE * r + 2]!);
    if (size > chunkPoints)
      throw new CcError(
        'gpu',
        `a ring of valence ${n} needs ${size} points, more than one storage binding of this device holds (${chunkPoints})`,
      );
    const k = Math.floor(at / chunkPoints);
    if (Math.floor((at + size - 1) / chunkPoints) !== k) at = (k + 1) * chunkPoints;
    // Threads of chunks that this ring passed over (no ring of theirs) begin here too.
    while (threadBegin.length <= Math.floor(at / chunkPoints)) threadBegin.push(th);
    first[r] = at - base;
    at += size;
    th += n;
  }
  const numPoints = Math.max(at, base);
  const chunks = Math.max(1, Math.ceil(numPoints / chunkPoints));
  while (threadBegin.length <= chunks) threadBegin.push(d.ringThreads.length);
  return { first, numPoints, threadBegin: Uint32Array.from(threadBegin) };
}

/** The ring iteration's workgroups (ring.wgsl ringRefine), chunk by chunk. */
export interface RingWorkgroups {
  /** Per workgroup (4 words): its sector threads [begin, end) of ringThreads, whole rings only, and the most block steps any of its rings takes. */
  groups: Uint32Array<ArrayBuffer>;
  /** Per chunk k, its workgroups: [groupBegin[k], groupBegin[k + 1]). */
  groupBegin: Uint32Array;
  /** The most block steps of any ring (blocks − 1). */
  maxSteps: number;
}

/**
 * Rings packed into 64-thread workgroups in thread order, none split between two (its sectors
 * step together between barriers), none across a chunk's run; a ring of valence over 64 gets
 * a workgroup of its own, whose threads take its sectors in turn.
 */
export function ringWorkgroups(d: Descent, layout: RingLayout, threads = 64): RingWorkgroups {
  const groups: number[] = [];
  const groupBegin: number[] = [0];
  let maxSteps = 0;
  const T = layout.threadBegin;
  for (let k = 0; k + 1 < T.length; k++) {
    let begin = T[k]!;
    let steps = 0;
    for (let th = T[k]!; th < T[k + 1]!; ) {
      const r = d.ringThreads[th]!;
      const n = d.rings[RING_STRIDE * r]!;
      if (th > begin && th + n - begin > threads) {
        groups.push(begin, th, steps, 0);
        begin = th;
        steps = 0;
      }
      steps = Math.max(steps, d.rings[RING_STRIDE * r + 2]! - 1);
      maxSteps = Math.max(maxSteps, steps);
      th += n;
    }
    if (T[k + 1]! > begin) groups.push(begin, T[k + 1]!, steps, 0);
    groupBegin.push(groups.length / 4);
  }
  return { groups: Uint32Array.from(groups), groupBegin: Uint32Array.from(groupBegin), maxSteps };
}
