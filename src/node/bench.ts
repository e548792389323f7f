/// <reference types="@webgpu/types" />
/**
 * `ccsubdiv bench`: the article's performance table — output triangles, subdivision-pass and
 * tessellation-pass GPU times, their sum and triangles per ms — for a set of models, measured as
 * the median of N frames after warm-up with timestamp queries (wall clock to
 * `onSubmittedWorkDone` where the device has no timestamps, labelled `wall`), next to the
 * same-device write limit (a trivial kernel writing as many bytes as the tessellation output,
 * and a buffer copy of that size) and, where they run, the CPU peers: OpenSubdiv's Far uniform
 * refinement and PatchTable limit evaluation (bench/osd_bench.cpp, all cores) and this
 * project's CPU evaluator (tess/uniform.ts). Node-only (it spawns the OpenSubdiv binary).
 */
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { cpus, loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { performance } from 'node:perf_hooks';
import type { Cage } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type Plan, FaceKind } from '../plan/plan.js';
import { LimitEvaluator } from '../eval/limit.js';
import { DescentEvaluator } from '../eval/descentEval.js';
import { domainTriangles, matchingFixedK, screenError } from '../tess/error.js';
import { CpuThreads } from './cpuThreads.js';
import { tessellateUniform } from '../tess/uniform.js';
import type { GpuSubdivision } from '../gpu/subdivision.js';
import { GpuSurface, planSurface } from '../gpu/gpuSurface.js';

export type TimingKind = 'timestamp' | 'wall';
export type BenchMode = 'fixed' | 'adaptive';

/** One row of the performance table (the `--json` results). */
export interface BenchResult {
  mesh: string;
  mode: BenchMode;
  /** true: the subdivision pass runs every frame (a deforming cage); false: once, then tessellation only. */
  animated: boolean;
  /** K per quad ptex face (fixed mode), or null (adaptive). */
  segments: number | null;
  /** Adaptive target error in pixels and the view size, or null (fixed). */
  errorPx: number | null;
  view: string | null;
  outputTris: number;
  outputVertices: number;
  /**
   * Bytes the tessellation pass writes: 24 per vertex (position, normal), 12 per triangle (3
   * indices) in fixed mode (the info word only when asked for, which the bench does not), 16 in
   * adaptive mode (whose writer always writes it).
   */
  outputBytes: number;
  /** tessellationMs per output vertex, in ns. */
  nsPerVertex: number;
  /** Median GPU time of the subdivision pass per frame (0 when not animated: it ran once). */
  subdivisionMs: number;
  tessellationMs: number;
  /** outputTris / (subdivisionMs + tessellationMs). */
  triPerMs: number;
  /** Our tessellation's bytes/ms over the faster same-device limit's (see LimitResult.chosen). */
  limitFraction: number | null;
  timing: TimingKind;
  frames: number;
}

/**
 * Adaptive against fixed at the same accuracy (`--mode both`): the smallest K whose largest
 * on-screen error (src/tess/error.ts, on the adaptive view) is at most the adaptive output's,
 * and both frames timed in the same run.
 */
export interface MatchResult {
  mesh: string;
  animated: boolean;
  errorPx: number;
  view: string;
  adaptiveTris: number;
  adaptiveMaxPx: number;
  /** The smallest K at least as accurate (null: none up to 64). */
  segments: number | null;
  fixedTris: number;
  fixedMaxPx: number;
  /** Frame times (subdivision + tessellation), ms. */
  adaptiveMs: number;
  fixedMs: number;
  /** adaptiveMs / fixedMs. */
  ratio: number;
}

/** The same-device write limit for one model's output size. */
export interface LimitResult {
  mesh: string;
  bytes: number;
  /** The faster of two kernels writing `bytes` (256 threads per workgroup; one vec4<u32> per thread, or 16 in a grid-stride loop). */
  writeMs: number;
  writeKernel: string;
  /** copyBufferToBuffer of `bytes`. */
  copyMs: number;
  /** Which of the two is the limit (the faster). */
  chosen: 'write' | 'copy';
  limitBytesPerMs: number;
  timing: TimingKind;
}

/** A CPU peer at the same output size, on this machine. */
export interface PeerResult {
  mesh: string;
  peer: 'osd-far-uniform' | 'osd-patch-evaluate' | 'ccsubdiv-cpu' | 'ccsubdiv-fast-cpu';
  /** What it computed, in words. */
  what: string;
  threads: number;
  /** Triangles (Far: 2 per refined quad; evaluation: our output triangles for the same number of points). */
  tris: number;
  points: number;
  /** Median per-frame ms (Far: primvar interpolation; evaluation: stencils + points; ours: evaluator + tessellation). */
  ms: number;
  /** One-time setup ms (topology refinement, patch table, plan), not in `ms`. */
  setupMs: number;
  triPerMs: number;
  /** Our GPU triPerMs (fixed, animated) over this peer's, same run. */
  oursOverPeer: number | null;
}

export interface BenchReport {
  device: string;
  /** Whether the adapter is SwiftShader (CPU emulation): its times say nothing about GPU speed. */
  swiftshader: boolean;
  date: string;
  commit: string;
  cpu: string;
  /** The 1-minute load average of this machine at the start and the end of the run (other jobs skew emulated-GPU and CPU times). */
  load: [number, number];
  frames: number;
  warmup: number;
  results: BenchResult[];
  /** `--mode both`: adaptive against the fixed K at the same accuracy. */
  matches: MatchResult[];
  limits: LimitResult[];
  peers: PeerResult[];
  /** Peers that did not run, and why. */
  skipped: string[];
}

