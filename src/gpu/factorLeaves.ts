/**
 * The leaf cells the adaptive factors measure, as one flat table for the GPU (adaptive-factors.wgsl
 * `leafPatches`, `leafEstimates`, then `edgeFactors` and `faceFactors` combining their results).
 * The cell trees depend on the plan only, not on the camera, so the walk of every ptex face's
 * regions down to their leaves (tess/factors.ts cellLeaves, the walk the bound's face and side
 * measures take) is done here once: a thread per leaf then measures it, each kind of leaf in a
 * dispatch of its own (a stored patch on its projected net, a ring sector on its ring's patches'
 * nets, a cell with no net on its samples: no thread runs another kind's code), and a face's or an edge's thread reads its
 * leaves' results in walk order — the same numbers, combined in the same order, as a walk per face
 * and per side would give.
 *
 * A leaf on a ptex face's local side k is on that side's walk (a side's walk keeps exactly the
 * face walk's leaves that touch it, in the same order), unless a region's walk stopped at
 * MAX_CELL_LEAVES: then that region's side walk is added after its leaves as side-only entries,
 * and its face leaves lose that side, so that every side still reads the side walk's leaves.
 *
 * The leaves that are no stored patch come in two lists: the ring sectors, bounded on the nets of
 * their ring's regular patches (`leafRings`), and the cells with no net (inner cells, split cells
 * clipped at LEAF_CELLS), estimated from a grid of samples whose border and middle lines are
 * their sides' samples too (`leafEstimates`).
 *
 * Layout (u32 words): a header (LEAF_HEADER words: the offset of the records, of the patch list
 * and its length, of the estimate list and its length, the number of leaves, of the ring list
 * and its length), the first leaf of every ptex face (numPtex + 1, from
 * LEAF_HEADER), then LEAF_WORDS words per leaf (cell id, N, x, y, ptex, flags: bits 0–3 on side
 * k, bit 4 on the face walk; then its results, written per frame: LEAF_RESULTS in
 * adaptive-factors.wgsl), the patch leaves' indices, the estimate leaves' indices, the ring leaves'.
 */
import type { Plan } from '../plan/plan.js';
import type { Descent } from '../plan/descent.js';
import { CellKind } from '../plan/records.js';
import { MAX_CELL_LEAVES, cellLeaves } from '../tess/factors.js';
import type { TessLayout } from '../tess/uniform.js';
import { LEAF_TABLE } from './layout.js';
import type { Level } from '../topology/level.js';

/** Header words; words per leaf: 8 static (cell, N, x, y, ptex, flags, 2 unused), 12 results; flag: on its ptex face's walk. */
const { HEADER: LEAF_HEADER, WORDS: LEAF_WORDS, ON_FACE: LEAF_ON_FACE } = LEAF_TABLE;

/** The factor leaf table of a plan (layout in the header above). */
export function factorLeafTable(plan: Plan, base: Level, layout: TessLayout, descent: Descent): Uint32Array<ArrayBuffer> {
  const numPtex = plan.ptexDepth.length;
  const leaves: number[] = [];
  const ptexStart = new Uint32Array(numPtex + 1);
  const full = new Int32Array(4 * MAX_CELL_LEAVES);
  const side = new Int32Array(4 * MAX_CELL_LEAVES);
  const ptexUsed = new Uint8Array(numPtex);
  for (let f = 0; f < base.numFaces; f++) {
    if (!layout.faceUsed[f]) continue;
    for (let p = plan.facePtexOffset[f]!; p < plan.facePtexOffset[f + 1]!; p++) ptexUsed[p] = 1;
  }
  const touches = (N: number, x: number, y: number) =>
    (y === 0 ? 1 : 0) | (x === N - 1 ? 2 : 0) | (y === N - 1 ? 4 : 0) | (x === 0 ? 8 : 0);
  for (let p = 0; p < numPtex; p++) {
    ptexStart[p] = leaves.length / 6;
    if (!ptexUsed[p]) continue;
    const N = 1 << plan.ptexDepth[p]!;
    for (let r = 0; r < N * N; r++) {
      const x = r % N;
      const y = Math.floor(r / N);
      const root = descent.regionCell[plan.ptexRegionOffset[p]! + r]!;
      const count = cellLeaves(descent, root, N, x, y, -1, full);
      const first = leaves.length / 6;
      for (let l = 0; l < count; l++) {
        const [c, n, cx, cy] = [full[4 * l]!, full[4 * l + 1]!, full[4 * l + 2]!, full[4 * l + 3]!];
        leaves.push(c, n, cx, cy, p, LEAF_ON_FACE | touches(n, cx, cy));
      }
      // Each side of the ptex face this region is on: its walk must be the face walk's leaves on it.
      for (let k = 0; k < 4; k++) {
        if (!(touches(N, x, y) & (1 << k))) continue;
        const sideCount = cellLeaves(descent, root, N, x, y, k, side);
        const onSide: number[] = [];
        for (let l = 0; l < count; l++) if (leaves[6 * (first + l) + 5]! & (1 << k)) onSide.push(l);
        let same = onSide.length === sideCount;
        for (let i = 0; same && i < sideCount; i++) {
          for (let w = 0; w < 4; w++) if (side[4 * i + w] !== full[4 * onSide[i]! + w]) same = false;
        }
        if (same) continue;
        // A walk stopped at MAX_CELL_LEAVES: side k reads the side walk's own leaves instead.
        for (const l of onSide) leaves[6 * (first + l) + 5] = leaves[6 * (first + l) + 5]! & ~(1 << k);
        for (let i = 0; i < sideCount; i++) leaves.push(side[4 * i]!, side[4 * i + 1]!, side[4 * i + 2]!, side[4 * i + 3]!, p, 1 << k);
      }
    }
  }
  const numLeaves = leaves.length / 6;
  ptexStart[numPtex] = numLeaves;
  const patches: number[] = [];
  const estimates: number[] = [];
  const rings: number[] = [];
  for (let l = 0; l < numLeaves; l++) {
    const kind = descent.cells[leaves[6 * l]!];
    (kind === CellKind.Patch ? patches : kind === CellKind.Ring ? rings : estimates).push(l);
  }
  const records = LEAF_HEADER + numPtex + 1;
  const patchList = records + LEAF_WORDS * numLeaves;
  const estimateList = patchList + patches.length;
  const ringList = estimateList + estimates.length;
  const table = new Uint32Array(ringList + rings.length);
  table.set([records, patchList, patches.length, estimateList, estimates.length, numLeaves, ringList, rings.length]);
  table.set(ptexStart, LEAF_HEADER);
  for (let l = 0; l < numLeaves; l++) {
    for (let w = 0; w < 6; w++) table[records + LEAF_WORDS * l + w] = leaves[6 * l + w]! >>> 0;
  }
  table.set(patches, patchList);
  table.set(estimates, estimateList);
  table.set(rings, ringList);
  return table;
}
