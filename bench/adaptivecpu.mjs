#!/usr/bin/env node
// The adaptive pass's stages on their own: process CPU time of the factor leaves, the edge and
// face factors, the first count (with its prefix sum), the budget step and second count, the
// points writers and the triangle writer, each recorded alone (onlyStages) after one whole
// adaptive frame on the framed view of `ccsubdiv bench --mode both` (static, 0.5 px), and of the
// whole frame. On SwiftShader (CPU emulation) the passes run on this process's
// threads, so CPU time is the instruction-count proxy (bench/passcpu.mjs has the argument).
// With `--against DIR` (a directory holding another build's dist/, e.g. a copy of main's) both
// builds run in this process, frame by frame alternately, so the other jobs on the machine load
// both alike: the table gives each one's median and the median of the per-round ratios.
//
// usage: node bench/adaptivecpu.mjs MODEL [--rounds N] [--size WxH] [--against DIR] [--models DIR] [--tests A,B]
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
  // Each stage alone, reading what that frame left (AdaptiveTessellationSettings.onlyStages).
  const only =
    (...stages) =>
    (enc) =>
      surface.encodeAdaptive(enc, { ...settings, onlyStages: stages });
  const tests = {
    'factor leaves': only('patch leaves', 'other leaves'),
    'edge and face factors': only('factors'),
    'count + scan': only('count'),
    'budget step + recount': only('recount'),
    'points writers': only('points'),
    'triangle writer': only('triangles'),
    'adaptive frame': frame,
  };
  return { run, tests };
}

const builds = [await setup(root)];
if (against) builds.push(await setup(against));
// --tests 'triangle writer,adaptive frame': only these rows.
const picked = opt('--tests', null)?.split(',');
const names = Object.keys(builds[0].tests).filter((k) => !picked || picked.includes(k));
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
