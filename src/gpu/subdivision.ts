/**
 * The GPU runtime's façade: a plan uploaded once, then per frame the subdivision pass (plan
 * stencils, the descent's waves and the ring iteration: subdivisionPass.ts) and a tessellation
 * pass — uniform (uniformPass.ts: counts → prefix sum → one workgroup per face writing its
 * points and triangles) or adaptive (adaptivePass.ts) — recorded into the caller's command
 * encoder. The output buffers (output.ts) are what SurfaceRenderer draws, with indirect
 * arguments written on the GPU. The plan table all kernels read is planTable.ts (its layout:
 * layout.ts); the prefix sum scan.ts; dispatch helpers and buffers dispatch.ts; the adapter
 * defaults adapter.ts.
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
import { type Descent, RING_STRIDE, compileDescent, gridRingSteps, ringPointCount } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import { WeightRows } from '../plan/weightRows.js';
import { type TessLayout, type Tessellation, tessLayout } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import { faceWorkgroupSize, ringDispatchMode, rowRunLength, writeWorkgroupSize } from './adapter.js';
import { type AdaptiveDisplacementInputs, AdaptivePass, type AdaptiveTessellationSettings } from './adaptivePass.js';
import { factorLeafTable } from './factorLeaves.js';
import { GpuResources, type PassTimestampWrites } from './dispatch.js';
import { INDEXED_DRAW_ARGS_OFFSET, OutputBuffers } from './output.js';
import { buildPlanTable } from './planTable.js';
import { POINT_BYTES, PointBuffers, type RingLayout, ringLayout, ringWorkgroups } from './points.js';
import type { SurfaceBuffers } from './render.js';
import { PrefixSum } from './scan.js';
import { SubdivisionPass } from './subdivisionPass.js';
import { UniformPass } from './uniformPass.js';

export { faceWorkgroupSize, ringDispatchMode, rowRunLength, writeWorkgroupSize } from './adapter.js';
export type { AdaptiveDisplacementInputs, AdaptiveTessellationSettings } from './adaptivePass.js';
export type { PassTimestampWrites } from './dispatch.js';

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
  /** Threads per face of the displacement's per-face sampler (default: faceWorkgroupSize(device)). */
  faceThreads?: number;
  /** Interior points of one row per work item of the uniform writer (default: rowRunLength(device)). */
  rowRun?: number;
  /** Threads per workgroup of the uniform and adaptive passes' flat writers (default: writeWorkgroupSize(device)). */
  writeThreads?: number;
  /** The ring iteration in one dispatch per chunk or a dispatch per block (default: ringDispatchMode(device)). */
  ringDispatch?: 'one' | 'per-block';
  /**
   * The plan table and stencil rows built ahead by `gpuTables` (e.g. in a worker, so that the
   * constructor only uploads them): used when laid out for this device's points per binding,
   * else built here as without them.
   */
  tables?: GpuTables;
}

/** The CPU-built tables a GpuSubdivision uploads, built ahead by `gpuTables` (plain typed arrays: transferable). */
export interface GpuTables {
  /** Points per storage binding they were laid out for (`pointsPerBinding`). */
  chunkPoints: number;
  planTable: Uint32Array<ArrayBuffer>;
  stencils: StencilRows;
}

/**
 * The CSR table of every plan and derived point, as the subdivision pass reads it: rows
 * (`offsets`), entries (`sources`: point-buffer indices), and the weights once per distinct
 * float32 row (`weights`; row r's start in it: `weightOffsets[r]`), as the plan stores its own
 * (src/plan/weightRows.ts): a few hundred rows where the entries are millions.
 */
export interface StencilRows {
  offsets: Uint32Array<ArrayBuffer>;
  sources: Uint32Array<ArrayBuffer>;
  weightOffsets: Uint32Array<ArrayBuffer>;
  weights: Float32Array<ArrayBuffer>;
}

/**
 * Points per storage binding of a device with these limits (what GpuSubdivision lays the
 * points out for). A little under the limit: SwiftShader refuses a buffer of exactly its 1 GiB
 * maxBufferSize (out of memory) but takes 16 bytes less.
 */
export function pointsPerBinding(
  limits: { maxStorageBufferBindingSize: number; maxBufferSize: number },
  maxBufferBytes = Infinity,
): number {
  const maxBinding = Math.min(limits.maxStorageBufferBindingSize, limits.maxBufferSize, maxBufferBytes);
  return Math.floor((maxBinding >= 1 << 24 ? maxBinding - 4096 : maxBinding) / POINT_BYTES);
}

