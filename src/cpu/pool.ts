/**
 * The fast CPU tessellator on several threads, whatever the thread API: the subdivision pass
 * once on the caller's thread into a SharedArrayBuffer that every worker reads, the output in
 * SharedArrayBuffers that the workers write, the faces split into ranges of about equal work
 * handed to whichever worker is free. Every face writes only its own vertices and triangles at
 * offsets fixed beforehand, so the output is byte for byte the same whatever the thread count
 * and whichever thread took which range (test/cpu/threads.test.ts; in a browser
 * test/browser/cpuWorkers.test.ts).
 *
 * The thread API is a `PoolWorker`: Node's worker_threads (CpuThreads, src/node/cpuThreads.ts)
 * or a browser's Web Workers (CpuWorkers, src/cpu/webWorkers.ts). Both post the messages of
 * src/cpu/worker.ts. Design: docs/cpu.md.
 */
import { CcError } from '../mesh/errors.js';
import { type Descent, compileDescent } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import type { AdaptiveFactors } from '../tess/adaptive.js';
import { type AdaptiveSettings, allocateFaceBounds, boundFaces, boundWork, factorsFromBounds } from '../tess/factors.js';
import { type NormalCage, type NormalTessellation, normalCage } from '../tess/hardEdges.js';
import { type TessLayout, type Tessellation, tessLayout } from '../tess/uniform.js';
import { FastSurface, descentPointCount } from './surface.js';
import { AdaptiveJobs, type TessJob, allocateOutput, faceChunks, uniformJob, workChunks, writeFaces, writeNormals } from './tessellate.js';
import type { CpuTessellateOptions } from './tessellator.js';
import type { WorkerReply, WorkerRequest } from './worker.js';

/** One worker thread as the pool drives it (an adapter over worker_threads or a Web Worker). */
export interface PoolWorker {
  post(m: WorkerRequest): void;
  /** Replaces the reply and error listeners. */
  listen(onReply: (r: WorkerReply) => void, onError: (message: string) => void): void;
  /** Drops the listeners (between jobs). */
  unlisten(): void;
  /** Keeps the process alive while a job runs (Node); a no-op where threads do not hold it. */
  hold(): void;
  /** Lets the process exit while the worker idles. */
  release(): void;
  terminate(): Promise<unknown> | undefined;
}

export interface CpuPoolOptions {
  /** Most threads (default: the platform's core count). */
  threads?: number;
  /** The plan's descent (compiled here when left out). */
  descent?: Descent;
  /**
   * Output vertices + triangles per thread below which fewer threads run (a job wakes its
   * workers and reads their replies: about 0.1 ms; 25 000 is about 1 ms of one thread): default
   * 25 000; 0 always uses every thread. A pool's first tessellation under 100 000 starts no
   * worker (a cold worker costs tens of ms to start and to optimise its code; a one-shot run has
   * no second frame to pay it back) but uses those already running.
   */
  minWorkPerThread?: number;
  /**
   * Whether the caller's thread is one of the `threads`, claiming ranges beside `threads − 1`
   * workers (CpuThreads' default: it would otherwise sit idle through the job), or only waits
   * for `threads` workers (CpuWorkers' default: a page's main thread is kept free for the page).
   */
  callerWorks?: boolean;
}

/**
 * Chunks per thread: small enough to balance faces of unequal cost (a thread that is done claims
 * the next; at the end the others wait at most for one chunk), large enough that their replies
 * (one message each, read by the caller when its own share is done) cost nothing.
 */
const CHUNKS_PER_THREAD = 16;
/** Output vertices + triangles below which a chunk is not split further (about 0.3 ms of one thread). */
const MIN_CHUNK_WORK = 10_000;
/**
 * Output vertices + triangles below which a pool's first tessellation (a one-shot run's only
 * one) starts no worker, only uses those running: a cold worker (its start, the plan's copy, V8
 * optimising its writers over its first frames) costs more than a job this small on the caller's
 * thread. A renderer's later frames take the threads their work asks for.
 */
const START_WORK = 100_000;
/**
 * The factor pass's work per unit of boundWork (half a region walked), in output vertices +
 * triangles of the same time (a unit, about 0.5–0.6 µs of one thread, costs about 12× an output
 * vertex or triangle of the writers: a region's patch is loaded, projected and bounded; measured
 * on Suzanne, Big Guy, Monster Frog and Imrod). So the pass takes as many threads as a
 * tessellation of the same time would (minWorkPerThread): Suzanne's (55 000), Big Guy's and
 * Monster Frog's on two once the workers run, Imrod's on every core.
 */
