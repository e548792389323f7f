/**
 * The viewer (viewer/) end to end in Debian's Chromium, driven by playwright-core, WebGPU on
 * SwiftShader: built with Vite's JS API and served as the static folder it is; the page's
 * pixels against the library's own render in Node of the same cage and camera (coverage IoU);
 * the triangle counts as K and the mode change; a bad OBJ's error with its line; a dropped
 * .usda and the Save .glb download; the panel by
 * keyboard; the no-WebGPU page; device loss and Reload; and the dev server's shared meshes.
 *
 * Never downloads a browser: /usr/bin/chromium (Debian's `chromium`, flags in
 * scripts/chromium.mjs) or a clear failure; skipped only when CCSUBDIV_NO_GPU=1 says so, like
 * the other GPU tests.
 */
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { WebIO } from '@gltf-transform/core';
import { writeUsda } from '../../src/mesh/usdaWrite.js';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { BrowserContext, Page } from 'playwright-core';
import { type PreviewServer, type ViteDevServer, build, createServer, preview } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type Camera, frameCamera } from '../../src/gpu/camera.js';
import { prepareSurface } from '../../src/gpu/gpuSurface.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { type NodeDevice, requestNodeDevice } from '../../src/node/gpu.js';
import { renderToRgb } from '../../src/node/renderPng.js';
import { encodePng } from '../../src/node/raster.js';
import { makePng } from '../helpers.js';
import { encodePfm } from '../../src/eval/displacement.js';
import { bakePlan, serializePlan } from '../../src/plan/planFile.js';
import { writeObj } from '../../src/mesh/obj.js';
import { MESH_DIR, listMeshes } from '../../viewer/vite.config.js';
import { CHROMIUM, launchChromium } from '../../scripts/chromium.mjs';

const NO_GPU = process.env.CCSUBDIV_NO_GPU === '1';
const ROOT = join(import.meta.dirname, '..', '..');
const CONFIG = join(ROOT, 'viewer', 'vite.config.ts');
const W = 640;
const H = 480;

/** What the tests read of `window.__ccsubdiv` (viewer/main.ts). */
interface ViewerState {
  adapter: string;
  device: GPUDevice | null;
  model: string;
  loads: number;
  baked: boolean;
  camera: Camera | null;
  width: number;
  height: number;
  stats: { model: string; mode: 'fixed' | 'adaptive'; segments?: number; errorPx?: number; vertices: number; triangles: number } | null;
  timings: { subdivisionMs: number | null; tessellationMs: number | null; available: boolean };
  frames: number;
  idle: boolean;
  error: string;
  uvs: boolean;
  texture: { width: number; height: number } | null;
  drawnColor: string;
  displacement: { width: number; height: number; channels: number } | null;
  drawnDisplaced: boolean;
  drawnSplitNormals: boolean;
}
declare global {
  interface Window {
    __ccsubdiv: ViewerState;
  }
}
type Snapshot = Omit<ViewerState, 'device'>;

/** The viewer's state without the device (not serialisable). */
const snapshot = (page: Page): Promise<Snapshot> =>
  page.evaluate(() => {
    const { device: _, ...rest } = window.__ccsubdiv;
    return JSON.parse(JSON.stringify(rest)) as Snapshot;
  });

/** Waits until the viewer is idle (drawn, read back, nothing loading) and `ready(state)` holds. */
async function settled(page: Page, ready: string = 'true'): Promise<Snapshot> {
  await page.waitForFunction(`(() => { const s = window.__ccsubdiv; return !!s && s.idle && (${ready}); })()`, null, {
    timeout: 60_000,
    polling: 50,
  });
  return snapshot(page);
}

/** Covered pixels (not the white background: some channel below 250), 1 byte each. */
function coverage(rgba: Uint8Array | Uint8ClampedArray, channels: 3 | 4): Uint8Array {
  const m = new Uint8Array(rgba.length / channels);
  for (let i = 0; i < m.length; i++) m[i] = Math.min(rgba[channels * i]!, rgba[channels * i + 1]!, rgba[channels * i + 2]!) < 250 ? 1 : 0;
  return m;
}

