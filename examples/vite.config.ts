/**
 * The examples' Vite config: one static build (examples/dist/) of the three pages,
 * webgpu/, three/ and babylon/. `ccsubdiv` is the library's public API (src/index.ts), as an
 * installed package would give it.
 */
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';
// WGSL → src/gpu/shaders/generated.ts before anything imports it.
import { generateWgsl } from '../scripts/wgsl.mjs';

const here = dirname(fileURLToPath(import.meta.url));
generateWgsl();

export const EXAMPLES = ['webgpu', 'three', 'babylon'] as const;

export default defineConfig({
  root: here,
  base: './',
  resolve: { alias: { ccsubdiv: resolve(here, '..', 'src', 'index.ts') } },
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 4096,
    rollupOptions: { input: Object.fromEntries(EXAMPLES.map((e) => [e, resolve(here, e, 'index.html')])) },
  },
});
