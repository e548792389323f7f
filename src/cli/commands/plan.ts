/**
 * `ccsubdiv plan IN.obj -o OUT.ccplan`: bakes the cage's plan and compiled descent into a
 * `.ccplan` file (src/plan/planFile.ts), which the library's loadPlan and the viewer open
 * without building either again.
 */
import { performance } from 'node:perf_hooks';
import type { SubdivisionOptions } from '../../mesh/cage.js';
import { CcError } from '../../mesh/errors.js';
import { bakePlan, serializePlan } from '../../plan/planFile.js';
import { readObjFile, writeTextFile } from '../../node/files.js';
import { buildTopology } from '../../topology/build.js';

export const PLAN_USAGE = `  plan IN.obj -o OUT.ccplan [--boundary …] [--creasing …] [--triangles …]
         [--finest-level N] [--force]
                                       bake the cage's plan and GPU tables into a .ccplan
                                       file (loadPlan, the viewer: no plan build on load)`;

const VALUED = ['o', 'out', 'boundary', 'creasing', 'triangles', 'finest-level'];
/** The other commands' spellings (main.ts `overrides`). */
const CHOICES: Record<string, Record<string, string>> = {
  boundary: { none: 'none', edge: 'edge-only', 'edge-only': 'edge-only', 'edge-and-corner': 'edge-and-corner' },
  creasing: { uniform: 'uniform', normal: 'uniform', chaikin: 'chaikin' },
  triangles: { catmark: 'catmark', smooth: 'smooth' },
};

/** Runs the command; returns the summary line it printed. Errors are CcErrors (kind 'option' for bad arguments). */
export function cmdPlan(argv: string[], version: string): string {
  const positional: string[] = [];
  const opts = new Map<string, string | true>();
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i]!;
    if (a === '--force') {
      opts.set('force', true);
      continue;
    }
    if (!a.startsWith('-') || a === '-') {
      positional.push(a);
      continue;
    }
    let key = a.replace(/^--?/, '');
    let value: string | undefined;
    const eq = key.indexOf('=');
    if (eq >= 0) [key, value] = [key.slice(0, eq), key.slice(eq + 1)];
    if (!VALUED.includes(key)) throw new CcError('option', `plan: unknown option ${a} (see 'ccsubdiv help')`);
    value ??= argv[++i];
    if (value === undefined) throw new CcError('option', `plan: ${a} needs a value`);
    opts.set(key === 'out' ? 'o' : key, value);
  }
  if (positional.length !== 1) throw new CcError('option', `plan: give one input OBJ file (got ${positional.length}); usage: ccsubdiv plan IN.obj -o OUT.ccplan`);
  const input = positional[0]!;
  const output = opts.get('o');
  if (typeof output !== 'string') throw new CcError('option', 'plan: -o OUT.ccplan is required');
  const overrides: Partial<SubdivisionOptions> = {};
  for (const [key, allowed] of Object.entries(CHOICES)) {
    const v = opts.get(key);
    if (v === undefined) continue;
    if (typeof v !== 'string' || !Object.hasOwn(allowed, v)) throw new CcError('option', `plan: --${key} must be one of ${Object.keys(allowed).join(', ')}, got '${String(v)}'`);
    (overrides as Record<string, string>)[key] = allowed[v]!;
  }
  let finestLevel: number | undefined;
  const fl = opts.get('finest-level');
  if (fl !== undefined) {
    finestLevel = Number(fl);
    if (!Number.isInteger(finestLevel) || finestLevel < 1 || finestLevel > 16) throw new CcError('option', `plan: --finest-level must be an integer from 1 to 16, got '${String(fl)}'`);
  }
  const { cage: read, warnings } = readObjFile(input);
  for (const w of warnings) console.error(`ccsubdiv: ${input}:${w.line}: warning: ${w.message}`);
  const cage = { ...read, options: { ...read.options, ...overrides } };
  buildTopology(cage, { file: input }); // validates the cage, errors naming the file
  const t0 = performance.now();
  const baked = bakePlan(cage, { file: input, ...(finestLevel !== undefined ? { finestLevel } : {}) });
  const bakeMs = performance.now() - t0;
  const bytes = serializePlan(baked, `ccsubdiv ${version}`);
  writeTextFile(output, bytes, { force: opts.get('force') === true, protect: [input] });
  const line = `${output}: ${bytes.length} bytes (plan and descent of ${input}, built in ${bakeMs.toFixed(0)} ms)`;
  console.log(line);
  return line;
}
