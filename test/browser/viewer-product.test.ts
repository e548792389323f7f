/**
 * The viewer as a product (issue 23), in Debian's Chromium with WebGPU on SwiftShader: loading
 * in a worker (the main thread's longest task while Imrod loads, the progress bar's stages and
 * percentages, Cancel, a new load cancelling the running one); the split view (fixed K and
 * adaptive side by side with the same camera, their counts and GPU times, a shaded pane); the
 * cage drawn over the surface and hidden behind it; the panel's layout at 1024×768 and 1280×800
 * (no element wider than its box) and on a narrow screen; the keyboard shortcuts and their help;
 * the stats' rolling plot, triangles per ms and GPU memory; and the single-file build opened
 * from file:// (drag and drop included) with the static site's zip.
 *
 * Models are small (the built-in cube, generated grids) except Imrod, which the responsiveness
 * test loads from ../shared/meshes/models (skipped where that file is absent).
 */
import { copyFileSync, existsSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, relative, sep } from 'node:path';
import { pathToFileURL } from 'node:url';
import type { Page } from 'playwright-core';
import { type PreviewServer, build, preview } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CHROMIUM, launchChromium } from '../../scripts/chromium.mjs';
import { unzipFiles } from '../../scripts/zip.mjs';
import { MESH_DIR, SINGLE_FILE, SITE_ZIP } from '../../viewer/vite.config.js';

const NO_GPU = process.env.CCSUBDIV_NO_GPU === '1';
const ROOT = join(import.meta.dirname, '..', '..');
const CONFIG = join(ROOT, 'viewer', 'vite.config.ts');
const IMROD = join(MESH_DIR, 'models', 'imrod.obj');

/** What the tests read of `window.__ccsubdiv` (viewer/main.ts). */
interface Pane {
  kind: 'fixed' | 'adaptive' | 'shaded';
  x: number;
  width: number;
  triangles: number | null;
  subdivisionMs: number | null;
  tessellationMs: number | null;
}
interface ViewerState {
  model: string;
  loads: number;
  loading: boolean;
  cancelled: number;
  progress: { model: string; stage: string; fraction: number; overall: number } | null;
  settings: { mode: string; wireframe: boolean; cage: boolean; split: boolean; animate: boolean };
  camera: { eye: number[]; target: number[] } | null;
  width: number;
  height: number;
  stats: { mode: string; segments?: number; triangles: number } | null;
  timings: { subdivisionMs: number | null; tessellationMs: number | null };
  panes: Pane[];
  gpuBytes: number;
  plotSamples: number;
  plotPoints: { subdivision: number; tessellation: number };
  frames: number;
  idle: boolean;
  error: string;
}
type Snapshot = ViewerState;

const snapshot = (page: Page): Promise<Snapshot> =>
  page.evaluate(() => {
    const { device: _, ...rest } = (window as unknown as { __ccsubdiv: Snapshot & { device: unknown } }).__ccsubdiv;
    return JSON.parse(JSON.stringify(rest)) as Snapshot;
  });

/** Waits until the viewer is idle and `ready` (an expression over its state `s`) holds. */
async function settled(page: Page, ready = 'true', timeout = 60_000): Promise<Snapshot> {
  await page.waitForFunction(`(() => { const s = window.__ccsubdiv; return !!s && s.idle && (${ready}); })()`, null, {
    timeout,
    polling: 50,
  });
  return snapshot(page);
}

