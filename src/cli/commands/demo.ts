import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { performance } from 'node:perf_hooks';
import { LimitEvaluator } from '../../eval/limit.js';
import { BUILTIN_CAGES } from '../../mesh/builtin.js';
import { makeCage } from '../../mesh/cage.js';
import { buildPlan, planStats } from '../../plan/plan.js';
import { refinedCage } from '../../refine/output.js';
import { refineUniform } from '../../refine/uniform.js';
import { tessellateUniform } from '../../tess/uniform.js';
import { type Command, UsageError, intOption, parseArgs, str } from '../args.js';
import { VERSION, writeMesh } from '../io.js';

export const demo: Command = {
  name: 'demo',
  synopsis: `  demo [--out DIR] [--level N]         refine the built-in cages, tessellate their limit surfaces, report`,
  help: `options:
  --out DIR               where the OBJ files go (default build/demo; replaced)
  --level N               refinement level, 1 to 6 (default 3)`,
  run(argv) {
    const args = parseArgs(argv, ['out', 'level'], []);
    if (args.positional.length) throw new UsageError('demo takes no input file');
    const dir = str(args, 'out') ?? join('build', 'demo');
    const level = intOption(args, 'level', 1, 6, 3);
    mkdirSync(dir, { recursive: true });
    console.log(`ccsubdiv ${VERSION} demo: the built-in cages, refined to level ${level} (float64 reference refiner)`);
    console.log('and their exact limit surfaces from the patch plan (8×8 per ptex face, watertight)\n');
    console.log(`cage          cage V cage F | level-${level} F  ms | plan: patches rings bytes   ms | limit tris   ms  files`);
    for (const [name, make] of Object.entries(BUILTIN_CAGES)) {
      const cage = make();
      let t0 = performance.now();
      const r = refineUniform(cage, level);
      const refineMs = performance.now() - t0;
      const refined = refinedCage(r, level);
      const file = join(dir, `${name}-level${level}.obj`);
      writeMesh(file, refined, { header: `ccsubdiv demo: built-in cage '${name}' refined to level ${level}` }, { force: true });
      t0 = performance.now();
      const plan = buildPlan(cage);
      const planMs = performance.now() - t0;
      const stats = planStats(plan);
      t0 = performance.now();
      const mesh = tessellateUniform(plan, plan.base, new LimitEvaluator(plan, cage.positions), 8);
      const tessMs = performance.now() - t0;
      const tris: number[][] = [];
      for (let i = 0; i < mesh.triangles.length; i += 3) tris.push([mesh.triangles[i]!, mesh.triangles[i + 1]!, mesh.triangles[i + 2]!]);
      const limitFile = join(dir, `${name}-limit.obj`);
      writeMesh(
        limitFile,
        makeCage(mesh.positions, tris),
        { normals: mesh.normals, header: `ccsubdiv demo: limit surface of built-in cage '${name}'` },
        { force: true },
      );
      const cols = [
        name.padEnd(13),
        String(cage.positions.length / 3).padStart(6),
        String(cage.faceOffsets.length - 1).padStart(6),
        '|',
        String(refined.faceOffsets.length - 1).padStart(9),
        refineMs.toFixed(1).padStart(5),
        '|',
        String(stats.patches).padStart(13),
        String(stats.rings).padStart(5),
        String(stats.bytes).padStart(6),
        planMs.toFixed(1).padStart(5),
        '|',
        String(tris.length).padStart(10),
        tessMs.toFixed(1).padStart(5),
        ` ${file}, ${limitFile}`,
      ];
      console.log(cols.join(' '));
    }
    console.log(`\nNext: ccsubdiv info ${join(dir, `creased-cube-level${level}.obj`)}, or open the *-limit.obj files in any viewer.`);
  },
};
