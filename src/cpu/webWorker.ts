/**
 * A Web Worker of CpuWorkers (src/cpu/webWorkers.ts): the messages of src/cpu/worker.ts over
 * the worker's global postMessage. Published as `ccsubdiv/cpu-worker`.
 */
import { type WorkerRequest, workerHandler } from './worker.js';

const scope = globalThis as unknown as {
  onmessage: ((e: { data: WorkerRequest }) => void) | null;
  postMessage(m: unknown): void;
};
const handle = workerHandler((r) => scope.postMessage(r));
scope.onmessage = (e) => handle(e.data);
