/**
 * The GPU runtime: a plan uploaded once, then per frame the subdivision pass (plan stencils
 * and the descent's waves, shaders/subdivide.wgsl) and the uniform tessellation pass (counts →
 * prefix sum → one workgroup per face writing its points and triangles, shaders/tessellate.wgsl)
 * recorded into the caller's command encoder. The output buffers are what SurfaceRenderer
 * draws, with indirect arguments written on the GPU.
 *
 * Takes a GPUDevice and never creates one (a browser's navigator.gpu or Node's `webgpu`
 * package alike). Every buffer is checked against the device's limits before it is created.
 *
 * Budget (documented in docs/gpu.md): the output for K segments has a size known in closed
 * form, so `encode` lowers K to the largest value whose output fits the triangle budget and
 * the device's buffer limits (degrading evenly over the whole surface, never dropping faces);
 * when not even the smallest K fits it records nothing and reports zero triangles. Independently
 * the GPU checks its own totals against the allocated capacity before writing anything: output
 * that would not fit is never written and the draw is empty (`stats.overflow`).
 */
import { CcError } from '../mesh/errors.js';
import { type Descent, RING_STRIDE, compileDescent, gridRingSteps, regionPatch, ringPointCount } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import { type TessLayout, tessLayout } from '../tess/uniform.js';
import type { Tessellation } from '../tess/uniform.js';
import { ADAPTIVE_DEFAULTS } from '../tess/factors.js';
import type { Level } from '../topology/level.js';
import { Allocations } from './allocations.js';
import { POINT_BYTES, PointBuffers, type PointView, type RingLayout, ringLayout, ringWorkgroups } from './points.js';
import type { SurfaceBuffers } from './render.js';
import { adaptiveWgsl, evaluateWgsl, facePointsWgsl, ringWgsl, scanWgsl, subdivideWgsl, tessCommonWgsl, tessellateWgsl } from './shaders/generated.js';

export interface GpuSubdivisionOptions {
  /** The compiled descent of the plan (compiled here when absent). */
  descent?: Descent;
  /** Most triangles the uniform tessellation may output (default 2^24); K is lowered to fit. */
  maxTriangles?: number;
  /** Triangle budget of adaptive tessellation (default 2^22): its output buffers are this big. */
  maxAdaptiveTriangles?: number;
  /** Test hook: a smaller storage-buffer size limit than the device's, to exercise degrading. */
  maxBufferBytes?: number;
  /** Test hook: fewer points per storage binding than the device's limit allows, to exercise the split point buffer (src/gpu/points.ts). */
  maxPointsPerBinding?: number;
  /** Threads per face of the per-face tessellation kernels (default: faceWorkgroupSize(device)). */
  faceThreads?: number;
  /** Interior points of one row per work item of the uniform writer (default: rowRunLength(device)). */
  rowRun?: number;
  /** The ring iteration in one dispatch per chunk or a dispatch per block (default: ringDispatchMode(device)). */
  ringDispatch?: 'one' | 'per-block';
}

/**
 * Threads per workgroup for the kernels that give each cage face one workgroup (tessellation,
 * displacement): 64 on a GPU; 4 on a CPU emulator (SwiftShader, llvmpipe, WARP), which runs
 * a workgroup's invocations one SIMD group of 4 after another, the idle ones too, so a face's
 * few points would pay for 60 idle threads (1.7× on Big Guy at K = 10, 6.8× at K = 2; see
 * docs/benchmarks.md). The adapter is known from `device.adapterInfo` where the browser has it.
 */
export function faceWorkgroupSize(device: GPUDevice): number {
  return isCpuEmulator(device) ? 4 : 64;
}

/**
 * Interior points of one row that one thread of the uniform writer evaluates in turn (its
 * work item; evaluateRowSample in evaluate.wgsl reduces a stored patch's row once for them):
 * a whole row on a CPU emulator, whose 4 threads per face each take rows; 4 on a GPU, whose
 * 64 threads per face would otherwise outnumber the rows (a guess: no GPU has measured it).
 */
export function rowRunLength(device: GPUDevice): number {
  return isCpuEmulator(device) ? 1 << 16 : 4;
}

/**
 * How the subdivision pass runs the ring iteration (ring.wgsl): 'one' dispatch per chunk, its
 * workgroups taking whole rings through every block with barriers between (a GPU: dispatches
 * cost more than the work of a small mesh's rings — unmeasured, no GPU here), or a dispatch
 * 'per-block' on a CPU emulator, whose barriers switch coroutines (SwiftShader: the one
 * dispatch took 1.74× the CPU time on Big Guy).
 */
export function ringDispatchMode(device: GPUDevice): 'one' | 'per-block' {
  return isCpuEmulator(device) ? 'per-block' : 'one';
}

/** WebGPU on the CPU (SwiftShader, llvmpipe, WARP), from `device.adapterInfo` where the browser has it. */
function isCpuEmulator(device: GPUDevice): boolean {
  const info = (device as GPUDevice & { adapterInfo?: GPUAdapterInfo }).adapterInfo;
  const name = info ? `${info.vendor} ${info.architecture} ${info.device} ${info.description}` : '';
  return /swiftshader|llvmpipe|lavapipe|microsoft basic render|warp/i.test(name);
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

export interface TessellationSettings {
  /** K: segments per quad ptex face edge (K/2 for the ptex faces of triangles and n-gons). */
  segments: number;
  /** Optional GPU timestamps of the passes. */
  timestampWrites?: PassTimestampWrites;
  /**
   * Test hook: keep K even when the output does not fit the allocated buffers (exercises the
   * GPU's own overflow guard). Default false.
   */
  noDegrade?: boolean;
}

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
  /** Optional GPU timestamps of the passes. */
  timestampWrites?: PassTimestampWrites;
}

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

export interface EncodedTessellation {
  /** The K actually used (lower than asked when the output would not fit), or 0: nothing recorded. */
  segments: number;
  vertices: number;
  triangles: number;
  /** Whether K was lowered (or nothing fits). */
  degraded: boolean;
}

const WORKGROUP = 64;
const SCAN_BLOCK = 1024;
const MAX_GROUPS_X = 65535;
/** Bytes per output vertex (position, normal as f32) and per triangle (3 indices + 1 info word). */
const VERTEX_BYTES = 24;
const INDEX_BYTES = 12;
/** The output buffers double as an engine's vertex and index buffers (zero-copy interop, docs/integration.md). */
/** (Functions: in Node, WebGPU's globals exist only once a device was requested.) */
const outputVertexUsage = (): GPUBufferUsageFlags => GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.VERTEX;
const outputIndexUsage = (): GPUBufferUsageFlags => GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.INDEX;

interface ScanChain {
  levels: { count: number; sums: GPUBuffer; uniform: GPUBuffer }[];
  bindGroups: GPUBindGroup[];
}

/** A compute pass descriptor, with timestamp writes only when given (leaves the descriptor as before otherwise). */
function passDescriptor(label: string, timestampWrites?: GPUComputePassTimestampWrites): GPUComputePassDescriptor {
  return timestampWrites ? { label, timestampWrites } : { label };
}

/** Samples per side from which quarters of regions (a quad's next to a ring cell, a sub-face's) go by lines (tessellate.wgsl FINE_LINES_S). */
const FINE_LINES_S = 8;

/** A 2D dispatch grid for `groups` workgroups (x ≤ 65535). */
function grid(groups: number): [number, number] {
  const x = Math.max(1, Math.min(groups, MAX_GROUPS_X));
  return [x, Math.max(1, Math.ceil(groups / x))];
}

