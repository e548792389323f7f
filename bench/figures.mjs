#!/usr/bin/env node
// Renders the documentation figures from the library itself (compiled dist/):
//   docs/img/ptex-pyramid.svg — the ptex faces of the built-in pyramid cage seen from above,
//   each outlined on the limit surface, with its index and its u (red) and v (blue) axes.
// usage: node bench/figures.mjs   (run by `make docs`)
import { writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { join } from 'node:path';
import { pyramidCage } from '../dist/mesh/builtin.js';
import { buildPlan } from '../dist/plan/plan.js';
import { LimitEvaluator } from '../dist/eval/limit.js';

const root = fileURLToPath(new URL('..', import.meta.url));
const cage = pyramidCage();
const plan = buildPlan(cage);
const ev = new LimitEvaluator(plan, cage.positions);
const out = new Float64Array(12);
const S = 260;
const at = (p, u, v) => {
  ev.evaluate(p, u, v, out);
  // Top view: x to the right, z downward on the page (looking down −Y).
  return [S * 1.05 + out[0] * S * 0.9, S * 1.05 + out[2] * S * 0.9];
};
const parts = [];
for (let p = 0; p < ev.numPtexFaces; p++) {
  const pts = [];
  for (let i = 0; i <= 16; i++) pts.push(at(p, i / 16, 0));
  for (let i = 0; i <= 16; i++) pts.push(at(p, 1, i / 16));
  for (let i = 16; i >= 0; i--) pts.push(at(p, i / 16, 1));
  for (let i = 16; i >= 0; i--) pts.push(at(p, 0, i / 16));
  const fill = p === 0 ? '#f3e7c9' : ['#dbe9f6', '#e2f2dc', '#f6dde0'][p % 3];
  parts.push(
    `<polygon points="${pts.map(([x, y]) => `${x.toFixed(1)},${y.toFixed(1)}`).join(' ')}" fill="${fill}" stroke="#333" stroke-width="1"/>`,
  );
  const [ox, oy] = at(p, 0.12, 0.12);
  const [ux, uy] = at(p, 0.45, 0.12);
  const [vx, vy] = at(p, 0.12, 0.45);
  parts.push(`<line x1="${ox}" y1="${oy}" x2="${ux}" y2="${uy}" stroke="#c0392b" stroke-width="2.5" marker-end="url(#a)"/>`);
  parts.push(`<line x1="${ox}" y1="${oy}" x2="${vx}" y2="${vy}" stroke="#2166ac" stroke-width="2.5" marker-end="url(#a)"/>`);
  const [cx, cy] = at(p, 0.55, 0.55);
  parts.push(
    `<text x="${cx}" y="${cy}" font-family="sans-serif" font-size="15" text-anchor="middle" dominant-baseline="middle">${p}</text>`,
  );
}
const svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${2.1 * S}" height="${2.1 * S}" viewBox="0 0 ${2.1 * S} ${2.1 * S}">
<defs><marker id="a" markerWidth="8" markerHeight="8" refX="6" refY="3" orient="auto"><path d="M0,0 L6,3 L0,6 z" fill="#333"/></marker></defs>
<rect width="100%" height="100%" fill="white"/>
${parts.join('\n')}
<text x="10" y="${2.1 * S - 12}" font-family="sans-serif" font-size="12">pyramid cage from above: ptex 0 is the quad base (1 ptex face); each triangle is 3 ptex faces (one per corner); u red, v blue</text>
</svg>`;
writeFileSync(join(root, 'docs', 'img', 'ptex-pyramid.svg'), svg);
console.log('wrote docs/img/ptex-pyramid.svg');

// Shaded pictures of limit surfaces, rendered on the CPU from the uniform tessellation.
import { rasterize } from '../dist/node/raster.js';
import { tessellateUniform } from '../dist/tess/uniform.js';
import { creasedCubeCage, cubeCage, torusCage } from '../dist/mesh/builtin.js';
import { parseObj } from '../dist/mesh/obj.js';
import { existsSync, readFileSync } from 'node:fs';

const KIND_COLOURS = [
  [1, 1, 1], // hole
  [0.62, 0.74, 0.9], // regular
  [0.6, 0.85, 0.55], // subdiv-1
  [0.98, 0.75, 0.45], // subdiv-2
  [0.95, 0.5, 0.5], // triangle
  [0.75, 0.6, 0.9], // n-gon
];

function picture(name, cage, K, opts = {}) {
  const plan = buildPlan(cage);
  const base = plan.base;
  const mesh = tessellateUniform(plan, base, new LimitEvaluator(plan, cage.positions), K);
  let colours;
  if (opts.regions) {
    // Triangles come face by face: K² × 2 per quad, (K/2)² × 2 per ptex face of other faces.
    colours = new Float32Array(mesh.triangles.length);
    let t = 0;
    for (let f = 0; f < base.numFaces; f++) {
      const n = base.faceOffsets[f + 1] - base.faceOffsets[f];
      const count = n === 4 ? 2 * K * K : n * 2 * (K / 2) * (K / 2);
      const col = KIND_COLOURS[plan.faceKind[f]];
      if (plan.faceKind[f] === 0) continue;
      for (let i = 0; i < count; i++, t++) colours.set(col, 3 * t);
    }
  }
  const png = rasterize(mesh.positions, mesh.normals, mesh.triangles, {
    width: opts.size ?? 360,
    height: opts.size ?? 360,
    eye: opts.eye,
    triangleColors: colours,
    wireframe: opts.wireframe,
  });
  writeFileSync(join(root, 'docs', 'img', `${name}.png`), png);
  console.log(`wrote docs/img/${name}.png (${mesh.triangles.length / 3} triangles)`);
}

picture('limit-cube', cubeCage(), 8, { eye: [1.2, 1.0, 1.6], wireframe: true });
picture('limit-creased-cube', creasedCubeCage(2.5), 8, { eye: [1.2, 1.0, 1.6], wireframe: true });
picture('limit-creased-cube-sharp', creasedCubeCage(10), 8, { eye: [1.2, 1.0, 1.6], wireframe: true });
picture('limit-torus', torusCage(), 8, { eye: [0, 2.2, 2.6] });
picture('regions-pyramid', pyramidCage(), 8, { eye: [1.1, 1.5, 1.9], regions: true, wireframe: true });
const models = join(root, '..', 'shared', 'meshes', 'models');
for (const [file, K] of [
  ['bigguy.obj', 4],
  ['imrod.obj', 2],
]) {
  if (!existsSync(join(models, file))) continue;
  const { cage } = parseObj(readFileSync(join(models, file), 'utf8'));
  picture(`regions-${file.replace('.obj', '')}`, cage, K, { regions: true, size: 480 });
}

// The same surfaces drawn by the WebGPU pipeline (GpuSubdivision + SurfaceRenderer, the code
// path of `ccsubdiv render`), on whatever adapter this machine has (SwiftShader in CI).
import { prepareSurface } from '../dist/gpu/gpuSurface.js';
import { requestNodeDevice } from '../dist/node/gpu.js';
import { renderToPng } from '../dist/node/renderPng.js';

async function gpuPicture(name, cage, K, opts) {
  const { device } = await requestNodeDevice();
  const gpu = prepareSurface(device, cage, { uvs: false });
  const bounds = await gpu.measureBounds(K, { triangleInfo: true }); // leaves K encoded: the picture's tessellation
  const png = await renderToPng(device, { ...gpu.buffers, bounds }, { width: 640, height: 480, ...opts });
  writeFileSync(join(root, 'docs', 'img', name), png);
  console.log(`wrote docs/img/${name}`);
  gpu.destroy();
  device.destroy();
}
await gpuPicture('gpu-creased-cube.png', creasedCubeCage(), 8, { wireframe: true, camera: { eye: [1.25, 1.0, 1.7] } });

// Hard edges (docs/limit.md): a shape with infinitely sharp creases and corners drawn by the
// WebGPU renderer from the mesh's own buffers (one normal per position: hard edges shaded soft)
// and from the hard-edged output (GpuSurface hardEdges: the normal split along them), as
// `ccsubdiv render --shared-normals` and `ccsubdiv render` draw it.
async function hardEdgePictures(name, cage, K, opts) {
  const { device } = await requestNodeDevice();
  const gpu = prepareSurface(device, cage, { uvs: false });
  const bounds = await gpu.measureBounds(K);
  const enc = device.createCommandEncoder();
  gpu.encode(enc, { segments: K, hardEdges: true, triangleInfo: true });
  device.queue.submit([enc.finish()]);
  await gpu.ready();
  const split = gpu.hardEdgeBuffers;
  for (const [suffix, buffers] of [
    ['shared', gpu.buffers],
    ['split', { ...gpu.buffers, vertices: split.vertices, indices: split.indices }],
  ]) {
    const png = await renderToPng(device, { ...buffers, bounds }, { width: 400, height: 320, ...opts });
    writeFileSync(join(root, 'docs', 'img', `${name}-${suffix}.png`), png);
    console.log(`wrote docs/img/${name}-${suffix}.png`);
  }
  gpu.destroy();
  device.destroy();
}
const creases2File = join(root, '..', 'shared', 'meshes', 'opensubdiv', 'catmark_cube_creases2.obj');
if (existsSync(creases2File)) {
  const creases2 = parseObj(readFileSync(creases2File, 'utf8'), { file: creases2File }).cage;
  await hardEdgePictures('hard-edges-cube-creases2', creases2, 8, { camera: { eye: [2.6, -2.2, 3.0], target: [0, 0, 0] } });
}
await hardEdgePictures('hard-edges-creased-cube', creasedCubeCage(10), 8, { camera: { eye: [1.25, 1.0, 1.7] } });
const bigguyFile = join(root, '..', 'shared', 'meshes', 'models', 'bigguy.obj');
if (existsSync(bigguyFile)) {
  const bigguy = parseObj(readFileSync(bigguyFile, 'utf8'), { file: bigguyFile }).cage;
  await gpuPicture('gpu-bigguy.png', bigguy, 6, {});
  await gpuPicture('gpu-bigguy-regions.png', bigguy, 4, {
    wireframe: true,
    colorMode: 'regions',
    camera: { eye: [7, 12, 18], target: [0, 7, 0], fovDeg: 30 },
  });
}

// The adaptive pattern of one quad domain (src/tess/adaptive.ts): sides of 3, 6, 2 and 5
// segments around an interior factor of 4, drawn in (u, v).
import { domainTriangles } from '../dist/tess/error.js';
{
  const quad = { faceOffsets: Uint32Array.of(0, 4), faceEdges: Uint32Array.of(0, 1, 2, 3), numFaces: 1 };
  const planLike = { facePtexOffset: Uint32Array.of(0), ptexRegionOffset: Uint32Array.of(0), regionKind: Uint8Array.of(1) };
  const tris = domainTriangles(planLike, quad, { factors: { edge: Uint32Array.of(3, 6, 2, 5), face: Uint32Array.of(4) } });
  const S = 420;
  const P = (u, v) => `${(30 + u * S).toFixed(1)},${(30 + (1 - v) * S).toFixed(1)}`;
  const parts = [];
  const m = 4;
  const cells = 2 * (m - 2) * (m - 2);
  for (let t = 0; t < tris.length / 9; t++) {
    const fill = t < cells ? '#dbe9f6' : ['#f6dde0', '#e2f2dc', '#f3e7c9', '#e6defa'][0];
    parts.push(
      `<polygon points="${[0, 1, 2].map((k) => P(tris[9 * t + 3 * k + 1], tris[9 * t + 3 * k + 2])).join(' ')}" fill="${fill}" stroke="#333" stroke-width="1.2"/>`,
    );
  }
  const label = (x, y, s) => `<text x="${x}" y="${y}" font-family="sans-serif" font-size="14" text-anchor="middle">${s}</text>`;
  parts.push(label(30 + S / 2, 30 + S + 22, 'side 0: 3 segments'), label(30 + S / 2, 20, 'side 2: 2 segments'));
  parts.push(
    `<text x="${30 + S + 12}" y="${30 + S / 2}" font-family="sans-serif" font-size="14">side 1: 6</text>`,
    `<text x="2" y="${30 + S / 2 - 12}" font-family="sans-serif" font-size="14">side 3:</text>`,
    `<text x="2" y="${30 + S / 2 + 6}" font-family="sans-serif" font-size="14">5</text>`,
  );
  const svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${S + 110}" height="${S + 70}" viewBox="0 0 ${S + 110} ${S + 70}"><rect width="100%" height="100%" fill="white"/>${parts.join('\n')}</svg>`;
  writeFileSync(join(root, 'docs', 'img', 'adaptive-pattern.svg'), svg);
  console.log('wrote docs/img/adaptive-pattern.svg');
}
