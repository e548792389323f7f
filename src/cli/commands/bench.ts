import { spawnSync } from 'node:child_process';
import { basename, join } from 'node:path';
import { type BenchMode, type BenchModel, benchMarkdown, runBench } from '../../node/bench.js';
import { parseSize } from '../../node/renderPng.js';
import { type Command, UsageError, choice, intOption, parseArgs, str } from '../args.js';
import { cliDevice, loadCage } from '../io.js';

/** The article's four models, from ../shared/meshes/models (or --models DIR). */
const BENCH_MODELS = ['suzanne', 'bigguy', 'monsterfrog', 'imrod'];

export const bench: Command = {
  name: 'bench',
  synopsis: `  bench [IN.obj ...] [--mesh NAME,...] [--models DIR] [--frames N] [--warmup N]
         [--tris N | --segments K] [--mode fixed|adaptive|both] [--animated yes|no|both]
         [--error-px E] [--size WxH] [--no-limit] [--no-peers] [--osd PATH] [--wall] [--json]
                                       the performance table: GPU pass times (timestamp
                                       queries; --wall: the wall clock), the same-device
                                       write limit, CPU peers`,
  help: `options:
  IN.obj ...              models to measure (default: the article's four, from --models DIR)
  --mesh NAME,...         models by name in --models DIR (default ../shared/meshes/models)
  --frames N, --warmup N  measured frames (median) and warm-up frames per case
  --tris N                fixed K whose output is nearest N triangles (default: the article's sizes)
  --segments K            fixed K instead
  --mode fixed|adaptive|both, --animated yes|no|both   which cases
  --error-px E, --size WxH   the adaptive cases' target error and view
  --no-limit              skip the same-device write limit
  --no-peers              skip the CPU peers; --osd PATH: the OpenSubdiv peer (build/osd_bench)
  --wall                  time by the wall clock even where timestamps exist
  --json                  the report as JSON (progress lines go to standard error)`,
  async run(argv) {
    const args = parseArgs(
      argv,
      ['mesh', 'models', 'frames', 'warmup', 'tris', 'segments', 'mode', 'animated', 'error-px', 'size', 'osd'],
      ['json', 'no-limit', 'no-peers', 'wall'],
    );
    if (args.options.has('tris') && args.options.has('segments')) throw new UsageError('--tris and --segments exclude each other');
    const dir = str(args, 'models') ?? join('..', 'shared', 'meshes', 'models');
    const files = args.positional.length
      ? args.positional
      : (str(args, 'mesh')?.split(',') ?? BENCH_MODELS).map((n) => join(dir, `${n}.obj`));
    const models: BenchModel[] = files.map((file) => ({ name: basename(file, '.obj'), cage: loadCage(file).cage }));
    const modeName = choice(args, 'mode', { fixed: 'fixed', adaptive: 'adaptive', both: 'both' } as const);
    const mode: BenchMode[] | undefined = modeName === 'both' ? ['fixed', 'adaptive'] : modeName ? [modeName] : undefined;
    const anim = choice(args, 'animated', { yes: 'yes', no: 'no', both: 'both' } as const);
    const animated = anim === 'both' ? [true, false] : anim ? [anim === 'yes'] : undefined;
    const e = str(args, 'error-px');
    if (e !== undefined && !(Number(e) > 0)) throw new UsageError(`--error-px must be a positive number of pixels, got '${e}'`);
    const size = str(args, 'size') !== undefined ? parseSize(str(args, 'size')!) : undefined;
    const osd = str(args, 'osd') ?? join('build', 'osd_bench');
    const git = spawnSync('git', ['rev-parse', '--short', 'HEAD'], { encoding: 'utf8' });
    const nd = (await cliDevice(true))!;
    try {
      const report = await runBench(nd.device, models, {
        adapterName: nd.adapterName,
        ...(args.options.has('frames') ? { frames: intOption(args, 'frames', 1, 10000) } : {}),
        ...(args.options.has('warmup') ? { warmup: intOption(args, 'warmup', 0, 10000) } : {}),
        ...(args.options.has('tris') ? { targetTris: intOption(args, 'tris', 1, 2 ** 31) } : {}),
        ...(args.options.has('segments') ? { segments: intOption(args, 'segments', 1, 1024) } : {}),
        ...(mode ? { modes: mode } : {}),
        ...(animated ? { animated } : {}),
        ...(e !== undefined ? { errorPx: Number(e) } : {}),
        ...(size ? { width: size.width, height: size.height } : {}),
        limit: !args.options.has('no-limit'),
        wall: args.options.has('wall'),
        cpuPeer: !args.options.has('no-peers'),
        ...(args.options.has('no-peers') ? {} : { osdBench: osd }),
        commit: git.status === 0 ? git.stdout.trim() : 'unknown',
        log: (line) => console.error(line),
      });
      if (args.options.has('json')) console.log(JSON.stringify(report));
      else console.log(benchMarkdown(report));
    } finally {
      nd.device.destroy();
    }
  },
};
