/// <reference types="@webgpu/types" preserve="true" />
/**
 * Surface renderer: draws indexed triangles (positions + normals, a region code per triangle)
 * into a 4× multisampled target with a depth24plus buffer and resolves it — offscreen into its
 * own rgba8unorm image that readPixels reads back, or into a view the caller passes (a canvas's
 * current texture, in the canvas's format) — or, with encodeDraw, into the caller's own render
 * pass (an engine's, with its depth buffer and sample count) under a model matrix. Drawing is by vertex pulling from storage buffers and
 * `drawIndirect`, so the triangle count can come from a compute pass without a CPU round trip.
 * Shader and buffer layouts: src/gpu/shaders/render.wgsl. Takes a GPUDevice, never creates one.
 */
import { CcError } from '../mesh/errors.js';
import { type Camera, cameraBasis, viewProjection } from './camera.js';
import { renderWgsl } from './shaders/generated.js';

// `triangleInfo`'s bits: TriangleInfo in layout.ts (the shaders read them from there too).
export { TriangleInfo } from './layout.js';

/** Region codes of `triangleInfo` (its low 3 bits). */
export const RegionCode = { RegularPatch: 0, Subdiv1: 1, Subdiv2: 2, Triangle: 3, Ngon: 4, Ring: 5, Local: 6, Other: 7 } as const;
export type RegionCode = (typeof RegionCode)[keyof typeof RegionCode];

/**
 * The 'regions' palette, linear RGB in 0..1, indexed by region code: 0 regular patch soft blue,
 * 1 Subdiv-1 green, 2 Subdiv-2 amber, 3 triangle red, 4 n-gon violet, 5 ring/irregular magenta,
 * 6 local cyan, 7 other grey. Multiplied by the shading like the material.
 */
export const REGION_PALETTE: readonly (readonly [number, number, number])[] = Object.freeze([
  [0.55, 0.7, 0.95],
  [0.5, 0.85, 0.5],
  [0.98, 0.78, 0.3],
  [0.95, 0.42, 0.38],
  [0.7, 0.5, 0.95],
  [0.95, 0.45, 0.8],
  [0.4, 0.88, 0.9],
  [0.75, 0.75, 0.75],
] as const);

/** The shaded mode's surface colour (that of src/node/raster.ts). */
export const DEFAULT_MATERIAL: readonly [number, number, number] = [0.8, 0.8, 0.82];

export type ColorMode = 'shaded' | 'regions' | 'factors' | 'normals' | 'uv' | 'texture';
const COLOR_MODES: readonly ColorMode[] = ['shaded', 'regions', 'factors', 'normals', 'uv', 'texture'];

/** What a draw reads; every buffer is the caller's (the renderer never destroys them). */
export interface SurfaceBuffers {
  /** STORAGE; 6 f32 per vertex: position xyz, normal xyz. */
  vertices: GPUBuffer;
  /** STORAGE; 3 u32 per triangle, counter-clockwise. */
  indices: GPUBuffer;
  /** STORAGE; 1 u32 per triangle: region code and hidden edge (see TriangleInfo). */
  triangleInfo: GPUBuffer;
  /** INDIRECT; at `drawArgsOffset`: u32 [3 × triangles, 1, 0, 0] (a non-indexed draw). */
  drawArgs: GPUBuffer;
  /** Byte offset of the four u32 in `drawArgs`, a multiple of 4 (default 0). */
  drawArgsOffset?: number;
  /**
   * Where `drawArgs` also holds drawIndexedIndirect's five u32 [3 × triangles, 1, 0, 0, 0] (for
   * an engine drawing `vertices` / `indices` as vertex and index buffers), when it does.
   */
  indexedDrawArgsOffset?: number;
  /**
   * UVs (for the 'uv' and 'texture' colour modes): STORAGE, `uvStride` f32 per UV vertex with u,
   * v first — a UV GpuSubdivision's `buffers.vertices` (stride 6) or a CPU upload (stride 2).
   */
  uvs?: GPUBuffer;
  /** STORAGE; 3 u32 per triangle: the UV vertex of each corner (src/tess/uv.ts). */
  uvIndices?: GPUBuffer;
  /** f32 per UV vertex in `uvs` (default 6). */
  uvStride?: number;
}

