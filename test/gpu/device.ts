/**
 * The GPU tests' device (not a test file). GPU tests run wherever WebGPU exists — SwiftShader
 * in CI — and are skipped only when CCSUBDIV_NO_GPU=1 says so; a machine without an adapter
 * and without that variable fails them, loudly, instead of passing by skipping.
 */
import type { DisplacementMap } from '../../src/eval/displacement.js';
import { inflateSync } from 'node:zlib';
import { expect } from 'vitest';
import { type NodeDevice, gpuAvailable, requestNodeDevice } from '../../src/node/gpu.js';

export const NO_GPU = process.env.CCSUBDIV_NO_GPU === '1';

/** A fresh device; throws (failing the suite) when there is no adapter. `uncaptured` collects errors no scope caught. */
export async function testDevice(): Promise<NodeDevice & { uncaptured: string[] }> {
  if (!(await gpuAvailable()))
    throw new Error('no WebGPU adapter (install chromium and libvulkan1, or set CCSUBDIV_NO_GPU=1 to skip the GPU tests)');
  const d = await requestNodeDevice();
  const uncaptured: string[] = [];
  d.device.onuncapturederror = (e) => uncaptured.push(e.error.message);
  return { ...d, uncaptured };
}

/** Runs `fn` inside validation and internal error scopes and expects neither to catch anything. */
export async function expectNoGpuErrors<T>(device: GPUDevice, fn: () => Promise<T> | T): Promise<T> {
  device.pushErrorScope('validation');
  device.pushErrorScope('internal');
  device.pushErrorScope('out-of-memory');
  let result: T;
  try {
    result = await fn();
  } finally {
    const errors = [await device.popErrorScope(), await device.popErrorScope(), await device.popErrorScope()];
    expect(errors.map((e) => e?.message ?? null)).toEqual([null, null, null]);
  }
  return result;
}

/** RGB pixels of a PNG written by encodePng (one IDAT, filter 0 on every row). */
export function decodePng(png: Uint8Array): { width: number; height: number; rgb: Uint8Array } {
  const dv = new DataView(png.buffer, png.byteOffset, png.byteLength);
  let width = 0;
  let height = 0;
  const idat: Uint8Array[] = [];
  for (let o = 8; o < png.length; ) {
    const len = dv.getUint32(o);
    const type = String.fromCharCode(...png.subarray(o + 4, o + 8));
    if (type === 'IHDR') {
      width = dv.getUint32(o + 8);
      height = dv.getUint32(o + 12);
    } else if (type === 'IDAT') idat.push(png.subarray(o + 8, o + 8 + len));
    o += 12 + len;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const rgb = new Uint8Array(3 * width * height);
  for (let y = 0; y < height; y++) {
    if (raw[y * (3 * width + 1)] !== 0) throw new Error('decodePng: only filter 0 rows');
    rgb.set(raw.subarray(y * (3 * width + 1) + 1, (y + 1) * (3 * width + 1)), 3 * width * y);
  }
  return { width, height, rgb };
}

/** The GPU displacement tests' map: bumps sin(3·2πU)·cos(2·2πV) around 0.5 (scalar), a swirl plus those bumps (vector); R×R texels, rows top to bottom. */
export function proceduralMap(R: number, channels: 1 | 3): DisplacementMap {
  const TAU = 2 * Math.PI;
  const data = new Float32Array(R * R * channels);
  for (let y = 0; y < R; y++) {
    for (let x = 0; x < R; x++) {
      const U = (x + 0.5) / R;
      const V = 1 - (y + 0.5) / R;
      const h = 0.5 + 0.5 * Math.sin(3 * TAU * U) * Math.cos(2 * TAU * V);
      data.set(channels === 1 ? [h] : [0.3 * Math.cos(TAU * V), 0.3 * Math.sin(2 * TAU * U), h], (y * R + x) * channels);
    }
  }
  return { width: R, height: R, channels, data };
}

/**
 * `device`, except that its out-of-memory error scope reports the allocation of the buffer
 * labelled `label` refused (what a device out of memory does): for the refusal paths of
 * src/gpu/allocations.ts, which no real allocation on SwiftShader reaches on demand.
 */
export function refusingDevice(device: GPUDevice, label: string): GPUDevice {
  let lastLabel = '';
  return new Proxy(device, {
    get(target, key) {
      if (key === 'createBuffer') {
        return (desc: GPUBufferDescriptor) => {
          lastLabel = desc.label ?? '';
          return target.createBuffer(desc);
        };
      }
      if (key === 'popErrorScope') {
        return async () => {
          const refused = lastLabel === label;
          const real = await target.popErrorScope();
          return real ?? (refused ? ({ message: 'out of memory (simulated)' } as GPUError) : null);
        };
      }
      const v = Reflect.get(target, key, target);
      return typeof v === 'function' ? v.bind(target) : v;
    },
  });
}
