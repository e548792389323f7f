/**
 * Displacement on the GPU (issue 9, item 3): after a uniform tessellation of the positions'
 * GpuSubdivision (and a first encode of the UV cage's GpuSubdivision, whose subdivision pass
 * gives the UV plan's points), `encode` moves every output vertex by the map looked up at the
 * limit UVs and replaces its normal by the displaced surface's — the same surface, numbers and
 * layout as DisplacedEvaluator on the CPU (src/eval/displacement.ts), index for index, to
 * float32 precision. Three dispatches in one compute pass:
 *
 * 1. `sampleFaces` (displace.wgsl, positions' plan): the (ptex, u, v) at which the tessellation
 *    evaluated each vertex (its owner face: on UV seams the owner's UV decides, as on the CPU);
 * 2. `sampleMap` (displace-uv.wgsl, UV plan): the map at the UVs of the vertex and of its four
 *    normal-difference neighbours, and the vector frame's UV coefficients;
 * 3. `displaceVertices` (displace.wgsl): P' = P + D in place in the output vertex buffer, and
 *    the normal from central differences of P' (step DisplacedEvaluator.STEP).
 *
 * The map is uploaded once as a storage buffer of float32 (1 or 3 channels). The triangles,
 * UV index stream and draw arguments are untouched, so SurfaceRenderer draws the result as it
 * is.
 *
 * Adaptive (`encodeAdaptive`, the whole adaptive tessellation of the displaced surface): the
 * factors and culling see the map, as adaptiveFactors does on the CPU given a
 * DisplacedEvaluator (tess/factors.ts has the metric and the culling argument):
 *
 * 1. the factor samples (5 per cage edge from its owner face, a 5×5 grid per ptex face; their
 *    (ptex, u, v) depend on the topology only and are uploaded once) go through `sampleMap` and
 *    `displaceSamples`: the displaced point and normal at each, DisplacedEvaluator's numbers,
 *    and the smooth limit point;
 * 2. the mesh's adaptive pass (GpuSubdivision.encodeAdaptive) reads them: its edge and face
 *    factors measure the displaced points on screen, so displaced detail is diced where it
 *    shows (what a graphics engineer expects of a screen-space metric: the surface drawn is the
 *    one measured, and the GPU and CPU factors agree); the frustum test grows each smooth sample
 *    to a ball of radius displacementBound (the map's largest displacement), so no face the
 *    displacement brings into view is culled; back faces use the displaced normals. Its
 *    writer leaves each vertex's (ptex, u, v) in place of the point;
 * 3. `prepareAdaptive` turns the GPU's vertex count into an indirect dispatch, and
 *    `gatherSamples`, `sampleMap`, `displaceVertices` displace every vertex in place, as for
 *    uniform. No readback: the counts stay on the GPU.
 *
 * The displacement's scratch (116 bytes per vertex) holds `maxAdaptiveVertices` vertices
 * (default 2^20, within the device's binding size); the adaptive pass treats it as a second
 * budget (the factors are scaled down to fit, else the draw is empty: readStats().overflow).
 */
import {
  DisplacedEvaluator,
  type DisplacementMap,
  type DisplacementOptions,
  maxDisplacementValue,
  validateDisplacementMap,
} from '../eval/displacement.js';
import { CcError } from '../mesh/errors.js';
import { FACE_GRID, edgeSampleParam } from '../tess/factors.js';
import { Allocations } from './allocations.js';
import { WORKGROUP, grid } from './dispatch.js';
import { DISP_UNIFORM, MAPPED_STRIDE, packStruct } from './layout.js';
import { PointBuffers } from './points.js';
import { displaceUvWgsl, displaceWgsl } from './shaders/generated.js';
import type { AdaptiveTessellationSettings, GpuSubdivision } from './subdivision.js';

/** Default vertex capacity of the adaptive displacement's scratch. */
const DEFAULT_ADAPTIVE_VERTICES = 1 << 20;

