/**
 * The cage (control mesh) drawn over the surface as 1-pixel lines: every edge, smooth ones in
 * dark blue-grey, creases by sharpness (yellow for soft, through orange, to red at 10 =
 * infinitely sharp). Drawn inside the frame's multisampled pass against the surface's depth
 * (tested, not written), so edges behind the surface are hidden; a small bias toward the eye
 * keeps edges lying on the surface visible.
 */
import type { Cage } from 'ccsubdiv';

const WGSL = /* wgsl */ `
struct U { viewProjection: mat4x4<f32> };
@group(0) @binding(0) var<uniform> u: U;
struct Out { @builtin(position) position: vec4<f32>, @location(0) color: vec3<f32> };
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) sharpness: f32) -> Out {
  var o: Out;
  let clip = u.viewProjection * vec4<f32>(p, 1.0);
  // Pulled toward the eye by a little of the depth range (edges on the surface stay in front of it).
  o.position = vec4<f32>(clip.xy, clip.z - 0.002 * clip.w, clip.w);
  let t = clamp(sharpness / 10.0, 0.0, 1.0);
  o.color = select(vec3<f32>(0.16, 0.22, 0.36), mix(vec3<f32>(1.0, 0.85, 0.1), vec3<f32>(0.85, 0.05, 0.1), t), sharpness > 0.0);
  return o;
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.color, 1.0); }
`;

/** Floats per line vertex: x, y, z, sharpness. */
const STRIDE = 4;

export class CageLines {
  private readonly pipeline: GPURenderPipeline;
  private readonly uniform: GPUBuffer;
  private readonly bindGroup: GPUBindGroup;
  private vertexBuffer: GPUBuffer | null = null;
  private data = new Float32Array(0);
  private readonly matrix = new Float32Array(16);
  /** Vertex indices, two per drawn edge (creases last, so they are drawn over smooth edges). */
  private ends = new Uint32Array(0);
  /** Number of crease edges (sharpness > 0). */
  creaseCount = 0;

  constructor(
    private readonly device: GPUDevice,
    format: GPUTextureFormat,
    depthFormat: GPUTextureFormat,
    sampleCount: number,
  ) {
    const module = device.createShaderModule({ label: 'viewer cage', code: WGSL });
    this.pipeline = device.createRenderPipeline({
      label: 'viewer cage',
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
      depthStencil: { format: depthFormat, depthWriteEnabled: false, depthCompare: 'less-equal' },
      multisample: { count: sampleCount },
    });
    // The view-projection matrix, written every draw.
    this.uniform = device.createBuffer({ label: 'viewer cage uniform', size: 64, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    this.bindGroup = device.createBindGroup({
      layout: this.pipeline.getBindGroupLayout(0),
      entries: [{ binding: 0, resource: { buffer: this.uniform } }],
    });
  }

  /** Bytes of the line vertex buffer. */
  get bufferBytes(): number {
    return this.vertexBuffer?.size ?? 0;
  }

  /** The edges of a new cage (positions follow with update()). */
  setCage(cage: Cage): void {
    const sharpness = new Map<number, number>();
    const nV = cage.positions.length / 3;
    const key = (a: number, b: number) => Math.min(a, b) * nV + Math.max(a, b);
    for (let i = 0; i < cage.creaseSharpness.length; i++) {
      if (cage.creaseSharpness[i]! > 0)
        sharpness.set(key(cage.creaseVertices[2 * i]!, cage.creaseVertices[2 * i + 1]!), cage.creaseSharpness[i]!);
    }
    const smooth: number[] = [];
    const creases: number[] = [];
    const sharp: number[] = [];
    const seen = new Set<number>();
    for (let f = 0; f + 1 < cage.faceOffsets.length; f++) {
      const o = cage.faceOffsets[f]!;
      const n = cage.faceOffsets[f + 1]! - o;
      for (let j = 0; j < n; j++) {
        const a = cage.faceVertices[o + j]!;
        const b = cage.faceVertices[o + ((j + 1) % n)]!;
        const k = key(a, b);
        if (seen.has(k)) continue;
        seen.add(k);
        const s = sharpness.get(k);
        if (s === undefined) smooth.push(a, b);
        else creases.push(a, b), sharp.push(s);
      }
    }
    this.creaseCount = sharp.length;
    this.ends = Uint32Array.from([...smooth, ...creases]);
    this.data = new Float32Array(STRIDE * this.ends.length);
    sharp.forEach((s, k) => {
      this.data[STRIDE * (smooth.length + 2 * k) + 3] = s;
      this.data[STRIDE * (smooth.length + 2 * k + 1) + 3] = s;
    });
    this.vertexBuffer?.destroy();
    // Line vertices (position, sharpness), rewritten when the cage moves.
    this.vertexBuffer = this.ends.length
      ? this.device.createBuffer({
          label: 'viewer cage lines',
          size: this.data.byteLength,
          usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST,
        })
      : null;
    this.update(cage.positions);
  }

  /** New cage positions (x, y, z per vertex). */
  update(positions: ArrayLike<number>): void {
    if (!this.vertexBuffer) return;
    const d = this.data;
    for (let k = 0; k < this.ends.length; k++) {
      const v = this.ends[k]!;
      d[STRIDE * k] = positions[3 * v]!;
      d[STRIDE * k + 1] = positions[3 * v + 1]!;
      d[STRIDE * k + 2] = positions[3 * v + 2]!;
    }
    this.device.queue.writeBuffer(this.vertexBuffer, 0, d);
  }

  /** Draws the lines into the frame's pass (its viewport set to the pane); one draw per submission. */
  draw(pass: GPURenderPassEncoder, viewProjection: Float32Array): void {
    if (!this.vertexBuffer) return;
    this.matrix.set(viewProjection);
    this.device.queue.writeBuffer(this.uniform, 0, this.matrix);
    pass.setPipeline(this.pipeline);
    pass.setBindGroup(0, this.bindGroup);
    pass.setVertexBuffer(0, this.vertexBuffer);
    pass.draw(this.ends.length);
  }

  destroy(): void {
    this.vertexBuffer?.destroy();
    this.uniform.destroy();
  }
}
