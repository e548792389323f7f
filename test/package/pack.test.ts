/**
 * The package as a user gets it: `npm pack` (of the built dist/), publint and
 * @arethetypeswrong/cli on the tarball, then `npm install --offline` of the tarball (from the
 * npm cache that `npm ci` filled) into two fresh projects in a temporary folder:
 *  - a Node project (with `webgpu`, the optional peer): a consumer file type-checks against the
 *    installed types (NodeNext resolution) and runs: `ccsubdiv/node`'s device, a GPU
 *    tessellation of a built-in cage, `ccsubdiv --version` from the installed bin;
 *  - a browser project (optional dependencies omitted: no `webgpu` installed): a consumer file
 *    type-checks (bundler resolution) and Vite builds it; the bundle has no Node built-ins and
 *    its size is reported; there the CLI still runs and `ccsubdiv/node`'s device request names
 *    the missing peer.
 * Needs `npm run build` first (as `make test` does) and the npm cache of `npm ci`; an offline
 * install that misses a package says which and how to fill the cache.
 */
import { createHash } from 'node:crypto';
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { build } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { NO_GPU } from '../gpu/device.js';

const ROOT = join(import.meta.dirname, '..', '..');
const BIN = join(ROOT, 'node_modules', '.bin');
const pkg = JSON.parse(readFileSync(join(ROOT, 'package.json'), 'utf8')) as {
  name: string;
  version: string;
  devDependencies: Record<string, string>;
};
const work = mkdtempSync(join(tmpdir(), 'ccsubdiv-pack-'));
let tarball = '';
const timings: Record<string, number> = {};

function run(cmd: string, args: string[], cwd: string, what: string): string {
  const t0 = performance.now();
  const r = spawnSync(cmd, args, {
    cwd,
    encoding: 'utf8',
    timeout: 120_000,
    env: { ...process.env, npm_config_update_notifier: 'false', npm_config_fund: 'false', npm_config_audit: 'false' },
  });
  timings[what] = performance.now() - t0;
  const out = `${r.stdout ?? ''}${r.stderr ?? ''}`;
  if (r.status !== 0) {
    if (/ENOTCACHED|cache mode is 'only-if-cached'/.test(out)) {
      throw new Error(`${what}: a package is not in the npm cache (run \`npm ci\` in the repository first; \`make test\` does):\n${out}`);
    }
    throw new Error(`${what} failed (exit ${r.status}${r.error ? `, ${r.error.message}` : ''}):\n${out}`);
  }
  return out;
}

/** Newest modification time under `dir` (files matching `keep`). */
function newest(dir: string, keep: (f: string) => boolean): number {
  let t = 0;
  for (const e of readdirSync(dir, { withFileTypes: true, recursive: true })) {
    if (e.isFile() && keep(e.name)) t = Math.max(t, statSync(join(e.parentPath, e.name)).mtimeMs);
  }
  return t;
}

type LockEntry = {
  version?: string;
  resolved?: string;
  integrity?: string;
  dependencies?: Record<string, string>;
  optionalDependencies?: Record<string, string>;
  [k: string]: unknown;
};
const rootLock = (JSON.parse(readFileSync(join(ROOT, 'package-lock.json'), 'utf8')) as { packages: Record<string, LockEntry> }).packages;

/**
 * A fresh project: package.json with the tarball and `registryDeps` (names, at the versions of
 * this repository's lock file), and a package-lock.json for them taken from this repository's.
 * The lock file is what makes an offline install work: `npm ci` caches the tarballs (by
 * integrity), not the registry's metadata that resolving a version range would need.
 */
