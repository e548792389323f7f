/**
 * Zero-copy engine interop (docs/integration.md): GpuSubdivision's output buffers bound as a
 * plain vertex buffer (stride 24: position float32x3 at 0, normal float32x3 at 12) and a uint32
 * index buffer and drawn with drawIndexedIndirect from the GPU-written indexed arguments, fixed
 * and adaptive, cover the same pixels as SurfaceRenderer's own draw; the indexed arguments
 * equal the non-indexed ones; `outputVersion` counts reallocations; SurfaceRenderer.encodeDraw
 * draws into a caller's pass (one sample, the caller's depth-32 buffer, a model matrix).
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Camera, bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { SurfaceRenderer } from '../../src/gpu/render.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { NodeDevice } from '../../src/node/gpu.js';
import { buildPlan } from '../../src/plan/plan.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, expectNoGpuErrors, testDevice } from './device.js';

const W = 96;
const H = 72;

/** A minimal engine: its own pipeline with vertex buffers, a depth32float buffer, one sample. */
const ENGINE_WGSL = /* wgsl */ `
struct U { vp: mat4x4f, model: mat4x4f }
@group(0) @binding(0) var<uniform> u: U;
struct Out { @builtin(position) clip: vec4f, @location(0) n: vec3f }
@vertex fn vs(@location(0) p: vec3f, @location(1) n: vec3f) -> Out {
  return Out(u.vp * u.model * vec4f(p, 1.0), n);
}
@fragment fn fs(i: Out) -> @location(0) vec4f { return vec4f(0.0, 0.0, 0.0, 1.0); }
`;

function coverage(rgb: Uint8Array): Uint8Array {
  const m = new Uint8Array(rgb.length / 3);
  for (let i = 0; i < m.length; i++) m[i] = Math.min(rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!) < 200 ? 1 : 0;
  return m;
}
function iou(a: Uint8Array, b: Uint8Array): number {
  let inter = 0;
  let union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += a[i]! & b[i]!;
    union += a[i]! | b[i]!;
  }
  return union === 0 ? 1 : inter / union;
}

