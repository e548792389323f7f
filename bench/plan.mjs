#!/usr/bin/env node
// Plan build speed and size: our buildPlan (compiled dist/) next to OpenSubdiv's adaptive
// PatchTableFactory + StencilTableFactory (isolation 10, Gregory end caps, double; the C++
// harness in test/conformance/) for the same mesh, in the same run. Medians after warm-up.
// Prints a table and rewrites the "Patch plan (CPU)" section of docs/benchmarks.md.
//
// usage: node bench/plan.mjs [--reps N] [--no-doc] [MODEL.obj ...]
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { cpus } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { parseObj } from '../dist/mesh/obj.js';
import { buildPlan, planBytes } from '../dist/plan/plan.js';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const harness = join(root, 'build', 'osd_harness');
const argv = process.argv.slice(2);
let reps = 5;
let writeDoc = true;
const files = [];
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--reps') reps = Number(argv[++i]);
  else if (argv[i] === '--no-doc') writeDoc = false;
  else files.push(argv[i]);
}
if (!files.length) {
  const dir = join(root, '..', 'shared', 'meshes', 'models');
  for (const f of existsSync(dir) ? readdirSync(dir).sort() : []) if (f.endsWith('.obj')) files.push(join(dir, f));
}
if (!files.length || !existsSync(harness)) {
  console.error('bench/plan: needs ../shared/meshes/models and build/osd_harness (run `make bench`)');
  process.exit(1);
}

const rows = [];
for (const file of files) {
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  let plan = buildPlan(cage); // warm-up
  const times = [];
  for (let r = 0; r < reps; r++) {
    const t0 = performance.now();
    plan = buildPlan(cage);
    times.push(performance.now() - t0);
  }
  const osd = JSON.parse(execFileSync(harness, ['plantime', file, '--reps', String(reps)], { encoding: 'utf8', maxBuffer: 1 << 24 }));
  const ours = median(times);
  const bytes = planBytes(plan);
  const osdBytes = osd.patchTableBytes + osd.stencilTableBytes;
  rows.push({ mesh: basename(file, '.obj'), faces: cage.faceOffsets.length - 1, ours, osdMs: osd.totalMs, bytes, osdBytes });
  console.error(`  ${basename(file)}: ours ${ours.toFixed(1)} ms ${bytes} B, OpenSubdiv ${osd.totalMs.toFixed(1)} ms ${osdBytes} B`);
}
const commit = commitOf(root);
const mb = (b) => (b / 1e6).toFixed(2);
const header = `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commit}, ${cpus()[0]?.model ?? 'CPU'} × ${cpus().length}, Node ${process.version}, OpenSubdiv 3.5. CPU only, single thread.`;
const table = [
  '| mesh | cage faces | ccsubdiv plan ms | OpenSubdiv ms | time ratio | ccsubdiv MB | OpenSubdiv MB | size ratio |',
  '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
  ...rows.map(
    (r) =>
      `| ${r.mesh} | ${r.faces} | ${r.ours.toFixed(1)} | ${r.osdMs.toFixed(1)} | ${(r.ours / r.osdMs).toFixed(2)} | ${mb(r.bytes)} | ${mb(r.osdBytes)} | ${(r.bytes / r.osdBytes).toFixed(3)} |`,
  ),
];
console.log(`\nPatch plan build (${header})\n\n${table.join('\n')}`);
if (writeDoc) {
  replaceSection(
    join(root, 'docs', 'benchmarks.md'),
    'Patch plan (CPU)',
    [
      header,
      '',
      "Ours: `buildPlan` (classification, regular patches, irregular rings, stencils; float64 weights). OpenSubdiv: `TopologyRefinerFactory` + `RefineAdaptive` (isolation 10) + `PatchTableFactory` (Gregory end caps, double) + `StencilTableFactory` with the local point stencils appended — what it needs to evaluate the same surface. Bytes: every typed array of our plan; OpenSubdiv's patch table and stencil tables as counted by the harness (`plantime`). Medians of repeated runs in this same run; written by `make bench` (`bench/plan.mjs`).",
      '',
      ...table,
    ].join('\n'),
  );
  console.log('\nwrote docs/benchmarks.md');
}