function project(name: string, registryDeps: string[]): string {
  const dir = join(work, name);
  mkdirSync(dir);
  const tarSpec = `file:../${tarball.split('/').at(-1)}`;
  const own = JSON.parse(readFileSync(join(ROOT, 'package.json'), 'utf8')) as LockEntry & {
    peerDependencies?: object;
    peerDependenciesMeta?: object;
    bin?: object;
    license?: string;
    engines?: object;
  };
  const deps: Record<string, string> = { ccsubdiv: tarSpec };
  const packages: Record<string, LockEntry> = {};
  const queue: [string, string][] = [];
  for (const n of registryDeps) {
    const e = rootLock[`node_modules/${n}`];
    if (!e?.version) throw new Error(`${n} is not in package-lock.json`);
    deps[n] = e.version;
    queue.push(['', n]);
  }
  packages['node_modules/ccsubdiv'] = {
    version: pkg.version,
    resolved: tarSpec,
    integrity: `sha512-${createHash('sha512').update(readFileSync(tarball)).digest('base64')}`,
    license: own.license,
    dependencies: own.dependencies,
    bin: own.bin,
    engines: own.engines,
    peerDependencies: own.peerDependencies,
    peerDependenciesMeta: own.peerDependenciesMeta,
  };
  for (const n of Object.keys(own.dependencies ?? {})) queue.push(['node_modules/ccsubdiv', n]);
  while (queue.length) {
    const [parent, n] = queue.shift()!;
    const nested = parent ? `${parent}/node_modules/${n}` : '';
    const path = nested && rootLock[nested] ? nested : `node_modules/${n}`;
    if (packages[path]) continue;
    const e = rootLock[path];
    if (!e) throw new Error(`${n} (needed by ${parent || name}) is not in package-lock.json`);
    const { dev: _d, devOptional: _o, peer: _p, optional: _x, ...entry } = e;
    packages[path] = entry;
    for (const d of Object.keys({ ...e.dependencies, ...e.optionalDependencies })) queue.push([path, d]);
  }
  const manifest = { name, version: '0.0.0', private: true, type: 'module', dependencies: deps };
  writeFileSync(join(dir, 'package.json'), JSON.stringify(manifest, null, 2));
  writeFileSync(
    join(dir, 'package-lock.json'),
    JSON.stringify(
      {
        name,
        version: '0.0.0',
        lockfileVersion: 3,
        requires: true,
        packages: { '': { name, version: '0.0.0', dependencies: deps }, ...packages },
      },
      null,
      2,
    ),
  );
  return dir;
}

beforeAll(() => {
  if (!existsSync(join(ROOT, 'dist', 'index.js'))) throw new Error('dist/ is missing: run `npm run build` first (make test does)');
  if (newest(join(ROOT, 'src'), (f) => f.endsWith('.ts') || f.endsWith('.wgsl')) > newest(join(ROOT, 'dist'), (f) => f.endsWith('.js'))) {
    throw new Error('dist/ is older than src/: run `npm run build` first (make test does)');
  }
  // --ignore-scripts: pack the dist/ just built instead of building again (prepack).
  const out = run('npm', ['pack', '--ignore-scripts', '--json', '--pack-destination', work], ROOT, 'npm pack');
  const info = JSON.parse(out.slice(out.indexOf('['))) as {
    filename: string;
    size: number;
    unpackedSize: number;
    entryCount: number;
    files: { path: string }[];
  }[];
  tarball = join(work, info[0]!.filename);
  const files = info[0]!.files.map((f) => f.path);
  console.log(
    `tarball ${info[0]!.filename}: ${(info[0]!.size / 1024).toFixed(0)} KiB packed, ${(info[0]!.unpackedSize / 1024).toFixed(0)} KiB unpacked, ${info[0]!.entryCount} files`,
  );
  expect(files).toContain('LICENSE');
  expect(files).toContain('dist/node/index.js');
  expect(files).toContain('dist/cli/main.js');
  expect(files.filter((f) => f.endsWith('.map') || f.startsWith('src/') || f.startsWith('test/'))).toEqual([]);
}, 120_000);

afterAll(() => {
  console.log(
    `times: ${Object.entries(timings)
      .map(([k, v]) => `${k} ${(v / 1000).toFixed(1)} s`)
      .join(', ')}`,
  );
  rmSync(work, { recursive: true, force: true });
});

