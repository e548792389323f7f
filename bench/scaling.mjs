#!/usr/bin/env node
// Scaling: generated cages from 1 k to 1 M faces (a closed torus grid of quads with one quad
// in 16 split into two triangles, which makes valence-3 and valence-5 vertices), timing each
// stage — OBJ parse, topology, plan build, CPU limit tessellation (2×2 per ptex face), and up to
// --gpu-max faces the descent compile and one GPU frame at 2×2 — and
// the peak memory, each size in a fresh process. Target: linear (the per-face cost at 1 M
// within 1.5× of that at 10 k). Prints a table and rewrites the "Scaling (CPU)" section of
// docs/benchmarks.md.
//
// With --valence, the same stages over closed spindles instead (mesh/builtin.ts poleCage(n, 4):
// two poles of valence n joined by 4 rings of 2n quads, 10n faces) for n = 8 … 10,000, into the
// "Scaling with valence" section: the cost per face must not grow with the valence; then n-gons
// of 4 … 65,535 corners in a fan of triangles (and 100,000: refused) into "Scaling with face
// size": the cost per ptex face must not grow with the face size.
//
// usage: node bench/scaling.mjs [--max FACES] [--gpu-max FACES] [--no-doc]
//        node bench/scaling.mjs --valence [--max VALENCE] [--max-ngon N] [--ngons N,N,…] [--gpu-max FACES] [--no-ngon | --ngon-only] [--no-doc]
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { cpus } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { commitOf, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);

