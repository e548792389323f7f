#!/usr/bin/env node
// Adaptive tessellation of a displaced surface on the GPU (GpuDisplacement.encodeAdaptive):
// the pictures of docs/adaptive.md's displacement section, rendered by the CLI
// (`ccsubdiv render --adaptive … --displacement`), the agreement with the CPU on Big Guy
// (adaptiveFactors and tessellateAdaptive given a DisplacedEvaluator), and the per-frame cost
// against the smooth surface's adaptive pass (medians of wall-clock submit →
// onSubmittedWorkDone, same run, same adapter — SwiftShader here: CPU emulation, not a GPU's
// speed). The map is bench/maps.mjs's procedural bumps (generated here into build/).
//
// usage: node bench/displacement-adaptive.mjs [--no-doc] [--no-pictures]   (after `make build`)
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const writeDoc = !process.argv.includes('--no-doc');
const pictures = !process.argv.includes('--no-pictures');
const { parseObj } = await import('../dist/mesh/obj.js');
const { LimitEvaluator } = await import('../dist/eval/limit.js');
const { UVEvaluator } = await import('../dist/eval/uv.js');
const { DisplacedEvaluator, encodePfm } = await import('../dist/eval/displacement.js');
const { GpuSurface, planSurface } = await import('../dist/gpu/gpuSurface.js');
const { frameCamera, viewProjection, bounds } = await import('../dist/gpu/camera.js');
const { adaptiveFactors } = await import('../dist/tess/factors.js');
const { tessellateAdaptive } = await import('../dist/tess/adaptive.js');
const { tessLayout, tessellateUniform } = await import('../dist/tess/uniform.js');
const { requestNodeDevice } = await import('../dist/node/gpu.js');

const { bumps } = await import('./maps.mjs');
const build = join(root, 'build', 'displacement');
mkdirSync(build, { recursive: true });
const img = join(root, 'docs', 'img');

const map = bumps(512);
const mapFile = join(build, 'bumps.pfm');
writeFileSync(mapFile, encodePfm(map));
const SCALE = 0.25;
const model = join(root, '..', 'shared', 'meshes', 'models', 'bigguy.obj');

// Pictures, by the CLI: the factors colouring, smooth and displaced (same view, 0.5 px).
const cliRun = (...args) =>
  execFileSync(process.execPath, [join(root, 'dist', 'cli', 'main.js'), ...args], { cwd: root, encoding: 'utf8' }).trim();
if (pictures) {
  const view = ['--size', '480x480', '--adaptive', '--color', 'factors', '--force'];
  console.log(cliRun('render', model, '-o', join(img, 'adaptive-bigguy-smooth-factors.png'), ...view));
  console.log(
    cliRun(
      'render',
      model,
      '-o',
      join(img, 'adaptive-bigguy-displaced-factors.png'),
      ...view,
      '--displacement',
      mapFile,
      '--displacement-scale',
      String(SCALE),
    ),
  );
}

// Agreement and cost, Big Guy at 1024×768 framed as the CLI frames it (0.5 px).
const W = 1024,
  H = 768;
const nd = await requestNodeDevice();
const device = nd.device;
const { cage } = parseObj(readFileSync(model, 'utf8'), { file: model });
const prepared = planSurface(cage);
const { plan } = prepared;
const base = plan.base;
const smoothEval = new LimitEvaluator(plan, cage.positions);
const dispEval = new DisplacedEvaluator(smoothEval, new UVEvaluator(cage), map, { scale: SCALE });
const box = bounds(tessellateUniform(plan, base, dispEval, 2).positions);
const camera = frameCamera(box.min, box.max, W, H);
const settings = { viewProjection: viewProjection(camera, W, H), eye: camera.eye, width: W, height: H, errorPx: 0.5 };
const surface = new GpuSurface(device, prepared, { displacement: { map, scale: SCALE } });
const { mesh } = surface;
const frame = async (displaced) => {
  const enc = device.createCommandEncoder();
  const t0 = performance.now();
  surface.encodeAdaptive(enc, settings, { displace: displaced });
  device.queue.submit([enc.finish()]);
  await device.queue.onSubmittedWorkDone();
  return performance.now() - t0;
};
await frame(true); // subdivision passes, pipelines: warm-up
await frame(false);
const REPS = 5;
const smoothMs = [],
  dispMs = [];
