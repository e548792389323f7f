#!/usr/bin/env node
// The uniform tessellation pass's process CPU time per static frame, next to a trivial write
// kernel's for the same bytes (24 per vertex, 12 per triangle), on this machine's adapter. On
// SwiftShader (CPU emulation) the pass runs on this process's threads, so its user + system time
// is the instruction-count proxy, far less sensitive to other jobs on the machine than the wall
// clock or timestamp queries (docs/benchmarks.md, "The fixed pass, flat writers"). Median of the
// frames after 2 warm-ups; encode → submit → onSubmittedWorkDone each.
//
// usage: node bench/passcpu.mjs MODEL K [FRAMES] [--models DIR]
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const di = argv.indexOf('--models');
const models = di >= 0 ? argv.splice(di, 2)[1] : join(root, '..', 'shared', 'meshes', 'models');
const [name, Ks, fr] = argv;
if (!name || !Ks) {
  console.error('usage: node bench/passcpu.mjs MODEL K [FRAMES] [--models DIR]');
  process.exit(2);
}
const K = Number(Ks);
const frames = Number(fr ?? 7);
const { requestNodeDevice } = await import('../dist/node/gpu.js');
const { readObjFile } = await import('../dist/node/files.js');
const { GpuSubdivision } = await import('../dist/gpu/subdivision.js');
const { buildPlan } = await import('../dist/plan/plan.js');
const cage = readObjFile(join(models, `${name}.obj`)).cage;
const plan = buildPlan(cage);
const { device, adapterName } = await requestNodeDevice();
const gpu = new GpuSubdivision(device, plan, plan.base, {});
gpu.setCage(cage.positions);

async function frame(record) {
  const enc = device.createCommandEncoder();
  record(enc);
  device.queue.submit([enc.finish()]);
  await device.queue.onSubmittedWorkDone();
}
/** Median process CPU ms of one frame of `record`. */
async function cpuMs(record) {
  await frame(record);
  await frame(record);
  const xs = [];
  for (let i = 0; i < frames; i++) {
    const c0 = process.cpuUsage();
    await frame(record);
    const c = process.cpuUsage(c0);
    xs.push((c.user + c.system) / 1000);
  }
  xs.sort((a, b) => a - b);
  return xs[xs.length >> 1];
}

const tess = await cpuMs((enc) => gpu.encode(enc, { segments: K }));
const size = gpu.outputSize(K);
const bytes = Math.ceil((24 * size.vertices + 12 * size.triangles) / 256) * 256;
const out = device.createBuffer({ size: bytes, usage: GPUBufferUsage.STORAGE });
const module = device.createShaderModule({
  code: `@group(0) @binding(0) var<storage, read_write> o: array<vec4u>;
@compute @workgroup_size(256) fn main(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) n: vec3u) {
  let total = arrayLength(&o);
  for (var i = id.x; i < total; i += n.x * 256u) { o[i] = vec4u(i); }
}`,
});
const pipeline = device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: 'main' } });
const group = device.createBindGroup({ layout: pipeline.getBindGroupLayout(0), entries: [{ binding: 0, resource: { buffer: out } }] });
const write = await cpuMs((enc) => {
  const pass = enc.beginComputePass();
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, group);
  pass.dispatchWorkgroups(Math.ceil(bytes / 16 / 256 / 16)); // 16 vec4<u32> per thread
  pass.end();
});
console.log(
  `${name} K=${K} (${adapterName}): tessellation ${tess.toFixed(1)} CPU ms, write kernel ${write.toFixed(1)} CPU ms (${((100 * write) / tess).toFixed(1)} %), ${((1e6 * tess) / size.vertices).toFixed(0)} CPU ns/vertex`,
);
process.exit(0);
