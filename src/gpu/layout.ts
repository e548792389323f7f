/**
 * The CPU↔GPU layout, declared once: the plan table's sections (planTable.ts writes them, the
 * shaders read them by their `H_*` header words), the record constants the shaders share with
 * the CPU (the descent's records in plan/records.ts, the factor metric's in
 * tess/factorConstants.ts, the writers' and the triangle info word's here) and the structs of
 * the uniforms and the totals (the TypeScript writers pack them by name with `packStruct`).
 *
 * scripts/wgsl.mjs loads this module (and the leaves it imports) when it generates
 * src/gpu/shaders/generated.ts and declares all of it in WGSL as the virtual include
 * `layout.wgsl`: a shader that reads the table or a struct says `// #include "layout.wgsl"` and
 * never defines those names itself (test/gpu/layout.test.ts checks both sides).
 *
 * Rules for this module, because the generator runs it without a TypeScript loader (it
 * transpiles it with the `typescript` package and evaluates the result): import only other
 * leaf modules (no imports of their own, or only such leaves), by relative path; no DOM or
 * WebGPU globals at load time.
 */
import { CellKind, LINE_DEPTH, NO_LINES, RING_NORMAL_SLOT, RING_SECTOR_LIMITS, RING_STRIDE } from '../plan/records.js';
import { CELL_SAFETY, ERROR_SAFETY, FACE_GRID, LEAF_CELLS, MAX_CELL_LEAVES, RING_STOP } from '../tess/factorConstants.js';

// ---------------------------------------------------------------------------------------------
// The plan table: a header of TABLE_HEADER_WORDS u32, word i the offset of section i (an array
// section) or the value itself (a value section), then the array sections back to back.

/** Words of the plan table's header (room for more sections than there are). */
export const TABLE_HEADER_WORDS = 32;

/**
 * The plan table's sections in header order: the shaders read section `X` through header word
 * `H_X` (its index here). `value` sections hold a number in the header word itself.
 */
export const TABLE_SECTIONS = [
  { name: 'PTEX', kind: 'array', doc: 'per ptex face: depth, first region' },
  { name: 'REGION_CELL', kind: 'array', doc: 'per region: root cell (i32, −1 = no surface)' },
  { name: 'CELLS', kind: 'array', doc: 'cell records (plan/records.ts cellSize); a cell id is its word offset' },
  { name: 'PATCH_POINTS', kind: 'array', doc: '16 i32 per patch' },
  { name: 'PATCH_SHARP_AT', kind: 'array', doc: 'per patch: its first line sharpness in PATCH_SHARP' },
  { name: 'PATCH_SHARP', kind: 'array', doc: '4 f32 per distinct four of line sharpnesses' },
  { name: 'NUM_BASE', kind: 'value', doc: 'cage vertices at the front of `points`' },
  { name: 'FACE_INFO', kind: 'array', doc: 'per face: first corner, size n, first ptex, face kind (0 = hole)' },
  { name: 'FACE_VERTICES', kind: 'array', doc: 'per face corner: its vertex' },
  { name: 'FACE_EDGES', kind: 'array', doc: 'per face corner: the edge from it to the next corner' },
  { name: 'EDGE_VERTICES', kind: 'array', doc: '2 per edge' },
  { name: 'VERTEX_OWNER', kind: 'array', doc: 'i32 per vertex (tess/uniform.ts tessLayout)' },
  { name: 'VERTEX_SLOT', kind: 'array', doc: 'i32 per vertex' },
  { name: 'EDGE_OWNER', kind: 'array', doc: 'i32 per edge' },
  { name: 'EDGE_RANK', kind: 'array', doc: 'i32 per edge' },
  { name: 'NUM_FACES', kind: 'value', doc: 'cage faces' },
  { name: 'NUM_USED_VERTICES', kind: 'value', doc: 'vertices of non-hole faces' },
  { name: 'NUM_USED_EDGES', kind: 'value', doc: 'edges of non-hole faces' },
  { name: 'REGION_KIND', kind: 'array', doc: 'per region: RegionKind' },
  { name: 'EDGE_FLAGS', kind: 'array', doc: 'per edge: 1 when a non-hole triangle or n-gon has it (even factors)' },
  { name: 'NUM_EDGES', kind: 'value', doc: 'cage edges' },
  { name: 'RINGS', kind: 'array', doc: 'RING_STRIDE u32 per smooth ring (plan/records.ts)' },
  { name: 'RING_SOURCES', kind: 'array', doc: '6n + 1 point ids per ring' },
  { name: 'RING_THREADS', kind: 'array', doc: 'ring id per sector thread' },
  { name: 'RING_BASE', kind: 'value', doc: 'point id of the first ring point' },
  {
    name: 'FACE_ORDER',
    kind: 'array',
    doc: 'faces in the order the adaptive factors take them (one-patch quads, quads, triangles, n-gons by n)',
  },
  { name: 'EDGE_ORDER', kind: 'array', doc: 'edges likewise (those whose owner is a one-patch quad first)' },
  { name: 'LINE_REGIONS', kind: 'array', doc: 'per ptex face: line depth (NO_LINES: none), first entry (plan/lineRegions.ts)' },
  { name: 'LINE_ENTRIES', kind: 'array', doc: 'per line region: (patch id << 1) | shift, or −1' },
  { name: 'EDGE_FACE_OFFSETS', kind: 'array', doc: 'per edge: first entry of EDGE_FACE_SIDES (numEdges + 1)' },
  { name: 'EDGE_FACE_SIDES', kind: 'array', doc: "per edge's face: the face and which of its edges it is (2 words)" },
] as const satisfies readonly { name: string; kind: 'array' | 'value'; doc: string }[];

