/**
 * The viewer's Vite config: `npm run viewer` (dev server), `npm run build:viewer` (static build
 * in viewer/dist/, relative paths: it works from any static server). `ccsubdiv` is the library's
 * public API (src/index.ts). The dev server also serves ../shared/meshes read-only at /meshes/
 * with a listing at /meshes/index.json; the static build has just the built-in cages (and
 * whatever is opened or dropped). The build also writes SINGLE_FILE, the whole viewer in one
 * HTML file (script and styles inlined, the loader worker inside it as a Blob URL) that works
 * opened from disk, and SITE_ZIP, the static site as a ZIP archive.
 */
import { createReadStream, existsSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { type Plugin, defineConfig } from 'vite';
// WGSL → src/gpu/shaders/generated.ts before anything imports it.
import { generateWgsl } from '../scripts/wgsl.mjs';
import { zipFiles } from '../scripts/zip.mjs';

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

/** The single-file build's name, beside index.html. */
export const SINGLE_FILE = 'ccsubdiv-viewer.html';
/** The static site's archive, beside index.html. */
export const SITE_ZIP = 'ccsubdiv-viewer.zip';

/**
 * SINGLE_FILE: index.html with its entry script and stylesheets inlined. The app is one chunk
 * (the worker is inlined by `?worker&inline`), so nothing else is fetched; the meshes listing
 * fails from file:// and the picker keeps the built-ins.
 */
const singleFile: Plugin = {
  name: 'ccsubdiv-single-file',
  apply: 'build',
  enforce: 'post',
  generateBundle(_options, bundle) {
    const html = bundle['index.html'];
    if (html?.type !== 'asset') this.error('no index.html in the bundle');
    let page = String(html.source);
    const chunks = Object.values(bundle).filter((b) => b.type === 'chunk');
    if (chunks.length !== 1) this.error(`the single-file build needs one script chunk, got ${chunks.map((c) => c.fileName).join(', ')}`);
    // A script's text may not hold "</script" (it would end the element): "<\/script" reads the same to JavaScript.
    const inline = (code: string) => code.replace(/<\/(script)/gi, '<\\/$1');
    page = page.replace(/<script type="module" crossorigin src="\.\/([^"]+)"><\/script>/g, (_tag, file: string) => {
      const chunk = bundle[file];
      if (chunk?.type !== 'chunk') this.error(`index.html names ${file}, which is not a script chunk`);
      return `<script type="module">${inline(chunk.code)}</script>`;
    });
    page = page.replace(/<link rel="stylesheet" crossorigin href="\.\/([^"]+)">/g, (_tag, file: string) => {
      const css = bundle[file];
      if (css?.type !== 'asset') this.error(`index.html names ${file}, which is not a stylesheet`);
      return `<style>${String(css.source).replace(/<\/(style)/gi, '<\\/$1')}</style>`;
    });
    if (/(src|href)="\.\/assets\//.test(page)) this.error('the single-file page still refers to a file in assets/');
    this.emitFile({ type: 'asset', fileName: SINGLE_FILE, source: page });
  },
};

/** SITE_ZIP: every file the build wrote (the single-file page too), as one archive. */
function siteZip(): Plugin {
  let outDir = '';
  return {
    name: 'ccsubdiv-site-zip',
    apply: 'build',
    configResolved(config) {
      outDir = resolve(config.root, config.build.outDir);
    },
    closeBundle() {
      const files = (readdirSync(outDir, { recursive: true }) as string[])
        .filter((f) => statSync(join(outDir, f)).isFile() && f !== SITE_ZIP)
        .sort()
        .map((f) => ({ name: relative(outDir, join(outDir, f)).split(sep).join('/'), data: readFileSync(join(outDir, f)) }));
      writeFileSync(join(outDir, SITE_ZIP), zipFiles(files.map((f) => ({ name: `ccsubdiv-viewer/${f.name}`, data: f.data }))));
    },
  };
}

export default defineConfig({
  root: here,
  base: './',
  resolve: { alias: { ccsubdiv: resolve(here, '..', 'src', 'index.ts') } },
  plugins: [sharedMeshes(MESH_DIR), emptyListing, singleFile, siteZip()],
  // The loader worker (loader.worker.ts) is bundled as a classic script and inlined as a Blob
  // URL: Chromium refuses a module worker from a Blob URL on a page opened from disk (origin
  // "null"), and takes a classic one.
  worker: { format: 'iife' },
  build: { outDir: 'dist', emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 4096 },
});
