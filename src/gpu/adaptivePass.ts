/**
 * The adaptive tessellation pass (shaders/adaptive.wgsl), made on first use: edge and face
 * factors from the camera, the budget step, counts, prefix sum, points and triangles, all on the
 * GPU in two rounds (first count; after the budget step). The output's size is known only there.
 */
import { CcError } from '../mesh/errors.js';
import { ADAPTIVE_DEFAULTS } from '../tess/factors.js';
import type { TessLayout } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import { type GpuResources, type PassTimestampWrites, bufferLayoutEntry, passDescriptor, threadGrid } from './dispatch.js';
import { ADAPTIVE_CONTROL, ADAPTIVE_UNIFORM, ITEM_BLOCK, RECOUNT, packStruct } from './layout.js';
import { INDEX_BYTES, type OutputBuffers, VERTEX_BYTES } from './output.js';
import type { PointBuffers } from './points.js';
import type { PrefixSum, ScanChain } from './scan.js';
import { adaptiveWgsl } from './shaders/generated.js';

/** Adaptive tessellation from a camera (tess/factors.ts has the metric). */
export interface AdaptiveTessellationSettings {
  /** Column-major view-projection (camera.ts viewProjection) and the eye. */
  viewProjection: ArrayLike<number>;
  eye: ArrayLike<number>;
  width: number;
  height: number;
  /** Target on-screen error in pixels (default 0.5). */
  errorPx?: number;
  maxSegmentPx?: number;
  maxFactor?: number;
  cullMargin?: number;
  backfaceCos?: number;
  /** false: no frustum or back-face culling (cullMargin and backfaceCos ignored): the whole surface, closed for a closed cage. */
  cull?: boolean;
  /** Also write `buffers.triangleInfo` (each triangle's region code and factor: the 'regions' and 'factors' colourings, the wireframe). */
  triangleInfo?: boolean;
  /** Optional GPU timestamps of the passes. */
  timestampWrites?: PassTimestampWrites;
  /**
   * Optional timestamps of the adaptive pass's stages, each then recorded as a compute pass of its
   * own (ADAPTIVE_STAGES: the patch leaves, the other leaves, the edge and face factors, first count, budget step and second count, points, triangles; with a map the first pass holds the sampled factors) — for
   * bench/adaptive-stages.mjs; a frame leaves it out (one pass). @internal
   */
  stageTimestamps?: (stage: (typeof ADAPTIVE_STAGES)[number]) => GPUComputePassTimestampWrites | undefined;
  /**
   * Record only these stages' dispatches (the others' are left out): bench/adaptivecpu.mjs times
   * each stage alone after a whole frame, which left what it reads in place. @internal
   */
  onlyStages?: readonly (typeof ADAPTIVE_STAGES)[number][];
}

/** The stages stageTimestamps times, in the order they run. */
export const ADAPTIVE_STAGES = ['patch leaves', 'other leaves', 'factors', 'count', 'recount', 'points', 'triangles'] as const;

/**
 * What GpuDisplacement.encodeAdaptive hands encodeAdaptive (adaptive.wgsl's header): the
 * displaced surface at the factor samples, the map's bound for culling, and the displacement's
 * vertex capacity (a second budget). Not for other use.
 * @internal
 */
export interface AdaptiveDisplacementInputs {
  /** 3 vec4f per factor sample (displace.wgsl displaceSamples): displaced position, displaced normal, smooth limit point. */
  factorSurface: GPUBuffer;
  /** The map's largest displacement (displacementBound). */
  cullRadius: number;
  /** Most output vertices the displacement pass can hold. */
  maxVertices: number;
}