export type TableSection = (typeof TABLE_SECTIONS)[number]['name'];
type SectionOfKind<K> = Extract<(typeof TABLE_SECTIONS)[number], { kind: K }>['name'];
/** What each section holds when the table is built: an array of u32 words or a header value. */
export type TableContents = { [S in SectionOfKind<'array'>]: Uint32Array } & { [S in SectionOfKind<'value'>]: number };

// ---------------------------------------------------------------------------------------------
// Constants shared by TypeScript and WGSL.

/**
 * `triangleInfo` layout, one u32 per triangle: bits 0–2 region code; bits 3–4 the wireframe's
 * hidden edge (0 none, k = 1..3 the edge opposite corner k − 1, i.e. a quad's diagonal); bits
 * 5–31 unused by the renderer. A quad split as (a,b,c), (a,c,d) has its diagonal a–c opposite
 * corner 1 of the first triangle and corner 2 of the second: HIDE_EDGE_1 and HIDE_EDGE_2.
 */
export const TriangleInfo = {
  REGION_MASK: 0x7,
  HIDDEN_EDGE_SHIFT: 3,
  /** Hide the edge opposite corner 0 / 1 / 2. */
  HIDE_EDGE_0: 1 << 3,
  HIDE_EDGE_1: 2 << 3,
  HIDE_EDGE_2: 3 << 3,
} as const;

/**
 * Samples per side from which quarters of regions (a quad's next to a ring cell, a
 * sub-face's) go by lines (tessellate.wgsl faceRegions); the uniform pass picks the writer
 * with sub-face lines for K/2 ≥ this.
 */
export const FINE_LINES_S = 8;

/**
 * Samples per side from which the patch regions of triangles' and n-gons' sub-faces go by lines
 * (tessellate.wgsl faceRegions); the uniform pass picks the writers with sub-face lines for
 * K/2 ≥ this. 8 (FINE_LINES_S) while the writer ran a workgroup per face and every item scanned
 * all sub-faces' regions; with the regions found once per face, 3: Imrod at K = 6 0.84× the
 * SwiftShader CPU time (918 → 774 ms), neutral at K = 4 and on Suzanne at K = 6.
 */
export const SUB_FACE_LINES_S = 3;

/**
 * The uniform pass's flat writers (tessellate.wgsl), in the order of their indirect dispatch
 * grids (3 words each) in the `writeArgs` buffer `finish` fills. INFO (the region codes) is
 * recorded only when asked for.
 */
export const UNIFORM_WRITERS = [
  'writeRows',
  'writePoints',
  'writeStretches',
  'writeSidePoints',
  'writeCells',
  'writeWalks',
  'writeInfo',
] as const;
/** Pairs of work counts per face of the uniform pass (tessellate.wgsl faceWork). */
export const WORK_KINDS = 4;
/** Work items per entry of the uniform writers' face lookup table (tessellate.wgsl blockFace). */
export const ITEM_BLOCK = 16;

