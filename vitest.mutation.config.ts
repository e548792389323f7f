// The tests `make mutation` runs against the mutants (stryker.config.mjs): the CPU tests of the
// mutated layers and the conformance tests that compare them with OpenSubdiv — no GPU, browser,
// CLI or package tests (they add minutes per mutant and see these modules only through them).
import { defineConfig } from 'vitest/config';
import base from './vitest.config.js';

// Not mergeConfig: it would append this include list to the base's instead of replacing it.
export default defineConfig({
  ...base,
  test: {
    ...base.test,
    include: [
      'test/rules/**/*.test.ts',
      'test/topology/**/*.test.ts',
      'test/refine/**/*.test.ts',
      'test/plan/**/*.test.ts',
      'test/eval/**/*.test.ts',
      'test/tess/**/*.test.ts',
      'test/conformance/{refine,limit,tags,fvar,fvar-cases,extreme}.test.ts',
    ],
  },
});