export interface BenchModel {
  name: string;
  cage: Cage;
}

export interface BenchOptions {
  adapterName: string;
  /** Measured frames per case (median), after `warmup` frames. */
  frames?: number;
  warmup?: number;
  /** Fixed mode: K, or the output triangles to aim at (per model, or one for all). */
  segments?: number;
  targetTris?: number | Record<string, number>;
  modes?: BenchMode[];
  animated?: boolean[];
  /** Adaptive mode: error in px and the view. */
  errorPx?: number;
  width?: number;
  height?: number;
  limit?: boolean;
  /** Path of build/osd_bench (OpenSubdiv peer), when it exists. */
  osdBench?: string;
  cpuPeer?: boolean;
  /** Time by the wall clock even where the device has timestamp queries (tests the fallback). */
  wall?: boolean;
  commit?: string;
  /** Progress lines (stderr in the CLI). */
  log?: (line: string) => void;
}

/** The article's output sizes (its Performance table, RTX 3070). */
export const ARTICLE_TRIS: Record<string, number> = { suzanne: 15.9e6, bigguy: 11.9e6, monsterfrog: 10.6e6, imrod: 14.2e6 };
/** Output size on SwiftShader (CPU emulation, about a thousand triangles per ms on 2 cores): frames of a quarter to half a second, a model in well under a minute with its peers. */
export const SWIFTSHADER_TRIS = 300_000;

const VERTEX_BYTES = 24;
/** 3 indices a triangle, either mode (triangleInfo is not asked for). */
const TRIANGLE_BYTES = { fixed: 12, adaptive: 12 } as const;

export function isSwiftShader(adapterName: string): boolean {
  return /swiftshader/i.test(adapterName);
}

function median(xs: number[]): number {
  if (!xs.length) return NaN;
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m]! : (s[m - 1]! + s[m]!) / 2;
}

/**
 * GPU times of up to `pairs` passes per submission: timestamp queries when the device has them,
 * else the wall clock from submit to onSubmittedWorkDone.
 */
/** Times passes with timestamp queries (wall clock to onSubmittedWorkDone where the device has none). */
export class PassTimer {
  readonly kind: TimingKind;
  private readonly querySet?: GPUQuerySet;
  private readonly resolve?: GPUBuffer;
  private readonly readback: GPUBuffer[] = [];

  constructor(
    private readonly device: GPUDevice,
    private readonly pairs = 4,
    forceWall = false,
  ) {
    this.kind = device.features.has('timestamp-query') && !forceWall ? 'timestamp' : 'wall';
    if (this.kind === 'timestamp') {
      this.querySet = device.createQuerySet({ type: 'timestamp', count: 2 * pairs });
      this.resolve = device.createBuffer({
        size: 16 * pairs,
        usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST,
      });
    }
  }

  /** Timestamp writes of pass `i` (undefined on a device without timestamps). */
  writes(i: number): GPUComputePassTimestampWrites | undefined {
    if (!this.querySet) return undefined;
    return { querySet: this.querySet, beginningOfPassWriteIndex: 2 * i, endOfPassWriteIndex: 2 * i + 1 };
  }

  /** The start (i, 'begin') or end of a time span across several passes. */
  mark(i: number, at: 'begin' | 'end'): GPUComputePassTimestampWrites | undefined {
    if (!this.querySet) return undefined;
    return at === 'begin'
      ? { querySet: this.querySet, beginningOfPassWriteIndex: 2 * i }
      : { querySet: this.querySet, endOfPassWriteIndex: 2 * i + 1 };
  }

