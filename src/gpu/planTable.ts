/**
 * The plan table: the plan, its descent and the uniform tessellation's layout as one u32
 * storage buffer that every kernel reads (`plan` in the shaders). Its sections and their order
 * are declared once, in src/gpu/layout.ts TABLE_SECTIONS (the shaders' H_* header words are
 * generated from it); buildPlanTable fills them by name.
 */
import { type Descent, RING_STRIDE, regionPatch } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import type { TessLayout } from '../tess/uniform.js';
import type { Level } from '../topology/level.js';
import { TABLE_HEADER_WORDS, TABLE_SECTIONS, type TableContents } from './layout.js';
import type { RingLayout } from './points.js';

/** The header (section offsets and values, TABLE_SECTIONS order), then the array sections. */
export function buildPlanTable(plan: Plan, d: Descent, b: Level, L: TessLayout, ringLayout: RingLayout): Uint32Array<ArrayBuffer> {
  const sections = planTableSections(plan, d, b, L, ringLayout);
  let size = TABLE_HEADER_WORDS;
  for (const s of TABLE_SECTIONS) {
    const v = sections[s.name];
    if (typeof v === 'number' ? s.kind !== 'value' : s.kind !== 'array') throw new Error(`plan table section ${s.name} is not a ${s.kind}`);
    if (typeof v !== 'number') size += v.length;
  }
  const table = new Uint32Array(size);
  let at = TABLE_HEADER_WORDS;
  TABLE_SECTIONS.forEach((s, i) => {
    const v = sections[s.name];
    if (typeof v === 'number') {
      table[i] = v;
    } else {
      table[i] = at;
      table.set(v, at);
      at += v.length;
    }
  });
  return table;
}

/** Each section's contents (see TABLE_SECTIONS for what they are). */
function planTableSections(plan: Plan, d: Descent, b: Level, L: TessLayout, ringLayout: RingLayout): TableContents {
  const nP = plan.ptexDepth.length;
  const ptex = new Uint32Array(2 * nP);
  for (let p = 0; p < nP; p++) {
    ptex[2 * p] = plan.ptexDepth[p]!;
    ptex[2 * p + 1] = plan.ptexRegionOffset[p]!;
  }
  const faceSize = (f: number) => b.faceOffsets[f + 1]! - b.faceOffsets[f]!;
  const faceInfo = new Uint32Array(4 * b.numFaces);
  for (let f = 0; f < b.numFaces; f++) {
    faceInfo[4 * f] = b.faceOffsets[f]!;
    faceInfo[4 * f + 1] = faceSize(f);
    faceInfo[4 * f + 2] = plan.facePtexOffset[f]!;
    faceInfo[4 * f + 3] = L.faceUsed[f] ? plan.faceKind[f]! : 0;
  }
  const edgeFlags = new Uint32Array(b.numEdges);
  for (let f = 0; f < b.numFaces; f++) {
    if (faceSize(f) !== 4 && L.faceUsed[f]) for (let k = b.faceOffsets[f]!; k < b.faceOffsets[f + 1]!; k++) edgeFlags[b.faceEdges[k]!] = 1;
  }
  // The adaptive factors' order (adaptive.wgsl edgeFactors, faceFactors): faces that are one
  // stored patch first, then the other quads, then triangles, then n-gons by n (faceFactors
  // samples each of a face's n sub-faces in turn); edges of a one-patch face (their owner's)
  // first. Threads side by side then take the same path and run as many sub-faces (an emulator
  // runs every branch and loop pass its SIMD group diverges on, a GPU every one its wave does).
  const onePatch = (f: number) => {
    const p = plan.facePtexOffset[f]!;
    return faceSize(f) === 4 && plan.ptexDepth[p]! === 0 && regionPatch(plan, d, p, 0, 0) >= 0;
  };
  const faceKey = Uint32Array.from({ length: b.numFaces }, (_, f) => (onePatch(f) ? 0 : faceSize(f) === 4 ? 1 : 1 + faceSize(f)));
  const faceOrder = Uint32Array.from({ length: b.numFaces }, (_, f) => f).sort((x, y) => faceKey[x]! - faceKey[y]! || x - y);
  const edgeOrder = stableSplit(b.numEdges, (e) => L.edgeOwner[e]! >= 0 && faceKey[L.edgeOwner[e]!] === 0);
  // The ring records with each ring's first point where ringLayout put it, and the rings'
  // block patches (plan/lineRegions.ts) with their points moved likewise.
  const rings = Uint32Array.from(d.rings);
  for (let r = 0; r < ringLayout.first.length; r++) rings[RING_STRIDE * r + 4] = ringLayout.first[r]!;
  const patchPoints = Int32Array.from(d.patchPoints);
  d.ringPatchRing.forEach((r, k) => {
    const move = ringLayout.first[r]! - d.rings[RING_STRIDE * r + 4]!;
    for (let i = 16 * (d.ringPatchFirst + k); i < 16 * (d.ringPatchFirst + k + 1); i++) patchPoints[i]! += move;
  });
  return {
    PTEX: ptex,
    REGION_CELL: u32(d.regionCell),
    CELLS: u32(d.cells),
    PATCH_POINTS: u32(patchPoints),
    PATCH_SHARP_AT: d.patchSharpnessOffsets,
    PATCH_SHARP: u32(d.patchSharpnessRows),
    NUM_BASE: plan.numBaseVertices,
    FACE_INFO: faceInfo,
    FACE_VERTICES: u32(b.faceVertices),
    FACE_EDGES: u32(b.faceEdges),
    EDGE_VERTICES: u32(b.edgeVertices),
    VERTEX_OWNER: u32(L.vertexOwner),
    VERTEX_SLOT: u32(L.vertexSlot),
    EDGE_OWNER: u32(L.edgeOwner),
    EDGE_RANK: u32(L.edgeRank),
    NUM_FACES: b.numFaces,
    NUM_USED_VERTICES: L.numUsedVertices,
    NUM_USED_EDGES: L.numUsedEdges,
    REGION_KIND: Uint32Array.from(plan.regionKind),
    EDGE_FLAGS: edgeFlags,
    NUM_EDGES: b.numEdges,
    RINGS: rings,
    RING_SOURCES: d.ringSources,
    RING_THREADS: d.ringThreads,
    RING_BASE: d.ringPointBase,
    FACE_ORDER: faceOrder,
    EDGE_ORDER: edgeOrder,
    LINE_REGIONS: d.lineRegions,
    LINE_ENTRIES: u32(d.lineEntries),
    EDGE_FACE_OFFSETS: Uint32Array.from(b.edgeFaceOffsets),
    EDGE_FACE_SIDES: Uint32Array.from({ length: 2 * b.edgeFaces.length }, (_, i) =>
      i % 2 ? b.edgeFaceEdge[i >> 1]! : b.edgeFaces[i >> 1]!,
    ),
  };
}

/** The same words as u32. */
function u32(a: Int32Array | Float32Array | Uint32Array): Uint32Array {
  return new Uint32Array(a.buffer, a.byteOffset, a.length);
}

/** 0 .. count − 1, those for which `first` holds first, each part in order. */
function stableSplit(count: number, first: (i: number) => boolean): Uint32Array {
  const out = new Uint32Array(count);
  let a = 0;
  for (let i = 0; i < count; i++) if (first(i)) out[a++] = i;
  for (let i = 0; i < count; i++) if (!first(i)) out[a++] = i;
  return out;
}