const FACTOR_WORK_PER_UNIT = 12;
/**
 * boundWork units below which the factor pass starts no workers: it uses those already running
 * (a renderer's next frames), else this thread. A worker's start and its first passes, before
 * its JIT has compiled the walk, cost more than a small pass (Suzanne's 4 600 units: about 2.5 ms
 * warm on one thread; a cold start of two workers took several hundred ms on a loaded
 * machine). Imrod's pass is 158 000 units (about 85 ms on one thread).
 */
const FACTOR_START_UNITS = 50_000;
/**
 * Ring points (FastRings: about 15 ns each on one thread, fewer where a frame steps the rings
 * only part way) per thread below which the ring iteration runs on fewer threads. Suzanne's
 * 66 000 run here, Big Guy's 116 000 on two threads, Imrod's 3.3 million on all.
 */
const MIN_RING_POINTS_PER_THREAD = 50_000;
/** Ring points below which a range of rings is not split further. */
const MIN_RING_CHUNK = 20_000;

/** Whether this thread can share memory with workers (Node; a cross-origin isolated page). */
export function canShareMemory(): boolean {
  if (typeof SharedArrayBuffer === 'undefined') return false;
  const isolated = (globalThis as { crossOriginIsolated?: boolean }).crossOriginIsolated;
  return isolated !== false;
}

export class CpuPool {
  /** Threads the tessellator may use. */
  readonly threads: number;
  private readonly fast: FastSurface;
  private lastUniform: Extract<TessJob, { kind: 'uniform' }> | undefined;
  readonly layout: TessLayout;
  private readonly adaptiveJobs: AdaptiveJobs;
  private normalCage: NormalCage | undefined;
  private normalLayout: TessLayout | undefined;
  private readonly minWork: number;
  private readonly callerWorks: boolean;
  private workers: PoolWorker[] = [];
  /** Tessellations run (uniform and adaptive: the first one starts workers only for a large job). */
  private tessellations = 0;
  /** The ranges of the last job run on several threads, and how many of them the caller's thread ran (for tests). */
  lastSplit = { ranges: 0, callerRanges: 0 };

  constructor(
    readonly plan: Plan,
    cagePositions: Float64Array,
    opts: CpuPoolOptions,
    defaultThreads: number,
    private readonly createWorker: () => PoolWorker,
    /** callerWorks' default (CpuThreads: true; CpuWorkers: false). */
    callerWorksByDefault = false,
  ) {
    const cap = opts.threads ?? defaultThreads;
    if (!Number.isInteger(cap) || cap < 1 || cap > 1024)
      throw new CcError('option', `threads must be an integer from 1 to 1024, got ${opts.threads}`);
    // Without shared memory the workers could not read the points or write the output: one thread.
    this.threads = canShareMemory() ? cap : 1;
    this.minWork = opts.minWorkPerThread ?? 25_000;
    this.callerWorks = opts.callerWorks ?? callerWorksByDefault;
    const descent = opts.descent ?? compileDescent(plan);
    const n = 3 * descentPointCount(descent);
    const points = this.threads > 1 ? new Float64Array(new SharedArrayBuffer(8 * n)) : new Float64Array(n);
    this.fast = new FastSurface(plan, descent, cagePositions, points);
    this.layout = tessLayout(plan, plan.base);
    this.adaptiveJobs = new AdaptiveJobs(plan.base, this.layout);
  }

  /** The fast surface over the current cage (its subdivision pass complete). */
  get surface(): FastSurface {
    this.fast.completeRings();
    return this.fast;
  }

  /**
   * New cage positions (same topology): the subdivision pass into the shared points — the plan
   * points and the descent's waves here; the ring iteration waits for the next job, which runs
   * it as deep as it reads (a uniform grid at K: gridRingSteps, as the GPU) and with several
   * threads splits the rings between them (each ring reads only its sources and its own
   * points: the same bits whatever the split).
   */
  setCage(cagePositions: Float64Array): void {
    this.fast.setPlanPoints(cagePositions);
  }

  /** The ring iteration up to `steps` block steps on up to `threads` threads (fewer for few ring points, unless minWorkPerThread is 0). */
  private async settleRings(threads: number, steps = Number.POSITIVE_INFINITY): Promise<void> {
    const fast = this.fast;
    if (fast.ringSteps >= steps) return;
    const rings = fast.rings;
    const points = rings.ringWork[rings.numRings]!;
    const t = this.minWork === 0 ? threads : Math.min(threads, Math.max(1, Math.floor(points / MIN_RING_POINTS_PER_THREAD)));
    if (t === 1) return fast.completeRings(steps);
    const chunks = Math.max(t, Math.min(4 * t, Math.ceil(points / MIN_RING_CHUNK)));
    const bounds = workChunks((k) => rings.ringWork[k]!, rings.numRings, chunks);
    const from = Math.max(0, fast.ringSteps);
    await this.dispatch(t, { kind: 'rings', from, to: steps }, bounds, {}, (start, end) =>
      rings.runRings(fast.points, start, end, from, steps),
    );
    fast.ringsRan(steps);
  }

