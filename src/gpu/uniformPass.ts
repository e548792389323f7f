/**
 * The uniform tessellation pass (shaders/tessellate.wgsl): per-face counts → prefix sum →
 * totals and indirect draw arguments → one workgroup per face writing its points and triangles,
 * with K segments per quad ptex face edge. The output's size is known in closed form
 * (outputSize), so K is lowered to what fits the budget and the device (fittingSegments).
 */
import { CcError } from '../mesh/errors.js';
import type { TessLayout } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import { type GpuResources, WORKGROUP, bufferLayoutEntry, grid, passDescriptor } from './dispatch.js';
import { FINE_LINES_S, TESS_STATS, TESS_UNIFORM, fieldOffset, packStruct } from './layout.js';
import { INDEX_BYTES, type OutputBuffers, VERTEX_BYTES } from './output.js';
import type { PointBuffers } from './points.js';
import type { PrefixSum, ScanChain } from './scan.js';
import { tessellateWgsl } from './shaders/generated.js';

/** Non-hole quads, other faces, and the corners of the other faces. */
interface FaceCounts {
  quads: number;
  others: number;
  otherCorners: number;
  nonQuads: boolean;
}

export class UniformPass {
  /** Per-face (vertex block, triangles) counts, scanned in place into offsets. */
  readonly faceCounts: GPUBuffer;
  private readonly counts: FaceCounts;
  /** Tessellation settings (K, capacities). */
  private readonly tessUniform: GPUBuffer;
  /** The prefix sum over the per-face counts. */
  readonly faceScan: ScanChain;
  private readonly bindGroupLayout: GPUBindGroupLayout;
  private readonly countPipeline: GPUComputePipeline;
  private readonly finishPipeline: GPUComputePipeline;
  private readonly writePipeline: GPUComputePipeline;
  private readonly writeSubLinesPipeline: GPUComputePipeline;
  private bindGroup!: GPUBindGroup;

