#!/usr/bin/env node
/**
 * Serves the viewer with Vite's dev server — the built-in cages plus ../shared/meshes — and
 * prints its URL; Ctrl-C stops it. `npm run viewer`, `make viewer`, `make demo`.
 * HOST and PORT (default 127.0.0.1:5173, the next free port when taken) choose where.
 */
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createServer } from 'vite';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const server = await createServer({
  configFile: join(root, 'viewer', 'vite.config.ts'),
  logLevel: 'warn',
  server: { host: process.env.HOST ?? '127.0.0.1', port: Number(process.env.PORT ?? 5173) },
});
await server.listen();
console.log(
  `\nccsubdiv viewer: ${server.resolvedUrls.local[0] ?? server.resolvedUrls.network[0]}  (WebGPU: Chrome/Edge 113+, Safari 26+, Firefox 141+ on Windows; Ctrl-C stops the server)\n`,
);