  /** Submits `enc`; returns each pair's ms (timestamps; 0 for pairs not written) and the wall-clock ms. */
  async submit(enc: GPUCommandEncoder): Promise<{ pass: number[]; wallMs: number }> {
    let staging: GPUBuffer | undefined;
    if (this.querySet && this.resolve) {
      enc.resolveQuerySet(this.querySet, 0, 2 * this.pairs, this.resolve, 0);
      staging =
        this.readback.pop() ??
        this.device.createBuffer({ size: 16 * this.pairs, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
      enc.copyBufferToBuffer(this.resolve, 0, staging, 0, 16 * this.pairs);
    }
    const t0 = performance.now();
    this.device.queue.submit([enc.finish()]);
    await this.device.queue.onSubmittedWorkDone();
    const wallMs = performance.now() - t0;
    const pass: number[] = [];
    if (staging) {
      await staging.mapAsync(GPUMapMode.READ);
      const t = new BigUint64Array(staging.getMappedRange().slice(0));
      staging.unmap();
      this.readback.push(staging);
      for (let i = 0; i < this.pairs; i++)
        pass.push(t[2 * i + 1]! > t[2 * i]! && t[2 * i]! > 0n ? Number(t[2 * i + 1]! - t[2 * i]!) / 1e6 : 0);
    }
    // Clear the queries so an unwritten pair reads 0 next time.
    if (this.querySet && this.resolve) {
      const clear = this.device.createCommandEncoder();
      clear.clearBuffer(this.resolve);
      this.device.queue.submit([clear.finish()]);
    }
    return { pass, wallMs };
  }

  destroy(): void {
    this.querySet?.destroy();
    this.resolve?.destroy();
    for (const b of this.readback) b.destroy();
  }
}

const WRITE_WGSL = /* wgsl */ `
struct Params { count: u32, rowThreads: u32, pad0: u32, pad1: u32 };
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> out: array<vec4u>;
@compute @workgroup_size(256)
fn fill(@builtin(global_invocation_id) id: vec3u) {
  let i = id.x + id.y * params.rowThreads;
  if (i < params.count) { out[i] = vec4u(i, i ^ 0x9e3779b9u, i + 1u, i + 2u); }
}
// 16 per thread, consecutive threads on consecutive words (dispatched with 1/16 of the threads).
@compute @workgroup_size(256)
fn fillLoop(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let threads = groups.x * groups.y * 256u;
  for (var i = id.x + id.y * groups.x * 256u; i < params.count; i += threads) {
    out[i] = vec4u(i, i ^ 0x9e3779b9u, i + 1u, i + 2u);
  }
}`;

/** The same-device limit for `bytes` of output: a trivial write kernel and a buffer copy, medians of `frames`. */
export async function measureLimit(
  device: GPUDevice,
  mesh: string,
  bytes: number,
  frames: number,
  warmup: number,
  wall = false,
): Promise<LimitResult> {
  const maxBinding = Math.min(device.limits.maxStorageBufferBindingSize, device.limits.maxBufferSize);
  const size = Math.min(Math.ceil(bytes / 16) * 16, Math.floor(maxBinding / 16) * 16);
  const timer = new PassTimer(device, 3, wall);
  const dst = device.createBuffer({
    label: 'bench write limit',
    size,
    usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST | GPUBufferUsage.COPY_SRC,
  });
  const src = device.createBuffer({ label: 'bench copy source', size, usage: GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST });
  const uniform = device.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
  const count = size / 16;
  const groups = Math.ceil(count / 256);
  const gx = Math.min(groups, device.limits.maxComputeWorkgroupsPerDimension);
  device.queue.writeBuffer(uniform, 0, Uint32Array.of(count, gx * 256, 0, 0));
  const module = device.createShaderModule({ label: 'bench write limit', code: WRITE_WGSL });
  const kernels = (['fill', 'fillLoop'] as const).map((entryPoint) => {
    const pipeline = device.createComputePipeline({ label: `bench ${entryPoint}`, layout: 'auto', compute: { module, entryPoint } });
    const bindGroup = device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: { buffer: uniform } },
        { binding: 1, resource: { buffer: dst } },
      ],
    });
    const g = entryPoint === 'fill' ? groups : Math.ceil(groups / 16);
    const x = Math.min(g, device.limits.maxComputeWorkgroupsPerDimension);
    return { pipeline, bindGroup, x, y: Math.ceil(g / x) };
  });
  const write: number[][] = [[], []];
  const copy: number[] = [];
  for (let f = 0; f < warmup + frames; f++) {
    for (let k = 0; k < 2; k++) {
      const enc = device.createCommandEncoder();
      const pass = enc.beginComputePass(timer.kind === 'timestamp' ? { timestampWrites: timer.writes(k)! } : {});
      pass.setPipeline(kernels[k]!.pipeline);
      pass.setBindGroup(0, kernels[k]!.bindGroup);
      pass.dispatchWorkgroups(kernels[k]!.x, kernels[k]!.y);
      pass.end();
      const w = await timer.submit(enc);
      if (f >= warmup) write[k]!.push(timer.kind === 'timestamp' ? w.pass[k]! : w.wallMs);
    }
    const enc = device.createCommandEncoder();
    // The copy is not a pass: two empty passes around it carry its timestamps.
    if (timer.kind === 'timestamp') enc.beginComputePass({ timestampWrites: timer.mark(2, 'begin')! }).end();
    enc.copyBufferToBuffer(src, 0, dst, 0, size);
    if (timer.kind === 'timestamp') enc.beginComputePass({ timestampWrites: timer.mark(2, 'end')! }).end();
    const c = await timer.submit(enc);
    if (f >= warmup) copy.push(timer.kind === 'timestamp' ? c.pass[2]! : c.wallMs);
  }
  timer.destroy();
  for (const b of [dst, src, uniform]) b.destroy();
  const w0 = median(write[0]!);
  const w1 = median(write[1]!);
  const writeMs = Math.min(w0, w1);
  const copyMs = median(copy);
  const chosen = writeMs <= copyMs ? 'write' : 'copy';
  return {
    mesh,
    bytes: size,
    writeMs,
    writeKernel: w0 <= w1 ? 'one vec4<u32> per thread' : '16 vec4<u32> per thread',
    copyMs,
    chosen,
    limitBytesPerMs: size / Math.min(writeMs, copyMs),
    timing: timer.kind,
  };
}

/** Fixed K whose output is nearest `target` triangles (even when the cage has non-quads), within the device's budget. */
export function segmentsForTris(gpu: GpuSubdivision, plan: Plan, target: number): number {
  const step = plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon) ? 2 : 1;
  let best = step;
  for (let K = step; K <= 1024; K += step) {
    if (gpu.fittingSegments(K) !== K) break;
    if (Math.abs(gpu.outputSize(K).triangles - target) < Math.abs(gpu.outputSize(best).triangles - target)) best = K;
    if (gpu.outputSize(K).triangles > target) break;
  }
  return best;
}

