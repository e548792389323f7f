/**
 * The integration examples (examples/webgpu, examples/three, examples/babylon) built with Vite
 * and loaded in Debian's Chromium (playwright-core, WebGPU on SwiftShader; never a downloaded
 * browser): each draws the deforming torus's GPU output at a frozen time (`?t=`), with no CPU
 * readback of vertices, and its canvas's silhouette matches the library's own render in Node
 * of the same cage pose and camera (SurfaceRenderer, via renderToRgb): IoU ≥ 0.99.
 */
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { type PreviewServer, build, preview } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CHROMIUM, launchChromium } from '../../scripts/chromium.mjs';
import type { Camera } from '../../src/gpu/camera.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { torusCage } from '../../src/mesh/builtin.js';
import { type NodeDevice, requestNodeDevice } from '../../src/node/gpu.js';
import { renderToRgb } from '../../src/node/renderPng.js';
import { buildPlan } from '../../src/plan/plan.js';
import { buildTopology } from '../../src/topology/build.js';

const NO_GPU = process.env.CCSUBDIV_NO_GPU === '1';
const ROOT = join(import.meta.dirname, '..', '..');
const CONFIG = join(ROOT, 'examples', 'vite.config.ts');
const W = 480;
const H = 360;

interface ExampleState {
  engine: string;
  ready: boolean;
  error?: string;
  t: number;
  segments: number;
  positions: number[];
  camera: Camera;
  width: number;
  height: number;
}

/** Covered pixels (not the white background: some channel below 250). */
function coverage(px: Uint8Array, channels: 3 | 4): Uint8Array {
  const m = new Uint8Array(px.length / channels);
  for (let i = 0; i < m.length; i++) m[i] = Math.min(px[channels * i]!, px[channels * i + 1]!, px[channels * i + 2]!) < 250 ? 1 : 0;
  return m;
}
function iou(a: Uint8Array, b: Uint8Array): number {
  let inter = 0;
  let union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += a[i]! & b[i]!;
    union += a[i]! | b[i]!;
  }
  return union === 0 ? 0 : inter / union;
}

/** The canvas as displayed, decoded by the page: RGBA. */
async function canvasPixels(page: Page): Promise<Uint8Array> {
  const png = await page.locator('canvas').screenshot();
  const b64 = await page.evaluate(async (data) => {
    const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${data}`)).blob());
    const c = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = c.getContext('2d')!;
    g.drawImage(bitmap, 0, 0);
    const px = g.getImageData(0, 0, bitmap.width, bitmap.height).data;
    let s = '';
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode(...px.subarray(i, i + 0x8000));
    return btoa(s);
  }, png.toString('base64'));
  return new Uint8Array(Buffer.from(b64, 'base64'));
}

describe.skipIf(NO_GPU)('the integration examples in Chromium', () => {
  let node: NodeDevice;
  let outDir: string;
  let server: PreviewServer;
  let browser: Awaited<ReturnType<typeof launchChromium>>;
  let url: string;

  beforeAll(async () => {
    if (!existsSync(CHROMIUM))
      throw new Error(
        `${CHROMIUM} is missing: the browser tests use Debian's chromium package (make apt-deps installs it); set CCSUBDIV_NO_GPU=1 to skip them`,
      );
    node = await requestNodeDevice();
    outDir = mkdtempSync(join(tmpdir(), 'ccsubdiv-examples-'));
    const t0 = performance.now();
    await build({ configFile: CONFIG, logLevel: 'warn', build: { outDir, emptyOutDir: true } });
    server = await preview({
      configFile: CONFIG,
      logLevel: 'warn',
      build: { outDir },
      preview: { host: '127.0.0.1', port: 0, strictPort: false },
    });
    url = server.resolvedUrls!.local[0]!;
    browser = await launchChromium({ viewport: { width: W, height: H } });
    console.log(`examples built and served in ${(performance.now() - t0).toFixed(0)} ms at ${url}`);
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    node?.device.destroy();
    if (outDir) rmSync(outDir, { recursive: true, force: true });
  });

  /** The library's render in Node of the pose the page drew. */
  async function libraryRender(s: ExampleState): Promise<Uint8Array> {
    const cage = torusCage();
    const gpu = new GpuSubdivision(node.device, buildPlan(cage), buildTopology(cage).level);
    try {
      gpu.setCage(s.positions);
      const enc = node.device.createCommandEncoder();
      gpu.encode(enc, { segments: s.segments });
      node.device.queue.submit([enc.finish()]);
      return await renderToRgb(
        node.device,
        { ...gpu.buffers, bounds: { min: [-2, -1, -2], max: [2, 1, 2] } },
        { width: s.width, height: s.height, camera: s.camera },
      );
    } finally {
      gpu.destroy();
    }
  }

  for (const example of ['webgpu', 'three', 'babylon']) {
    it(`${example}: draws the deforming cage's GPU output as the library does (silhouette IoU ≥ 0.99)`, async () => {
      const page = await browser.context.newPage();
      const problems: string[] = [];
      page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
      page.on('console', (m) => {
        if (m.type() === 'error') problems.push(`console: ${m.text()}`);
      });
      try {
        await page.goto(`${url}${example}/?t=0.8`);
        await page.waitForFunction('window.__example?.ready === true', null, { timeout: 90_000, polling: 100 });
        const s = (await page.evaluate('window.__example')) as ExampleState;
        expect(s.error ?? '').toBe('');
        expect(s.engine).toBe(example);
        expect([s.width, s.height]).toEqual([W, H]);
        const got = coverage(await canvasPixels(page), 4);
        const want = coverage(await libraryRender(s), 3);
        const covered = want.reduce((a, x) => a + x, 0);
        const score = iou(got, want);
        console.log(`${example}: silhouette IoU ${score.toFixed(4)} against the library's render (${covered} px covered)`);
        expect(covered).toBeGreaterThan(0.1 * W * H);
        expect(score).toBeGreaterThanOrEqual(0.99);
        expect(problems).toEqual([]);
      } finally {
        await page.close();
      }
    }, 150_000);
  }
});
