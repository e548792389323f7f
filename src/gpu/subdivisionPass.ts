/**
 * The subdivision pass: the plan's stencils and the descent's derived points, wave after wave
 * (shaders/subdivide.wgsl, one dispatch per wave), then the ring iteration (shaders/ring.wgsl)
 * in one dispatch per chunk with rings or in a dispatch per block (ringDispatchMode). Reads the
 * cage from the point buffer and writes every point after it.
 */
import type { Descent } from '../plan/descent.js';
import { type GpuResources, WORKGROUP, grid, passDescriptor } from './dispatch.js';
import { RING_PASS, WAVE_ROWS, packStruct } from './layout.js';
import type { PointBuffers, PointView, RingLayout, ringWorkgroups } from './points.js';
import type { StencilRows } from './subdivision.js';
import { ringWgsl, subdivideWgsl } from './shaders/generated.js';

/** Bytes between the per-dispatch uniform slots (minUniformBufferOffsetAlignment's most). */
const UNIFORM_SLOT = 256;

/** One dispatch of the ring iteration: its pipeline and bind group, range, block (ring.wgsl RingPass) and workgroups. */
interface RingDispatch {
  pipeline: GPUComputePipeline;
  bindGroup: GPUBindGroup;
  begin: number;
  end: number;
  step: number;
  stepsBlock: boolean;
  workgroups: number;
}

export class SubdivisionPass {
  /** CSR row offsets / sources / weights of every plan and derived point. */
  private readonly rowOffsets: GPUBuffer;
  private readonly rowSources: GPUBuffer;
  private readonly rowWeightOffsets: GPUBuffer;
  private readonly rowWeights: GPUBuffer;
  /** One 256-byte uniform slot per wave: the row range each subdivision dispatch covers. */
  private readonly waveUniforms: GPUBuffer;
  private readonly waveRanges: { begin: number; end: number }[] = [];
  private readonly subdividePipeline: GPUComputePipeline;
  private readonly waveBindGroups: GPUBindGroup[] = [];
  /** Ring iteration: one 256-byte uniform slot per dispatch (a chunk's): its workgroups and steps. */
  private readonly ringUniforms: GPUBuffer;
  /** Ring iteration: per workgroup, its sector threads and steps (points.ts ringWorkgroups). */
  private readonly ringGroups: GPUBuffer;
  private readonly ringDispatches: RingDispatch[] = [];
  /** The steps the ring uniforms hold now. */
  private ringStepsSet = -1;