/** The plan table and stencil rows of a plan and its descent for `chunkPoints` per binding: GpuSubdivisionOptions.tables. */
export function gpuTables(plan: Plan, descent: Descent, chunkPoints: number, base: Level = plan.base): GpuTables {
  const rings = ringLayout(descent, plan.numBaseVertices, chunkPoints);
  return {
    chunkPoints,
    planTable: buildPlanTable(plan, descent, base, tessLayout(plan, base), rings),
    stencils: stencilTable(plan, descent),
  };
}

export interface TessellationSettings {
  /** K: segments per quad ptex face edge (K/2 for the ptex faces of triangles and n-gons). */
  segments: number;
  /** Optional GPU timestamps of the passes. */
  timestampWrites?: PassTimestampWrites;
  /**
   * Also write `buffers.triangleInfo` (each triangle's region code, tessellation factor and the
   * wireframe's hidden diagonal): SurfaceRenderer's wireframe and its 'regions' and 'factors'
   * colourings read it. Default false: one dispatch fewer, and 4 bytes per triangle not written.
   */
  triangleInfo?: boolean;
  /**
   * Test hook: keep K even when the output does not fit the allocated buffers (exercises the
   * GPU's own overflow guard). Default false.
   */
  noDegrade?: boolean;
}

export interface EncodedTessellation {
  /** The K actually used (lower than asked when the output would not fit), or 0: nothing recorded. */
  segments: number;
  vertices: number;
  triangles: number;
  /** Whether K was lowered (or nothing fits). */
  degraded: boolean;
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
  static readonly INDEXED_DRAW_ARGS_OFFSET = INDEXED_DRAW_ARGS_OFFSET;
  /** How the ring iteration is dispatched (ringDispatchMode). */
  readonly ringDispatch: 'one' | 'per-block';
  /** Threads per face of the per-face kernels (faceWorkgroupSize). */
  readonly faceThreads: number;
  /** Interior points of one row per work item of the uniform writer. */
  readonly rowRun: number;
  /** Threads per workgroup of the uniform and adaptive passes' flat writers (writeWorkgroupSize). */
  readonly writeThreads: number;
  private readonly numBase: number;
  /** Every point after the cage: plan points, derived points, ring points (the descent's numbering). */
  private readonly numPoints: number;
  /** Where the ring points are in the point buffer (ring by ring in thread order, each within one chunk). */
  private readonly rings: RingLayout;
  private readonly maxTrianglesAdaptive: number;
  /** Buffers against the device's limits, in out-of-memory scopes; uploads and read backs. */
  private readonly res: GpuResources;
  /** Cage, plan points, derived points and ring points, vec4<f32> each, in one storage binding or several. */
  private readonly points: PointBuffers;
  /** The plan and tessellation layout as one u32 table with a header of section offsets (planTable.ts). */
  private readonly planTable: GPUBuffer;
  private readonly output: OutputBuffers;
  private readonly scan: PrefixSum;
  private readonly subdivision: SubdivisionPass;
  private readonly uniform: UniformPass;
  /** Made on first use. */
  private adaptive?: AdaptivePass;
  private readonly cageScratch: Float32Array<ArrayBuffer>;
  private lost: string | null = null;
  private cageDirty = false;
  private lastMode: 'uniform' | 'adaptive' = 'uniform';
  /** Whether the last adaptive pass was GpuDisplacement's (its vertex buffer holds samples, not points, until displaced). */
  private lastAdaptiveDisplaced = false;
  private lastEncoded: EncodedTessellation = { segments: 0, vertices: 0, triangles: 0, degraded: false };
  /** The most block steps of any ring (a full subdivision pass). */
  private readonly ringMaxSteps: number;
  /** Steps a uniform grid at K reads (gridRingSteps). */
  /** gridRingSteps of the plan, made on the first uniform encode (not in the constructor: it walks every cell). */
  private gridStepsOf: ((K: number) => number) | null = null;
  /** Block steps the points hold since the last setCage (ringStepsFor; −1: none yet). */
  private ringStepsDone = -1;
  /** Every subdivision pass steps the rings in full (a GpuDisplacement reads this surface between grid points). */
  private fullRings = false;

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
    const maxBinding = Math.min(device.limits.maxStorageBufferBindingSize, device.limits.maxBufferSize, opts.maxBufferBytes ?? Infinity);
    const res = (this.res = new GpuResources(device, maxBinding));
    const d = (this.descent = opts.descent ?? compileDescent(plan));
    this.layout = tessLayout(plan, base);
    this.maxTrianglesAdaptive = opts.maxAdaptiveTriangles ?? 2 ** 22;
    this.faceThreads = opts.faceThreads ?? faceWorkgroupSize(device);
    // At least 4 (the adaptive writer once gave each of a domain's four strips a thread; the bound is kept for the option's users).
    const maxThreads = device.limits.maxComputeInvocationsPerWorkgroup;
    if (!Number.isInteger(this.faceThreads) || this.faceThreads < 4 || this.faceThreads > maxThreads) {
      throw new CcError('option', `faceThreads must be an integer from 4 to ${maxThreads}, got ${opts.faceThreads}`);
    }
    this.rowRun = opts.rowRun ?? rowRunLength(device);
    if (!Number.isInteger(this.rowRun) || this.rowRun < 1) {
      throw new CcError('option', `rowRun must be a positive integer, got ${opts.rowRun}`);
    }
    this.writeThreads = opts.writeThreads ?? writeWorkgroupSize(device);
    if (!Number.isInteger(this.writeThreads) || this.writeThreads < 1 || this.writeThreads > maxThreads) {
      throw new CcError('option', `writeThreads must be an integer from 1 to ${maxThreads}, got ${opts.writeThreads}`);
    }
    this.ringDispatch = opts.ringDispatch ?? ringDispatchMode(device);
    if (this.ringDispatch !== 'one' && this.ringDispatch !== 'per-block') {
      throw new CcError('option', `ringDispatch must be 'one' or 'per-block', got ${String(this.ringDispatch)}`);
    }
    this.numBase = plan.numBaseVertices;
    this.numPoints = d.ringPointBase + d.numRingPoints;