export class GpuSubdivision {
  readonly descent: Descent;
  readonly layout: TessLayout;
  /**
   * The output buffers (SurfaceRenderer's input, and an engine's vertex and index buffers:
   * `vertices` has VERTEX usage, `indices` INDEX; layout in docs/integration.md); reallocated
   * when a larger output is encoded — `outputVersion` counts the reallocations.
   */
  readonly buffers: SurfaceBuffers & { stats: GPUBuffer; indexedDrawArgsOffset: number };
  /** Byte offset in `buffers.drawArgs` of the GPU-written drawIndexedIndirect arguments [indexCount, 1, 0, 0, 0]. */
  static readonly INDEXED_DRAW_ARGS_OFFSET = 32;
  private outputReallocations = 0;
  private readonly numBase: number;
  private readonly numRows: number;
  /** Every point after the cage: plan points, derived points, ring points (the descent's numbering). */
  private readonly numPoints: number;
  /** Where the ring points are in the point buffer (ring by ring in thread order, each within one chunk). */
  private readonly rings: RingLayout;
  private readonly maxBinding: number;
  private readonly maxTriangles: number;
  private readonly maxTrianglesAdaptive: number;
  private readonly staticCounts: { quads: number; others: number; otherCorners: number; nonQuads: boolean };
  private cageDirty = false;
  private lastMode: 'uniform' | 'adaptive' = 'uniform';
  /** Whether the last adaptive pass was GpuDisplacement's (its vertex buffer holds samples, not points, until displaced). */
  private lastAdaptiveDisplaced = false;
  private adaptive?: {
    pipelines: Record<'edgeFactors' | 'faceFactors' | 'scaleFactors' | 'countAdaptive' | 'finishAdaptive' | 'writeAdaptive', GPUComputePipeline>;
    layout: GPUBindGroupLayout;
    /** The factor pipelines' own layout (uniform, plan, points, factors, factor surface): the others' eight storage buffers leave no room for a ninth. */
    factorLayout: GPUBindGroupLayout;
    /** Stands in for the factor surface when no map drives the pass. */
    noSurface: GPUBuffer;
    /** The factor pipelines' bind groups (round 0 uniform), for the factor surface they were made with. */
    factorBindGroup: { surface: GPUBuffer; group: GPUBindGroup } | null;
    /** Settings of the two rounds (first count, after the budget step), 256 bytes apart. */
    uniform: GPUBuffer;
    /** Per-face then per-edge (vertex, triangle) counts, scanned in place. */
    counts: GPUBuffer;
    /** Edge factors, face factors, then control words (budget scale, edge-section size). */
    factors: GPUBuffer;
    scan: ScanChain;
    bindGroups: [GPUBindGroup, GPUBindGroup];
    /** Bind groups again (after the output buffers were reallocated). */
    rebind: () => [GPUBindGroup, GPUBindGroup];
  };
  private lost: string | null = null;
  /** Every buffer this object makes, in out-of-memory error scopes (allocations.ts). */
  private readonly allocations: Allocations;
  private lastEncoded: EncodedTessellation = { segments: 0, vertices: 0, triangles: 0, degraded: false };
  private capacity = { vertices: 0, triangles: 0 };
  private readonly cageScratch: Float32Array<ArrayBuffer>;

  // GPU resources (one-line intent each).
  /** Cage, plan points, derived points and ring points, vec4<f32> each, in one storage binding or several: written by setCage and the subdivision pass. */
  private readonly points: PointBuffers;
  /** CSR row offsets / sources / weights of every plan and derived point. */
  private readonly rowOffsets: GPUBuffer;
  private readonly rowSources: GPUBuffer;
  private readonly rowWeights: GPUBuffer;
  /** The plan and tessellation layout as one u32 table with a header of section offsets. */
  private readonly planTable: GPUBuffer;
  /** One 256-byte uniform slot per wave: the row range each subdivision dispatch covers. */
  private readonly waveUniforms: GPUBuffer;
  /** Tessellation settings (K, capacities, grid width). */
  private readonly tessUniform: GPUBuffer;
  /** Per-face (vertex block, triangles) counts, scanned in place into offsets. */
  private readonly faceCounts: GPUBuffer;
  /** The prefix sum over the per-face counts: block sums and uniform of each level. */
  private readonly faceScan: ScanChain;
  private readonly waveRanges: { begin: number; end: number }[] = [];

  private readonly subdividePipeline: GPUComputePipeline;
  private readonly waveBindGroups: GPUBindGroup[] = [];
  /** Ring iteration: one 256-byte uniform slot per dispatch (a chunk's): its workgroups and steps. */
  private readonly ringUniforms: GPUBuffer;
  /** Ring iteration: per workgroup, its sector threads and steps (points.ts ringWorkgroups). */
  private readonly ringGroups: GPUBuffer;
  /** Ring iteration dispatches: range, block (ring.wgsl RingPass) and workgroups. */
  private readonly ringDispatches: { pipeline: GPUComputePipeline; bindGroup: GPUBindGroup; begin: number; end: number; step: number; stepsBlock: boolean; workgroups: number }[] = [];
  /** How the ring iteration is dispatched (ringDispatchMode). */
  readonly ringDispatch: 'one' | 'per-block';
  /** The most block steps of any ring (a full subdivision pass), and the steps the ring uniforms hold now. */
  private readonly ringMaxSteps: number;
  private ringStepsSet = -1;
  /** Steps a uniform grid at K reads (gridRingSteps). */
  private readonly gridSteps: (K: number) => number;
  /** Block steps the points hold since the last setCage (ringStepsFor; −1: none yet). */
  private ringStepsDone = -1;
  /** Every subdivision pass steps the rings in full (a GpuDisplacement reads this surface between grid points). */
  private fullRings = false;
  private readonly tessLayoutBG: GPUBindGroupLayout;
  private readonly countPipeline: GPUComputePipeline;
  private readonly finishPipeline: GPUComputePipeline;
  private readonly writePipeline: GPUComputePipeline;
  private readonly writeSubLinesPipeline: GPUComputePipeline;
  /** Threads per face of the per-face kernels (faceWorkgroupSize). */
  readonly faceThreads: number;
  /** Interior points of one row per work item of the uniform writer. */
  readonly rowRun: number;
  private tessBindGroup!: GPUBindGroup;
  private readonly scanBlocksPipeline: GPUComputePipeline;
  private readonly scanAddPipeline: GPUComputePipeline;