/**
 * Where from: a camera (see camera.ts), or a ready column-major clip-from-world matrix and the
 * eye. The headlight shines along the view direction (taken from the matrix's w row for a
 * perspective matrix), or from the eye as a point light when the matrix has none (orthographic).
 */
export type SurfaceView = { camera: Camera } | { viewProjection: Float32Array; eye: ArrayLike<number> };

export interface RenderOptions {
  /** Dark ~1 px lines along the triangle edges, except each triangle's hidden edge (quad diagonals). */
  wireframe?: boolean;
  /**
   * Resolve into this view (e.g. a canvas's `getCurrentTexture().createView()`: the renderer's
   * size and `format`, RENDER_ATTACHMENT) instead of `colorTexture`. Default: `colorTexture`.
   */
  target?: GPUTextureView;
  /**
   * Object-to-world transform, column-major 4×4 (default identity): positions are drawn at
   * model × p, normals by its inverse transpose. For encodeDraw into an engine's scene.
   */
  model?: ArrayLike<number>;
  /** 'shaded' (default): the material colour; 'regions': the palette colour of each triangle's code; 'factors': a heat map of its tessellation factor (triangleInfo bits 8–15); 'normals': the unit normal as a colour; 'uv': a checkerboard in UV space; 'texture': the image of setTexture() (a checkerboard until one is set). The last two need `uvs` and `uvIndices`. */
  colorMode?: ColorMode;
}

export interface SurfaceRendererOptions {
  width: number;
  height: number;
  /** Shaded mode's surface colour, RGB 0..1 (default DEFAULT_MATERIAL). */
  material?: readonly [number, number, number];
  /** Colour format of the target (default 'rgba8unorm'); for a canvas, its configured format (`navigator.gpu.getPreferredCanvasFormat()`). */
  format?: GPUTextureFormat;
  /** Depth format of the pipeline (default 'depth24plus'): for encodeDraw, that of the caller's pass's depth attachment. */
  depthFormat?: GPUTextureFormat;
  /** Samples per pixel (default 4): for encodeDraw, the caller's pass's (1 for a plain canvas pass). */
  sampleCount?: number;
}

/** Bytes of the `Uniforms` struct of render.wgsl: mat4 + 4 vec4 + 8 vec4 palette + model mat4 + normal mat3 (3 vec4). */
const UNIFORM_BYTES = 64 + 4 * 16 + 8 * 16 + 64 + 3 * 16;
const IDENTITY = Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);

export class SurfaceRenderer {
  static readonly format: GPUTextureFormat = 'rgba8unorm';
  static readonly depthFormat: GPUTextureFormat = 'depth24plus';
  static readonly sampleCount = 4;

  /** Size of the targets; changed by resize(). */
  width = 0;
  height = 0;
  /** Colour format of the targets and the pipeline. */
  readonly format: GPUTextureFormat;
  /** Depth format and sample count of the pipeline (and of the renderer's own targets). */
  readonly depthFormat: GPUTextureFormat;
  readonly sampleCount: number;
  /** The resolved single-sample image (RENDER_ATTACHMENT | COPY_SRC | TEXTURE_BINDING), for callers that want the texture; replaced by resize(). */
  colorTexture!: GPUTexture;
  private msaaTexture!: GPUTexture;
  private depthTexture!: GPUTexture;
  private readonly uniformBuffer: GPUBuffer;
  private readonly pipeline: GPURenderPipeline;
  private readonly layout: GPUBindGroupLayout;
  private readonly material: readonly [number, number, number];
  private bindGroupCache: { key: unknown[]; group: GPUBindGroup } | undefined;
  /** Bound where a mesh has no UVs (never read then). */
  private readonly dummy: GPUBuffer;
  private texture: GPUTexture;
  private readonly sampler: GPUSampler;

