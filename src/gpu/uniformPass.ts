/**
 * The uniform tessellation pass (shaders/tessellate.wgsl): per-face work counts → one prefix sum
 * → totals, indirect draw arguments and the writers' indirect grids → six flat writers (a thread
 * per work item of every face: rows and points of the interior, stretches and points of the grid
 * boundaries, interior cells and boundary walks of the triangles), and a seventh for the
 * triangles' region codes when asked for. K segments per quad ptex face edge. The output's size is
 * known in closed form (outputSize), so K is lowered to what fits the budget and the device
 * (fittingSegments).
 */
import { CcError } from '../mesh/errors.js';
import type { TessLayout } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import { type GpuResources, WORKGROUP, bufferLayoutEntry, grid, passDescriptor } from './dispatch.js';
import { ITEM_BLOCK, SUB_FACE_LINES_S, TESS_STATS, TESS_UNIFORM, UNIFORM_WRITERS, WORK_KINDS, fieldOffset, packStruct } from './layout.js';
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

type Writer = (typeof UNIFORM_WRITERS)[number];

/** The overrides each entry point reads (a pipeline sets only those). */
const ENTRY_OVERRIDES: Record<
  'countFaces' | 'finish' | 'markBlocks' | Writer,
  readonly ('WRITE_THREADS' | 'ROW_RUN' | 'SUB_FACE_LINES')[]
> = {
  countFaces: ['ROW_RUN', 'SUB_FACE_LINES'],
  finish: ['WRITE_THREADS'],
  markBlocks: [],
  writeRows: ['WRITE_THREADS', 'ROW_RUN', 'SUB_FACE_LINES'],
  writePoints: ['WRITE_THREADS', 'SUB_FACE_LINES'],
  writeStretches: ['WRITE_THREADS', 'SUB_FACE_LINES'],
  writeSidePoints: ['WRITE_THREADS', 'SUB_FACE_LINES'],
  writeCells: ['WRITE_THREADS'],
  writeWalks: ['WRITE_THREADS'],
  writeInfo: ['WRITE_THREADS'],
};

/** The writers every frame records (writeInfo only when asked for). */
const FRAME_WRITERS: readonly Writer[] = UNIFORM_WRITERS.filter((w) => w !== 'writeInfo');

export class UniformPass {
  /**
   * Per-face work counts, scanned in place into offsets: WORK_KINDS pairs per face, kind-major,
   * and one more for the grand total (tessellate.wgsl faceWork). The first nF pairs are
   * (vertex block, triangles): the tessellation's offsets, which the displacement reads.
   */
  readonly faceCounts: GPUBuffer;
  private readonly counts: FaceCounts;
  /** Tessellation settings (K, capacities). */
  private readonly tessUniform: GPUBuffer;
  /** The writers' indirect dispatch grids (finish writes them). */
  private readonly writeArgs: GPUBuffer;
  /** Per writer, the face of every ITEM_BLOCK-th item (markBlocks), sized for the output's capacity. */
  private blockFace!: GPUBuffer;
  /** Entries per writer in blockFace. */
  private blockStride = 0;
  /** The prefix sum over the per-face counts. */
  readonly faceScan: ScanChain;
  private readonly countLayout: GPUPipelineLayout;
  private readonly writeLayout: GPUPipelineLayout;
  private readonly countBindGroupLayout: GPUBindGroupLayout;
  private readonly writeBindGroupLayout: GPUBindGroupLayout;
  private readonly module: GPUShaderModule;
  private readonly pipelines = new Map<string, GPUComputePipeline>();
  private countBindGroup!: GPUBindGroup;
  private writeBindGroup!: GPUBindGroup;

