#!/usr/bin/env node
// The models of ../shared/meshes/models/ rendered by the CLI on the GPU (SwiftShader here),
// shaded and in the regions colouring, for docs/gpu.md ("The models"):
//   docs/img/model-<name>-shaded.png, docs/img/model-<name>-regions.png
// usage: node scripts/model-pictures.mjs   (run by `make docs`; needs dist/ and a WebGPU adapter)
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const models = join(root, '..', 'shared', 'meshes', 'models');
const cli = join(root, 'dist', 'cli', 'main.js');
// Segments per ptex face: enough to look smooth at 640×480 without a minute per picture on SwiftShader.
const MODELS = [
  ['suzanne', 6],
  ['bigguy', 6],
  ['monsterfrog', 6],
  ['armorguy', 3],
  ['imrod', 3],
];
for (const [name, K] of MODELS) {
  const file = join(models, `${name}.obj`);
  if (!existsSync(file)) {
    console.log(`skipped ${name}: ${file} is missing`);
    continue;
  }
  for (const mode of ['shaded', 'regions']) {
    const out = join(root, 'docs', 'img', `model-${name}-${mode}.png`);
    const args = [cli, 'render', file, '-o', out, '--size', '640x480', '--segments', String(K), '--force'];
    if (mode === 'regions') args.push('--color', 'regions');
    const t0 = performance.now();
    execFileSync(process.execPath, args, { stdio: ['ignore', 'ignore', 'inherit'] });
    console.log(`wrote ${out} (${((performance.now() - t0) / 1000).toFixed(1)} s)`);
  }
}
