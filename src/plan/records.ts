/**
 * The descent's record format: what plan/descent.ts writes, plan/lineRegions.ts and the CPU
 * mirror (eval/descentEval.ts) read, and the shaders read from the plan table (src/gpu/layout.ts
 * hands the constants to scripts/wgsl.mjs, which declares them in WGSL: evaluate.wgsl's
 * CELL_*, RING_*, tessellate.wgsl's NO_LINES, LINE_DEPTH).
 *
 * A leaf module: no imports, so that descent.ts and lineRegions.ts both depend on it instead of
 * on each other, and so that scripts/wgsl.mjs can load it without a TypeScript loader.
 */

/** Cell kinds: the first word of each cell record in `Descent.cells`. */
export const CellKind = { Patch: 1, Split: 2, Inner: 3, Ring: 4 } as const;

/**
 * Cell records in `Descent.cells`, back to back, each only as long as its kind needs (int32
 * words); a cell id is the word offset of its record (−1: no cell):
 * - patch (2): [kind, patch id]
 * - inner (14): [kind, limit point of corner 0, 1, 2, 3, then per corner k its two one-sided
 *   limit tangent points (toward corner k + 1, toward k − 1; −1, −1 where it has none), then
 *   the first of the 20 consecutive points of the cell's Gregory patch (plan/gregoryMasks.ts;
 *   word 1 is then the bits of its corners whose tangents vanish, gregoryMasks.ts
 *   vanishingCorners, and words 2..12 are −1), or −1 where it has none (a corner whose faces are not all quads:
 *   then bilinear between the limit points)]
 * - split (6, or 18 when the mask is not 0): [kind, child of quadrant 0..3 (qy·2 + qx), corner
 *   mask (bit k: the exact short cut applies at corner k), then only when the mask is not 0 the
 *   limit point of corner 0..3 and per corner k its two one-sided limit tangent points (or −1, −1)].
 * - ring (4): [kind, ring id, sector, the EV's corner in the cell's face] — a sector of a smooth
 *   irregular ring (plan/sectorRing.ts), iterated in closed form, no tables below it.
 *
 * Words of a record of `kind` (for a split, with corner mask `mask`): walk `cells` record by
 * record with `c += cellSize(cells[c], cells[c + 5])` (the second argument is read only for a
 * split).
 */
export function cellSize(kind: number, mask = 0): number {
  switch (kind) {
    case CellKind.Patch:
      return 2;
    case CellKind.Inner:
      return 14;
    case CellKind.Ring:
      return 4;
    case CellKind.Split:
      return mask === 0 ? 6 : 18;
    default:
      throw new Error(`cellSize: unknown cell kind ${kind}`);
  }
}

/**
 * Words per ring (`Descent.rings`): valence n, level of its first block, blocks (levels
 * first..finest; 1 when the first is the finest), first source (`ringSources`: 6n + 1 point
 * ids in sector order), first point (relative to `ringPointBase`), first thread
 * (`ringThreads`), then as float32 bits cos θ, sin θ (θ = 2π/n) and the tangent masks' face
 * scale (plan/limitMasks.ts), so that no shader needs trigonometry (WGSL's cos is only good
 * to 2⁻¹¹). A ring's points: per block 12n + 1 (plan/sectorRing.ts `ringSlot`), then the
 * extra points the cells read: the EV's limit point at the first and at the last block, its
 * unit limit normal at the first, then per sector the limit points of e_i = (1,0) and
 * f_i = (1,1) at the first block and at the last (4n), then per sector the unit limit normals
 * of e_i and f_i at the last block (2n), then per sector the 20 points of its innermost
 * cell's Gregory patch (20n: ringSectorGregory), the cell's corners from the EV on.
 */
