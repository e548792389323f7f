/**
 * The cage's crease edges drawn over the surface as 1-pixel lines, coloured by sharpness
 * (yellow for soft, through orange, to red at 10 = infinitely sharp): a line-list pipeline
 * over the cage's `creaseVertices`, redrawn into the canvas after the surface pass, no depth.
 */
import type { Cage } from 'ccsubdiv';

const WGSL = /* wgsl */ `
struct U { viewProjection: mat4x4<f32> };
@group(0) @binding(0) var<uniform> u: U;
struct Out { @builtin(position) position: vec4<f32>, @location(0) color: vec3<f32> };
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) sharpness: f32) -> Out {
  var o: Out;
  o.position = u.viewProjection * vec4<f32>(p, 1.0);
  let t = clamp(sharpness / 10.0, 0.0, 1.0);
  o.color = mix(vec3<f32>(1.0, 0.85, 0.1), vec3<f32>(0.85, 0.05, 0.1), t);
  return o;
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.color, 1.0); }
`;

/** Floats per line vertex: x, y, z, sharpness. */
const STRIDE = 4;

export class CreaseLines {
  private readonly pipeline: GPURenderPipeline;
  private readonly uniform: GPUBuffer;
  private readonly bindGroup: GPUBindGroup;
  private vertexBuffer: GPUBuffer | null = null;
  private data = new Float32Array(0);
  private readonly matrix = new Float32Array(16);
  /** Vertex indices, two per drawn crease edge. */
  private ends = new Uint32Array(0);

  constructor(
    private readonly device: GPUDevice,
    format: GPUTextureFormat,
  ) {
    const module = device.createShaderModule({ label: 'viewer creases', code: WGSL });
    // Lines, no depth, single sample: drawn on top of the resolved surface.
    this.pipeline = device.createRenderPipeline({
      label: 'viewer creases',
      layout: 'auto',
      vertex: {
        module,
        entryPoint: 'vs',
        buffers: [
          {
            arrayStride: 4 * STRIDE,
            attributes: [
              { shaderLocation: 0, offset: 0, format: 'float32x3' },
              { shaderLocation: 1, offset: 12, format: 'float32' },
            ],
          },
        ],
      },
      fragment: { module, entryPoint: 'fs', targets: [{ format }] },
      primitive: { topology: 'line-list' },
    });
    // The view-projection matrix, written every draw.
    this.uniform = device.createBuffer({
      label: 'viewer creases uniform',
      size: 64,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    this.bindGroup = device.createBindGroup({
      layout: this.pipeline.getBindGroupLayout(0),
      entries: [{ binding: 0, resource: { buffer: this.uniform } }],
    });
  }

  /** Number of crease edges drawn (sharpness > 0). */
  get count(): number {
    return this.ends.length / 2;
  }

  /** The crease edges of a new cage (positions follow with update()). */
  setCage(cage: Cage): void {
    const ends: number[] = [];
    const sharp: number[] = [];
    for (let i = 0; i < cage.creaseSharpness.length; i++) {
      if (!(cage.creaseSharpness[i]! > 0)) continue;
      ends.push(cage.creaseVertices[2 * i]!, cage.creaseVertices[2 * i + 1]!);
      sharp.push(cage.creaseSharpness[i]!, cage.creaseSharpness[i]!);
    }
    this.ends = Uint32Array.from(ends);
    this.data = new Float32Array(STRIDE * ends.length);
    sharp.forEach((s, k) => (this.data[STRIDE * k + 3] = s));
    this.vertexBuffer?.destroy();
    // Line vertices (position, sharpness), rewritten when the cage moves.
    this.vertexBuffer = ends.length
      ? this.device.createBuffer({
          label: 'viewer crease lines',
          size: this.data.byteLength,
          usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST,
        })
      : null;
    this.update(cage.positions);
  }

  /** New cage positions (x, y, z per vertex). */
  update(positions: ArrayLike<number>): void {
    if (!this.vertexBuffer) return;
    for (let k = 0; k < this.ends.length; k++) {
      const v = this.ends[k]!;
      this.data.set([positions[3 * v]!, positions[3 * v + 1]!, positions[3 * v + 2]!], STRIDE * k);
    }
    this.device.queue.writeBuffer(this.vertexBuffer, 0, this.data);
  }

  /** Draws the lines into `view` (loaded, not cleared). */
  encode(encoder: GPUCommandEncoder, view: GPUTextureView, viewProjection: Float32Array): void {
    if (!this.vertexBuffer) return;
    this.matrix.set(viewProjection);
    this.device.queue.writeBuffer(this.uniform, 0, this.matrix);
    const pass = encoder.beginRenderPass({ label: 'viewer creases', colorAttachments: [{ view, loadOp: 'load', storeOp: 'store' }] });
    pass.setPipeline(this.pipeline);
    pass.setBindGroup(0, this.bindGroup);
    pass.setVertexBuffer(0, this.vertexBuffer);
    pass.draw(this.ends.length);
    pass.end();
  }

  destroy(): void {
    this.vertexBuffer?.destroy();
    this.uniform.destroy();
  }
}