  constructor(
    private readonly res: GpuResources,
    private readonly base: Level,
    private readonly layout: TessLayout,
    private readonly planTable: GPUBuffer,
    private readonly points: PointBuffers,
    private readonly output: OutputBuffers,
    private readonly scan: PrefixSum,
    private readonly kernel: { writeThreads: number; rowRun: number },
    /** The largest output buffer (bytes) and the triangle budget. */
    private readonly limits: { maxBinding: number; maxTriangles: number },
  ) {
    const device = res.device;
    this.counts = countFaces(base, layout);
    const nF = base.numFaces;
    this.tessUniform = res.createBuffer('tessellation uniform', TESS_UNIFORM.size, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
    const countsUsage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST | GPUBufferUsage.COPY_SRC;
    // The scanned pairs and their total, then each face's line regions (2 pairs: tessellate.wgsl regionsAt).
    this.faceCounts = res.createBuffer('face work', 8 * (WORK_KINDS * nF + 1 + 2 * nF), countsUsage);
    this.writeArgs = res.createBuffer(
      'writer dispatch grids',
      12 * UNIFORM_WRITERS.length,
      GPUBufferUsage.STORAGE | GPUBufferUsage.INDIRECT,
    );
    // Two layouts: counting and finishing (which writes the writers' indirect grids), and the
    // writers (which dispatch from them, so may not bind them).
    this.countBindGroupLayout = device.createBindGroupLayout({
      label: 'ccsubdiv tessellate counts',
      entries: [
        bufferLayoutEntry(0, 'uniform'),
        bufferLayoutEntry(1, 'read-only-storage'),
        ...[3, 7, 8, 9, 10].map((b) => bufferLayoutEntry(b, 'storage')),
      ],
    });
    this.writeBindGroupLayout = device.createBindGroupLayout({
      label: 'ccsubdiv tessellate writers',
      entries: [
        bufferLayoutEntry(0, 'uniform'),
        bufferLayoutEntry(1, 'read-only-storage'),
        ...points.layoutEntries(2, 'read-only-storage'),
        ...[3, 4, 5, 6, 10].map((b) => bufferLayoutEntry(b, 'storage')),
      ],
    });
    this.module = device.createShaderModule({ label: 'ccsubdiv tessellate', code: [tessellateWgsl, points.wgsl(2, 'read')].join('\n') });
    this.countLayout = device.createPipelineLayout({ bindGroupLayouts: [this.countBindGroupLayout] });
    this.writeLayout = device.createPipelineLayout({ bindGroupLayouts: [this.writeBindGroupLayout] });
    // The pipelines are made on first use: a frame compiles only the variant its K takes.
    this.faceScan = scan.chain(this.faceCounts, WORK_KINDS * nF + 1);
    this.makeBindGroups();
    output.onRealloc(() => this.makeBindGroups());
  }

  /**
   * The pipeline of one entry point, with or without sub-face lines for a cage with triangles or
   * n-gons (tessellate.wgsl SUB_FACE_LINES: taken where K/2 ≥ SUB_FACE_LINES_S), made on first use.
   */
  private pipeline(entryPoint: keyof typeof ENTRY_OVERRIDES, subFaceLines: boolean): GPUComputePipeline {
    const lines = subFaceLines && this.counts.nonQuads && ENTRY_OVERRIDES[entryPoint].includes('SUB_FACE_LINES');
    const key = `${entryPoint}${lines ? ' lines' : ''}`;
    let p = this.pipelines.get(key);
    if (!p) {
      const values = {
        WRITE_THREADS: this.kernel.writeThreads,
        ROW_RUN: Math.min(this.kernel.rowRun, 1 << 16),
        SUB_FACE_LINES: lines ? 1 : 0,
      };
      const constants = Object.fromEntries(ENTRY_OVERRIDES[entryPoint].map((k) => [k, values[k]]));
      const counting = entryPoint === 'countFaces' || entryPoint === 'finish' || entryPoint === 'markBlocks';
      const layout = counting ? this.countLayout : this.writeLayout;
      p = this.res.device.createComputePipeline({
        label: `ccsubdiv ${key}`,
        layout,
        compute: { module: this.module, entryPoint, constants },
      });
      this.pipelines.set(key, p);
    }
    return p;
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
   * `triangleInfo`: also write the triangles' region codes (writeInfo). Returns the output's
   * size and the dispatches recorded.
   */
  encode(
    encoder: GPUCommandEncoder,
    K: number,
    noDegrade: boolean,
    triangleInfo: boolean,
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
    packStruct(TESS_UNIFORM, { segments: K, maxVertices: vertices, maxTriangles: triangles, blockStride: this.blockStride }, settings);
    device.queue.writeBuffer(this.tessUniform, 0, settings);
    const lines = this.counts.nonQuads && K / 2 >= SUB_FACE_LINES_S;
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv tessellation', timestampWrites));
    if (nF > 0) {
      pass.setBindGroup(0, this.countBindGroup);
      pass.setPipeline(this.pipeline('countFaces', lines));
      pass.dispatchWorkgroups(...grid(Math.ceil(nF / WORKGROUP)));
      this.scan.encode(pass, this.faceScan);
    }
    pass.setBindGroup(0, this.countBindGroup);
    pass.setPipeline(this.pipeline('finish', lines));
    pass.dispatchWorkgroups(1);
    if (nF > 0) {
      pass.setPipeline(this.pipeline('markBlocks', lines));
      pass.dispatchWorkgroups(...grid(Math.ceil(nF / WORKGROUP)));
      // Each writer's grid is on the GPU (finish): as many threads as it has items, none on overflow.
      pass.setBindGroup(0, this.writeBindGroup);
      for (const w of triangleInfo ? UNIFORM_WRITERS : FRAME_WRITERS) {
        pass.setPipeline(this.pipeline(w, lines));
        pass.dispatchWorkgroupsIndirect(this.writeArgs, 12 * UNIFORM_WRITERS.indexOf(w));
      }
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
    return [this.tessUniform, this.faceCounts, this.writeArgs, this.blockFace, ...this.faceScan.levels.flatMap((l) => [l.sums, l.uniform])];
  }

  private makeBindGroups(): void {
    const b = (buffer: GPUBuffer): GPUBindGroupEntry['resource'] => ({ buffer });
    const out = this.output.buffers;
    // Every writer's items are at most the output's vertices (points, rows), its triangles
    // (cells, walks, codes) or 16 per ptex face (stretches: 4 sides × up to 4 regions).
    const { vertices, triangles } = this.output.capacity;
    const stride = Math.ceil((vertices + triangles + 16 * (this.counts.quads + this.counts.otherCorners)) / ITEM_BLOCK) + 1;
    if (stride !== this.blockStride) {
      this.blockFace?.destroy();
      this.blockStride = stride;
      this.blockFace = this.res.createBuffer('writer face blocks', 4 * stride * UNIFORM_WRITERS.length, GPUBufferUsage.STORAGE);
    }
    this.countBindGroup = this.res.device.createBindGroup({
      layout: this.countBindGroupLayout,
      entries: [
        { binding: 0, resource: b(this.tessUniform) },
        { binding: 1, resource: b(this.planTable) },
        { binding: 3, resource: b(this.faceCounts) },
        { binding: 7, resource: b(out.stats) },
        { binding: 8, resource: b(out.drawArgs) },
        { binding: 9, resource: b(this.writeArgs) },
        { binding: 10, resource: b(this.blockFace) },
      ],
    });
    this.writeBindGroup = this.res.device.createBindGroup({
      layout: this.writeBindGroupLayout,
      entries: [
        { binding: 0, resource: b(this.tessUniform) },
        { binding: 1, resource: b(this.planTable) },
        ...this.points.entries(2),
        { binding: 3, resource: b(this.faceCounts) },
        { binding: 4, resource: b(out.vertices) },
        { binding: 5, resource: b(out.indices) },
        { binding: 6, resource: b(out.triangleInfo) },
        { binding: 10, resource: b(this.blockFace) },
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
