#!/usr/bin/env node
/**
 * How the viewer behaves while a big model loads: the static build (Vite) served locally, in
 * Debian's Chromium with WebGPU on SwiftShader, each model dropped on the window as a
 * user would. Prints, per model, the longest main-thread task seen while it loads
 * (PerformanceObserver 'longtask', tasks over 50 ms; 0 = none), the longest gap between
 * animation frames, and the time from choosing the file to the first frame of the model drawn.
 * Not run by the tests: `node scripts/viewer-responsiveness.mjs [model.obj ...]` (default Big
 * Guy and Imrod from ../shared/meshes/models). SwiftShader is CPU emulation: the GPU side is slow.
 */
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build, preview } from 'vite';
import { launchChromium } from './chromium.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const models = process.argv.slice(2);
if (models.length === 0) for (const m of ['bigguy', 'imrod']) models.push(join(root, '..', 'shared', 'meshes', 'models', `${m}.obj`));
const config = join(root, 'viewer', 'vite.config.ts');
const outDir = mkdtempSync(join(tmpdir(), 'ccsubdiv-viewer-timing-'));
await build({ configFile: config, logLevel: 'warn', build: { outDir, emptyOutDir: true } });
const server = await preview({ configFile: config, logLevel: 'warn', build: { outDir }, preview: { host: '127.0.0.1', port: 0 } });
const browser = await launchChromium({ viewport: { width: 1280, height: 800 } });
const { page } = browser;
await page.addInitScript(() => {
  const w = /** @type {any} */ (window);
  w.__longtasks = [];
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) w.__longtasks.push({ start: e.startTime, duration: e.duration });
  }).observe({ type: 'longtask', buffered: true });
  // The longest gap between animation frames since `__gap.since`.
  w.__gap = { last: 0, max: 0 };
  const frame = (/** @type {number} */ t) => {
    if (w.__gap.last) w.__gap.max = Math.max(w.__gap.max, t - w.__gap.last);
    w.__gap.last = t;
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
});
await page.goto(server.resolvedUrls.local[0]);
const idle = (ready) =>
  page.waitForFunction(`(() => { const s = window.__ccsubdiv; return !!s && s.idle && (${ready}); })()`, null, {
    timeout: 300_000,
    polling: 'raf',
  });
await idle('s.loads >= 1');
await page.waitForTimeout(1000);
const rows = [];
for (const file of models) {
  const name = basename(file);
  // The file is made in the page first, then dropped on the window (as a user would; handing
  // it over through the file input would time Playwright's transfer too).
  await page.evaluate(
    ([text, n]) => {
      /** @type {any} */ (window).__file = new File([text], n, { type: 'text/plain' });
    },
    [readFileSync(file, 'utf8'), name],
  );
  await page.waitForTimeout(500);
  const before = await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    w.__longtasks.length = 0;
    w.__gap.max = 0;
    w.__t0 = performance.now();
    const dt = new DataTransfer();
    dt.items.add(w.__file);
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    return w.__ccsubdiv.loads;
  });
  await idle(`s.loads > ${before} && s.model === ${JSON.stringify(name)} && s.frames > 0`);
  const r = await page.evaluate(() => {
    const w = /** @type {any} */ (window);
    const tasks = w.__longtasks.filter((/** @type {any} */ t) => t.start >= w.__t0);
    return {
      firstFrameMs: performance.now() - w.__t0,
      longestTaskMs: Math.max(0, ...tasks.map((/** @type {any} */ t) => t.duration)),
      longTasks: tasks.length,
      longestFrameGapMs: w.__gap.max,
      error: w.__ccsubdiv.error,
      // The viewer's own breakdown, where it has one (the worker's stages, the main thread's steps).
      loadMs: w.__ccsubdiv.loadMs ?? null,
    };
  });
  rows.push({ model: name, ...r });
}
console.log('| model | longest main-thread task | long tasks (> 50 ms) | longest frame gap | time to first frame |');
console.log('| --- | ---: | ---: | ---: | ---: |');
for (const r of rows) {
  console.log(
    `| ${r.model} | ${r.longestTaskMs.toFixed(0)} ms | ${r.longTasks} | ${r.longestFrameGapMs.toFixed(0)} ms | ${(r.firstFrameMs / 1000).toFixed(2)} s |${r.error ? ` error: ${r.error}` : ''}`,
  );
}
for (const r of rows)
  if (r.loadMs) console.log(`${r.model}: ${JSON.stringify(r.loadMs, (_k, v) => (typeof v === 'number' ? Math.round(v) : v))}`);
await browser.close();
await server.close();
rmSync(outDir, { recursive: true, force: true });
