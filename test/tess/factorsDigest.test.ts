/**
 * The adaptive factors, held exactly (issue 26: a suite that catches drift). Every other test of
 * src/tess/factors.ts checks a property — the on-screen error within 1.5× the target, culling,
 * bit-for-bit equality of one pass and a face-by-face pass, the GPU's factors — and a change that
 * keeps those properties but moves a factor (a bound loosened by a term, a cull margin dropped,
 * a clamp off by one) passes all of them. This file pins the factors of every path (bounds on
 * the control nets through a DescentEvaluator; samples through a LimitEvaluator, plain and as a
 * displaced surface's base) and of the settings that change them, on small cages with every
 * kind of region, at three cameras: a digest of each case, with the sums that say which way a
 * change went.
 *
 * The factors are a design choice, not a law: a deliberate change to them updates this table
 * (run with CCSUBDIV_PRINT_DIGESTS=1 to print the new one) and says why in the commit, with the
 * error-bound tests (test/tess/factors.test.ts, errorBound.test.ts) still passing.
 */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { bounds, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import type { AdaptiveFactors } from '../../src/tess/adaptive.js';
import { type AdaptiveSettings, type BoundedSurface, adaptiveFactors } from '../../src/tess/factors.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { seededCamera } from '../helpers.js';

const W = 320;
const H = 240;

const shared = (path: string): Cage =>
  parseObj(readFileSync(fileURLToPath(new URL(`../../../shared/meshes/opensubdiv/${path}`, import.meta.url)), 'utf8')).cage;

/** Two pentagons and five quads, one quad's edge creased (n-gons at every corner of a crease). */
const PRISM = (() => {
  const lines: string[] = [];
  for (let z = 0; z < 2; z++) {
    for (let k = 0; k < 5; k++) lines.push(`v ${Math.cos((2 * Math.PI * k) / 5)} ${Math.sin((2 * Math.PI * k) / 5)} ${z * 1.3}`);
  }
  lines.push('f 5 4 3 2 1', 'f 6 7 8 9 10');
  for (let k = 0; k < 5; k++) lines.push(`f ${k + 1} ${((k + 1) % 5) + 1} ${((k + 1) % 5) + 6} ${k + 6}`);
  lines.push('t crease 2/1/0 1 2 1.5');
  return `${lines.join('\n')}\n`;
})();

/** Cages: quads, triangles, pentagons, semisharp and infinitely sharp creases and corners, darts, boundaries, valence 2 and 3. */
const CAGES: [string, () => Cage][] = [
  ['torus', BUILTIN_CAGES.torus!],
  ['creased-cube', BUILTIN_CAGES['creased-cube']!],
  ['pyramid', BUILTIN_CAGES.pyramid!],
  ['grid', BUILTIN_CAGES.grid!],
  ['pentagonal prism', () => parseObj(PRISM).cage],
  ['catmark_cube_corner4', () => shared('catmark_cube_corner4.obj')],
  ['catmark_chaikin1', () => shared('catmark_chaikin1.obj')],
  ['catmark_dart_edgecorner', () => shared('catmark_dart_edgecorner.obj')],
  ['catmark_val2_back2back', () => shared('catmark_val2_back2back.obj')],
  ['catmark_xord_boundary', () => shared('catmark_xord_boundary.obj')],
];

/** Settings variants on top of a seeded camera's view: each changes some factors on some cage. */
const VARIANTS: [string, Partial<AdaptiveSettings>][] = [
  ['0.5 px', { errorPx: 0.5 }],
  ['2 px, segments ≤ 16 px', { errorPx: 2, maxSegmentPx: 16 }],
  ['0.25 px, factors ≤ 9', { errorPx: 0.25, maxFactor: 9 }],
  ['no length criterion, margin 0.3, back-faces at 0.6', { errorPx: 1, maxSegmentPx: 0, cullMargin: 0.3, backfaceCos: 0.6 }],
  ['no culling', { errorPx: 0.5, cull: false }],
];

/** FNV-1a over the factors' bytes, then the sums and the culled faces: "hash/edge sum/face sum/culled". */
function digest(F: AdaptiveFactors): string {
  let h = 0x811c9dc5;
  for (const a of [F.edge, F.face]) {
    const bytes = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
    for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i]!, 0x01000193) >>> 0;
  }
  const sum = (a: Uint32Array) => a.reduce((x, y) => x + y, 0);
  return `${h.toString(16).padStart(8, '0')}/${sum(F.edge)}/${sum(F.face)}/${F.face.filter((m) => m === 0).length}`;
}