export interface GpuDisplacementOptions extends DisplacementOptions {
  /** Most vertices an adaptive tessellation may have to be displaced (default 2^20; its scratch is 116 bytes each). */
  maxAdaptiveVertices?: number;
}

export class GpuDisplacement {
  readonly vector: boolean;
  readonly mid: number;
  private scaleValue: number;
  /** max |value − mid| or the longest vector: the bound before the scale. */
  private readonly maxValue: number;
  private readonly maxAdaptiveVertices: number | undefined;
  // GPU resources (one-line intent each).
  /** The map's texels, float32, rows top to bottom. */
  private readonly mapBuffer: GPUBuffer;
  /** The Disp uniform as the CPU writes it (uniform K and vertex count, or the factor sample count). */
  private readonly uniform: GPUBuffer;
  /** The same with the adaptive output's vertex count copied in on the GPU (after prepareAdaptive). */
  private readonly countedUniform: GPUBuffer;
  /** Per vertex: its (ptex, u, v) (sampleFaces or gatherSamples). */
  private samples: GPUBuffer | null = null;
  /** Per vertex: the map at it and its four difference neighbours, and the frame coefficients (sampleMap). */
  private mapped: GPUBuffer | null = null;
  private capacity = 0;
  /** Adaptive only, made on first use: the factor samples' (ptex, u, v) (static), their mapped values, their displaced surface; the indirect grid. */
  private factor: {
    count: number;
    params: GPUBuffer;
    mapped: GPUBuffer;
    surface: GPUBuffer;
    dispatch: GPUBuffer;
    vertices: number;
  } | null = null;
  /** Every buffer this object makes, in out-of-memory error scopes (allocations.ts). */
  private readonly allocations: Allocations;
  private readonly samplePipeline: GPUComputePipeline;
  private readonly displacePipeline: GPUComputePipeline;
  private readonly mapPipeline: GPUComputePipeline;
  private readonly displaceSamplesPipeline: GPUComputePipeline;
  private readonly preparePipeline: GPUComputePipeline;
  private readonly gatherPipeline: GPUComputePipeline;
  private readonly width: number;
  private readonly height: number;
  private readonly channels: number;

