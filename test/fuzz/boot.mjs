// A worker thread of `make fuzz` runs TypeScript (worker.ts and the sources it imports) through
// tsx, registered here: a worker does not inherit the --import of its parent.
import { workerData } from 'node:worker_threads';
import { register } from 'tsx/esm/api';

register();
await import(workerData.module);