/**
 * The adaptive pass's control words after the factors in its `factors` buffer (edges, faces,
 * then these): the budget step's scale (f32 bits), the edge section's size, the face blocks'
 * points, the triangles and the face blocks' points writeAdaptivePatchPoints writes; 5 words in all.
 */
export const ADAPTIVE_CONTROL = { SCALE: 0, EDGE_TOTAL: 1, FACE_BLOCKS: 2, TRIANGLES: 3, PATCH_POINTS: 4, WORDS: 5 } as const;

/**
 * The adaptive pass's second count round, dispatched indirectly (src/gpu/adaptivePass.ts): its
 * dispatches (the budget step, the count, the prefix sum's 2L − 1, at most 7 with L ≤ 3) as
 * 3-word grids from word ARGS, and from word GRIDS the same grids as the CPU sized them;
 * finishAdaptive's first round copies GRIDS to ARGS when the budget step scales the factors, and
 * writes zeros otherwise: the second count is then no work, decided on the GPU.
 */
export const RECOUNT = { DISPATCHES: 7, ARGS: 0, GRIDS: 21, WORDS: 42 } as const;

/**
 * The adaptive factors' leaf table (src/gpu/factorLeaves.ts): header words, words per leaf, the
 * first result word of a leaf, and the flag of a leaf on its ptex face's walk.
 */
export const LEAF_TABLE = { HEADER: 8, WORDS: 20, RESULTS: 8, ON_FACE: 16 } as const;

/** Floats per vertex of displacement's mapped buffer (5 samples × (3 map values, 2 frame coefficients)). */
export const MAPPED_STRIDE = 25;

/**
 * How a constant is written in WGSL: 'u32' `9u`, 'i32' `9i`, 'f32' `4.0f`; 'int' and 'float'
 * abstract (`9`, `4.0`: they take the type of the expression they are used in).
 */
export type WgslScalar = 'u32' | 'i32' | 'f32' | 'int' | 'float';