if (argv[0] === '--one') {
  const { makeCage } = await import('../dist/mesh/cage.js');
  const { parseObj, writeObj } = await import('../dist/mesh/obj.js');
  const { buildTopology } = await import('../dist/topology/build.js');
  const { buildPlan, planBytes } = await import('../dist/plan/plan.js');
  const { LimitEvaluator } = await import('../dist/eval/limit.js');
  const { tessellateUniform } = await import('../dist/tess/uniform.js');
  const target = Number(argv[1]);
  const valence = argv[3] === 'valence';
  const ngon = argv[3] === 'ngon';
  let generated;
  if (valence) {
    const { poleCage } = await import('../dist/mesh/builtin.js');
    generated = poleCage(target, 4);
  } else if (ngon) {
    // An n-gon (a circle, alternately raised) in a fan of n triangles to a far vertex: the
    // n-gon's face point and the far vertex are valence-n vertices of level 1 and 0.
    const p = [];
    for (let i = 0; i < target; i++) p.push(Math.cos((2 * Math.PI * i) / target), Math.sin((2 * Math.PI * i) / target), i % 2 ? 0.1 : 0);
    p.push(0, 0, 1);
    const faces = [Array.from({ length: target }, (_, i) => i)];
    for (let i = 0; i < target; i++) faces.push([target, (i + 1) % target, i]);
    generated = makeCage(p, faces);
  } else {
    const { torusCage } = await import('./scalingCage.mjs');
    generated = torusCage(target);
  }
  const faces = { length: generated.faceOffsets.length - 1 };
  const text = writeObj(generated);
  const t = {};
  let t0 = performance.now();
  const { cage } = parseObj(text);
  t.parse = performance.now() - t0;
  let plan;
  let rssBefore = 0;
  try {
    t0 = performance.now();
    buildTopology(cage); // timed on its own (the plan builds and keeps its own: plan.base)
    t.topology = performance.now() - t0;
    globalThis.gc?.(); // (--expose-gc, which the table's runs pass) a clean baseline for the plan's peak
    rssBefore = process.memoryUsage().rss;
    t0 = performance.now();
    plan = buildPlan(cage);
    t.plan = performance.now() - t0;
  } catch (e) {
    // Past the largest face (MAX_FACE_SIZE, OpenSubdiv's Bfr::Limits::MaxFaceSize): a `limit` CcError, a row.
    if (e?.kind !== 'limit') throw e;
    console.log(JSON.stringify({ faces: faces.length, ngon: target, refused: e.message }));
    process.exit(0);
  }
  // The descent (CPU work the GPU path needs, and a baked plan holds) right after the plan: the
  // growth of the process's peak resident set over the two is the plan builder's peak memory.
  // (The valence and face-size tables compile it only where they run the GPU, as before.)
  const { compileDescent, descentBytes } = await import('../dist/plan/descent.js');
  const withDescent = (!valence && !ngon) || faces.length <= Number(argv[2] ?? 0);
  t0 = performance.now();
  const descent = withDescent ? compileDescent(plan) : null;
  const descentMs = performance.now() - t0;
  const planPeak = process.resourceUsage().maxRSS * 1024 - rssBefore;
  const tablesBytes = planBytes(plan) + (descent ? descentBytes(descent, plan) : 0);
  t0 = performance.now();
  const ev = new LimitEvaluator(plan, cage.positions);
  const mesh = tessellateUniform(plan, plan.base, ev, 2);
  t.tessellate = performance.now() - t0;
  // GPU (WebGPU; SwiftShader here = CPU emulation, not GPU speed): the descent compiled on the
  // CPU, then per frame the subdivision and tessellation passes at the same 2×2, each timed by
  // timestamp queries (wall clock to onSubmittedWorkDone where there are none), median of 5
  // frames after one warm-up (3 from 500 k faces: a SwiftShader frame there takes a minute).
  const gpu = {};
  if (descent) {
    gpu.descent = descentMs;
    gpu.descentBytes = descentBytes(descent);
  }
  if (faces.length <= Number(argv[2] ?? 0)) {
    const { GpuSubdivision } = await import('../dist/gpu/subdivision.js');
    const { requestNodeDevice } = await import('../dist/node/gpu.js');
    const { PassTimer } = await import('../dist/node/bench.js');
    const { device, adapterName } = await requestNodeDevice();
    let g;
    try {
      g = new GpuSubdivision(device, plan, plan.base, { descent, maxTriangles: 2 ** 26 });
      await g.ready(); // the device may refuse a buffer for lack of memory
    } catch (e) {
      // A cage whose tables exceed the device's buffer limits is a `gpu` CcError naming the buffer: a row, not a crash.
      if (e?.kind !== 'gpu') throw e;
      gpu.error = e.detail ?? e.message;
      gpu.adapter = adapterName;
      console.log(
        JSON.stringify({
          faces: faces.length,
          ...t,
          gpu,
          planBytes: planBytes(plan),
          planPeak,
          tablesBytes,
          triangles: mesh.triangles.length / 3,
          peakMB: process.resourceUsage().maxRSS / 1024,
        }),
      );
      process.exit(0);
    }
    const timer = new PassTimer(device, 2);
    const frame = async () => {
      g.setCage(cage.positions);
      const enc = device.createCommandEncoder();
      const r = g.encode(enc, { segments: 2, timestampWrites: { subdivision: timer.writes(0), tessellation: timer.writes(1) } });
      if (r.segments !== 2) throw new Error(`the GPU output at 2×2 does not fit (K = ${r.segments})`);
      const { pass, wallMs } = await timer.submit(enc);
      return timer.kind === 'timestamp' ? { subdivision: pass[0], tessellation: pass[1], frame: pass[0] + pass[1] } : { frame: wallMs };
    };
    await frame();
    const times = [];
    const n = faces.length >= 500_000 ? 3 : 5;
    for (let i = 0; i < n; i++) times.push(await frame());
    const med = (k) => times.map((x) => x[k]).sort((a, b) => a - b)[n >> 1];
    gpu.frame = med('frame');
    if (timer.kind === 'timestamp') {
      gpu.subdivision = med('subdivision');
      gpu.tessellation = med('tessellation');
    }
    gpu.timing = timer.kind;
    gpu.gpuBytes = g.bufferBytes();
    gpu.pointBindings = g.pointBindings;
    gpu.adapter = adapterName;
    g.destroy();
    device.destroy();
  }
  console.log(
    JSON.stringify({
      faces: faces.length,
      ...(valence ? { valence: target } : {}),
      ...(ngon ? { ngon: target, ptexFaces: plan.ptexDepth.length, stencilEntries: plan.stencilVertices.length } : {}),
      ...t,
      gpu,
      planBytes: planBytes(plan),
      planPeak,
      tablesBytes,
      triangles: mesh.triangles.length / 3,
      peakMB: process.resourceUsage().maxRSS / 1024,
    }),
  );
  process.exit(0);
}

