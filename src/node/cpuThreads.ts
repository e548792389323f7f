/**
 * The fast CPU tessellator on every core in Node: CpuPool (src/cpu/pool.ts) over
 * worker_threads. The output is byte for byte the same whatever the thread count
 * (test/cpu/threads.test.ts: 1, 2 and 3 threads). Design: docs/cpu.md.
 */
import { createRequire } from 'node:module';
import { availableParallelism } from 'node:os';
import { pathToFileURL } from 'node:url';
import { Worker } from 'node:worker_threads';
import { CpuPool, type CpuPoolOptions, type PoolWorker } from '../cpu/pool.js';
import type { WorkerReply } from '../cpu/worker.js';
import type { Plan } from '../plan/plan.js';

/** CpuPoolOptions; `threads` defaults to every core (os.availableParallelism()). */
export type CpuThreadsOptions = CpuPoolOptions;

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

/** A worker_threads Worker as the pool drives it. */
function poolWorker(): PoolWorker {
  const w = newWorker();
  return {
    post: (m) => w.postMessage(m),
    listen(onReply, onError) {
      w.removeAllListeners('message');
      w.removeAllListeners('error');
      w.on('message', (r: WorkerReply) => onReply(r));
      w.on('error', (e) => onError(e instanceof Error ? e.message : String(e)));
    },
    unlisten() {
      w.removeAllListeners('message');
      w.removeAllListeners('error');
    },
    hold: () => w.ref(),
    release: () => w.unref(),
    terminate: () => w.terminate(),
  };
}

export class CpuThreads extends CpuPool {
  constructor(plan: Plan, cagePositions: Float64Array, opts: CpuThreadsOptions = {}) {
    super(plan, cagePositions, opts, availableParallelism(), poolWorker, true);
  }
}
