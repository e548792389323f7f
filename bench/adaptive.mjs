#!/usr/bin/env node
// Fixed vs adaptive tessellation, measured like the article's two Suzanne tables (full head,
// close view of the top of the head) and on Big Guy, Monster Frog and Imrod: output vertices
// and triangles of fixed K and of adaptive (GPU, 0.5 px target), the largest and mean on-screen
// geometric error of each (src/tess/error.ts: limit surface vs its triangles at their
// centroids and edge midpoints), and the PSNR of each render against a dense reference render
// (uniform, 32 per ptex face). Renders and tessellates on the WebGPU adapter of this machine
// (SwiftShader here: CPU emulation, so no timings are quoted). Writes docs/adaptive.md's tables
// and its pictures (docs/img/adaptive-*.png).
//
// usage: node bench/adaptive.mjs [--no-doc]
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const writeDoc = !process.argv.includes('--no-doc');
const { parseObj } = await import('../dist/mesh/obj.js');
const { DescentEvaluator } = await import('../dist/eval/descentEval.js');
const { prepareSurface } = await import('../dist/gpu/gpuSurface.js');
const { SurfaceRenderer } = await import('../dist/gpu/render.js');
const { frameCamera, viewProjection } = await import('../dist/gpu/camera.js');
const { requestNodeDevice } = await import('../dist/node/gpu.js');
const { encodePng } = await import('../dist/node/raster.js');
const { domainTriangles, screenError } = await import('../dist/tess/error.js');

const W = 640;
const H = 480;
const TARGET = 0.5;
const FIXED = [2, 4, 6, 8, 12, 16];
const REFERENCE = 32;
const models = join(root, '..', 'shared', 'meshes', 'models');
const views = [
  { model: 'suzanne', view: 'full head', camera: {} },
  { model: 'suzanne', view: 'top of the head, close', camera: { target: [-2.49, 2.0, 4.1], eye: [-2.49, 2.9, 5.3], fovDeg: 30 } },
  { model: 'bigguy', view: 'full body', camera: {} },
  { model: 'monsterfrog', view: 'full body', camera: {} },
  { model: 'imrod', view: 'full body', camera: {} },
];

const { device, adapterName } = await requestNodeDevice();
const renderer = new SurfaceRenderer(device, { width: W, height: H });

function psnr(a, b) {
  let se = 0;
  for (let i = 0; i < a.length; i++) se += (a[i] - b[i]) ** 2;
  const mse = se / a.length;
  return mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse);
}

async function draw(gpu, camera, wireframe = false) {
  const enc = device.createCommandEncoder();
  renderer.encode(enc, gpu.buffers, { camera }, { wireframe, colorMode: 'shaded' });
  device.queue.submit([enc.finish()]);
  return renderer.readPixels();
}