  /**
   * `mesh` tessellates the positions, `uv` is the GpuSubdivision of the UV cage's plan
   * (buildUVPlan; the same cage's vt, so the same ptex faces). The map is uploaded now.
   */
  constructor(
    readonly device: GPUDevice,
    readonly mesh: GpuSubdivision,
    readonly uv: GpuSubdivision,
    map: DisplacementMap,
    opts: GpuDisplacementOptions = {},
  ) {
    this.vector = opts.vector ?? false;
    this.scaleValue = opts.scale ?? 1;
    this.mid = opts.mid ?? 0;
    if (!Number.isFinite(this.mid)) throw new CcError('option', `displacement mid-level must be a finite number, got ${this.mid}`);
    if (!Number.isFinite(this.scaleValue))
      throw new CcError('option', `displacement scale must be a finite number, got ${this.scaleValue}`);
    validateDisplacementMap(map, this.vector);
    this.maxValue = maxDisplacementValue(map, this.vector, this.mid);
    const mav = opts.maxAdaptiveVertices;
    if (mav !== undefined && !(Number.isInteger(mav) && mav >= 1))
      throw new CcError('option', `maxAdaptiveVertices must be a positive integer, got ${mav}`);
    this.maxAdaptiveVertices = mav;
    // The displacement samples both surfaces between grid points: every ring block is read.
    mesh.requireFullRings();
    uv.requireFullRings();
    if (uv.plan.ptexDepth.length !== mesh.plan.ptexDepth.length) {
      throw new CcError(
        'option',
        `the UV plan has ${uv.plan.ptexDepth.length} ptex faces, the mesh's ${mesh.plan.ptexDepth.length}: build it from the same cage (buildUVPlan)`,
      );
    }
    const limit = Math.min(device.limits.maxStorageBufferBindingSize, device.limits.maxBufferSize);
    if (4 * map.data.length > limit)
      throw new CcError(
        'gpu',
        `the displacement map (${map.width}×${map.height}×${map.channels}) needs ${4 * map.data.length} bytes, more than this device allows in one storage binding (${limit})`,
      );
    this.width = map.width;
    this.height = map.height;
    this.channels = map.channels;
    this.allocations = new Allocations(device);
    this.mapBuffer = this.allocations.create({
      label: 'ccsubdiv displacement map',
      size: Math.max(16, 4 * map.data.length),
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST,
    });
    device.queue.writeBuffer(this.mapBuffer, 0, new Float32Array(map.data));
    this.uniform = this.allocations.create({
      label: 'ccsubdiv displacement uniform',
      size: DISP_UNIFORM.size,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    this.countedUniform = this.allocations.create({
      label: 'ccsubdiv displacement uniform (adaptive count)',
      size: DISP_UNIFORM.size,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    const meshModule = device.createShaderModule({
      label: 'ccsubdiv displace',
      code: [displaceWgsl, mesh.displacementInputs().points.wgsl(2, 'read')].join('\n'),
    });
    const uvModule = device.createShaderModule({
      label: 'ccsubdiv displace uv',
      code: [displaceUvWgsl, uv.displacementInputs().points.wgsl(2, 'read')].join('\n'),
    });
    const pipe = (module: GPUShaderModule, entryPoint: string, constants?: Record<string, number>) =>
      device.createComputePipeline({ label: `ccsubdiv ${entryPoint}`, layout: 'auto', compute: { module, entryPoint, constants } });
    this.samplePipeline = pipe(meshModule, 'sampleFaces', { FACE_THREADS: mesh.faceThreads });
    this.displacePipeline = pipe(meshModule, 'displaceVertices');
    this.mapPipeline = pipe(uvModule, 'sampleMap');
    this.displaceSamplesPipeline = pipe(meshModule, 'displaceSamples');
    this.preparePipeline = pipe(meshModule, 'prepareAdaptive');
    this.gatherPipeline = pipe(meshModule, 'gatherSamples');
  }

  /**
   * Resolves once the device has accepted this object's buffers (the map, and the scratch of the
   * encodes so far); throws the `gpu` CcError naming one it refused for lack of memory, as
   * every later encode does.
   */
  async ready(): Promise<void> {
    await this.allocations.settled();
    this.checkMemory();
  }

  private checkMemory(): void {
    this.allocations.check("lower the segments or the map's size");
  }

  /** The largest distance the map moves a point at the current scale (displacementBound). */
  get bound(): number {
    return Math.abs(this.scaleValue) * this.maxValue;
  }

  get scale(): number {
    return this.scaleValue;
  }

  /** A new scale for the next encode (the map stays uploaded). */
  setScale(scale: number): void {
    if (!Number.isFinite(scale)) throw new CcError('option', `displacement scale must be a finite number, got ${scale}`);
    this.scaleValue = scale;
  }

  /**
   * Records the displacement of the mesh's last uniform tessellation (encoded into this or an
   * earlier encoder, and the UV GpuSubdivision encoded at least once since its setCage). Writes
   * its uniform with queue.writeBuffer: submit before encoding again with other settings.
   */
  encode(encoder: GPUCommandEncoder, timestampWrites?: GPUComputePassTimestampWrites): void {
    this.checkMemory();
    const m = this.mesh.displacementInputs();
    const u = this.uv.displacementInputs();
    if (m.mode !== 'uniform')
      throw new CcError(
        'option',
        'GPU displacement of an adaptive tessellation is GpuDisplacement.encodeAdaptive (its factors see the map, its writer leaves the samples to displace), not encode after GpuSubdivision.encodeAdaptive',
      );
    const n = m.numVertices;
    if (m.segments === 0 || n === 0) return;
    // Rings stepped short before this object existed (GpuSubdivision.requireFullRings) completed.
    this.mesh.encodeSubdivisionPass(encoder);
    this.uv.encodeSubdivisionPass(encoder);
    this.ensureCapacity(n);
    this.device.queue.writeBuffer(this.uniform, 0, this.uniformData(m.segments, n));
    const samples = this.samples!;
    const mapped = this.mapped!;
    const pass = encoder.beginComputePass(
      timestampWrites ? { label: 'ccsubdiv displacement', timestampWrites } : { label: 'ccsubdiv displacement' },
    );
    pass.setPipeline(this.samplePipeline);
    pass.setBindGroup(
      0,
      this.bind(this.samplePipeline, [
        [0, this.uniform],
        [1, m.planTable],
        [3, m.faceCounts],
        [5, samples],
      ]),
    );
    pass.dispatchWorkgroups(...grid(this.mesh.base.numFaces));
    const threads = grid(Math.ceil(n / WORKGROUP));
    pass.setPipeline(this.mapPipeline);
    pass.setBindGroup(
      0,
      this.bind(this.mapPipeline, [
        [0, this.uniform],
        [1, u.planTable],
        [2, u.points],
        [3, samples],
        [4, this.mapBuffer],
        [5, mapped],
      ]),
    );
    pass.dispatchWorkgroups(...threads);
    pass.setPipeline(this.displacePipeline);
    pass.setBindGroup(
      0,
      this.bind(this.displacePipeline, [
        [0, this.uniform],
        [1, m.planTable],
        [2, m.points],
        [4, m.vertices],
        [5, samples],
        [6, mapped],
      ]),
    );
    pass.dispatchWorkgroups(...threads);
    pass.end();
  }

  /**
   * Records the adaptive tessellation of the displaced surface (header, "Adaptive"): the mesh's
   * and the UV cage's subdivision passes when their cages changed, the displaced factor
   * samples, the mesh's adaptive pass with factors and culling that see the map, and the
   * displacement of its output in place. Read the result as after GpuSubdivision.encodeAdaptive
   * (readStats, readTessellation, readFactors, or draw the mesh's buffers). Writes uniforms
   * with queue.writeBuffer: submit before encoding again with other settings.
   */
  encodeAdaptive(encoder: GPUCommandEncoder, settings: AdaptiveTessellationSettings): void {
    this.checkMemory();
    const F = this.ensureAdaptive();
    const m = this.mesh.displacementInputs();
    const u = this.uv.displacementInputs();
    this.mesh.encodeSubdivisionPass(encoder, settings.timestampWrites?.subdivision);
    this.uv.encodeSubdivisionPass(encoder);
    // 1. The displaced surface at the factor samples.
    this.device.queue.writeBuffer(this.uniform, 0, this.uniformData(0, F.count));
    this.device.queue.writeBuffer(this.countedUniform, 0, this.uniformData(0, 0));
    const pass = encoder.beginComputePass({ label: 'ccsubdiv displacement factor samples' });
    const groups = grid(Math.ceil(F.count / WORKGROUP));
    pass.setPipeline(this.mapPipeline);
    pass.setBindGroup(
      0,
      this.bind(this.mapPipeline, [
        [0, this.uniform],
        [1, u.planTable],
        [2, u.points],
        [3, F.params],
        [4, this.mapBuffer],
        [5, F.mapped],
      ]),
    );
    pass.dispatchWorkgroups(...groups);
    pass.setPipeline(this.displaceSamplesPipeline);
    pass.setBindGroup(
      0,
      this.bind(this.displaceSamplesPipeline, [
        [0, this.uniform],
        [1, m.planTable],
        [2, m.points],
        [5, F.params],
        [6, F.mapped],
        [7, F.surface],
      ]),
    );
    pass.dispatchWorkgroups(...groups);
    pass.end();
    // 2. The adaptive pass, its factors on the displaced surface, its writer leaving samples.
    const { timestampWrites, ...rest } = settings;
    this.mesh.encodeAdaptive(
      encoder,
      { ...rest, ...(timestampWrites?.tessellation ? { timestampWrites: { tessellation: timestampWrites.tessellation } } : {}) },
      { factorSurface: F.surface, cullRadius: this.bound, maxVertices: F.vertices },
    );
    // 3. The output's vertex count into the indirect grid and the counted uniform, then the vertices displaced in place.
    const out = this.mesh.displacementInputs();
    const samples = this.samples!;
    const mapped = this.mapped!;
    const prep = encoder.beginComputePass({ label: 'ccsubdiv displacement count' });
    prep.setPipeline(this.preparePipeline);
    prep.setBindGroup(
      0,
      this.bind(this.preparePipeline, [
        [8, out.drawArgs],
        [9, F.dispatch],
      ]),
    );
    prep.dispatchWorkgroups(1);
    prep.end();
    encoder.copyBufferToBuffer(F.dispatch, 12, this.countedUniform, 4, 4);
    const dp = encoder.beginComputePass({ label: 'ccsubdiv displacement' });
    dp.setPipeline(this.gatherPipeline);
    dp.setBindGroup(
      0,
      this.bind(this.gatherPipeline, [
        [0, this.countedUniform],
        [4, out.vertices],
        [5, samples],
      ]),
    );
    dp.dispatchWorkgroupsIndirect(F.dispatch, 0);
    dp.setPipeline(this.mapPipeline);
    dp.setBindGroup(
      0,
      this.bind(this.mapPipeline, [
        [0, this.countedUniform],
        [1, u.planTable],
        [2, u.points],
        [3, samples],
        [4, this.mapBuffer],
        [5, mapped],
      ]),
    );
    dp.dispatchWorkgroupsIndirect(F.dispatch, 0);
    dp.setPipeline(this.displacePipeline);
    dp.setBindGroup(
      0,
      this.bind(this.displacePipeline, [
        [0, this.countedUniform],
        [1, out.planTable],
        [2, out.points],
        [4, out.vertices],
        [5, samples],
        [6, mapped],
      ]),
    );
    dp.dispatchWorkgroupsIndirect(F.dispatch, 0);
    dp.end();
  }

  /** The Disp uniform's bytes for K segments (0: adaptive) and n samples. */
  private uniformData(segments: number, n: number): ArrayBuffer {
    const data = new ArrayBuffer(DISP_UNIFORM.size);
    packStruct(
      DISP_UNIFORM,
      {
        segments,
        numVertices: n,
        vector: this.vector ? 1 : 0,
        scale: this.scaleValue,
        step: DisplacedEvaluator.STEP,
        width: this.width,
        height: this.height,
        channels: this.channels,
        mid: this.mid,
        cornerStep: DisplacedEvaluator.CORNER_STEP,
      },
      data,
    );
    return data;
  }

  /** A bind group of (binding, buffer) pairs; the points (one binding or several) as PointBuffers. */
  private bind(pipeline: GPUComputePipeline, entries: [number, GPUBuffer | PointBuffers][]): GPUBindGroup {
    return this.device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: entries.flatMap(([binding, buffer]) =>
        buffer instanceof PointBuffers ? buffer.entries(binding) : [{ binding, resource: { buffer } }],
      ),
    });
  }

  /**
   * The adaptive path's buffers, made once: the factor samples' (ptex, u, v) in adaptive.wgsl's
   * slot order (5 per edge from its owner face, edgeSampleParam; a 5×5 grid per ptex face), the
   * per-sample scratch, and the vertex scratch for maxAdaptiveVertices.
   */
  private ensureAdaptive(): NonNullable<GpuDisplacement['factor']> {
    if (this.factor) return this.factor;
    const { plan, base, layout } = this.mesh;
    const G = FACE_GRID;
    const nE = base.numEdges;
    const nP = plan.ptexDepth.length;
    const count = 5 * nE + G * G * nP;
    const params = new Uint32Array(4 * count);
    const f32 = new Float32Array(params.buffer);
    const put = (slot: number, p: number, u: number, v: number) => {
      params[4 * slot] = p;
      f32[4 * slot + 1] = u;
      f32[4 * slot + 2] = v;
    };
    for (let e = 0; e < nE; e++) {
      const f = layout.edgeOwner[e]!;
      if (f < 0) continue; // unused: (0, 0, 0), never read
      const o = base.faceOffsets[f]!;
      let k = 0;
      while (base.faceEdges[o + k] !== e) k++;
      for (let i = 0; i < 5; i++) put(5 * e + i, ...edgeSampleParam(plan, base, f, k, i / 4));
    }
    for (let p = 0; p < nP; p++)
      for (let j = 0; j < G; j++) for (let i = 0; i < G; i++) put(5 * nE + G * G * p + G * j + i, p, i / (G - 1), j / (G - 1));
    const limit = Math.min(this.device.limits.maxStorageBufferBindingSize, this.device.limits.maxBufferSize);
    if (4 * MAPPED_STRIDE * count > limit)
      throw new CcError(
        'gpu',
        `the adaptive displacement's ${count} factor samples need ${4 * MAPPED_STRIDE * count} bytes of scratch, more than this device allows in one storage binding (${limit})`,
      );
    const vertices = Math.max(
      1,
      Math.min(
        this.maxAdaptiveVertices ?? DEFAULT_ADAPTIVE_VERTICES,
        this.mesh.adaptiveVertexCapacity(),
        Math.floor(limit / (4 * MAPPED_STRIDE)),
      ),
    );
    this.ensureCapacity(vertices);
    const STORAGE = GPUBufferUsage.STORAGE;
    const make = (label: string, size: number, usage: GPUBufferUsageFlags) =>
      this.allocations.create({ label: `ccsubdiv ${label}`, size: Math.max(16, size), usage });
    const paramBuffer = make('displacement factor samples', params.byteLength, STORAGE | GPUBufferUsage.COPY_DST);
    this.device.queue.writeBuffer(paramBuffer, 0, params);
    this.factor = {
      count,
      params: paramBuffer,
      mapped: make('displacement factor mapped', 4 * MAPPED_STRIDE * count, STORAGE),
      surface: make('displacement factor surface', 48 * count, STORAGE),
      dispatch: make('displacement indirect grid', 16, STORAGE | GPUBufferUsage.INDIRECT | GPUBufferUsage.COPY_SRC),
      vertices,
    };
    return this.factor;
  }

  private ensureCapacity(n: number): void {
    if (n <= this.capacity) return;
    const limit = Math.min(this.device.limits.maxStorageBufferBindingSize, this.device.limits.maxBufferSize);
    if (4 * MAPPED_STRIDE * n > limit)
      throw new CcError(
        'gpu',
        `GPU displacement of ${n} vertices needs ${4 * MAPPED_STRIDE * n} bytes of scratch, more than this device allows in one storage binding (${limit}): lower the segments`,
      );
    this.samples?.destroy();
    this.mapped?.destroy();
    this.samples = this.allocations.create({ label: 'ccsubdiv displacement samples', size: 16 * n, usage: GPUBufferUsage.STORAGE });
    this.mapped = this.allocations.create({
      label: 'ccsubdiv displacement mapped',
      size: 4 * MAPPED_STRIDE * n,
      usage: GPUBufferUsage.STORAGE,
    });
    this.capacity = n;
  }

  destroy(): void {
    this.mapBuffer.destroy();
    this.uniform.destroy();
    this.countedUniform.destroy();
    for (const b of [this.factor?.params, this.factor?.mapped, this.factor?.surface, this.factor?.dispatch]) b?.destroy();
    this.samples?.destroy();
    this.mapped?.destroy();
  }
}
