/**
 * The textured output (shaders/textured.wgsl, mirror tess/uvWeld.ts `weldUVs`): the mesh's
 * output vertices and its UV output welded into one vertex per UV vertex — position, normal,
 * uv; 32 bytes — with one index per corner, for engines that bind one vertex buffer and one
 * index buffer (docs/integration.md, "Textured output"). Its buffers grow on demand like the
 * mesh's (`version` counts the replacements); the triangle count is the mesh's, so the mesh's
 * GPU-written draw arguments draw it.
 *
 * The same class makes the hard-edged output (`kind: 'hardEdges'`, entry point weldNormals,
 * mirror tess/hardEdges.ts `weldNormals`): the mesh's vertices and the normal cage's output
 * welded into one vertex per normal vertex — position, normal; 24 bytes — the normal split
 * along hard edges, the positions bit-identical copies. And both (`kind: 'texturedHardEdges'`,
 * weldShadedUVs): the textured output whose normals are split along hard edges too, one
 * 32-byte vertex per vertex of the textured normal cage (split by hard edges and seams).
 */
import { SHADED_VERTEX_FLOATS } from '../tess/hardEdges.js';
import { TEXTURED_VERTEX_FLOATS } from '../tess/uvWeld.js';
import { type GpuResources, bufferLayoutEntry, threadGrid } from './dispatch.js';
import { TEXTURED_UNIFORM, packStruct } from './layout.js';
import { texturedWgsl } from './shaders/generated.js';

/** Bytes per textured vertex: position float32x3 at 0, normal float32x3 at 12, uv float32x2 at 24. */
export const TEXTURED_VERTEX_BYTES = 4 * TEXTURED_VERTEX_FLOATS;

/** Bytes per hard-edged vertex: position float32x3 at 0, normal float32x3 at 12. */
export const SHADED_VERTEX_BYTES = 4 * SHADED_VERTEX_FLOATS;

/**
 * Which weld: UVs (the textured output), split normals (the hard-edged output), or both (the
 * textured output with its normals split along hard edges: entry weldShadedUVs, mirror
 * tess/uvWeld.ts `weldShadedUVs`, one vertex per textured-normal-cage vertex).
 */
export type WeldKind = 'textured' | 'hardEdges' | 'texturedHardEdges';

const ENTRY: Record<WeldKind, string> = { textured: 'weldUVs', hardEdges: 'weldNormals', texturedHardEdges: 'weldShadedUVs' };
const PASS_LABEL: Record<WeldKind, string> = { textured: 'weld UVs', hardEdges: 'weld normals', texturedHardEdges: 'weld UVs and normals' };

/**
 * The inputs of one weld: the mesh's output and a UV output that is triangle for triangle the
 * mesh's (for the hard-edged output: the normal cage's output in `uvs`, `uvIndices`).
 */
export interface WeldSource {
  meshVertices: GPUBuffer;
  meshIndices: GPUBuffer;
  /** Vertices of the mesh's output. */
  meshVertexCount: number;
  uvs: GPUBuffer;
  uvIndices: GPUBuffer;
  /** Floats per UV vertex in `uvs`, u and v first (6 for a UV pass's output, 2 uploaded). */
  uvStride: number;
  uvVertexCount: number;
  triangles: number;
  /** texturedHardEdges: the textured normal cage's output (6 floats per vertex, the normal at 3), triangle for triangle the mesh's. */
  normals?: { vertices: GPUBuffer; indices: GPUBuffer; vertexCount: number };
}

/** What an engine binds: `vertices` (VERTEX), `indices` (INDEX, uint32), `vertexCount` of them written. */
export interface TexturedBuffers {
  vertices: GPUBuffer;
  indices: GPUBuffer;
  vertexCount: number;
  triangleCount: number;
  /** How many times `vertices` and `indices` were replaced by larger ones. */
  version: number;
}

export class TexturedOutput {
  private readonly pipeline: GPUComputePipeline;
  private readonly layout: GPUBindGroupLayout;
  private readonly uniform: GPUBuffer;
  private vertices: GPUBuffer;
  private indices: GPUBuffer;
  private capacity = { vertices: 1, triangles: 1 };
  private version = 0;
  private written = { vertices: 0, triangles: 0 };
  /** Bytes per welded vertex. */
  readonly vertexBytes: number;