  constructor(
    readonly device: GPUDevice,
    opts: SurfaceRendererOptions,
  ) {
    this.format = opts.format ?? SurfaceRenderer.format;
    this.depthFormat = opts.depthFormat ?? SurfaceRenderer.depthFormat;
    this.sampleCount = opts.sampleCount ?? SurfaceRenderer.sampleCount;
    if (this.sampleCount !== 1 && this.sampleCount !== 4)
      throw new CcError('option', `sampleCount must be 1 or 4 (WebGPU's), got ${opts.sampleCount}`);
    this.material = opts.material ?? DEFAULT_MATERIAL;
    this.resize(opts.width, opts.height);
    // Camera, mode flags, material and palette (render.wgsl `Uniforms`), written by encode().
    this.uniformBuffer = device.createBuffer({
      label: 'ccsubdiv render uniforms',
      size: UNIFORM_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    // Bind group layout: the uniform and the three read-only storage buffers of vertex pulling.
    this.layout = device.createBindGroupLayout({
      label: 'ccsubdiv render bindings',
      entries: [
        {
          binding: 0,
          visibility: GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT,
          buffer: { type: 'uniform', minBindingSize: UNIFORM_BYTES },
        },
        { binding: 1, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 2, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 3, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 4, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 5, visibility: GPUShaderStage.VERTEX, buffer: { type: 'read-only-storage' } },
        { binding: 6, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: 'float' } },
        { binding: 7, visibility: GPUShaderStage.FRAGMENT, sampler: { type: 'filtering' } },
      ],
    });
    // Stand-in for the UV buffers of meshes without UVs.
    this.dummy = device.createBuffer({ label: 'ccsubdiv render no uvs', size: 16, usage: GPUBufferUsage.STORAGE });
    // The 'texture' mode's image: a 2×2 checkerboard until setTexture().
    this.texture = this.makeTexture(Uint8Array.of(240, 236, 224, 255, 64, 90, 166, 255, 64, 90, 166, 255, 240, 236, 224, 255), 2, 2);
    // Linear filtering, repeat (UVs outside [0, 1] tile).
    this.sampler = device.createSampler({
      label: 'ccsubdiv render texture sampler',
      magFilter: 'linear',
      minFilter: 'linear',
      addressModeU: 'repeat',
      addressModeV: 'repeat',
    });
    // Shader module: render.wgsl (vertex `vs`, fragment `fs`).
    const module = device.createShaderModule({ label: 'ccsubdiv render.wgsl', code: renderWgsl });
    // Pipeline: no vertex buffers, triangle list, no culling (two-sided), depth test less, 4× MSAA (or the caller's).
    this.pipeline = device.createRenderPipeline({
      label: 'ccsubdiv render pipeline',
      layout: device.createPipelineLayout({ bindGroupLayouts: [this.layout] }),
      vertex: { module, entryPoint: 'vs' },
      fragment: { module, entryPoint: 'fs', targets: [{ format: this.format }] },
      primitive: { topology: 'triangle-list', frontFace: 'ccw', cullMode: 'none' },
      depthStencil: { format: this.depthFormat, depthWriteEnabled: true, depthCompare: 'less' },
      multisample: { count: this.sampleCount },
    });
  }

  /** The 'texture' mode's image: RGBA, 4 bytes per pixel, row 0 at the top (decodePng's output). */
  setTexture(rgba: Uint8Array, width: number, height: number): void {
    const max = this.device.limits.maxTextureDimension2D;
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 || width > max || height > max) {
      throw new CcError('option', `texture size must be whole pixels from 1 to ${max} on each side, got ${width}×${height}`);
    }
    if (rgba.length !== 4 * width * height) throw new CcError('option', `texture: ${rgba.length} bytes for ${width}×${height} RGBA pixels`);
    this.texture.destroy();
    this.texture = this.makeTexture(rgba, width, height);
    this.bindGroupCache = undefined;
  }

