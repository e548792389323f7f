/**
 * `ccsubdiv plan IN.obj -o OUT.ccplan`: bakes the cage's plan and compiled descent into a
 * `.ccplan` file (src/plan/planFile.ts), which the library's loadPlan and the viewer open
 * without building either again.
 */
import { performance } from 'node:perf_hooks';
import { bakePlan, serializePlan } from '../../plan/planFile.js';
import { buildTopology } from '../../topology/build.js';
import { type Command, SUBDIVISION_HELP, SUBDIVISION_OPTIONS, intOption, oneInput, outputOption, overrides, parseArgs } from '../args.js';
import { VERSION, loadCage, printWarnings, writeOutput } from '../io.js';

export const plan: Command = {
  name: 'plan',
  synopsis: `  plan IN.obj -o OUT.ccplan [--finest-level N] [--force]
                                       bake the cage's plan and GPU tables into a .ccplan
                                       file (loadPlan, the viewer: no plan build on load)`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  -o OUT.ccplan           the baked plan (versioned, checksummed binary; - for standard output)
  --finest-level N        finest level of the ring iteration, 1 to 16 (default 8)
  --force                 replace an existing output file
${SUBDIVISION_HELP}`,
  run(argv) {
    const args = parseArgs(argv, ['o', 'output', 'finest-level', ...SUBDIVISION_OPTIONS], ['force']);
    const input = oneInput(args, 'plan');
    const out = outputOption(args, 'plan', 'OUT.ccplan');
    const finestLevel = args.options.has('finest-level') ? intOption(args, 'finest-level', 1, 16) : undefined;
    const { cage: read, warnings, name } = loadCage(input);
    printWarnings(warnings, name);
    const cage = { ...read, options: { ...read.options, ...overrides(args) } };
    printWarnings(
      buildTopology(cage, { file: name }).warnings.map((message) => ({ message })),
      name,
    );
    const t0 = performance.now();
    const baked = bakePlan(cage, { file: name, ...(finestLevel !== undefined ? { finestLevel } : {}) });
    const bakeMs = performance.now() - t0;
    const bytes = serializePlan(baked, `ccsubdiv ${VERSION}`);
    const toStdout = writeOutput(out, bytes, { force: args.options.has('force'), protect: [input] });
    if (!toStdout) console.log(`${out}: ${bytes.length} bytes (plan and descent of ${name}, built in ${bakeMs.toFixed(0)} ms)`);
  },
};