    // The points in as many bindings as the device's binding size needs (src/gpu/points.ts),
    // the rings laid out so that none crosses a chunk boundary; each extra binding is a
    // storage buffer more in the kernels that already bind 8.
    const chunkPoints = opts.maxPointsPerBinding ?? pointsPerBinding(device.limits, opts.maxBufferBytes);
    if (!(Number.isInteger(chunkPoints) && chunkPoints >= 1)) {
      throw new CcError('option', `maxPointsPerBinding must be a positive integer, got ${chunkPoints}`);
    }
    this.rings = ringLayout(d, this.numBase, chunkPoints);
    const totalPoints = this.rings.numPoints;
    const chunks = Math.ceil(totalPoints / chunkPoints);
    const perStage = device.limits.maxStorageBuffersPerShaderStage;
    if (chunks > 1 && 7 + chunks > perStage) {
      throw new CcError(
        'gpu',
        `the points buffer needs ${POINT_BYTES * totalPoints} bytes, ` +
          `${chunks} storage bindings of at most ${POINT_BYTES * chunkPoints} bytes: ` +
          `with the tessellation's 7 other storage buffers that is more than this device allows per shader stage (${perStage}); ` +
          'the cage is too large for this device',
      );
    }
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST | GPUBufferUsage.COPY_SRC;
    this.points = new PointBuffers(totalPoints, chunkPoints, (label, bytes) => res.createBuffer(label, bytes, usage));
    // Tables built ahead are used only where they match this layout (same points per binding, the plan's own base).
    const ahead = opts.tables && opts.tables.chunkPoints === chunkPoints && base === plan.base ? opts.tables : null;
    this.planTable = res.upload('plan table', ahead?.planTable ?? buildPlanTable(plan, d, base, this.layout, this.rings));
    this.cageScratch = new Float32Array(4 * this.numBase);

