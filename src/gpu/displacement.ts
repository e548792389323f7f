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
 * is. Uniform tessellation only (adaptive output keeps no per-vertex sample to look up).
 */
import { DisplacedEvaluator, type DisplacementMap, type DisplacementOptions, validateDisplacementMap } from '../eval/displacement.js';
import { CcError } from '../mesh/errors.js';
import { displaceCommonWgsl, displaceUvWgsl, displaceWgsl, evaluateWgsl, tessCommonWgsl } from './shaders/generated.js';
import type { GpuSubdivision } from './subdivision.js';

const WORKGROUP = 64;
const MAX_GROUPS_X = 65535;
/** Floats per vertex of the mapped buffer (5 samples × (3 map values, 2 frame coefficients)). */
const MAPPED_STRIDE = 25;

function grid(groups: number): [number, number] {
  const x = Math.max(1, Math.min(groups, MAX_GROUPS_X));
  return [x, Math.max(1, Math.ceil(groups / x))];
}

export class GpuDisplacement {
  readonly vector: boolean;
  readonly mid: number;
  private scaleValue: number;
  private readonly mapBuffer: GPUBuffer;
  private readonly uniform: GPUBuffer;
  private samples: GPUBuffer | null = null;
  private mapped: GPUBuffer | null = null;
  private capacity = 0;
  private readonly samplePipeline: GPUComputePipeline;
  private readonly displacePipeline: GPUComputePipeline;
  private readonly mapPipeline: GPUComputePipeline;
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
    opts: DisplacementOptions = {},
  ) {
    this.vector = opts.vector ?? false;
    this.scaleValue = opts.scale ?? 1;
    this.mid = opts.mid ?? 0;
    if (!Number.isFinite(this.mid)) throw new CcError('option', `displacement mid-level must be a finite number, got ${this.mid}`);
    if (!Number.isFinite(this.scaleValue)) throw new CcError('option', `displacement scale must be a finite number, got ${this.scaleValue}`);
    validateDisplacementMap(map, this.vector);
    if (uv.plan.ptexDepth.length !== mesh.plan.ptexDepth.length) {
      throw new CcError('option', `the UV plan has ${uv.plan.ptexDepth.length} ptex faces, the mesh's ${mesh.plan.ptexDepth.length}: build it from the same cage (buildUVPlan)`);
    }
    const limit = Math.min(device.limits.maxStorageBufferBindingSize, device.limits.maxBufferSize);
    if (4 * map.data.length > limit) throw new CcError('gpu', `the displacement map (${map.width}×${map.height}×${map.channels}) needs ${4 * map.data.length} bytes, more than this device allows in one storage binding (${limit})`);
    this.width = map.width;
    this.height = map.height;
    this.channels = map.channels;
    this.mapBuffer = device.createBuffer({ label: 'ccsubdiv displacement map', size: Math.max(16, 4 * map.data.length), usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(this.mapBuffer, 0, new Float32Array(map.data));
    this.uniform = device.createBuffer({ label: 'ccsubdiv displacement uniform', size: 48, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    const meshModule = device.createShaderModule({ label: 'ccsubdiv displace', code: [evaluateWgsl, tessCommonWgsl, displaceCommonWgsl, displaceWgsl].join('\n') });
    const uvModule = device.createShaderModule({ label: 'ccsubdiv displace uv', code: [evaluateWgsl, displaceCommonWgsl, displaceUvWgsl].join('\n') });
    const pipe = (module: GPUShaderModule, entryPoint: string) => device.createComputePipeline({ label: `ccsubdiv ${entryPoint}`, layout: 'auto', compute: { module, entryPoint } });
    this.samplePipeline = pipe(meshModule, 'sampleFaces');
    this.displacePipeline = pipe(meshModule, 'displaceVertices');
    this.mapPipeline = pipe(uvModule, 'sampleMap');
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
    const m = this.mesh.displacementInputs();
    const u = this.uv.displacementInputs();
    if (m.mode !== 'uniform') throw new CcError('option', 'GPU displacement follows a uniform tessellation (encode), not an adaptive one');
    const n = m.numVertices;
    if (m.segments === 0 || n === 0) return;
    this.ensureCapacity(n);
    const data = new ArrayBuffer(48);
    const w = new Uint32Array(data);
    const f = new Float32Array(data);
    w.set([m.segments, n, this.vector ? 1 : 0, 0]);
    f[4] = this.scaleValue;
    f[5] = DisplacedEvaluator.STEP;
    w.set([this.width, this.height, this.channels], 6);
    f[9] = this.mid;
    f[10] = DisplacedEvaluator.CORNER_STEP;
    this.device.queue.writeBuffer(this.uniform, 0, data);
    const bind = (pipeline: GPUComputePipeline, entries: [number, GPUBuffer][]) =>
      this.device.createBindGroup({ layout: pipeline.getBindGroupLayout(0), entries: entries.map(([binding, buffer]) => ({ binding, resource: { buffer } })) });
    const samples = this.samples!;
    const mapped = this.mapped!;
    const pass = encoder.beginComputePass(timestampWrites ? { label: 'ccsubdiv displacement', timestampWrites } : { label: 'ccsubdiv displacement' });
    pass.setPipeline(this.samplePipeline);
    pass.setBindGroup(0, bind(this.samplePipeline, [[0, this.uniform], [1, m.planTable], [3, m.faceCounts], [5, samples]]));
    pass.dispatchWorkgroups(...grid(this.mesh.base.numFaces));
    const threads = grid(Math.ceil(n / WORKGROUP));
    pass.setPipeline(this.mapPipeline);
    pass.setBindGroup(0, bind(this.mapPipeline, [[0, this.uniform], [1, u.planTable], [2, u.points], [3, samples], [4, this.mapBuffer], [5, mapped]]));
    pass.dispatchWorkgroups(...threads);
    pass.setPipeline(this.displacePipeline);
    pass.setBindGroup(0, bind(this.displacePipeline, [[0, this.uniform], [1, m.planTable], [2, m.points], [4, m.vertices], [5, samples], [6, mapped]]));
    pass.dispatchWorkgroups(...threads);
    pass.end();
  }

  private ensureCapacity(n: number): void {
    if (n <= this.capacity) return;
    const limit = Math.min(this.device.limits.maxStorageBufferBindingSize, this.device.limits.maxBufferSize);
    if (4 * MAPPED_STRIDE * n > limit) throw new CcError('gpu', `GPU displacement of ${n} vertices needs ${4 * MAPPED_STRIDE * n} bytes of scratch, more than this device allows in one storage binding (${limit}): lower the segments`);
    this.samples?.destroy();
    this.mapped?.destroy();
    this.samples = this.device.createBuffer({ label: 'ccsubdiv displacement samples', size: 16 * n, usage: GPUBufferUsage.STORAGE });
    this.mapped = this.device.createBuffer({ label: 'ccsubdiv displacement mapped', size: 4 * MAPPED_STRIDE * n, usage: GPUBufferUsage.STORAGE });
    this.capacity = n;
  }

  destroy(): void {
    this.mapBuffer.destroy();
    this.uniform.destroy();
    this.samples?.destroy();
    this.mapped?.destroy();
  }
}
