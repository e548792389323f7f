/**
 * Line regions: where the GPU's uniform writer evaluates a quad's ptex face by lines of a
 * patch (tessellate.wgsl writeInteriorPoints; DescentEvaluator.patchLineReduce) rather than
 * sample by sample down the cell tree.
 *
 * A quad ptex face of region depth D ≤ 2 splits into 2^L × 2^L line regions. Each is a stored
 * patch or none (point by point). L = D, and line region (x, y) is region (x, y) when that
 * region's root cell is a patch — unless one of its regions is a ring cell and D ≤ 1: then
 * L = D + 1, each region's four quarters are line regions, a patch region's quarters are that
 * patch (a quarter of its domain: `shift` 1), and a ring cell's three quarters away from its EV
 * are the regular patches of the ring's block 1 there — the patches the ring walk
 * (evaluatePtex) evaluates in them — stored here as patches of their own (16 ring point ids,
 * no sharpness). The quarter at the EV stays point by point. On Big Guy, Suzanne and Monster
 * Frog that takes three quarters of the ring sections (13–21 % of the ptex area) from the ring
 * walk to lines.
 *
 * The sub-faces of a triangle or n-gon (up to 8 sides) share one line depth, their deepest
 * region depth when that is at most 1 (a shallower sub-face's region spans 2 × 2 line regions):
 * the writer marks a face's line regions in one 32-bit mask, sub-faces × 4^L of them. Their
 * ring cells stay point by point.
 */
import { Growable } from './growable.js';
import type { Plan } from './plan.js';
import { CellKind, type Descent, LINE_DEPTH, NO_LINES, RING_STRIDE } from './records.js';
import { QUADRANT_CORNER, ringBlockSize, ringPatchLattice, ringSlotAround } from './sectorRing.js';

export { LINE_DEPTH, NO_LINES };

export interface LineRegions {
  /** Per ptex face: its line depth L (NO_LINES: none) and the first of its 4^L entries in `entries`. */
  lineRegions: Uint32Array;
  /** Per line region: (patch id << 1) | shift, shift 1 when the patch spans the region's parent (2 × 2 of them); −1: none. */
  entries: Int32Array;
  /** Patch id of the first ring block patch; per ring block patch, its ring (the GPU moves each ring's points: points.ts ringLayout). */
  ringPatchFirst: number;
  ringPatchRing: Uint32Array;
}

/**
 * The line regions of every ptex face, from the descent's cells and rings (records.ts). The
 * rings' block patches are appended to the patches the descent adds to the plan's
 * (`patchPoints`, its table being built, numbered on from the plan's patches, grown in place
 * rather than copied; `addSharpness` appends a patch's four line sharpnesses).
 */
export function compileLineRegions(
  plan: Plan,
  d: Pick<Descent, 'cells' | 'regionCell' | 'rings' | 'ringPointBase'>,
  patchPoints: Growable<Int32ArrayConstructor>,
  addSharpness: (sharp: Float32Array) => void,
): LineRegions {
  const nPtex = plan.ptexDepth.length;
  const lineRegions = new Uint32Array(2 * nPtex);
  const entries = new Growable(Int32Array);
  const ringPatchRing = new Growable(Uint32Array);
  const ringPatchFirst = plan.patchSharpnessOffsets.length + patchPoints.length / 16;
  const smooth = new Float32Array(4);
  const lattice = new Int32Array(32);
  const nFaces = plan.facePtexOffset.length - 1;
  for (let f = 0; f < nFaces; f++) {
    const p0 = plan.facePtexOffset[f]!;
    const subs = plan.facePtexOffset[f + 1]! - p0;
    const quad = subs === 1 && plan.ptexRootLevel[p0] === 0;
    // The face's line depth: a quad's region depth, one more next to a ring cell (its quarters);
    // the sub-faces' deepest depth. NO_LINES past LINE_DEPTH (a quad), 1 or 8 sub-faces (the rest).
    let L = 0;
    for (let c = 0; c < subs; c++) L = Math.max(L, plan.ptexDepth[p0 + c]!);
    if (quad && L < LINE_DEPTH) {
      const n = 1 << L;
      for (let r = 0; r < n * n; r++) {
        const c = rootOf(p0, r % n, (r / n) | 0);
        if (c >= 0 && d.cells[c] === CellKind.Ring) {
          L++;
          break;
        }
      }
    }
    const lines = quad ? L <= LINE_DEPTH : subs > 1 && subs <= 8 && L <= 1;
    for (let k = 0; k < subs; k++) {
      const p = p0 + k;
      lineRegions[2 * p + 1] = entries.length;
      lineRegions[2 * p] = lines ? L : NO_LINES;
      if (!lines) continue;
      const m = 1 << L;
      const shift = L - plan.ptexDepth[p]!;
      for (let y = 0; y < m; y++) {
        for (let x = 0; x < m; x++) {
          entries.push(lineEntry(p, x, y, shift, quad));
        }
      }
    }
  }
  /** Line region (x, y) of ptex face p, `shift` levels below its regions. */
  function lineEntry(p: number, x: number, y: number, shift: number, quad: boolean): number {
    const c = rootOf(p, x >> shift, y >> shift);
    let entry = -1;
    if (c >= 0 && d.cells[c] === CellKind.Patch) entry = (d.cells[c + 1]! << 1) | shift;
    else if (c >= 0 && d.cells[c] === CellKind.Ring && shift === 1 && quad) {
      const qx = x & 1;
      const qy = y & 1;
      const k0 = d.cells[c + 3]!;
      const R = RING_STRIDE * d.cells[c + 1]!;
      const ringN = d.rings[R]!;
      // Block 1 exists (the walk reaches it) and the quarter is not the EV's.
      if (QUADRANT_CORNER[qy * 2 + qx] !== k0 && d.rings[R + 2]! > 1) {
        const i = d.cells[c + 2]!;
        const im = i === 0 ? ringN - 1 : i - 1;
        const ip = i + 1 === ringN ? 0 : i + 1;
        const ip2 = ip + 1 === ringN ? 0 : ip + 1;
        const first = d.ringPointBase + d.rings[R + 4]! + ringBlockSize(ringN);
        ringPatchLattice(k0, qx, qy, lattice);
        for (let g = 0; g < 16; g++) patchPoints.push(first + ringSlotAround(i, im, ip, ip2, lattice[2 * g]!, lattice[2 * g + 1]!));
        ringPatchRing.push(d.cells[c + 1]!);
        addSharpness(smooth);
        entry = (ringPatchFirst + ringPatchRing.length - 1) << 1;
      }
    }
    return entry;
  }
  function rootOf(p: number, x: number, y: number): number {
    return d.regionCell[plan.ptexRegionOffset[p]! + y * (1 << plan.ptexDepth[p]!) + x]!;
  }
  return {
    lineRegions,
    entries: entries.take(),
    ringPatchFirst,
    ringPatchRing: ringPatchRing.take(),
  };
}
