/**
 * A worker thread of CpuThreads (src/node/cpuThreads.ts): the messages of src/cpu/worker.ts
 * over Node's worker_threads.
 */
import { parentPort } from 'node:worker_threads';
import { type WorkerRequest, workerHandler } from '../cpu/worker.js';

const handle = workerHandler((r) => parentPort!.postMessage(r));
parentPort!.on('message', (m: WorkerRequest) => handle(m));