  constructor(
    private readonly res: GpuResources,
    private readonly base: Level,
    private readonly layout: TessLayout,
    private readonly planTable: GPUBuffer,
    private readonly points: PointBuffers,
    private readonly output: OutputBuffers,
    private readonly scan: PrefixSum,
    kernel: { faceThreads: number; rowRun: number },
    /** The largest output buffer (bytes) and the triangle budget. */
    private readonly limits: { maxBinding: number; maxTriangles: number },
  ) {
    const device = res.device;
    this.counts = countFaces(base, layout);
    const nF = base.numFaces;
    this.tessUniform = res.createBuffer('tessellation uniform', TESS_UNIFORM.size, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
    const countsUsage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST | GPUBufferUsage.COPY_SRC;
    this.faceCounts = res.createBuffer('face counts', 8 * Math.max(1, nF), countsUsage);
    // One explicit layout shared by its three entry points.
    this.bindGroupLayout = device.createBindGroupLayout({
      label: 'ccsubdiv tessellate',
      entries: [
        bufferLayoutEntry(0, 'uniform'),
        bufferLayoutEntry(1, 'read-only-storage'),
        ...points.layoutEntries(2, 'read-only-storage'),
        ...[3, 4, 5, 6, 7, 8].map((b) => bufferLayoutEntry(b, 'storage')),
      ],
    });
    const module = device.createShaderModule({ label: 'ccsubdiv tessellate', code: [tessellateWgsl, points.wgsl(2, 'read')].join('\n') });
    const pipelineLayout = device.createPipelineLayout({ bindGroupLayouts: [this.bindGroupLayout] });
    const entry = (entryPoint: string, constants?: Record<string, number>) =>
      device.createComputePipeline({ label: `ccsubdiv ${entryPoint}`, layout: pipelineLayout, compute: { module, entryPoint, constants } });
    this.countPipeline = entry('countFaces');
    this.finishPipeline = entry('finish');
    // The writer without sub-face lines, and (for a cage with triangles or n-gons) with them,
    // for K/2 ≥ FINE_LINES_S (tessellate.wgsl SUB_FACE_LINES).
    const writer = { FACE_THREADS: kernel.faceThreads, ROW_RUN: Math.min(kernel.rowRun, 1 << 16) };
    this.writePipeline = entry('writeFaces', { ...writer, SUB_FACE_LINES: 0 });
    this.writeSubLinesPipeline = this.counts.nonQuads ? entry('writeFaces', { ...writer, SUB_FACE_LINES: 1 }) : this.writePipeline;
    this.faceScan = scan.chain(this.faceCounts, Math.max(1, nF));
    this.makeBindGroup();
    output.onRealloc(() => this.makeBindGroup());
  }

  /** Whether the cage has non-hole triangles or n-gons (K must be even). */
  get nonQuads(): boolean {
    return this.counts.nonQuads;
  }

  /** Output vertices and triangles with K segments (closed form of the layout). */
  outputSize(K: number): { vertices: number; triangles: number } {
    const { quads, others, otherCorners } = this.counts;
    const L = this.layout;
    const M = Math.floor(K / 2);
    const nonQuadVertices = others > 0 ? others + otherCorners * (M - 1) + otherCorners * (M - 1) ** 2 : 0;
    const vertices = L.numUsedVertices + L.numUsedEdges * (K - 1) + quads * (K - 1) ** 2 + nonQuadVertices;
    return { vertices, triangles: 2 * quads * K * K + 2 * otherCorners * M * M };
  }

  /** The largest K' ≤ K (even when the cage has non-quads) whose output fits the budget and the device, or 0. */
  fittingSegments(K: number): number {
    const step = this.counts.nonQuads ? 2 : 1;
    const maxV = Math.floor(this.limits.maxBinding / VERTEX_BYTES);
    const maxT = Math.min(this.limits.maxTriangles, Math.floor(this.limits.maxBinding / INDEX_BYTES));
    for (let k = K - (K % step); k >= step; k -= step) {
      const s = this.outputSize(k);
      if (s.vertices <= maxV && s.triangles <= maxT && s.vertices < 2 ** 32) return k;
    }
    return 0;
  }

  /** The K to encode for `segments` asked (validated; lowered to fit unless `noDegrade`). */
  segmentsFor(segments: number, noDegrade: boolean): number {
    if (!Number.isInteger(segments) || segments < 1 || segments > 1024) {
      throw new CcError('option', `segments must be an integer from 1 to 1024, got ${segments}`);
    }
    if (this.counts.nonQuads && segments % 2 !== 0) {
      throw new CcError(
        'option',
        `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${segments}`,
      );
    }
    return noDegrade ? segments : this.fittingSegments(segments);
  }

  /**
   * Records the pass with K segments (0: nothing fits, an empty draw); grows the output
   * buffers first unless `noDegrade` (the GPU's own overflow guard then stops the writes).
   */
  encode(
    encoder: GPUCommandEncoder,
    K: number,
    noDegrade: boolean,
    timestampWrites?: GPUComputePassTimestampWrites,
  ): { vertices: number; triangles: number } {
    const device = this.res.device;
    if (K === 0) {
      device.queue.writeBuffer(this.output.buffers.drawArgs, 0, Uint32Array.of(0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0));
      return { vertices: 0, triangles: 0 };
    }
    const size = this.outputSize(K);
    if (!noDegrade) this.output.ensure(size.vertices, size.triangles);
    const nF = this.base.numFaces;
    const settings = new ArrayBuffer(TESS_UNIFORM.size);
    const { vertices, triangles } = this.output.capacity;
    packStruct(TESS_UNIFORM, { segments: K, maxVertices: vertices, maxTriangles: triangles }, settings);
    device.queue.writeBuffer(this.tessUniform, 0, settings);
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv tessellation', timestampWrites));
    pass.setBindGroup(0, this.bindGroup);
    if (nF > 0) {
      pass.setPipeline(this.countPipeline);
      pass.dispatchWorkgroups(...grid(Math.ceil(nF / WORKGROUP)));
      this.scan.encode(pass, this.faceScan);
    }
    pass.setBindGroup(0, this.bindGroup);
    pass.setPipeline(this.finishPipeline);
    pass.dispatchWorkgroups(1);
    if (nF > 0) {
      pass.setPipeline(K / 2 >= FINE_LINES_S ? this.writeSubLinesPipeline : this.writePipeline);
      pass.dispatchWorkgroups(...grid(nF));
    }
    pass.end();
    return size;
  }

  /** The GPU's totals of the last pass (vertices, triangles, overflow flag). */
  async readStats(): Promise<{ vertices: number; triangles: number; overflow: boolean }> {
    const s = new DataView(await this.res.read(this.output.buffers.stats, TESS_STATS.size));
    const word = (f: 'vertices' | 'triangles' | 'overflow') => s.getUint32(fieldOffset(TESS_STATS, f), true);
    return { vertices: word('vertices'), triangles: word('triangles'), overflow: word('overflow') !== 0 };
  }

  /** Every buffer the pass made. */
  buffers(): GPUBuffer[] {
    return [this.tessUniform, this.faceCounts, ...this.faceScan.levels.flatMap((l) => [l.sums, l.uniform])];
  }

  private makeBindGroup(): void {
    const b = (buffer: GPUBuffer): GPUBindGroupEntry['resource'] => ({ buffer });
    const out = this.output.buffers;
    this.bindGroup = this.res.device.createBindGroup({
      layout: this.bindGroupLayout,
      entries: [
        { binding: 0, resource: b(this.tessUniform) },
        { binding: 1, resource: b(this.planTable) },
        ...this.points.entries(2),
        { binding: 3, resource: b(this.faceCounts) },
        { binding: 4, resource: b(out.vertices) },
        { binding: 5, resource: b(out.indices) },
        { binding: 6, resource: b(out.triangleInfo) },
        { binding: 7, resource: b(out.stats) },
        { binding: 8, resource: b(out.drawArgs) },
      ],
    });
  }
}

/** Non-hole quads, other faces, and the corners of the other faces. */
function countFaces(b: Level, layout: TessLayout): FaceCounts {
  let quads = 0;
  let others = 0;
  let otherCorners = 0;
  for (let f = 0; f < b.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    const n = b.faceOffsets[f + 1]! - b.faceOffsets[f]!;
    if (n === 4) quads++;
    else {
      others++;
      otherCorners += n;
    }
  }
  return { quads, others, otherCorners, nonQuads: others > 0 };
}