/** Every constant the shaders see, with its WGSL type and a line for the generated declaration. */
export const WGSL_CONSTANTS: readonly { name: string; type: WgslScalar; value: number; doc: string }[] = [
  { name: 'CELL_PATCH', type: 'int', value: CellKind.Patch, doc: 'cell kinds (plan/records.ts CellKind)' },
  { name: 'CELL_SPLIT', type: 'int', value: CellKind.Split, doc: '' },
  { name: 'CELL_INNER', type: 'int', value: CellKind.Inner, doc: '' },
  { name: 'CELL_RING', type: 'int', value: CellKind.Ring, doc: '' },
  { name: 'RING_STRIDE', type: 'u32', value: RING_STRIDE, doc: 'words per ring record (plan/records.ts)' },
  { name: 'RING_NORMAL_SLOT', type: 'int', value: RING_NORMAL_SLOT, doc: "extra point: the EV's unit limit normal" },
  {
    name: 'RING_SECTOR_LIMITS',
    type: 'u32',
    value: RING_SECTOR_LIMITS,
    doc: 'extra points: per sector, limits of e_i, f_i at the first and last blocks',
  },
  { name: 'NO_LINES', type: 'u32', value: NO_LINES, doc: 'line depth of a ptex face without line regions' },
  { name: 'LINE_DEPTH', type: 'u32', value: LINE_DEPTH, doc: 'deepest line depth (plan/lineRegions.ts)' },
  { name: 'FACE_GRID', type: 'u32', value: FACE_GRID, doc: "samples per side of a face's interior factor grid" },
  { name: 'ERROR_SAFETY', type: 'float', value: ERROR_SAFETY, doc: 'the sampled second differences are multiplied by it' },
  {
    name: 'CELL_SAFETY',
    type: 'float',
    value: CELL_SAFETY,
    doc: "the bound path's sampled cells (no net): their second differences times it",
  },
  { name: 'MAX_CELL_LEAVES', type: 'u32', value: MAX_CELL_LEAVES, doc: "leaf cells of one region's cell tree (cellLeaves)" },
  { name: 'RING_STOP', type: 'float', value: RING_STOP, doc: "where a ring sector's bound stops descending (factors.ts ringLeafBound)" },
  { name: 'LEAF_CELLS', type: 'u32', value: LEAF_CELLS, doc: 'finest leaf cells per ptex side the factor bound descends to (cellLeaves)' },
  { name: 'FINE_LINES_S', type: 'u32', value: FINE_LINES_S, doc: 'samples per side from which quarters go by lines' },
  {
    name: 'SUB_FACE_LINES_S',
    type: 'u32',
    value: SUB_FACE_LINES_S,
    doc: "samples per side from which sub-faces' patch regions go by lines",
  },
  { name: 'WORK_KINDS', type: 'u32', value: WORK_KINDS, doc: 'pairs of work counts per face (tessellate.wgsl faceWork)' },
  { name: 'ITEM_BLOCK', type: 'u32', value: ITEM_BLOCK, doc: 'work items per entry of blockFace (tessellate.wgsl)' },
  ...UNIFORM_WRITERS.map((w, k) => ({
    name: `WRITER_${w
      .slice(5)
      .replace(/([a-z])([A-Z])/g, '$1_$2')
      .toUpperCase()}`,
    type: 'u32' as const,
    value: k,
    doc: `${w}'s indirect grid in writeArgs (UNIFORM_WRITERS)`,
  })),
  { name: 'MAPPED_STRIDE', type: 'u32', value: MAPPED_STRIDE, doc: 'floats per vertex of the mapped buffer' },
  { name: 'C_SCALE', type: 'u32', value: ADAPTIVE_CONTROL.SCALE, doc: "adaptive control words: the budget step's scale" },
  { name: 'C_EDGE_TOTAL', type: 'u32', value: ADAPTIVE_CONTROL.EDGE_TOTAL, doc: "the edge section's size" },
  {
    name: 'C_FACE_BLOCKS',
    type: 'u32',
    value: ADAPTIVE_CONTROL.FACE_BLOCKS,
    doc: "the face blocks' points (the writers' share after the edges)",
  },
  { name: 'C_TRIANGLES', type: 'u32', value: ADAPTIVE_CONTROL.TRIANGLES, doc: 'the triangles to write' },
  {
    name: 'C_PATCH_POINTS',
    type: 'u32',
    value: ADAPTIVE_CONTROL.PATCH_POINTS,
    doc: "the face blocks' points of faces all stored patches (writeAdaptivePatchPoints's share)",
  },
  { name: 'RECOUNT_ARGS', type: 'u32', value: RECOUNT.ARGS, doc: "the second count round's indirect grids (RECOUNT)" },
  { name: 'RECOUNT_GRIDS', type: 'u32', value: RECOUNT.GRIDS, doc: 'the same grids as sized on the CPU' },
  { name: 'RECOUNT_WORDS', type: 'u32', value: 3 * RECOUNT.DISPATCHES, doc: 'words of each' },
  { name: 'LEAF_HEADER', type: 'u32', value: LEAF_TABLE.HEADER, doc: 'factor leaf table (factorLeaves.ts): header words' },
  { name: 'LEAF_WORDS', type: 'u32', value: LEAF_TABLE.WORDS, doc: 'words per leaf' },
  { name: 'LEAF_RESULTS', type: 'u32', value: LEAF_TABLE.RESULTS, doc: "a leaf's first result word" },
  { name: 'LEAF_ON_FACE', type: 'u32', value: LEAF_TABLE.ON_FACE, doc: "leaf flag: on its ptex face's walk" },
  { name: 'HIDE_EDGE_1', type: 'u32', value: TriangleInfo.HIDE_EDGE_1, doc: 'triangleInfo bits 3–4 (TriangleInfo)' },
  { name: 'HIDE_EDGE_2', type: 'u32', value: TriangleInfo.HIDE_EDGE_2, doc: '' },
];

// ---------------------------------------------------------------------------------------------
// Structs: uniforms and the uniform pass's totals, laid out by WGSL's rules (host-shareable
// types only), packed by name.

