#!/usr/bin/env node
// The adaptive pass's writers on their own: process CPU time of the points writers (in
// stored-patch regions, then the others) and of the triangle writer, each recorded alone after
// one whole adaptive frame on the framed view of `ccsubdiv bench --mode both` (static, 0.5 px),
// and of the whole frame. On SwiftShader (CPU emulation) the passes run on this process's
// threads, so CPU time is the instruction-count proxy (bench/passcpu.mjs has the argument).
// With `--against DIR` (a directory holding another build's dist/, e.g. a copy of main's) both
// builds run in this process, frame by frame alternately, so the other jobs on the machine load
// both alike: the table gives each one's median and the median of the per-round ratios.
//
// usage: node bench/adaptivecpu.mjs MODEL [--rounds N] [--size WxH] [--against DIR] [--models DIR]
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const opt = (name, fallback) => (argv.includes(name) ? argv[argv.indexOf(name) + 1] : fallback);
const name = argv[0];
if (!name || name.startsWith('--')) {
  console.error('usage: node bench/adaptivecpu.mjs MODEL [--rounds N] [--size WxH] [--against DIR] [--models DIR]');
  process.exit(2);
}
const models = opt('--models', join(root, '..', 'shared', 'meshes', 'models'));
const rounds = Number(opt('--rounds', 9));
const [W, H] = opt('--size', '640x480').split('x').map(Number);
const against = opt('--against', null);

/** A build's surface on the framed view, and its tests: records into an encoder. */
async function setup(dir) {
  const { requestNodeDevice } = await import(join(dir, 'dist', 'node', 'gpu.js'));
  const { readObjFile } = await import(join(dir, 'dist', 'node', 'files.js'));
  const { GpuSurface, planSurface } = await import(join(dir, 'dist', 'gpu', 'gpuSurface.js'));
  const { cage } = readObjFile(join(models, `${name}.obj`));
  const prepared = planSurface(cage, { uvs: false });
  const { device } = await requestNodeDevice();
  const surface = new GpuSurface(device, prepared, { gpu: { maxTriangles: 2 ** 25, maxAdaptiveTriangles: 2 ** 22 } });
  surface.setCage(cage.positions);
  await surface.measureBounds(prepared.nonQuads ? 2 : 1);
  const { settings } = surface.view(W, H, { errorPx: 0.5 });
  const run = async (record) => {
    const enc = device.createCommandEncoder();
    record(enc);
    device.queue.submit([enc.finish()]);
    await device.queue.onSubmittedWorkDone();
  };
  const frame = (enc) => surface.encodeAdaptive(enc, settings);
  await run(frame);
  // The writers alone, reading what that frame counted (AdaptivePass's own pipelines and grids).
  const pass = surface.mesh.adaptive;
  // A build with the stored-patch points writer has its third indirect grid (bytes 24–35).
  const split = pass.writeArgs.size >= 36;
  const writers = (f) => (enc) => {
    const p = enc.beginComputePass();
    p.setBindGroup(0, pass.writeBindGroup);
    f(p);
    p.end();
  };
  const points = writers((p) => {
    if (split) {
      p.setPipeline(pass.pipeline('writeAdaptivePatchPoints'));
      p.dispatchWorkgroupsIndirect(pass.writeArgs, 24);
    }
    p.setPipeline(pass.pipeline('writeAdaptivePoints'));
    p.dispatchWorkgroupsIndirect(pass.writeArgs, 0);
  });
  const triangles = writers((p) => {
    p.setPipeline(pass.pipeline('writeAdaptiveTriangles'));
    p.dispatchWorkgroupsIndirect(pass.writeArgs, 12);
  });
  return { run, tests: { 'points writers': points, 'triangle writer': triangles, 'adaptive frame': frame } };
}

const builds = [await setup(root)];
if (against) builds.push(await setup(against));
const names = Object.keys(builds[0].tests);
const times = builds.map(() => Object.fromEntries(names.map((k) => [k, []])));
for (const b of builds) for (const k of names) await b.run(b.tests[k]); // warm-up
for (let r = 0; r < rounds; r++) {
  for (const k of names) {
    for (let i = 0; i < builds.length; i++) {
      const c0 = process.cpuUsage();
      await builds[i].run(builds[i].tests[k]);
      const c = process.cpuUsage(c0);
      times[i][k].push((c.user + c.system) / 1000);
    }
  }
}
const median = (xs) => [...xs].sort((a, b) => a - b)[xs.length >> 1];
const head = against ? '| stage | this build, CPU ms | other build, CPU ms | this / other |' : '| stage | CPU ms |';
console.log(`${name}, ${W}×${H}, 0.5 px, static; medians of ${rounds} rounds (process CPU time; SwiftShader = CPU emulation)\n`);
console.log(head);
console.log(against ? '| --- | ---: | ---: | ---: |' : '| --- | ---: |');
for (const k of names) {
  const a = times[0][k];
  if (!against) {
    console.log(`| ${k} | ${median(a).toFixed(1)} |`);
    continue;
  }
  const b = times[1][k];
  console.log(`| ${k} | ${median(a).toFixed(1)} | ${median(b).toFixed(1)} | ${median(a.map((x, i) => x / b[i])).toFixed(2)} |`);
}
process.exit(0);
