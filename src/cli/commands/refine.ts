import { performance } from 'node:perf_hooks';
import { buildUVCage, hasUVs, parseFaceVarying, refineUV } from '../../refine/faceVarying.js';
import { refinedCage } from '../../refine/output.js';
import { refineUniform } from '../../refine/uniform.js';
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
import { VERSION, cageOutputFormat, loadCage, printWarnings, writeMesh } from '../io.js';

export const refine: Command = {
  name: 'refine',
  synopsis: `  refine IN.obj --level N -o OUT.obj   uniform Catmull-Clark refinement (OpenSubdiv-exact)
         [--boundary none|edge|edge-and-corner] [--creasing uniform|chaikin]
         [--triangles catmark|smooth] [--force]
         [--uv-interpolation MODE] [--no-uvs]
                                       a cage with vt: the refined UVs as vt, faces v/vt`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  --level N               refinement level, 0 to 8
  -o, --output OUT.obj    the refined mesh (- writes standard output)
  --force                 replace OUT.obj if it exists
  --uv-interpolation MODE face-varying rule for the UVs (none|corners-only|corners-plus1|
                          corners-plus2|boundaries|all or 0..5; default: the file's tag)
  --no-uvs                leave the UVs out
${SUBDIVISION_HELP}`,
  run(argv) {
    const args = parseArgs(argv, ['level', 'o', 'output', ...SUBDIVISION_OPTIONS, 'uv-interpolation'], ['force', 'no-uvs']);
    const input = oneInput(args, 'refine');
    const level = intOption(args, 'level', 0, 8);
    const out = outputOption(args, 'refine', 'OUT.obj');
    cageOutputFormat(out); // .obj or .usda: an unknown extension fails before the work
    const { cage, warnings, name } = loadCage(input, args);
    printWarnings(warnings, name);
    const t0 = performance.now();
    const r = refineUniform(cage, level, { ...overrides(args), file: name });
    const ms = performance.now() - t0;
    printWarnings(
      r.warnings.map((message) => ({ message })),
      name,
    );
    const uvName = str(args, 'uv-interpolation');
    const withUVs = hasUVs(cage) && !args.options.has('no-uvs');
    if (!hasUVs(cage) && uvName !== undefined)
      throw new UsageError(`--uv-interpolation needs a cage with texture coordinates (${name} has none)`);
    const uvR = withUVs
      ? refineUV(
          buildUVCage({ ...cage, options: r.options }, { ...(uvName !== undefined ? { mode: parseFaceVarying(uvName) } : {}), file: name }),
          level,
        )
      : undefined;
    const refined = refinedCage(r, level, uvR);
    const header = `ccsubdiv ${VERSION}: ${name} refined to level ${level} (boundary ${r.options.boundary}, creasing ${r.options.creasing}, triangles ${r.options.triangles})`;
    if (writeMesh(out, refined, { header }, { force: args.options.has('force'), protect: [input] })) return;
    const nF = refined.faceOffsets.length - 1;
    const uvNote = refined.uvs ? `, ${refined.uvs.length / 2} UVs` : '';
    console.log(`${out}: ${refined.positions.length / 3} vertices, ${nF} faces${uvNote} (level ${level}, ${ms.toFixed(1)} ms)`);
  },
};