const rows = [];
for (const v of views) {
  const file = join(models, `${v.model}.obj`);
  if (!existsSync(file)) continue;
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const gpu = prepareSurface(device, cage, { uvs: false, gpu: { maxTriangles: 1 << 24, maxAdaptiveTriangles: 1 << 22 } });
  const { plan, descent } = gpu.prepared;
  const base = plan.base;
  const ev = new DescentEvaluator(plan, descent, cage.positions);
  const hasNonQuads = gpu.nonQuads;
  // Frame on the limit surface (a coarse uniform pass), as `ccsubdiv render` does.
  const box = await gpu.measureBounds(2);
  const camera = frameCamera(box.min, box.max, W, H, v.camera);
  let enc;
  const vp = viewProjection(camera, W, H);
  const fixedAt = async (K) => {
    enc = device.createCommandEncoder();
    const r = gpu.encode(enc, { segments: K, triangleInfo: K === 8 }); // K = 8 is drawn as a wireframe below
    device.queue.submit([enc.finish()]);
    return r;
  };
  await fixedAt(REFERENCE);
  const reference = await draw(gpu, camera);
  const fixed = [];
  for (const K of FIXED) {
    if (hasNonQuads && K % 2) continue;
    const r = await fixedAt(K);
    const err = screenError(ev, domainTriangles(plan, base, { segments: K }), { viewProjection: vp, width: W, height: H });
    const img = await draw(gpu, camera);
    fixed.push({ K, vertices: r.vertices, triangles: r.triangles, max: err.max, mean: err.mean, psnr: psnr(img, reference) });
    if (K === 8)
      writeFileSync(
        join(root, 'docs', 'img', `adaptive-${v.model}-${rows.length}-fixed.png`),
        encodePng(await draw(gpu, camera, true), W, H),
      );
  }
  enc = device.createCommandEncoder();
  gpu.encodeAdaptive(enc, { viewProjection: vp, eye: camera.eye, width: W, height: H, errorPx: TARGET, triangleInfo: true }); // the wireframe's hidden diagonals
  device.queue.submit([enc.finish()]);
  const stats = await gpu.readStats();
  const factors = await gpu.mesh.readFactors();
  const aerr = screenError(ev, domainTriangles(plan, base, { factors }), { viewProjection: vp, width: W, height: H });
  const aimg = await draw(gpu, camera);
  writeFileSync(
    join(root, 'docs', 'img', `adaptive-${v.model}-${rows.length}-adaptive.png`),
    encodePng(await draw(gpu, camera, true), W, H),
  );
  const adaptive = { vertices: stats.vertices, triangles: stats.triangles, max: aerr.max, mean: aerr.mean, psnr: psnr(aimg, reference) };
  // The finest fixed K whose error is still at least adaptive's: "at the same or lower error".
  const match = [...fixed].reverse().find((f) => f.max >= adaptive.max) ?? null;
  rows.push({ ...v, fixed, adaptive, match });
  console.error(
    `${v.model} (${v.view}): adaptive ${adaptive.triangles} tris, max ${adaptive.max.toFixed(2)} px, PSNR ${adaptive.psnr.toFixed(1)} dB; fixed K=${match?.K ?? '–'} ${match?.triangles ?? '–'} tris, max ${match?.max.toFixed(2) ?? '–'} px`,
  );
  gpu.destroy();
}
renderer.destroy();
device.destroy();

const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : '∞');
const f2 = (x) => x.toFixed(2);
const lines = [];
lines.push(
  `Measured ${new Date().toISOString().slice(0, 10)}, commit ${commitOf(root)}, on ${adapterName} (SwiftShader is CPU emulation: these are sizes and errors, no timings), ${W}×${H}, target ${TARGET} px; reference for PSNR: uniform ${REFERENCE} per ptex face. Written by \`bench/adaptive.mjs\` (\`make bench-full\`).`,
);
lines.push('');
lines.push(
  '| model, view | fixed K (same or more error) | verts | tris | max px | mean px | PSNR dB | adaptive verts | tris | max px | mean px | PSNR dB | adaptive / fixed tris |',
);
lines.push('| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |');
for (const r of rows) {
  const m = r.match;
  const a = r.adaptive;
  lines.push(
    `| ${r.model}, ${r.view} | ${m ? m.K : '–'} | ${m ? m.vertices : '–'} | ${m ? m.triangles : '–'} | ${m ? f2(m.max) : '–'} | ${m ? f2(m.mean) : '–'} | ${m ? f1(m.psnr) : '–'} | ${a.vertices} | ${a.triangles} | ${f2(a.max)} | ${f2(a.mean)} | ${f1(a.psnr)} | ${m ? `${((100 * a.triangles) / m.triangles).toFixed(0)} %` : '–'} |`,
  );
}
lines.push('');
lines.push('Every fixed K measured (max / mean on-screen error in px, PSNR in dB):');
lines.push('');
lines.push(`| model, view | ${FIXED.map((K) => `K = ${K}`).join(' | ')} |`);
lines.push(`| --- |${FIXED.map(() => ' ---: |').join('')}`);
for (const r of rows) {
  lines.push(
    `| ${r.model}, ${r.view} | ` +
      FIXED.map((K) => {
        const f = r.fixed.find((x) => x.K === K);
        return f ? `${f.triangles} tris, ${f2(f.max)} / ${f2(f.mean)}, ${f1(f.psnr)}` : '–';
      }).join(' | ') +
      ' |',
  );
}
const table = lines.join('\n');
console.log(table);
if (writeDoc) {
  const path = join(root, 'docs', 'adaptive.md');
  const text = readFileSync(path, 'utf8');
  const start = text.indexOf('<!-- bench:adaptive -->');
  const end = text.indexOf('<!-- /bench:adaptive -->');
  if (start < 0 || end < 0) throw new Error('docs/adaptive.md lacks the bench:adaptive markers');
  writeFileSync(path, `${text.slice(0, start)}<!-- bench:adaptive -->\n${table}\n${text.slice(end)}`);
  console.error('wrote docs/adaptive.md');
}