  constructor(
    readonly device: GPUDevice,
    readonly plan: Plan,
    readonly base: Level = plan.base,
    opts: GpuSubdivisionOptions = {},
  ) {
    // Device loss (driver reset, GPU removed, destroy()): reported by every later call.
    void device.lost.then((info) => {
      this.lost = `${info.reason}${info.message ? `: ${info.message}` : ''}`;
    });
    this.allocations = new Allocations(device);
    this.descent = opts.descent ?? compileDescent(plan);
    this.layout = tessLayout(plan, base);
    const d = this.descent;
    this.maxBinding = Math.min(device.limits.maxStorageBufferBindingSize, device.limits.maxBufferSize, opts.maxBufferBytes ?? Infinity);
    this.maxTriangles = opts.maxTriangles ?? 2 ** 24;
    this.maxTrianglesAdaptive = opts.maxAdaptiveTriangles ?? 2 ** 22;
    this.faceThreads = opts.faceThreads ?? faceWorkgroupSize(device);
    // At least 4: the adaptive writer gives each of a domain's four strips its own thread.
    if (!Number.isInteger(this.faceThreads) || this.faceThreads < 4 || this.faceThreads > device.limits.maxComputeInvocationsPerWorkgroup) {
      throw new CcError('option', `faceThreads must be an integer from 4 to ${device.limits.maxComputeInvocationsPerWorkgroup}, got ${opts.faceThreads}`);
    }
    this.rowRun = opts.rowRun ?? rowRunLength(device);
    if (!Number.isInteger(this.rowRun) || this.rowRun < 1) throw new CcError('option', `rowRun must be a positive integer, got ${opts.rowRun}`);
    this.numBase = plan.numBaseVertices;
    const numDerived = d.pointOffsets.length - 1;
    this.numRows = d.numPlanPoints + numDerived;
    this.numPoints = d.ringPointBase + d.numRingPoints;

    // Static tables, built on the CPU once.
    const nPlanEntries = plan.stencilVertices.length;
    const offsets = new Uint32Array(this.numRows + 1);
    offsets.set(plan.stencilOffsets);
    for (let i = 1; i <= numDerived; i++) offsets[d.numPlanPoints + i] = nPlanEntries + d.pointOffsets[i]!;
    const sources = new Uint32Array(Math.max(1, nPlanEntries + d.pointSources.length));
    sources.set(plan.stencilVertices);
    for (let i = 0; i < d.pointSources.length; i++) sources[nPlanEntries + i] = d.pointSources[i]! + this.numBase; // point ids → buffer index
    const weights = new Float32Array(sources.length);
    for (let i = 0; i < nPlanEntries; i++) weights[i] = plan.stencilWeights[i]!;
    for (let i = 0; i < d.pointWeights.length; i++) weights[nPlanEntries + i] = d.pointWeights[i]!;
    // The points in as many bindings as the device's binding size needs (src/gpu/points.ts),
    // the rings laid out so that none crosses a chunk boundary; each extra binding is a
    // storage buffer more in the kernels that already bind 8.
    // A little under the limit: SwiftShader refuses a buffer of exactly its 1 GiB maxBufferSize (out of memory) but takes 16 bytes less.
    const chunkPoints = opts.maxPointsPerBinding ?? Math.floor((this.maxBinding >= 1 << 24 ? this.maxBinding - 4096 : this.maxBinding) / POINT_BYTES);
    if (!(Number.isInteger(chunkPoints) && chunkPoints >= 1)) throw new CcError('option', `maxPointsPerBinding must be a positive integer, got ${chunkPoints}`);
    this.rings = ringLayout(d, this.numBase, chunkPoints);
    const totalPoints = this.rings.numPoints;
    const chunks = Math.ceil(totalPoints / chunkPoints);
    const perStage = device.limits.maxStorageBuffersPerShaderStage;
    if (chunks > 1 && 7 + chunks > perStage) {
      throw new CcError('gpu', `the points buffer needs ${POINT_BYTES * totalPoints} bytes, ${chunks} storage bindings of at most ${POINT_BYTES * chunkPoints} bytes: with the tessellation's 7 other storage buffers that is more than this device allows per shader stage (${perStage}); the cage is too large for this device`);
    }
    const table = this.buildTable();
    const { quads, others, otherCorners } = this.countFaces();
    this.staticCounts = { quads, others, otherCorners, nonQuads: others > 0 };

    const STORAGE = GPUBufferUsage.STORAGE;
    const DST = GPUBufferUsage.COPY_DST;
    this.points = new PointBuffers(totalPoints, chunkPoints, (label, bytes) => this.createBuffer(label, bytes, STORAGE | DST | GPUBufferUsage.COPY_SRC));
    this.rowOffsets = this.upload('stencil offsets', offsets);
    this.rowSources = this.upload('stencil sources', sources);
    this.rowWeights = this.upload('stencil weights', weights);
    this.planTable = this.upload('plan table', table);
    this.cageScratch = new Float32Array(4 * this.numBase);

    // Subdivision pass: one uniform slot and bind group per wave (wave 0: the plan's points).
    this.waveRanges.push({ begin: 0, end: d.numPlanPoints });
    for (let w = 1; w < d.waveOffsets.length; w++) {
      this.waveRanges.push({ begin: d.numPlanPoints + d.waveOffsets[w - 1]!, end: d.numPlanPoints + d.waveOffsets[w]! });
    }
    this.waveUniforms = this.createBuffer('wave uniforms', 256 * this.waveRanges.length, GPUBufferUsage.UNIFORM | DST);
    const waveData = new Uint32Array(64 * this.waveRanges.length);
    this.waveRanges.forEach((r, w) => waveData.set([r.begin, r.end, this.numBase, 0], 64 * w));
    device.queue.writeBuffer(this.waveUniforms, 0, waveData);
    // The stencils read and write only the cage, plan and derived points: when those are all in
    // chunk 0 (every cage whose points are not in the millions), their kernels reach it directly.
    const stencilView: PointView = this.numBase + d.ringPointBase <= chunkPoints ? { pointChunk: 0 } : {};
    const subdivideModule = device.createShaderModule({ label: 'ccsubdiv subdivide', code: [subdivideWgsl, this.points.wgsl(4, 'read_write', stencilView)].join('\n') });
    this.subdividePipeline = device.createComputePipeline({ label: 'ccsubdiv subdivide', layout: 'auto', compute: { module: subdivideModule, entryPoint: 'applyRows' } });
    for (let w = 0; w < this.waveRanges.length; w++) {
      this.waveBindGroups.push(
        device.createBindGroup({
          layout: this.subdividePipeline.getBindGroupLayout(0),
          entries: [
            { binding: 0, resource: { buffer: this.waveUniforms, offset: 256 * w, size: 16 } },
            { binding: 1, resource: { buffer: this.rowOffsets } },
            { binding: 2, resource: { buffer: this.rowSources } },
            { binding: 3, resource: { buffer: this.rowWeights } },
            ...this.points.entries(4, stencilView),
          ],
        }),
      );
    }

    // Ring iteration (after the waves: a ring's first block may be derived points), in one
    // dispatch per chunk with rings or in a dispatch per block (ring.wgsl; ringDispatchMode).
    this.ringDispatch = opts.ringDispatch ?? ringDispatchMode(device);
    if (this.ringDispatch !== 'one' && this.ringDispatch !== 'per-block') throw new CcError('option', `ringDispatch must be 'one' or 'per-block', got ${String(this.ringDispatch)}`);
    const W = ringWorkgroups(d, this.rings);
    this.ringMaxSteps = W.maxSteps;
    this.gridSteps = gridRingSteps(plan, d);
    // Per workgroup of ringRefine: its threads and steps (ringWorkgroups).
    this.ringGroups = this.createBuffer('ring workgroups', Math.max(16, W.groups.byteLength), STORAGE | DST);
    device.queue.writeBuffer(this.ringGroups, 0, W.groups);
    // 'one': per chunk with rings, its workgroups; 'per-block': per chunk, the copy, each step (the
    // threads of rings with more blocks, a prefix: its run in each chunk is contiguous), the limits.
    const T = this.rings.threadBegin;
    const passes: { entryPoint: string; chunk: number; begin: number; end: number; step: number }[] = [];
    for (let c = 0; c < this.points.chunks; c++) {
      if (this.ringDispatch === 'one') {
        if (W.groupBegin[c + 1]! > W.groupBegin[c]!) passes.push({ entryPoint: 'ringRefine', chunk: c, begin: W.groupBegin[c]!, end: W.groupBegin[c + 1]!, step: 0 });
        continue;
      }
      const inChunk = (entryPoint: string, threads: number, step: number) => {
        const end = Math.min(T[c + 1]!, threads);
        if (end > T[c]!) passes.push({ entryPoint, chunk: c, begin: T[c]!, end, step });
      };
      inChunk('ringCopyPass', d.ringThreads.length, 0);
      d.ringStepThreads.forEach((threads, step) => inChunk('ringStepPass', threads, step));
      inChunk('ringLimitsPass', d.ringThreads.length, 0);
    }
    // One 256-byte uniform slot per dispatch: its range, block and the pass's steps (setRingSteps).
    this.ringUniforms = this.createBuffer('ring uniforms', 256 * Math.max(1, passes.length), GPUBufferUsage.UNIFORM | DST);
    // One module per chunk with rings: it reads the ring sources anywhere (pointAt) and its chunk's rings directly (ringPointAt).
    const ringModules = new Map<number, GPUShaderModule>();
    const ringPipelines = new Map<string, GPUComputePipeline>();
    passes.forEach((p, k) => {
      const view: PointView = { ...stencilView, ringChunk: p.chunk };
      let module = ringModules.get(p.chunk);
      if (!module) {
        module = device.createShaderModule({ label: `ccsubdiv ring (chunk ${p.chunk})`, code: [evaluateWgsl, ringWgsl, this.points.wgsl(2, 'read_write', view)].join('\n') });
        ringModules.set(p.chunk, module);
      }
      const key = `${p.entryPoint} ${p.chunk}`;
      let pipeline = ringPipelines.get(key);
      if (!pipeline) {
        pipeline = device.createComputePipeline({ label: `ccsubdiv ${p.entryPoint}`, layout: 'auto', compute: { module, entryPoint: p.entryPoint } });
        ringPipelines.set(key, pipeline);
      }
      // The copy reads its sources (the stencils' points, any chunk); the steps and limits their own chunk only.
      const copies = p.entryPoint !== 'ringStepPass' && p.entryPoint !== 'ringLimitsPass';
      const bindGroup = device.createBindGroup({
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: { buffer: this.ringUniforms, offset: 256 * k, size: 16 } },
          { binding: 1, resource: { buffer: this.planTable } },
          ...this.points.entries(2, view, copies ? undefined : [p.chunk]),
          ...(p.entryPoint === 'ringRefine' ? [{ binding: 3, resource: { buffer: this.ringGroups } }] : []),
        ],
      });
      this.ringDispatches.push({ pipeline, bindGroup, begin: p.begin, end: p.end, step: p.step, stepsBlock: p.entryPoint === 'ringStepPass', workgroups: p.entryPoint === 'ringRefine' ? p.end - p.begin : Math.ceil((p.end - p.begin) / WORKGROUP) });
    });
    this.setRingSteps(this.ringMaxSteps);

    // Tessellation pass: one explicit layout shared by its three entry points.
    const nF = base.numFaces;
    this.tessUniform = this.createBuffer('tessellation uniform', 16, GPUBufferUsage.UNIFORM | DST);
    this.faceCounts = this.createBuffer('face counts', 8 * Math.max(1, nF), STORAGE | DST | GPUBufferUsage.COPY_SRC);
    const storage = (binding: number, type: GPUBufferBindingType): GPUBindGroupLayoutEntry => ({ binding, visibility: GPUShaderStage.COMPUTE, buffer: { type } });
    this.tessLayoutBG = device.createBindGroupLayout({
      label: 'ccsubdiv tessellate',
      entries: [
        storage(0, 'uniform'),
        storage(1, 'read-only-storage'),
        ...this.points.layoutEntries(2, 'read-only-storage'),
        storage(3, 'storage'),
        storage(4, 'storage'),
        storage(5, 'storage'),
        storage(6, 'storage'),
        storage(7, 'storage'),
        storage(8, 'storage'),
      ],
    });
    const tessModule = device.createShaderModule({ label: 'ccsubdiv tessellate', code: [evaluateWgsl, tessCommonWgsl, facePointsWgsl, tessellateWgsl, this.points.wgsl(2, 'read')].join('\n') });
    const tessPipelineLayout = device.createPipelineLayout({ bindGroupLayouts: [this.tessLayoutBG] });
    const entry = (entryPoint: string, constants?: Record<string, number>) => device.createComputePipeline({ label: `ccsubdiv ${entryPoint}`, layout: tessPipelineLayout, compute: { module: tessModule, entryPoint, constants } });
    this.countPipeline = entry('countFaces');
    this.finishPipeline = entry('finish');
    // The writer without sub-face lines, and (for a cage with triangles or n-gons) with them, for K/2 ≥ 8 (tessellate.wgsl SUB_FACE_LINES).
    const writer = { FACE_THREADS: this.faceThreads, ROW_RUN: Math.min(this.rowRun, 1 << 16), FINE_LINES_S };
    this.writePipeline = entry('writeFaces', { ...writer, SUB_FACE_LINES: 0 });
    this.writeSubLinesPipeline = this.staticCounts.nonQuads ? entry('writeFaces', { ...writer, SUB_FACE_LINES: 1 }) : this.writePipeline;

    // Prefix sum: levels of block sums until one block holds everything.
    const scanModule = device.createShaderModule({ label: 'ccsubdiv scan', code: scanWgsl });
    this.scanBlocksPipeline = device.createComputePipeline({ label: 'ccsubdiv scan blocks', layout: 'auto', compute: { module: scanModule, entryPoint: 'scanBlocks' } });
    this.scanAddPipeline = device.createComputePipeline({ label: 'ccsubdiv scan add', layout: 'auto', compute: { module: scanModule, entryPoint: 'addBlockSums' } });
    this.faceScan = this.makeScan(this.faceCounts, Math.max(1, nF));

    this.buffers = {
      vertices: this.createBuffer('output vertices', VERTEX_BYTES, outputVertexUsage()),
      indices: this.createBuffer('output indices', INDEX_BYTES, outputIndexUsage()),
      triangleInfo: this.createBuffer('output triangle info', 4, STORAGE | GPUBufferUsage.COPY_SRC),
      // 4 draw words, then (adaptive) the GPU's totals: vertices, triangles, overflow; at word 8 the 5 indexed draw words.
      drawArgs: this.createBuffer('indirect draw arguments', 64, STORAGE | GPUBufferUsage.INDIRECT | GPUBufferUsage.COPY_SRC | DST),
      drawArgsOffset: 0,
      indexedDrawArgsOffset: GpuSubdivision.INDEXED_DRAW_ARGS_OFFSET,
      stats: this.createBuffer('tessellation totals', 16, STORAGE | GPUBufferUsage.COPY_SRC | DST),
    };
    this.capacity = { vertices: 1, triangles: 1 };
    this.makeTessBindGroup();
  }

  /**
   * How many times the output buffers (`buffers.vertices`, `indices`, `triangleInfo`) were
   * replaced by larger ones: a caller that wrapped them (an engine's vertex buffer, a bind
   * group) wraps them again when this changed since it last looked. Starts at 0.
   */
  get outputVersion(): number {
    return this.outputReallocations;
  }

  /** Why the device was lost, once it was (then every call throws a CcError of kind 'gpu'). */
  get lostReason(): string | null {
    return this.lost;
  }

  private checkDevice(): void {
    if (this.lost !== null) {
      throw new CcError('gpu', `the GPU device was lost (${this.lost}): request a new device and build a new GpuSubdivision from the same plan`);
    }
    this.allocations.check("the cage (or the output asked for) is too large for this device's memory");
  }

  /**
   * Resolves once the device has accepted every buffer made so far; throws the `gpu` CcError
   * when it refused one for lack of memory (also thrown by every later call). Buffers are
   * created synchronously and WebGPU reports running out of memory only through an error
   * scope, so a caller that wants the failure at once awaits this after the constructor (the
   * reads await it themselves).
   */
  async ready(): Promise<void> {
    await this.allocations.settled();
    this.checkDevice();
  }

  /** New base positions (x, y, z per cage vertex): the next `encode` reruns the subdivision pass. */
  setCage(positions: ArrayLike<number>): void {
    this.checkDevice();
    if (positions.length !== 3 * this.numBase) {
      throw new CcError('option', `the plan is for ${this.numBase} vertices, got positions for ${positions.length / 3}`);
    }
    const s = this.cageScratch;
    for (let i = 0; i < this.numBase; i++) {
      s[4 * i] = positions[3 * i]!;
      s[4 * i + 1] = positions[3 * i + 1]!;
      s[4 * i + 2] = positions[3 * i + 2]!;
      s[4 * i + 3] = 1;
      // The GPU computes in float32: a coordinate past its range (±3.4e38) would be infinite there.
      if (!(Number.isFinite(s[4 * i]!) && Number.isFinite(s[4 * i + 1]!) && Number.isFinite(s[4 * i + 2]!))) {
        throw new CcError('geometry', `vertex ${i}'s position (${positions[3 * i]}, ${positions[3 * i + 1]}, ${positions[3 * i + 2]}) is not finite in float32, the GPU's precision`, { vertex: i });
      }
    }
    this.points.write(this.device.queue, 0, s);
    this.cageDirty = true;
    this.ringStepsDone = -1;
  }

  /** Output vertices and triangles of uniform tessellation with K segments (closed form of the layout). */
  outputSize(K: number): { vertices: number; triangles: number } {
    const { quads, others, otherCorners } = this.staticCounts;
    const L = this.layout;
    const M = Math.floor(K / 2);
    const vertices = L.numUsedVertices + L.numUsedEdges * (K - 1) + quads * (K - 1) ** 2 + (others > 0 ? others + otherCorners * (M - 1) + otherCorners * (M - 1) ** 2 : 0);
    return { vertices, triangles: 2 * quads * K * K + 2 * otherCorners * M * M };
  }

  /** The largest K' ≤ K (even when the cage has non-quads) whose output fits the budget and the device, or 0. */
  fittingSegments(K: number): number {
    const step = this.staticCounts.nonQuads ? 2 : 1;
    const maxV = Math.floor(this.maxBinding / VERTEX_BYTES);
    const maxT = Math.min(this.maxTriangles, Math.floor(this.maxBinding / INDEX_BYTES));
    for (let k = K - (K % step); k >= step; k -= step) {
      const s = this.outputSize(k);
      if (s.vertices <= maxV && s.triangles <= maxT && s.vertices < 2 ** 32) return k;
    }
    return 0;
  }

  /**
   * Records the subdivision pass (when the cage changed since the last encode) and the
   * tessellation pass into `encoder`. Uniforms are written with queue.writeBuffer: submit
   * before encoding again with other settings.
   */
  encode(encoder: GPUCommandEncoder, settings: TessellationSettings): EncodedTessellation {
    this.checkDevice();
    const K0 = settings.segments;
    if (!Number.isInteger(K0) || K0 < 1 || K0 > 1024) throw new CcError('option', `segments must be an integer from 1 to 1024, got ${K0}`);
    if (this.staticCounts.nonQuads && K0 % 2 !== 0) {
      throw new CcError('option', `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K0}`);
    }
    const K = settings.noDegrade ? K0 : this.fittingSegments(K0);
    this.ensureSubdivided(encoder, this.fullRings ? this.ringMaxSteps : this.ringStepsFor(Math.max(1, K)), settings.timestampWrites?.subdivision);
    if (K === 0) {
      this.device.queue.writeBuffer(this.buffers.drawArgs, 0, Uint32Array.of(0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0));
      this.lastEncoded = { segments: 0, vertices: 0, triangles: 0, degraded: true };
      this.lastMode = 'uniform';
      return this.lastEncoded;
    }
    const size = this.outputSize(K);
    if (!settings.noDegrade) this.ensureCapacity(size.vertices, size.triangles);
    const nF = this.base.numFaces;
    const [gx, gy] = grid(nF);
    const [cx, cy] = grid(Math.ceil(nF / WORKGROUP));
    this.device.queue.writeBuffer(this.tessUniform, 0, Uint32Array.of(K, this.capacity.vertices, this.capacity.triangles, 0));
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv tessellation', settings.timestampWrites?.tessellation));
    pass.setBindGroup(0, this.tessBindGroup);
    if (nF > 0) {
      pass.setPipeline(this.countPipeline);
      pass.dispatchWorkgroups(cx, cy);
      this.encodeScan(pass, this.faceScan);
    }
    pass.setBindGroup(0, this.tessBindGroup);
    pass.setPipeline(this.finishPipeline);
    pass.dispatchWorkgroups(1);
    if (nF > 0) {
      pass.setPipeline(K / 2 >= FINE_LINES_S ? this.writeSubLinesPipeline : this.writePipeline);
      pass.dispatchWorkgroups(gx, gy);
    }
    pass.end();
    this.lastEncoded = { segments: K, ...size, degraded: K !== K0 };
    this.lastMode = 'uniform';
    return this.lastEncoded;
  }

  /**
   * Records the subdivision pass (when the cage changed) and the adaptive tessellation pass:
   * factors from the camera, the budget step, counts, prefix sum, points and triangles, all on
   * the GPU. The output's size is known only there: read it with readStats() (or draw it —
   * the indirect arguments are written by the GPU). The buffers are sized for the triangle
   * budget (`maxTriangles`, default 2²², capped by the device's limits).
   */
  encodeAdaptive(encoder: GPUCommandEncoder, settings: AdaptiveTessellationSettings, displacement?: AdaptiveDisplacementInputs): void {
    this.checkDevice();
    const A = this.ensureAdaptive();
    this.encodeSubdivisionPass(encoder, settings.timestampWrites?.subdivision);
    const data = new ArrayBuffer(512);
    for (const round of [0, 1]) {
      const f = new Float32Array(data, 256 * round, 64);
      const u = new Uint32Array(data, 256 * round, 64);
      f.set(Array.from(settings.viewProjection), 0);
      f.set([settings.eye[0]!, settings.eye[1]!, settings.eye[2]!, 1], 16);
      f.set([settings.width, settings.height, settings.errorPx ?? ADAPTIVE_DEFAULTS.errorPx, settings.maxSegmentPx ?? ADAPTIVE_DEFAULTS.maxSegmentPx], 20);
      const maxVertices = displacement ? Math.min(this.capacity.vertices, displacement.maxVertices) : this.capacity.vertices;
      u.set([settings.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor, Math.min(this.capacity.triangles, this.maxTrianglesAdaptive), maxVertices, round], 24);
      f.set([settings.cullMargin ?? ADAPTIVE_DEFAULTS.cullMargin, settings.backfaceCos ?? ADAPTIVE_DEFAULTS.backfaceCos], 28);
      u[30] = displacement ? 1 : 0;
      f[31] = displacement?.cullRadius ?? 0;
    }
    if (displacement && !(displacement.cullRadius >= 0)) throw new CcError('option', `the displacement bound must be a non-negative number, got ${displacement.cullRadius}`);
    const eps = settings.errorPx ?? ADAPTIVE_DEFAULTS.errorPx;
    if (!(eps > 0)) throw new CcError('option', `errorPx must be a positive number of pixels, got ${eps}`);
    const mf = settings.maxFactor ?? ADAPTIVE_DEFAULTS.maxFactor;
    if (!Number.isInteger(mf) || mf < 2 || mf > 4096) throw new CcError('option', `maxFactor must be an integer from 2 to 4096, got ${mf}`);
    this.device.queue.writeBuffer(A.uniform, 0, data);
    const nF = this.base.numFaces;
    const nE = this.base.numEdges;
    const threads = (n: number) => grid(Math.ceil(Math.max(1, n) / WORKGROUP));
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv adaptive tessellation', settings.timestampWrites?.tessellation));
    const P = A.pipelines;
    pass.setBindGroup(0, this.factorBindGroup(A, displacement?.factorSurface ?? A.noSurface));
    pass.setPipeline(P.edgeFactors);
    pass.dispatchWorkgroups(...threads(nE));
    pass.setPipeline(P.faceFactors);
    pass.dispatchWorkgroups(...threads(nF));
    for (const round of [0, 1] as const) {
      pass.setBindGroup(0, A.bindGroups[round]);
      if (round === 1) {
        pass.setPipeline(P.scaleFactors);
        pass.dispatchWorkgroups(...threads(nE + nF));
      }
      pass.setPipeline(P.countAdaptive);
      pass.dispatchWorkgroups(...threads(nE + nF));
      this.encodeScan(pass, A.scan);
      pass.setBindGroup(0, A.bindGroups[round]);
      pass.setPipeline(P.finishAdaptive);
      pass.dispatchWorkgroups(1);
    }
    pass.setPipeline(P.writeAdaptive);
    pass.dispatchWorkgroups(...grid(Math.max(1, nF)));
    pass.end();
    this.lastMode = 'adaptive';
    this.lastAdaptiveDisplaced = displacement !== undefined;
  }

  /** Records the subdivision pass alone, when the cage changed since the last encode (a UV cage's GpuSubdivision whose points a displacement reads). */
  encodeSubdivisionPass(encoder: GPUCommandEncoder, timestampWrites?: GPUComputePassTimestampWrites): void {
    this.checkDevice();
    this.ensureSubdivided(encoder, this.ringMaxSteps, timestampWrites);
  }

  /**
   * Block steps of the ring iteration that a uniform tessellation at K reads (gridRingSteps in
   * plan/descent.ts): the subdivision pass of such a frame steps the rings no further; an
   * adaptive frame, a displacement or readPoints has them stepped in full.
   */
  ringStepsFor(K: number): number {
    return Math.min(this.ringMaxSteps, this.gridSteps(K));
  }

  /**
   * From now on every subdivision pass steps the rings in full: for a reader of the surface
   * between the grid points of a uniform tessellation (GpuDisplacement's offset samples), for
   * which ringStepsFor's shortcut does not hold.
   */
  requireFullRings(): void {
    this.fullRings = true;
  }

  /** The subdivision pass, when the cage changed or the points hold fewer ring steps than `steps`. */
  private ensureSubdivided(encoder: GPUCommandEncoder, steps: number, timestampWrites?: GPUComputePassTimestampWrites): void {
    if (!this.cageDirty && this.ringStepsDone >= steps) return;
    this.encodeSubdivision(encoder, steps, timestampWrites);
    this.cageDirty = false;
    this.ringStepsDone = steps;
  }

  /** The ring uniforms' step count (written only when it changes). */
  private setRingSteps(steps: number): void {
    if (steps === this.ringStepsSet || this.ringDispatches.length === 0) return;
    const data = new Uint32Array(64 * this.ringDispatches.length);
    this.ringDispatches.forEach((r, k) => data.set([r.begin, r.end, r.step, steps], 64 * k));
    this.device.queue.writeBuffer(this.ringUniforms, 0, data);
    this.ringStepsSet = steps;
  }

  /** The factor pipelines' bind group for this factor surface (made again only when it changes). */
  private factorBindGroup(A: NonNullable<GpuSubdivision['adaptive']>, surface: GPUBuffer): GPUBindGroup {
    if (A.factorBindGroup?.surface === surface) return A.factorBindGroup.group;
    const group = this.device.createBindGroup({
      label: 'ccsubdiv adaptive factors',
      layout: A.factorLayout,
      entries: [
        { binding: 0, resource: { buffer: A.uniform, offset: 0, size: 128 } },
        { binding: 1, resource: { buffer: this.planTable } },
        ...this.points.entries(2),
        { binding: 4, resource: { buffer: A.factors } },
        { binding: 9, resource: { buffer: surface } },
      ],
    });
    A.factorBindGroup = { surface, group };
    return group;
  }

  private ensureAdaptive(): NonNullable<GpuSubdivision['adaptive']> {
    if (this.adaptive) return this.adaptive;
    const device = this.device;
    const nF = this.base.numFaces;
    const nE = this.base.numEdges;
    const entry = (binding: number, type: GPUBufferBindingType): GPUBindGroupLayoutEntry => ({ binding, visibility: GPUShaderStage.COMPUTE, buffer: { type } });
    const layout = device.createBindGroupLayout({
      label: 'ccsubdiv adaptive',
      entries: [entry(0, 'uniform'), entry(1, 'read-only-storage'), ...this.points.layoutEntries(2, 'read-only-storage'), ...[3, 4, 5, 6, 7, 8].map((b) => entry(b, 'storage'))],
    });
    const factorLayout = device.createBindGroupLayout({
      label: 'ccsubdiv adaptive factors',
      entries: [entry(0, 'uniform'), entry(1, 'read-only-storage'), ...this.points.layoutEntries(2, 'read-only-storage'), entry(4, 'storage'), entry(9, 'read-only-storage')],
    });
    const module = device.createShaderModule({ label: 'ccsubdiv adaptive', code: [evaluateWgsl, tessCommonWgsl, adaptiveWgsl, this.points.wgsl(2, 'read')].join('\n') });
    const pipelineLayout = device.createPipelineLayout({ bindGroupLayouts: [layout] });
    const factorPipelineLayout = device.createPipelineLayout({ bindGroupLayouts: [factorLayout] });
    const names = ['edgeFactors', 'faceFactors', 'scaleFactors', 'countAdaptive', 'finishAdaptive', 'writeAdaptive'] as const;
    const layoutOf = (n: string) => (n === 'edgeFactors' || n === 'faceFactors' ? factorPipelineLayout : pipelineLayout);
    const pipelines = Object.fromEntries(names.map((n) => [n, device.createComputePipeline({ label: `ccsubdiv ${n}`, layout: layoutOf(n), compute: { module, entryPoint: n, constants: n === 'writeAdaptive' ? { FACE_THREADS: this.faceThreads } : undefined } })])) as NonNullable<GpuSubdivision['adaptive']>['pipelines'];
    const noSurface = this.createBuffer('no factor surface', 48, GPUBufferUsage.STORAGE);
    const uniform = this.createBuffer('adaptive uniforms', 512, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
    const counts = this.createBuffer('adaptive counts', 8 * Math.max(1, nF + nE), GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC);
    const factors = this.createBuffer('adaptive factors', 4 * (nE + nF + 4), GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC);
    const scan = this.makeScan(counts, Math.max(1, nF + nE));
    // Output sized for the budget: T triangles need about T/2 vertices on a closed surface; edge
    // samples of culled faces come on top (at most maxFactor − 1 per edge, bounded here by 4).
    const triangles = Math.min(this.maxTrianglesAdaptive, Math.floor(this.maxBinding / INDEX_BYTES));
    const vertices = Math.min(Math.floor(this.maxBinding / VERTEX_BYTES), triangles + this.layout.numUsedVertices + 4 * nE);
    this.ensureCapacity(vertices, triangles);
    const bind = (round: number) =>
      device.createBindGroup({
        layout,
        entries: [
          { binding: 0, resource: { buffer: uniform, offset: 256 * round, size: 128 } },
          { binding: 1, resource: { buffer: this.planTable } },
          ...this.points.entries(2),
          { binding: 3, resource: { buffer: counts } },
          { binding: 4, resource: { buffer: factors } },
          { binding: 5, resource: { buffer: this.buffers.vertices } },
          { binding: 6, resource: { buffer: this.buffers.indices } },
          { binding: 7, resource: { buffer: this.buffers.triangleInfo } },
          { binding: 8, resource: { buffer: this.buffers.drawArgs } },
        ],
      });
    this.adaptive = { pipelines, layout, factorLayout, noSurface, factorBindGroup: null, uniform, counts, factors, scan, bindGroups: [bind(0), bind(1)], rebind: () => [bind(0), bind(1)] };
    return this.adaptive;
  }

  /** The factors of the last adaptive pass (edge, face), read back. */
  async readFactors(): Promise<{ edge: Uint32Array; face: Uint32Array }> {
    const A = this.ensureAdaptive();
    const nE = this.base.numEdges;
    const w = new Uint32Array(await this.read(A.factors, 4 * (nE + this.base.numFaces)));
    return { edge: w.slice(0, nE), face: w.slice(nE) };
  }

  /** Reads the last encoded output back (after its command buffer was submitted): the CPU Tessellation format. */
  async readTessellation(): Promise<Tessellation> {
    this.checkDevice();
    const stats = this.lastMode === 'adaptive' ? await this.readStats() : null;
    if (stats?.overflow) return { positions: new Float64Array(0), normals: new Float64Array(0), triangles: new Uint32Array(0) };
    const { vertices, triangles } = stats ?? this.lastEncoded;
    const [v, i] = await Promise.all([this.read(this.buffers.vertices, vertices * VERTEX_BYTES), this.read(this.buffers.indices, triangles * INDEX_BYTES)]);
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

  /** The GPU's own totals of the last tessellation pass (vertices, triangles, overflow flag). */
  async readStats(): Promise<{ vertices: number; triangles: number; overflow: boolean }> {
    if (this.lastMode === 'adaptive') {
      const d = new Uint32Array(await this.read(this.buffers.drawArgs, 32));
      return { vertices: d[4]!, triangles: d[5]!, overflow: d[6] !== 0 };
    }
    const s = new Uint32Array(await this.read(this.buffers.stats, 16));
    return { vertices: s[0]!, triangles: s[1]!, overflow: s[2] !== 0 };
  }

  /** The points after the cage (plan points, derived points, ring points; x, y, z each) after the subdivision pass. */
  async readPoints(): Promise<Float32Array> {
    if (!this.cageDirty && this.ringStepsDone >= 0 && this.ringStepsDone < this.ringMaxSteps) {
      // The last pass stopped short of the rings' last blocks (ringStepsFor): complete them.
      const encoder = this.device.createCommandEncoder();
      this.ensureSubdivided(encoder, this.ringMaxSteps);
      this.device.queue.submit([encoder.finish()]);
    }
    const chunks = await Promise.all(this.points.buffers.map((b, k) => this.read(b, this.points.chunkBytes(k))));
    const raw = new Float32Array(4 * this.points.numPoints);
    chunks.forEach((c, k) => raw.set(new Float32Array(c), 4 * k * this.points.chunkPoints));
    // Back to the descent's numbering: the rings' points from where ringLayout put them.
    const d = this.descent;
    const out = new Float32Array(3 * this.numPoints);
    const copy = (to: number, from: number, n: number) => {
      for (let i = 0; i < n; i++) for (let c = 0; c < 3; c++) out[3 * (to + i) + c] = raw[4 * (this.numBase + from + i) + c]!;
    };
    copy(0, 0, d.ringPointBase);
    for (let r = 0; r < this.rings.first.length; r++) {
      copy(d.ringPointBase + d.rings[RING_STRIDE * r + 4]!, d.ringPointBase + this.rings.first[r]!, ringPointCount(d.rings[RING_STRIDE * r]!, d.rings[RING_STRIDE * r + 2]!));
    }
    return out;
  }

  /**
   * What GpuDisplacement (displacement.ts) reads after an encode: the plan table, the points,
   * the scanned per-face offsets, the output vertex buffer, and the last encode's mode, K and
   * vertex count. Not for other use.
   * @internal
   */
  displacementInputs(): { planTable: GPUBuffer; points: PointBuffers; faceCounts: GPUBuffer; vertices: GPUBuffer; drawArgs: GPUBuffer; mode: 'uniform' | 'adaptive'; adaptiveDisplaced: boolean; segments: number; numVertices: number } {
    this.checkDevice();
    return {
      planTable: this.planTable,
      points: this.points,
      faceCounts: this.faceCounts,
      vertices: this.buffers.vertices,
      drawArgs: this.buffers.drawArgs,
      mode: this.lastMode,
      adaptiveDisplaced: this.lastMode === 'adaptive' && this.lastAdaptiveDisplaced,
      segments: this.lastEncoded.segments,
      numVertices: this.lastEncoded.vertices,
    };
  }

  /** Output vertices the adaptive pass can hold (its buffers are sized for the triangle budget on first use). @internal */
  adaptiveVertexCapacity(): number {
    this.ensureAdaptive();
    return this.capacity.vertices;
  }

  /** Frees every buffer. */
  destroy(): void {
    for (const b of this.allBuffers()) b.destroy();
  }

  /** Storage bindings the point buffer takes (1 unless it passes the device's binding size: src/gpu/points.ts). */
  get pointBindings(): number {
    return this.points.chunks;
  }

  /** Bytes of GPU memory this object holds now (its buffers; output buffers as sized so far). */
  bufferBytes(): number {
    return this.allBuffers().reduce((sum, b) => sum + b.size, 0);
  }

  private allBuffers(): GPUBuffer[] {
    const out = [...this.points.buffers, this.rowOffsets, this.rowSources, this.rowWeights, this.planTable, this.waveUniforms, this.ringUniforms, this.ringGroups, this.tessUniform, this.faceCounts];
    for (const chain of [this.faceScan, this.adaptive?.scan]) {
      for (const l of chain?.levels ?? []) out.push(l.sums, l.uniform);
    }
    if (this.adaptive) out.push(this.adaptive.counts, this.adaptive.factors, this.adaptive.uniform, this.adaptive.noSurface);
    out.push(this.buffers.vertices, this.buffers.indices, this.buffers.triangleInfo, this.buffers.drawArgs, this.buffers.stats);
    return out;
  }

  private encodeSubdivision(encoder: GPUCommandEncoder, steps: number, timestampWrites?: GPUComputePassTimestampWrites): void {
    this.setRingSteps(steps);
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv subdivision', timestampWrites));
    pass.setPipeline(this.subdividePipeline);
    this.waveRanges.forEach((r, w) => {
      if (r.end <= r.begin) return;
      pass.setBindGroup(0, this.waveBindGroups[w]!);
      const [x, y] = grid(Math.ceil((r.end - r.begin) / WORKGROUP));
      pass.dispatchWorkgroups(x, y);
    });
    for (const r of this.ringDispatches) {
      // 'per-block': the blocks past the pass's steps are not read this frame.
      if (r.stepsBlock && r.step >= steps) continue;
      pass.setPipeline(r.pipeline);
      pass.setBindGroup(0, r.bindGroup);
      pass.dispatchWorkgroups(...grid(r.workgroups));
    }
    pass.end();
  }

  private encodeScan(pass: GPUComputePassEncoder, chain: ScanChain): void {
    const n = chain.levels.length;
    for (let l = 0; l < n; l++) {
      pass.setPipeline(this.scanBlocksPipeline);
      pass.setBindGroup(0, chain.bindGroups[2 * l]!);
      const [x, y] = grid(Math.ceil(chain.levels[l]!.count / SCAN_BLOCK));
      pass.dispatchWorkgroups(x, y);
    }
    for (let l = n - 2; l >= 0; l--) {
      pass.setPipeline(this.scanAddPipeline);
      pass.setBindGroup(0, chain.bindGroups[2 * l + 1]!);
      const [x, y] = grid(Math.ceil(chain.levels[l]!.count / SCAN_BLOCK));
      pass.dispatchWorkgroups(x, y);
    }
  }

  /** An in-place exclusive prefix sum over `count` vec2<u32> of `data`: levels of block sums until one block holds everything. */
  private makeScan(data: GPUBuffer, count: number): ScanChain {
    const chain: ScanChain = { levels: [], bindGroups: [] };
    for (;;) {
      const blocks = Math.ceil(count / SCAN_BLOCK);
      const sums = this.createBuffer('scan block sums', 8 * blocks, GPUBufferUsage.STORAGE);
      const uniform = this.createBuffer('scan uniform', 16, GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST);
      this.device.queue.writeBuffer(uniform, 0, Uint32Array.of(count, 0, 0, 0));
      chain.levels.push({ count, sums, uniform });
      const entries = (layout: GPUBindGroupLayout) =>
        this.device.createBindGroup({
          layout,
          entries: [
            { binding: 0, resource: { buffer: uniform } },
            { binding: 1, resource: { buffer: data } },
            { binding: 2, resource: { buffer: sums } },
          ],
        });
      chain.bindGroups.push(entries(this.scanBlocksPipeline.getBindGroupLayout(0)), entries(this.scanAddPipeline.getBindGroupLayout(0)));
      if (blocks === 1) return chain;
      data = sums;
      count = blocks;
    }
  }

  private ensureCapacity(vertices: number, triangles: number): void {
    if (vertices <= this.capacity.vertices && triangles <= this.capacity.triangles) return;
    const STORAGE = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC;
    const v = Math.max(vertices, this.capacity.vertices);
    const t = Math.max(triangles, this.capacity.triangles);
    this.buffers.vertices.destroy();
    this.buffers.indices.destroy();
    this.buffers.triangleInfo.destroy();
    this.buffers.vertices = this.createBuffer('output vertices', VERTEX_BYTES * v, outputVertexUsage());
    this.buffers.indices = this.createBuffer('output indices', INDEX_BYTES * t, outputIndexUsage());
    this.buffers.triangleInfo = this.createBuffer('output triangle info', 4 * t, STORAGE);
    this.capacity = { vertices: v, triangles: t };
    this.outputReallocations++;
    this.makeTessBindGroup();
    if (this.adaptive) this.adaptive.bindGroups = this.adaptive.rebind();
  }

  private makeTessBindGroup(): void {
    const b = (buffer: GPUBuffer): GPUBindGroupEntry['resource'] => ({ buffer });
    this.tessBindGroup = this.device.createBindGroup({
      layout: this.tessLayoutBG,
      entries: [
        { binding: 0, resource: b(this.tessUniform) },
        { binding: 1, resource: b(this.planTable) },
        ...this.points.entries(2),
        { binding: 3, resource: b(this.faceCounts) },
        { binding: 4, resource: b(this.buffers.vertices) },
        { binding: 5, resource: b(this.buffers.indices) },
        { binding: 6, resource: b(this.buffers.triangleInfo) },
        { binding: 7, resource: b(this.buffers.stats) },
        { binding: 8, resource: b(this.buffers.drawArgs) },
      ],
    });
  }

  private createBuffer(label: string, size: number, usage: GPUBufferUsageFlags): GPUBuffer {
    const bytes = Math.max(16, Math.ceil(size / 4) * 4);
    if (bytes > this.maxBinding) {
      throw new CcError('gpu', `the ${label} buffer needs ${bytes} bytes, more than this device allows in one storage binding (${this.maxBinding}); the cage is too large for this device`);
    }
    // Out of memory is an error scope, not an exception: its refusal is kept for checkDevice.
    return this.allocations.create({ label: `ccsubdiv ${label}`, size: bytes, usage });
  }

  private upload(label: string, data: Uint32Array<ArrayBuffer> | Float32Array<ArrayBuffer>): GPUBuffer {
    const buffer = this.createBuffer(label, data.byteLength, GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST);
    this.device.queue.writeBuffer(buffer, 0, data);
    return buffer;
  }

  private async read(buffer: GPUBuffer, bytes: number): Promise<ArrayBuffer> {
    await this.ready();
    if (bytes === 0) return new ArrayBuffer(0);
    const size = Math.ceil(bytes / 4) * 4;
    const staging = this.device.createBuffer({ label: 'ccsubdiv readback', size, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
    const enc = this.device.createCommandEncoder();
    enc.copyBufferToBuffer(buffer, 0, staging, 0, size);
    this.device.queue.submit([enc.finish()]);
    await staging.mapAsync(GPUMapMode.READ);
    const out = staging.getMappedRange().slice(0, bytes);
    staging.unmap();
    staging.destroy();
    return out;
  }

  /** Non-hole quads, other faces, and the corners of the other faces. */
  private countFaces(): { quads: number; others: number; otherCorners: number } {
    let quads = 0;
    let others = 0;
    let otherCorners = 0;
    const b = this.base;
    for (let f = 0; f < b.numFaces; f++) {
      if (!this.layout.faceUsed[f]) continue;
      const n = b.faceOffsets[f + 1]! - b.faceOffsets[f]!;
      if (n === 4) quads++;
      else {
        others++;
        otherCorners += n;
      }
    }
    return { quads, others, otherCorners };
  }

  /** The u32 table of evaluate.wgsl and tessellate.wgsl: header (section offsets), then the sections. */
  private buildTable(): Uint32Array<ArrayBuffer> {
    const plan = this.plan;
    const d = this.descent;
    const b = this.base;
    const L = this.layout;
    const HEADER = 32;
    const nP = plan.ptexDepth.length;
    const ptex = new Uint32Array(2 * nP);
    for (let p = 0; p < nP; p++) {
      ptex[2 * p] = plan.ptexDepth[p]!;
      ptex[2 * p + 1] = plan.ptexRegionOffset[p]!;
    }
    const faceInfo = new Uint32Array(4 * b.numFaces);
    for (let f = 0; f < b.numFaces; f++) {
      faceInfo[4 * f] = b.faceOffsets[f]!;
      faceInfo[4 * f + 1] = b.faceOffsets[f + 1]! - b.faceOffsets[f]!;
      faceInfo[4 * f + 2] = plan.facePtexOffset[f]!;
      faceInfo[4 * f + 3] = L.faceUsed[f] ? plan.faceKind[f]! : 0;
    }
    const regionKind = Uint32Array.from(plan.regionKind);
    const edgeFlags = new Uint32Array(b.numEdges);
    for (let f = 0; f < b.numFaces; f++) {
      const n = b.faceOffsets[f + 1]! - b.faceOffsets[f]!;
      if (n !== 4 && L.faceUsed[f]) for (let k = b.faceOffsets[f]!; k < b.faceOffsets[f + 1]!; k++) edgeFlags[b.faceEdges[k]!] = 1;
    }
    // The adaptive factors' order (adaptive.wgsl edgeFactors, faceFactors): faces that are one
    // stored patch first, then the other quads, then triangles, then n-gons by n (faceFactors
    // samples each of a face's n sub-faces in turn); edges of a one-patch face (their owner's)
    // first. Threads side by side then take the same path and run as many sub-faces (an emulator
    // runs every branch and loop pass its SIMD group diverges on, a GPU every one its wave does).
    const onePatch = (f: number) => {
      const p = plan.facePtexOffset[f]!;
      return b.faceOffsets[f + 1]! - b.faceOffsets[f]! === 4 && plan.ptexDepth[p]! === 0 && regionPatch(plan, d, p, 0, 0) >= 0;
    };
    const faceKey = Uint32Array.from({ length: b.numFaces }, (_, f) => (onePatch(f) ? 0 : b.faceOffsets[f + 1]! - b.faceOffsets[f]! === 4 ? 1 : 1 + b.faceOffsets[f + 1]! - b.faceOffsets[f]!));
    const faceOrder = Uint32Array.from({ length: b.numFaces }, (_, f) => f).sort((x, y) => faceKey[x]! - faceKey[y]! || x - y);
    const edgeOrder = stableSplit(b.numEdges, (e) => L.edgeOwner[e]! >= 0 && faceKey[L.edgeOwner[e]!] === 0);
    const u32 = (a: Int32Array | Float32Array | Uint32Array) => new Uint32Array(a.buffer, a.byteOffset, a.length);
    // The ring records with each ring's first point where ringLayout put it, and the rings'
    // block patches (plan/lineRegions.ts) with their points moved likewise.
    const rings = Uint32Array.from(d.rings);
    for (let r = 0; r < this.rings.first.length; r++) rings[RING_STRIDE * r + 4] = this.rings.first[r]!;
    const patchPoints = Int32Array.from(d.patchPoints);
    d.ringPatchRing.forEach((r, k) => {
      const move = this.rings.first[r]! - d.rings[RING_STRIDE * r + 4]!;
      for (let i = 16 * (d.ringPatchFirst + k); i < 16 * (d.ringPatchFirst + k + 1); i++) patchPoints[i]! += move;
    });
    // Sections in header order (evaluate.wgsl H_*, tessellate.wgsl H_*); index 5 is a value.
    const sections: (Uint32Array | number)[] = [
      ptex,
      u32(d.regionCell),
      u32(d.cells),
      u32(patchPoints),
      u32(d.patchSharpness),
      this.plan.numBaseVertices,
      faceInfo,
      u32(b.faceVertices),
      u32(b.faceEdges),
      u32(b.edgeVertices),
      u32(L.vertexOwner),
      u32(L.vertexSlot),
      u32(L.edgeOwner),
      u32(L.edgeRank),
      b.numFaces,
      L.numUsedVertices,
      L.numUsedEdges,
      regionKind,
      edgeFlags,
      b.numEdges,
      rings,
      d.ringSources,
      d.ringThreads,
      d.ringPointBase,
      faceOrder,
      edgeOrder,
      d.lineRegions,
      u32(d.lineEntries),
    ];
    let size = HEADER;
    for (const s of sections) if (typeof s !== 'number') size += s.length;
    const table = new Uint32Array(size);
    let at = HEADER;
    sections.forEach((s, i) => {
      if (typeof s === 'number') {
        table[i] = s;
      } else {
        table[i] = at;
        table.set(s, at);
        at += s.length;
      }
    });
    return table;
  }
}

/** 0 .. count − 1, those for which `first` holds first, each part in order. */
function stableSplit(count: number, first: (i: number) => boolean): Uint32Array {
  const out = new Uint32Array(count);
  let a = 0;
  for (let i = 0; i < count; i++) if (first(i)) out[a++] = i;
  for (let i = 0; i < count; i++) if (!first(i)) out[a++] = i;
  return out;
}
