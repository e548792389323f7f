/**
 * Debian's Chromium for the viewer's browser tests and screenshots (playwright-core drives it;
 * no browser is ever downloaded). WebGPU runs on SwiftShader, the Vulkan driver the package ships.
 */
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

export const CHROMIUM = '/usr/bin/chromium';

/**
 * WebGPU on SwiftShader, nothing phoning home; the last three let the compositor share the WebGPU
 * canvas's swap-chain image (without them headless Chromium creates no swap-chain texture on
 * SwiftShader — "Could not find SharedImageBackingFactory … WebgpuSwapChainTexture" — and loses
 * the device at the first frame).
 */
export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--enable-unsafe-webgpu',
  '--enable-unsafe-swiftshader',
  '--use-webgpu-adapter=swiftshader',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
  '--use-angle=swiftshader',
  '--enable-features=Vulkan',
  '--use-vulkan=swiftshader',
];

/**
 * Headless Chromium with a fresh profile in a temporary directory (Playwright takes it as
 * launchPersistentContext's first argument; it refuses `--user-data-dir` in args). `close()`
 * closes the browser and removes the profile.
 */
export async function launchChromium(options = {}) {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: install Debian's chromium package (make apt-deps does)`);
  const profile = mkdtempSync(join(tmpdir(), 'ccsubdiv-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    deviceScaleFactor: 1,
    ...options,
  });
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, page: context.pages()[0] ?? (await context.newPage()), close };
}