  /**
   * The adaptive factor pass over the fast surface (tess/factors.ts adaptiveFactors' bound path):
   * the faces measured on the threads (boundFaces, each face independent), the factors combined
   * from them on this thread (factorsFromBounds) — the same factors whatever the thread count.
   * A small pass starts no workers (FACTOR_START_UNITS; unless minWorkPerThread is 0) but uses
   * those running.
   */
  async factors(settings: AdaptiveSettings, opts: CpuTessellateOptions = {}): Promise<AdaptiveFactors & { threads: number }> {
    const { plan, layout } = this;
    const base = plan.base;
    const nF = base.numFaces;
    const work = boundWork(plan, base);
    const wanted = this.threadsFor(FACTOR_WORK_PER_UNIT * work[nF]!);
    const start = work[nF]! >= FACTOR_START_UNITS || this.minWork === 0;
    const threads = start ? wanted : Math.min(wanted, this.runningThreads());
    await this.settleRings(threads);
    const out = allocateFaceBounds(base, threads > 1);
    if (threads === 1) boundFaces(plan, base, layout, this.fast, settings, 0, nF, out);
    else {
      const chunks = Math.max(
        threads,
        Math.min(threads * CHUNKS_PER_THREAD, Math.ceil((FACTOR_WORK_PER_UNIT * work[nF]!) / MIN_CHUNK_WORK)),
      );
      const bounds = workChunks((f) => work[f]!, nF, chunks);
      await this.dispatch(threads, { kind: 'bounds', settings: plainSettings(settings), out }, bounds, opts, (start, end) =>
        boundFaces(plan, base, layout, this.fast, settings, start, end, out),
      );
    }
    return { ...factorsFromBounds(base, layout, settings, out), threads };
  }

  uniform(segments: number, opts: CpuTessellateOptions = {}): Promise<Tessellation & { threads: number }> {
    // The offsets depend on K alone (the topology is fixed): kept for the next frame at the same K.
    if (this.lastUniform?.K !== segments) this.lastUniform = uniformJob(this.plan.base, this.layout, segments);
    return this.run(this.lastUniform, opts);
  }

  adaptive(factors: AdaptiveFactors, opts: CpuTessellateOptions = {}): Promise<Tessellation & { threads: number }> {
    return this.run(this.adaptiveJobs.get(factors), opts);
  }

  /**
   * The normals of `uniform(segments)` (`{ segments }`) or `adaptive(factors)` (`{ factors }`)
   * split along hard edges (tess/hardEdges.ts: the normal cage's layout over this surface, on
   * this thread): a normal index per triangle corner.
   */
  splitNormals(job: { segments: number } | { factors: AdaptiveFactors }): NormalTessellation {
    this.normalCage ??= normalCage(this.plan.base);
    this.normalLayout ??= tessLayout(this.plan, this.normalCage.level);
    return writeNormals(this.surface, this.plan, this.normalCage, this.normalLayout, job);
  }

  /** Threads a job can run on without starting a worker (the caller's thread, where it works, and the running workers). */
  private runningThreads(): number {
    return Math.max(1, (this.callerWorks ? 1 : 0) + this.workers.length);
  }

  /** Threads a job of this many output vertices + triangles runs on (once the workers run: see START_WORK). */
  threadsFor(work: number): number {
    return Math.max(1, Math.min(this.threads, this.minWork > 0 ? Math.floor(work / this.minWork) : this.threads));
  }

  /** Ends the worker threads (they are started again when needed). */
  async close(): Promise<void> {
    const ws = this.workers;
    this.workers = [];
    await Promise.all(ws.map((w) => w.terminate()));
  }