if (argv[0] === '--osd') {
  // OpenSubdiv's setup on the same cage (bench/osd_bench.cpp `evaluate` at one point: Far
  // adaptive refinement to the isolation level, PatchTable with Gregory end caps, StencilTable
  // of the refined and local points, PatchMap): its peak resident set, per isolation level.
  const { torusCage } = await import('./scalingCage.mjs');
  const { osdTopologyText } = await import('../dist/node/bench.js');
  const { mkdtempSync, rmSync, writeFileSync } = await import('node:fs');
  const { tmpdir } = await import('node:os');
  const cage = torusCage(Number(argv[1]));
  const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-scaling-'));
  const topo = join(dir, 'topo.txt');
  writeFileSync(topo, osdTopologyText(cage));
  const out = { faces: cage.faceOffsets.length - 1 };
  for (const isolation of argv[2].split(',')) {
    const r = spawnSync(
      '/usr/bin/time',
      [
        '-f',
        'maxrss %M',
        join(root, 'build', 'osd_bench'),
        'evaluate',
        topo,
        '--points',
        '1',
        '--reps',
        '1',
        '--threads',
        '1',
        '--isolation',
        isolation,
      ],
      { encoding: 'utf8' },
    );
    const m = /maxrss (\d+)/.exec(r.stderr ?? '');
    if (r.status !== 0 || !m) throw new Error(`osd_bench failed: ${r.stderr}`);
    out[`iso${isolation}`] = Number(m[1]) * 1024;
    out[`iso${isolation}Ms`] = JSON.parse(r.stdout.trim().split('\n').pop()).setupMs;
  }
  rmSync(dir, { recursive: true, force: true });
  console.log(JSON.stringify(out));
  process.exit(0);
}

if (argv.includes('--valence')) {
  if (!argv.includes('--ngon-only')) await valenceTable();
  if (!argv.includes('--no-ngon')) await faceSizeTable();
  process.exit(0);
}

let max = 1_000_000;
// The GPU columns stop here (`make bench` passes 11 000): about 2.5 KB of GPU buffers per face
// of these cages (tables, ring points, output), and a million-face SwiftShader frame takes
// about a minute.
let gpuMax = 1_100_000;
let writeDoc = true;
// OpenSubdiv's setup peak up to here (build/osd_bench, bench/build-osd.sh): about 40 KB per face
// at isolation 6 and 70 KB at 10, so 100 k faces already take 4 and 7 GB.
let osdMax = 110_000;
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--max') max = Number(argv[++i]);
  else if (argv[i] === '--gpu-max') gpuMax = Number(argv[++i]);
  else if (argv[i] === '--osd-max') osdMax = Number(argv[++i]);
  else if (argv[i] === '--no-doc') writeDoc = false;
}
const osdBin = join(root, 'build', 'osd_bench');
const haveOsd = existsSync(osdBin) && existsSync('/usr/bin/time');
const sizes = [1_000, 10_000, 100_000, 500_000, 1_000_000].filter((n) => n <= max);

