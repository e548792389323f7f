#!/usr/bin/env node
// Where an adaptive frame's time goes: the adaptive pass recorded stage by stage, each stage a
// compute pass of its own with timestamp queries (AdaptiveTessellationSettings.stageTimestamps:
// the factors, the first count + prefix sum, the budget step + second count, the writer), next to
// the fixed frame at a given K, static (the subdivision pass once, before the frames), on the
// framed view of `ccsubdiv bench --mode both`. Medians of the frames after a warm-up. Prints a
// Markdown table (SwiftShader is CPU emulation: an instruction-count proxy, not a GPU's times).
//
// usage: node bench/adaptive-stages.mjs [--models DIR] [--frames N] [--size WxH] [--error-px E]
//        [--match suzanne=14,bigguy=7]   (the fixed K to time beside each model: bench --mode both's)
import { loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf, median } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const opt = (name, fallback) => (argv.includes(name) ? argv[argv.indexOf(name) + 1] : fallback);
const { requestNodeDevice } = await import('../dist/node/gpu.js');
const { readObjFile } = await import('../dist/node/files.js');
const { GpuSurface, planSurface } = await import('../dist/gpu/gpuSurface.js');
const { ADAPTIVE_STAGES } = await import('../dist/gpu/adaptivePass.js');
const { PassTimer, isSwiftShader } = await import('../dist/node/bench.js');

const models = opt('--models', join(root, '..', 'shared', 'meshes', 'models'));
const [W, H] = opt('--size', '640x480').split('x').map(Number);
const errorPx = Number(opt('--error-px', '0.5'));
const match = Object.fromEntries(
  opt('--match', 'suzanne=14,bigguy=7')
    .split(',')
    .map((kv) => kv.split('='))
    .map(([k, v]) => [k, Number(v)]),
);
const nd = await requestNodeDevice();
const { device, adapterName } = nd;
const swift = isSwiftShader(adapterName);
const frames = Number(opt('--frames', swift ? 5 : 30));
const warmup = swift ? 1 : 5;
if (!device.features.has('timestamp-query')) throw new Error('bench/adaptive-stages needs timestamp queries');
const timer = new PassTimer(device, ADAPTIVE_STAGES.length + 1);
const load0 = loadavg()[0];

/** Medians (ms) of each timestamp pair `record` writes, over the frames after the warm-up. */
async function time(record, pairs) {
  const xs = Array.from({ length: pairs }, () => []);
  for (let f = 0; f < warmup + frames; f++) {
    const enc = device.createCommandEncoder();
    record(enc);
    const r = await timer.submit(enc);
    if (f >= warmup) for (let i = 0; i < pairs; i++) xs[i].push(r.pass[i]);
  }
  return xs.map(median);
}

const rows = [];
for (const [name, K] of Object.entries(match)) {
  const { cage } = readObjFile(join(models, `${name}.obj`));
  const prepared = planSurface(cage, { uvs: false });
  const surface = new GpuSurface(device, prepared, { gpu: { maxTriangles: 2 ** 25, maxAdaptiveTriangles: 2 ** 22 } });
  surface.setCage(cage.positions);
  await surface.measureBounds(prepared.nonQuads ? 2 : 1);
  const { settings } = surface.view(W, H, { errorPx });
  // Static: the subdivision pass runs once here, not in the timed frames.
  const first = device.createCommandEncoder();
  surface.encodeAdaptive(first, settings);
  await timer.submit(first);
  const stages = await time(
    (enc) => surface.encodeAdaptive(enc, { ...settings, stageTimestamps: (s) => timer.writes(ADAPTIVE_STAGES.indexOf(s)) }),
    ADAPTIVE_STAGES.length,
  );
  const whole = await time((enc) => surface.encodeAdaptive(enc, { ...settings, timestampWrites: { tessellation: timer.writes(0) } }), 1);
  const stats = await surface.readStats();
  const fixed = await time((enc) => surface.encode(enc, { segments: K, timestampWrites: { tessellation: timer.writes(0) } }), 1);
  const fixedSize = surface.mesh.outputSize(K);
  rows.push({ name, stages, whole: whole[0], tris: stats.triangles, K, fixed: fixed[0], fixedTris: fixedSize.triangles });
  console.error(
    `${name}: stages ${stages.map((x) => x.toFixed(1)).join(' / ')} ms, one pass ${whole[0].toFixed(1)} ms, fixed K = ${K} ${fixed[0].toFixed(1)} ms`,
  );
  surface.destroy();
}
const load1 = loadavg()[0];
const out = [];
out.push(
  `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commitOf()}, on ${adapterName}${swift ? ' (CPU emulation: an instruction-count proxy)' : ''}, ${W}×${H}, ${errorPx} px, static; medians of ${frames} frames after ${warmup} warm-up; load average ${load0.toFixed(1)} → ${load1.toFixed(1)}. Written by \`bench/adaptive-stages.mjs\`.`,
  '',
  `| model | ${ADAPTIVE_STAGES.map((s) => `${s} ms`).join(' | ')} | adaptive (one pass) ms | tris | fixed K | fixed ms | tris | adaptive / fixed |`,
  `| --- | ${ADAPTIVE_STAGES.map(() => '---:').join(' | ')} | ---: | ---: | ---: | ---: | ---: | ---: |`,
);
for (const r of rows) {
  out.push(
    `| ${r.name} | ${r.stages.map((x) => x.toFixed(1)).join(' | ')} | ${r.whole.toFixed(1)} | ${r.tris} | ${r.K} | ${r.fixed.toFixed(1)} | ${r.fixedTris} | ${(r.whole / r.fixed).toFixed(2)} |`,
  );
}
console.log(out.join('\n'));
timer.destroy();
device.destroy();
