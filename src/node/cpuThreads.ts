/**
 * The fast CPU tessellator on every core in Node (worker_threads): the subdivision pass once on
 * this thread into a SharedArrayBuffer that every worker reads, the output in
 * SharedArrayBuffers that the workers write, the faces split into ranges of about equal work
 * handed to whichever worker is free. Every face writes only its own vertices and triangles at
 * offsets fixed beforehand, so the output is byte for byte the same whatever the thread count
 * and whichever thread took which range (test/cpu/threads.test.ts: 1, 2 and 3 threads).
 * Design: docs/cpu.md.
 */
import { createRequire } from 'node:module';
import { availableParallelism } from 'node:os';
import { pathToFileURL } from 'node:url';
import { Worker } from 'node:worker_threads';
import { FastSurface, descentPointCount } from '../cpu/surface.js';
import { type TessJob, adaptiveJob, allocateOutput, faceChunks, uniformJob, writeFaces, writeNormals } from '../cpu/tessellate.js';
import type { CpuTessellateOptions } from '../cpu/tessellator.js';
import type { WorkerReply, WorkerRequest } from '../cpu/worker.js';
import { CcError } from '../mesh/errors.js';
import { type Descent, compileDescent } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import type { AdaptiveFactors } from '../tess/adaptive.js';
import { type AdaptiveSettings, adaptiveFactors } from '../tess/factors.js';
import { type NormalCage, type NormalTessellation, normalCage } from '../tess/hardEdges.js';
import { type TessLayout, type Tessellation, tessLayout } from '../tess/uniform.js';

export interface CpuThreadsOptions {
  /** Most threads (default: every core, os.availableParallelism()). */
  threads?: number;
  /** The plan's descent (compiled here when left out). */
  descent?: Descent;
  /**
   * Output vertices + triangles per thread below which fewer threads run (a worker costs a few
   * ms to start and to feed): default 50 000; 0 always uses every thread.
   */
  minWorkPerThread?: number;
}

/** Chunks per thread: small enough to balance faces of unequal cost, large enough that messages cost nothing. */
const CHUNKS_PER_THREAD = 8;
/** Output vertices + triangles below which a chunk is not split further. */
const MIN_CHUNK_WORK = 40_000;

/**
 * A new worker: the compiled cpuWorker.js beside this file, or — running from the TypeScript
 * sources (the tests) — cpuWorker.ts through tsx's loader, registered in the worker first.
 */
function newWorker(): Worker {
  const here = import.meta.url;
  if (!here.endsWith('.ts')) return new Worker(new URL('./cpuWorker.js', here));
  // tsx's ESM API (dist/esm/api/index.mjs beside the CommonJS index.cjs that require resolves).
  const api = pathToFileURL(
    createRequire(here)
      .resolve('tsx/esm/api')
      .replace(/\.cjs$/, '.mjs'),
  ).href;
  const code = `import(${JSON.stringify(api)}).then((m) => { m.register(); return import(${JSON.stringify(new URL('./cpuWorker.ts', here).href)}); });`;
  return new Worker(code, { eval: true });
}

export class CpuThreads {
  /** Threads the tessellator may use. */
  readonly threads: number;
  readonly surface: FastSurface;
  readonly layout: TessLayout;
  private normalCage: NormalCage | undefined;
  private normalLayout: TessLayout | undefined;
  private readonly minWork: number;
  private workers: Worker[] = [];

  constructor(
    readonly plan: Plan,
    cagePositions: Float64Array,
    opts: CpuThreadsOptions = {},
  ) {
    const cap = opts.threads ?? availableParallelism();
    if (!Number.isInteger(cap) || cap < 1 || cap > 1024)
      throw new CcError('option', `threads must be an integer from 1 to 1024, got ${opts.threads}`);
    this.threads = cap;
    this.minWork = opts.minWorkPerThread ?? 50_000;
    const descent = opts.descent ?? compileDescent(plan);
    const points = new Float64Array(new SharedArrayBuffer(8 * 3 * descentPointCount(descent)));
    this.surface = new FastSurface(plan, descent, cagePositions, points);
    this.layout = tessLayout(plan, plan.base);
  }