const results = [];
for (const n of sizes) {
  const out = execFileSync(
    process.execPath,
    ['--max-old-space-size=16384', '--expose-gc', fileURLToPath(import.meta.url), '--one', String(n), String(gpuMax)],
    { encoding: 'utf8', maxBuffer: 1 << 20 },
  );
  const r = JSON.parse(out.trim().split('\n').pop());
  if (haveOsd && n <= osdMax) {
    const o = execFileSync(process.execPath, [fileURLToPath(import.meta.url), '--osd', String(n), '6,10'], {
      encoding: 'utf8',
      maxBuffer: 1 << 20,
    });
    r.osd = JSON.parse(o.trim().split('\n').pop());
  }
  results.push(r);
  console.error(
    `  ${r.faces} faces: parse ${r.parse.toFixed(0)} ms, topology ${r.topology.toFixed(0)} ms, plan ${r.plan.toFixed(0)} ms, tessellate ${r.tessellate.toFixed(0)} ms, plan + descent peak ${(r.planPeak / r.faces).toFixed(0)} B/face, peak ${r.peakMB.toFixed(0)} MB`,
  );
}
const us = (ms, f) => ((1000 * ms) / f).toFixed(2);
const perFace = (bytes, r) => (bytes / r.faces).toFixed(0);
// Peak memory beside OpenSubdiv's, where osd_bench ran.
const memTable = [
  '| faces | ours: plan + descent peak bytes/face | ours: plan + descent tables bytes/face | OpenSubdiv setup peak bytes/face, isolation 6 | isolation 10 | OpenSubdiv setup ms, isolation 6 | isolation 10 |',
  '| ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
  ...results
    .filter((r) => r.osd)
    .map(
      (r) =>
        `| ${r.faces} | ${perFace(r.planPeak, r)} | ${perFace(r.tablesBytes, r)} | ${perFace(r.osd.iso6, r)} | ${perFace(r.osd.iso10, r)} | ${r.osd.iso6Ms.toFixed(0)} | ${r.osd.iso10Ms.toFixed(0)} |`,
    ),
];
const table = [
  '| faces | parse µs/face | topology µs/face | plan µs/face | tessellate µs/face | plan bytes/face | descent µs/face | plan + descent peak bytes/face | GPU bytes/face | GPU subdivision µs/face | GPU tessellation µs/face | peak MB |',
  '| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
  ...results.map((r) => {
    const g = r.gpu ?? {};
    const pass = (k) => (g[k] !== undefined ? us(g[k], r.faces) : '–');
    if (g.error)
      return `| ${r.faces} | ${us(r.parse, r.faces)} | ${us(r.topology, r.faces)} | ${us(r.plan, r.faces)} | ${us(r.tessellate, r.faces)} | ${(r.planBytes / r.faces).toFixed(0)} | ${us(g.descent, r.faces)} | ${perFace(r.planPeak, r)} | does not fit: ${g.error} ||| ${r.peakMB.toFixed(0)} |`;
    const gpuCols =
      g.frame !== undefined
        ? `${(g.gpuBytes / r.faces).toFixed(0)}${g.pointBindings > 1 ? ` (points in ${g.pointBindings} bindings)` : ''} | ${pass('subdivision')} | ${g.timing === 'timestamp' ? pass('tessellation') : `${us(g.frame, r.faces)} (frame, wall)`}`
        : '– | – | –';
    return `| ${r.faces} | ${us(r.parse, r.faces)} | ${us(r.topology, r.faces)} | ${us(r.plan, r.faces)} | ${us(r.tessellate, r.faces)} | ${(r.planBytes / r.faces).toFixed(0)} | ${us(g.descent, r.faces)} | ${perFace(r.planPeak, r)} | ${gpuCols} | ${r.peakMB.toFixed(0)} |`;
  }),
];
const ref = results.find((r) => r.faces >= 9000 && r.faces <= 11000);
const big = results[results.length - 1];
const ratio = (k) => (ref && big && big !== ref ? (big[k] / big.faces / (ref[k] / ref.faces)).toFixed(2) : 'n/a');
const bigGpu = [...results].reverse().find((r) => r.gpu?.frame !== undefined && r.faces > (ref?.faces ?? Infinity));
const gpuRatio = (k) =>
  ref?.gpu?.[k] !== undefined && bigGpu?.gpu?.[k] !== undefined
    ? (bigGpu.gpu[k] / bigGpu.faces / (ref.gpu[k] / ref.faces)).toFixed(2)
    : 'n/a';
const gpuSummary = bigGpu
  ? ` GPU (SwiftShader) at ${bigGpu.faces} faces relative to 10 k: subdivision pass ${gpuRatio('subdivision')}×, tessellation pass ${gpuRatio('tessellation')}×, buffers ${ref?.gpu?.gpuBytes ? (bigGpu.gpu.gpuBytes / bigGpu.faces / (ref.gpu.gpuBytes / ref.faces)).toFixed(2) : 'n/a'}× per face.`
  : '';
