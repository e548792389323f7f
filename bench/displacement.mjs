#!/usr/bin/env node
// Displacement on the GPU (src/gpu/displacement.ts): the before/after pictures of
// docs/displacement.md, rendered by the CLI (`ccsubdiv render … --displacement`), and the
// per-frame cost of the displacement pass against the uniform tessellation pass it follows
// (medians of wall-clock submit → onSubmittedWorkDone, same run, same adapter — SwiftShader
// here: CPU emulation, not a GPU's speed) and against the CPU's DisplacedEvaluator.
// The maps are procedural (generated here into build/, never fetched): scalar bumps and a
// tangent-space vector pattern, as PFM.
//
// usage: node bench/displacement.mjs [--no-doc]   (after `make build`)
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf, median, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const writeDoc = !process.argv.includes('--no-doc');
const { parseObj } = await import('../dist/mesh/obj.js');
const { LimitEvaluator } = await import('../dist/eval/limit.js');
const { UVEvaluator } = await import('../dist/eval/uv.js');
const { DisplacedEvaluator, encodePfm } = await import('../dist/eval/displacement.js');
const { GpuSurface, planSurface } = await import('../dist/gpu/gpuSurface.js');
const { tessellateUniform } = await import('../dist/tess/uniform.js');
const { requestNodeDevice } = await import('../dist/node/gpu.js');

const { bumps, swirl } = await import('./maps.mjs');
const build = join(root, 'build', 'displacement');
mkdirSync(build, { recursive: true });
const img = join(root, 'docs', 'img');

const maps = { bumps: bumps(512), swirl: swirl(512) };
for (const [name, m] of Object.entries(maps)) writeFileSync(join(build, `${name}.pfm`), encodePfm(m));

// Pictures, by the CLI.
const model = join(root, '..', 'shared', 'meshes', 'models', 'bigguy.obj');
const cliRun = (...args) =>
  execFileSync(process.execPath, [join(root, 'dist', 'cli', 'main.js'), ...args], { cwd: root, encoding: 'utf8' }).trim();
const view = ['--size', '480x480', '--segments', '8', '--force'];
const pictures = [
  ['displacement-bigguy-smooth.png', []],
  ['displacement-bigguy-scalar.png', ['--displacement', join(build, 'bumps.pfm'), '--displacement-scale', '0.25']],
  ['displacement-bigguy-vector.png', ['--displacement', join(build, 'swirl.pfm'), '--displacement-scale', '0.25', '--vector']],
];
for (const [file, args] of pictures) console.log(cliRun('render', model, '-o', join(img, file), ...view, ...args));

// Per-frame cost.
const nd = await requestNodeDevice();
const device = nd.device;
const { cage } = parseObj(readFileSync(model, 'utf8'), { file: model });
const prepared = planSurface(cage);
const { plan } = prepared;
const base = plan.base;
const rows = [];
const REPS = 9;
for (const K of [4, 8]) {
  for (const vector of [false, true]) {
    const map = vector ? maps.swirl : maps.bumps;
    // The surface's passes timed one by one: the mesh's, the UV cage's, the displacement.
    const surface = new GpuSurface(device, prepared, { displacement: { map, scale: 0.25, vector } });
    const { mesh, uv, displacement: disp } = surface;
    const frame = async (what) => {
      const enc = device.createCommandEncoder();
      const t0 = performance.now();
      if (what !== 'disp') mesh.encode(enc, { segments: K });
      if (what === 'uv') uv.encode(enc, { segments: K });
      if (what === 'disp') disp.encode(enc);
      device.queue.submit([enc.finish()]);
      await device.queue.onSubmittedWorkDone();
      return performance.now() - t0;
    };
    await frame('uv'); // subdivision passes, warm-up
    await frame('disp');
    const tess = [],
      uvt = [],
      dsp = [];
    for (let r = 0; r < REPS; r++) {
      tess.push(await frame('tess'));
      uvt.push((await frame('uv')) - tess.at(-1));
      dsp.push(await frame('disp'));
    }
    const t0 = performance.now();
    const cpu = tessellateUniform(
      plan,
      base,
      new DisplacedEvaluator(new LimitEvaluator(plan, cage.positions), new UVEvaluator(cage), map, { scale: 0.25, vector }),
      K,
    );
    const cpuMs = performance.now() - t0;
    const flatT0 = performance.now();
    tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), K);
    const flatMs = performance.now() - flatT0;
    rows.push({
      K,
      vector,
      vertices: cpu.positions.length / 3,
      tess: median(tess),
      uv: median(uvt),
      disp: median(dsp),
      cpu: cpuMs,
      flat: flatMs,
    });
    surface.destroy();
  }
}
device.destroy();
const fmt = (x) => x.toFixed(1);
const table = [
  '| K | map | vertices | tessellation pass | + UV tessellation | displacement pass | CPU tessellation | CPU displaced |',
  '| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |',
  ...rows.map(
    (r) =>
      `| ${r.K} | ${r.vector ? 'vector' : 'scalar'} | ${r.vertices.toLocaleString('en')} | ${fmt(r.tess)} ms | ${fmt(r.uv)} ms | ${fmt(r.disp)} ms | ${fmt(r.flat)} ms | ${fmt(r.cpu)} ms |`,
  ),
].join('\n');
console.log(table);
if (writeDoc) {
  replaceSection(
    join(root, 'docs', 'benchmarks.md'),
    'Displacement (bench/displacement.mjs)',
    `Big Guy (1 450 faces; its UVs in the default face-varying mode), 512² maps, on ${nd.adapterName} — CPU emulation of a GPU, so the GPU columns compare passes with each other, not with hardware; medians of ${REPS} frames (wall clock, submit to onSubmittedWorkDone), one run, commit ${commitOf(root)}. The CPU columns are one run of the float64 tessellator, smooth and displaced.\n\n${table}`,
  );
}