function iou(a: Uint8Array, b: Uint8Array): { iou: number; covered: number } {
  let inter = 0;
  let union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += a[i]! & b[i]!;
    union += a[i]! | b[i]!;
  }
  return { iou: inter / union, covered: b.reduce((s, x) => s + x, 0) };
}

/** The canvas as displayed (a screenshot, the panel and overlay hidden), decoded by the page itself: RGBA. */
async function canvasPixels(page: Page): Promise<Uint8Array> {
  const hide = await page.addStyleTag({ content: '#panel, #stats, #alert { visibility: hidden !important; }' });
  const png = await page.locator('#view').screenshot();
  await hide.evaluate((e) => (e as Element).remove());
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

describe.skipIf(NO_GPU)('the viewer in Chromium', () => {
  let node: NodeDevice;
  let outDir: string;
  let server: PreviewServer;
  let browser: Awaited<ReturnType<typeof launchChromium>>;
  let context: BrowserContext;
  let page: Page;
  let url: string;
  const problems: string[] = [];

  beforeAll(async () => {
    if (!existsSync(CHROMIUM)) {
      throw new Error(
        `${CHROMIUM} is missing: the browser tests use Debian's chromium package (make apt-deps installs it); set CCSUBDIV_NO_GPU=1 to skip them`,
      );
    }
    node = await requestNodeDevice();
    outDir = mkdtempSync(join(tmpdir(), 'ccsubdiv-viewer-'));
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
    ({ context, page } = browser);
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console: ${m.text()}`);
    });
    console.log(`viewer built and served in ${(performance.now() - t0).toFixed(0)} ms at ${url}`);
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    node?.device.destroy();
    if (outDir) rmSync(outDir, { recursive: true, force: true });
  });

  /** The creased cube as the Node side sees it: its GpuSurface and limit-surface bounds (a 2×2 tessellation, as the CLI frames). */
  async function nodeCube() {
    const gpu = prepareSurface(node.device, BUILTIN_CAGES['creased-cube']!());
    return { gpu, box: await gpu.measureBounds(2) };
  }

  /** The library's render in Node of the creased cube at K with this camera vs the page's pixels. */
  async function compareWithNode(s: Snapshot, K: number): Promise<{ iou: number; covered: number }> {
    const { gpu, box } = await nodeCube();
    try {
      const enc = node.device.createCommandEncoder();
      gpu.encode(enc, { segments: K });
      node.device.queue.submit([enc.finish()]);
      const want = await renderToRgb(node.device, { ...gpu.buffers, bounds: box }, { width: s.width, height: s.height, camera: s.camera! });
      const got = await canvasPixels(page);
      expect(got.length).toBe(4 * s.width * s.height);
      return iou(coverage(got, 4), coverage(want, 3));
    } finally {
      gpu.destroy();
    }
  }

  it('loads, frames a built-in cage as the CLI does, and draws the pixels the library draws in Node', async () => {
    await page.goto(url);
    const s = await settled(page, 's.loads >= 1');
    expect(s.error).toBe('');
    expect(s.adapter).not.toBe(''); // the adapter's name, whatever it is (SwiftShader in CI)
    expect([s.model, s.width, s.height]).toEqual(['creased-cube', W, H]);
    expect(s.stats).toMatchObject({ mode: 'fixed', segments: 8, triangles: 2 * 6 * 8 * 8 });
    // The first view: frameCamera on the limit surface's bounds at the canvas size.
    const { gpu, box } = await nodeCube();
    gpu.destroy();
    const framed = frameCamera(box.min, box.max, W, H);
    for (const k of ['eye', 'target'] as const) for (let c = 0; c < 3; c++) expect(s.camera![k][c]).toBeCloseTo(framed[k][c]!, 5);
    expect([s.camera!.fovDeg, s.camera!.near, s.camera!.far].map((x) => x!.toFixed(5))).toEqual(
      [framed.fovDeg, framed.near, framed.far].map((x) => x!.toFixed(5)),
    );
    const framedIou = await compareWithNode(s, 8);
    // Orbit (left drag) and zoom (wheel): the camera moves, and the pixels still match the library's at the reported camera.
    // (Right of the panel, above the stats.)
    expect(await page.evaluate(([x, y]) => document.elementFromPoint(x!, y!)?.id, [0.75 * W, 0.3 * H])).toBe('view');
    await page.mouse.move(0.75 * W, 0.3 * H);
    await page.mouse.down();
    await page.mouse.move(0.75 * W + 90, 0.3 * H + 40, { steps: 4 });
    await page.mouse.up();
    await page.mouse.wheel(0, 150);
    const moved = await settled(page);
    expect(moved.camera!.eye).not.toEqual(s.camera!.eye);
    const d = (c: Camera) => Math.hypot(...c.eye.map((x, i) => x - c.target[i]!));
    expect(d(moved.camera!)).toBeGreaterThan(d(s.camera!)); // wheel down: farther
    const movedIou = await compareWithNode(moved, 8);
    console.log(
      `coverage IoU, page vs the library in Node: framed ${framedIou.iou.toFixed(4)} (${framedIou.covered} px), orbited ${movedIou.iou.toFixed(4)} (${movedIou.covered} px)`,
    );
    // A resized window: the canvas and the renderer follow.
    await page.setViewportSize({ width: 600, height: 450 });
    const resized = await settled(page, 's.width === 600 && s.height === 450');
    const resizedIou = await compareWithNode(resized, 8);
    await page.setViewportSize({ width: W, height: H });
    await settled(page, `s.width === ${W}`);
    console.log(`resized to 600×450: IoU ${resizedIou.iou.toFixed(4)}`);
    for (const r of [framedIou, movedIou, resizedIou]) {
      expect(r.covered).toBeGreaterThan(0.05 * W * H);
      expect(r.iou).toBeGreaterThan(0.9);
    }
    // GPU times come from timestamp queries, which this adapter offers.
    expect(s.timings.available).toBe(true);
    const t = await settled(page, 's.timings.tessellationMs !== null');
    expect(t.timings.tessellationMs).toBeGreaterThanOrEqual(0);
    await expect.poll(() => page.locator('#stat-tessellation').textContent()).toMatch(/s$/);
  }, 90_000);

  it('K up gives more triangles (2·6·K² on the cube); fixed → adaptive changes the count; a coarser target fewer', async () => {
    const counts: number[] = [];
    for (const K of [4, 12]) {
      await page.locator('#segments').fill(String(K));
      const s = await settled(page, `s.stats && s.stats.mode === 'fixed' && s.stats.segments === ${K}`);
      expect(s.stats!.triangles).toBe(2 * 6 * K * K);
      counts.push(s.stats!.triangles);
    }
    expect(counts[1]).toBeGreaterThan(counts[0]!);
    await page.locator('input[name=mode][value=adaptive]').check();
    const a = await settled(page, `s.stats && s.stats.mode === 'adaptive' && s.stats.errorPx === 0.5`);
    expect(a.stats!.triangles).toBeGreaterThan(0);
    expect(a.stats!.triangles).not.toBe(counts[1]);
    await page.locator('#error-px').fill('3');
    const coarse = await settled(page, `s.stats && s.stats.mode === 'adaptive' && s.stats.errorPx === 3`);
    expect(coarse.stats!.triangles).toBeLessThan(a.stats!.triangles);
    expect(await page.locator('#row-segments').isHidden()).toBe(true);
    await page.locator('input[name=mode][value=fixed]').check();
    await page.locator('#segments').fill('8');
    const back = await settled(page, `s.stats && s.stats.mode === 'fixed' && s.stats.segments === 8`);
    expect(back.stats!.triangles).toBe(2 * 6 * 64);
    console.log(`triangles: K=4 ${counts[0]}, K=12 ${counts[1]}, adaptive 0.5 px ${a.stats!.triangles}, 3 px ${coarse.stats!.triangles}`);
  }, 60_000);

  it('opens a local OBJ from the file dialog; a malformed one dropped on the window shows the error with its line and keeps the model', async () => {
    const grid = [
      'v 0 0 0',
      'v 1 0 0',
      'v 2 0 0',
      'v 0 1 0',
      'v 1 1 0.5',
      'v 2 1 0',
      'v 0 2 0',
      'v 1 2 0',
      'v 2 2 0',
      'f 1 2 5 4',
      'f 2 3 6 5',
      'f 4 5 8 7',
      'f 5 6 9 8',
    ].join('\n');
    const before = await snapshot(page);
    await page.locator('#file').setInputFiles({ name: 'grid.obj', mimeType: 'text/plain', buffer: Buffer.from(grid) });
    const opened = await settled(page, `s.model === 'grid.obj' && s.loads === ${before.loads + 1}`);
    expect(opened.error).toBe('');
    expect(opened.stats!.triangles).toBe(2 * 4 * 64);
    expect(await page.locator('#model').inputValue()).toMatch(/^local:/);
    await page.evaluate((text) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], 'bad.obj', { type: 'text/plain' }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, 'v 0 0 0\nv 1 0 0\nv x 1 0\nf 1 2 3\n');
    const after = await settled(page, `s.error !== ''`);
    const alert = page.getByRole('alert');
    await expect.poll(() => alert.textContent()).toMatch(/bad\.obj:3: expected a number, got 'x'/);
    expect([after.model, after.loads, after.stats]).toEqual([opened.model, opened.loads, opened.stats]);
    // The old model is still drawn: a redraw (toggle wireframe) keeps its count.
    await page.locator('#wireframe').check();
    const redrawn = await settled(page, `s.frames > ${after.frames}`);
    expect(redrawn.stats).toEqual(opened.stats);
    await page.locator('#wireframe').uncheck();
    await alert.getByRole('button', { name: 'Dismiss' }).click();
    expect((await snapshot(page)).error).toBe('');
    await page.locator('#model').selectOption('builtin:creased-cube');
    await settled(page, `s.model === 'creased-cube'`);
  }, 60_000);

  it('opens a dropped .usda (two Mesh prims) like an OBJ, and Save .glb downloads the tessellation on screen, one mesh per prim', async () => {
    const before = await snapshot(page);
    const body = (t: string, name: string) => t.slice(t.indexOf(`def Mesh "${name}"`));
    const cube = BUILTIN_CAGES.cube!();
    const stage = `#usda 1.0\ndef Xform "World"\n{\n${body(writeUsda(cube, { name: 'A' }), 'A')}\n${body(writeUsda(cube, { name: 'B' }), 'B').replace('{\n', '{\n    double3 xformOp:translate = (3, 0, 0)\n    uniform token[] xformOpOrder = ["xformOp:translate"]\n')}\n}\n`;
    await page.evaluate((text) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], 'two.usda', { type: '' }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, stage);
    const opened = await settled(page, `s.model === 'two.usda' && s.loads === ${before.loads + 1}`);
    expect(opened.error).toBe('');
    expect(opened.stats!.triangles).toBe(2 * 2 * 6 * 64);
    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 60_000 }), page.locator('#save-glb').click()]);
    expect(download.suggestedFilename()).toBe('two.glb');
    const glb = new Uint8Array(readFileSync(await download.path()));
    const doc = await new WebIO().readBinary(glb);
    expect(
      doc
        .getRoot()
        .listNodes()
        .map((n) => n.getName()),
    ).toEqual(['/World/A', '/World/B']);
    const tris = doc
      .getRoot()
      .listMeshes()
      .map((m) => m.listPrimitives()[0]!.getIndices()!.getCount() / 3);
    expect(tris).toEqual([opened.stats!.triangles / 2, opened.stats!.triangles / 2]);
    await page.locator('#model').selectOption('builtin:creased-cube');
    await settled(page, `s.model === 'creased-cube'`);
  }, 120_000);

  it('the panel works by keyboard: Tab reaches the mode control (focus visible), an arrow key switches to adaptive, the count changes', async () => {
    const fixed = await settled(page, `s.stats && s.stats.mode === 'fixed'`);
    await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
    let name = '';
    for (let i = 0; i < 20 && name !== 'mode'; i++) {
      await page.keyboard.press('Tab');
      name = await page.evaluate(() => (document.activeElement as HTMLInputElement | null)?.name ?? '');
    }
    expect(name).toBe('mode');
    const focus = await page.evaluate(() => {
      const e = document.activeElement as HTMLInputElement;
      const css = getComputedStyle(e);
      return { value: e.value, visible: e.matches(':focus-visible'), outline: css.outlineStyle, width: css.outlineWidth };
    });
    expect(focus).toMatchObject({ value: 'fixed', visible: true, outline: 'solid' });
    expect(focus.width).not.toBe('0px');
    await page.keyboard.press('ArrowRight');
    const adaptive = await settled(page, `s.stats && s.stats.mode === 'adaptive'`);
    expect(adaptive.stats!.triangles).not.toBe(fixed.stats!.triangles);
    await page.keyboard.press('ArrowLeft');
    await settled(page, `s.stats && s.stats.mode === 'fixed'`);
  }, 60_000);

  it('creases draw the sharp cage edges in colour; animating reruns the subdivision pass every frame (timed on the GPU)', async () => {
    const orange = (px: Uint8Array) => {
      let n = 0;
      for (let i = 0; i < px.length; i += 4) if (px[i]! > 200 && px[i + 2]! < 90 && px[i]! - px[i + 1]! > 40) n++;
      return n;
    };
    await page.locator('#reset').click();
    await settled(page);
    expect(orange(await canvasPixels(page))).toBe(0);
    await page.locator('#cage').check();
    const s = await settled(page, `s.settings.cage`);
    const lines = orange(await canvasPixels(page));
    expect(lines).toBeGreaterThan(50); // the creased cube's top edges (sharpness 2.5): orange lines
    await page.locator('#animate').check();
    const f0 = s.frames;
    await page.waitForFunction((f) => window.__ccsubdiv.frames >= f + 5, f0, { timeout: 30_000 });
    const a = await snapshot(page);
    expect(a.idle).toBe(false);
    expect(a.camera).toEqual(s.camera); // the cage moves, not the camera
    await expect.poll(() => page.locator('#stat-subdivision').textContent(), { timeout: 10_000 }).toMatch(/^[\d.]+ (ms|µs)$/); // no "(last run)": it runs every frame
    await expect.poll(() => page.locator('#stat-frame').textContent()).toMatch(/ms \(\d+ fps\)/);
    await page.locator('#animate').uncheck();
    await page.locator('#cage').uncheck();
    const rest = await settled(page, `!s.settings.animate`);
    expect(rest.stats).toEqual(s.stats);
    console.log(
      `creases: ${lines} orange pixels; animating: ${a.frames - f0} frames, subdivision pass ${a.timings.subdivisionMs} ms, tessellation ${a.timings.tessellationMs} ms (SwiftShader)`,
    );
  }, 60_000);

  it('hard edges shade hard at fixed K: an infinitely sharp crease draws split normals, a semisharp one does not', async () => {
    const sharp = BUILTIN_CAGES['creased-cube']!();
    sharp.creaseSharpness = new Float32Array(sharp.creaseSharpness.length).fill(10);
    await page.locator('#file').setInputFiles({ name: 'sharp.obj', mimeType: 'text/plain', buffer: Buffer.from(writeObj(sharp)) });
    const opened = await settled(page, `s.model === 'sharp.obj'`);
    expect(opened.error).toBe('');
    expect(opened.drawnSplitNormals).toBe(true);
    const soft = BUILTIN_CAGES['creased-cube']!();
    await page.locator('#file').setInputFiles({ name: 'soft.obj', mimeType: 'text/plain', buffer: Buffer.from(writeObj(soft)) });
    const semisharp = await settled(page, `s.model === 'soft.obj'`);
    expect(semisharp.drawnSplitNormals).toBe(false);
  }, 60_000);

  it('device loss shows a message in the alert and Reload recreates the device and the model', async () => {
    const before = await settled(page);
    await page.evaluate(() => window.__ccsubdiv.device!.destroy());
    await settled(page, `/device was lost/.test(s.error)`);
    const reload = page.getByRole('alert').getByRole('button', { name: 'Reload' });
    await reload.click();
    const after = await settled(page, `s.error === '' && s.frames > ${before.frames}`);
    expect([after.model, after.stats]).toEqual([before.model, before.stats]);
    const r = await compareWithNode(after, 8);
    expect(r.iou).toBeGreaterThan(0.9);
  }, 60_000);

  it('without WebGPU: a page saying so and naming the browsers that have it', async () => {
    const p = await context.newPage();
    try {
      await p.addInitScript(() => Object.defineProperty(Navigator.prototype, 'gpu', { configurable: true, get: () => undefined }));
      await p.goto(url);
      const alert = p.getByRole('alert');
      await expect.poll(() => alert.textContent()).toMatch(/needs WebGPU/);
      expect(await alert.textContent()).toMatch(/Chrome.*Safari.*Firefox/s);
    } finally {
      await p.close();
    }
  }, 30_000);

  it('the dev server serves ../shared/meshes read-only with a listing, and the picker offers them', async () => {
    const dev: ViteDevServer = await createServer({
      configFile: CONFIG,
      logLevel: 'warn',
      server: { host: '127.0.0.1', port: 0, strictPort: false },
    });
    await dev.listen();
    const base = dev.resolvedUrls!.local[0]!;
    try {
      const listing = (await (await fetch(`${base}meshes/index.json`)).json()) as { meshes: string[] };
      expect(listing.meshes).toEqual(listMeshes(MESH_DIR));
      for (const bad of [
        'meshes/..%2F..%2Fpackage.json',
        'meshes/models%2F..%2F..%2FDESIGN.md',
        'meshes/models/SOURCES.md',
        'meshes/nothing.obj',
      ]) {
        expect((await fetch(base + bad)).status, bad).toBe(404);
      }
      expect((await fetch(`${base}meshes/index.json`, { method: 'POST' })).status).not.toBe(200);
      const small = listing.meshes.find((m) => m.endsWith('catmark_cube.obj')) ?? listing.meshes[0];
      if (!small) return; // no shared meshes on this machine: nothing more to show
      const text = await (await fetch(`${base}meshes/${small}`)).text();
      expect(text).toMatch(/^v /m);
      const p = await context.newPage();
      try {
        await p.goto(base);
        await settled(p, `s.loads >= 1`);
        await expect.poll(() => p.locator(`#model option[value="mesh:${small}"]`).count()).toBe(1);
        await p.locator('#model').selectOption(`mesh:${small}`);
        const s = await settled(p, `s.model === ${JSON.stringify(small.split('/').pop())}`);
        expect(s.error).toBe('');
        expect(s.stats!.triangles).toBeGreaterThan(0);
      } finally {
        await p.close();
      }
    } finally {
      await dev.close();
    }
  }, 90_000);

  it('opens a baked .ccplan (ccsubdiv plan) without building the plan: the same picture as the OBJ; a damaged one is a clear error', async () => {
    const cage = BUILTIN_CAGES.torus!();
    const bytes = serializePlan(bakePlan(cage));
    const before = await snapshot(page);
    await page.locator('#file').setInputFiles({ name: 'torus.ccplan', mimeType: 'application/octet-stream', buffer: Buffer.from(bytes) });
    const opened = await settled(page, `s.model === 'torus.ccplan' && s.loads === ${before.loads + 1}`);
    expect(opened.error).toBe('');
    expect(opened.baked).toBe(true);
    expect(opened.stats!.triangles).toBe(((2 * cage.faceVertices.length) / 4) * 64);
    const fromPlan = await canvasPixels(page);
    await page.locator('#file').setInputFiles({ name: 'torus.obj', mimeType: 'text/plain', buffer: Buffer.from(writeObj(cage)) });
    const obj = await settled(page, `s.model === 'torus.obj'`);
    expect(obj.baked).toBe(false);
    expect(Buffer.from(await canvasPixels(page)).equals(Buffer.from(fromPlan))).toBe(true);
    const damaged = bytes.slice(0, bytes.length - 64);
    await page.locator('#file').setInputFiles({ name: 'cut.ccplan', mimeType: 'application/octet-stream', buffer: Buffer.from(damaged) });
    const bad = await settled(page, `s.error !== ''`);
    expect(bad.error).toMatch(/cut\.ccplan: truncated plan file/);
    expect(bad.model).toBe('torus.obj');
  });

  it('textured modes: a cage with vt draws a UV checkerboard and an opened image; without vt they are disabled', async () => {
    const obj = [
      'v 0 0 0',
      'v 1 0 0',
      'v 1 1 0',
      'v 0 1 0',
      'v 2 0 0',
      'v 2 1 0',
      'vt 0 0',
      'vt 1 0',
      'vt 1 1',
      'vt 0 1',
      'vt 0 0',
      'vt 1 0',
      'vt 1 1',
      'vt 0 1',
      'f 1/1 2/2 3/3 4/4',
      'f 2/5 5/6 6/7 3/8',
    ].join('\n');
    await page.locator('#file').setInputFiles({ name: 'uvstrip.obj', mimeType: 'text/plain', buffer: Buffer.from(obj) });
    const opened = await settled(page, `s.model === 'uvstrip.obj'`);
    expect(opened.uvs).toBe(true);
    await page.locator('input[name="color"][value="uv"]').check();
    const checker = await settled(page, `s.drawnColor === 'uv'`);
    expect(checker.error).toBe('');
    const red = encodePng(Uint8Array.of(255, 0, 0, 255, 0, 0, 255, 0, 0, 255, 0, 0), 2, 2);
    await page.locator('#texture').setInputFiles({ name: 'red.png', mimeType: 'image/png', buffer: Buffer.from(red) });
    const textured = await settled(page, `s.drawnColor === 'texture' && s.texture !== null`);
    expect(textured.texture).toEqual({ width: 2, height: 2 });
    expect(textured.error).toBe('');
    await page.locator('input[name="color"][value="shaded"]').check();
    // A PFM dropped on the window displaces the surface (GpuDisplacement at the same K).
    const R = 8;
    const pfm = encodePfm({ width: R, height: R, channels: 1, data: new Float32Array(R * R).map((_, i) => (i % 3) / 3) });
    await page.evaluate((bytes) => {
      const dt = new DataTransfer();
      dt.items.add(new File([new Uint8Array(bytes)], 'bumps.pfm', { type: 'application/octet-stream' }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }, Array.from(pfm));
    const disp = await settled(page, `s.drawnDisplaced && s.displacement !== null`);
    expect(disp.displacement).toEqual({ width: R, height: R, channels: 1, depth: 32 });
    expect(disp.stats!.triangles).toBe(textured.stats!.triangles);
    expect(disp.error).toBe('');
    // An image dropped on the displacement row is a map; dropped elsewhere, a texture.
    const drop = (bytes: number[], name: string, target: string) =>
      page.evaluate(
        ([b, n, t]) => {
          const dt = new DataTransfer();
          dt.items.add(new File([new Uint8Array(b as number[])], n as string, { type: 'image/png' }));
          document.querySelector(t as string)!.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
        },
        [bytes, name, target] as const,
      );
    // A 16-bit grey map (the values differ below 8 bits): decoded at full precision, not through a canvas.
    const grey16 = Array.from(makePng(4, 2, 0, 16, [0, 257, 300, 30000, 30100, 40000, 65000, 65535], 4));
    await drop(grey16, 'height.png', '#displacement-drop label');
    const pngMap = await settled(page, `s.drawnDisplaced && s.displacement !== null && s.displacement.width === 4`);
    expect(pngMap.displacement).toEqual({ width: 4, height: 2, channels: 1, depth: 16 });
    expect(pngMap.texture).toEqual({ width: 2, height: 2 });
    expect(pngMap.error).toBe('');
    await drop(Array.from(encodePng(new Uint8Array(3 * 3 * 5).fill(90), 3, 5)), 'paint.png', 'body');
    const newTexture = await settled(page, `s.texture !== null && s.texture.width === 3`);
    expect(newTexture.texture).toEqual({ width: 3, height: 5 });
    expect(newTexture.displacement).toEqual({ width: 4, height: 2, channels: 1, depth: 16 });
    // Adaptive with the map: GpuDisplacement.encodeAdaptive (factors on the displaced surface).
    await page.locator('input[name=mode][value=adaptive]').check();
    const adaptive = await settled(page, `s.drawnDisplaced && s.stats && s.stats.mode === 'adaptive' && s.stats.triangles > 0`);
    expect(adaptive.error).toBe('');
    await page.locator('input[name=mode][value=fixed]').check();
    await settled(page, `s.drawnDisplaced && s.stats && s.stats.mode === 'fixed'`);
    await page.locator('#displace').uncheck();
    await settled(page, `!s.drawnDisplaced`);
    await page.locator('#model').selectOption('builtin:creased-cube');
    const plain = await settled(page, `s.model === 'creased-cube'`);
    expect(plain.uvs).toBe(false);
    expect(await page.locator('input[name="color"][value="uv"]').isDisabled()).toBe(true);
  }, 180_000);

  it('logged no page errors', () => {
    expect(problems).toEqual([]);
  });
});