/** WGSL types a struct field may have here: [size, alignment] in bytes, and the word kind. */
const FIELD_TYPES = {
  u32: [4, 4, 'u32'],
  i32: [4, 4, 'i32'],
  f32: [4, 4, 'f32'],
  vec2u: [8, 8, 'u32'],
  vec2f: [8, 8, 'f32'],
  vec4u: [16, 16, 'u32'],
  vec4f: [16, 16, 'f32'],
  mat4x4f: [64, 16, 'f32'],
} as const;
export type FieldType = keyof typeof FIELD_TYPES;

export interface StructField {
  name: string;
  type: FieldType;
  /** Byte offset in the struct. */
  offset: number;
  doc: string;
}

export interface StructLayout<F extends string = string> {
  /** The WGSL struct name. */
  name: string;
  doc: string;
  fields: readonly StructField[];
  /** Bytes, rounded up to the struct's alignment (WGSL's SizeOf). */
  size: number;
  /** Field names (type-level only). */
  readonly _fields?: F;
}

/** A struct's layout from its fields in order, each [type, comment]. */
export function wgslStruct<F extends string>(name: string, doc: string, fields: Record<F, readonly [FieldType, string]>): StructLayout<F> {
  let offset = 0;
  let align = 4;
  const out: StructField[] = [];
  for (const [field, [type, fieldDoc]] of Object.entries(fields) as [string, readonly [FieldType, string]][]) {
    const [size, a] = FIELD_TYPES[type];
    offset = Math.ceil(offset / a) * a;
    out.push({ name: field, type, offset, doc: fieldDoc });
    offset += size;
    align = Math.max(align, a);
  }
  return { name, doc, fields: out, size: Math.ceil(offset / align) * align };
}

/**
 * Writes `values` into `target` at `byteOffset` by the struct's layout: a number for a scalar,
 * numbers for a vector or matrix (column-major); fields left out (padding) are left as they are.
 */
export function packStruct<F extends string>(
  layout: StructLayout<F>,
  values: Partial<Record<F, number | ArrayLike<number>>>,
  target: ArrayBuffer,
  byteOffset = 0,
): void {
  const view = new DataView(target, byteOffset, layout.size);
  for (const field of layout.fields) {
    const v = (values as Record<string, number | ArrayLike<number> | undefined>)[field.name];
    if (v === undefined) continue;
    const [size, , word] = FIELD_TYPES[field.type];
    const words = typeof v === 'number' ? [v] : Array.from(v);
    if (words.length !== size / 4) {
      throw new Error(`packStruct: ${layout.name}.${field.name} takes ${size / 4} numbers, got ${words.length}`);
    }
    words.forEach((x, k) => {
      const at = field.offset + 4 * k;
      if (word === 'f32') view.setFloat32(at, x, true);
      else if (word === 'i32') view.setInt32(at, x, true);
      else view.setUint32(at, x >>> 0, true);
    });
  }
}

/** The byte offset of one field (for a read back). */
export function fieldOffset<F extends string>(layout: StructLayout<F>, name: F): number {
  const f = layout.fields.find((x) => x.name === name);
  if (!f) throw new Error(`${layout.name} has no field ${name}`);
  return f.offset;
}

/** The uniform tessellation pass's settings (tessellate.wgsl `tess`). */
export const TESS_UNIFORM = wgslStruct('Tess', 'uniform tessellation settings (tessellate.wgsl)', {
  segments: ['u32', 'K (even when the cage has non-quads)'],
  maxVertices: ['u32', 'capacity of `vertices` (in vertices)'],
  maxTriangles: ['u32', 'capacity of `indices` (in triangles)'],
  blockStride: ['u32', 'entries per writer in `blockFace` (tessellate.wgsl markBlocks)'],
});

/** The uniform pass's totals (tessellate.wgsl `stats`, a storage buffer read back by readStats). */
export const TESS_STATS = wgslStruct('Stats', "the uniform pass's totals (tessellate.wgsl finish)", {
  vertices: ['u32', "the output's size for these settings …"],
  triangles: ['u32', ''],
  overflow: ['u32', '1: it would not fit the buffers, nothing is written or drawn'],
  pad: ['u32', ''],
});