    const workgroups = ringWorkgroups(d, this.rings);
    this.ringMaxSteps = workgroups.maxSteps;
    this.subdivision = new SubdivisionPass(
      res,
      d,
      this.numBase,
      ahead?.stencils ?? stencilTable(plan, d),
      this.points,
      this.planTable,
      this.rings,
      workgroups,
      this.ringDispatch,
      this.ringMaxSteps,
    );
    this.scan = new PrefixSum(res);
    this.output = new OutputBuffers(res);
    this.buffers = this.output.buffers;
    const kernel = { writeThreads: this.writeThreads, rowRun: this.rowRun };
    this.uniform = new UniformPass(res, base, this.layout, this.planTable, this.points, this.output, this.scan, kernel, {
      maxBinding,
      maxTriangles: opts.maxTriangles ?? 2 ** 24,
    });
  }

  /**
   * How many times the output buffers (`buffers.vertices`, `indices`, `triangleInfo`) were
   * replaced by larger ones: a caller that wrapped them (an engine's vertex buffer, a bind
   * group) wraps them again when this changed since it last looked. Starts at 0.
   */
  get outputVersion(): number {
    return this.output.reallocations;
  }

  /** Why the device was lost, once it was (then every call throws a CcError of kind 'gpu'). */
  get lostReason(): string | null {
    return this.lost;
  }

  private checkDevice(): void {
    if (this.lost !== null) {
      throw new CcError(
        'gpu',
        `the GPU device was lost (${this.lost}): request a new device and build a new GpuSubdivision from the same plan`,
      );
    }
    this.res.allocations.check("the cage (or the output asked for) is too large for this device's memory");
  }

  /**
   * Resolves once the device has accepted every buffer made so far; throws the `gpu` CcError
   * when it refused one for lack of memory (also thrown by every later call). Buffers are
   * created synchronously and WebGPU reports running out of memory only through an error
   * scope, so a caller that wants the failure at once awaits this after the constructor (the
   * reads await it themselves).
   */
  async ready(): Promise<void> {
    await this.res.allocations.settled();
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
        const p = `(${positions[3 * i]}, ${positions[3 * i + 1]}, ${positions[3 * i + 2]})`;
        throw new CcError('geometry', `vertex ${i}'s position ${p} is not finite in float32, the GPU's precision`, { vertex: i });
      }
    }
    this.points.write(this.device.queue, 0, s);
    this.cageDirty = true;
    this.ringStepsDone = -1;
  }

  /** Output vertices and triangles of uniform tessellation with K segments (closed form of the layout). */
  outputSize(K: number): { vertices: number; triangles: number } {
    return this.uniform.outputSize(K);
  }

  /** The largest K' ≤ K (even when the cage has non-quads) whose output fits the budget and the device, or 0. */
  fittingSegments(K: number): number {
    return this.uniform.fittingSegments(K);
  }

  /**
   * Records the subdivision pass (when the cage changed since the last encode) and the
   * tessellation pass into `encoder`. Uniforms are written with queue.writeBuffer: submit
   * before encoding again with other settings.
   */
  encode(encoder: GPUCommandEncoder, settings: TessellationSettings): EncodedTessellation {
    this.checkDevice();
    const noDegrade = settings.noDegrade ?? false;
    const K = this.uniform.segmentsFor(settings.segments, noDegrade);
    const steps = this.fullRings ? this.ringMaxSteps : this.ringStepsFor(Math.max(1, K));
    this.ensureSubdivided(encoder, steps, settings.timestampWrites?.subdivision);
    const info = settings.triangleInfo ?? false;
    const size = this.uniform.encode(encoder, K, noDegrade, info, settings.timestampWrites?.tessellation);
    this.lastEncoded = { segments: K, ...size, degraded: K === 0 || K !== settings.segments };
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
    A.encode(encoder, settings, displacement);
    this.lastMode = 'adaptive';
    this.lastAdaptiveDisplaced = displacement !== undefined;
  }

  /**
   * Records the subdivision pass alone, when the cage changed since the last encode (a UV
   * cage's GpuSubdivision whose points a displacement reads).
   */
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
    this.gridStepsOf ??= gridRingSteps(this.plan, this.descent);
    return Math.min(this.ringMaxSteps, this.gridStepsOf(K));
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
    this.subdivision.encode(encoder, steps, timestampWrites);
    this.cageDirty = false;
    this.ringStepsDone = steps;
  }

  private ensureAdaptive(): AdaptivePass {
    this.adaptive ??= new AdaptivePass(
      this.res,
      this.base,
      this.layout,
      this.planTable,
      factorLeafTable(this.plan, this.base, this.layout, this.descent),
      this.points,
      this.output,
      this.scan,
      this.writeThreads,
      this.maxTrianglesAdaptive,
    );
    return this.adaptive;
  }

  /** The factors of the last adaptive pass (edge, face), read back. */
  async readFactors(): Promise<{ edge: Uint32Array; face: Uint32Array }> {
    const A = this.ensureAdaptive();
    await this.ready();
    return A.readFactors();
  }

  /** Reads the last encoded output back (after its command buffer was submitted): the CPU Tessellation format. */
  async readTessellation(): Promise<Tessellation> {
    this.checkDevice();
    const stats = this.lastMode === 'adaptive' ? await this.readStats() : null;
    if (stats?.overflow) return { positions: new Float64Array(0), normals: new Float64Array(0), triangles: new Uint32Array(0) };
    const { vertices, triangles } = stats ?? this.lastEncoded;
    await this.ready();
    return this.output.read(vertices, triangles);
  }

  /** The GPU's own totals of the last tessellation pass (vertices, triangles, overflow flag). */
  async readStats(): Promise<{ vertices: number; triangles: number; overflow: boolean }> {
    await this.ready();
    return this.lastMode === 'adaptive' ? this.ensureAdaptive().readStats() : this.uniform.readStats();
  }

  /** The points after the cage (plan points, derived points, ring points; x, y, z each) after the subdivision pass. */
  async readPoints(): Promise<Float32Array> {
    if (!this.cageDirty && this.ringStepsDone >= 0 && this.ringStepsDone < this.ringMaxSteps) {
      // The last pass stopped short of the rings' last blocks (ringStepsFor): complete them.
      const encoder = this.device.createCommandEncoder();
      this.ensureSubdivided(encoder, this.ringMaxSteps);
      this.device.queue.submit([encoder.finish()]);
    }
    await this.ready();
    const chunks = await Promise.all(this.points.buffers.map((b, k) => this.res.read(b, this.points.chunkBytes(k))));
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
      const R = RING_STRIDE * r;
      copy(d.ringPointBase + d.rings[R + 4]!, d.ringPointBase + this.rings.first[r]!, ringPointCount(d.rings[R]!, d.rings[R + 2]!));
    }
    return out;
  }

  /**
   * What GpuDisplacement (displacement.ts) reads after an encode: the plan table, the points,
   * the scanned per-face offsets, the output vertex buffer, and the last encode's mode, K and
   * vertex count. Not for other use.
   * @internal
   */
  displacementInputs(): DisplacementInputs {
    this.checkDevice();
    return {
      planTable: this.planTable,
      points: this.points,
      faceCounts: this.uniform.faceCounts,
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
    return this.output.capacity.vertices;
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
    const passes = [...this.subdivision.buffers(), ...this.uniform.buffers(), ...(this.adaptive?.buffers() ?? [])];
    return [...this.points.buffers, this.planTable, ...passes, ...this.output.all()];
  }
}