  /** New cage positions (same topology): the subdivision pass, on this thread, into the shared points. */
  setCage(cagePositions: Float64Array): void {
    this.surface.setCage(cagePositions);
  }

  /** The adaptive factor pass over the fast surface (tess/factors.ts adaptiveFactors), on this thread. */
  factors(settings: AdaptiveSettings): AdaptiveFactors {
    return adaptiveFactors(this.plan, this.plan.base, this.layout, this.surface, settings);
  }

  uniform(segments: number, opts: CpuTessellateOptions = {}): Promise<Tessellation & { threads: number }> {
    return this.run(uniformJob(this.plan.base, this.layout, segments), opts);
  }

  adaptive(factors: AdaptiveFactors, opts: CpuTessellateOptions = {}): Promise<Tessellation & { threads: number }> {
    return this.run(adaptiveJob(this.plan.base, this.layout, factors), opts);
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

  /** Threads a job of this many output vertices + triangles runs on. */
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
    const threads = this.threadsFor(job.vertices + job.triangles);
    if (threads === 1) {
      const out = allocateOutput(job);
      const bounds = opts.onProgress ? faceChunks(job, nF, 20) : [0, nF];
      for (let c = 0; c + 1 < bounds.length; c++) {
        writeFaces(this.surface, this.plan, this.plan.base, this.layout, job, bounds[c]!, bounds[c + 1]!, out);
        opts.onProgress?.('tessellate', bounds[c + 1]! / nF);
      }
      return { ...out, threads };
    }
    const out = allocateOutput(job, true);
    const workers = this.startWorkers(threads);
    // Referenced while they work (an unreferenced worker would let the process exit under the await).
    for (const w of workers) w.ref();
    for (const w of workers) w.postMessage({ kind: 'job', job, out } satisfies WorkerRequest);
    // Each chunk costs a message round trip (a millisecond or more on a loaded machine): no more than the work needs.
    const work = job.vertices + job.triangles;
    const bounds = faceChunks(job, nF, Math.max(threads, Math.min(threads * CHUNKS_PER_THREAD, Math.ceil(work / MIN_CHUNK_WORK))));
    const chunks = bounds.length - 1;
    await new Promise<void>((resolve, reject) => {
      let next = 0;
      let done = 0;
      let failed = false;
      const give = (w: Worker) => {
        if (next >= chunks) return;
        const id = next++;
        w.postMessage({ kind: 'faces', id, start: bounds[id]!, end: bounds[id + 1]! } satisfies WorkerRequest);
      };
      const cleanup = () => {
        for (const w of workers) {
          w.removeAllListeners('message');
          w.removeAllListeners('error');
          w.unref();
        }
      };
      for (const w of workers) {
        w.on('message', (r: WorkerReply) => {
          if (failed) return;
          if (r.kind === 'error') {
            failed = true;
            cleanup();
            reject(new CcError('limit', `CPU tessellation thread failed: ${r.message}`));
            return;
          }
          done++;
          opts.onProgress?.('tessellate', done / chunks);
          if (done === chunks) {
            cleanup();
            resolve();
          } else give(w);
        });
        w.on('error', (e) => {
          if (failed) return;
          failed = true;
          cleanup();
          reject(new CcError('limit', `CPU tessellation thread failed: ${e instanceof Error ? e.message : String(e)}`));
        });
        give(w);
      }
    });
    return { ...out, threads };
  }

  private startWorkers(n: number): Worker[] {
    while (this.workers.length < n) {
      const w = newWorker();
      w.unref();
      const init: WorkerRequest = { kind: 'init', plan: this.plan, descent: this.surface.descent, points: this.surface.points };
      w.postMessage(init);
      this.workers.push(w);
    }
    return this.workers.slice(0, n);
  }
}
