// The tests `make mutation` runs against the mutants (stryker.config.mjs): for each mutated
// module, its own CPU tests and the OpenSubdiv conformance tests that check it (refine: its
// own tests only, see below) — no GPU, browser, CLI or package tests (they add minutes per
// mutant and see these modules only through the ones listed). MUTATE (as stryker.config.mjs
// reads it) picks the modules.
import { defineConfig } from 'vitest/config';
import base from './vitest.config.js';

const TESTS: Record<string, string[]> = {
  rules: ['test/rules', 'test/refine/refine.test.ts', 'test/conformance/refine.test.ts', 'test/conformance/tags.test.ts'],
  // Its own tests only: with the conformance files (refine, tags, fvar, fvar-cases) every
  // surviving mutant of refineLevel.ts costs ~90 s of OpenSubdiv runs and the module over 3 h
  // here (docs/robustness.md); the unit tests hold refine's exact values themselves.
  refine: ['test/refine'],
  plan: ['test/plan', 'test/eval/{limit,descent}.test.ts', 'test/conformance/{limit,extreme}.test.ts'],
  eval: ['test/eval', 'test/conformance/{limit,extreme}.test.ts'],
  tess: ['test/tess'],
};
const modules = (process.env.MUTATE ?? Object.keys(TESTS).join(',')).split(',').filter(Boolean);
// MUTATION_TESTS (comma-separated files or folders) replaces the module's list: a file's own
// tests, for a run over one file (`--mutate`) whose module's tests take minutes per mutant.
const chosen = process.env.MUTATION_TESTS?.split(',').filter(Boolean) ?? modules.flatMap((m) => TESTS[m] ?? []);
const include = [...new Set(chosen)].map((t) => (t.endsWith('.ts') ? t : `${t}/**/*.test.ts`));

// Not mergeConfig: it would append this include list to the base's instead of replacing it.
// CCSUBDIV_MUTATION: the loops over every shared shape run a sample (test/helpers.ts mutationSample).
export default defineConfig({ ...base, test: { ...base.test, include, env: { ...base.test?.env, CCSUBDIV_MUTATION: '1' } } });