  constructor(
    readonly res: GpuResources,
    readonly kind: WeldKind = 'textured',
  ) {
    this.vertexBytes = kind === 'hardEdges' ? SHADED_VERTEX_BYTES : TEXTURED_VERTEX_BYTES;
    const device = res.device;
    this.layout = device.createBindGroupLayout({
      label: 'ccsubdiv textured output',
      entries: [
        bufferLayoutEntry(0, 'uniform'),
        ...[1, 2, 3, 4].map((b) => bufferLayoutEntry(b, 'read-only-storage')),
        bufferLayoutEntry(5, 'storage'),
        bufferLayoutEntry(6, 'storage'),
        ...(kind === 'texturedHardEdges' ? [7, 8].map((b) => bufferLayoutEntry(b, 'read-only-storage')) : []),
      ],
    });
    this.pipeline = device.createComputePipeline({
      label: `ccsubdiv ${PASS_LABEL[kind]}`,
      layout: device.createPipelineLayout({ bindGroupLayouts: [this.layout] }),
      compute: {
        module: device.createShaderModule({ label: 'ccsubdiv textured', code: texturedWgsl }),
        entryPoint: ENTRY[kind],
      },
    });
    this.uniform = res.createBuffer('textured uniform', TEXTURED_UNIFORM.size, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
    this.vertices = this.makeVertices(1);
    this.indices = this.makeIndices(1);
  }

  private makeVertices(n: number): GPUBuffer {
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_SRC;
    return this.res.createBuffer(`${this.kind} vertices`, this.vertexBytes * n, usage);
  }

  private makeIndices(n: number): GPUBuffer {
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.INDEX | GPUBufferUsage.COPY_SRC;
    return this.res.createBuffer(`${this.kind} indices`, 12 * n, usage);
  }

  /** Records the weld of `src` into `encoder` (after the passes that wrote `src`). */
  encode(encoder: GPUCommandEncoder, src: WeldSource): void {
    const normals = this.kind === 'texturedHardEdges' ? src.normals : undefined;
    if (this.kind === 'texturedHardEdges' && !normals)
      throw new Error("weldShadedUVs needs the textured normal cage's output (src.normals)");
    const outVertices = normals ? normals.vertexCount : src.uvVertexCount;
    if (outVertices > this.capacity.vertices || src.triangles > this.capacity.triangles) {
      const v = Math.max(outVertices, this.capacity.vertices);
      const t = Math.max(src.triangles, this.capacity.triangles);
      this.vertices.destroy();
      this.indices.destroy();
      this.vertices = this.makeVertices(v);
      this.indices = this.makeIndices(t);
      this.capacity = { vertices: v, triangles: t };
      this.version++;
    }
    const settings = new ArrayBuffer(TEXTURED_UNIFORM.size);
    const corners = 3 * src.triangles;
    packStruct(
      TEXTURED_UNIFORM,
      {
        corners,
        meshVertices: src.meshVertexCount,
        uvVertices: src.uvVertexCount,
        uvStride: src.uvStride,
        normalVertices: normals?.vertexCount ?? 0,
      },
      settings,
    );
    this.res.device.queue.writeBuffer(this.uniform, 0, settings);
    this.written = { vertices: outVertices, triangles: src.triangles };
    if (corners === 0) return;
    const buffer = (b: GPUBuffer) => ({ buffer: b });
    const group = this.res.device.createBindGroup({
      label: 'ccsubdiv textured output',
      layout: this.layout,
      entries: [
        this.uniform,
        src.meshVertices,
        src.meshIndices,
        src.uvs,
        src.uvIndices,
        this.vertices,
        this.indices,
        ...(normals ? [normals.vertices, normals.indices] : []),
      ].map((b, binding) => ({
        binding,
        resource: buffer(b),
      })),
    });
    const pass = encoder.beginComputePass({ label: `ccsubdiv ${PASS_LABEL[this.kind]}` });
    pass.setPipeline(this.pipeline);
    pass.setBindGroup(0, group);
    pass.dispatchWorkgroups(...threadGrid(corners));
    pass.end();
  }

  /** The buffers as the last encode left them. */
  get buffers(): TexturedBuffers {
    return {
      vertices: this.vertices,
      indices: this.indices,
      vertexCount: this.written.vertices,
      triangleCount: this.written.triangles,
      version: this.version,
    };
  }

  /** The last weld, read back (after its submit): `weldUVs`'s (`weldNormals`'s) arrays. */
  async read(): Promise<{ vertices: Float32Array; indices: Uint32Array }> {
    const [v, i] = await Promise.all([
      this.res.read(this.vertices, this.vertexBytes * this.written.vertices),
      this.res.read(this.indices, 12 * this.written.triangles),
    ]);
    return { vertices: new Float32Array(v), indices: new Uint32Array(i) };
  }

  /** Resolves once the device accepted the buffers; throws the `gpu` CcError of a refused one. */
  async ready(): Promise<void> {
    await this.res.allocations.settled();
    this.res.allocations.check(`the ${this.kind === 'hardEdges' ? 'hard-edged' : 'textured'} output is too large for this device's memory`);
  }

  destroy(): void {
    this.vertices.destroy();
    this.indices.destroy();
    this.uniform.destroy();
  }
}