const summary = `Per-face cost at ${big.faces} faces relative to 10 k: parse ${ratio('parse')}×, topology ${ratio('topology')}×, plan ${ratio('plan')}×, tessellation ${ratio('tessellate')}×, plan + descent peak memory ${ratio('planPeak')}× (target ≤ 1.5×).${gpuSummary}`;
const header = `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commitOf(root)}, ${cpus()[0]?.model ?? 'CPU'} × ${cpus().length}, Node ${process.version}; one fresh process per size, peak = maximum resident set size of that process.`;
const memNote =
  'Plan + descent peak: how much the peak resident set of the process grew over `buildPlan` and `compileDescent` (from its resident set just before, after a garbage collection), per cage face; tables: the bytes of the plan and descent they return (`planBytes` + `descentBytes`), which the peak cannot go below. OpenSubdiv: the peak resident set of `build/osd_bench evaluate` at one point (Far adaptive refinement to the isolation level, PatchTable with Gregory end caps, StencilTable of the refined and local points, PatchMap; one thread), the same cage, up to ' +
  osdMax +
  ' faces.';
console.log(`\nScaling (${header})\n\n${table.join('\n')}\n\n${summary}\n\n${memTable.join('\n')}\n\n${memNote}`);
if (writeDoc) {
  replaceSection(
    join(root, 'docs', 'benchmarks.md'),
    'Scaling (CPU)',
    [
      header,
      '',
      'Closed torus grids of quads with one quad in 16 split into two triangles (valence-3 and -5 vertices). Stages: OBJ parse, level-0 topology, plan build, the descent compiled on the CPU, CPU limit tessellation at 2×2 per ptex face; for the GPU (up to ' +
        gpuMax +
        ' faces): the GPU buffers it holds (tables, ring points, output at 2×2), and the subdivision and tessellation passes at 2×2 (timestamp queries, median of 5 frames, 3 from 500 k faces, on ' +
        (results.find((r) => r.gpu?.adapter)?.gpu.adapter ?? 'no adapter') +
        ' — SwiftShader is CPU emulation, not GPU speed). Written by `bench/scaling.mjs` (`make bench`).',
      '',
      ...table,
      '',
      summary,
      ...(memTable.length > 2 ? ['', ...memTable, '', memNote] : []),
    ].join('\n'),
  );
  console.log('\nwrote docs/benchmarks.md');
}