describe('the packed package', () => {
  it('passes publint and arethetypeswrong', () => {
    const lint = run(join(BIN, 'publint'), ['--strict', tarball], ROOT, 'publint');
    expect(lint).toMatch(/All good/);
    // esm-only: the package is ESM; CommonJS `require` and node10 resolution are not offered.
    run(join(BIN, 'attw'), [tarball, '--profile', 'esm-only', '--format', 'ascii'], ROOT, 'attw');
  }, 120_000);

  it('installs offline into a Node project whose consumer type-checks and runs', () => {
    const dir = project('node-consumer', ['webgpu', '@types/node']);
    run('npm', ['install', '--offline', '--ignore-scripts', '--no-audit', '--no-fund'], dir, 'npm install (Node project)');
    writeFileSync(
      join(dir, 'consumer.ts'),
      `import { BUILTIN_CAGES, GpuSubdivision, buildPlan, buildTopology, type EncodedTessellation } from 'ccsubdiv';
import { requestNodeDevice, encodePng } from 'ccsubdiv/node';

const { device, adapterName } = await requestNodeDevice();
const cage = BUILTIN_CAGES.cube!();
const gpu = new GpuSubdivision(device, buildPlan(cage), buildTopology(cage).level);
gpu.setCage(cage.positions);
const encoder = device.createCommandEncoder();
const out: EncodedTessellation = gpu.encode(encoder, { segments: 4 });
device.queue.submit([encoder.finish()]);
const stats = await gpu.readStats();
const png: Uint8Array = encodePng(new Uint8Array(3), 1, 1);
console.log(JSON.stringify({ adapterName, triangles: out.triangles, gpuTriangles: stats.triangles, png: png.length, vertexUsage: (gpu.buffers.vertices.usage & GPUBufferUsage.VERTEX) !== 0 }));
device.destroy();
`,
    );
    writeFileSync(
      join(dir, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: {
          target: 'ES2022',
          module: 'NodeNext',
          moduleResolution: 'NodeNext',
          strict: true,
          noEmit: true,
          skipLibCheck: true,
          types: ['node'],
        },
        files: ['consumer.ts'],
      }),
    );
    run(join(BIN, 'tsc'), ['-p', 'tsconfig.json'], dir, 'tsc (Node consumer)');
    const version = run(join(dir, 'node_modules', '.bin', 'ccsubdiv'), ['--version'], dir, 'ccsubdiv --version');
    expect(version.trim()).toBe(pkg.version);
    if (NO_GPU) return;
    const out = run(process.execPath, [join(BIN, '..', 'tsx', 'dist', 'cli.mjs'), 'consumer.ts'], dir, 'Node consumer run');
    const r = JSON.parse(out.trim().split('\n').at(-1)!) as { triangles: number; gpuTriangles: number; png: number; vertexUsage: boolean };
    expect(r.triangles).toBe(6 * 2 * 16);
    expect(r.gpuTriangles).toBe(r.triangles);
    expect(r.vertexUsage).toBe(true);
  }, 180_000);

  it('installs offline into a browser project without webgpu, type-checks, and bundles with no Node built-ins', async () => {
    const dir = project('browser-consumer', []);
    run(
      'npm',
      ['install', '--offline', '--omit=optional', '--omit=peer', '--ignore-scripts', '--no-audit', '--no-fund'],
      dir,
      'npm install (browser project)',
    );
    expect(existsSync(join(dir, 'node_modules', 'webgpu'))).toBe(false);
    expect(existsSync(join(dir, 'node_modules', '@webgpu', 'types'))).toBe(true);
    // Without the optional peer: the CLI's CPU commands run, and a Node device request says what is missing.
    expect(run(join(dir, 'node_modules', '.bin', 'ccsubdiv'), ['--version'], dir, 'ccsubdiv --version (no webgpu)').trim()).toBe(
      pkg.version,
    );
    const missing = run(
      process.execPath,
      [
        '--input-type=module',
        '-e',
        "import('ccsubdiv/node').then((m) => m.requestNodeDevice()).then(() => console.log('got a device'), (e) => console.log(e.message))",
      ],
      dir,
      'ccsubdiv/node without webgpu',
    );
    expect(missing.trim()).toBe(
      "WebGPU in Node needs the 'webgpu' package (Dawn), an optional peer dependency of ccsubdiv: npm install webgpu",
    );
    writeFileSync(
      join(dir, 'main.ts'),
      `import { CpuWorkers, GpuSubdivision, SurfaceRenderer, buildPlan, buildTopology, parseObj, torusCage, loadPlan, serializePlan, bakePlan } from 'ccsubdiv';

const adapter = await navigator.gpu.requestAdapter();
const device = await adapter!.requestDevice();
const cage = parseObj('v 0 0 0\\nv 1 0 0\\nv 1 1 0\\nv 0 1 0\\nf 1 2 3 4\\n').cage;
void torusCage;
const baked = loadPlan(serializePlan(bakePlan(cage)));
const gpu = new GpuSubdivision(device, baked.plan, buildTopology(baked.cage).level, { descent: baked.descent });
const renderer = new SurfaceRenderer(device, { width: 64, height: 64 });
gpu.setCage(cage.positions);
const encoder = device.createCommandEncoder();
gpu.encode(encoder, { segments: 8 });
renderer.encode(encoder, gpu.buffers, { camera: { eye: [0, 0, 3], target: [0, 0, 0], fovDeg: 40 } });
device.queue.submit([encoder.finish()]);
void buildPlan;
// Without an adapter: the CPU tessellator on Web Workers (its default worker factory, which the bundler follows).
const cpu = new CpuWorkers(baked.plan, cage.positions, { descent: baked.descent });
void cpu.uniform(4).then(() => cpu.close());
`,
    );
    writeFileSync(join(dir, 'index.html'), '<!doctype html><script type="module" src="./main.ts"></script>');
    // skipLibCheck as Vite's templates have it (@gltf-transform/core's types need lib ES2024's
    // Float16Array); consumer.ts's navigator.gpu still needs the @webgpu/types our .d.ts reference.
    writeFileSync(
      join(dir, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: {
          target: 'ES2022',
          module: 'ESNext',
          moduleResolution: 'Bundler',
          lib: ['ES2022', 'DOM'],
          types: [],
          strict: true,
          noEmit: true,
          skipLibCheck: true,
        },
        files: ['main.ts'],
      }),
    );
    run(join(BIN, 'tsc'), ['-p', 'tsconfig.json'], dir, 'tsc (browser consumer)');
    const warnings: string[] = [];
    const t0 = performance.now();
    await build({
      root: dir,
      configFile: false,
      logLevel: 'silent',
      build: { outDir: join(dir, 'dist'), target: 'es2022', minify: true },
      customLogger: {
        info() {},
        warn: (m: string) => warnings.push(m),
        warnOnce: (m: string) => warnings.push(m),
        error: (m: string) => warnings.push(m),
        clearScreen() {},
        hasErrorLogged: () => false,
        hasWarned: false,
      },
    });
    timings['vite build'] = performance.now() - t0;
    const assets = readdirSync(join(dir, 'dist', 'assets')).filter((f) => f.endsWith('.js'));
    const js = assets.map((f) => readFileSync(join(dir, 'dist', 'assets', f), 'utf8')).join('\n');
    const kib = Buffer.byteLength(js) / 1024;
    console.log(`browser bundle: ${assets.length} file(s), ${kib.toFixed(0)} KiB minified`);
    expect(warnings.filter((w) => /externalized for browser|node:/.test(w))).toEqual([]);
    expect(js).not.toMatch(/\bnode:(fs|path|os|url|child_process|zlib|perf_hooks|process)\b/);
    expect(js).not.toMatch(/require\(["'](fs|path|os|webgpu)["']\)|from ?["']webgpu["']/);
    expect(js).toMatch(/ccsubdiv surface/); // the library is in there (a label of SurfaceRenderer's pass)
    // CpuWorkers' worker (ccsubdiv/cpu-worker) was followed from its new URL(…, import.meta.url) and bundled.
    const workerAssets = assets.filter((f) => /webWorker/.test(f));
    expect(workerAssets).toHaveLength(1);
    expect(readFileSync(join(dir, 'dist', 'assets', workerAssets[0]!), 'utf8')).toMatch(/faces before init and job/);
    expect(kib).toBeLessThan(1024);
  }, 180_000);
});
