/// <reference types="@webgpu/types" preserve="true" />
/**
 * A GPUDevice in Node, from the `webgpu` package (Dawn). The library (src/gpu) takes a device
 * and never creates one; this is where the CLI, the tests and the benchmarks get theirs.
 *
 * On a machine without a GPU the only Vulkan driver Dawn accepts is SwiftShader: Mesa's
 * llvmpipe (lavapipe) is refused by Dawn ("Vulkan shaderUniform*ArrayDynamicIndexing
 * required" while initialising the adapter), and SwiftShader is what Debian's `chromium` ships, at
 * /usr/lib/chromium/vk_swiftshader_icd.json. So when VK_ICD_FILENAMES is unset and that file
 * exists, we point the Vulkan loader at it (before Dawn creates its instance). A real GPU is
 * used instead when the caller sets VK_ICD_FILENAMES to its ICD.
 */
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { CcError } from '../mesh/errors.js';

export const SWIFTSHADER_ICD = '/usr/lib/chromium/vk_swiftshader_icd.json';

export interface NodeDeviceOptions {
  /** Limits on top of the ones raised here (each must be within the adapter's). */
  requiredLimits?: Record<string, number>;
  powerPreference?: GPUPowerPreference;
}

export interface NodeDevice {
  device: GPUDevice;
  adapter: GPUAdapter;
  /** e.g. "google swiftshader (SwiftShader driver 5.0.0)". */
  adapterName: string;
}

/** Limits raised to the adapter's own values (large meshes need big storage buffers). */
const RAISED_LIMITS = ['maxStorageBufferBindingSize', 'maxBufferSize', 'maxStorageBuffersPerShaderStage'] as const;

const UNAVAILABLE =
  'WebGPU is unavailable: no GPU adapter found (Node uses Dawn over Vulkan; on Debian install the packages chromium, for the SwiftShader driver, and libvulkan1)';

let gpu: Promise<GPU> | undefined;

/**
 * The `webgpu` package (Dawn), loaded on first use: it is an optional peer dependency of
 * ccsubdiv, so the rest of `ccsubdiv/node` (files, PNG) and the CLI's CPU commands work without it.
 */
async function loadDawn(): Promise<{ create: (flags: string[]) => GPU; globals: object }> {
  try {
    return (await import('webgpu')) as unknown as { create: (flags: string[]) => GPU; globals: object };
  } catch (e) {
    const code = (e as NodeJS.ErrnoException).code;
    if (code === 'ERR_MODULE_NOT_FOUND' || code === 'MODULE_NOT_FOUND') {
      throw new CcError(
        'gpu',
        "WebGPU in Node needs the 'webgpu' package (Dawn), an optional peer dependency of ccsubdiv: npm install webgpu",
      );
    }
    throw new CcError('gpu', `the 'webgpu' package (Dawn) failed to load: ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`);
  }
}

/** The navigator.gpu of this process (created once), WebGPU's globals (GPUBufferUsage, …) installed. */
function nodeGpu(): Promise<GPU> {
  gpu ??= createNodeGpu();
  return gpu;
}

async function createNodeGpu(): Promise<GPU> {
  const { create, globals } = await loadDawn();
  if (process.env.VK_ICD_FILENAMES === undefined && existsSync(SWIFTSHADER_ICD)) process.env.VK_ICD_FILENAMES = SWIFTSHADER_ICD;
  // Without it the Vulkan loader prints "XDG_RUNTIME_DIR is invalid" twice on stderr (it
  // probes for a display we never use): harmless, but it would break one-line CLI errors.
  if (process.env.XDG_RUNTIME_DIR === undefined) process.env.XDG_RUNTIME_DIR = tmpdir();
  const g = globalThis as Record<string, unknown>;
  for (const [k, v] of Object.entries(globals)) if (g[k] === undefined) g[k] = v;
  // Dawn quantises timestamp queries to 2^16 ns unless told not to (the `timestamp_quantization`
  // toggle, a browser's defence against timing attacks); the benchmarks want the real values.
  return create(['disable-dawn-features=timestamp_quantization']);
}

/** Adapter name from its info: vendor, architecture, then device or description in brackets. */
export function describeAdapter(adapter: GPUAdapter): string {
  const i = adapter.info;
  const head = [i.vendor, i.architecture].filter((s) => s).join(' ');
  const detail = i.description || i.device;
  return [head, detail ? `(${detail})` : ''].filter((s) => s).join(' ') || 'unknown adapter';
}

/**
 * Requests an adapter and a device: feature 'timestamp-query' when the adapter has it, the
 * storage-buffer limits raised to the adapter's. Throws a `CcError` of kind 'gpu' when there is
 * no adapter or the device request fails.
 */
export async function requestNodeDevice(opts: NodeDeviceOptions = {}): Promise<NodeDevice> {
  const adapter = await (await nodeGpu()).requestAdapter(opts.powerPreference ? { powerPreference: opts.powerPreference } : undefined);
  if (!adapter) throw new CcError('gpu', UNAVAILABLE);
  const requiredFeatures: GPUFeatureName[] = adapter.features.has('timestamp-query') ? ['timestamp-query'] : [];
  const requiredLimits: Record<string, number> = {};
  const limits = adapter.limits as unknown as Record<string, number>;
  for (const k of RAISED_LIMITS) if (typeof limits[k] === 'number') requiredLimits[k] = limits[k];
  Object.assign(requiredLimits, opts.requiredLimits);
  let device: GPUDevice;
  try {
    device = await adapter.requestDevice({ requiredFeatures, requiredLimits, label: 'ccsubdiv' });
  } catch (e) {
    throw new CcError('gpu', `WebGPU device request failed on ${describeAdapter(adapter)}: ${e instanceof Error ? e.message : String(e)}`);
  }
  return { device, adapter, adapterName: describeAdapter(adapter) };
}

let available: Promise<boolean> | undefined;

/**
 * Whether a WebGPU adapter exists in this process (cached). For tests that should be skipped
 * where there is none — but only when told so (CCSUBDIV_NO_GPU=1); see test/gpu/device.ts.
 */
export function gpuAvailable(): Promise<boolean> {
  available ??= nodeGpu()
    .then((g) => g.requestAdapter())
    .then((a) => a !== null)
    .catch(() => false);
  return available;
}