/** What GpuSubdivision.displacementInputs returns. @internal */
export interface DisplacementInputs {
  planTable: GPUBuffer;
  points: PointBuffers;
  faceCounts: GPUBuffer;
  vertices: GPUBuffer;
  drawArgs: GPUBuffer;
  mode: 'uniform' | 'adaptive';
  adaptiveDisplaced: boolean;
  segments: number;
  numVertices: number;
}

/** The CSR table of every plan and derived point (StencilRows): the plan's rows, then the descent's. */
function stencilTable(plan: Plan, d: Descent): StencilRows {
  const numBase = plan.numBaseVertices;
  const numDerived = d.pointOffsets.length - 1;
  const nPlanEntries = plan.stencilVertices.length;
  const numRows = d.numPlanPoints + numDerived;
  const offsets = new Uint32Array(numRows + 1);
  offsets.set(plan.stencilOffsets);
  for (let i = 1; i <= numDerived; i++) offsets[d.numPlanPoints + i] = nPlanEntries + d.pointOffsets[i]!;
  const sources = new Uint32Array(Math.max(1, nPlanEntries + d.pointSources.length));
  sources.set(plan.stencilVertices);
  for (let i = 0; i < d.pointSources.length; i++) sources[nPlanEntries + i] = d.pointSources[i]! + numBase; // point ids → buffer index
  // Every row's weights narrowed to float32, and stored once per distinct float32 row.
  const rows = new WeightRows();
  const row: number[] = [];
  const weightOffsets = new Uint32Array(Math.max(1, numRows));
  const { stencilOffsets: planRows, stencilWeightOffsets: weightAt, stencilWeightRows: planWeights } = plan;
  for (let p = 0; p < d.numPlanPoints; p++) {
    row.length = 0;
    for (let k = weightAt[p]!, n = planRows[p + 1]! - planRows[p]!; n > 0; k++, n--) row.push(Math.fround(planWeights[k]!));
    weightOffsets[p] = rows.add(row);
  }
  for (let i = 0; i < numDerived; i++) {
    row.length = 0;
    for (let k = d.pointOffsets[i]!; k < d.pointOffsets[i + 1]!; k++) row.push(Math.fround(d.pointWeights[k]!));
    weightOffsets[d.numPlanPoints + i] = rows.add(row);
  }
  const weights = Float32Array.from(rows.take());
  return { offsets, sources, weightOffsets, weights: weights.length ? weights : new Float32Array(1) };
}
