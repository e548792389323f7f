#!/usr/bin/env node
// Uniform refinement speed: our reference refiner (compiled dist/, float64) next to
// OpenSubdiv's Far (TopologyRefinerFactory + RefineUniform + PrimvarRefiner, float, single
// thread; the C++ harness in test/conformance/) on the same mesh, in the same run.
// Medians of repeated runs after a warm-up; both sides exclude reading the OBJ.
// Prints a table and rewrites the "Uniform refinement" section of docs/benchmarks.md.
//
// usage: node bench/refine.mjs [--levels 1-4] [--reps N] [--no-doc] [MODEL.obj ...]
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { cpus } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { parseObj } from '../dist/mesh/obj.js';
import { refineUniform } from '../dist/refine/uniform.js';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const harness = join(root, 'build', 'osd_harness');
const argv = process.argv.slice(2);
let levels = [1, 2, 3, 4];
let reps = 0;
let writeDoc = true;
const files = [];
for (let i = 0; i < argv.length; i++) {
  const a = argv[i];
  if (a === '--levels') {
    const [lo, hi] = argv[++i].split('-').map(Number);
    levels = [];
    for (let l = lo; l <= (hi ?? lo); l++) levels.push(l);
  } else if (a === '--reps') reps = Number(argv[++i]);
  else if (a === '--no-doc') writeDoc = false;
  else files.push(a);
}
if (!files.length) {
  const dir = join(root, '..', 'shared', 'meshes', 'models');
  if (!existsSync(dir)) {
    console.error(`bench/refine: no models at ${dir}`);
    process.exit(1);
  }
  for (const f of readdirSync(dir).sort()) if (f.endsWith('.obj')) files.push(join(dir, f));
}
if (!existsSync(harness)) {
  console.error('bench/refine: build/osd_harness is missing; run `make bench` (it builds it)');
  process.exit(1);
}

const rows = [];
for (const file of files) {
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  for (const level of levels) {
    const faces = cage.faceVertices.length * 4 ** (level - 1);
    const n = reps || (faces > 1e6 ? 5 : faces > 1e5 ? 9 : 15);
    // Warm-up until the JIT has settled (C++ needs none): at least 5 runs and 300 ms.
    for (let w = 0, t0 = performance.now(); w < 5 || performance.now() - t0 < 300; w++) refineUniform(cage, level);
    const ours = [];
    for (let r = 0; r < n; r++) {
      const t0 = performance.now();
      refineUniform(cage, level);
      ours.push(performance.now() - t0);
    }
    const osd = JSON.parse(execFileSync(harness, ['time', file, '--level', String(level), '--reps', String(n)], { encoding: 'utf8' }));
    const oursMs = median(ours);
    rows.push({ mesh: basename(file, '.obj'), level, faces, oursMs, osdMs: osd.totalMs, ratio: oursMs / osd.totalMs });
    const r = rows[rows.length - 1];
    console.error(`  ${r.mesh} L${level}: ours ${oursMs.toFixed(2)} ms, OpenSubdiv ${osd.totalMs.toFixed(2)} ms`);
  }
}

const commit = commitOf(root);
const cpu = cpus()[0]?.model ?? 'unknown CPU';
const header = `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commit}, ${cpu} × ${cpus().length}, Node ${process.version}, OpenSubdiv 3.5 (Debian libosd-dev). CPU only, single thread.`;
const table = [
  '| mesh | level | faces | ccsubdiv ms | OpenSubdiv ms | ratio (ours / OSD) |',
  '| --- | ---: | ---: | ---: | ---: | ---: |',
  ...rows.map((r) => `| ${r.mesh} | ${r.level} | ${r.faces} | ${r.oursMs.toFixed(2)} | ${r.osdMs.toFixed(2)} | ${r.ratio.toFixed(2)} |`),
];
const worst = Math.max(...rows.map((r) => r.ratio));
const geo = Math.exp(rows.reduce((s, r) => s + Math.log(r.ratio), 0) / rows.length);
const summary = `Geometric-mean ratio ${geo.toFixed(2)}, worst ${worst.toFixed(2)} (target: within 2×).`;
console.log(`\nUniform refinement, median ms (${header})\n`);
console.log(table.join('\n'));
console.log(`\n${summary}`);

if (writeDoc) {
  const body = [
    header,
    '',
    'Both sides: build the topology from the parsed cage, refine uniformly to the level, and',
    "interpolate positions through every level (ours in float64, OpenSubdiv's `PrimvarRefiner`",
    'in float, full topology in the last level). Medians of repeated runs after a warm-up, both',
    'measured in this same run. Written by `make bench` (`bench/refine.mjs`).',
    '',
    ...table,
    '',
    summary,
  ].join('\n');
  replaceSection(join(root, 'docs', 'benchmarks.md'), 'Uniform refinement (CPU)', body);
  console.log('\nwrote docs/benchmarks.md');
}