/** Bytes between the two rounds' uniforms. */
const ROUND_STRIDE = 256;
const ENTRY_POINTS = [
  'leafPatches',
  'leafEstimates',
  'leafRings',
  'edgeFactors',
  'faceFactors',
  'sampledEdgeFactors',
  'sampledFaceFactors',
  'scaleFactors',
  'countAdaptive',
  'finishAdaptive',
  'markTriangleBlocks',
  'writeAdaptivePatchPoints',
  'writeAdaptivePoints',
  'writeAdaptiveTriangles',
] as const;
type Entry = (typeof ENTRY_POINTS)[number];
/** The entry points of the factor layout, and of the writers' (the others count). */
const FACTOR_ENTRIES: readonly string[] = ENTRY_POINTS.slice(0, 7);
const WRITER_ENTRIES: readonly string[] = ['writeAdaptivePatchPoints', 'writeAdaptivePoints', 'writeAdaptiveTriangles'];
/** Bytes of the writers' indirect grids (points, triangles, points in stored patches). */
const WRITE_ARGS_BYTES = 36;

export class AdaptivePass {
  /** The pipelines, made on first use (the triangle writer with and without triangleInfo). */
  private readonly pipelines = new Map<string, GPUComputePipeline>();
  private readonly module: GPUShaderModule;
  private readonly pipelineLayouts: { factor: GPUPipelineLayout; count: GPUPipelineLayout; write: GPUPipelineLayout };
  /** Counting and finishing (which writes the writers' indirect grids), and the writers (which dispatch from them). */
  private readonly layout: GPUBindGroupLayout;
  private readonly writeLayout: GPUBindGroupLayout;
  /** The writers' indirect grids (finishAdaptive). */
  private readonly writeArgs: GPUBuffer;
  /** The second count round's indirect grids, and the same as sized here (layout.ts RECOUNT). */
  private readonly recountArgs: GPUBuffer;
  /** Stands in for recountArgs in the second round's bind group (which dispatches from it). */
  private readonly noRecount: GPUBuffer;
  private writeBindGroup!: GPUBindGroup;
  /**
   * The factor pipelines' own layout (uniform, plan, points, factors, factor surface, leaf
   * table): the others' eight storage buffers leave no room for a ninth.
   */
  private readonly factorLayout: GPUBindGroupLayout;
  /** Stands in for the factor surface when no map drives the pass. */
  private readonly noSurface: GPUBuffer;
  /** The factor pipelines' bind group (round 0 uniform), for the factor surface it was made with. */
  private factorGroup: { surface: GPUBuffer; group: GPUBindGroup } | null = null;
  /** Settings of the two rounds (first count, after the budget step), 256 bytes apart. */
  private readonly uniform: GPUBuffer;
  /** Per-face then per-edge (vertex, triangle) counts, scanned in place. */
  private readonly counts: GPUBuffer;
  /** Edge factors, face factors, then control words (budget scale, edge-section size). */
  readonly factors: GPUBuffer;
  /** The factor leaves and their per-frame results (factorLeaves.ts). */
  private readonly leafTable: GPUBuffer;
  /** Leaves that are stored patches, and the others (each measured by a dispatch of its own). */
  private readonly patchLeaves: number;
  private readonly estimateLeaves: number;
  private readonly ringLeaves: number;
  private readonly scanChain: ScanChain;
  private bindGroups: [GPUBindGroup, GPUBindGroup];

