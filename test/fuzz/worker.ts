/**
 * One fuzz worker of `make fuzz` (scripts/fuzz.mjs starts it in a worker thread through
 * boot.mjs): runs every property of properties.ts for its share of the cases, with its own
 * seed, in this thread — no process per case, no test runner — and reports to the runner:
 * `{ type: 'tally' }` every 500 cases and at the end, `{ type: 'crash' }` with fast-check's
 * report (seed, path, shrunk case) for a failing property, which then stops while the others
 * go on. Before each case it writes (property, case) into the shared `progress` words, which
 * the runner's watchdog reads: a case that never returns is a hang named by them.
 */
import { parentPort, workerData } from 'node:worker_threads';
import fc from 'fast-check';
import { PROPERTIES, Tally } from './properties.js';

const { seed, runs, long, progress } = workerData as { seed: number; runs: number; long: boolean; progress: SharedArrayBuffer };
const words = new Int32Array(progress);
const tally = new Tally();
const report = (type: string, extra: object = {}) =>
  parentPort!.postMessage({
    type,
    cases: tally.cases,
    casesBy: tally.casesBy,
    msBy: tally.msBy,
    outcomes: tally.outcomes,
    slowestMs: tally.slowestMs,
    slowest: tally.slowest,
    hangs: tally.hangs,
    ...extra,
  });
tally.onProgress = () => report('tally');
PROPERTIES.forEach((p, i) => {
  tally.property = p.name;
  tally.onCase = (index) => {
    Atomics.store(words, 0, i);
    Atomics.store(words, 1, index);
    Atomics.add(words, 2, 1);
  };
  const details = fc.check(p.make(tally, long), { numRuns: Math.max(1, Math.round(runs * p.share)), seed });
  if (details.failed) report('crash', { property: p.name, message: fc.defaultReportMessage(details) ?? String(details.errorInstance) });
});
report('done');
