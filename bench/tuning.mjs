#!/usr/bin/env node
// The choices GpuSubdivision makes from the adapter, measured on it: the ring iteration in one
// dispatch per chunk or a dispatch per level (ringDispatchMode), the uniform pass's flat writers'
// workgroup size and points per row work item (writeWorkgroupSize, rowRunLength), and the
// adaptive pass's flat writers' workgroup size (writeWorkgroupSize, at 1 px on the framed view). On a CPU
// emulator the defaults were measured (docs/gpu.md); on a GPU they are reasoned guesses, and
// this table is what checks them. Timestamp queries where the device has them (else the wall
// clock, labelled); medians of the frames after a warm-up; the four models at the bench's fixed
// K (about 0.3 M triangles on SwiftShader, the article's size on a GPU). Rewrites the section
// "Tuning choices" of docs/benchmarks.md.
//
// usage: node bench/tuning.mjs [--models DIR] [--frames N] [--no-doc]
import { existsSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const opt = (name, fallback) => (argv.includes(name) ? argv[argv.indexOf(name) + 1] : fallback);
const { requestNodeDevice } = await import('../dist/node/gpu.js');
const { readObjFile } = await import('../dist/node/files.js');
const { GpuSubdivision, ringDispatchMode, rowRunLength, writeWorkgroupSize } = await import('../dist/gpu/subdivision.js');
const { bounds, frameCamera, viewProjection } = await import('../dist/gpu/camera.js');
const { PassTimer, segmentsForTris, isSwiftShader, SWIFTSHADER_TRIS, ARTICLE_TRIS } = await import('../dist/node/bench.js');
const { buildPlan } = await import('../dist/plan/plan.js');
const { compileDescent } = await import('../dist/plan/descent.js');

const models = opt('--models', join(root, '..', 'shared', 'meshes', 'models'));
const nd = await requestNodeDevice();
const { device, adapterName } = nd;
const swift = isSwiftShader(adapterName);
const frames = Number(opt('--frames', swift ? 3 : 30));
const warmup = swift ? 1 : 5;
const timer = new PassTimer(device, 1);
const load0 = loadavg()[0];

/** Median ms of the pass `record` writes (timestamps into pair 0), over the frames after warm-up. */
async function time(before, record) {
  const xs = [];
  for (let f = 0; f < warmup + frames; f++) {
    before?.();
    const enc = device.createCommandEncoder();
    record(enc, timer.writes(0));
    const r = await timer.submit(enc);
    if (f >= warmup) xs.push(timer.kind === 'timestamp' ? r.pass[0] : r.wallMs);
  }
  return median(xs);
}

const rows = [];
for (const name of ['suzanne', 'bigguy', 'monsterfrog', 'imrod']) {
  const file = join(models, `${name}.obj`);
  if (!existsSync(file)) {
    console.error(`bench/tuning: ${file} not found, skipped`);
    continue;
  }
  const cage = readObjFile(file).cage;
  const plan = buildPlan(cage);
  const base = plan.base;
  const descent = compileDescent(plan);
  const make = (o) => {
    const g = new GpuSubdivision(device, plan, base, { descent, maxTriangles: 2 ** 25, ...o });
    g.setCage(cage.positions);
    return g;
  };
  let K = 0;
  let frameSteps = 0;
  // Subdivision pass: both ring dispatch modes, every level (adaptive frames) and the frame's (uniform at K).
  for (const ringDispatch of ['per-block', 'one']) {
    const g = make({ ringDispatch });
    if (K === 0) {
      K = segmentsForTris(g, plan, swift ? SWIFTSHADER_TRIS : (ARTICLE_TRIS[name] ?? 12e6));
      frameSteps = g.ringStepsFor(K);
    }
    const full = await time(
      () => g.setCage(cage.positions),
      (enc, tw) => g.encodeSubdivisionPass(enc, tw),
    );
    const frame = await time(
      () => g.setCage(cage.positions),
      (enc, tw) => g.encode(enc, { segments: K, timestampWrites: { subdivision: tw } }),
    );
    rows.push({
      name,
      what: 'subdivision pass',
      variant: `ring iteration ${ringDispatch === 'one' ? 'in one dispatch' : 'a dispatch per level'}`,
      chosen: ringDispatch === ringDispatchMode(device),
      full,
      frame,
      K,
      frameSteps,
      maxSteps: descent.ringStepThreads.length,
    });
    g.destroy();
  }
  // Uniform tessellation pass: the flat writers' workgroup size × points per row work item.
  for (const writeThreads of [16, 64, 256]) {
    for (const rowRun of [1, 4, 1 << 16]) {
      const g = make({ writeThreads, rowRun });
      const enc0 = device.createCommandEncoder();
      g.encode(enc0, { segments: K });
      device.queue.submit([enc0.finish()]);
      const ms = await time(null, (enc, tw) => g.encode(enc, { segments: K, timestampWrites: { tessellation: tw } }));
      rows.push({
        name,
        what: 'tessellation pass',
        variant: `${writeThreads} threads per writer workgroup, rows in runs of ${rowRun === 1 << 16 ? 'a whole row' : rowRun}`,
        chosen: writeThreads === writeWorkgroupSize(device) && rowRun === rowRunLength(device),
        ms,
        K,
        triangles: g.outputSize(K).triangles,
      });
      g.destroy();
    }
  }
  // Adaptive pass (1 px, the model framed at 640×480): the workgroup size of its flat writers (writeWorkgroupSize, as the uniform pass's).
  const box = bounds(cage.positions);
  const camera = frameCamera(box.min, box.max, 640, 480);
  const view = { viewProjection: viewProjection(camera, 640, 480), eye: camera.eye, width: 640, height: 480, errorPx: 1 };
  for (const writeThreads of [16, 64, 256]) {
    const g = make({ writeThreads });
    const enc0 = device.createCommandEncoder();
    g.encodeAdaptive(enc0, view);
    device.queue.submit([enc0.finish()]);
    const ms = await time(null, (enc, tw) => g.encodeAdaptive(enc, { ...view, timestampWrites: { tessellation: tw } }));
    const stats = await g.readStats();
    rows.push({
      name,
      what: 'adaptive pass',
      variant: `${writeThreads} threads per writer workgroup`,
      chosen: writeThreads === writeWorkgroupSize(device),
      ms,
      triangles: stats.triangles,
    });
    g.destroy();
  }
  console.error(`bench/tuning: ${name} done`);
}

const f3 = (x) => x.toFixed(3);
const lines = [];
lines.push(
  `Device: ${adapterName}${swift ? ' — SwiftShader is CPU emulation (no GPU on this machine): these times say nothing about GPU speed' : ''}. Date ${new Date().toISOString().slice(0, 10)}, commit ${commitOf(root)}, CPU ${cpus()[0]?.model ?? '?'} × ${cpus().length}, load average ${load0.toFixed(1)} → ${loadavg()[0].toFixed(1)}. Medians of ${frames} frames after ${warmup} warm-up; timing: ${timer.kind}${timer.kind === 'wall' ? ' (submit to onSubmittedWorkDone: the device has no timestamp queries)' : ' (GPU timestamp queries)'}. "chosen": what GpuSubdivision picks on this adapter (ringDispatchMode, writeWorkgroupSize, rowRunLength). Written by \`bench/tuning.mjs\`.`,
);
lines.push('');
lines.push('| mesh | ring iteration | chosen | subdivision ms, every level | subdivision ms, uniform frame at K (levels) |');
lines.push('| --- | --- | --- | ---: | ---: |');
for (const r of rows.filter((x) => x.what === 'subdivision pass'))
  lines.push(
    `| ${r.name} | ${r.variant.replace('ring iteration ', '')} | ${r.chosen ? 'yes' : ''} | ${f3(r.full)} (${r.maxSteps}) | ${f3(r.frame)} (K = ${r.K}: ${r.frameSteps}) |`,
  );
lines.push('');
lines.push('| mesh | K | triangles | uniform writers | chosen | tessellation ms | tri/ms |');
lines.push('| --- | ---: | ---: | --- | --- | ---: | ---: |');
for (const r of rows.filter((x) => x.what === 'tessellation pass'))
  lines.push(
    `| ${r.name} | ${r.K} | ${r.triangles} | ${r.variant} | ${r.chosen ? 'yes' : ''} | ${f3(r.ms)} | ${Math.round(r.triangles / r.ms).toLocaleString('en-US')} |`,
  );
lines.push('');
lines.push('| mesh | adaptive triangles (1 px, 640×480) | adaptive writer | chosen | adaptive pass ms |');
lines.push('| --- | ---: | --- | --- | ---: |');
for (const r of rows.filter((x) => x.what === 'adaptive pass'))
  lines.push(`| ${r.name} | ${r.triangles} | ${r.variant} | ${r.chosen ? 'yes' : ''} | ${f3(r.ms)} |`);
const table = lines.join('\n');
console.log(table);
if (!argv.includes('--no-doc')) replaceSection(join(root, 'docs', 'benchmarks.md'), 'Tuning choices (`bench/tuning.mjs`)', table);
timer.destroy();
process.exit(0);
