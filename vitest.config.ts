import { availableParallelism } from 'node:os';
import { defineConfig } from 'vitest/config';
// WGSL → src/gpu/shaders/generated.ts (see the script): before any test imports it, and again
// when a shader or the layout (src/gpu/layout.ts and its leaves) changes in watch mode.
import { LAYOUT_MODULES, SHADER_DIR, generateWgsl } from './scripts/wgsl.mjs';

generateWgsl();

export default defineConfig({
  plugins: [
    {
      name: 'ccsubdiv-wgsl',
      configureServer(server) {
        server.watcher.add([`${SHADER_DIR}/*.wgsl`, ...LAYOUT_MODULES]);
        server.watcher.on('all', (_event, file) => {
          if (file.endsWith('.wgsl') || LAYOUT_MODULES.includes(file)) generateWgsl();
        });
      },
    },
  ],
  test: {
    include: ['test/**/*.test.ts'],
    // CI machines are small and shared: unit tests get a minute, the conformance tests set their own.
    testTimeout: 60_000,
    // One test file per core. Vitest's default in `run` is one fewer than the cores, which on a
    // 2-core CI machine is a single worker: the files ran one after another, the second core
    // idle (1,971 s wall for 1,938 s of tests). Most files are single-threaded CPU work. Tests
    // slow enough to matter beside another file set their own timeouts.
    maxWorkers: availableParallelism(),
  },
});
