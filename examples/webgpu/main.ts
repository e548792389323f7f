/**
 * ccsubdiv in a raw WebGPU app: the GPU subdivides and tessellates a deforming cage every
 * frame, and the app's own pipeline draws the output buffers as its vertex and index buffers
 * with drawIndexedIndirect — no vertex ever comes back to the CPU.
 */
import { GpuSubdivision, buildPlan, buildTopology } from 'ccsubdiv';
import { SEGMENTS, cage, cameraMatrix, deform, loop } from '../common.js';

const SHADER = /* wgsl */ `
struct Uniforms { viewProjection: mat4x4f, model: mat4x4f }
@group(0) @binding(0) var<uniform> u: Uniforms;
struct VertexOut { @builtin(position) clip: vec4f, @location(0) normal: vec3f }

@vertex fn vs(@location(0) position: vec3f, @location(1) normal: vec3f) -> VertexOut {
  return VertexOut(u.viewProjection * u.model * vec4f(position, 1.0), (u.model * vec4f(normal, 0.0)).xyz);
}
@fragment fn fs(in: VertexOut) -> @location(0) vec4f {
  let n = normalize(in.normal);
  let light = abs(dot(n, normalize(vec3f(0.3, 0.8, 0.5))));
  return vec4f(vec3f(0.2, 0.45, 0.8) * (0.25 + 0.75 * light), 1.0);
}`;

const adapter = await navigator.gpu?.requestAdapter();
if (!adapter) throw new Error('WebGPU is not available in this browser');
const device = await adapter.requestDevice();
const canvas = document.querySelector('canvas')!;
canvas.width = innerWidth;
canvas.height = innerHeight;
const context = canvas.getContext('webgpu')!;
const format = navigator.gpu.getPreferredCanvasFormat();
context.configure({ device, format, alphaMode: 'opaque' });

// Once per topology: the plan (or loadPlan of a baked .ccplan), then the GPU runtime.
const plan = buildPlan(cage);
const subdivision = new GpuSubdivision(device, plan, buildTopology(cage).level);

// The output layout (docs/integration.md): 24 bytes per vertex, position then normal, and
// uint32 indices, 3 per counter-clockwise triangle.
const module = device.createShaderModule({ code: SHADER });
const pipeline = device.createRenderPipeline({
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
  fragment: { module, entryPoint: 'fs', targets: [{ format }] },
  primitive: { topology: 'triangle-list', cullMode: 'none' },
  depthStencil: { format: 'depth24plus', depthWriteEnabled: true, depthCompare: 'less' },
  multisample: { count: 4 },
});
const uniforms = device.createBuffer({ size: 128, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
const bindGroup = device.createBindGroup({
  layout: pipeline.getBindGroupLayout(0),
  entries: [{ binding: 0, resource: { buffer: uniforms } }],
});
const size = { width: canvas.width, height: canvas.height };
const msaa = device.createTexture({ size, format, sampleCount: 4, usage: GPUTextureUsage.RENDER_ATTACHMENT });
const depth = device.createTexture({ size, format: 'depth24plus', sampleCount: 4, usage: GPUTextureUsage.RENDER_ATTACHMENT });
const identity = Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);
const positions = new Float32Array(cage.positions.length);

async function frame(t: number): Promise<void> {
  // 1. New cage positions (an animation, a skin, a simulation...).
  subdivision.setCage(deform(t, positions));
  const encoder = device.createCommandEncoder();
  // 2. Subdivide and tessellate on the GPU, into the same encoder as the draw.
  subdivision.encode(encoder, { segments: SEGMENTS });
  // 3. Draw. The buffers may be replaced when a larger output is encoded (subdivision.outputVersion
  //    counts that): they are bound afresh every frame here, so there is nothing to rebuild.
  device.queue.writeBuffer(uniforms, 0, cameraMatrix(canvas.width, canvas.height));
  device.queue.writeBuffer(uniforms, 64, identity);
  const pass = encoder.beginRenderPass({
    colorAttachments: [
      {
        view: msaa.createView(),
        resolveTarget: context.getCurrentTexture().createView(),
        clearValue: { r: 1, g: 1, b: 1, a: 1 },
        loadOp: 'clear',
        storeOp: 'discard',
      },
    ],
    depthStencilAttachment: { view: depth.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'discard' },
  });
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, bindGroup);
  const { vertices, indices, drawArgs, indexedDrawArgsOffset } = subdivision.buffers;
  pass.setVertexBuffer(0, vertices);
  pass.setIndexBuffer(indices, 'uint32');
  // The GPU wrote the triangle count: [indexCount, 1, 0, 0, 0] at indexedDrawArgsOffset.
  pass.drawIndexedIndirect(drawArgs, indexedDrawArgsOffset);
  pass.end();
  device.queue.submit([encoder.finish()]);
  await device.queue.onSubmittedWorkDone();
}

// Device loss (a driver reset, a GPU removed): everything made from the device is gone; start
// over with a new device (the plan, a CPU object, can be kept).
void device.lost.then((info) => console.error(`WebGPU device lost (${info.reason}): ${info.message}; reload to start again`));

loop(frame, 'webgpu');