/** A small deformation of the cage for animated frames (the subdivision pass's input changes every frame). */
function wobble(positions: Float64Array, frame: number, out: Float64Array): Float64Array {
  const a = 0.002 * Math.sin(frame);
  for (let i = 0; i < positions.length; i += 3) {
    const s = 1 + a * Math.sin(positions[i + 1]! * 3);
    out[i] = positions[i]! * s;
    out[i + 1] = positions[i + 1]!;
    out[i + 2] = positions[i + 2]! * s;
  }
  return out;
}

interface Prepared {
  name: string;
  cage: Cage;
  plan: Plan;
  surface: GpuSurface;
  /** Plan + descent + GPU upload, and the plan alone (the CPU evaluator's setup). */
  setupMs: number;
  planMs: number;
}

/** Times one case (mode × animated) of a prepared model. */
async function timeCase(
  device: GPUDevice,
  m: Prepared,
  timer: PassTimer,
  encodeFrame: (
    enc: GPUCommandEncoder,
    tw: { subdivision?: GPUComputePassTimestampWrites; tessellation?: GPUComputePassTimestampWrites },
  ) => void,
  animated: boolean,
  frames: number,
  warmup: number,
): Promise<{ sub: number[]; tess: number[]; wall: number[] }> {
  const sub: number[] = [];
  const tess: number[] = [];
  const wall: number[] = [];
  const moved = new Float64Array(m.cage.positions.length);
  // Static: the subdivision pass once, before the measured frames.
  m.surface.setCage(m.cage.positions);
  if (!animated) {
    const enc = device.createCommandEncoder();
    encodeFrame(enc, {});
    await timer.submit(enc);
  }
  for (let f = 0; f < warmup + frames; f++) {
    if (animated) m.surface.setCage(wobble(m.cage.positions, f, moved));
    const enc = device.createCommandEncoder();
    encodeFrame(enc, { subdivision: timer.writes(0), tessellation: timer.writes(1) });
    const r = await timer.submit(enc);
    if (f < warmup) continue;
    wall.push(r.wallMs);
    if (timer.kind === 'timestamp') {
      sub.push(r.pass[0]!);
      tess.push(r.pass[1]!);
    }
  }
  return { sub, tess, wall };
}

function row(
  m: Prepared,
  mode: BenchMode,
  animated: boolean,
  size: { vertices: number; triangles: number },
  times: { sub: number[]; tess: number[]; wall: number[] },
  staticWall: number | null,
  timing: TimingKind,
  extra: { segments: number | null; errorPx: number | null; view: string | null },
): BenchResult {
  let subdivisionMs: number;
  let tessellationMs: number;
  if (timing === 'timestamp') {
    subdivisionMs = animated ? median(times.sub) : 0;
    tessellationMs = median(times.tess);
  } else {
    // Wall clock: the static frames are the tessellation pass alone; animated − static is the subdivision pass.
    const w = median(times.wall);
    tessellationMs = animated && staticWall !== null ? staticWall : w;
    subdivisionMs = animated && staticWall !== null ? Math.max(0, w - staticWall) : 0;
  }
  const outputBytes = VERTEX_BYTES * size.vertices + TRIANGLE_BYTES[mode] * size.triangles;
  return {
    mesh: m.name,
    mode,
    animated,
    ...extra,
    outputTris: size.triangles,
    outputVertices: size.vertices,
    outputBytes,
    subdivisionMs,
    tessellationMs,
    nsPerVertex: (1e6 * tessellationMs) / size.vertices,
    triPerMs: size.triangles / (subdivisionMs + tessellationMs),
    limitFraction: null,
    timing,
    frames: times.wall.length,
  };
}

/** The topology as bench/osd_bench.cpp reads it (plain text). */
export function osdTopologyText(cage: Cage): string {
  const nv = cage.positions.length / 3;
  const nf = cage.faceOffsets.length - 1;
  const out: string[] = [`${nv} ${nf}`];
  for (let v = 0; v < nv; v++) out.push(`${cage.positions[3 * v]} ${cage.positions[3 * v + 1]} ${cage.positions[3 * v + 2]}`);
  for (let f = 0; f < nf; f++)
    out.push(
      [cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!, ...cage.faceVertices.subarray(cage.faceOffsets[f]!, cage.faceOffsets[f + 1]!)].join(
        ' ',
      ),
    );
  out.push(String(cage.creaseSharpness.length));
  for (let i = 0; i < cage.creaseSharpness.length; i++)
    out.push(`${cage.creaseVertices[2 * i]} ${cage.creaseVertices[2 * i + 1]} ${cage.creaseSharpness[i]}`);
  out.push(String(cage.cornerSharpness.length));
  for (let i = 0; i < cage.cornerSharpness.length; i++) out.push(`${cage.cornerVertices[i]} ${cage.cornerSharpness[i]}`);
  out.push(String(cage.holes.length));
  if (cage.holes.length) out.push(Array.from(cage.holes).join(' '));
  out.push(`${cage.options.boundary} ${cage.options.creasing} ${cage.options.triangles}`);
  return `${out.join('\n')}\n`;
}

