/**
 * The tessellation's output buffers (what SurfaceRenderer draws), shared by the uniform and the
 * adaptive pass and grown on demand, and their read back into the CPU Tessellation format.
 */
import type { Tessellation } from '../tess/uniform.js';
import type { GpuResources } from './dispatch.js';
import type { SurfaceBuffers } from './render.js';

/** Bytes per output vertex (position, normal as f32) and per triangle (3 indices; its info word is 4 more). */
export const VERTEX_BYTES = 24;
export const INDEX_BYTES = 12;
/** Bytes of `drawArgs`: 4 draw words, then (adaptive) the GPU's totals: vertices, triangles, overflow; at byte 32 the 5 words of drawIndexedIndirect. */
const DRAW_ARGS_BYTES = 64;
/** Byte offset in `drawArgs` of the GPU-written drawIndexedIndirect arguments [indexCount, 1, 0, 0, 0]. */
export const INDEXED_DRAW_ARGS_OFFSET = 32;
/** The output buffers double as an engine's vertex and index buffers (zero-copy interop, docs/integration.md). */
const VERTEX_USAGE = () => GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.VERTEX;
const INDEX_USAGE = () => GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.INDEX;

export class OutputBuffers {
  /** One object for the buffers' lifetime: reallocation replaces its fields (callers keep it). */
  readonly buffers: SurfaceBuffers & { stats: GPUBuffer; indexedDrawArgsOffset: number };
  capacity = { vertices: 1, triangles: 1 };
  /** How many times the vertex, index and info buffers were replaced (GpuSubdivision.outputVersion). */
  reallocations = 0;
  /** Called after the vertex, index and info buffers were replaced (bind groups that hold them). */
  private readonly rebinds: (() => void)[] = [];

  constructor(private readonly res: GpuResources) {
    const STORAGE = GPUBufferUsage.STORAGE;
    const SRC = GPUBufferUsage.COPY_SRC;
    const DST = GPUBufferUsage.COPY_DST;
    this.buffers = {
      vertices: res.createBuffer('output vertices', VERTEX_BYTES, VERTEX_USAGE()),
      indices: res.createBuffer('output indices', INDEX_BYTES, INDEX_USAGE()),
      triangleInfo: res.createBuffer('output triangle info', 4, STORAGE | SRC),
      drawArgs: res.createBuffer('indirect draw arguments', DRAW_ARGS_BYTES, STORAGE | GPUBufferUsage.INDIRECT | SRC | DST),
      drawArgsOffset: 0,
      indexedDrawArgsOffset: INDEXED_DRAW_ARGS_OFFSET,
      stats: res.createBuffer('tessellation totals', 16, STORAGE | SRC | DST),
    };
  }

  /** Calls `rebind` whenever the buffers are reallocated. */
  onRealloc(rebind: () => void): void {
    this.rebinds.push(rebind);
  }

  /** Grows the buffers to hold at least this many vertices and triangles (never shrinks them). */
  ensure(vertices: number, triangles: number): void {
    if (vertices <= this.capacity.vertices && triangles <= this.capacity.triangles) return;
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC;
    const v = Math.max(vertices, this.capacity.vertices);
    const t = Math.max(triangles, this.capacity.triangles);
    const b = this.buffers;
    b.vertices.destroy();
    b.indices.destroy();
    b.triangleInfo.destroy();
    b.vertices = this.res.createBuffer('output vertices', VERTEX_BYTES * v, VERTEX_USAGE());
    b.indices = this.res.createBuffer('output indices', INDEX_BYTES * t, INDEX_USAGE());
    b.triangleInfo = this.res.createBuffer('output triangle info', 4 * t, usage);
    this.capacity = { vertices: v, triangles: t };
    this.reallocations++;
    for (const rebind of this.rebinds) rebind();
  }

  /** Every buffer, as sized now. */
  all(): GPUBuffer[] {
    const b = this.buffers;
    return [b.vertices, b.indices, b.triangleInfo, b.drawArgs, b.stats];
  }

  /** The first `vertices` and `triangles` of the output, read back (after the encode was submitted). */
  async read(vertices: number, triangles: number): Promise<Tessellation> {
    const [v, i] = await Promise.all([
      this.res.read(this.buffers.vertices, vertices * VERTEX_BYTES),
      this.res.read(this.buffers.indices, triangles * INDEX_BYTES),
    ]);
    const vf = new Float32Array(v);
    const positions = new Float64Array(3 * vertices);
    const normals = new Float64Array(3 * vertices);
    for (let k = 0; k < vertices; k++) {
      for (let c = 0; c < 3; c++) {
        positions[3 * k + c] = vf[6 * k + c]!;
        normals[3 * k + c] = vf[6 * k + 3 + c]!;
      }
    }
    return { positions, normals, triangles: new Uint32Array(i) };
  }
}