export const RING_STRIDE = 9;
/** Offset (from a ring's first extra point) of its unit limit normal: a direction, not a position. */
export const RING_NORMAL_SLOT = 2;
/** Offset of the per-sector limit points (4 per sector); the per-sector normals follow them (ringSectorNormal). */
export const RING_SECTOR_LIMITS = 3;
/** Offset (from a ring's first extra point) of the unit limit normal of sector i's e_i (slot 0) or f_i (slot 1) at the last block. */
export const ringSectorNormal = (n: number, i: number, slot: number): number => RING_SECTOR_LIMITS + 4 * n + 2 * i + slot;
/**
 * Offset (from a ring's first extra point) of sector i's innermost cell's Gregory patch at the
 * last block: 20 points, 5 per cell corner (P, Ep, Em, Fp, Fm), corner m the EV's m-th after it
 * (m = 0 the EV, 1 e_i, 2 f_i, 3 e_{i+1}).
 */
export const ringSectorGregory = (n: number, i: number): number => RING_SECTOR_LIMITS + 6 * n + 20 * i;

/** Line depth of a ptex face without line regions (a deep face, or a sub-face of a triangle or n-gon). */
export const NO_LINES = 255;
/** Deepest line depth (plan/lineRegions.ts). */
export const LINE_DEPTH = 2;

export interface Descent {
  /** Points [0, numPlanPoints) are the plan's points (stencils over the cage and earlier plan points). */
  numPlanPoints: number;
  /** The plan's waves (Plan.pointWaveOffsets): the GPU's first dispatches, before the derived points' waves. */
  planWaveOffsets: Uint32Array;
  /** Derived point numPlanPoints + i = Σ pointWeights · points[pointSources] over its CSR range. */
  pointOffsets: Uint32Array;
  pointSources: Uint32Array;
  pointWeights: Float64Array;
  /** Derived point ranges per wave (relative to numPlanPoints): wave w reads only earlier waves. */
  waveOffsets: Uint32Array;
  /**
   * All patches: the plan's first (same ids), then the descent's. 16 point ids (−1 where
   * unused) and where its 4 line sharpnesses start in `patchSharpnessRows` (distinct fours,
   * the plan's first, as Plan.patchSharpnessRows). Where the descent adds no patch (or no new
   * four) these are the plan's own arrays, not copies (compileDescent): read-only, as every
   * table here.
   */
  patchPoints: Int32Array;
  patchSharpnessOffsets: Uint32Array;
  patchSharpnessRows: Float32Array;
  /** Cell records, variable-length (see cellSize); a cell id is its record's word offset. */
  cells: Int32Array;
  /** Per region: its root cell (word offset in `cells`), or −1 (no surface). */
  regionCell: Int32Array;
  /**
   * Per ptex face: line depth (NO_LINES: none) and first entry; per line region:
   * (patch << 1) | shift, or −1 (lineRegions.ts).
   */
  lineRegions: Uint32Array;
  lineEntries: Int32Array;
  /**
   * Patches from ringPatchFirst on are rings' block patches (lineRegions.ts), of ring
   * ringPatchRing[pid − ringPatchFirst].
   */
  ringPatchFirst: number;
  ringPatchRing: Uint32Array;
  /** Smooth irregular rings, RING_STRIDE words each (see there). */
  rings: Uint32Array;
  ringSources: Uint32Array;
  /**
   * One entry (ring id) per sector thread, rings with more blocks first, so that step d of
   * the ring iteration (block d → d + 1) runs threads [0, ringStepThreads[d]).
   */
  ringThreads: Uint32Array;
  ringStepThreads: Uint32Array;
  /** Point id of the first ring point: numPlanPoints + derived points. */
  ringPointBase: number;
  numRingPoints: number;
  /**
   * Local meshes whose descent would pass the budget of derived points (MAX_MESH_POINTS) at the
   * plan's finest level: each is compiled whole to the finest level that fits (only
   * pathological neighbourhoods — non-manifold fans of hundreds of faces — get there).
   */
  truncatedMeshes: number;
  /**
   * The finest level of each local mesh (plan.finestLevel, or lower for a truncated mesh):
   * LimitEvaluator given it (LimitOptions.meshFinestLevel) evaluates the descent's surface.
   */
  meshFinestLevel: Uint8Array;
  /** Faces of the local meshes the compile extracted: its work, linear in the cage (and in valence). */
  extractedFaces: number;
}
