import { defineConfig } from 'vitest/config';
// WGSL → src/gpu/shaders/generated.ts (see the script): before any test imports it, and again
// when a shader changes in watch mode.
import { SHADER_DIR, generateWgsl } from './scripts/wgsl.mjs';

generateWgsl();

export default defineConfig({
  plugins: [
    {
      name: 'ccsubdiv-wgsl',
      configureServer(server) {
        server.watcher.add(`${SHADER_DIR}/*.wgsl`);
        server.watcher.on('all', (_event, file) => {
          if (file.endsWith('.wgsl')) generateWgsl();
        });
      },
    },
  ],
  test: {
    include: ['test/**/*.test.ts'],
    // CI machines are small and shared: unit tests get a minute, the conformance tests set their own.
    testTimeout: 60_000,
  },
});