  private makeTexture(rgba: Uint8Array, width: number, height: number): GPUTexture {
    // Texture of the 'texture' colour mode (sampled in the fragment shader).
    const t = this.device.createTexture({
      label: 'ccsubdiv render texture',
      size: { width, height },
      format: 'rgba8unorm',
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    this.device.queue.writeTexture(
      { texture: t },
      rgba as Uint8Array<ArrayBuffer>,
      { bytesPerRow: 4 * width, rowsPerImage: height },
      { width, height },
    );
    return t;
  }

  /** New target size (a canvas resized): recreates the colour, MSAA and depth textures. */
  resize(width: number, height: number): void {
    const max = this.device.limits.maxTextureDimension2D;
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 || width > max || height > max) {
      throw new CcError('option', `image size must be whole pixels from 1 to ${max} on each side, got ${width}×${height}`);
    }
    if (width === this.width && height === this.height) return;
    this.colorTexture?.destroy();
    this.msaaTexture?.destroy();
    this.depthTexture?.destroy();
    this.width = width;
    this.height = height;
    const { device, format } = this;
    const size = { width, height };
    // Multisampled colour target the pass draws into (resolved, then discarded); with one sample, drawn into directly.
    this.msaaTexture = device.createTexture({
      label: 'ccsubdiv render msaa colour',
      size,
      format,
      sampleCount: this.sampleCount,
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
    });
    // Resolved image: what readPixels copies out (unless encode() resolves into a caller's view).
    this.colorTexture = device.createTexture({
      label: 'ccsubdiv render colour',
      size,
      format,
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC | GPUTextureUsage.TEXTURE_BINDING,
    });
    // Multisampled depth buffer, cleared every pass.
    this.depthTexture = device.createTexture({
      label: 'ccsubdiv render depth',
      size,
      format: this.depthFormat,
      sampleCount: this.sampleCount,
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
    });
  }

  /**
   * Records the render pass (clear to white, draw the surface) into `encoder`. The uniforms are
   * written with `queue.writeBuffer` now, so submit this encoder before the next encode() on
   * the same renderer (two encodes in one submission would both see the second's camera).
   */
  encode(encoder: GPUCommandEncoder, buffers: SurfaceBuffers, view: SurfaceView, options: RenderOptions = {}): void {
    this.writeUniforms(buffers, view, options, this.width, this.height);
    const resolve = options.target ?? this.colorTexture.createView();
    const multisampled = this.sampleCount > 1;
    const pass = encoder.beginRenderPass({
      label: 'ccsubdiv surface',
      colorAttachments: [
        multisampled
          ? {
              view: this.msaaTexture.createView(),
              resolveTarget: resolve,
              clearValue: { r: 1, g: 1, b: 1, a: 1 },
              loadOp: 'clear',
              storeOp: 'discard',
            }
          : { view: resolve, clearValue: { r: 1, g: 1, b: 1, a: 1 }, loadOp: 'clear', storeOp: 'store' },
      ],
      depthStencilAttachment: { view: this.depthTexture.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'discard' },
    });
    this.draw(pass, buffers);
    pass.end();
  }

  /**
   * Records the draw into the caller's render pass — an engine's, or a raw WebGPU app's —
   * which must have this renderer's `format`, `depthFormat` and `sampleCount`; nothing is
   * cleared, the caller's depth buffer is tested and written. `width` and `height` are the
   * pass's target size (the aspect of a `camera` view; default the renderer's size). The
   * uniforms are written now with `queue.writeBuffer`: one draw per renderer per submission
   * (use one renderer per surface drawn in a frame).
   */
  encodeDraw(
    pass: GPURenderPassEncoder | GPURenderBundleEncoder,
    buffers: SurfaceBuffers,
    view: SurfaceView,
    options: Omit<RenderOptions, 'target'> & { width?: number; height?: number } = {},
  ): void {
    this.writeUniforms(buffers, view, options, options.width ?? this.width, options.height ?? this.height);
    this.draw(pass, buffers);
  }

  private draw(pass: GPURenderPassEncoder | GPURenderBundleEncoder, buffers: SurfaceBuffers): void {
    pass.setPipeline(this.pipeline);
    pass.setBindGroup(0, this.bindGroup(buffers));
    pass.drawIndirect(buffers.drawArgs, buffers.drawArgsOffset ?? 0);
  }

  private writeUniforms(buffers: SurfaceBuffers, view: SurfaceView, options: RenderOptions, width: number, height: number): void {
    const offset = buffers.drawArgsOffset ?? 0;
    checkBuffer(buffers.vertices, 'vertices', GPUBufferUsage.STORAGE, 'STORAGE');
    checkBuffer(buffers.indices, 'indices', GPUBufferUsage.STORAGE, 'STORAGE');
    checkBuffer(buffers.triangleInfo, 'triangleInfo', GPUBufferUsage.STORAGE, 'STORAGE');
    checkBuffer(buffers.drawArgs, 'drawArgs', GPUBufferUsage.INDIRECT, 'INDIRECT');
    if (!Number.isInteger(offset) || offset < 0 || offset % 4 !== 0 || offset + 16 > buffers.drawArgs.size) {
      throw new CcError(
        'gpu',
        `drawArgsOffset must be a multiple of 4 with 16 bytes after it in drawArgs (${buffers.drawArgs.size} bytes), got ${offset}`,
      );
    }
    let vp: Float32Array;
    let light: number[];
    if ('camera' in view) {
      vp = viewProjection(view.camera, width, height);
      const f = cameraBasis(view.camera).forward;
      light = [-f[0], -f[1], -f[2], 1];
    } else {
      if (view.viewProjection.length !== 16)
        throw new CcError('option', `viewProjection must have 16 numbers, got ${view.viewProjection.length}`);
      vp = view.viewProjection;
      // w_clip = forward · (p − eye) for a perspective matrix: its w row holds the view direction.
      const f = [vp[3]!, vp[7]!, vp[11]!];
      const len = Math.hypot(f[0]!, f[1]!, f[2]!);
      light = len > 0 ? [-f[0]! / len, -f[1]! / len, -f[2]! / len, 1] : [view.eye[0]!, view.eye[1]!, view.eye[2]!, 0];
    }
    const colorMode = options.colorMode ?? 'shaded';
    if (!COLOR_MODES.includes(colorMode))
      throw new CcError('option', `colour mode must be one of ${COLOR_MODES.join(', ')}, got '${String(colorMode)}'`);
    const hasUVs = buffers.uvs !== undefined && buffers.uvIndices !== undefined;
    if ((colorMode === 'uv' || colorMode === 'texture') && !hasUVs)
      throw new CcError('option', `colour mode '${colorMode}' needs UVs (a cage with vt): uvs and uvIndices buffers`);
    const uvStride = hasUVs ? (buffers.uvStride ?? 6) : 0;
    if (hasUVs) {
      checkBuffer(buffers.uvs!, 'uvs', GPUBufferUsage.STORAGE, 'STORAGE');
      checkBuffer(buffers.uvIndices!, 'uvIndices', GPUBufferUsage.STORAGE, 'STORAGE');
      if (!Number.isInteger(uvStride) || uvStride < 2) throw new CcError('option', `uvStride must be an integer ≥ 2, got ${uvStride}`);
    }
    const data = new ArrayBuffer(UNIFORM_BYTES);
    const f = new Float32Array(data);
    const m = new Uint32Array(data);
    f.set(vp, 0);
    f.set(light, 16);
    m.set([options.wireframe ? 1 : 0, COLOR_MODES.indexOf(colorMode), uvStride, 0], 20);
    f.set([...this.material, 1], 24);
    f.set([0.5, 0.35, 0, 0], 28); // line half-width 0.5 px, line colour 0.35 × surface (raster.ts)
    REGION_PALETTE.forEach((c, i) => f.set([...c, 1], 32 + 4 * i));
    const model = options.model ?? IDENTITY;
    if (model.length !== 16 || !Array.from(model).every(Number.isFinite))
      throw new CcError('option', `model must be 16 finite numbers (a column-major 4×4 matrix), got ${model.length}`);
    f.set(Array.from(model), 64);
    const normal = normalMatrix(model);
    if (!normal) throw new CcError('option', 'model matrix is singular (its 3×3 part has no inverse)');
    for (let c = 0; c < 3; c++) f.set([normal[3 * c]!, normal[3 * c + 1]!, normal[3 * c + 2]!, 0], 80 + 4 * c);
    this.device.queue.writeBuffer(this.uniformBuffer, 0, data);
  }

  /** encode() into a fresh encoder and submit it. */
  render(buffers: SurfaceBuffers, view: SurfaceView, options: RenderOptions = {}): void {
    const encoder = this.device.createCommandEncoder({ label: 'ccsubdiv render' });
    this.encode(encoder, buffers, view, options);
    this.device.queue.submit([encoder.finish()]);
  }

  /**
   * The resolved image as tightly packed RGB bytes (3 per pixel, width × height), row 0 at the
   * top — what encodePng takes. Waits for the work submitted so far. (`colorTexture` only: not
   * a `target` view passed to encode.)
   */
  async readPixels(): Promise<Uint8Array> {
    const { width: W, height: H, device } = this;
    const bytesPerRow = Math.ceil((4 * W) / 256) * 256; // copyTextureToBuffer needs 256-byte rows
    // Staging buffer for one read-back, destroyed after it.
    const staging = device.createBuffer({
      label: 'ccsubdiv render read-back',
      size: bytesPerRow * H,
      usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST,
    });
    try {
      const encoder = device.createCommandEncoder({ label: 'ccsubdiv read-back' });
      encoder.copyTextureToBuffer(
        { texture: this.colorTexture },
        { buffer: staging, bytesPerRow, rowsPerImage: H },
        { width: W, height: H },
      );
      device.queue.submit([encoder.finish()]);
      await staging.mapAsync(GPUMapMode.READ);
      const src = new Uint8Array(staging.getMappedRange()); // once: a second call on Dawn throws
      const rgb = new Uint8Array(3 * W * H);
      const [r, b] = this.format === 'bgra8unorm' ? [2, 0] : [0, 2];
      for (let y = 0; y < H; y++) {
        for (let x = 0; x < W; x++) {
          const s = y * bytesPerRow + 4 * x;
          const d = 3 * (y * W + x);
          rgb[d] = src[s + r]!;
          rgb[d + 1] = src[s + 1]!;
          rgb[d + 2] = src[s + b]!;
        }
      }
      staging.unmap();
      return rgb;
    } finally {
      staging.destroy();
    }
  }

  /** Frees the renderer's own textures and buffers (not the caller's). */
  destroy(): void {
    this.msaaTexture.destroy();
    this.colorTexture.destroy();
    this.depthTexture.destroy();
    this.uniformBuffer.destroy();
    this.dummy.destroy();
    this.texture.destroy();
    this.bindGroupCache = undefined;
  }

  private bindGroup(b: SurfaceBuffers): GPUBindGroup {
    const uvs = b.uvs && b.uvIndices ? b.uvs : this.dummy;
    const uvIndices = b.uvs && b.uvIndices ? b.uvIndices : this.dummy;
    const key = [b.vertices, b.indices, b.triangleInfo, uvs, uvIndices, this.texture];
    const c = this.bindGroupCache;
    if (c?.key.every((x, i) => x === key[i])) return c.group;
    // Bind group of this mesh's buffers (cached while the same buffers are drawn).
    const group = this.device.createBindGroup({
      label: 'ccsubdiv render mesh',
      layout: this.layout,
      entries: [
        { binding: 0, resource: { buffer: this.uniformBuffer } },
        { binding: 1, resource: { buffer: b.vertices } },
        { binding: 2, resource: { buffer: b.indices } },
        { binding: 3, resource: { buffer: b.triangleInfo } },
        { binding: 4, resource: { buffer: uvs } },
        { binding: 5, resource: { buffer: uvIndices } },
        { binding: 6, resource: this.texture.createView() },
        { binding: 7, resource: this.sampler },
      ],
    });
    this.bindGroupCache = { key, group };
    return group;
  }
}

/** Inverse transpose of the upper 3×3 of a column-major 4×4, column-major 3×3; null when singular. */
function normalMatrix(m: ArrayLike<number>): number[] | null {
  const a = m[0]!,
    b = m[1]!,
    c = m[2]!; // column 0
  const d = m[4]!,
    e = m[5]!,
    f = m[6]!; // column 1
  const g = m[8]!,
    h = m[9]!,
    i = m[10]!; // column 2
  // Cofactor matrix C of A (= det · inverse transpose): C's columns are the cross products of A's columns.
  const c0 = [e * i - f * h, f * g - d * i, d * h - e * g];
  const c1 = [h * c - i * b, i * a - g * c, g * b - h * a];
  const c2 = [b * f - c * e, c * d - a * f, a * e - b * d];
  const det = a * c0[0]! + b * c0[1]! + c * c0[2]!;
  if (!(Math.abs(det) > 0)) return null;
  // Normals are normalised in the shader, so the cofactor matrix would do; the 1/det keeps the sign and scale sane.
  return [...c0, ...c1, ...c2].map((x) => x / det);
}

function checkBuffer(b: GPUBuffer, name: string, usage: number, usageName: string): void {
  if ((b.usage & usage) === 0) throw new CcError('gpu', `${name} buffer needs usage ${usageName}`);
  if (b.size < 4 || b.size % 4 !== 0) throw new CcError('gpu', `${name} buffer must be a non-zero multiple of 4 bytes, got ${b.size}`);
}
