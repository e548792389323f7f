import { LimitEvaluator } from '../../eval/limit.js';
import { CcError } from '../../mesh/errors.js';
import { inputName, readTextFile } from '../../node/files.js';
import { buildPlan } from '../../plan/plan.js';
import {
  type Command,
  SUBDIVISION_HELP,
  SUBDIVISION_OPTIONS,
  UsageError,
  intOption,
  oneInput,
  outputOption,
  overrides,
  parseArgs,
  str,
} from '../args.js';
import { loadCage, printWarnings, writeOutput } from '../io.js';

function num(x: number): string {
  return Number.isNaN(x) ? 'nan' : String(x);
}

export const limit: Command = {
  name: 'limit',
  synopsis: `  limit IN.obj (--grid N | --samples FILE) -o OUT.txt
                                       limit positions and normals, one line per sample:
                                       ptexFace u v x y z nx ny nz`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  --grid N                N×N samples per ptex face (2 to 1025), u and v from 0 to 1
  --samples FILE          'ptexFace u v' per line (# comments; - reads standard input)
  -o, --output OUT.txt    the samples (- writes standard output)
  --force                 replace OUT.txt if it exists
${SUBDIVISION_HELP}`,
  run(argv) {
    const args = parseArgs(argv, ['grid', 'samples', 'o', 'output', ...SUBDIVISION_OPTIONS], ['force']);
    const input = oneInput(args, 'limit');
    const out = outputOption(args, 'limit', 'OUT.txt');
    const samplesFile = str(args, 'samples');
    if ((samplesFile === undefined) === (str(args, 'grid') === undefined))
      throw new UsageError('limit needs exactly one of --grid N and --samples FILE');
    if (samplesFile === '-' && input === '-') throw new UsageError('the cage and --samples cannot both read standard input');
    const grid = samplesFile === undefined ? intOption(args, 'grid', 2, 1025) : 0;
    const { cage, warnings, name } = loadCage(input, args);
    printWarnings(warnings, name);
    const options = { ...cage.options, ...overrides(args) };
    const plan = buildPlan(cage, { ...options, file: name });
    const evaluator = new LimitEvaluator(plan, cage.positions);
    const lines: string[] = [];
    const o = new Float64Array(12);
    const emit = (p: number, u: number, v: number) => {
      const ok = evaluator.evaluate(p, u, v, o);
      const vals = ok ? [o[0]!, o[1]!, o[2]!, o[9]!, o[10]!, o[11]!] : [NaN, NaN, NaN, NaN, NaN, NaN];
      lines.push(`${p} ${num(u)} ${num(v)} ${vals.map(num).join(' ')}`);
    };
    if (samplesFile !== undefined) {
      const text = readTextFile(samplesFile);
      text.split(/\r?\n/).forEach((line, i) => {
        const t = line.trim();
        if (!t || t.startsWith('#')) return;
        const parts = t.split(/\s+/);
        const p = Number(parts[0]);
        const u = Number(parts[1]);
        const v = Number(parts[2]);
        if (
          parts.length !== 3 ||
          !Number.isInteger(p) ||
          p < 0 ||
          p >= evaluator.numPtexFaces ||
          !(u >= 0 && u <= 1) ||
          !(v >= 0 && v <= 1)
        ) {
          throw new CcError(
            'parse',
            `expected 'ptexFace u v' with 0 <= ptexFace < ${evaluator.numPtexFaces} and u, v in [0, 1], got '${t}'`,
            { file: inputName(samplesFile), line: i + 1 },
          );
        }
        emit(p, u, v);
      });
    } else {
      for (let p = 0; p < evaluator.numPtexFaces; p++) {
        for (let j = 0; j < grid; j++) for (let i = 0; i < grid; i++) emit(p, i / (grid - 1), j / (grid - 1));
      }
    }
    const text = lines.join('\n') + (lines.length ? '\n' : '');
    if (writeOutput(out, text, { force: args.options.has('force'), protect: [input, ...(samplesFile ? [samplesFile] : [])] })) return;
    console.log(`${out}: ${lines.length} samples`);
  },
};
