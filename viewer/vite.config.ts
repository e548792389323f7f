/**
 * The viewer's Vite config: `npm run viewer` (dev server), `npm run build:viewer` (static build
 * in viewer/dist/, relative paths: it works from any static server). `ccsubdiv` is the library's
 * public API (src/index.ts). The dev server also serves ../shared/meshes read-only at /meshes/
 * with a listing at /meshes/index.json; the static build has just the built-in cages.
 */
import { createReadStream, existsSync, readdirSync, statSync } from 'node:fs';
import { dirname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { type Plugin, defineConfig } from 'vite';
// WGSL → src/gpu/shaders/generated.ts before anything imports it.
import { generateWgsl } from '../scripts/wgsl.mjs';

const here = dirname(fileURLToPath(import.meta.url));
export const MESH_DIR = resolve(here, '..', '..', 'shared', 'meshes');

generateWgsl();

/** Every .obj under `dir`, as sorted '/'-separated relative paths. */
export function listMeshes(dir: string): string[] {
  if (!existsSync(dir)) return [];
  return (readdirSync(dir, { recursive: true }) as string[])
    .filter((f) => f.endsWith('.obj') && statSync(join(dir, f)).isFile())
    .map((f) => f.split(sep).join('/'))
    .sort();
}

/** GET /meshes/index.json → { meshes: [...] }; GET /meshes/<path>.obj → the file; nothing outside `dir`, nothing written. */
function sharedMeshes(dir: string): Plugin {
  return {
    name: 'ccsubdiv-shared-meshes',
    apply: 'serve',
    configureServer(server) {
      server.middlewares.use('/meshes', (req, res, next) => {
        if (req.method !== 'GET' && req.method !== 'HEAD') return next();
        let path: string;
        try {
          path = decodeURIComponent((req.url ?? '/').split('?')[0]!);
        } catch {
          path = '';
        }
        if (path === '/index.json') {
          res.setHeader('Content-Type', 'application/json');
          res.end(JSON.stringify({ meshes: listMeshes(dir) }));
          return;
        }
        const file = resolve(dir, `.${path}`);
        if (!file.startsWith(dir + sep) || !file.endsWith('.obj') || !existsSync(file) || !statSync(file).isFile()) {
          res.statusCode = 404;
          res.end('not found');
          return;
        }
        res.setHeader('Content-Type', 'text/plain; charset=utf-8');
        createReadStream(file).pipe(res);
      });
    },
  };
}

/** The static build's listing: no shared meshes (so the page asks and finds just the built-ins, without a 404). */
const emptyListing: Plugin = {
  name: 'ccsubdiv-empty-mesh-listing',
  apply: 'build',
  generateBundle() {
    this.emitFile({ type: 'asset', fileName: 'meshes/index.json', source: JSON.stringify({ meshes: [] }) });
  },
};

export default defineConfig({
  root: here,
  base: './',
  resolve: { alias: { ccsubdiv: resolve(here, '..', 'src', 'index.ts') } },
  plugins: [sharedMeshes(MESH_DIR), emptyListing],
  build: { outDir: 'dist', emptyOutDir: true, target: 'es2022' },
});