/** The valence table: closed spindles poleCage(n, 4), n = 8 … 10,000 (80 … 100,000 faces), a fresh process each. */
async function valenceTable() {
  let maxValence = 10_000;
  let gpuMaxFaces = 10_000;
  let doc = true;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--max') maxValence = Number(argv[++i]);
    else if (argv[i] === '--gpu-max') gpuMaxFaces = Number(argv[++i]);
    else if (argv[i] === '--no-doc') doc = false;
  }
  const valences = [8, 64, 500, 1_000, 5_000, 10_000].filter((n) => n <= maxValence);
  const results = [];
  for (const n of valences) {
    const out = execFileSync(
      process.execPath,
      ['--max-old-space-size=16384', fileURLToPath(import.meta.url), '--one', String(n), String(gpuMaxFaces), 'valence'],
      { encoding: 'utf8', maxBuffer: 1 << 20 },
    );
    const r = JSON.parse(out.trim().split('\n').pop());
    results.push(r);
    console.error(
      `  valence ${n} (${r.faces} faces): plan ${r.plan.toFixed(0)} ms, tessellate ${r.tessellate.toFixed(0)} ms${r.gpu?.descent !== undefined ? `, descent ${r.gpu.descent.toFixed(0)} ms` : ''}, peak ${r.peakMB.toFixed(0)} MB`,
    );
  }
  const us = (ms, f) => ((1000 * ms) / f).toFixed(2);
  const gpuCols = (r) => {
    const g = r.gpu ?? {};
    if (g.frame === undefined) return '– | – | –';
    return `${us(g.descent, r.faces)} | ${g.subdivision !== undefined ? us(g.subdivision, r.faces) : '–'} | ${g.tessellation !== undefined ? us(g.tessellation, r.faces) : `${us(g.frame, r.faces)} (frame, wall)`}`;
  };
  const table = [
    '| valence | faces | parse µs/face | topology µs/face | plan µs/face | tessellate µs/face | plan bytes/face | descent µs/face | GPU subdivision µs/face | GPU tessellation µs/face | peak MB |',
    '| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ...results.map(
      (r) =>
        `| ${r.valence} | ${r.faces} | ${us(r.parse, r.faces)} | ${us(r.topology, r.faces)} | ${us(r.plan, r.faces)} | ${us(r.tessellate, r.faces)} | ${(r.planBytes / r.faces).toFixed(0)} | ${gpuCols(r)} | ${r.peakMB.toFixed(0)} |`,
    ),
  ];
  const ref = results.find((r) => r.valence === 500) ?? results[0];
  const big = results[results.length - 1];
  const ratio = (k) => (ref && big && ref !== big ? (big[k] / big.faces / (ref[k] / ref.faces)).toFixed(2) : 'n/a');
  const summary = `Per-face cost at valence ${big.valence} relative to valence ${ref.valence}: plan ${ratio('plan')}×, tessellation ${ratio('tessellate')}× (linear in valence: within 1.5×).`;
  const header = `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commitOf(root)}, ${cpus()[0]?.model ?? 'CPU'} × ${cpus().length}, Node ${process.version}; one fresh process per valence, peak = maximum resident set size of that process.`;
  console.log(`\nScaling with valence (${header})\n\n${table.join('\n')}\n\n${summary}`);
  if (doc) {
    replaceSection(
      join(root, 'docs', 'benchmarks.md'),
      'Scaling with valence',
      [
        header,
        '',
        'Closed spindles (`poleCage(n, 4)`, src/mesh/builtin.ts): two poles of valence n joined by 4 rings of 2n quads, 10n faces, with 2n valence-3 vertices where the rings meet the caps (a closed quad mesh with a valence-n pole needs about n of them). Stages as in [Scaling (CPU)](#scaling-cpu): OBJ parse, topology, plan build, CPU limit tessellation at 2×2 per ptex face; up to ' +
          gpuMaxFaces +
          ' faces the descent compile and the GPU passes at 2×2 (' +
          (results.find((r) => r.gpu?.adapter)?.gpu.adapter ?? 'no adapter') +
          ' — SwiftShader is CPU emulation, not GPU speed). OpenSubdiv refuses valences above its limit (`Far::VALENCE_LIMIT` = `Vtr::VALENCE_LIMIT` = 2^16 − 1 = 65,535, opensubdiv/vtr/types.h); ours is the same 65,535 corners per face and no limit on vertex valence below the 2^25-face refinement budget (docs/robustness.md). Written by `bench/scaling.mjs --valence` (`make bench`).',
        '',
        ...table,
        '',
        summary,
      ].join('\n'),
    );
    console.log('\nwrote docs/benchmarks.md');
  }
}

