#!/usr/bin/env node
// The article's performance table, measured here: `ccsubdiv bench --json` (src/node/bench.ts) on
// suzanne, bigguy, monsterfrog and imrod — GPU pass times from timestamp queries, the same-device
// write limit, and the CPU peers (OpenSubdiv through build/osd_bench, this project's CPU
// evaluator) in the same run. Prints the tables, writes the JSON to build/bench.json and
// rewrites two sections of docs/benchmarks.md: "GPU passes" (this run) and "From the literature"
// (the article's, Edge-Friend's and DV21's numbers, other hardware).
//
// usage: node bench/gpu.mjs [--no-doc] [any `ccsubdiv bench` option, e.g. --frames 5 --tris 1000000]
import { spawnSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const writeDoc = !argv.includes('--no-doc');
const passThrough = argv.filter((a) => a !== '--no-doc');
const { benchMarkdown } = await import('../dist/node/bench.js');

const t0 = Date.now();
const r = spawnSync(process.execPath, [join(root, 'dist', 'cli', 'main.js'), 'bench', '--json', ...passThrough], {
  cwd: root,
  encoding: 'utf8',
  stdio: ['ignore', 'pipe', 'inherit'],
  maxBuffer: 64 << 20,
});
if (r.status !== 0) {
  console.error(`bench/gpu: ccsubdiv bench failed (exit ${r.status})`);
  process.exit(1);
}
const report = JSON.parse(r.stdout);
mkdirSync(join(root, 'build'), { recursive: true });
writeFileSync(join(root, 'build', 'bench.json'), `${JSON.stringify(report, null, 1)}\n`);
const tables = benchMarkdown(report);
console.log(tables);
console.error(`bench/gpu: ${((Date.now() - t0) / 1000).toFixed(0)} s; JSON in build/bench.json`);

if (writeDoc) {
  const path = join(root, 'docs', 'benchmarks.md');
  const sizes = report.swiftshader
    ? "Output size: about 0.3 M triangles per model (SwiftShader manages a few hundred triangles per ms on this machine; the article's 10–16 M would take about a minute a frame). On a GPU the default is the article's own size per model."
    : "Output size: the article's (10–16 M triangles per model).";
  replaceSection(
    path,
    'GPU passes (`ccsubdiv bench`)',
    `${tables}

${sizes} Fixed mode picks the K whose output is nearest the target (\`--tris\`, or \`--segments K\`); adaptive mode frames the model (docs/architecture.md's camera) at the view size and error shown. "animated" = the subdivision pass runs every frame (the cage moves); "no" = it ran once and each frame is the tessellation pass alone. tri/ms = output triangles / (subdivision + tessellation). "of write limit" = our tessellation's bytes per ms over the faster of the two same-device limits below. Written by \`bench/gpu.mjs\` (\`make bench\`; \`ccsubdiv bench --json\` for machines, saved as build/bench.json).`,
  );
  replaceSection(
    path,
    'From the literature (other hardware)',
    `Not measured here: numbers published by others, on their hardware, for reference only.

The article (this project's source), NVIDIA RTX 3070, compute cost of the two passes (not rendering):

| mesh | output tris | subdivision | tessellation | sub + tess | tri/ms |
| --- | ---: | ---: | ---: | ---: | ---: |
| suzanne | 15.9M | 0.037 ms | 3.368 ms | 3.405 ms | ≈ 4,670,000 |
| bigguy | 11.9M | 0.025 ms | 2.171 ms | 2.196 ms | 5,424,954 |
| monsterfrog | 10.6M | 0.028 ms | 2.014 ms | 2.042 ms | ≈ 5,190,000 |
| imrod | 14.2M | 0.139 ms | 3.243 ms | 3.382 ms | 4,207,597 |

(tri/ms for bigguy and imrod as the article states them; for suzanne and monsterfrog computed from its table.)

Edge-Friend (Kuth, Bürger, Wand, Stamminger, *Edge-Friend: Fast and Deterministic Catmull–Clark Subdivision Surfaces*, CGF 42(8), 2023) and DV21 (Dupuy, Vanhoey, *A Halfedge Refinement Rule for Parallel Catmull–Clark Subdivision*, HPG 2021), both on an NVIDIA RTX 4080, as quoted by the article from the Edge-Friend paper:

| mesh | implementation | hardware | tri/ms |
| --- | --- | --- | ---: |
| bigguy | Edge-Friend | RTX 4080 | 11,101,308 |
| bigguy | DV21 | RTX 4080 | 2,984,523 |
| bigguy | the article (adaptive compute) | RTX 3070 | 5,424,954 |
| imrod | Edge-Friend | RTX 4080 | 10,820,778 |
| imrod | DV21 | RTX 4080 | 2,915,844 |
| imrod | the article (adaptive compute) | RTX 3070 | 4,207,597 |

Not found for suzanne and monsterfrog (the Edge-Friend numbers the article quotes cover Big Guy and Imrod only). Targets of this project on an H100-class GPU: ≥ 30 M tri/ms on bigguy and imrod, subdivision pass < 0.05 ms on bigguy.`,
  );
  console.error('wrote docs/benchmarks.md');
}
