import { type Command, UsageError, parseArgs } from '../args.js';
import { VERSION } from '../io.js';
import { COMMANDS } from './index.js';

export const help: Command = {
  name: 'help',
  synopsis: `  help [COMMAND]                       this text, or one command's options`,
  help: `'ccsubdiv help' lists the commands; 'ccsubdiv help COMMAND' (or 'ccsubdiv COMMAND --help') its options.`,
  run(argv) {
    const args = parseArgs(argv, [], []);
    if (args.positional.length > 1) throw new UsageError('help takes at most one command');
    const name = args.positional[0];
    if (name === undefined) console.log(usage());
    else console.log(commandUsage(findCommand(name)));
  },
};

export const version: Command = {
  name: 'version',
  synopsis: `  version                              the version`,
  help: 'Prints the version and exits.',
  run(argv) {
    parseArgs(argv, [], []);
    console.log(VERSION);
  },
};

const ALL: Command[] = [...COMMANDS, help, version];

/** The command called `name`; a UsageError for any other name. */
export function findCommand(name: string): Command {
  const c = ALL.find((x) => x.name === name);
  if (!c) throw new UsageError(`unknown command '${name}'`);
  return c;
}

/** `ccsubdiv help`: every command's synopsis. */
export function usage(): string {
  return `usage: ccsubdiv <command> [options]

commands:
${ALL.map((c) => c.synopsis).join('\n')}

refine, info, limit, tessellate and render take --boundary, --creasing, --triangles;
IN.obj - reads standard input and -o - writes standard output.
Inputs (IN.obj above): OBJ with OpenSubdiv's tags, USD text (.usda, .usd) or a .usdz whose
root layer is text (docs/formats.md); binary .usdc is refused with the usdcat command that
converts it. USD: every Mesh prim by default, --prim /PATH for the meshes at or below one
prim, --time T for time-sampled attributes. refine writes .obj or .usda; tessellate writes
.obj, .gltf (+ .bin beside it) or .glb (one glTF mesh per Mesh prim).
'ccsubdiv <command> --help' lists that command's options.
Options given on the command line override the cage's own tags.`;
}

/** `ccsubdiv COMMAND --help`. */
export function commandUsage(c: Command): string {
  return `usage: ccsubdiv ${c.synopsis.trimStart()}\n\n${c.help}`;
}