const SEEDS = [3, 8];

type Path = 'bounds' | 'samples' | 'displaced';

/**
 * bounds: a DescentEvaluator (control nets); samples: a LimitEvaluator (none); displaced: a
 * BoundedSurface within a quarter of the bounding box's diagonal of that surface (the
 * displacement path: samples, the frustum test widened by the bound).
 */
function digests(cage: Cage, path: Path): string[] {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const layout = tessLayout(plan, base);
  const limit = new LimitEvaluator(plan, cage.positions);
  const box = bounds(cage.positions);
  const bound = 0.25 * Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
  const displaced: BoundedSurface = { evaluate: (p, u, v, o) => limit.evaluate(p, u, v, o), positions: limit, bound };
  const ev = path === 'bounds' ? new DescentEvaluator(plan, compileDescent(plan), cage.positions) : path === 'samples' ? limit : displaced;
  const out: string[] = [];
  const c = [0, 1, 2].map((i) => (box.min[i]! + box.max[i]!) / 2);
  const r = 0.5 * Math.hypot(box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]);
  // Two seeded cameras that frame the cage, and a close one with a narrow view that sees part of it.
  const close = frameCamera(box.min, box.max, W, H, {
    eye: [c[0]! + 0.4 * r, c[1]! + 0.3 * r, c[2]! + 1.3 * r],
    target: [c[0]! + 0.5 * r, c[1]!, c[2]!],
    fovDeg: 25,
  });
  for (const cam of [...SEEDS.map((seed) => seededCamera(cage, seed, W, H)), close]) {
    const view = { viewProjection: viewProjection(cam, W, H), eye: cam.eye, width: W, height: H };
    for (const [, v] of VARIANTS) out.push(digest(adaptiveFactors(plan, base, layout, ev, { ...view, ...v })));
  }
  return out;
}