/** The canvas as displayed (the overlays hidden), as RGBA decoded by the page. */
async function canvasPixels(page: Page): Promise<{ px: Uint8Array; width: number; height: number }> {
  const hide = await page.addStyleTag({ content: '#panel, #stats, #alert, #panes, #help { visibility: hidden !important; }' });
  const png = await page.locator('#view').screenshot();
  await hide.evaluate((e) => (e as Element).remove());
  const got = await page.evaluate(async (data) => {
    const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${data}`)).blob());
    const c = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = c.getContext('2d')!;
    g.drawImage(bitmap, 0, 0);
    const px = g.getImageData(0, 0, bitmap.width, bitmap.height).data;
    let s = '';
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode(...px.subarray(i, i + 0x8000));
    return { b64: btoa(s), width: bitmap.width, height: bitmap.height };
  }, png.toString('base64'));
  return { px: new Uint8Array(Buffer.from(got.b64, 'base64')), width: got.width, height: got.height };
}

/** Pixels in columns [x0, x1) matching `test` (r, g, b), and the covered mask (not white). */
function region(
  img: { px: Uint8Array; width: number; height: number },
  x0: number,
  x1: number,
  test: (r: number, g: number, b: number) => boolean,
) {
  let n = 0;
  const covered = new Uint8Array((x1 - x0) * img.height);
  for (let y = 0; y < img.height; y++) {
    for (let x = x0; x < x1; x++) {
      const i = 4 * (y * img.width + x);
      const [r, g, b] = [img.px[i]!, img.px[i + 1]!, img.px[i + 2]!];
      if (test(r, g, b)) n++;
      covered[y * (x1 - x0) + (x - x0)] = Math.min(r, g, b) < 250 ? 1 : 0;
    }
  }
  return { n, covered };
}

function iou(a: Uint8Array, b: Uint8Array): number {
  let inter = 0;
  let union = 0;
  for (let i = 0; i < a.length; i++) {
    inter += a[i]! & b[i]!;
    union += a[i]! | b[i]!;
  }
  return inter / Math.max(1, union);
}

/** An n×n grid of quads in the plane z, side `size`, centred on (cx, cy); `crease`: its boundary edges infinitely sharp. */
function gridObj(n: number, size: number, z: number, first = 1, crease = false): { text: string; vertices: number } {
  const lines: string[] = [];
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) lines.push(`v ${(i / n - 0.5) * size} ${(j / n - 0.5) * size} ${z}`);
  const v = (i: number, j: number) => first + j * (n + 1) + i;
  for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) lines.push(`f ${v(i, j)} ${v(i + 1, j)} ${v(i + 1, j + 1)} ${v(i, j + 1)}`);
  if (crease) {
    // 0-based vertex pairs along the boundary, sharpness 10 each (OpenSubdiv's `t crease`).
    const pairs: number[] = [];
    for (let k = 0; k < n; k++) {
      pairs.push(v(k, 0) - 1, v(k + 1, 0) - 1, v(k, n) - 1, v(k + 1, n) - 1, v(0, k) - 1, v(0, k + 1) - 1, v(n, k) - 1, v(n, k + 1) - 1);
    }
    for (let k = 0; k < pairs.length; k += 2) lines.push(`t crease 2/1/0 ${pairs[k]} ${pairs[k + 1]} 10`);
  }
  return { text: lines.join('\n'), vertices: (n + 1) * (n + 1) };
}

/** Drops a file made in the page (text) on the window, as a user's drag and drop. */
function drop(page: Page, name: string, text: string): Promise<void> {
  return page.evaluate(
    ([t, n]) => {
      const dt = new DataTransfer();
      dt.items.add(new File([t!], n!, { type: 'text/plain' }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    },
    [text, name],
  );
}

/** Elements whose content is wider than their box (scrollWidth > clientWidth), as tag#id.class. */
const overflowing = (page: Page) =>
  page.evaluate(() =>
    [...document.querySelectorAll('*')]
      .filter((e) => e.clientWidth > 0 && e.scrollWidth > e.clientWidth && getComputedStyle(e).display !== 'none')
      .map(
        (e) =>
          `${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''}${e.className ? `.${String(e.className).replace(/ /g, '.')}` : ''} ${e.scrollWidth}>${e.clientWidth}`,
      ),
  );

/** Labels, legends, summaries and buttons of the panel that stick out of it (a cut label). */
const cutLabels = (page: Page) =>
  page.evaluate(() => {
    const panel = document.getElementById('panel')!.getBoundingClientRect();
    return [...document.querySelectorAll('#panel label, #panel legend, #panel summary, #panel button, #panel output, #panel kbd')]
      .filter((e) => e.getClientRects().length > 0)
      .filter((e) => {
        const r = e.getBoundingClientRect();
        return r.left < panel.left - 0.5 || r.right > panel.right + 0.5;
      })
      .map((e) => e.textContent?.trim() ?? '');
  });

/** The creased cube at fixed K = 8, shaded, nothing else on: where every test starts. */
async function cube(page: Page): Promise<Snapshot> {
  const s = await snapshot(page);
  if (s.loading) await page.locator('#cancel').click();
  if (s.model !== 'creased-cube') {
    await page.locator('#model').selectOption('builtin:creased-cube');
    await settled(page, `s.model === 'creased-cube'`, 180_000);
  }
  await page.locator('input[name=mode][value=fixed]').check();
  await page.locator('#segments').fill('8');
  await page.locator('input[name=color][value=shaded]').check();
  for (const id of ['#wireframe', '#cage', '#split', '#animate']) await page.locator(id).setChecked(false);
  return settled(page, `s.model === 'creased-cube' && s.stats && s.stats.mode === 'fixed' && s.stats.segments === 8`);
}

describe.skipIf(NO_GPU)('the viewer as a product', () => {
  let outDir: string;
  let server: PreviewServer;
  let browser: Awaited<ReturnType<typeof launchChromium>>;
  let page: Page;
  let url: string;
  const problems: string[] = [];
  const watch = (p: Page) => {
    p.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    p.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console: ${m.text()}`);
    });
  };

  beforeAll(async () => {
    if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: set CCSUBDIV_NO_GPU=1 to skip the browser tests`);
    outDir = mkdtempSync(join(tmpdir(), 'ccsubdiv-viewer-product-'));
    await build({ configFile: CONFIG, logLevel: 'warn', build: { outDir, emptyOutDir: true } });
    server = await preview({ configFile: CONFIG, logLevel: 'warn', build: { outDir }, preview: { host: '127.0.0.1', port: 0 } });
    url = server.resolvedUrls!.local[0]!;
    browser = await launchChromium({ viewport: { width: 1280, height: 800 } });
    page = browser.page;
    watch(page);
    // Long tasks on the main thread, from the page's start (the responsiveness test reads them).
    await browser.context.addInitScript(() => {
      const w = window as unknown as { __longTasks: { start: number; duration: number }[] };
      w.__longTasks = [];
      new PerformanceObserver((list) => {
        for (const e of list.getEntries()) w.__longTasks.push({ start: e.startTime, duration: e.duration });
      }).observe({ type: 'longtask', buffered: true });
    });
    await page.goto(url);
    await settled(page, 's.loads >= 1');
  }, 120_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    if (outDir) rmSync(outDir, { recursive: true, force: true });
  });

  it.skipIf(!existsSync(IMROD))(
    'Imrod loads in the worker with a progress bar of stages and percentages; no main-thread task over 100 ms',
    async () => {
      const before = await cube(page);
      await page.evaluate(
        (text) => {
          (window as unknown as { __file: File }).__file = new File([text], 'imrod.obj', { type: 'text/plain' });
        },
        readFileSync(IMROD, 'utf8'),
      );
      await page.waitForTimeout(300);
      // What the bar showed, sampled in the page every 25 ms while loading.
      await page.evaluate(() => {
        const w = window as unknown as {
          __longTasks: { start: number; duration: number }[];
          __t0: number;
          __seen: { stage: string; fraction: number; overall: number; text: string; percent: string; value: number; visible: boolean }[];
          __ccsubdiv: Snapshot;
          __file: File;
        };
        w.__t0 = performance.now();
        w.__seen = [];
        const timer = setInterval(() => {
          const p = w.__ccsubdiv.progress;
          if (!p) {
            if (w.__seen.length && !w.__ccsubdiv.loading) clearInterval(timer);
            return;
          }
          w.__seen.push({
            ...p,
            text: document.getElementById('loading-stage')!.textContent ?? '',
            percent: document.getElementById('loading-percent')!.textContent ?? '',
            value: (document.getElementById('loading-bar') as HTMLProgressElement).value,
            visible: !document.getElementById('loading')!.hidden,
          });
        }, 25);
        const dt = new DataTransfer();
        dt.items.add(w.__file);
        document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
      });
      const s = await settled(page, `s.model === 'imrod.obj' && s.loads === ${before.loads + 1}`, 280_000);
      const loadMs = await page.evaluate(() =>
        JSON.stringify((window as unknown as { __ccsubdiv: { loadMs: unknown } }).__ccsubdiv.loadMs),
      );
      console.log(`Imrod load, milliseconds: ${loadMs}`);
      expect(s.error).toBe('');
      expect(s.stats!.triangles).toBeGreaterThan(100_000);
      const r = await page.evaluate(() => {
        const w = window as unknown as { __longTasks: { start: number; duration: number }[]; __t0: number; __seen: unknown[] };
        return { tasks: w.__longTasks.filter((t) => t.start >= w.__t0), seen: w.__seen, now: performance.now() - w.__t0 };
      });
      // Back to the cube before anything can fail (Imrod's frames are slow on SwiftShader).
      await page.locator('#model').selectOption('builtin:creased-cube');
      const longest = Math.max(0, ...r.tasks.map((t) => t.duration));
      const seen = r.seen as {
        stage: string;
        fraction: number;
        overall: number;
        text: string;
        percent: string;
        value: number;
        visible: boolean;
      }[];
      console.log(
        `Imrod: ${(r.now / 1000).toFixed(1)} s to idle, longest main-thread task ${longest.toFixed(0)} ms (${r.tasks.map((t) => `${t.duration.toFixed(0)} ms at ${(t.start / 1000).toFixed(1)} s`).join(', ')}); stages seen: ${[...new Set(seen.map((p) => p.stage))].join(', ')} (SwiftShader)`,
      );
      expect(longest).toBeLessThanOrEqual(100);
      // The stages in order, partway through the long ones, the bar moving forward.
      const stages = [...new Set(seen.map((p) => p.stage))];
      for (const st of ['plan', 'descent', 'upload']) expect(stages).toContain(st);
      expect(stages.indexOf('plan')).toBeLessThan(stages.indexOf('descent'));
      expect(seen.some((p) => p.stage === 'descent' && p.fraction > 0 && p.fraction < 1)).toBe(true);
      for (let i = 1; i < seen.length; i++) expect(seen[i]!.overall).toBeGreaterThanOrEqual(seen[i - 1]!.overall);
      // And on the page: the stage named, its percentage, the bar's value.
      expect(seen.some((p) => p.visible && /imrod\.obj: Compiling the subdivision tables/.test(p.text) && /^\d+ %$/.test(p.percent))).toBe(
        true,
      );
      expect(seen.some((p) => p.value > 0.2 && p.value < 0.9)).toBe(true);
      await settled(page, `s.model === 'creased-cube'`, 180_000);
      expect(await page.locator('#loading').isHidden()).toBe(true);
    },
    480_000,
  );

  it('Cancel stops a load and the model on screen stays; a new load cancels the one running', async () => {
    const big = gridObj(150, 4, 0).text; // 22 500 faces: seconds of planning in the worker
    const before = await cube(page);
    await drop(page, 'big.obj', big);
    await page.waitForFunction(() => {
      const p = (window as unknown as { __ccsubdiv: Snapshot }).__ccsubdiv.progress;
      return p !== null && p.stage !== 'parse';
    });
    expect((await snapshot(page)).loading).toBe(true);
    await page.locator('#cancel').click();
    const cancelled = await settled(page);
    expect(cancelled).toMatchObject({
      loading: false,
      cancelled: before.cancelled + 1,
      model: before.model,
      loads: before.loads,
      error: '',
    });
    expect(cancelled.progress).toBe(null);
    await expect.poll(() => page.locator('#loading').isHidden()).toBe(true);
    await expect.poll(() => page.locator('#status').textContent()).toMatch(/cancelled/i);
    // The worker is gone: nothing arrives later.
    await page.waitForTimeout(1500);
    expect(await snapshot(page)).toMatchObject({ model: before.model, loads: before.loads });
    // A load started while one runs replaces it.
    await drop(page, 'big.obj', big);
    await page.waitForFunction(() => {
      const p = (window as unknown as { __ccsubdiv: Snapshot }).__ccsubdiv.progress;
      return p !== null && p.stage !== 'parse';
    });
    await page.locator('#model').selectOption('builtin:torus');
    const torus = await settled(page, `s.model === 'torus'`);
    expect(torus).toMatchObject({ loads: before.loads + 1, cancelled: before.cancelled + 2, error: '' });
    await page.waitForTimeout(1500);
    expect(await snapshot(page)).toMatchObject({ model: 'torus', loads: before.loads + 1 });
    await page.locator('#model').selectOption('builtin:creased-cube');
    await settled(page, `s.model === 'creased-cube'`);
  }, 120_000);

  it('the split view: fixed K and adaptive side by side, same camera, with wireframes, counts and GPU times, and a shaded pane', async () => {
    await cube(page);
    await page.locator('#split').check();
    const s = await settled(
      page,
      `s.panes.length === 3 && s.panes[1].triangles !== null && s.panes[0].tessellationMs !== null && s.panes[1].tessellationMs !== null`,
    );
    expect(s.panes.map((p) => p.kind)).toEqual(['fixed', 'adaptive', 'shaded']);
    expect(s.panes[0]!.triangles).toBe(2 * 6 * 8 * 8);
    expect(s.panes[1]!.triangles).toBeGreaterThan(0);
    expect(s.panes[1]!.triangles).not.toBe(s.panes[0]!.triangles);
    expect(s.panes[2]!.triangles).toBe(s.panes[1]!.triangles);
    // Three equal panes left to right, right of the panel.
    const [a, b, c] = s.panes as [Pane, Pane, Pane];
    expect([b.x - a.x, c.x - b.x]).toEqual([a.width, a.width]);
    expect([s.width, b.width, c.width]).toEqual([a.width, a.width, a.width]);
    const panelRight = await page.evaluate(() => document.getElementById('panel')!.getBoundingClientRect().right);
    expect(a.x).toBeGreaterThan(panelRight);
    const img = await canvasPixels(page);
    const dark = (r: number, g: number, bl: number) => Math.max(r, g, bl) < 110;
    const panes = s.panes.map((p) => region(img, p.x, p.x + p.width, dark));
    // The same camera: the three silhouettes agree; the wireframes darken the first two.
    expect(iou(panes[1]!.covered, panes[2]!.covered)).toBeGreaterThan(0.97);
    expect(iou(panes[0]!.covered, panes[2]!.covered)).toBeGreaterThan(0.9);
    expect(panes[0]!.n).toBeGreaterThan(2 * panes[2]!.n + 200);
    expect(panes[1]!.n).toBeGreaterThan(2 * panes[2]!.n + 200);
    // Each pane's label: what it is, its triangles, its passes' GPU times.
    const labels = await page.locator('#panes .pane-label').allTextContents();
    expect(labels).toHaveLength(3);
    expect(labels[0]).toMatch(/^Fixed K = 8 768 triangles\s*subdiv .* · tess [\d.]+ (ms|µs)$/);
    expect(labels[1]).toMatch(new RegExp(`^Adaptive 0\\.5 px ${s.panes[1]!.triangles!.toLocaleString('en-US')} triangles`));
    expect(labels[1]).toMatch(/tess [\d.]+ (ms|µs)$/);
    expect(labels[2]).toMatch(/^Shaded \(adaptive\)/);
    console.log(
      `split view: fixed K=8 ${a.triangles} triangles, adaptive 0.5 px ${b.triangles}; dark pixels ${panes.map((p) => p.n).join(' / ')}`,
    );
    await page.locator('#split').uncheck();
    const back = await settled(page, `!s.settings.split`);
    expect(back.panes).toEqual([]);
    await expect.poll(() => page.locator('#panes .pane-label').count()).toBe(0);
  }, 90_000);

  it('the cage: every control edge over the surface, creases coloured by sharpness, hidden where the surface is in front', async () => {
    await cube(page);
    const red = (r: number, g: number, b: number) => r > 170 && g < 90 && b < 90;
    const navy = (r: number, g: number, b: number) => b > 60 && b - r > 25 && r < 90 && g < 110;
    // A big plane in front (z = 1) and a small creased one behind it (z = −1), seen from +z.
    const front = gridObj(4, 4, 1);
    const hidden = gridObj(2, 1, -1, front.vertices + 1, true);
    // Crease indices are 0-based within the file: the second grid's vertices follow the first's.
    await drop(page, 'behind.obj', `${front.text}\n${hidden.text}`);
    await settled(page, `s.model === 'behind.obj'`);
    await page.locator('#cage').check();
    await settled(page, `s.settings.cage`);
    let img = await canvasPixels(page);
    const behind = { red: region(img, 0, img.width, red).n, navy: region(img, 0, img.width, navy).n };
    const inFront = gridObj(2, 1, 2, front.vertices + 1, true);
    await drop(page, 'before.obj', `${front.text}\n${inFront.text}`);
    await settled(page, `s.model === 'before.obj'`);
    img = await canvasPixels(page);
    const before = { red: region(img, 0, img.width, red).n, navy: region(img, 0, img.width, navy).n };
    await page.locator('#cage').uncheck();
    await settled(page, `!s.settings.cage`);
    img = await canvasPixels(page);
    const off = { red: region(img, 0, img.width, red).n, navy: region(img, 0, img.width, navy).n };
    console.log(
      `cage pixels (red creases / navy edges): behind ${behind.red}/${behind.navy}, in front ${before.red}/${before.navy}, off ${off.red}/${off.navy}`,
    );
    expect(behind.navy).toBeGreaterThan(300); // the front plane's edges
    expect(behind.red).toBeLessThan(10); // the creases behind it: depth-tested away
    expect(before.red).toBeGreaterThan(100);
    expect(off.red + off.navy).toBeLessThan(10);
    await page.locator('#model').selectOption('builtin:creased-cube');
    await settled(page, `s.model === 'creased-cube'`);
  }, 90_000);

  it('the panel fits at 1024×768 and 1280×800 (no element wider than its box, no label cut) and folds on a narrow screen', async () => {
    await cube(page);
    for (const [w, h] of [
      [1024, 768],
      [1280, 800],
    ] as const) {
      await page.setViewportSize({ width: w, height: h });
      await settled(page, `s.width === ${w}`);
      // Everything unfolded: the maps section and the help overlay, as well as the split view's labels.
      await page.locator('#maps summary').click();
      await page.locator('#split').check();
      await settled(page, `s.panes.length === 3 && s.panes[1].triangles !== null`);
      await page.waitForTimeout(300);
      await page.keyboard.press('?');
      expect(await page.locator('#help').isVisible()).toBe(true);
      expect(await overflowing(page), `${w}×${h}`).toEqual([]);
      expect(await cutLabels(page), `${w}×${h}`).toEqual([]);
      const boxes = await page.evaluate(() =>
        ['panel', 'stats', 'help'].map((id) => {
          const r = document.getElementById(id)!.getBoundingClientRect();
          return { id, left: r.left, right: r.right, top: r.top, bottom: r.bottom };
        }),
      );
      for (const b of boxes) {
        expect(b.left, `${b.id} at ${w}×${h}`).toBeGreaterThanOrEqual(0);
        expect(b.right, `${b.id} at ${w}×${h}`).toBeLessThanOrEqual(w);
      }
      await page.keyboard.press('Escape');
      await page.locator('#split').uncheck();
      await page.locator('#maps summary').click();
      await settled(page, `!s.settings.split`);
    }
    const narrow = await browser.context.newPage();
    watch(narrow);
    try {
      await narrow.setViewportSize({ width: 400, height: 700 });
      await narrow.goto(url);
      await settled(narrow, 's.loads >= 1');
      expect(await narrow.locator('#panel-details').evaluate((d) => (d as HTMLDetailsElement).open)).toBe(false);
      expect(await overflowing(narrow)).toEqual([]);
      await narrow.locator('#panel-details > summary').click();
      expect(await overflowing(narrow)).toEqual([]);
      expect(await cutLabels(narrow)).toEqual([]);
    } finally {
      await narrow.close();
    }
  }, 120_000);

  it('keyboard shortcuts: w wireframe, a adaptive/fixed, c cage, s split, f frame, ? help', async () => {
    await cube(page);
    await page.locator('#reset').click();
    const framed = await settled(page);
    await page.locator('#view').focus();
    const key = async (k: string, ready: string) => {
      await page.keyboard.press(k);
      return settled(page, ready);
    };
    expect((await key('w', 's.settings.wireframe')).settings.wireframe).toBe(true);
    expect((await key('w', '!s.settings.wireframe')).settings.wireframe).toBe(false);
    expect((await key('a', `s.stats && s.stats.mode === 'adaptive'`)).settings.mode).toBe('adaptive');
    expect((await key('a', `s.stats && s.stats.mode === 'fixed'`)).settings.mode).toBe('fixed');
    expect((await key('c', 's.settings.cage')).settings.cage).toBe(true);
    await key('c', '!s.settings.cage');
    expect((await key('s', 's.settings.split && s.panes.length === 3')).settings.split).toBe(true);
    await key('s', '!s.settings.split');
    // Orbit away, then f frames the model again: the first view's camera.
    await page.mouse.move(900, 300);
    await page.mouse.down();
    await page.mouse.move(990, 350, { steps: 4 });
    await page.mouse.up();
    const moved = await settled(page);
    expect(moved.camera!.eye).not.toEqual(framed.camera!.eye);
    const refr = await key('f', 'true');
    for (let i = 0; i < 3; i++) expect(refr.camera!.eye[i]).toBeCloseTo(framed.camera!.eye[i]!, 6);
    // ? opens the help (a dialog naming the keys), Escape closes it; typing in a field is not a shortcut.
    await page.keyboard.press('?');
    const help = page.getByRole('dialog', { name: 'Keyboard shortcuts' });
    expect(await help.isVisible()).toBe(true);
    expect(await help.textContent()).toMatch(/w.*wireframe.*a.*adaptive.*c.*cage.*s.*split.*f.*frame/s);
    await page.keyboard.press('Escape');
    expect(await help.isHidden()).toBe(true);
    await page.locator('#model').focus();
    await page.keyboard.press('w');
    expect((await snapshot(page)).settings.wireframe).toBe(false);
  }, 90_000);

  it('the stats: a rolling plot of the GPU pass times, triangles per ms, GPU memory held', async () => {
    const s0 = await cube(page);
    await page.locator('#animate').check();
    await page.waitForFunction(
      (f) => {
        const s = (window as unknown as { __ccsubdiv: Snapshot }).__ccsubdiv;
        return s.frames >= f + 8 && s.plotPoints.subdivision >= 3 && s.plotPoints.tessellation >= 3;
      },
      s0.frames,
      { timeout: 60_000 },
    );
    await page.waitForTimeout(300);
    const s = await snapshot(page);
    const rate = await page.locator('#stat-rate').textContent();
    expect(rate).toMatch(/^[\d,]+$/);
    expect(Number(rate!.replace(/,/g, ''))).toBeGreaterThan(0);
    const memory = await page.locator('#stat-memory').textContent();
    expect(memory).toMatch(/^[\d.]+ MiB$/);
    // At least the frame's multisampled colour and depth targets (4 samples, 4 bytes each).
    expect(s.gpuBytes).toBeGreaterThan(2 * 4 * 4 * 1280 * 800);
    expect(Number(memory!.split(' ')[0])).toBeCloseTo(s.gpuBytes / 2 ** 20, 0);
    expect(await page.locator('#plot-scale').textContent()).toMatch(/^top [\d.]+ (ms|µs)$/);
    // The plot has both passes' lines on its grey ground, each in its lane: orange subdivision
    // above, blue tessellation below (so neither hides the other), and no colour in the other's lane.
    const colours = await page.locator('#plot').evaluate((c) => {
      const canvas = c as HTMLCanvasElement;
      const px = canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height).data;
      const lanes = [
        { orange: 0, blue: 0 },
        { orange: 0, blue: 0 },
      ];
      for (let i = 0; i < px.length; i += 4) {
        const lane = lanes[Math.floor(i / 4 / canvas.width) < canvas.height / 2 ? 0 : 1]!;
        if (px[i]! > 180 && px[i + 2]! < 80) lane.orange++;
        if (px[i + 2]! > 180 && px[i]! < 80) lane.blue++;
      }
      return lanes;
    });
    expect(colours[0]!.orange).toBeGreaterThan(5);
    expect(colours[1]!.blue).toBeGreaterThan(5);
    expect(colours[0]!.blue).toBe(0);
    expect(colours[1]!.orange).toBe(0);
    await page.locator('#animate').uncheck();
    await settled(page, '!s.settings.animate');
    console.log(`stats: ${rate} triangles per ms, ${memory} held, ${s.plotSamples} samples in the plot (SwiftShader)`);
  }, 90_000);

  it('the single-file build works opened from disk (file://), drag and drop included; the zip holds the static site', async () => {
    const html = readFileSync(join(outDir, SINGLE_FILE), 'utf8');
    expect(html).not.toMatch(/(src|href)="\.?\/?assets\//);
    expect(html).toMatch(/<script type="module">/);
    expect(html).toMatch(/<style>/);
    // Alone in a folder: nothing else to fetch.
    const alone = mkdtempSync(join(tmpdir(), 'ccsubdiv-single-'));
    copyFileSync(join(outDir, SINGLE_FILE), join(alone, SINGLE_FILE));
    const p = await browser.context.newPage();
    watch(p);
    try {
      await p.goto(pathToFileURL(join(alone, SINGLE_FILE)).href);
      const s = await settled(p, 's.loads >= 1');
      expect(s.error).toBe('');
      expect(s.stats).toMatchObject({ mode: 'fixed', triangles: 2 * 6 * 64 });
      const img = await canvasPixels(p);
      expect(region(img, 0, img.width, (r, g, b) => Math.min(r, g, b) < 250).n).toBeGreaterThan(0.05 * img.width * img.height);
      // A dropped OBJ goes through the worker from file:// too.
      await drop(p, 'grid.obj', gridObj(2, 2, 0).text);
      const grid = await settled(p, `s.model === 'grid.obj'`);
      expect(grid.error).toBe('');
      expect(grid.stats!.triangles).toBe(2 * 4 * 64);
    } finally {
      await p.close();
      rmSync(alone, { recursive: true, force: true });
    }
    // The zip: every file of the build, byte for byte, under ccsubdiv-viewer/.
    const entries = await unzipFiles(readFileSync(join(outDir, SITE_ZIP)));
    const files = (readdirSync(outDir, { recursive: true }) as string[])
      .filter((f) => statSync(join(outDir, f)).isFile() && f !== SITE_ZIP)
      .map((f) => relative(outDir, join(outDir, f)).split(sep).join('/'))
      .sort();
    expect(entries.map((e) => e.name)).toEqual(files.map((f) => `ccsubdiv-viewer/${f}`));
    expect(files).toEqual(expect.arrayContaining(['index.html', SINGLE_FILE]));
    for (const e of entries)
      expect(Buffer.from(e.data).equals(readFileSync(join(outDir, e.name.slice('ccsubdiv-viewer/'.length))))).toBe(true);
  }, 90_000);

  it('logged no page errors', () => {
    expect(problems).toEqual([]);
  });
});
