// Mutation testing (issue 26): Stryker over the CPU core — the rules, refinement, plan,
// evaluators and tessellators — with the vitest runner, `make mutation` (not part of
// `make test`: hours on a 2-core machine). One module per run: `MUTATE=rules make mutation`.
// Only the CPU tests that can see a module run against its mutants (vitest.mutation.config.ts);
// per-test coverage then narrows each mutant to the tests that execute it.
const MODULES = ['rules', 'refine', 'plan', 'eval', 'tess'];
const modules = (process.env.MUTATE ?? MODULES.join(',')).split(',').filter(Boolean);
for (const m of modules) if (!MODULES.includes(m)) throw new Error(`MUTATE: unknown module ${m} (one of ${MODULES.join(', ')})`);
const name = modules.join('+');

/** @type {import('@stryker-mutator/api/core').PartialStrykerOptions} */
export default {
  testRunner: 'vitest',
  vitest: { configFile: 'vitest.mutation.config.ts' },
  plugins: ['@stryker-mutator/vitest-runner'],
  mutate: modules.map((m) => `src/${m}/**/*.ts`),
  coverageAnalysis: 'perTest',
  concurrency: Number(process.env.MUTATION_CONCURRENCY ?? 1),
  // A mutant's limit is 3× its tests' own time plus this. An endless loop counts as detected
  // either way; at 60 s the ~100 loop mutants of src/refine alone cost over an hour and a half.
  timeoutMS: 5_000,
  dryRunTimeoutMinutes: 90,
  timeoutFactor: 3,
  reporters: ['clear-text', 'progress', 'json', 'html'],
  jsonReporter: { fileName: `build/mutation/${name}.json` },
  htmlReporter: { fileName: `build/mutation/${name}.html` },
  // In place, not in a sandbox copy: the tests find ../shared/meshes and build/osd_harness
  // relative to the checkout. Stryker restores the sources when it ends (do not edit them meanwhile).
  inPlace: true,
  // vitest does not type-check, so no `// @ts-nocheck` is needed (in place it would be written into every file).
  disableTypeChecks: false,
  tempDirName: 'build/stryker-tmp',
  cleanTempDir: 'always',
  thresholds: { high: 90, low: 80, break: null },
};
