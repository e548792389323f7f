#!/usr/bin/env node
/**
 * The README's viewer screenshots, docs/img/viewer-*.png: the viewer on Vite's dev server (so
 * the shared models are in the picker), in Debian's Chromium with WebGPU on SwiftShader.
 * Not run by the tests: `node scripts/viewer-screenshots.mjs`.
 */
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
const browser = await launchChromium({ viewport: { width: 1100, height: 700 } });
const { page } = browser;
page.on('console', (m) => m.type() === 'error' && console.error('page:', m.text()));

/** Waits until the viewer is idle and `ready` (an expression over its state `s`) holds. */
const settled = (ready = 'true') =>
  page.waitForFunction(`(() => { const s = window.__ccsubdiv; return !!s && s.idle && (${ready}); })()`, null, {
    timeout: 120_000,
    polling: 100,
  });
const statuses = new Set();
const watchStatus = setInterval(async () => {
  const t = await page
    .locator('#status')
    .textContent()
    .catch(() => '');
  if (t) statuses.add(t);
}, 50);

async function shot(file, { model, mode = 'fixed', color = 'shaded', wireframe = false, creases = false, drag }) {
  if ((await page.locator('#model').inputValue()) !== model) {
    await page.locator('#model').selectOption(model);
    await settled(`s.loads > 0 && document.getElementById('model').value === ${JSON.stringify(model)}`);
  }
  await page.locator(`input[name=mode][value=${mode}]`).check();
  await page.locator(`input[name=color][value=${color}]`).check();
  await page.locator('#wireframe').setChecked(wireframe);
  await page.locator('#creases').setChecked(creases);
  await page.locator('#reset').click();
  if (drag) {
    await page.mouse.move(800, 200);
    await page.mouse.down();
    await page.mouse.move(800 + drag[0], 200 + drag[1], { steps: 5 });
    await page.mouse.up();
  }
  await settled(`s.stats && s.stats.mode === '${mode}'`);
  await page.waitForTimeout(600); // the overlay's next update (4 a second)
  const path = join(root, 'docs', 'img', file);
  await page.screenshot({ path });
  const s = await page.evaluate(() => JSON.stringify(window.__ccsubdiv.stats));
  console.log(`${path}: ${s}`);
}

await page.goto(server.resolvedUrls.local[0]);
await settled('s.loads >= 1');
await shot('viewer-bigguy.png', { model: 'mesh:models/bigguy.obj', color: 'regions', wireframe: true });
await shot('viewer-adaptive.png', { model: 'mesh:models/bigguy.obj', mode: 'adaptive', wireframe: true, drag: [120, 30] });
await shot('viewer-creases.png', { model: 'builtin:creased-cube', color: 'regions', creases: true, wireframe: true, drag: [-110, 90] });
clearInterval(watchStatus);
console.log(`progress texts seen: ${[...statuses].join(' | ')}`);
await browser.close();
await server.close();