async function readTexture(device: GPUDevice, texture: GPUTexture): Promise<Uint8Array> {
  const bytesPerRow = Math.ceil((4 * W) / 256) * 256;
  const staging = device.createBuffer({ size: bytesPerRow * H, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const enc = device.createCommandEncoder();
  enc.copyTextureToBuffer({ texture }, { buffer: staging, bytesPerRow }, { width: W, height: H });
  device.queue.submit([enc.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const src = new Uint8Array(staging.getMappedRange());
  const rgb = new Uint8Array(3 * W * H);
  for (let y = 0; y < H; y++)
    for (let x = 0; x < W; x++) for (let c = 0; c < 3; c++) rgb[3 * (y * W + x) + c] = src[y * bytesPerRow + 4 * x + c]!;
  staging.unmap();
  staging.destroy();
  return rgb;
}

async function readWords(device: GPUDevice, buffer: GPUBuffer, words: number): Promise<Uint32Array> {
  const staging = device.createBuffer({ size: 4 * words, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const enc = device.createCommandEncoder();
  enc.copyBufferToBuffer(buffer, 0, staging, 0, 4 * words);
  device.queue.submit([enc.finish()]);
  await staging.mapAsync(GPUMapMode.READ);
  const out = new Uint32Array(staging.getMappedRange().slice(0));
  staging.unmap();
  staging.destroy();
  return out;
}

describe.skipIf(NO_GPU)('engine interop', () => {
  let d: NodeDevice;
  let gpu: GpuSubdivision;
  let camera: Camera;
  let color: GPUTexture;
  let depth: GPUTexture;
  let enginePipeline: GPURenderPipeline;
  let engineUniform: GPUBuffer;
  let engineGroup: GPUBindGroup;
  const cage = BUILTIN_CAGES.torus!();

  beforeAll(async () => {
    d = await testDevice();
    gpu = new GpuSubdivision(d.device, buildPlan(cage), buildTopology(cage).level);
    gpu.setCage(cage.positions);
    const box = bounds(cage.positions);
    camera = frameCamera(box.min, box.max, W, H, { eye: [1.6, 2.6, 2.8] }); // from above: the torus lies in the xz plane
    color = d.device.createTexture({
      size: { width: W, height: H },
      format: 'rgba8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    depth = d.device.createTexture({ size: { width: W, height: H }, format: 'depth32float', usage: GPUTextureUsage.RENDER_ATTACHMENT });
    const module = d.device.createShaderModule({ code: ENGINE_WGSL });
    enginePipeline = d.device.createRenderPipeline({
      layout: 'auto',
      vertex: {
        module,
        entryPoint: 'vs',
        buffers: [
          {
            arrayStride: 24,
            attributes: [
              { shaderLocation: 0, offset: 0, format: 'float32x3' },
              { shaderLocation: 1, offset: 12, format: 'float32x3' },
            ],
          },
        ],
      },
      fragment: { module, entryPoint: 'fs', targets: [{ format: 'rgba8unorm' }] },
      primitive: { topology: 'triangle-list' },
      depthStencil: { format: 'depth32float', depthWriteEnabled: true, depthCompare: 'less' },
    });
    engineUniform = d.device.createBuffer({ size: 128, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    engineGroup = d.device.createBindGroup({
      layout: enginePipeline.getBindGroupLayout(0),
      entries: [{ binding: 0, resource: { buffer: engineUniform } }],
    });
  }, 120_000);
  afterAll(() => {
    gpu?.destroy();
    d?.device.destroy();
  });

  const pass = (enc: GPUCommandEncoder) =>
    enc.beginRenderPass({
      colorAttachments: [{ view: color.createView(), clearValue: { r: 1, g: 1, b: 1, a: 1 }, loadOp: 'clear', storeOp: 'store' }],
      depthStencilAttachment: { view: depth.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'store' },
    });

  /** The engine's frame: the output buffers as vertex and index buffers, drawIndexedIndirect. */
  async function engineDraw(model: Float32Array): Promise<Uint8Array> {
    d.device.queue.writeBuffer(engineUniform, 0, viewProjection(camera, W, H));
    d.device.queue.writeBuffer(engineUniform, 64, model);
    const enc = d.device.createCommandEncoder();
    const p = pass(enc);
    p.setPipeline(enginePipeline);
    p.setBindGroup(0, engineGroup);
    p.setVertexBuffer(0, gpu.buffers.vertices);
    p.setIndexBuffer(gpu.buffers.indices, 'uint32');
    p.drawIndexedIndirect(gpu.buffers.drawArgs, gpu.buffers.indexedDrawArgsOffset);
    p.end();
    d.device.queue.submit([enc.finish()]);
    return readTexture(d.device, color);
  }

  /** SurfaceRenderer drawing into the same kind of caller-owned pass (1 sample, depth32float). */
  async function rendererDraw(renderer: SurfaceRenderer, model?: Float32Array): Promise<Uint8Array> {
    const enc = d.device.createCommandEncoder();
    const p = pass(enc);
    renderer.encodeDraw(p, gpu.buffers, { camera }, { width: W, height: H, ...(model ? { model } : {}) });
    p.end();
    d.device.queue.submit([enc.finish()]);
    return readTexture(d.device, color);
  }

  it('has VERTEX and INDEX usage on the outputs and writes the indexed args beside the others (fixed)', async () => {
    expect(gpu.buffers.vertices.usage & GPUBufferUsage.VERTEX).toBe(GPUBufferUsage.VERTEX);
    expect(gpu.buffers.indices.usage & GPUBufferUsage.INDEX).toBe(GPUBufferUsage.INDEX);
    const v0 = gpu.outputVersion;
    const enc = d.device.createCommandEncoder();
    const out = gpu.encode(enc, { segments: 6 });
    d.device.queue.submit([enc.finish()]);
    expect(gpu.outputVersion).toBe(v0 + 1); // the first real output outgrew the 1-vertex placeholders
    const words = await readWords(d.device, gpu.buffers.drawArgs, 13);
    expect(Array.from(words.subarray(0, 4))).toEqual([3 * out.triangles, 1, 0, 0]);
    expect(Array.from(words.subarray(8, 13))).toEqual([3 * out.triangles, 1, 0, 0, 0]);
    // The same output again: no reallocation.
    const enc2 = d.device.createCommandEncoder();
    gpu.encode(enc2, { segments: 6 });
    d.device.queue.submit([enc2.finish()]);
    expect(gpu.outputVersion).toBe(v0 + 1);
  });

  it('an engine pipeline drawing the buffers zero-copy covers what SurfaceRenderer.encodeDraw does, with a model matrix', async () => {
    const renderer = new SurfaceRenderer(d.device, {
      width: W,
      height: H,
      sampleCount: 1,
      depthFormat: 'depth32float',
      material: [0, 0, 0],
    });
    const identity = Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);
    // Scaled by 0.6 about the origin and moved right by 0.4.
    const model = Float32Array.of(0.6, 0, 0, 0, 0, 0.6, 0, 0, 0, 0, 0.6, 0, 0.4, 0, 0, 1);
    const [engine, ours] = await expectNoGpuErrors(d.device, async () => [await engineDraw(identity), await rendererDraw(renderer)]);
    const a = coverage(engine);
    expect(a.reduce((s, x) => s + x, 0)).toBeGreaterThan(0.1 * W * H);
    expect(iou(a, coverage(ours))).toBeGreaterThanOrEqual(0.99);
    const [engineM, oursM] = await expectNoGpuErrors(d.device, async () => [await engineDraw(model), await rendererDraw(renderer, model)]);
    expect(iou(coverage(engineM), coverage(oursM))).toBeGreaterThanOrEqual(0.99);
    // The model matrix does move the surface.
    expect(iou(coverage(oursM), coverage(ours))).toBeLessThan(0.8);
    renderer.destroy();
  }, 120_000);

  it('adaptive frames write the indexed args too and draw the same way', async () => {
    const enc = d.device.createCommandEncoder();
    gpu.encodeAdaptive(enc, { viewProjection: viewProjection(camera, W, H), eye: camera.eye, width: W, height: H, errorPx: 2 });
    d.device.queue.submit([enc.finish()]);
    const stats = await gpu.readStats();
    expect(stats.triangles).toBeGreaterThan(0);
    const words = await readWords(d.device, gpu.buffers.drawArgs, 13);
    expect(Array.from(words.subarray(8, 13))).toEqual([3 * stats.triangles, 1, 0, 0, 0]);
    const renderer = new SurfaceRenderer(d.device, {
      width: W,
      height: H,
      sampleCount: 1,
      depthFormat: 'depth32float',
      material: [0, 0, 0],
    });
    const identity = Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);
    const engine = await engineDraw(identity);
    const ours = await rendererDraw(renderer);
    expect(iou(coverage(engine), coverage(ours))).toBeGreaterThanOrEqual(0.99);
    renderer.destroy();
  }, 240_000);

  it('refuses a singular model matrix', () => {
    const renderer = new SurfaceRenderer(d.device, { width: W, height: H, sampleCount: 1, depthFormat: 'depth32float' });
    const enc = d.device.createCommandEncoder();
    const p = pass(enc);
    expect(() => renderer.encodeDraw(p, gpu.buffers, { camera }, { model: new Float32Array(16) })).toThrow(/singular/);
    p.end();
    renderer.destroy();
  });
});