  constructor(
    private readonly res: GpuResources,
    private readonly base: Level,
    layout: TessLayout,
    private readonly planTable: GPUBuffer,
    /** factorLeafTable of the plan. */
    leaves: Uint32Array<ArrayBuffer>,
    private readonly points: PointBuffers,
    private readonly output: OutputBuffers,
    private readonly scan: PrefixSum,
    /** Threads per workgroup of the writers (writeWorkgroupSize). */
    private readonly writeThreads: number,
    /** The triangle budget (default 2²²). */
    private readonly maxTriangles: number,
  ) {
    const device = res.device;
    const nF = base.numFaces;
    const nE = base.numEdges;
    const entry = bufferLayoutEntry;
    this.layout = device.createBindGroupLayout({
      label: 'ccsubdiv adaptive counts',
      entries: [entry(0, 'uniform'), entry(1, 'read-only-storage'), ...[3, 4, 8, 11, 12].map((b) => entry(b, 'storage'))],
    });
    this.writeLayout = device.createBindGroupLayout({
      label: 'ccsubdiv adaptive writers',
      entries: [
        entry(0, 'uniform'),
        entry(1, 'read-only-storage'),
        ...points.layoutEntries(2, 'read-only-storage'),
        ...[3, 4, 5, 6, 7].map((b) => entry(b, 'storage')),
      ],
    });
    this.factorLayout = device.createBindGroupLayout({
      label: 'ccsubdiv adaptive factors',
      entries: [
        entry(0, 'uniform'),
        entry(1, 'read-only-storage'),
        ...points.layoutEntries(2, 'read-only-storage'),
        entry(4, 'storage'),
        entry(9, 'read-only-storage'),
        entry(10, 'storage'),
      ],
    });
    this.module = device.createShaderModule({ label: 'ccsubdiv adaptive', code: [adaptiveWgsl, points.wgsl(2, 'read')].join('\n') });
    const layoutOf = (g: GPUBindGroupLayout) => device.createPipelineLayout({ bindGroupLayouts: [g] });
    this.pipelineLayouts = { factor: layoutOf(this.factorLayout), count: layoutOf(this.layout), write: layoutOf(this.writeLayout) };
    this.writeArgs = res.createBuffer('adaptive writer grids', WRITE_ARGS_BYTES, GPUBufferUsage.STORAGE | GPUBufferUsage.INDIRECT);
    this.noSurface = res.createBuffer('no factor surface', 48, GPUBufferUsage.STORAGE);
    this.uniform = res.createBuffer('adaptive uniforms', 2 * ROUND_STRIDE, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
    // Faces, edges, then the faces' block points by form (adaptive.wgsl facePatchSplit).
    const countEntries = Math.max(1, 2 * nF + nE);
    // After them (not scanned), the face of every ITEM_BLOCK-th triangle (markTriangleBlocks) for
    // the triangle budget; the buffer's length gives the shader the table's.
    const maxBinding = res.maxBinding;
    const triangles = Math.min(maxTriangles, Math.floor(maxBinding / INDEX_BYTES));
    const vertices = Math.min(Math.floor(maxBinding / VERTEX_BYTES), triangles + layout.numUsedVertices + 4 * nE);
    const triangleBlocks = Math.ceil(triangles / ITEM_BLOCK) + 1;
    this.counts = res.createBuffer(
      'adaptive counts',
      8 * (countEntries + triangleBlocks),
      GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC,
    );
    const factorWords = nE + nF + ADAPTIVE_CONTROL.WORDS;
    this.factors = res.createBuffer('adaptive factors', 4 * factorWords, GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC);
    this.scanChain = scan.chain(this.counts, countEntries);
    // The second count round's grids as the first round's would be (budget step, count, prefix
    // sum); finishAdaptive passes them on only when the budget step scales the factors.
    this.recountArgs = res.createBuffer(
      'adaptive recount grids',
      4 * RECOUNT.WORDS,
      GPUBufferUsage.STORAGE | GPUBufferUsage.INDIRECT | GPUBufferUsage.COPY_DST | GPUBufferUsage.COPY_SRC,
    );
    this.noRecount = res.createBuffer('no recount grids', 4 * RECOUNT.WORDS, GPUBufferUsage.STORAGE);
    const recountGrids = [threadGrid(nE + nF), threadGrid(countEntries), ...scan.grids(this.scanChain)];
    if (recountGrids.length > RECOUNT.DISPATCHES) {
      throw new CcError(
        'limit',
        `the adaptive pass's prefix sum has ${recountGrids.length - 2} dispatches, more than ${RECOUNT.DISPATCHES - 2}`,
      );
    }
    device.queue.writeBuffer(this.recountArgs, 4 * RECOUNT.GRIDS, new Uint32Array(recountGrids.flatMap(([x, y]) => [x, y, 1])));
    this.leafTable = res.createBuffer(
      'adaptive factor leaves',
      4 * Math.max(1, leaves.length),
      GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    );
    device.queue.writeBuffer(this.leafTable, 0, leaves);
    this.patchLeaves = leaves[2]!;
    this.estimateLeaves = leaves[4]!;
    this.ringLeaves = leaves[7]!;
    // Output sized for the budget (above): T triangles need about T/2 vertices on a closed surface;
    // edge samples of culled faces come on top (at most maxFactor − 1 per edge, bounded here by 4).
    output.ensure(vertices, triangles);
    this.bindGroups = this.makeBindGroups();
    output.onRealloc(() => {
      this.bindGroups = this.makeBindGroups();
    });
  }

  /** The pipeline of an entry point (the triangle writer: with triangleInfo or not), made on first use. */
  private pipeline(n: Entry, info = false): GPUComputePipeline {
    const key = `${n}${info ? ' info' : ''}`;
    let p = this.pipelines.get(key);
    if (!p) {
      const L = this.pipelineLayouts;
      const layout = FACTOR_ENTRIES.includes(n) ? L.factor : WRITER_ENTRIES.includes(n) ? L.write : L.count;
      // Each pipeline sets only the overrides its entry point reads.
      const constants: Record<string, number> = {};
      if (n === 'finishAdaptive' || WRITER_ENTRIES.includes(n)) constants.WRITE_THREADS = this.writeThreads;
      if (n === 'writeAdaptiveTriangles') constants.WRITE_INFO = info ? 1 : 0;
      p = this.res.device.createComputePipeline({
        label: `ccsubdiv ${key}`,
        layout,
        compute: { module: this.module, entryPoint: n, constants },
      });
      this.pipelines.set(key, p);
    }
    return p;
  }

  /** Records the pass (after the subdivision pass). */
  encode(encoder: GPUCommandEncoder, settings: AdaptiveTessellationSettings, displacement?: AdaptiveDisplacementInputs): void {
    const data = new ArrayBuffer(2 * ROUND_STRIDE);
    const capacity = this.output.capacity;
    for (const round of [0, 1]) {
      packStruct(
        ADAPTIVE_UNIFORM,
        {
          viewProjection: Array.from(settings.viewProjection),
          eye: [settings.eye[0]!, settings.eye[1]!, settings.eye[2]!, 1],
          viewport: [settings.width, settings.height],
          errorPx: settings.errorPx ?? ADAPTIVE_DEFAULTS.errorPx,
          maxSegmentPx: settings.maxSegmentPx ?? ADAPTIVE_DEFAULTS.maxSegmentPx,
          maxFactor: settings.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor,
          maxTriangles: Math.min(capacity.triangles, this.maxTriangles),
          maxVertices: displacement ? Math.min(capacity.vertices, displacement.maxVertices) : capacity.vertices,
          round,
          cullMargin: settings.cull === false ? -1 : (settings.cullMargin ?? ADAPTIVE_DEFAULTS.cullMargin),
          backfaceCos: settings.cull === false ? 2 : (settings.backfaceCos ?? ADAPTIVE_DEFAULTS.backfaceCos),
          displaced: displacement ? 1 : 0,
          cullRadius: displacement?.cullRadius ?? 0,
        },
        data,
        ROUND_STRIDE * round,
      );
    }
    if (displacement && !(displacement.cullRadius >= 0)) {
      throw new CcError('option', `the displacement bound must be a non-negative number, got ${displacement.cullRadius}`);
    }
    const eps = settings.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
    if (!(eps > 0)) throw new CcError('option', `errorPx must be a positive number of pixels, got ${eps}`);
    const mf = settings.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor;
    if (!Number.isInteger(mf) || mf < 2 || mf > 4096) throw new CcError('option', `maxFactor must be an integer from 2 to 4096, got ${mf}`);
    this.res.device.queue.writeBuffer(this.uniform, 0, data);
    const nF = this.base.numFaces;
    const nE = this.base.numEdges;
    const stages = settings.stageTimestamps;
    const only = settings.onlyStages;
    let stage: (typeof ADAPTIVE_STAGES)[number] = 'patch leaves';
    let encoderPass = encoder.beginComputePass(
      passDescriptor('ccsubdiv adaptive tessellation', stages ? stages('patch leaves') : settings.timestampWrites?.tessellation),
    );
    // Bench only (onlyStages): the dispatches of the stages left out are dropped.
    const live = () => !only || only.includes(stage);
    const pass = {
      setPipeline: (p: GPUComputePipeline) => encoderPass.setPipeline(p),
      setBindGroup: (i: number, g: GPUBindGroup) => encoderPass.setBindGroup(i, g),
      dispatchWorkgroups: (x: number, y?: number, z?: number) => {
        if (live()) encoderPass.dispatchWorkgroups(x, y, z);
      },
      dispatchWorkgroupsIndirect: (b: GPUBuffer, offset: number) => {
        if (live()) encoderPass.dispatchWorkgroupsIndirect(b, offset);
      },
    } as GPUComputePassEncoder;
    // Bench only (stageTimestamps): each stage its own pass, timed.
    const nextStage = (next: (typeof ADAPTIVE_STAGES)[number]) => {
      stage = next;
      if (!stages) return;
      encoderPass.end();
      encoderPass = encoder.beginComputePass(passDescriptor(`ccsubdiv adaptive ${next}`, stages(next)));
    };
    pass.setBindGroup(0, this.factorBindGroup(displacement?.factorSurface ?? this.noSurface));
    if (displacement) {
      pass.setPipeline(this.pipeline('sampledEdgeFactors'));
      pass.dispatchWorkgroups(...threadGrid(nE));
      pass.setPipeline(this.pipeline('sampledFaceFactors'));
      pass.dispatchWorkgroups(...threadGrid(nF));
    } else {
      // A thread per leaf cell, each kind of leaf its own dispatch; then the edges and faces read them.
      pass.setPipeline(this.pipeline('leafPatches'));
      pass.dispatchWorkgroups(...threadGrid(this.patchLeaves));
      nextStage('other leaves');
      if (stages) pass.setBindGroup(0, this.factorBindGroup(this.noSurface));
      pass.setPipeline(this.pipeline('leafEstimates'));
      pass.dispatchWorkgroups(...threadGrid(this.estimateLeaves));
      pass.setPipeline(this.pipeline('leafRings'));
      pass.dispatchWorkgroups(...threadGrid(this.ringLeaves));
      nextStage('factors');
      if (stages) pass.setBindGroup(0, this.factorBindGroup(this.noSurface));
      pass.setPipeline(this.pipeline('edgeFactors'));
      pass.dispatchWorkgroups(...threadGrid(nE));
      pass.setPipeline(this.pipeline('faceFactors'));
      pass.dispatchWorkgroups(...threadGrid(nF));
    }
    for (const round of [0, 1] as const) {
      nextStage(round === 0 ? 'count' : 'recount');
      pass.setBindGroup(0, this.bindGroups[round]);
      // The second round's dispatches have the grids the first round's finishAdaptive passed on:
      // zeros (no work) when the budget step scaled nothing, so the first count stands.
      const at = 4 * RECOUNT.ARGS;
      if (round === 1) {
        pass.setPipeline(this.pipeline('scaleFactors'));
        pass.dispatchWorkgroupsIndirect(this.recountArgs, at);
      }
      pass.setPipeline(this.pipeline('countAdaptive'));
      if (round === 0) pass.dispatchWorkgroups(...threadGrid(nE + 2 * nF));
      else pass.dispatchWorkgroupsIndirect(this.recountArgs, at + 12);
      this.scan.encode(pass, this.scanChain, round === 1 ? { buffer: this.recountArgs, offset: at + 24 } : undefined);
      pass.setBindGroup(0, this.bindGroups[round]);
      pass.setPipeline(this.pipeline('finishAdaptive'));
      pass.dispatchWorkgroups(1);
    }
    // The writers: a thread per point (those in stored-patch regions, then the others) and per
    // triangle, their grids on the GPU (finishAdaptive; none on overflow).
    nextStage('points');
    pass.setBindGroup(0, this.writeBindGroup);
    pass.setPipeline(this.pipeline('writeAdaptivePatchPoints'));
    pass.dispatchWorkgroupsIndirect(this.writeArgs, 24);
    pass.setPipeline(this.pipeline('writeAdaptivePoints'));
    pass.dispatchWorkgroupsIndirect(this.writeArgs, 0);
    nextStage('triangles');
    // The face of every ITEM_BLOCK-th triangle, where the triangle writer's search starts.
    pass.setBindGroup(0, this.bindGroups[1]);
    pass.setPipeline(this.pipeline('markTriangleBlocks'));
    pass.dispatchWorkgroups(...threadGrid(nF));
    pass.setBindGroup(0, this.writeBindGroup);
    pass.setPipeline(this.pipeline('writeAdaptiveTriangles', settings.triangleInfo === true));
    pass.dispatchWorkgroupsIndirect(this.writeArgs, 12);
    encoderPass.end();
  }

  /** The GPU's totals of the last pass (vertices, triangles, overflow flag), after the draw words. */
  async readStats(): Promise<{ vertices: number; triangles: number; overflow: boolean }> {
    const d = new Uint32Array(await this.res.read(this.output.buffers.drawArgs, 32));
    return { vertices: d[4]!, triangles: d[5]!, overflow: d[6] !== 0 };
  }

  /** The factors of the last pass (edge, face), read back. */
  async readFactors(): Promise<{ edge: Uint32Array; face: Uint32Array }> {
    const nE = this.base.numEdges;
    const w = new Uint32Array(await this.res.read(this.factors, 4 * (nE + this.base.numFaces)));
    return { edge: w.slice(0, nE), face: w.slice(nE) };
  }

  /** Every buffer the pass made. */
  buffers(): GPUBuffer[] {
    return [
      ...this.scanChain.levels.flatMap((l) => [l.sums, l.uniform]),
      this.counts,
      this.factors,
      this.uniform,
      this.noSurface,
      this.leafTable,
      this.writeArgs,
      this.recountArgs,
      this.noRecount,
    ];
  }

  /** The factor pipelines' bind group for this factor surface (made again only when it changes). */
  private factorBindGroup(surface: GPUBuffer): GPUBindGroup {
    if (this.factorGroup?.surface === surface) return this.factorGroup.group;
    const group = this.res.device.createBindGroup({
      label: 'ccsubdiv adaptive factors',
      layout: this.factorLayout,
      entries: [
        { binding: 0, resource: { buffer: this.uniform, offset: 0, size: ADAPTIVE_UNIFORM.size } },
        { binding: 1, resource: { buffer: this.planTable } },
        ...this.points.entries(2),
        { binding: 4, resource: { buffer: this.factors } },
        { binding: 9, resource: { buffer: surface } },
        { binding: 10, resource: { buffer: this.leafTable } },
      ],
    });
    this.factorGroup = { surface, group };
    return group;
  }

  /** Both rounds' bind groups and the writers' (again after the output buffers were reallocated). */
  private makeBindGroups(): [GPUBindGroup, GPUBindGroup] {
    const out = this.output.buffers;
    const bind = (round: number) =>
      this.res.device.createBindGroup({
        layout: this.layout,
        entries: [
          { binding: 0, resource: { buffer: this.uniform, offset: ROUND_STRIDE * round, size: ADAPTIVE_UNIFORM.size } },
          { binding: 1, resource: { buffer: this.planTable } },
          { binding: 3, resource: { buffer: this.counts } },
          { binding: 4, resource: { buffer: this.factors } },
          { binding: 8, resource: { buffer: out.drawArgs } },
          { binding: 11, resource: { buffer: this.writeArgs } },
          { binding: 12, resource: { buffer: round === 0 ? this.recountArgs : this.noRecount } },
        ],
      });
    this.writeBindGroup = this.res.device.createBindGroup({
      layout: this.writeLayout,
      entries: [
        { binding: 0, resource: { buffer: this.uniform, offset: ROUND_STRIDE, size: ADAPTIVE_UNIFORM.size } },
        { binding: 1, resource: { buffer: this.planTable } },
        ...this.points.entries(2),
        { binding: 3, resource: { buffer: this.counts } },
        { binding: 4, resource: { buffer: this.factors } },
        { binding: 5, resource: { buffer: out.vertices } },
        { binding: 6, resource: { buffer: out.indices } },
        { binding: 7, resource: { buffer: out.triangleInfo } },
      ],
    });
    return [bind(0), bind(1)];
  }
}
