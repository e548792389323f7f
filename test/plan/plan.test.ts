/**
 * The patch plan (src/plan/): how base faces are split (FaceKind), what each region is
 * (RegionKind), the stencils of its points, and the counts `planStats` reports — on the
 * built-in cages, where every number can be worked out by hand, and on a few shared shapes.
 */
import { buildTopology } from '../../src/topology/build.js';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { BUILTIN_CAGES, creasedCubeCage, cubeCage, gridCage, pyramidCage, torusCage } from '../../src/mesh/builtin.js';
import type { Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { FaceKind, type Plan, RegionKind, buildPlan, patchLineSharpness, planBytes, planStats } from '../../src/plan/plan.js';
import { stencilEntryWeights } from '../../src/plan/stencils.js';
import { thrown } from '../helpers.js';

const shared = (name: string): Cage =>
  parseObj(readFileSync(fileURLToPath(new URL(`../../../shared/meshes/opensubdiv/${name}`, import.meta.url)), 'utf8')).cage;

const count = (a: ArrayLike<number>, x: number) => Array.from(a).filter((y) => y === x).length;

/** Region kinds of ptex face p. */
const regionsOf = (plan: Plan, p: number) => Array.from(plan.regionKind.subarray(plan.ptexRegionOffset[p]!, plan.ptexRegionOffset[p + 1]!));

/** Structural invariants every plan keeps. */
function expectWellFormed(plan: Plan, cage: Cage): void {
  const nF = cage.faceOffsets.length - 1;
  const nP = plan.ptexDepth.length;
  expect(plan.faceKind.length).toBe(nF);
  expect(plan.facePtexOffset.length).toBe(nF + 1);
  expect(plan.facePtexOffset[nF]).toBe(nP);
  for (let f = 0; f < nF; f++) {
    const n = cage.faceOffsets[f + 1]! - cage.faceOffsets[f]!;
    expect(plan.facePtexOffset[f + 1]! - plan.facePtexOffset[f]!).toBe(n === 4 ? 1 : n);
  }
  expect(plan.ptexRegionOffset.length).toBe(nP + 1);
  for (let p = 0; p < nP; p++) expect(plan.ptexRegionOffset[p + 1]! - plan.ptexRegionOffset[p]!).toBe(4 ** plan.ptexDepth[p]!);
  const nR = plan.regionKind.length;
  expect(plan.ptexRegionOffset[nP]).toBe(nR);
  expect([plan.regionLevel.length, plan.regionIndex.length, plan.regionLocalFace.length]).toEqual([nR, nR, nR]);
  const nPatches = plan.patchSharpnessOffsets.length;
  expect(plan.patchPoints.length).toBe(16 * nPatches);
  // Line sharpnesses: fours stored once each, every patch's offset at the start of one.
  const rows = plan.patchSharpnessRows;
  expect(rows.length % 4).toBe(0);
  const distinct = new Set<string>();
  for (let o = 0; o < rows.length; o += 4) distinct.add(Array.from(rows.subarray(o, o + 4)).join());
  expect(distinct.size).toBe(rows.length / 4);
  for (const o of plan.patchSharpnessOffsets) expect(o % 4 === 0 && o < rows.length).toBe(true);
  const nPoints = plan.stencilOffsets.length - 1;
  const nLocal = plan.localCenter.length;
  for (let r = 0; r < nR; r++) {
    const k = plan.regionKind[r]!;
    if (k === RegionKind.Patch) expect(plan.regionIndex[r]).toBeLessThan(nPatches);
    if (k === RegionKind.Ring || k === RegionKind.Local) {
      const m = plan.regionIndex[r]!;
      expect(m).toBeLessThan(nLocal);
      expect(plan.regionLocalFace[r]).toBeLessThan(plan.localFaceOffsets[m + 1]! - plan.localFaceOffsets[m]!);
      expect(k === RegionKind.Ring ? plan.localCenter[m]! >= 0 : plan.localAnchor[m]! >= 0).toBe(true);
    }
  }
  // Every patch's four corner points exist; the others are either points or −1.
  for (let i = 0; i < plan.patchPoints.length; i++) {
    const g = plan.patchPoints[i]!;
    expect(g >= -1 && g < nPoints).toBe(true);
    if ([5, 6, 9, 10].includes(i % 16)) expect(g).toBeGreaterThanOrEqual(0);
  }
  for (const p of plan.localVertexPoints) expect(p).toBeLessThan(nPoints);
  expect(plan.stencilWeightOffsets.length).toBe(nPoints);
  // Every point's row lies inside the shared rows.
  for (let i = 0; i < nPoints; i++)
    expect(plan.stencilWeightOffsets[i]! + plan.stencilOffsets[i + 1]! - plan.stencilOffsets[i]!).toBeLessThanOrEqual(
      plan.stencilWeightRows.length,
    );
  // Sources: cage vertices, or points of an earlier wave (shared rows); the waves cover the points.
  const waves = plan.pointWaveOffsets;
  expect([waves[0], waves[waves.length - 1]]).toEqual([0, nPoints]);
  for (let w = 0; w + 1 < waves.length; w++) {
    for (let k = plan.stencilOffsets[waves[w]!]!; k < plan.stencilOffsets[waves[w + 1]!]!; k++) {
      const v = plan.stencilVertices[k]!;
      if (v >= plan.numBaseVertices) expect(v - plan.numBaseVertices).toBeLessThan(waves[w]!);
    }
  }
}

/** The largest |Σ weights − 1| over all stencils. */
function worstAffineError(plan: Plan): number {
  let worst = 0;
  const weights = stencilEntryWeights(plan);
  for (let i = 0; i + 1 < plan.stencilOffsets.length; i++) {
    let s = 0;
    for (let k = plan.stencilOffsets[i]!; k < plan.stencilOffsets[i + 1]!; k++) s += weights[k]!;
    worst = Math.max(worst, Math.abs(s - 1));
  }
  return worst;
}

describe('torus: every face regular', () => {
  const cage = torusCage();
  const plan = buildPlan(cage);
  const stats = planStats(plan);

  it('48 Regular faces, one patch region each, no rings or local meshes', () => {
    expectWellFormed(plan, cage);
    expect(Array.from(plan.faceKind).every((k) => k === FaceKind.Regular)).toBe(true);
    expect(Array.from(plan.ptexDepth).every((d) => d === 0)).toBe(true);
    expect(Array.from(plan.regionKind).every((k) => k === RegionKind.Patch)).toBe(true);
    expect(Array.from(plan.regionLevel).every((l) => l === 0)).toBe(true);
    expect(stats).toMatchObject({
      faces: { regular: 48 },
      ptexFaces: 48,
      regions: { patch: 48, ring: 0, local: 0, none: 0 },
      patches: 48,
      rings: 0,
      localMeshes: 0,
    });
    // Smooth, closed: no patch runs off a boundary, no crease lines.
    expect(Array.from(plan.patchPoints).every((g) => g >= 0)).toBe(true);
    expect(Array.from(plan.patchSharpnessRows)).toEqual([0, 0, 0, 0]); // one row, shared by all 48
  });

  it('only level-0 points, each with the identity stencil', () => {
    expect(stats.points).toBe(48);
    expect(stats.stencilEntries).toBe(48);
    const seen = new Set<number>();
    for (let i = 0; i < 48; i++) {
      expect(plan.stencilOffsets[i + 1]! - plan.stencilOffsets[i]!).toBe(1);
      expect(stencilEntryWeights(plan)[plan.stencilOffsets[i]!]).toBe(1);
      seen.add(plan.stencilVertices[plan.stencilOffsets[i]!]!);
    }
    expect(seen.size).toBe(48);
  });

  it("each patch's centre 2×2 are its face's vertices in ptex order; its 16 points are the 4×4 grid around it", () => {
    const vertexOf = (point: number) => plan.stencilVertices[plan.stencilOffsets[point]!]!;
    const rings = 8;
    const segs = 6;
    const idx = (i: number, j: number) => (((i % rings) + rings) % rings) * segs + (((j % segs) + segs) % segs);
    for (let f = 0; f < 48; f++) {
      const p = plan.regionIndex[plan.ptexRegionOffset[f]!]!;
      const grid = Array.from(plan.patchPoints.subarray(16 * p, 16 * p + 16), vertexOf);
      const fv = Array.from(cage.faceVertices.subarray(4 * f, 4 * f + 4));
      expect([grid[5], grid[6], grid[10], grid[9]]).toEqual(fv);
      // Face (i, j) is [idx(i, j), idx(i, j+1), idx(i+1, j+1), idx(i+1, j)]: u runs along j, v along i.
      const i0 = Math.floor(f / segs);
      const j0 = f % segs;
      const want: number[] = [];
      for (let b = -1; b <= 2; b++) for (let a = -1; a <= 2; a++) want.push(idx(i0 + b, j0 + a));
      expect(grid).toEqual(want);
    }
  });
});

describe('cube: every vertex extraordinary (valence 3)', () => {
  const cage = cubeCage();
  const plan = buildPlan(cage);
  const stats = planStats(plan);

  it('6 Subdiv-1 faces, 24 ring regions at level 1 on 8 rings', () => {
    expectWellFormed(plan, cage);
    expect(Array.from(plan.faceKind)).toEqual(new Array(6).fill(FaceKind.Subdiv1));
    expect(Array.from(plan.ptexDepth)).toEqual(new Array(6).fill(1));
    expect(stats).toMatchObject({
      faces: { 'subdiv-1': 6 },
      ptexFaces: 6,
      regions: { patch: 0, ring: 24, local: 0, none: 0 },
      patches: 0,
      rings: 8,
      localMeshes: 0,
    });
    expect(Array.from(plan.regionLevel).every((l) => l === 1)).toBe(true);
  });

  it("each ring is shared by its vertex's 3 cells; its size is 6n + 1 = 19 vertices over 12 faces", () => {
    const users = new Array<number>(8).fill(0);
    for (let r = 0; r < 24; r++) users[plan.regionIndex[r]!]!++;
    expect(users).toEqual(new Array(8).fill(3));
    for (let m = 0; m < 8; m++) {
      expect(plan.localVertexOffsets[m + 1]! - plan.localVertexOffsets[m]!).toBe(19);
      expect(plan.localFaceOffsets[m + 1]! - plan.localFaceOffsets[m]!).toBe(12);
      expect(plan.localCenter[m]).toBeGreaterThanOrEqual(0);
      expect(plan.localAnchor[m]).toBe(-1);
    }
    // Cells of one ptex face (row-major 2×2) lie on rings of the face's four distinct corners.
    for (let p = 0; p < 6; p++) expect(new Set(plan.regionIndex.subarray(4 * p, 4 * p + 4)).size).toBe(4);
  });

  it('points are the 26 vertices of level 1; a level-1 vertex point has the vertex-point stencil', () => {
    expect(stats.points).toBe(26);
    const stencils: Map<number, number>[] = [];
    const weights = stencilEntryWeights(plan);
    for (let i = 0; i < 26; i++) {
      const m = new Map<number, number>();
      for (let k = plan.stencilOffsets[i]!; k < plan.stencilOffsets[i + 1]!; k++) m.set(plan.stencilVertices[k]!, weights[k]!);
      stencils.push(m);
    }
    // Of the 26 points, 8 have 7-entry stencils (a vertex: itself, 3 neighbours, 3 diagonals),
    // 12 have 6 entries (an edge: the two faces' 6 vertices), 6 have 4 (a face centre).
    const sizes = stencils.map((m) => m.size).sort((a, b) => a - b);
    expect(sizes).toEqual([...new Array(6).fill(4), ...new Array(12).fill(6), ...new Array(8).fill(7)]);
    const vertexPoint = stencils.find((m) => m.size === 7 && m.has(0) && m.get(0)! > 0.4)!;
    // v: 1/3 + 3·(1/9)·(1/4) = 5/12; neighbours: 1/9 + 2·(1/9)(1/4) = 1/6; diagonals: (1/9)(1/4) = 1/36.
    expect(vertexPoint.get(0)).toBeCloseTo(5 / 12, 15);
    for (const n of [1, 3, 4]) expect(vertexPoint.get(n)).toBeCloseTo(1 / 6, 15);
    for (const d of [2, 5, 7]) expect(vertexPoint.get(d)).toBeCloseTo(1 / 36, 15);
    const facePoint = stencils.find((m) => m.size === 4 && [0, 1, 2, 3].every((v) => m.has(v)))!;
    for (const v of [0, 1, 2, 3]) expect(facePoint.get(v)).toBe(0.25);
  });
});

describe('pyramid: triangles and a quad with a valence-4 apex', () => {
  const cage = pyramidCage();
  const plan = buildPlan(cage);
  const stats = planStats(plan);

  it('4 Triangle faces of 3 ptex faces × 4 regions; the quad Subdiv-2 with 16 regions', () => {
    expectWellFormed(plan, cage);
    expect(Array.from(plan.faceKind)).toEqual([
      FaceKind.Subdiv2,
      FaceKind.Triangle,
      FaceKind.Triangle,
      FaceKind.Triangle,
      FaceKind.Triangle,
    ]);
    expect(Array.from(plan.facePtexOffset)).toEqual([0, 1, 4, 7, 10, 13]);
    expect(Array.from(plan.ptexDepth)).toEqual([2, ...new Array(12).fill(1)]);
    expect(Array.from(plan.ptexRootLevel)).toEqual([0, ...new Array(12).fill(1)]);
    expect(regionsOf(plan, 0)).toHaveLength(16);
    for (let f = 1; f < 5; f++) {
      let regions = 0;
      for (let p = plan.facePtexOffset[f]!; p < plan.facePtexOffset[f + 1]!; p++) regions += regionsOf(plan, p).length;
      expect(regions).toBe(12);
    }
    expect(stats.regions.patch + stats.regions.ring).toBe(16 + 48);
    expect(stats.regions).toMatchObject({ local: 0, none: 0 });
    expect(Array.from(plan.regionLevel).every((l) => l === 2)).toBe(true);
  });

  it('the quad: its 4 corner cells are ring sections, the other 12 patches', () => {
    const r = regionsOf(plan, 0);
    const ring = RegionKind.Ring;
    const patch = RegionKind.Patch;
    // Row-major 4×4 cells: the base corners (valence 3, an extraordinary vertex) are at 0, 3, 12, 15.
    expect(r).toEqual([ring, patch, patch, ring, patch, patch, patch, patch, patch, patch, patch, patch, ring, patch, patch, ring]);
  });

  it('each triangle ptex face: a ring section at its base corner and at the face centre; the apex is regular at level 1', () => {
    // Ptex face c of a triangle starts at corner c: cell 0 holds that corner, cell 3 the
    // triangle's centre (valence 3 at level 1). The apex (valence 4) has only quads around it
    // at level 1, so it is regular there.
    const apex = 4;
    for (let f = 1; f < 5; f++) {
      for (let c = 0; c < 3; c++) {
        const p = plan.facePtexOffset[f]! + c;
        const r = regionsOf(plan, p);
        const corner = cage.faceVertices[cage.faceOffsets[f]! + c]!;
        expect(r[0]).toBe(corner === apex ? RegionKind.Patch : RegionKind.Ring);
        expect([r[1], r[2], r[3]]).toEqual([RegionKind.Patch, RegionKind.Patch, RegionKind.Ring]);
      }
    }
    // Rings: the 4 base corners (3 cells each: 1 in the quad, 2 in triangles) and the 4
    // triangle centres (3 cells each).
    expect(stats.rings).toBe(8);
    expect(stats.regions.ring).toBe(24);
    expect(stats.regions.patch).toBe(40);
  });
});

describe('open grid: boundaries and corners', () => {
  it("boundary 'edge-only': the 4 corners are irregular — their faces Subdiv-1 with a ring section each", () => {
    const cage = gridCage(4);
    const plan = buildPlan(cage);
    expectWellFormed(plan, cage);
    const stats = planStats(plan);
    expect(stats).toMatchObject({
      faces: { regular: 12, 'subdiv-1': 4 },
      ptexFaces: 16,
      regions: { patch: 12 + 4 * 3, ring: 4, local: 0, none: 0 },
      rings: 4,
    });
    const corners = [0, 3, 12, 15];
    for (let f = 0; f < 16; f++) expect(plan.faceKind[f]).toBe(corners.includes(f) ? FaceKind.Subdiv1 : FaceKind.Regular);
    // Boundary patches have an infinitely sharp grid line and −1 beyond it.
    let boundaryLines = 0;
    for (let p = 0; p < stats.patches; p++) for (let i = 0; i < 4; i++) if (patchLineSharpness(plan, p)[i]! >= 10) boundaryLines++;
    // 8 regular faces along the border with one boundary line each; of the 3 patch cells of
    // a corner face, the two along the border have one.
    expect(boundaryLines).toBe(8 + 4 * 2);
    for (let p = 0; p < stats.patches; p++) {
      const sharp = Array.from(patchLineSharpness(plan, p));
      const grid = Array.from(plan.patchPoints.subarray(16 * p, 16 * p + 16));
      for (let j = 0; j < 4; j++) {
        for (let i = 0; i < 4; i++) {
          const beyond =
            (i === 0 && sharp[0]! >= 10) || (i === 3 && sharp[1]! >= 10) || (j === 0 && sharp[2]! >= 10) || (j === 3 && sharp[3]! >= 10);
          if (!beyond) expect(grid[4 * j + i]).toBeGreaterThanOrEqual(0);
        }
      }
    }
  });

  it("boundary 'edge-and-corner': the corners are regular corners — all 16 faces one patch each", () => {
    const cage = gridCage(4);
    cage.options.boundary = 'edge-and-corner';
    const plan = buildPlan(cage);
    expectWellFormed(plan, cage);
    expect(planStats(plan)).toMatchObject({
      faces: { regular: 16 },
      ptexFaces: 16,
      regions: { patch: 16, ring: 0, local: 0, none: 0 },
      rings: 0,
      points: 25,
    });
    // The same through the plan option, overriding the cage.
    expect(planStats(buildPlan(gridCage(4), { boundary: 'edge-and-corner' })).regions.patch).toBe(16);
    // A corner face's patch: two infinitely sharp lines, and the outer row and column absent.
    const p = plan.regionIndex[plan.ptexRegionOffset[0]!]!;
    expect(Array.from(patchLineSharpness(plan, p)).filter((s) => s >= 10)).toHaveLength(2);
    expect(count(plan.patchPoints.subarray(16 * p, 16 * p + 16), -1)).toBe(7);
  });

  it("boundary 'none': the boundary faces have no surface", () => {
    const plan = buildPlan(gridCage(4), { boundary: 'none' });
    const stats = planStats(plan);
    expect(stats.faces).toEqual({ hole: 12, regular: 4 });
    expect(stats.regions).toEqual({ patch: 4, ring: 0, local: 0, none: 12 });
  });
});

describe('creases, corners, holes, options', () => {
  it('the creased cube builds: 6 Subdiv-1 faces, sharpness on its ring meshes', () => {
    const cage = creasedCubeCage();
    const plan = buildPlan(cage);
    expectWellFormed(plan, cage);
    const stats = planStats(plan);
    expect(stats).toMatchObject({ faces: { 'subdiv-1': 6 }, regions: { ring: 24, patch: 0, local: 0, none: 0 }, rings: 8 });
    // Top loop 2.5 → 1.5 at level 1 on the rings' crease tags; corner 0 sharpness 3 → 2.
    expect(Array.from(new Set(plan.localCreaseSharpness)).sort()).toEqual([1.5]);
    expect(Array.from(new Set(plan.localCornerSharpness)).sort()).toEqual([2]);
    for (const s of [0.5, 1, 10]) expectWellFormed(buildPlan(creasedCubeCage(s)), cage);
  });

  it('holes: a hole face is FaceKind Hole with one region without surface', () => {
    const cage = cubeCage();
    cage.holes = Uint32Array.of(1);
    const plan = buildPlan(cage);
    expectWellFormed(plan, cage);
    expect(plan.faceKind[1]).toBe(FaceKind.Hole);
    expect(regionsOf(plan, 1)).toEqual([RegionKind.None]);
    expect(planStats(plan).regions.none).toBe(1);
    const pyr = pyramidCage();
    pyr.holes = Uint32Array.of(2);
    const pp = buildPlan(pyr);
    expect(pp.faceKind[2]).toBe(FaceKind.Hole);
    for (let p = pp.facePtexOffset[2]!; p < pp.facePtexOffset[3]!; p++)
      expect(regionsOf(pp, p)).toEqual(new Array(4).fill(RegionKind.None));
  });

  it('an invalid finest level is an option error', () => {
    for (const l of [1, 17, 2.5, NaN]) expect(thrown(() => buildPlan(cubeCage(), { finestLevel: l })).kind).toBe('option');
    expect(buildPlan(cubeCage(), { finestLevel: 2 }).finestLevel).toBe(2);
    expect(buildPlan(cubeCage()).finestLevel).toBe(10);
  });
});

const TYPED_FIELDS = [
  'pointWaveOffsets',
  'faceKind',
  'facePtexOffset',
  'ptexDepth',
  'ptexRegionOffset',
  'ptexRootLevel',
  'regionKind',
  'regionLevel',
  'regionIndex',
  'regionLocalFace',
  'patchPoints',
  'patchSharpnessOffsets',
  'patchSharpnessRows',
  'stencilOffsets',
  'stencilVertices',
  'stencilWeightOffsets',
  'stencilWeightRows',
  'localVertexOffsets',
  'localVertexPoints',
  'localFaceOffsets',
  'localFaceVertexOffsets',
  'localFaceVertices',
  'localCreaseOffsets',
  'localCreaseVertices',
  'localCreaseSharpness',
  'localCornerOffsets',
  'localCornerVertices',
  'localCornerSharpness',
  'localCenter',
  'localAnchor',
] as const;

const SHAPES: [string, () => Cage][] = [
  ...Object.entries(BUILTIN_CAGES),
  ['catmark_car.obj', () => shared('catmark_car.obj')],
  ['catmark_nonman_edges.obj', () => shared('catmark_nonman_edges.obj')],
];

describe.each(SHAPES)('%s', (_name, make) => {
  const cage = make();
  const plan = buildPlan(cage);

  it('is well formed', () => expectWellFormed(plan, cage));

  it("planStats bytes: the sum of the typed arrays' byte lengths", () => {
    const views = Object.entries(plan)
      .filter(([, v]) => ArrayBuffer.isView(v))
      .map(([k]) => k);
    expect(views.sort()).toEqual([...TYPED_FIELDS].sort());
    const total = TYPED_FIELDS.reduce((s, k) => s + (plan[k] as ArrayBufferView).byteLength, 0);
    expect(planBytes(plan)).toBe(total);
    expect(planStats(plan).bytes).toBe(total);
  });

  it('keeps the level-0 topology it built (plan.base), not counted as plan bytes', () => {
    expect(plan.base).toEqual(buildTopology(cage).level);
    expect(plan.base.numVertices).toBe(plan.numBaseVertices);
  });

  it('every stencil is affine: its weights sum to 1', () => {
    expect(worstAffineError(plan)).toBeLessThan(1e-12);
  });

  it('counts add up: regions by kind, points, stencil entries', () => {
    const s = planStats(plan);
    expect(s.regions.patch + s.regions.ring + s.regions.local + s.regions.none).toBe(plan.regionKind.length);
    expect(Object.values(s.faces).reduce((a, b) => a + b, 0)).toBe(cage.faceOffsets.length - 1);
    expect(s.points).toBe(plan.stencilOffsets.length - 1);
    expect(s.stencilEntries).toBe(plan.stencilVertices.length);
    expect(s.rings + s.localMeshes).toBe(plan.localCenter.length);
  });
});