/** The face-size table: an n-gon in a fan of n triangles, n = 4 … 65,535 (and 100,000, past the limit), a fresh process each. */
async function faceSizeTable() {
  let maxNgon = 100_000;
  let gpuMaxFaces = 10_000;
  let doc = true;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--max-ngon') maxNgon = Number(argv[++i]);
    else if (argv[i] === '--gpu-max') gpuMaxFaces = Number(argv[++i]);
    else if (argv[i] === '--no-doc') doc = false;
  }
  let sizes = [4, 64, 1_000, 10_000, 65_535, 100_000];
  const list = argv.indexOf('--ngons');
  if (list >= 0) sizes = argv[list + 1].split(',').map(Number);
  sizes = sizes.filter((n) => n <= maxNgon);
  const results = [];
  for (const n of sizes) {
    const out = execFileSync(
      process.execPath,
      ['--max-old-space-size=16384', fileURLToPath(import.meta.url), '--one', String(n), String(gpuMaxFaces), 'ngon'],
      { encoding: 'utf8', maxBuffer: 1 << 20 },
    );
    const r = JSON.parse(out.trim().split('\n').pop());
    results.push(r);
    console.error(
      r.refused
        ? `  ${n}-gon: refused (${r.refused})`
        : `  ${n}-gon (${r.ptexFaces} ptex faces): plan ${r.plan.toFixed(0)} ms, tessellate ${r.tessellate.toFixed(0)} ms, ${r.stencilEntries} stencil entries, peak ${r.peakMB.toFixed(0)} MB`,
    );
  }
  const us = (ms, f) => ((1000 * ms) / f).toFixed(2);
  const gpuCols = (r) => {
    const g = r.gpu ?? {};
    if (g.frame === undefined) return '– | – | –';
    return `${us(g.descent, r.ptexFaces)} | ${g.subdivision !== undefined ? us(g.subdivision, r.ptexFaces) : '–'} | ${g.tessellation !== undefined ? us(g.tessellation, r.ptexFaces) : `${us(g.frame, r.ptexFaces)} (frame, wall)`}`;
  };
  const table = [
    '| n-gon | faces | ptex faces | parse µs/ptex | topology µs/ptex | plan µs/ptex | tessellate µs/ptex | stencil entries/ptex | plan bytes/ptex | descent µs/ptex | GPU subdivision µs/ptex | GPU tessellation µs/ptex | peak MB |',
    '| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |',
    ...results.map((r) =>
      r.refused
        ? `| ${r.ngon} | ${r.faces} | – | refused: ${r.refused.replace(/\|/g, '/')} |||||||||`
        : `| ${r.ngon} | ${r.faces} | ${r.ptexFaces} | ${us(r.parse, r.ptexFaces)} | ${us(r.topology, r.ptexFaces)} | ${us(r.plan, r.ptexFaces)} | ${us(r.tessellate, r.ptexFaces)} | ${(r.stencilEntries / r.ptexFaces).toFixed(1)} | ${(r.planBytes / r.ptexFaces).toFixed(0)} | ${gpuCols(r)} | ${r.peakMB.toFixed(0)} |`,
    ),
  ];
  const done = results.filter((r) => !r.refused);
  const ref = done.find((r) => r.ngon === 1_000) ?? done[0];
  const big = done[done.length - 1];
  const ratio = (k) => (ref && big && ref !== big ? (big[k] / big.ptexFaces / (ref[k] / ref.ptexFaces)).toFixed(2) : 'n/a');
  const summary = `Per ptex face, the ${big.ngon}-gon relative to the ${ref.ngon}-gon: plan ${ratio('plan')}×, tessellation ${ratio('tessellate')}×, stencil entries ${ratio('stencilEntries')}× (linear in face size: within 1.5×).`;
  const header = `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commitOf(root)}, ${cpus()[0]?.model ?? 'CPU'} × ${cpus().length}, Node ${process.version}; one fresh process per size, peak = maximum resident set size of that process.`;
  console.log(`\nScaling with face size (${header})\n\n${table.join('\n')}\n\n${summary}`);
  if (doc) {
    replaceSection(
      join(root, 'docs', 'benchmarks.md'),
      'Scaling with face size',
      [
        header,
        '',
        "One n-gon (a circle of n corners, alternately raised) in a fan of n triangles to a far vertex: n + 1 faces, 4n ptex faces, two valence-n vertices (the n-gon's level-1 face point and the far vertex) and n valence-3 corners. Stages as in [Scaling (CPU)](#scaling-cpu), per ptex face; up to " +
          gpuMaxFaces +
          ' faces the descent compile and the GPU passes at 2×2 (' +
          (results.find((r) => r.gpu?.adapter)?.gpu.adapter ?? 'no adapter') +
          " — SwiftShader is CPU emulation, not GPU speed). The largest face is 65,535 corners (`MAX_FACE_SIZE`), OpenSubdiv's own (`Bfr::Limits::MaxFaceSize()` = `Far::VALENCE_LIMIT` = 2^16 − 1, opensubdiv/bfr/limits.h); a larger one is a `limit` error. The plan's stencils near an n-gon are shared rows (src/plan/stencils.ts): without them, every point near the n-gon held all n of its corners (quadratic). Written by `bench/scaling.mjs --valence` (`make bench`).",
        '',
        ...table,
        '',
        summary,
      ].join('\n'),
    );
    console.log('\nwrote docs/benchmarks.md');
  }
}