const EXPECTED: Record<string, Record<Path, string[]>> = {
  torus: {
    bounds: [
      'ef6073d3/432/240/5',
      '3905f7f6/256/129/5',
      '42fcc472/616/329/5',
      'cc11d2f5/336/192/0',
      'c9ea5a66/432/265/0',
      'd1fdfae5/388/226/0',
      '7f5f7125/215/135/0',
      '4cbd0685/516/312/0',
      '4f0f4785/288/168/0',
      'd1fdfae5/388/226/0',
      '1296b94c/931/428/10',
      '82119f51/647/273/10',
      '725560e4/863/342/10',
      'b74cb578/680/339/6',
      '49c3955a/931/550/0',
    ],
    samples: [
      'f8bba455/508/236/12',
      '013da823/286/128/12',
      'f861e15b/676/308/12',
      '749800b4/361/184/8',
      '0669bd84/508/317/0',
      '388669f0/433/198/11',
      '5606ca84/232/107/11',
      'e40c8298/589/276/11',
      '45e9f9d4/319/184/2',
      'af7acb75/433/259/0',
      '0465e16c/943/280/24',
      'eb2bd72f/644/172/24',
      '2f0e61b5/856/216/24',
      '67c46f98/679/226/20',
      'aefa7e95/943/581/0',
    ],
    displaced: [
      'f8bba455/508/236/12',
      '013da823/286/128/12',
      'f861e15b/676/308/12',
      '749800b4/361/184/8',
      '0669bd84/508/317/0',
      '388669f0/433/198/11',
      '5606ca84/232/107/11',
      'e40c8298/589/276/11',
      '45e9f9d4/319/184/2',
      'af7acb75/433/259/0',
      '2ed5817c/943/500/9',
      '1db97fab/644/294/9',
      '1f9f974c/856/351/9',
      '2889f90b/679/405/2',
      'aefa7e95/943/581/0',
    ],
  },
  'creased-cube': {
    bounds: [
      '04d17f8e/281/224/0',
      'd2a3ee6f/141/113/0',
      '4ebffa55/108/54/0',
      '0b5a7d21/199/159/0',
      '04d17f8e/281/224/0',
      '13c0811f/230/180/0',
      '2292f468/118/91/0',
      '4ebffa55/108/54/0',
      '3ba93f11/164/126/0',
      '13c0811f/230/180/0',
      '784b5153/666/306/1',
      '78b02d21/336/186/1',
      '7ff5b3cc/108/45/1',
      '86534765/477/277/1',
      '835b1593/666/370/0',
    ],
    samples: [
      '6e30b47d/143/71/1',
      'ef778330/80/37/1',
      '2381d35c/108/45/1',
      '2dd77073/101/51/1',
      '4a9b4071/143/83/0',
      '0dd63c33/121/67/0',
      '7b221116/65/36/0',
      '4ebffa55/108/54/0',
      '9694196b/89/49/0',
      '0dd63c33/121/67/0',
      '13c4d469/293/135/2',
      'b5e2d4e9/266/96/2',
      '203a2be5/108/36/2',
      'e28d01ab/210/110/1',
      '3d46f0c9/293/189/0',
    ],
    displaced: [
      '6e30b47d/143/71/1',
      'ef778330/80/37/1',
      '2381d35c/108/45/1',
      '2dd77073/101/51/1',
      '4a9b4071/143/83/0',
      '0dd63c33/121/67/0',
      '7b221116/65/36/0',
      '4ebffa55/108/54/0',
      '9694196b/89/49/0',
      '0dd63c33/121/67/0',
      '6978f59a/293/170/1',
      '31bceb51/266/120/1',
      '516fe55c/108/45/1',
      '0e3ad902/210/135/0',
      '3d46f0c9/293/189/0',
    ],
  },
  pyramid: {
    bounds: [
      'eba099e5/96/48/0',
      'e7b7945d/48/24/0',
      'bad7db2c/64/45/0',
      'bbc64e4c/78/35/0',
      'eba099e5/96/48/0',
      'ad11b848/80/37/0',
      'aedf9064/48/19/0',
      '9cffe81d/64/42/0',
      '35154053/62/26/0',
      'ad11b848/80/37/0',
      '5bd4b3f0/266/139/0',
      '43ecce21/100/44/0',
      'bad7db2c/64/45/0',
      'bf8cdb60/148/77/0',
      '5bd4b3f0/266/139/0',
    ],
    samples: [
      'e7654dfb/98/40/0',
      'c6772cbd/50/22/0',
      'bad7db2c/64/45/0',
      '756abfbf/76/30/0',
      'e7654dfb/98/40/0',
      '47cdb9ae/78/33/0',
      '04eb9d51/46/18/0',
      '4cd3a90c/64/41/0',
      '3f05a9c2/60/23/0',
      '47cdb9ae/78/33/0',
      '9b1b5e7f/168/60/1',
      'b881a637/98/32/1',
      '89a221b5/64/36/1',
      '2a94130a/118/53/0',
      '38afeb91/168/74/0',
    ],
    displaced: [
      'e7654dfb/98/40/0',
      'c6772cbd/50/22/0',
      'bad7db2c/64/45/0',
      '756abfbf/76/30/0',
      'e7654dfb/98/40/0',
      '47cdb9ae/78/33/0',
      '04eb9d51/46/18/0',
      '4cd3a90c/64/41/0',
      '3f05a9c2/60/23/0',
      '47cdb9ae/78/33/0',
      '38afeb91/168/74/0',
      '874becc0/98/39/0',
      'bad7db2c/64/45/0',
      '2a94130a/118/53/0',
      '38afeb91/168/74/0',
    ],
  },
  grid: {
    bounds: [
      'f569e046/183/0/16',
      'b4d7e305/152/0/16',
      'e76cd275/176/0/16',
      '8fe0bff5/132/0/16',
      '3ec99586/183/84/0',
      '113ba2c6/168/77/0',
      '9ea7cf35/116/54/0',
      '2fb8bcc4/177/78/0',
      '6d196b26/125/56/0',
      '113ba2c6/168/77/0',
      '0f7a3d4a/578/187/2',
      'd1626022/412/139/2',
      '1924d294/355/126/2',
      '0908c2b9/416/148/1',
      '13a48a14/578/251/0',
    ],
    samples: [
      '32c1f855/104/0/16',
      '4078a005/128/0/16',
      '6cbe66c5/128/0/16',
      'e29601b5/80/0/16',
      'b8e3b575/104/52/0',
      'd4187c84/97/50/0',
      'd6c23605/96/44/0',
      '8c403a02/131/70/0',
      'a97013d5/84/42/0',
      'd4187c84/97/50/0',
      'b2f0e1a7/292/82/6',
      '75508cdd/351/73/6',
      '5e62f19b/266/80/6',
      'b56d4c6e/215/68/5',
      'c3815256/292/165/0',
    ],
    displaced: [
      '32c1f855/104/0/16',
      '4078a005/128/0/16',
      '6cbe66c5/128/0/16',
      'e29601b5/80/0/16',
      'b8e3b575/104/52/0',
      'd4187c84/97/50/0',
      'd6c23605/96/44/0',
      '8c403a02/131/70/0',
      'a97013d5/84/42/0',
      'd4187c84/97/50/0',
      'c3815256/292/165/0',
      '1ad81fd4/351/142/0',
      'e8a32d7a/266/133/0',
      'c9cf9298/215/120/0',
      'c3815256/292/165/0',
    ],
  },
  'pentagonal prism': {
    bounds: [
      '2e2189fa/178/87/1',
      '6f32f2f0/92/41/1',
      '67179acc/125/54/1',
      'ed1533b5/135/67/0',
      '7db15534/178/101/0',
      'f0ce1038/159/68/1',
      '797cd713/86/34/1',
      '2e07823c/125/54/1',
      'f97d5615/115/59/0',
      'b01d13f4/159/80/0',
      'a24c5157/550/260/2',
      'c1cd2d01/214/78/2',
      '419496c5/125/45/2',
      'b42a41aa/311/156/1',
      'bd053d5a/550/357/0',
    ],
    samples: [
      'b6d99ddb/152/62/1',
      '7582e4f2/85/32/1',
      '67179acc/125/54/1',
      '45cc1335/108/52/0',
      '8b89a951/152/72/0',
      '92ab4ced/131/55/1',
      '49d6c3d1/69/29/1',
      '2e07823c/125/54/1',
      '53e13792/94/39/1',
      '11495465/131/63/0',
      '760c0659/291/113/2',
      '4aa48475/196/60/2',
      '419496c5/125/45/2',
      '727b27a3/211/89/1',
      'c1b8aa1c/291/150/0',
    ],
    displaced: [
      'b6d99ddb/152/62/1',
      '7582e4f2/85/32/1',
      '67179acc/125/54/1',
      '45cc1335/108/52/0',
      '8b89a951/152/72/0',
      '92ab4ced/131/55/1',
      '49d6c3d1/69/29/1',
      '2e07823c/125/54/1',
      '53e13792/94/39/1',
      '11495465/131/63/0',
      '6bcb85e1/291/137/1',
      '5ba0d488/196/73/1',
      '5183e73c/125/54/1',
      '609fd242/211/106/0',
      'c1b8aa1c/291/150/0',
    ],
  },
  catmark_cube_corner4: {
    bounds: [
      '09616bd1/291/235/0',
      '0365eac7/236/210/0',
      '4ebffa55/108/54/0',
      '3ab5d9b8/260/219/0',
      '09616bd1/291/235/0',
      'ccedd3e1/277/229/0',
      'ad04a61b/223/207/0',
      '4ebffa55/108/54/0',
      '98c5e4d7/245/213/0',
      'ccedd3e1/277/229/0',
      '9037237b/501/291/1',
      '0cc50929/308/222/1',
      'b905cc5c/108/45/1',
      '956baef6/368/269/0',
      '7533ec11/501/333/0',
    ],
    samples: [
      '4866d606/129/76/0',
      'b5e7d2c9/68/40/0',
      '4ebffa55/108/54/0',
      'be63caca/94/55/0',
      '4866d606/129/76/0',
      'c4361b39/109/53/1',
      '2cc7a9c1/57/27/1',
      '5eaf4acc/108/45/1',
      '6ba9e6ad/78/36/1',
      'f604c6a2/109/64/0',
      '4a5097e4/276/137/2',
      '2ebc077c/174/73/2',
      'c05eefc5/108/36/2',
      '57f7be31/196/126/0',
      '9fa3598d/276/178/0',
    ],
    displaced: [
      '4866d606/129/76/0',
      'b5e7d2c9/68/40/0',
      '4ebffa55/108/54/0',
      'be63caca/94/55/0',
      '4866d606/129/76/0',
      'c4361b39/109/53/1',
      '2cc7a9c1/57/27/1',
      '5eaf4acc/108/45/1',
      '6ba9e6ad/78/36/1',
      'f604c6a2/109/64/0',
      '4a5c6f1c/276/161/1',
      '818f5430/174/85/1',
      'b905cc5c/108/45/1',
      '57f7be31/196/126/0',
      '9fa3598d/276/178/0',
    ],
  },
  catmark_chaikin1: {
    bounds: [
      '1ca68f8d/887/625/0',
      '98e9d5cc/460/317/0',
      '6249e87b/372/198/0',
      'f67ef4df/636/444/0',
      '1ca68f8d/887/625/0',
      'd9de1deb/797/557/0',
      'b2f74216/414/283/0',
      'df603964/369/198/0',
      '10ad07e6/570/397/0',
      'd9de1deb/797/557/0',
      'e32dee37/1645/565/9',
      '74101a76/1018/299/9',
      'e811ec2c/396/117/9',
      '0afd09bc/1295/486/7',
      '8f48fb86/1645/1106/0',
    ],
    samples: [
      '9edc67a0/197/118/5',
      '80a9e4b7/157/73/5',
      'cc16b484/257/138/5',
      '8bd6db93/150/94/4',
      'ba208426/197/148/0',
      '116c835f/189/105/4',
      '609ddd53/128/62/4',
      '071360ca/254/137/4',
      '9184bfd1/139/97/0',
      '2136002d/189/129/0',
      '880c31fd/430/166/12',
      '2d3c3d79/534/114/12',
      'd5277bc9/352/90/12',
      'bb44a10a/308/119/12',
      '0bcf30fb/430/334/0',
    ],
    displaced: [
      '9edc67a0/197/118/5',
      '80a9e4b7/157/73/5',
      'cc16b484/257/138/5',
      '8bd6db93/150/94/4',
      'ba208426/197/148/0',
      '116c835f/189/105/4',
      '609ddd53/128/62/4',
      '071360ca/254/137/4',
      '9184bfd1/139/97/0',
      '2136002d/189/129/0',
      '06126ec8/430/249/7',
      '214d368a/534/185/7',
      '57b934b0/352/135/7',
      '08677e3b/308/194/5',
      '0bcf30fb/430/334/0',
    ],
  },
  catmark_dart_edgecorner: {
    bounds: [
      '249a3840/256/135/0',
      'b3453a54/139/74/0',
      'fcceadee/307/138/0',
      'df1eba83/184/98/0',
      '249a3840/256/135/0',
      'cf1ef132/213/110/0',
      'd818da27/120/58/0',
      '2caa7d30/273/130/0',
      '66cbafa0/161/80/0',
      'cf1ef132/213/110/0',
      '0aa5bdce/317/154/1',
      '7b7ba46f/262/106/1',
      '69070262/344/135/1',
      '2d3b9014/229/114/1',
      'e22dcec6/317/162/0',
    ],
    samples: [
      'dd9f4be7/159/95/0',
      '9dc8b6b2/101/52/0',
      '9b2c5f18/213/126/0',
      'bed880c6/122/71/0',
      'dd9f4be7/159/95/0',
      'aa87d0d5/118/80/0',
      '37ac1667/76/44/0',
      'c8b6fe6d/160/110/0',
      'df95b9b1/94/60/0',
      'aa87d0d5/118/80/0',
      '6de35a97/187/67/7',
      'cc9c5a1c/256/61/7',
      '4381e738/233/78/7',
      'd6c5d365/139/63/4',
      '75233c1c/187/110/0',
    ],
    displaced: [
      'dd9f4be7/159/95/0',
      '9dc8b6b2/101/52/0',
      '9b2c5f18/213/126/0',
      'bed880c6/122/71/0',
      'dd9f4be7/159/95/0',
      'aa87d0d5/118/80/0',
      '37ac1667/76/44/0',
      'c8b6fe6d/160/110/0',
      'df95b9b1/94/60/0',
      'aa87d0d5/118/80/0',
      '75233c1c/187/110/0',
      '7194737a/256/107/0',
      'dfdd16b2/233/132/0',
      '7c608fd0/139/82/0',
      '75233c1c/187/110/0',
    ],
  },
  catmark_val2_back2back: {
    bounds: [
      '5587e537/166/58/0',
      'b0625847/94/32/0',
      '2d194265/148/68/0',
      'aeafe76b/126/44/0',
      '5587e537/166/58/0',
      '4765d91b/138/50/0',
      'b9aef4a5/76/28/0',
      'a1be1885/148/64/0',
      'caa02305/104/36/0',
      '4765d91b/138/50/0',
      'b1011388/273/76/4',
      '9fc51ee9/144/36/4',
      '7b787e25/148/36/4',
      '84adad2c/199/48/4',
      'dba916e8/273/120/0',
    ],
    samples: [
      '0523a4a9/124/48/0',
      '7a408317/74/26/0',
      'f8300df5/148/58/0',
      '610c0027/90/32/0',
      '0523a4a9/124/48/0',
      'eaf5c695/106/38/0',
      'c1078d45/64/20/0',
      '7232f9f5/140/54/0',
      '8d2c17b7/80/30/0',
      'eaf5c695/106/38/0',
      '79525975/204/50/4',
      '631804e8/111/26/4',
      '7b787e25/148/36/4',
      '4fa57994/149/36/4',
      '05306265/204/84/0',
    ],
    displaced: [
      '0523a4a9/124/48/0',
      '7a408317/74/26/0',
      'f8300df5/148/58/0',
      '610c0027/90/32/0',
      '0523a4a9/124/48/0',
      'eaf5c695/106/38/0',
      'c1078d45/64/20/0',
      '7232f9f5/140/54/0',
      '8d2c17b7/80/30/0',
      'eaf5c695/106/38/0',
      '05306265/204/84/0',
      'eb82db78/111/44/0',
      'f52ff705/148/72/0',
      'c5c88d54/149/60/0',
      '05306265/204/84/0',
    ],
  },
  catmark_xord_boundary: {
    bounds: [
      'dbf5d744/1665/1132/0',
      '2b0b8481/1085/811/0',
      'be4014ab/518/162/0',
      '0ad363e7/1422/1032/0',
      'dbf5d744/1665/1132/0',
      '1f6d15d0/1517/1090/0',
      '8610f035/879/655/0',
      'dc1aaaa8/497/162/0',
      'd889684a/1232/913/0',
      '1f6d15d0/1517/1090/0',
      '59946759/1867/699/7',
      '6b11c65c/1340/529/7',
      'cad0b09c/522/99/7',
      'fde3c8b6/1660/727/6',
      'f20e2319/1867/1147/0',
    ],
    samples: [
      '028ae636/214/183/0',
      '45268d35/140/96/0',
      '16380875/210/162/0',
      '93ce6d24/165/132/0',
      '028ae636/214/183/0',
      '208d5b2f/190/36/13',
      '3f887cd3/121/19/13',
      'a0fce26c/224/45/13',
      '1f35db63/148/86/3',
      'f0f8c4c9/190/144/0',
      '96acc9ed/367/135/8',
      'adb7cb50/303/70/8',
      '95ddf2e6/323/90/8',
      'c3c8663f/267/105/7',
      'e051b3be/367/248/0',
    ],
    displaced: [
      '028ae636/214/183/0',
      '45268d35/140/96/0',
      '16380875/210/162/0',
      '93ce6d24/165/132/0',
      '028ae636/214/183/0',
      '208d5b2f/190/36/13',
      '3f887cd3/121/19/13',
      'a0fce26c/224/45/13',
      '1f35db63/148/86/3',
      'f0f8c4c9/190/144/0',
      'e051b3be/367/248/0',
      '7d536c58/303/136/0',
      '069fcf26/323/162/0',
      'afe5d042/267/178/0',
      'e051b3be/367/248/0',
    ],
  },
};

describe.each(CAGES)('%s: the factors of every path and variant, three cameras', (name, make) => {
  it.each(['bounds', 'samples', 'displaced'] as const)('%s', (path) => {
    const got = digests(make(), path);
    if (process.env.CCSUBDIV_PRINT_DIGESTS === '1') console.log(`${name} ${path}: ${JSON.stringify(got)}`);
    expect(got).toEqual(EXPECTED[name]?.[path]);
  });
});
