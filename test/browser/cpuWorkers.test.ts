/**
 * The fast CPU tessellator on Web Workers (CpuWorkers, src/cpu/webWorkers.ts) in Debian's
 * Chromium (playwright-core; no GPU needed): a page built with Vite, served cross-origin
 * isolated (COOP + COEP, so SharedArrayBuffer exists), tessellates the creased cube uniform,
 * adaptive and after a new cage on 3 workers with the default worker factory, and on its own
 * thread: the same bytes. Served without the isolation headers, the same page runs on one
 * thread (no shared memory) and still gives the same bytes.
 */
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { type InlineConfig, type PreviewServer, build, preview } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { CHROMIUM, launchChromium } from '../../scripts/chromium.mjs';
import { generateWgsl } from '../../scripts/wgsl.mjs';
import type { PageResult } from './cpu-workers/main.js';

const ROOT = join(import.meta.dirname, '..', '..');
const PAGE = join(import.meta.dirname, 'cpu-workers');

describe('CPU tessellation on Web Workers in Chromium', () => {
  let outDir: string;
  let server: PreviewServer;
  let browser: Awaited<ReturnType<typeof launchChromium>>;
  let url: string;

  beforeAll(async () => {
    if (!existsSync(CHROMIUM))
      throw new Error(`${CHROMIUM} is missing: the browser tests use Debian's chromium package (make apt-deps installs it)`);
    generateWgsl();
    outDir = mkdtempSync(join(tmpdir(), 'ccsubdiv-cpu-workers-'));
    const config: InlineConfig = {
      configFile: false,
      root: PAGE,
      base: './',
      logLevel: 'warn',
      resolve: { alias: { ccsubdiv: resolve(ROOT, 'src', 'index.ts') } },
      worker: { format: 'es' },
      build: { outDir, emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 4096 },
      plugins: [
        {
          name: 'isolation-headers',
          // Cross-origin isolated unless the query asks for a plain page.
          configurePreviewServer(s) {
            s.middlewares.use((req, res, next) => {
              if (!req.url?.includes('plain')) {
                res.setHeader('Cross-Origin-Opener-Policy', 'same-origin');
                res.setHeader('Cross-Origin-Embedder-Policy', 'require-corp');
              }
              next();
            });
          },
        },
      ],
    };
    await build(config);
    server = await preview({ ...config, preview: { host: '127.0.0.1', port: 0, strictPort: false } });
    url = server.resolvedUrls!.local[0]!;
    browser = await launchChromium();
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    if (outDir) rmSync(outDir, { recursive: true, force: true });
  });

  async function runPage(query: string): Promise<PageResult> {
    const page = await browser.context.newPage();
    const problems: string[] = [];
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    try {
      await page.goto(`${url}${query}`);
      await page.waitForFunction('window.__cpuWorkers?.done === true', null, { timeout: 120_000, polling: 100 });
      const r = (await page.evaluate('window.__cpuWorkers')) as PageResult;
      expect(r.error ?? '').toBe('');
      expect(problems).toEqual([]);
      return r;
    } finally {
      await page.close();
    }
  }

  it('isolated page: 3 workers write the bytes one thread writes', async () => {
    const r = await runPage('?isolated');
    expect(r.isolated).toBe(true);
    expect(r.threads).toBe(3);
    expect(r.outputs.map((o) => o[0])).toEqual(['uniform K = 8', 'adaptive 0.5 px', 'moved cage, K = 5']);
    for (const [what, workers, single, threads] of r.outputs) {
      expect(threads, what).toBe(3);
      expect(workers, what).toBe(single);
    }
  }, 150_000);

  it('page without isolation headers: one thread, the same bytes', async () => {
    const r = await runPage('?plain');
    expect(r.isolated).toBe(false);
    expect(r.threads).toBe(1);
    for (const [what, workers, single, threads] of r.outputs) {
      expect(threads, what).toBe(1);
      expect(workers, what).toBe(single);
    }
  }, 150_000);
});
