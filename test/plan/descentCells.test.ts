/**
 * The descent's variable-length cell records (plan/descent.ts `cellSize`): walked record by
 * record with the size function, `cells` holds only well-formed records, back to back to its
 * end; every child and every region root is the offset of a record start, and every record is
 * reached (a root or a child), so the allocation and the size function agree.
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { CellKind, type Descent, RING_STRIDE, cellSize, compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

const sharedMeshes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes');
const cages: [string, () => Cage][] = Object.entries(BUILTIN_CAGES).map(([name, make]) => [`built-in ${name}`, make]);
for (const d of ['opensubdiv', 'models']) {
  const dir = join(sharedMeshes, d);
  if (!existsSync(dir)) continue;
  for (const f of readdirSync(dir).sort()) {
    // The valence-360 non-manifold pole takes a minute to compile (test/eval/descent.test.ts); the
    // large models are Big Guy's kind of cage again.
    if (!f.endsWith('.obj') || f === 'catmark_nonman_quadpole360.obj' || (d === 'models' && f !== 'bigguy.obj')) continue;
    const file = join(dir, f);
    cages.push([`${d}/${f}`, () => parseObj(readFileSync(file, 'utf8'), { file }).cage]);
  }
}

interface Census {
  /** Records per kind, splits with and without the short cut apart. */
  patch: number;
  inner: number;
  ring: number;
  split: number;
  splitShortCut: number;
}

/**
 * Walks `d.cells` record by record with `size` and checks every record (see the file comment):
 * the problems found (the first 20), and how many records of each kind.
 */
function walkCells(d: Descent, size: (kind: number, mask: number) => number = cellSize): { problems: string[]; census: Census } {
  const cells = d.cells;
  const numPatches = d.patchSharpnessOffsets.length;
  const numRings = d.rings.length / RING_STRIDE;
  const numPoints = d.ringPointBase; // cells name plan and derived points, never ring points
  const problems: string[] = [];
  const fail = (what: string) => {
    if (problems.length < 20) problems.push(what);
  };
  const starts = new Set<number>();
  const children: number[] = [];
  const census: Census = { patch: 0, inner: 0, ring: 0, split: 0, splitShortCut: 0 };
  const isPoint = (p: number) => p >= 0 && p < numPoints;
  let c = 0;
  while (c < cells.length) {
    const kind = cells[c]!;
    if (kind !== CellKind.Patch && kind !== CellKind.Split && kind !== CellKind.Inner && kind !== CellKind.Ring) {
      fail(`cell ${c}: kind ${kind}`);
      break; // the walk has lost the record starts
    }
    const mask = kind === CellKind.Split ? cells[c + 5]! : 0;
    const n = size(kind, mask);
    if (c + n > cells.length) fail(`cell ${c}: ${n} words run past the end (${cells.length})`);
    starts.add(c);
    const w = (k: number) => cells[c + k]!;
    if (kind === CellKind.Patch) {
      census.patch++;
      if (!(w(1) >= 0 && w(1) < numPatches)) fail(`patch cell ${c}: patch ${w(1)}`);
    } else if (kind === CellKind.Inner) {
      census.inner++;
      // A Gregory patch's 20 consecutive points (word 13) and its corner bits (word 1), or else
      // the corners' limit points.
      if (w(13) >= 0) {
        if (!isPoint(w(13)) || !isPoint(w(13) + 19)) fail(`inner cell ${c}: Gregory points ${w(13)}..+19`);
        if (!(w(1) >= 0 && w(1) < 16)) fail(`inner cell ${c}: vanishing-corner bits ${w(1)}`);
        for (let k = 2; k <= 12; k++) if (w(k) !== -1) fail(`inner cell ${c}: word ${k} is ${w(k)} beside a Gregory patch`);
      } else for (let k = 1; k <= 4; k++) if (!isPoint(w(k))) fail(`inner cell ${c}: corner point ${w(k)}`);
    } else if (kind === CellKind.Ring) {
      census.ring++;
      const ring = w(1);
      if (!(ring >= 0 && ring < numRings)) fail(`ring cell ${c}: ring ${ring}`);
      else if (!(w(2) >= 0 && w(2) < d.rings[RING_STRIDE * ring]!)) fail(`ring cell ${c}: sector ${w(2)}`); // below the valence
      if (!(w(3) >= 0 && w(3) < 4)) fail(`ring cell ${c}: EV corner ${w(3)}`);
    } else {
      if (!(mask >= 0 && mask < 16)) fail(`split cell ${c}: mask ${mask}`);
      for (let q = 1; q <= 4; q++) children.push(w(q));
      if (mask === 0) census.split++;
      else {
        census.splitShortCut++;
        for (let k = 0; k < 4; k++) if (!isPoint(w(6 + k))) fail(`split cell ${c}: corner limit point ${w(6 + k)}`);
        for (let k = 0; k < 4; k++) {
          // Tangents only at short-cut corners, both or neither.
          const t1 = w(10 + 2 * k);
          const t2 = w(11 + 2 * k);
          const ok = (mask >> k) & 1 && t1 >= 0 ? isPoint(t1) && isPoint(t2) : t1 === -1 && t2 === -1;
          if (!ok) fail(`split cell ${c}: corner ${k} tangents ${t1}, ${t2}`);
        }
      }
    }
    c += n;
  }
  if (c !== cells.length) fail(`the records end at ${c}, cells at ${cells.length}`);
  // Children and roots point at record starts; every record is one of them.
  const reached = new Set<number>();
  for (const child of children) {
    if (!starts.has(child)) fail(`child ${child} is not a record start`);
    reached.add(child);
  }
  for (const root of d.regionCell) {
    if (root < 0) continue;
    if (!starts.has(root)) fail(`root ${root} is not a record start`);
    reached.add(root);
  }
  if (reached.size !== starts.size) fail(`${starts.size - reached.size} records are neither a root nor a child`);
  return { problems, census };
}