function runOsd(bin: string, args: string[]): Record<string, number> {
  const r = spawnSync(bin, args, { encoding: 'utf8', maxBuffer: 1 << 20, timeout: 600_000 });
  if (r.status !== 0) throw new CcError('io', `${bin} ${args[0]} failed: ${(r.stderr || r.error?.message || '').trim().split('\n')[0]}`);
  return JSON.parse(r.stdout) as Record<string, number>;
}

/** The CPU peers of one model at the fixed output size `K` (our `fixed`, animated row for the ratio). */
async function measurePeers(
  m: Prepared,
  K: number,
  size: { vertices: number; triangles: number },
  ours: BenchResult | undefined,
  opts: BenchOptions,
  skipped: string[],
): Promise<PeerResult[]> {
  const peers: PeerResult[] = [];
  const ratio = (tpm: number) => (ours ? ours.triPerMs / tpm : null);
  const reps = size.triangles > 2e6 ? 3 : 5;
  if (opts.osdBench && existsSync(opts.osdBench)) {
    const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-bench-'));
    try {
      const topo = join(dir, `${m.name}.topo`);
      writeFileSync(topo, osdTopologyText(m.cage));
      // Far: the uniform level whose faces first reach our triangles / 2 (quads, 2 triangles each).
      const far = runOsd(opts.osdBench, ['uniform', topo, '--faces', String(Math.ceil(size.triangles / 2)), '--reps', String(reps)]);
      const farTris = 2 * far.faces!;
      peers.push({
        mesh: m.name,
        peer: 'osd-far-uniform',
        what: `Far uniform refinement to level ${far.level} (${far.faces} quads), positions through every level (PrimvarRefiner, float)`,
        threads: 1,
        tris: farTris,
        points: far.vertices!,
        ms: far.interpolateMs!,
        setupMs: far.refineMs!,
        triPerMs: farTris / far.interpolateMs!,
        oursOverPeer: ratio(farTris / far.interpolateMs!),
      });
      const ev = runOsd(opts.osdBench, ['evaluate', topo, '--points', String(size.vertices), '--reps', String(reps)]);
      const evMs = ev.stencilMs! + ev.evaluateMs!;
      peers.push({
        mesh: m.name,
        peer: 'osd-patch-evaluate',
        what: `PatchTable::EvaluateBasis at ${ev.points} (ptex, u, v) (our output vertices; adaptive isolation ${ev.isolation}, Gregory end caps): PatchMap lookup, position, derivatives, normal; stencils ${ev.stencilMs!.toFixed(2)} ms + points ${ev.evaluateMs!.toFixed(2)} ms`,
        threads: ev.threads!,
        tris: size.triangles,
        points: ev.points!,
        ms: evMs,
        setupMs: ev.setupMs!,
        triPerMs: size.triangles / evMs,
        oursOverPeer: ratio(size.triangles / evMs),
      });
    } catch (e) {
      skipped.push(`OpenSubdiv on ${m.name}: ${e instanceof Error ? e.message : String(e)}`);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  } else {
    if (!skipped.some((s) => s.startsWith('OpenSubdiv:')))
      skipped.push(`OpenSubdiv: ${opts.osdBench ?? 'build/osd_bench'} is missing (make bench builds it; needs g++ and libosd-dev)`);
  }
  if (opts.cpuPeer !== false) {
    const times: number[] = [];
    const cpuReps = size.triangles > 2e6 ? 1 : 3;
    for (let r = 0; r < cpuReps; r++) {
      const t0 = performance.now();
      const ev = new LimitEvaluator(m.plan, m.cage.positions);
      tessellateUniform(m.plan, m.plan.base, ev, K);
      times.push(performance.now() - t0);
    }
    const ms = median(times);
    peers.push({
      mesh: m.name,
      peer: 'ccsubdiv-cpu',
      what: `this project's CPU evaluator (eval/limit.ts) and tessellator (tess/uniform.ts), float64, K = ${K}`,
      threads: 1,
      tris: size.triangles,
      points: size.vertices,
      ms,
      setupMs: m.planMs,
      triPerMs: size.triangles / ms,
      oursOverPeer: ratio(size.triangles / ms),
    });
    // The fast CPU tessellator (src/cpu/, docs/cpu.md) on every core: a frame is the subdivision pass and the tessellation.
    const pool = new CpuThreads(m.plan, m.cage.positions, { minWorkPerThread: 0 });
    try {
      let threads = 1;
      const fast: number[] = [];
      for (let r = 0; r < cpuReps + 1; r++) {
        const t0 = performance.now();
        pool.setCage(m.cage.positions);
        threads = (await pool.uniform(K)).threads;
        if (r > 0) fast.push(performance.now() - t0); // the first: worker start and warm-up
      }
      const fastMs = median(fast);
      peers.push({
        mesh: m.name,
        peer: 'ccsubdiv-fast-cpu',
        what: `this project's fast CPU tessellator (src/cpu/: the descent, by rows of patches; float64), K = ${K}, ${Math.round((fastMs * 1e6) / size.vertices)} ns per vertex`,
        threads,
        tris: size.triangles,
        points: size.vertices,
        ms: fastMs,
        setupMs: m.planMs,
        triPerMs: size.triangles / fastMs,
        oursOverPeer: ratio(size.triangles / fastMs),
      });
    } finally {
      await pool.close();
    }
  }
  return peers;
}

/** Runs the whole benchmark on `device` for `models`. */
export async function runBench(device: GPUDevice, models: BenchModel[], opts: BenchOptions): Promise<BenchReport> {
  const log = opts.log ?? (() => {});
  const loadStart = loadavg()[0]!;
  const swift = isSwiftShader(opts.adapterName);
  const frames = opts.frames ?? (swift ? 3 : 50);
  const warmup = opts.warmup ?? (swift ? 1 : 10);
  const modes = opts.modes ?? ['fixed', 'adaptive'];
  const animatedCases = opts.animated ?? [true, false];
  const timer = new PassTimer(device, 2, opts.wall);
  const results: BenchResult[] = [];
  const matches: MatchResult[] = [];
  const limits: LimitResult[] = [];
  const peers: PeerResult[] = [];
  const skipped: string[] = [];
  const W = opts.width ?? (swift ? 1024 : 1920);
  const H = opts.height ?? (swift ? 768 : 1080);
  const errorPx = opts.errorPx ?? (swift ? 1 : 0.5);
  for (const model of models) {
    const t0 = performance.now();
    const prepared = planSurface(model.cage, { uvs: false });
    const planMs = prepared.ms.plan;
    const plan = prepared.plan;
    const surface = new GpuSurface(device, prepared, { gpu: { maxTriangles: 2 ** 25, maxAdaptiveTriangles: swift ? 2 ** 22 : 2 ** 24 } });
    const gpu = surface.mesh;
    const m: Prepared = { name: model.name, cage: model.cage, plan, surface, setupMs: performance.now() - t0, planMs };
    const target =
      typeof opts.targetTris === 'number'
        ? opts.targetTris
        : (opts.targetTris?.[model.name] ?? (swift ? SWIFTSHADER_TRIS : (ARTICLE_TRIS[model.name] ?? 12e6)));
    const K = opts.segments ? gpu.fittingSegments(opts.segments) : segmentsForTris(gpu, plan, target);
    if (K === 0) throw new CcError('limit', `${model.name}: no K fits this device`);
    const size = gpu.outputSize(K);
    log(`${model.name}: plan + descent + upload ${m.setupMs.toFixed(0)} ms; fixed K = ${K}: ${size.triangles} triangles`);
    const modelRows: BenchResult[] = [];
    if (modes.includes('fixed')) {
      const frame = (
        enc: GPUCommandEncoder,
        tw: { subdivision?: GPUComputePassTimestampWrites; tessellation?: GPUComputePassTimestampWrites },
      ) => {
        surface.encode(enc, { segments: K, timestampWrites: tw });
      };
      const staticTimes =
        animatedCases.includes(false) || timer.kind === 'wall' ? await timeCase(device, m, timer, frame, false, frames, warmup) : null;
      const staticWall = staticTimes ? median(staticTimes.wall) : null;
      for (const animated of animatedCases) {
        const times = animated ? await timeCase(device, m, timer, frame, true, frames, warmup) : staticTimes!;
        const r = row(m, 'fixed', animated, size, times, staticWall, timer.kind, { segments: K, errorPx: null, view: null });
        modelRows.push(r);
        log(
          `  fixed ${animated ? 'animated' : 'static  '}: subdivision ${r.subdivisionMs.toFixed(3)} ms, tessellation ${r.tessellationMs.toFixed(3)} ms, ${Math.round(r.triPerMs)} tri/ms, ${r.nsPerVertex.toFixed(0)} ns/vertex (${r.timing})`,
        );
      }
    }
    if (modes.includes('adaptive')) {
      // The camera frames the limit surface (a coarse uniform pass), as `ccsubdiv render` does.
      surface.setCage(model.cage.positions);
      await surface.measureBounds(prepared.nonQuads ? 2 : 1);
      const { settings } = surface.view(W, H, { errorPx });
      const frame = (
        e: GPUCommandEncoder,
        tw: { subdivision?: GPUComputePassTimestampWrites; tessellation?: GPUComputePassTimestampWrites },
      ) => {
        surface.encodeAdaptive(e, { ...settings, timestampWrites: tw });
      };
      // The factors come from bounds on the control nets (a fixed cost per cell, no limit
      // samples on the patches), so the adaptive frame is timed like the fixed one: frames after
      // a warm-up (the first dispatch also compiles the pipelines on SwiftShader).
      const aFrames = frames;
      const aWarmup = warmup;
      const staticTimes = await timeCase(device, m, timer, frame, false, aFrames, aWarmup);
      const stats = await surface.readStats();
      if (stats.overflow) skipped.push(`adaptive on ${model.name}: ${stats.triangles} triangles overflow the budget`);
      const aSize = { vertices: stats.vertices, triangles: stats.triangles };
      for (const animated of animatedCases) {
        const times = animated ? await timeCase(device, m, timer, frame, true, aFrames, aWarmup) : staticTimes;
        const r = row(m, 'adaptive', animated, aSize, times, median(staticTimes.wall), timer.kind, {
          segments: null,
          errorPx,
          view: `${W}×${H}, framed`,
        });
        modelRows.push(r);
        log(
          `  adaptive ${animated ? 'animated' : 'static  '}: ${aSize.triangles} triangles, subdivision ${r.subdivisionMs.toFixed(3)} ms, tessellation ${r.tessellationMs.toFixed(3)} ms, ${Math.round(r.triPerMs)} tri/ms (${r.timing})`,
        );
      }
      if (modes.includes('fixed') && !stats.overflow) {
        // The fixed K at the same accuracy: the smallest whose largest on-screen error (same view)
        // is at most the adaptive output's — doubling, then halving the interval (the error falls
        // with K) — and both frames timed here.
        const nets = new DescentEvaluator(plan, prepared.descent, model.cage.positions);
        const view = { viewProjection: settings.viewProjection, width: W, height: H };
        const factors = await surface.mesh.readFactors();
        const adaptiveMax = screenError(nets, domainTriangles(plan, plan.base, { factors }), view).max;
        const step = prepared.nonQuads ? 2 : 1;
        const match = matchingFixedK(nets, plan, plan.base, view, adaptiveMax, step);
        const matchK = match ? match.segments : null;
        log(
          `  same accuracy: adaptive ${adaptiveMax.toFixed(2)} px, fixed K = ${matchK ?? '> 64'} (${match ? match.maxPx.toFixed(2) : '–'} px)`,
        );
        if (matchK !== null) {
          const kFit = gpu.fittingSegments(matchK);
          const fixedFrame = (
            enc: GPUCommandEncoder,
            tw: { subdivision?: GPUComputePassTimestampWrites; tessellation?: GPUComputePassTimestampWrites },
          ) => surface.encode(enc, { segments: kFit, timestampWrites: tw });
          const kSize = gpu.outputSize(kFit);
          for (const animated of animatedCases) {
            const a = modelRows.find((r) => r.mode === 'adaptive' && r.animated === animated)!;
            const t = await timeCase(device, m, timer, fixedFrame, animated, frames, warmup);
            const fr = row(m, 'fixed', animated, kSize, t, median(t.wall), timer.kind, { segments: kFit, errorPx: null, view: null });
            const adaptiveMs = (animated ? a.subdivisionMs : 0) + a.tessellationMs;
            const fixedMs = (animated ? fr.subdivisionMs : 0) + fr.tessellationMs;
            matches.push({
              mesh: model.name,
              animated,
              errorPx,
              view: `${W}×${H}`,
              adaptiveTris: aSize.triangles,
              adaptiveMaxPx: adaptiveMax,
              segments: kFit,
              fixedTris: kSize.triangles,
              fixedMaxPx: match!.maxPx,
              adaptiveMs,
              fixedMs,
              ratio: adaptiveMs / fixedMs,
            });
            log(
              `  adaptive / fixed K = ${kFit} (${animated ? 'animated' : 'static'}): ${adaptiveMs.toFixed(3)} / ${fixedMs.toFixed(3)} ms = ${(adaptiveMs / fixedMs).toFixed(2)}`,
            );
          }
        } else skipped.push(`adaptive against fixed on ${model.name}: no K up to 64 reaches the adaptive error`);
      }
    }
    if (opts.limit !== false) {
      const lim = await measureLimit(
        device,
        model.name,
        VERTEX_BYTES * size.vertices + TRIANGLE_BYTES.fixed * size.triangles,
        frames,
        warmup,
        opts.wall,
      );
      limits.push(lim);
      for (const r of modelRows) r.limitFraction = r.outputBytes / r.tessellationMs / lim.limitBytesPerMs;
      log(
        `  limit: write ${lim.writeMs.toFixed(3)} ms, copy ${lim.copyMs.toFixed(3)} ms for ${(lim.bytes / 1e6).toFixed(1)} MB (${lim.timing})`,
      );
    }
    results.push(...modelRows);
    const ours = modelRows.find((r) => r.mode === 'fixed' && r.animated) ?? modelRows.find((r) => r.mode === 'fixed');
    if (opts.osdBench !== undefined || opts.cpuPeer !== false) {
      const p = await measurePeers(m, K, size, ours, opts, skipped);
      for (const x of p)
        log(`  peer ${x.peer}: ${x.ms.toFixed(2)} ms, ${Math.round(x.triPerMs)} tri/ms (${x.threads} thread${x.threads > 1 ? 's' : ''})`);
      peers.push(...p);
    }
    surface.destroy();
  }
  timer.destroy();
  return {
    device: opts.adapterName,
    swiftshader: swift,
    date: new Date().toISOString().slice(0, 10),
    commit: opts.commit ?? 'unknown',
    cpu: `${cpus()[0]?.model ?? 'unknown CPU'} × ${cpus().length}`,
    load: [loadStart, loadavg()[0]!],
    frames,
    warmup,
    results,
    matches,
    limits,
    peers,
    skipped,
  };
}

const f = (x: number | null, d = 3) => (x === null || !Number.isFinite(x) ? '–' : x.toFixed(d));
const millions = (n: number) => (n >= 1e6 ? `${(n / 1e6).toFixed(2)}M` : n >= 1e3 ? `${(n / 1e3).toFixed(1)}k` : String(n));
const percent = (x: number) => `${(100 * x).toPrecision(2)} %`;
const tpm = (n: number) => Math.round(n).toLocaleString('en-US');

/** The report as Markdown tables (the CLI's text output and docs/benchmarks.md). */
export function benchMarkdown(r: BenchReport): string {
  const out: string[] = [];
  const emu = r.swiftshader ? ' — SwiftShader is CPU emulation (no GPU on this machine): these times say nothing about GPU speed' : '';
  out.push(
    `Device: ${r.device}${emu}. Date ${r.date}, commit ${r.commit}, CPU ${r.cpu}, load average ${r.load ? r.load.map((x) => x.toFixed(1)).join(' → ') : '–'} (other jobs on the machine slow every figure here). Medians of ${r.frames} frames after ${r.warmup} warm-up; timing: ${[...new Set(r.results.map((x) => x.timing))].join(', ') || '–'} (timestamp = GPU timestamp queries, wall = submit to onSubmittedWorkDone).`,
  );
  out.push('');
  out.push(
    '| mesh | mode | animated | output tris | subdivision ms | tessellation ms | sum ms | tri/ms | of write limit | timing | frames |',
  );
  out.push('| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |');
  for (const x of r.results) {
    const mode = x.mode === 'fixed' ? `fixed K=${x.segments}` : `adaptive ${x.errorPx} px`;
    out.push(
      `| ${x.mesh} | ${mode} | ${x.animated ? 'yes' : 'no'} | ${millions(x.outputTris)} | ${x.animated ? f(x.subdivisionMs) : '(once)'} | ${f(x.tessellationMs)} | ${f(x.subdivisionMs + x.tessellationMs)} | ${tpm(x.triPerMs)} | ${x.limitFraction === null ? '–' : percent(x.limitFraction)} | ${x.timing} | ${x.frames} |`,
    );
  }
  if (r.matches?.length) {
    out.push('');
    out.push(
      "Adaptive against fixed at the same accuracy: the smallest K whose largest on-screen error (src/tess/error.ts, same view) is at most the adaptive output's; frame = subdivision (animated) + tessellation, both measured in this run.",
    );
    out.push('');
    out.push('| mesh | view | animated | adaptive tris | max px | fixed K | tris | max px | adaptive ms | fixed ms | adaptive / fixed |');
    out.push('| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |');
    for (const x of r.matches)
      out.push(
        `| ${x.mesh} | ${x.view}, ${x.errorPx} px | ${x.animated ? 'yes' : 'no'} | ${millions(x.adaptiveTris)} | ${f(x.adaptiveMaxPx, 2)} | ${x.segments} | ${millions(x.fixedTris)} | ${f(x.fixedMaxPx, 2)} | ${f(x.adaptiveMs)} | ${f(x.fixedMs)} | ${f(x.ratio, 2)} |`,
      );
  }
  if (r.limits.length) {
    out.push('');
    out.push(
      'Same-device limit, for the bytes the fixed tessellation writes (24 per vertex, 12 per triangle): a trivial kernel writing them (the faster of one `vec4<u32>` per thread and 16 per thread in a grid-stride loop) and a `copyBufferToBuffer` of that size; the faster of kernel and copy is the limit "of write limit" divides by.',
    );
    out.push('');
    out.push('| mesh | MB | write kernel ms | GB/s | kernel | copy ms | GB/s | limit | timing |');
    out.push('| --- | ---: | ---: | ---: | --- | ---: | ---: | --- | --- |');
    for (const l of r.limits)
      out.push(
        `| ${l.mesh} | ${(l.bytes / 1e6).toFixed(1)} | ${f(l.writeMs)} | ${f(l.bytes / l.writeMs / 1e6, 2)} | ${l.writeKernel} | ${f(l.copyMs)} | ${f(l.bytes / l.copyMs / 1e6, 2)} | ${l.chosen} | ${l.timing} |`,
      );
    out.push('');
    out.push(
      'Our tessellation against the write kernel alone (not the copy), and per output vertex: the pass, and the write kernel writing the fixed output of the same model (24 bytes per vertex, 12 per triangle):',
    );
    out.push('');
    out.push('| mesh | mode | animated | tessellation GB/s | of write kernel | ns/vertex | write kernel ns/vertex |');
    out.push('| --- | --- | --- | ---: | ---: | ---: | ---: |');
    for (const x of r.results) {
      const l = r.limits.find((y) => y.mesh === x.mesh);
      if (!l) continue;
      const rate = x.outputBytes / x.tessellationMs;
      const fixedRow = r.results.find((y) => y.mesh === x.mesh && y.mode === 'fixed');
      const kernelNs = fixedRow ? f((1e6 * l.writeMs) / fixedRow.outputVertices, 1) : '–';
      out.push(
        `| ${x.mesh} | ${x.mode} | ${x.animated ? 'yes' : 'no'} | ${f(rate / 1e6, 3)} | ${percent(rate / (l.bytes / l.writeMs))} | ${f(x.nsPerVertex, 1)} | ${kernelNs} |`,
      );
    }
  }
  if (r.peers.length) {
    out.push('');
    out.push(
      `CPU peers at the same output size, this machine (${r.cpu}), same run; "ours / peer" divides our GPU tri/ms (fixed, animated) by the peer's${r.swiftshader ? ' — our GPU figure is SwiftShader, i.e. also the CPU' : ''}.`,
    );
    out.push('');
    out.push('| mesh | peer | threads | tris | ms per frame | setup ms | tri/ms | ours / peer |');
    out.push('| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |');
    for (const p of r.peers)
      out.push(
        `| ${p.mesh} | ${p.what} | ${p.threads} | ${millions(p.tris)} | ${f(p.ms, 2)} | ${f(p.setupMs, 0)} | ${tpm(p.triPerMs)} | ${p.oursOverPeer === null ? '–' : p.oursOverPeer.toPrecision(2)} |`,
      );
  }
  if (r.skipped.length) {
    out.push('');
    for (const s of r.skipped) out.push(`- not measured: ${s}`);
  }
  return out.join('\n');
}
