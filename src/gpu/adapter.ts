/**
 * Adapter heuristics: the defaults GpuSubdivision takes for its kernels' shapes from the
 * adapter (a GPU, or a CPU emulator such as SwiftShader), each overridable by an option.
 */

/**
 * Threads per workgroup for the kernels that give each cage face one workgroup (the adaptive
 * writer, the displacement's sampler): 64 on a GPU; 4 on a CPU emulator (SwiftShader, llvmpipe, WARP), which runs
 * a workgroup's invocations one SIMD group of 4 after another, the idle ones too, so a face's
 * few points would pay for 60 idle threads (1.7× on Big Guy at K = 10, 6.8× at K = 2; see
 * docs/benchmarks.md). The adapter is known from `device.adapterInfo` where the browser has it.
 */
export function faceWorkgroupSize(device: GPUDevice): number {
  return isCpuEmulator(device) ? 4 : 64;
}

/**
 * Threads per workgroup of the uniform pass's flat writers (a thread per work item of every
 * face, tessellate.wgsl): 64 on a GPU and on a CPU emulator alike — a workgroup there is 16 SIMD
 * groups of 4 run in turn, and the flat grid leaves idle threads only in its last workgroup.
 * bench/tuning.mjs measures 16, 64 and 256.
 */
export function writeWorkgroupSize(_device: GPUDevice): number {
  return 64;
}

/**
 * Interior points of one row that one thread of the uniform pass's row writer evaluates in turn
 * (its work item; patchLineReduce in evaluate.wgsl reduces a stored patch's row once for them):
 * a whole row on a CPU emulator, which runs a SIMD group's 4 lanes in step and pays per item; 4
 * on a GPU, for more and shorter items across its wide waves (a guess: no GPU has measured it;
 * bench/tuning.mjs does).
 */
export function rowRunLength(device: GPUDevice): number {
  return isCpuEmulator(device) ? 1 << 16 : 4;
}

/**
 * How the subdivision pass runs the ring iteration (ring.wgsl): 'one' dispatch per chunk, its
 * workgroups taking whole rings through every block with barriers between (a GPU: dispatches
 * cost more than the work of a small mesh's rings — unmeasured, no GPU here), or a dispatch
 * 'per-block' on a CPU emulator, whose barriers switch coroutines (SwiftShader: the one
 * dispatch took 1.74× the CPU time on Big Guy).
 */
export function ringDispatchMode(device: GPUDevice): 'one' | 'per-block' {
  return isCpuEmulator(device) ? 'per-block' : 'one';
}

/** WebGPU on the CPU (SwiftShader, llvmpipe, WARP), from `device.adapterInfo` where the browser has it. */
export function isCpuEmulator(device: GPUDevice): boolean {
  const info = (device as GPUDevice & { adapterInfo?: GPUAdapterInfo }).adapterInfo;
  return info ? isCpuEmulatorInfo(info) : false;
}

/** The same test on an adapter's info (`GPUAdapter.info`): what the CLI asks before it picks the CPU tessellator. */
export function isCpuEmulatorInfo(info: Pick<GPUAdapterInfo, 'vendor' | 'architecture' | 'device' | 'description'>): boolean {
  const name = `${info.vendor} ${info.architecture} ${info.device} ${info.description}`;
  return /swiftshader|llvmpipe|lavapipe|microsoft basic render|warp/i.test(name);
}
