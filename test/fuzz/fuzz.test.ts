/**
 * The short fuzz pass of `make test`: every property of properties.ts for 150 cases, with a
 * fixed seed so that CI cannot go red by chance (fast-check prints the seed and the shrunk case
 * of any failure). `make fuzz` (scripts/fuzz.mjs) runs the same properties for many more cases
 * with a fresh seed, in worker threads (worker.ts).
 */
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { PROPERTIES, Tally } from './properties.js';

const RUNS = 150;
const SEED = 20261212;
const tally = new Tally();

describe('fuzz', () => {
  for (const p of PROPERTIES) {
    // A loaded machine: the random topologies take 20 s here at load 20 (each case compiles a descent).
    it(`${p.name}: every case succeeds or ends in a CcError`, { timeout: 300_000 }, () => {
      tally.property = p.name;
      fc.assert(p.make(tally, false), { numRuns: Math.max(20, Math.round(RUNS * p.share)), seed: SEED });
      expect(tally.casesBy[p.name]).toBeGreaterThan(0);
    });
  }
});

it('fuzz outcomes: most cases get all the way through', () => {
  const total = Object.values(tally.outcomes).reduce((a, b) => a + b, 0);
  console.log(`fuzz: ${total} cases (seed ${SEED}), outcomes ${JSON.stringify(tally.outcomes)}`);
  expect(tally.outcomes.crash ?? 0).toBe(0);
  // Inputs are built to be mostly valid: if nearly everything errors out, the fuzzer tests nothing.
  expect(tally.outcomes.ok ?? 0).toBeGreaterThan(total / 3);
});