/** The adaptive pass's settings, one per round, 256 bytes apart (adaptive.wgsl `ad`). */
export const ADAPTIVE_UNIFORM = wgslStruct('Adaptive', 'adaptive tessellation settings (adaptive.wgsl)', {
  viewProjection: ['mat4x4f', ''],
  eye: ['vec4f', ''],
  viewport: ['vec2f', ''],
  errorPx: ['f32', ''],
  maxSegmentPx: ['f32', ''],
  maxFactor: ['u32', ''],
  maxTriangles: ['u32', 'the budget and the capacity of `indices`'],
  maxVertices: ['u32', 'the capacity of `vertices`'],
  round: ['u32', '0: first count (may scale); 1: after the budget step'],
  cullMargin: ['f32', ''],
  backfaceCos: ['f32', ''],
  displaced: ['u32', '1: driven by GpuDisplacement (adaptive.wgsl header)'],
  cullRadius: ['f32', "the map's largest displacement (displaced only)"],
});

/** One dispatch of the ring iteration (ring.wgsl `pass_`), one 256-byte slot each. */
export const RING_PASS = wgslStruct('RingPass', 'one dispatch of the ring iteration (ring.wgsl)', {
  begin: ['u32', "'one': this chunk's workgroups, entries [begin, end) of ringGroups; 'per-block': the"],
  end: ['u32', 'sector threads [begin, end) of this dispatch, and `step` its block'],
  step: ['u32', ''],
  steps: ['u32', "blocks stepped this pass: every ring's all (blocks − 1), or fewer (GpuSubdivision.ringStepsFor)"],
});

/** One wave of the stencil rows (subdivide.wgsl `rows`), one 256-byte slot each. */
export const WAVE_ROWS = wgslStruct('Rows', 'one wave of stencil rows (subdivide.wgsl)', {
  begin: ['u32', 'rows [begin, end) of the table; row r writes point dstBase + r'],
  end: ['u32', ''],
  dstBase: ['u32', ''],
  pad: ['u32', ''],
});

/** One level of the prefix sum (scan.wgsl `scan`). */
export const SCAN_UNIFORM = wgslStruct('Scan', 'one level of the prefix sum (scan.wgsl)', {
  count: ['u32', 'elements in `data`'],
  pad: ['u32', ''],
});

/** The displacement pass's settings (displace-common.wgsl `disp`). */
export const DISP_UNIFORM = wgslStruct('Disp', 'displacement settings (displace-common.wgsl)', {
  segments: ['u32', 'K of the uniform tessellation just encoded (0: adaptive)'],
  numVertices: ['u32', 'its output vertices'],
  vector: ['u32', '1: vector displacement'],
  pad0: ['u32', ''],
  scale: ['f32', ''],
  step: ['f32', 'the difference step h (DisplacedEvaluator.STEP)'],
  width: ['u32', 'map size (displace-uv.wgsl)'],
  height: ['u32', ''],
  channels: ['u32', ''],
  mid: ['f32', 'scalar maps: the value of no displacement'],
  cornerStep: ['f32', 'the step at ptex corners (DisplacedEvaluator.CORNER_STEP)'],
  pad3: ['u32', ''],
});

/** The textured output's weld (textured.wgsl `weld`). */
export const TEXTURED_UNIFORM = wgslStruct(
  'Textured',
  'the UV weld of the textured output, the normal weld of the hard-edged one (textured.wgsl)',
  {
    corners: ['u32', 'triangle corners to weld (3 per triangle)'],
    meshVertices: ['u32', "vertices of the mesh's output"],
    uvVertices: ['u32', "vertices of the UV (normal) output, and of the welded output but weldShadedUVs's"],
    uvStride: ['u32', 'floats per UV (normal) vertex in `uvVertices` (u, v first; the normal at 3)'],
    normalVertices: [
      'u32',
      "weldShadedUVs: vertices of the textured normal cage's output (6 floats, the normal at 3), and of the welded output",
    ],
    pad0: ['u32', ''],
    pad1: ['u32', ''],
    pad2: ['u32', ''],
  },
);

/** Every struct the shaders see (declared by the generated layout.wgsl). */
export const WGSL_STRUCTS: readonly StructLayout[] = [
  TESS_UNIFORM,
  TESS_STATS,
  ADAPTIVE_UNIFORM,
  RING_PASS,
  WAVE_ROWS,
  SCAN_UNIFORM,
  DISP_UNIFORM,
  TEXTURED_UNIFORM,
];
