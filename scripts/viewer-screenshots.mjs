#!/usr/bin/env node
/**
 * The README's and docs' viewer screenshots, docs/img/viewer-*.png: the viewer on Vite's dev
 * server (so the shared models are in the picker), in Debian's Chromium at 1280×800 with WebGPU
 * on SwiftShader: every colour mode (shaded, regions, factor heat map, normals, UV
 * checkerboard, texture), the split view (fixed K | adaptive | shaded, the article's header
 * picture), the cage with its creases, and the progress bar while Imrod loads.
 * Not run by the tests: `node scripts/viewer-screenshots.mjs`.
 */
import { existsSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createServer } from 'vite';
import { launchChromium } from './chromium.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const server = await createServer({
  configFile: join(root, 'viewer', 'vite.config.ts'),
  logLevel: 'warn',
  server: { host: '127.0.0.1', port: 0 },
});
await server.listen();
const browser = await launchChromium({ viewport: { width: 1280, height: 800 } });
const { page } = browser;
page.on('console', (m) => m.type() === 'error' && console.error('page:', m.text()));

/** Waits until the viewer is idle and `ready` (an expression over its state `s`) holds. */
const settled = (ready = 'true') =>
  page.waitForFunction(`(() => { const s = window.__ccsubdiv; return !!s && s.idle && (${ready}); })()`, null, {
    timeout: 300_000,
    polling: 100,
  });

async function shot(file, { model, mode = 'fixed', color = 'shaded', wireframe = false, cage = false, split = false, drag }) {
  process.stdout.write(`${file}…\n`);
  if ((await page.locator('#model').inputValue()) !== model) {
    await page.locator('#model').selectOption(model);
    await settled(`s.loads > 0 && document.getElementById('model').value === ${JSON.stringify(model)}`);
  }
  await page.locator(`input[name=mode][value=${mode}]`).check();
  await page.locator(`input[name=color][value=${color}]`).check();
  await page.locator('#wireframe').setChecked(wireframe);
  await page.locator('#cage').setChecked(cage);
  await page.locator('#split').setChecked(split);
  await page.locator('#reset').click();
  if (drag) {
    await page.mouse.move(1000, 300);
    await page.mouse.down();
    await page.mouse.move(1000 + drag[0], 300 + drag[1], { steps: 5 });
    await page.mouse.up();
  }
  await settled(split ? `s.panes.length === 3 && s.panes[1].triangles !== null` : `s.stats && s.stats.mode === '${mode}'`);
  await page.waitForTimeout(800); // the overlay's next update (4 a second)
  const path = join(root, 'docs', 'img', file);
  await page.screenshot({ path });
  const s = await page.evaluate((panes) => JSON.stringify(panes ? window.__ccsubdiv.panes : window.__ccsubdiv.stats), split);
  console.log(`${path}: ${s}`);
}

await page.goto(server.resolvedUrls.local[0]);
await settled('s.loads >= 1');
const bigguy = 'mesh:models/bigguy.obj';
await shot('viewer-bigguy.png', { model: bigguy, color: 'regions', wireframe: true });
await shot('viewer-shaded.png', { model: bigguy, drag: [-140, 20] });
await shot('viewer-adaptive.png', { model: bigguy, mode: 'adaptive', wireframe: true, drag: [120, 30] });
await shot('viewer-factors.png', { model: bigguy, mode: 'adaptive', color: 'factors', drag: [120, 30] });
await shot('viewer-normals.png', { model: bigguy, color: 'normals', drag: [-140, 20] });
await shot('viewer-uv.png', { model: bigguy, color: 'uv', drag: [-140, 20] });
// A texture: a picture drawn in the page, dropped on the window as an image file.
await page.evaluate(async () => {
  const c = new OffscreenCanvas(512, 512);
  const g = c.getContext('2d');
  const grad = g.createLinearGradient(0, 0, 512, 512);
  grad.addColorStop(0, '#1a5fd6');
  grad.addColorStop(0.5, '#f2c14e');
  grad.addColorStop(1, '#d9451a');
  g.fillStyle = grad;
  g.fillRect(0, 0, 512, 512);
  g.strokeStyle = 'rgb(255 255 255 / 0.6)';
  g.lineWidth = 6;
  for (let i = 32; i < 512; i += 64) {
    g.beginPath();
    g.arc(256, 256, i, 0, 2 * Math.PI);
    g.stroke();
  }
  const file = new File([await c.convertToBlob({ type: 'image/png' })], 'rings.png', { type: 'image/png' });
  const dt = new DataTransfer();
  dt.items.add(file);
  document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
});
await settled('s.texture !== null');
await shot('viewer-texture.png', { model: bigguy, color: 'texture', drag: [-140, 20] });
await shot('viewer-split.png', { model: bigguy, split: true, drag: [90, 0] });
await shot('viewer-creases.png', { model: 'builtin:creased-cube', color: 'regions', cage: true, wireframe: true, drag: [-110, 90] });

// The progress bar while Imrod loads (in the worker: the page keeps drawing), then Cancel.
const imrod = join(root, '..', 'shared', 'meshes', 'models', 'imrod.obj');
if (existsSync(imrod)) {
  await page.evaluate(
    (text) => {
      const dt = new DataTransfer();
      dt.items.add(new File([text], 'imrod.obj', { type: 'text/plain' }));
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    },
    readFileSync(imrod, 'utf8'),
  );
  await page.waitForFunction(() => window.__ccsubdiv.progress?.stage === 'descent' && window.__ccsubdiv.progress.fraction > 0.3, null, {
    timeout: 300_000,
  });
  await page.waitForTimeout(200);
  await page.screenshot({ path: join(root, 'docs', 'img', 'viewer-loading.png') });
  console.log(
    `${join(root, 'docs', 'img', 'viewer-loading.png')}: ${await page.evaluate(() => JSON.stringify(window.__ccsubdiv.progress))}`,
  );
  await page.locator('#cancel').click();
}
await browser.close();
await server.close();
