#!/usr/bin/env node
// Baked plans (.ccplan, src/plan/planFile.ts): file size, and loading one (loadPlan + the
// topology build GpuSubdivision still needs) against building the plan and compiling the
// descent from the OBJ (parse + topology + buildPlan + compileDescent). CPU only (Node, the
// compiled dist/). Medians. Rewrites the "Baked plans" section of docs/benchmarks.md.
//
// usage: node bench/planfile.mjs [--reps N] [--no-doc] [MODEL.obj ...]
import { readFileSync, readdirSync } from 'node:fs';
import { cpus } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { gzipSync } from 'node:zlib';
import { parseObj } from '../dist/mesh/obj.js';
import { bakePlan, loadPlan, serializePlan } from '../dist/plan/planFile.js';
import { buildTopology } from '../dist/topology/build.js';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
let reps = 3;
let writeDoc = true;
const files = [];
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--reps') reps = Number(argv[++i]);
  else if (argv[i] === '--no-doc') writeDoc = false;
  else files.push(argv[i]);
}
if (!files.length) {
  const dir = join(root, '..', 'shared', 'meshes', 'models');
  for (const f of readdirSync(dir)
    .filter((f) => f.endsWith('.obj'))
    .sort())
    files.push(join(dir, f));
}

const time = (fn) => {
  const t0 = performance.now();
  const r = fn();
  return [performance.now() - t0, r];
};
const rows = [];
for (const file of files) {
  const text = readFileSync(file, 'utf8');
  const build = [];
  const load = [];
  let bytes;
  for (let r = 0; r < reps; r++) {
    const [b, baked] = time(() => {
      const { cage } = parseObj(text, { file });
      buildTopology(cage);
      return bakePlan(cage);
    });
    build.push(b);
    bytes ??= serializePlan(baked);
    const [l] = time(() => buildTopology(loadPlan(bytes).cage));
    load.push(l);
  }
  const row = {
    model: basename(file, '.obj'),
    faces: parseObj(text).cage.faceOffsets.length - 1,
    objKiB: text.length / 1024,
    planKiB: bytes.length / 1024,
    gzipKiB: gzipSync(bytes).length / 1024,
    buildMs: median(build),
    loadMs: median(load),
  };
  rows.push(row);
  console.log(
    `${row.model.padEnd(12)} ${String(row.faces).padStart(6)} faces  OBJ ${row.objKiB.toFixed(0).padStart(6)} KiB  .ccplan ${row.planKiB.toFixed(0).padStart(7)} KiB (gzip ${row.gzipKiB.toFixed(0).padStart(6)})  build ${row.buildMs.toFixed(0).padStart(6)} ms  load ${row.loadMs.toFixed(1).padStart(6)} ms  ×${(row.buildMs / row.loadMs).toFixed(0)}`,
  );
}
if (writeDoc) {
  const body = [
    `\`node bench/planfile.mjs\` at ${commitOf(root)}, Node ${process.version}, ${cpus()[0]?.model ?? 'unknown CPU'} (a shared machine: CPU times, no GPU involved). Build: parse the OBJ, build the topology, the plan and the descent (what opening an OBJ costs before the GPU upload); load: \`loadPlan\` of the \`.ccplan\` bytes and the topology build GpuSubdivision still needs. Medians of ${reps}. In a browser the build is slower still (Imrod about 12 s in the viewer). The file is the typed arrays as they are (float64 stencil weights, so the CPU evaluators work from a loaded plan too, and the GPU output is bit-identical); it compresses 4–7× with gzip, which a web server applies on the way.`,
    '',
    '| model | faces | OBJ KiB | .ccplan KiB | gzipped KiB | build ms | load ms | build / load |',
    '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ...rows.map(
      (r) =>
        `| ${r.model} | ${r.faces} | ${r.objKiB.toFixed(0)} | ${r.planKiB.toFixed(0)} | ${r.gzipKiB.toFixed(0)} | ${r.buildMs.toFixed(0)} | ${r.loadMs.toFixed(1)} | ${(r.buildMs / r.loadMs).toFixed(0)}× |`,
    ),
  ].join('\n');
  replaceSection(join(root, 'docs', 'benchmarks.md'), 'Baked plans (bench/planfile.mjs)', body);
}