  private async run(job: TessJob, opts: CpuTessellateOptions): Promise<Tessellation & { threads: number }> {
    const nF = this.plan.base.numFaces;
    const work = job.vertices + job.triangles;
    const wanted = this.threadsFor(work);
    // The first tessellation of a pool (a one-shot run's only one) starts workers only for a large job.
    const start = work >= START_WORK || this.minWork === 0 || this.tessellations > 0;
    this.tessellations++;
    const threads = start ? wanted : Math.min(wanted, this.runningThreads());
    const fast = this.fast;
    await this.settleRings(threads, job.kind === 'uniform' ? fast.uniformRingSteps(job.K) : fast.adaptiveRingSteps(job.factors));
    if (threads === 1) {
      // Shared memory where the pool has threads: the caller's next frame may reuse it on several (`into`).
      const out = allocateOutput(job, this.threads > 1, opts.into);
      const bounds = opts.onProgress ? faceChunks(job, nF, 20) : [0, nF];
      for (let c = 0; c + 1 < bounds.length; c++) {
        writeFaces(this.fast, this.plan, this.plan.base, this.layout, job, bounds[c]!, bounds[c + 1]!, out);
        opts.onProgress?.('tessellate', bounds[c + 1]! / nF);
      }
      return { ...out, threads };
    }
    const out = allocateOutput(job, true, opts.into);
    // Each chunk costs a claim and a reply: no more than the work needs.
    const bounds = faceChunks(job, nF, Math.max(threads, Math.min(threads * CHUNKS_PER_THREAD, Math.ceil(work / MIN_CHUNK_WORK))));
    await this.dispatch(threads, { kind: 'job', job, out }, bounds, opts, (start, end) =>
      writeFaces(fast, this.plan, this.plan.base, this.layout, job, start, end, out),
    );
    return { ...out, threads };
  }

  /**
   * The face ranges [bounds[i], bounds[i + 1]) of one job (`setup`) on `threads` threads: each
   * thread claims the next range from a counter in shared memory (Atomics.add) until none is
   * left, so no range waits for a message round trip and a thread that finishes early takes
   * more. Where the caller's thread works (`callerWorks`: Node), it is one of the `threads` and
   * runs `local` on the ranges it claims while `threads − 1` workers run the others; the
   * workers' replies (one per range) are read when it is done. Which thread wrote which range
   * does not change a byte.
   */
  private async dispatch(
    threads: number,
    setup: WorkerRequest,
    bounds: number[],
    opts: CpuTessellateOptions,
    local: (start: number, end: number) => void,
  ): Promise<void> {
    const callerWorks = this.callerWorks;
    const workers = this.startWorkers(callerWorks ? threads - 1 : threads);
    const chunks = bounds.length - 1;
    const next = new Int32Array(new SharedArrayBuffer(4));
    const claim: WorkerRequest = { kind: 'claim', next, bounds: Int32Array.from(bounds) };
    // Held while they work (in Node an unreferenced worker would let the process exit under the await).
    for (const w of workers) w.hold();
    for (const w of workers) {
      w.post(setup);
      w.post(claim);
    }
    const stage = setup.kind === 'bounds' ? 'factors' : setup.kind === 'rings' ? 'rings' : 'tessellate';
    let done = 0;
    let failed: CcError | null = null;
    let finish: (() => void) | null = null;
    const cleanup = () => {
      for (const w of workers) {
        w.unlisten();
        w.release();
      }
    };
    const fail = (message: string) => {
      if (failed) return;
      failed = new CcError(
        'limit',
        `CPU ${stage === 'factors' ? 'factor' : stage === 'rings' ? 'subdivision' : 'tessellation'} thread failed: ${message}`,
      );
      finish?.();
    };
    const ranDone = () => {
      done++;
      if (stage === 'tessellate') opts.onProgress?.('tessellate', done / chunks);
      if (done === chunks) finish?.();
    };
    for (const w of workers) {
      w.listen((r) => {
        if (failed) return;
        if (r.kind === 'error') fail(r.message);
        else ranDone();
      }, fail);
    }
    let mine = 0;
    if (callerWorks) {
      try {
        for (let c = Atomics.add(next, 0, 1); c < chunks && !failed; c = Atomics.add(next, 0, 1)) {
          local(bounds[c]!, bounds[c + 1]!);
          mine++;
          ranDone();
        }
      } catch (e) {
        // No range is left for the workers to claim (they stop at their current one).
        Atomics.store(next, 0, chunks);
        cleanup();
        throw e;
      }
    }
    if (done < chunks && !failed) await new Promise<void>((resolve) => (finish = resolve));
    cleanup();
    if (failed) throw failed;
    this.lastSplit = { ranges: chunks, callerRanges: mine };
  }

  private startWorkers(n: number): PoolWorker[] {
    while (this.workers.length < n) {
      const w = this.createWorker();
      w.release();
      w.post({ kind: 'init', plan: this.plan, descent: this.fast.descent, points: this.fast.points });
      this.workers.push(w);
    }
    return this.workers.slice(0, n);
  }
}

/** The settings as plain numbers and arrays (what a worker message carries). */
function plainSettings(s: AdaptiveSettings): AdaptiveSettings {
  return { ...s, viewProjection: Array.from(s.viewProjection), eye: Array.from(s.eye) };
}
