/**
 * The CLI's shared argument parsing: `--key value`, `--key=value`, `-o value`, bare flags;
 * every mistake is a `UsageError` (exit 2, one line). The commands (commands/*.ts) declare which
 * options take values and which are flags.
 */
import type { SubdivisionOptions } from '../mesh/cage.js';

/** Bad usage: exit status 2, the message and a pointer to the command's help. */
export class UsageError extends Error {}

export interface Args {
  positional: string[];
  options: Map<string, string | true>;
}

/** One command of `ccsubdiv`: its name, one line for `ccsubdiv help`, its usage text, and what it does. */
export interface Command {
  name: string;
  /** The command's lines in `ccsubdiv help` (synopsis and description, indented as the list shows them). */
  synopsis: string;
  /** `ccsubdiv <name> --help`: the synopsis, then each option. */
  help: string;
  run(argv: string[]): Promise<void> | void;
}

/** `--key value`, `--key=value`, `-o value`, bare `--flag`s listed in `flags`; `-` alone is a positional (standard input). */
export function parseArgs(argv: string[], valued: string[], flags: string[]): Args {
  const positional: string[] = [];
  const options = new Map<string, string | true>();
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i]!;
    if (a === '--') {
      positional.push(...argv.slice(i + 1));
      break;
    }
    if (a.startsWith('-') && a !== '-') {
      let key = a.replace(/^--?/, '');
      let value: string | undefined;
      const eq = key.indexOf('=');
      if (eq >= 0) {
        value = key.slice(eq + 1);
        key = key.slice(0, eq);
      }
      if (flags.includes(key)) {
        if (value !== undefined) throw new UsageError(`--${key} takes no value`);
        options.set(key, true);
      } else if (valued.includes(key)) {
        if (value === undefined) {
          value = argv[++i];
          if (value === undefined) throw new UsageError(`${a} needs a value`);
        }
        options.set(key, value);
      } else {
        throw new UsageError(`unknown option ${a}`);
      }
    } else {
      positional.push(a);
    }
  }
  return { positional, options };
}

/** Whether `argv` asks for help (`--help` or `-h` before any `--`). */
export function wantsHelp(argv: string[]): boolean {
  const end = argv.indexOf('--');
  return (end < 0 ? argv : argv.slice(0, end)).some((a) => a === '--help' || a === '-h');
}

export function str(args: Args, key: string): string | undefined {
  const v = args.options.get(key);
  return typeof v === 'string' ? v : undefined;
}

export function intOption(args: Args, key: string, min: number, max: number, fallback?: number): number {
  const v = str(args, key);
  if (v === undefined) {
    if (fallback === undefined) throw new UsageError(`--${key} is required`);
    return fallback;
  }
  if (!/^\d+$/.test(v) || +v < min || +v > max) throw new UsageError(`--${key} must be an integer from ${min} to ${max}, got '${v}'`);
  return +v;
}

export function choice<T extends string>(args: Args, key: string, map: Record<string, T>): T | undefined {
  const v = str(args, key);
  if (v === undefined) return undefined;
  const r = map[v];
  if (r === undefined) throw new UsageError(`--${key} must be one of ${Object.keys(map).join(', ')}, got '${v}'`);
  return r;
}

/** USD inputs: --time T (time-sampled attributes), --prim /PATH (the meshes at or below one prim). */
export const INPUT_OPTIONS = ['time', 'prim'];

/** The options every cage-reading command takes: --boundary, --creasing, --triangles, and USD's --time, --prim. */
export const SUBDIVISION_OPTIONS = ['boundary', 'creasing', 'triangles', ...INPUT_OPTIONS];

/** --time and --prim as readCage takes them. */
export function inputOptions(args: Args): { time?: number; prim?: string } {
  const t = str(args, 'time');
  if (t !== undefined && !(t.trim() !== '' && Number.isFinite(Number(t))))
    throw new UsageError(`--time must be a number (a time code), got '${t}'`);
  const prim = str(args, 'prim');
  return { ...(t !== undefined ? { time: Number(t) } : {}), ...(prim !== undefined ? { prim } : {}) };
}

/** --boundary, --creasing, --triangles: they override the cage's own tags. */
export function overrides(args: Args): Partial<SubdivisionOptions> {
  const o: Partial<SubdivisionOptions> = {};
  const b = choice(args, 'boundary', {
    none: 'none',
    edge: 'edge-only',
    'edge-only': 'edge-only',
    'edge-and-corner': 'edge-and-corner',
  } as const);
  const c = choice(args, 'creasing', { uniform: 'uniform', normal: 'uniform', chaikin: 'chaikin' } as const);
  const t = choice(args, 'triangles', { catmark: 'catmark', smooth: 'smooth' } as const);
  if (b) o.boundary = b;
  if (c) o.creasing = c;
  if (t) o.triangles = t;
  return o;
}

export function oneInput(args: Args, command: string): string {
  if (args.positional.length !== 1) throw new UsageError(`${command} takes exactly one input file (- for standard input)`);
  return args.positional[0]!;
}

/** -o / --output, required: `what` names the kind of file in the message. */
export function outputOption(args: Args, command: string, what: string): string {
  const out = str(args, 'o') ?? str(args, 'output');
  if (out === undefined) throw new UsageError(`${command} needs an output file: -o ${what} (or -o - for standard output)`);
  return out;
}

/** The lines every command's help ends with. */
export const SUBDIVISION_HELP = `  --boundary none|edge|edge-and-corner   boundary interpolation (overrides the cage's tag)
  --creasing uniform|chaikin             crease rule
  --triangles catmark|smooth             triangle subdivision rule
  --time T                               USD: read time-sampled attributes at time code T
  --prim /PATH                           USD: only the Mesh prims at or below /PATH`;