let smoothStats, dispStats;
for (let r = 0; r < REPS; r++) {
  smoothMs.push(await frame(false));
  smoothStats ??= await mesh.readStats();
  dispMs.push(await frame(true));
}
dispStats = await mesh.readStats();
const gpuFactors = await mesh.readFactors();
const gpuTess = await mesh.readTessellation();
// The CPU: factors on the displaced surface (float64), and its tessellation with the GPU's factors.
const layout = tessLayout(plan, base);
let t0 = performance.now();
const cpuFactors = adaptiveFactors(plan, base, layout, dispEval, settings);
const cpuFactorMs = performance.now() - t0;
t0 = performance.now();
const want = tessellateAdaptive(plan, base, dispEval, gpuFactors);
const cpuTessMs = performance.now() - t0;
let differ = 0,
  maxOff = 0,
  cullDiffer = 0;
const nE = gpuFactors.edge.length;
const all = (f) => [...f.edge, ...f.face];
const g = all(gpuFactors),
  c = all(cpuFactors);
for (let i = 0; i < g.length; i++) {
  if (g[i] !== c[i]) differ++;
  if (i >= nE && (g[i] === 0) !== (c[i] === 0)) cullDiffer++;
  else maxOff = Math.max(maxOff, Math.abs(g[i] - c[i]));
}
const sameTris = want.triangles.length === gpuTess.triangles.length && want.triangles.every((x, i) => x === gpuTess.triangles[i]);
let perr = 0,
  diag = Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
let over1 = 0,
  maxDeg = 0;
for (let i = 0; i < want.positions.length / 3; i++) {
  let dot = 0;
  for (let k = 0; k < 3; k++) {
    perr = Math.max(perr, Math.abs(gpuTess.positions[3 * i + k] - want.positions[3 * i + k]));
    dot += gpuTess.normals[3 * i + k] * want.normals[3 * i + k];
  }
  const e = (Math.acos(Math.min(1, dot)) * 180) / Math.PI;
  maxDeg = Math.max(maxDeg, e);
  if (e > 1) over1++;
}
surface.destroy();
device.destroy();

const fmt = (x) => x.toFixed(0);
const table = [
  '| surface | triangles | vertices | GPU adaptive frame |',
  '| --- | ---: | ---: | ---: |',
  `| smooth (GpuSubdivision.encodeAdaptive) | ${smoothStats.triangles.toLocaleString('en')} | ${smoothStats.vertices.toLocaleString('en')} | ${fmt(median(smoothMs))} ms |`,
  `| displaced (GpuDisplacement.encodeAdaptive) | ${dispStats.triangles.toLocaleString('en')} | ${dispStats.vertices.toLocaleString('en')} | ${fmt(median(dispMs))} ms |`,
].join('\n');
const agreement = `GPU factors vs the CPU's adaptiveFactors on the DisplacedEvaluator: ${differ} of ${g.length} differ (largest difference ${maxOff}; culling decisions differing: ${cullDiffer}); the CPU's tessellateAdaptive with the GPU's factors: ${sameTris ? 'the same triangles' : 'DIFFERENT triangles'}, positions within ${(perr / diag).toExponential(2)} × the diagonal, normals: ${over1} of ${want.positions.length / 3} vertices differ by more than 1° (at most ${maxDeg.toFixed(1)}°). CPU (float64, one run): factors ${fmt(cpuFactorMs)} ms, tessellation ${fmt(cpuTessMs)} ms.`;
console.log(table);
console.log(agreement);
if (writeDoc) {
  replaceSection(
    join(root, 'docs', 'benchmarks.md'),
    'Adaptive displacement (bench/displacement-adaptive.mjs)',
    `Big Guy (1 450 faces), bench/displacement.mjs's 512² bumps at scale ${SCALE}, ${W}×${H}, 0.5 px, framed as the CLI frames it, on ${nd.adapterName} — CPU emulation of a GPU, so the times compare the two passes with each other, not with hardware; medians of ${REPS} frames (wall clock, submit to onSubmittedWorkDone; a frame is the whole adaptive pass: factors, counts, scan, writing — and with the map the factor samples' and the vertices' displacement), one run, commit ${commitOf(root)}.\n\n${table}\n\n${agreement}`,
  );
}
