/**
 * The fast CPU tessellator on every core of a browser without WebGPU: CpuPool
 * (src/cpu/pool.ts) over Web Workers running src/cpu/webWorker.ts (the package's
 * `ccsubdiv/cpu-worker`). The workers share the subdivided points and write the output in
 * place, which needs SharedArrayBuffer: a cross-origin isolated page (served with
 * `Cross-Origin-Opener-Policy: same-origin` and `Cross-Origin-Embedder-Policy: require-corp`).
 * Elsewhere `threads` is 1 and the work runs on the calling thread — the same bytes, slower.
 * Tested in Chromium: test/browser/cpuWorkers.test.ts. Design: docs/cpu.md.
 */
import type { Plan } from '../plan/plan.js';
import { CpuPool, type CpuPoolOptions, type PoolWorker } from './pool.js';
import type { WorkerReply } from './worker.js';

/** The part of a browser's Worker that the pool uses (the library compiles without the DOM types). */
export interface WebWorker {
  postMessage(message: unknown): void;
  onmessage: ((e: { data: unknown }) => void) | null;
  onerror: ((e: { message?: string; preventDefault(): void }) => void) | null;
  onmessageerror: (() => void) | null;
  terminate(): void;
}
declare const Worker: new (url: URL, options: { type: 'module' }) => WebWorker;

export interface CpuWorkersOptions extends CpuPoolOptions {
  /**
   * Makes one Web Worker running `ccsubdiv/cpu-worker`. The default,
   * `new Worker(new URL('./webWorker.js', import.meta.url), { type: 'module' })`, is the form
   * bundlers follow (Vite, webpack 5) when they bundle this package's files as they are; where a
   * bundler pre-bundles dependencies (Vite's optimizeDeps), pass e.g.
   * `() => new Worker(new URL('ccsubdiv/cpu-worker', import.meta.url), { type: 'module' })` or
   * Vite's `import CpuWorker from 'ccsubdiv/cpu-worker?worker'` and `() => new CpuWorker()`.
   */
  createWorker?: () => WebWorker;
}

function defaultWorker(): WebWorker {
  return new Worker(new URL('./webWorker.js', import.meta.url), { type: 'module' });
}

/** A Web Worker as the pool drives it (a browser page does not wait on workers: hold and release do nothing). */
function poolWorker(make: () => WebWorker): PoolWorker {
  const w = make();
  return {
    post: (m) => w.postMessage(m),
    listen(onReply, onError) {
      w.onmessage = (e) => onReply(e.data as WorkerReply);
      w.onerror = (e) => {
        e.preventDefault();
        onError(e.message || 'the worker failed to load or threw');
      };
      w.onmessageerror = () => onError('a message could not be read');
    },
    unlisten() {
      w.onmessage = null;
      w.onerror = null;
      w.onmessageerror = null;
    },
    hold() {},
    release() {},
    terminate: () => {
      w.terminate();
      return undefined;
    },
  };
}

export class CpuWorkers extends CpuPool {
  /** `threads` defaults to navigator.hardwareConcurrency; 1 where the page cannot share memory. */
  constructor(plan: Plan, cagePositions: Float64Array, opts: CpuWorkersOptions = {}) {
    const cores = (globalThis as { navigator?: { hardwareConcurrency?: number } }).navigator?.hardwareConcurrency || 1;
    const make = opts.createWorker ?? defaultWorker;
    super(plan, cagePositions, opts, Math.min(cores, 1024), () => poolWorker(make));
  }
}