  /**
   * `stencils`: the CSR table of the plan's and the descent's points; `workgroups`:
   * ringWorkgroups of the ring layout; `ringDispatch`: ringDispatchMode's choice.
   */
  constructor(
    private readonly res: GpuResources,
    d: Descent,
    numBase: number,
    stencils: StencilRows,
    points: PointBuffers,
    planTable: GPUBuffer,
    rings: RingLayout,
    workgroups: ReturnType<typeof ringWorkgroups>,
    ringDispatch: 'one' | 'per-block',
    maxSteps: number,
  ) {
    const device = res.device;
    this.rowOffsets = res.upload('stencil offsets', stencils.offsets);
    this.rowSources = res.upload('stencil sources', stencils.sources);
    this.rowWeightOffsets = res.upload('stencil weight offsets', stencils.weightOffsets);
    this.rowWeights = res.upload('stencil weight rows', stencils.weights);

    // One uniform slot and bind group per wave: the plan's (one, unless it has shared rows), then the derived points'.
    for (let w = 0; w + 1 < d.planWaveOffsets.length; w++)
      this.waveRanges.push({ begin: d.planWaveOffsets[w]!, end: d.planWaveOffsets[w + 1]! });
    for (let w = 1; w < d.waveOffsets.length; w++) {
      this.waveRanges.push({ begin: d.numPlanPoints + d.waveOffsets[w - 1]!, end: d.numPlanPoints + d.waveOffsets[w]! });
    }
    const UNIFORM = GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST;
    this.waveUniforms = res.createBuffer('wave uniforms', UNIFORM_SLOT * this.waveRanges.length, UNIFORM);
    const waveData = new ArrayBuffer(UNIFORM_SLOT * this.waveRanges.length);
    this.waveRanges.forEach((r, w) => packStruct(WAVE_ROWS, { begin: r.begin, end: r.end, dstBase: numBase }, waveData, UNIFORM_SLOT * w));
    device.queue.writeBuffer(this.waveUniforms, 0, waveData);
    // The stencils read and write only the cage, plan and derived points: when those are all in
    // chunk 0 (every cage whose points are not in the millions), their kernels reach it directly.
    const stencilView: PointView = numBase + d.ringPointBase <= points.chunkPoints ? { pointChunk: 0 } : {};
    const subdivideModule = device.createShaderModule({
      label: 'ccsubdiv subdivide',
      code: [subdivideWgsl, points.wgsl(5, 'read_write', stencilView)].join('\n'),
    });
    this.subdividePipeline = device.createComputePipeline({
      label: 'ccsubdiv subdivide',
      layout: 'auto',
      compute: { module: subdivideModule, entryPoint: 'applyRows' },
    });
    for (let w = 0; w < this.waveRanges.length; w++) {
      this.waveBindGroups.push(
        device.createBindGroup({
          layout: this.subdividePipeline.getBindGroupLayout(0),
          entries: [
            { binding: 0, resource: { buffer: this.waveUniforms, offset: UNIFORM_SLOT * w, size: WAVE_ROWS.size } },
            { binding: 1, resource: { buffer: this.rowOffsets } },
            { binding: 2, resource: { buffer: this.rowSources } },
            { binding: 3, resource: { buffer: this.rowWeightOffsets } },
            { binding: 4, resource: { buffer: this.rowWeights } },
            ...points.entries(5, stencilView),
          ],
        }),
      );
    }

    // Ring iteration (after the waves: a ring's first block may be derived points).
    const W = workgroups;
    // Per workgroup of ringRefine: its threads and steps (ringWorkgroups).
    const STORAGE = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST;
    this.ringGroups = res.createBuffer('ring workgroups', Math.max(16, W.groups.byteLength), STORAGE);
    device.queue.writeBuffer(this.ringGroups, 0, W.groups);
    // 'one': per chunk with rings, its workgroups; 'per-block': per chunk, the copy, each step (the
    // threads of rings with more blocks, a prefix: its run in each chunk is contiguous), the limits.
    const T = rings.threadBegin;
    const passes: { entryPoint: string; chunk: number; begin: number; end: number; step: number }[] = [];
    for (let c = 0; c < points.chunks; c++) {
      if (ringDispatch === 'one') {
        const [begin, end] = [W.groupBegin[c]!, W.groupBegin[c + 1]!];
        if (end > begin) passes.push({ entryPoint: 'ringRefine', chunk: c, begin, end, step: 0 });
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
    this.ringUniforms = res.createBuffer('ring uniforms', UNIFORM_SLOT * Math.max(1, passes.length), UNIFORM);
    // One module per chunk with rings: it reads the ring sources anywhere (pointAt) and its
    // chunk's rings directly (ringPointAt).
    const ringModules = new Map<number, GPUShaderModule>();
    const ringPipelines = new Map<string, GPUComputePipeline>();
    passes.forEach((p, k) => {
      const view: PointView = { ...stencilView, ringChunk: p.chunk };
      let module = ringModules.get(p.chunk);
      if (!module) {
        const code = [ringWgsl, points.wgsl(2, 'read_write', view)].join('\n');
        module = device.createShaderModule({ label: `ccsubdiv ring (chunk ${p.chunk})`, code });
        ringModules.set(p.chunk, module);
      }
      const key = `${p.entryPoint} ${p.chunk}`;
      let pipeline = ringPipelines.get(key);
      if (!pipeline) {
        const compute = { module, entryPoint: p.entryPoint };
        pipeline = device.createComputePipeline({ label: `ccsubdiv ${p.entryPoint}`, layout: 'auto', compute });
        ringPipelines.set(key, pipeline);
      }
      // The copy reads its sources (the stencils' points, any chunk); the steps and limits their own chunk only.
      const copies = p.entryPoint !== 'ringStepPass' && p.entryPoint !== 'ringLimitsPass';
      const bindGroup = device.createBindGroup({
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: { buffer: this.ringUniforms, offset: UNIFORM_SLOT * k, size: RING_PASS.size } },
          { binding: 1, resource: { buffer: planTable } },
          ...points.entries(2, view, copies ? undefined : [p.chunk]),
          ...(p.entryPoint === 'ringRefine' ? [{ binding: 3, resource: { buffer: this.ringGroups } }] : []),
        ],
      });
      const workgroups = p.entryPoint === 'ringRefine' ? p.end - p.begin : Math.ceil((p.end - p.begin) / WORKGROUP);
      const stepsBlock = p.entryPoint === 'ringStepPass';
      this.ringDispatches.push({ pipeline, bindGroup, begin: p.begin, end: p.end, step: p.step, stepsBlock, workgroups });
    });
    this.setRingSteps(maxSteps);
  }

  /** Records the pass: every wave, then the ring iteration stepping each ring's blocks up to `steps`. */
  encode(encoder: GPUCommandEncoder, steps: number, timestampWrites?: GPUComputePassTimestampWrites): void {
    this.setRingSteps(steps);
    const pass = encoder.beginComputePass(passDescriptor('ccsubdiv subdivision', timestampWrites));
    pass.setPipeline(this.subdividePipeline);
    this.waveRanges.forEach((r, w) => {
      if (r.end <= r.begin) return;
      pass.setBindGroup(0, this.waveBindGroups[w]!);
      pass.dispatchWorkgroups(...grid(Math.ceil((r.end - r.begin) / WORKGROUP)));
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

  /** The ring uniforms' step count (written only when it changes). */
  private setRingSteps(steps: number): void {
    if (steps === this.ringStepsSet || this.ringDispatches.length === 0) return;
    const data = new ArrayBuffer(UNIFORM_SLOT * this.ringDispatches.length);
    this.ringDispatches.forEach((r, k) => {
      packStruct(RING_PASS, { begin: r.begin, end: r.end, step: r.step, steps }, data, UNIFORM_SLOT * k);
    });
    this.res.device.queue.writeBuffer(this.ringUniforms, 0, data);
    this.ringStepsSet = steps;
  }

  /** Every buffer the pass made. */
  buffers(): GPUBuffer[] {
    return [
      this.rowOffsets,
      this.rowSources,
      this.rowWeightOffsets,
      this.rowWeights,
      this.waveUniforms,
      this.ringUniforms,
      this.ringGroups,
    ];
  }
}