test('cellSize: the words each kind needs', () => {
  expect(cellSize(CellKind.Patch)).toBe(2);
  expect(cellSize(CellKind.Inner)).toBe(14);
  expect(cellSize(CellKind.Ring)).toBe(4);
  expect(cellSize(CellKind.Split, 0)).toBe(6);
  for (let mask = 1; mask < 16; mask++) expect(cellSize(CellKind.Split, mask)).toBe(18);
  expect(() => cellSize(0)).toThrow();
  expect(() => cellSize(-1)).toThrow();
});

test('the shared shapes are there', () => {
  expect(cages.length).toBeGreaterThan(Object.keys(BUILTIN_CAGES).length);
});

describe('descent cells: variable-length records walked by cellSize', () => {
  test.each(cages.flatMap(([name, make]) => [8, 3].map((finestLevel) => [name, finestLevel, make] as const)))(
    '%s, finest level %i',
    { timeout: 120_000 },
    (_name, finestLevel, make) => {
      const d = compileDescent(buildPlan(make(), { finestLevel }));
      expect(walkCells(d).problems).toEqual([]);
    },
  );

  // A shape with every kind of record at finest level 3, splits with short cuts included (a
  // smooth EV next to another irregular vertex: no clean ring).
  const allKinds = join(sharedMeshes, 'opensubdiv', 'catmark_gregory_test4.obj');
  test.skipIf(!existsSync(allKinds))('every kind and size is there, and a size function that disagrees is caught', () => {
    const cage = parseObj(readFileSync(allKinds, 'utf8'), { file: allKinds }).cage;
    const d = compileDescent(buildPlan(cage, { finestLevel: 3 }));
    const { problems, census } = walkCells(d);
    expect(problems).toEqual([]);
    for (const k of Object.keys(census) as (keyof Census)[]) expect(census[k], k).toBeGreaterThan(0);
    // The walk finds records the allocation did not make: the old fixed stride, or a split
    // without short cuts read as a full one.
    expect(walkCells(d, () => 18).problems).not.toEqual([]);
    expect(walkCells(d, (kind, mask) => (kind === CellKind.Split ? 18 : cellSize(kind, mask))).problems).not.toEqual([]);
    expect(walkCells(d, (kind, mask) => (kind === CellKind.Ring ? 5 : cellSize(kind, mask))).problems).not.toEqual([]);
  });
});
