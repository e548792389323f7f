/**
 * SurfaceRenderer (src/gpu/render.ts) on SwiftShader: a CPU tessellation drawn by vertex
 * pulling + drawIndirect covers the same pixels as the CPU rasteriser (src/node/raster.ts) with
 * the same camera; wireframe darkens edges but not quad diagonals; 'regions' gives the palette
 * colour; no validation errors; renderToPng writes a PNG.
 */
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { type Camera, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { DEFAULT_MATERIAL, REGION_PALETTE, RegionCode, type RenderOptions, SurfaceRenderer, TriangleInfo } from '../../src/gpu/render.js';
import { type SurfaceMesh, type UploadedSurface, markQuadDiagonals, uploadSurface } from '../../src/gpu/surface.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { CcError } from '../../src/mesh/errors.js';
import type { NodeDevice } from '../../src/node/gpu.js';
import { rasterize } from '../../src/node/raster.js';
import { renderToPng } from '../../src/node/renderPng.js';
import { buildPlan } from '../../src/plan/plan.js';
import { type Tessellation, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { NO_GPU, decodePng, expectNoGpuErrors, testDevice } from './device.js';

const W = 96;
const H = 72;

function tessellate(name: string, K: number): Tessellation {
  const cage = BUILTIN_CAGES[name]!();
  const plan = buildPlan(cage);
  return tessellateUniform(plan, buildTopology(cage).level, new LimitEvaluator(plan, cage.positions), K);
}

/** A unit-ish quad facing +Z, split (a,b,c), (a,c,d) like the tessellator does. */
const QUAD: SurfaceMesh = {
  positions: [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0],
  normals: [0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1],
  triangles: [0, 1, 2, 0, 2, 3],
};

/** Covered pixels of the CPU raster, which samples pixel centres: every non-white pixel. */
function cpuMask(rgb: Uint8Array): Float64Array {
  const m = new Float64Array(rgb.length / 3);
  for (let i = 0; i < m.length; i++) m[i] = Math.min(rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!) < 255 ? 1 : 0;
  return m;
}
/**
 * Coverage of the GPU image, 4× multisampled and drawn in black on white (material 0 leaves
 * only the 0.15 highlight, none near silhouettes), so an edge pixel is white blended with black
 * by its covered samples: 3 or 4 of 4 (below 96) count as covered, 2 of 4 (about 128) as half —
 * the pixel centre is on the edge, the CPU raster may go either way — 0 or 1 of 4 as empty.
 */
function gpuCoverage(rgb: Uint8Array): Float64Array {
  const m = new Float64Array(rgb.length / 3);
  for (let i = 0; i < m.length; i++) {
    const v = Math.min(rgb[3 * i]!, rgb[3 * i + 1]!, rgb[3 * i + 2]!);
    m[i] = v < 96 ? 1 : v < 160 ? 0.5 : 0;
  }
  return m;
}
/** Intersection over union of two coverages in [0, 1] (fuzzy: min / max per pixel). */
function iou(a: Float64Array, b: Float64Array): number {
  let inter = 0;
  let union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += Math.min(a[i]!, b[i]!);
    union += Math.max(a[i]!, b[i]!);
  }
  return inter / union;
}
const covered = (m: Float64Array) => m.reduce((a, b) => a + b, 0);
const px = (rgb: Uint8Array, x: number, y: number) => Array.from(rgb.subarray(3 * (y * W + x), 3 * (y * W + x) + 3));

describe.skipIf(NO_GPU)('SurfaceRenderer', () => {
  let gpu: NodeDevice & { uncaptured: string[] };
  let renderer: SurfaceRenderer;
  let black: SurfaceRenderer;
  const uploads: UploadedSurface[] = [];

  beforeAll(async () => {
    gpu = await testDevice();
    renderer = await expectNoGpuErrors(gpu.device, () => new SurfaceRenderer(gpu.device, { width: W, height: H }));
    black = await expectNoGpuErrors(gpu.device, () => new SurfaceRenderer(gpu.device, { width: W, height: H, material: [0, 0, 0] }));
  });
  afterAll(() => {
    for (const u of uploads) u.destroy();
    renderer?.destroy();
    black?.destroy();
    gpu?.device.destroy();
    expect(gpu?.uncaptured ?? []).toEqual([]);
  });

  const upload = (m: SurfaceMesh) => {
    const u = uploadSurface(gpu.device, m);
    uploads.push(u);
    return u;
  };
  const draw = (s: UploadedSurface, camera: Camera, o: RenderOptions = {}, r = renderer) =>
    expectNoGpuErrors(gpu.device, async () => {
      r.render(s, { camera }, o);
      return r.readPixels();
    });

  it('names the adapter', () => {
    expect(gpu.adapterName).toMatch(/\S/);
  });

  for (const [name, K, eye] of [
    ['creased-cube', 6, undefined],
    ['torus', 4, [1.6, 2.2, 2.6]],
  ] as const) {
    it(`covers the pixels the CPU rasteriser covers: ${name}, ${eye ? `eye ${eye.join(',')}` : 'framed'}`, async () => {
      const t = tessellate(name, K);
      const s = upload(t);
      const camera = frameCamera(s.bounds.min, s.bounds.max, W, H, eye ? { eye: [...eye] } : {});
      const gpuRgb = await draw(s, camera, {}, black);
      const cpuRgb = decodePng(
        rasterize(t.positions, t.normals, t.triangles, {
          width: W,
          height: H,
          eye: camera.eye,
          target: camera.target,
          fovDeg: camera.fovDeg,
        }),
      ).rgb;
      const cpu = cpuMask(cpuRgb);
      const value = iou(gpuCoverage(gpuRgb), cpu);
      console.log(`${name}: coverage IoU ${value.toFixed(4)} (${covered(cpu)} px covered by the CPU raster)`);
      expect(covered(cpu)).toBeGreaterThan(0.1 * W * H);
      expect(value).toBeGreaterThan(0.97);
      // And every disagreement is on the CPU silhouette: a pixel next to one of the other kind.
      const g = gpuCoverage(gpuRgb);
      const far: string[] = [];
      for (let y = 0; y < H; y++) {
        for (let x = 0; x < W; x++) {
          const c = cpu[y * W + x]!;
          if (g[y * W + x] === 0.5 || g[y * W + x] === c) continue;
          const near = [
            [1, 0],
            [-1, 0],
            [0, 1],
            [0, -1],
          ].some(([dx, dy]) => cpu[(y + dy!) * W + x + dx!] === 1 - c);
          if (!near) far.push(`${x},${y}`);
        }
      }
      expect(far).toEqual([]);
      // The background is white and the shading stays in the raster's range.
      expect(px(gpuRgb, 0, 0)).toEqual([255, 255, 255]);
    });
  }

  it('shades like the CPU raster (same headlight and formula), and the same from a raw matrix', async () => {
    const t = tessellate('torus', 4);
    const s = upload(t);
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H, { eye: [1.6, 2.2, 2.6] });
    const gpuRgb = await draw(s, camera);
    const cpuRgb = decodePng(
      rasterize(t.positions, t.normals, t.triangles, { width: W, height: H, eye: camera.eye, target: camera.target }),
    ).rgb;
    // Pixels inside the CPU silhouette (all four neighbours covered too) away from occlusion edges.
    const diffs: number[] = [];
    for (let y = 1; y < H - 1; y++) {
      for (let x = 1; x < W - 1; x++) {
        if (
          [
            [0, 0],
            [1, 0],
            [-1, 0],
            [0, 1],
            [0, -1],
          ].some(([dx, dy]) => px(cpuRgb, x + dx!, y + dy!)[0] === 255)
        )
          continue;
        for (let c = 0; c < 3; c++) diffs.push(Math.abs(px(gpuRgb, x, y)[c]! - px(cpuRgb, x, y)[c]!));
      }
    }
    diffs.sort((a, b) => a - b);
    const mean = diffs.reduce((a, b) => a + b, 0) / diffs.length;
    console.log(
      `torus shading vs CPU raster: mean |Δ| ${mean.toFixed(2)}, median ${diffs[diffs.length >> 1]}, 95th percentile ${diffs[Math.floor(0.95 * diffs.length)]} (of 255)`,
    );
    expect(mean).toBeLessThan(2);
    expect(diffs[Math.floor(0.95 * diffs.length)]!).toBeLessThanOrEqual(4);

    const raw = await expectNoGpuErrors(gpu.device, async () => {
      renderer.render(s, { viewProjection: viewProjection(camera, W, H), eye: camera.eye });
      return renderer.readPixels();
    });
    expect(raw).toEqual(gpuRgb);
  });

  it('shades like the raster at the centre of a quad facing the camera', async () => {
    const s = upload(QUAD);
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H);
    const rgb = await draw(s, camera);
    // Headlight at the eye, normal towards it: colour = material × 0.85 + 0.15.
    const expected = DEFAULT_MATERIAL.map((c) => Math.round(255 * (c * 0.85 + 0.15)));
    px(rgb, W / 2, H / 2).forEach((v, i) => expect(Math.abs(v - expected[i]!)).toBeLessThanOrEqual(2));
  });

  it('wireframe darkens edge pixels that shaded mode does not, and leaves the quad diagonal alone', async () => {
    const t = tessellate('cube', 4);
    const s = upload(t);
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H);
    const shaded = await draw(s, camera);
    const wire = await draw(s, camera, { wireframe: true });
    let darker = 0;
    let lighter = 0;
    for (let i = 0; i < shaded.length; i += 3) {
      if (wire[i]! < shaded[i]! - 20) darker++;
      if (wire[i]! > shaded[i]! + 2) lighter++;
    }
    expect(darker).toBeGreaterThan(100);
    expect(lighter).toBe(0);

    // One quad: its border is drawn, its diagonal (the image's centre) is not.
    const q = upload(QUAD);
    const qc = frameCamera(q.bounds.min, q.bounds.max, W, H);
    const qShaded = await draw(q, qc);
    const qWire = await draw(q, qc, { wireframe: true });
    const y = H / 2;
    let left = 0;
    while (left < W && px(qShaded, left, y)[0] === 255) left++;
    expect(left).toBeLessThan(W / 2);
    // The darkest of the first three covered columns is on the line (0.35 × the surface at its centre, antialiased).
    const ratio = Math.min(...[0, 1, 2].map((k) => px(qWire, left + k, y)[0]! / px(qShaded, left + k, y)[0]!));
    expect(ratio).toBeLessThan(0.8);
    for (const [x, yy] of [
      [W / 2, H / 2],
      [W / 2 + 5, H / 2 - 5],
      [W / 2 - 8, H / 2 + 8],
    ] as const) {
      expect(px(qWire, x, yy)).toEqual(px(qShaded, x, yy));
    }
  });

  it("marks (a,b,c), (a,c,d) pairs' diagonals as hidden edges", () => {
    const info = new Uint32Array(3).fill(RegionCode.Triangle);
    expect(markQuadDiagonals([0, 1, 2, 0, 2, 3, 4, 5, 6], info, 3)).toBe(1);
    expect(Array.from(info)).toEqual([3 | TriangleInfo.HIDE_EDGE_1, 3 | TriangleInfo.HIDE_EDGE_2, 3]);
  });

  it("'regions' colours every triangle with the palette colour of its code", async () => {
    const s = upload({ ...QUAD, triangleInfo: RegionCode.Triangle });
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H);
    const rgb = await draw(s, camera, { colorMode: 'regions' });
    const pal = REGION_PALETTE[RegionCode.Triangle]!;
    const expected = pal.map((c) => Math.round(255 * (c * 0.85 + 0.15)));
    px(rgb, W / 2, H / 2).forEach((v, i) => expect(Math.abs(v - expected[i]!)).toBeLessThanOrEqual(2));
    // Away from the centre the shading is darker but the hue is the palette's: red dominates.
    const side = px(rgb, W / 2 - 15, H / 2);
    expect(side[0]!).toBeGreaterThan(side[1]! + 30);
    expect(side[0]!).toBeGreaterThan(side[2]! + 30);
  });

  it('draws what the indirect arguments say, from an offset', async () => {
    const t = tessellate('cube', 2);
    const s = upload(t);
    // Args at byte 16: zero triangles → an empty (white) image.
    const args = gpu.device.createBuffer({ size: 32, usage: GPUBufferUsage.INDIRECT | GPUBufferUsage.COPY_DST });
    gpu.device.queue.writeBuffer(args, 0, Uint32Array.of(3 * s.triangleCount, 1, 0, 0, 0, 1, 0, 0));
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H);
    const empty = await expectNoGpuErrors(gpu.device, async () => {
      renderer.render({ ...s, drawArgs: args, drawArgsOffset: 16 }, { camera });
      return renderer.readPixels();
    });
    expect(empty.every((v) => v === 255)).toBe(true);
    const full = await expectNoGpuErrors(gpu.device, async () => {
      renderer.render({ ...s, drawArgs: args, drawArgsOffset: 0 }, { camera });
      return renderer.readPixels();
    });
    expect(covered(cpuMask(full))).toBeGreaterThan(0.1 * W * H);
    expect(() => renderer.render({ ...s, drawArgs: args, drawArgsOffset: 20 }, { camera })).toThrow(CcError);
    expect(() => renderer.render({ ...s, drawArgs: s.vertices }, { camera })).toThrow(/INDIRECT/);
    args.destroy();
  });

  it("renders into a caller's view in another format (a canvas texture, bgra8unorm) the same image; resize keeps working", async () => {
    const t = tessellate('torus', 4);
    const s = upload(t);
    const camera = frameCamera(s.bounds.min, s.bounds.max, W, H, { eye: [1.6, 2.2, 2.6] });
    const want = await draw(s, camera, { wireframe: true, colorMode: 'regions' });
    const bgra = await expectNoGpuErrors(gpu.device, () => new SurfaceRenderer(gpu.device, { width: 8, height: 8, format: 'bgra8unorm' }));
    // Stands in for a canvas's current texture: the caller's, in the caller's format.
    const target = gpu.device.createTexture({
      size: { width: W, height: H },
      format: 'bgra8unorm',
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
    });
    try {
      bgra.resize(W, H);
      expect([bgra.width, bgra.height, bgra.colorTexture.width]).toEqual([W, H, W]);
      await expectNoGpuErrors(gpu.device, () =>
        bgra.render(s, { camera }, { wireframe: true, colorMode: 'regions', target: target.createView() }),
      );
      const bytesPerRow = Math.ceil((4 * W) / 256) * 256;
      const staging = gpu.device.createBuffer({ size: bytesPerRow * H, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
      const enc = gpu.device.createCommandEncoder();
      enc.copyTextureToBuffer({ texture: target }, { buffer: staging, bytesPerRow }, { width: W, height: H });
      gpu.device.queue.submit([enc.finish()]);
      await staging.mapAsync(GPUMapMode.READ);
      const src = new Uint8Array(staging.getMappedRange());
      let maxDiff = 0;
      for (let y = 0; y < H; y++) {
        for (let x = 0; x < W; x++) {
          for (const [c, b] of [
            [0, 2],
            [1, 1],
            [2, 0],
          ])
            maxDiff = Math.max(maxDiff, Math.abs(want[3 * (y * W + x) + c!]! - src[y * bytesPerRow + 4 * x + b!]!));
        }
      }
      staging.destroy();
      expect(maxDiff).toBeLessThanOrEqual(1);
      // Its own image was never drawn into (zeros); drawn into, readPixels swaps bgra to rgb.
      expect(px(await bgra.readPixels(), 0, 0)).toEqual([0, 0, 0]);
      await expectNoGpuErrors(gpu.device, () => bgra.render(s, { camera }, { wireframe: true, colorMode: 'regions' }));
      const own = await bgra.readPixels();
      expect(Math.max(...own.map((v, i) => Math.abs(v - want[i]!)))).toBeLessThanOrEqual(1);
    } finally {
      target.destroy();
      bgra.destroy();
    }
  });

  it('renderToPng returns a PNG of the requested size', async () => {
    const s = upload(tessellate('pyramid', 4));
    const png = await expectNoGpuErrors(gpu.device, () =>
      renderToPng(gpu.device, s, { width: 40, height: 30, wireframe: true, colorMode: 'regions' }),
    );
    const img = decodePng(png);
    expect([img.width, img.height]).toEqual([40, 30]);
    expect(img.rgb.some((v) => v < 200)).toBe(true);
  });
});
