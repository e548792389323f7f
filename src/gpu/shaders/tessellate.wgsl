// The uniform tessellation pass (mirror: tessellateUniform in src/tess/uniform.ts, whose
// header comment is the layout contract). `countFaces` writes each face's work, four pairs of
// counts (faceWork, below); one prefix sum (scan.wgsl) turns them into offsets; `finish` writes
// the totals, the indirect draw arguments and the writers' indirect dispatch grids; then six flat
// writers, each a thread per work item of every face (found by a binary search over the
// offsets), write the points and the triangles; a seventh, `writeInfo`, the triangles' region
// codes, only when the caller asks for them (the 'regions' and 'factors' colourings, the
// wireframe's hidden diagonals).
//
// Flat, not a workgroup per face: a CPU emulator such as SwiftShader runs each block of a shader
// under a lane mask whether any lane takes it or not (both sides of every branch, every loop
// body at least once), so a workgroup per face paid the whole writer's code once per face — at
// K = 4 on Big Guy an empty writer cost half the pass. Each writer here is a small entry point of
// its own with one kind of work, and a SIMD group's lanes take items of neighbouring faces; on a
// GPU the same shape gives full waves whatever a face's size, and writes that neighbouring
// threads make to neighbouring slots.

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"
// #include "face-points.wgsl"
// struct Tess, struct Stats: src/gpu/layout.ts (TESS_UNIFORM, TESS_STATS).

@group(0) @binding(0) var<uniform> tess: Tess;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
// The faces' work, WORK_KINDS pairs per face, kind-major (pair k of face f at k·nF + f), and
// one more (0, 0) whose scanned value is the grand total: counts, then (scanned) offsets. Pair 0
// is (vertex block, triangles) (displace.wgsl reads it as the tessellation's offsets); pair 1
// (interior row runs in patch regions, interior points elsewhere); pair 2 (side stretches in
// patch regions, side points elsewhere); pair 3 (interior cells, boundary walks). After them,
// not scanned, each face's FaceRegions as two pairs (regionsAt): countFaces finds them once, the
// writers read them.
@group(0) @binding(3) var<storage, read_write> faceWork: array<vec2u>;
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>;    // position, normal
@group(0) @binding(5) var<storage, read_write> indices: array<u32>;
@group(0) @binding(6) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(7) var<storage, read_write> stats: Stats;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32, 13>; // [0..3] drawIndirect; [8..12] drawIndexedIndirect (GpuSubdivision.INDEXED_DRAW_ARGS_OFFSET)
// The writers' dispatchWorkgroupsIndirect grids, 3 words each, in WRITER_* order (finish).
@group(0) @binding(9) var<storage, read_write> writeArgs: array<u32, 21>;
// Per writer (tess.blockStride entries each), the face holding its item b·ITEM_BLOCK: where a
// writer thread's search for its face starts (markBlocks, findItem).
@group(0) @binding(10) var<storage, read_write> blockFace: array<u32>;

// Threads per workgroup of the writers (GpuSubdivision sets it: writeWorkgroupSize).
override WRITE_THREADS: u32 = 64u;

// (vertex block size, triangles) of face f for K = tess.segments (tessLayout's faceInteriorCount).
fn faceCount(f: u32) -> vec2u {
  let n = faceWord(f, 1u);
  let K = tess.segments;
  if (faceWord(f, 3u) == 0u) {
    return vec2u(0u);
  }
  if (n == 4u) {
    return vec2u((K - 1u) * (K - 1u), 2u * K * K);
  }
  let M = K / 2u;
  return vec2u(1u + n * (M - 1u) + n * (M - 1u) * (M - 1u), 2u * n * M * M);
}

// One thread per face: its four pairs of work counts (faceWork), zero for a hole.
@compute @workgroup_size(64)
fn countFaces(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let f = id.x + id.y * groups.x * 64u;
  let nF = plan[H_NUM_FACES];
  if (f == 0u) { faceWork[WORK_KINDS * nF] = vec2u(0u); }
  if (f >= nF) { return; }
  let used = faceWord(f, 3u) != 0u;
  let n = faceWord(f, 1u);
  let quad = n == 4u;
  let K = tess.segments;
  let S = select(K / 2u, K, quad);
  let subs = select(n, 1u, quad);
  let fr = faceRegions(quad, faceWord(f, 2u), subs, S);
  let at = regionsAt(f);
  faceWork[at] = vec2u(fr.n, fr.patches);
  faceWork[at + 1u] = vec2u(fr.coarse, fr.subs);
  let cin = select(0u, S - 2u, S > 2u);
  faceWork[f] = faceCount(f);
  faceWork[nF + f] = select(vec2u(0u), interiorWork(fr, S), used);
  faceWork[2u * nF + f] = select(vec2u(0u), sideWork(fr, S), used);
  faceWork[3u * nF + f] = select(vec2u(0u), vec2u(subs * cin * cin, select(subs * 4u, subs, S == 1u)), used);
}

// The grid of `items` threads of WRITE_THREADS each (dispatch.ts grid: x ≤ 65535), or none.
fn writeGrid(w: u32, items: u32, overflow: bool) {
  let groups = select((items + WRITE_THREADS - 1u) / WRITE_THREADS, 0u, overflow);
  let x = max(1u, min(groups, 65535u));
  writeArgs[3u * w] = select(x, 0u, groups == 0u);
  writeArgs[3u * w + 1u] = max(1u, (groups + x - 1u) / x);
  writeArgs[3u * w + 2u] = 1u;
}

// Pair k's total over every face (one component each): its offset where pair k + 1 starts.
fn workTotal(k: u32) -> vec2u {
  let nF = plan[H_NUM_FACES];
  return faceWork[(k + 1u) * nF] - faceWork[k * nF];
}

@compute @workgroup_size(1)
fn finish() {
  let nF = plan[H_NUM_FACES];
  let total = faceWork[nF]; // pair 0 starts at 0: pair 1's first offset is its total
  let nv = faceSection(tess.segments) + total.x;
  stats.vertices = nv;
  stats.triangles = total.y;
  let overflow = nv > tess.maxVertices || total.y > tess.maxTriangles;
  stats.overflow = select(0u, 1u, overflow);
  drawArgs[0] = select(3u * total.y, 0u, overflow);
  drawArgs[1] = 1u;
  drawArgs[2] = 0u;
  drawArgs[3] = 0u;
  // Indexed: indexCount, instanceCount, firstIndex, baseVertex, firstInstance (an engine's index buffer draw).
  drawArgs[8] = drawArgs[0];
  drawArgs[9] = 1u;
  drawArgs[10] = 0u;
  drawArgs[11] = 0u;
  drawArgs[12] = 0u;
  let points = workTotal(1u);
  let sides = workTotal(2u);
  let cells = workTotal(3u);
  writeGrid(WRITER_ROWS, points.x, overflow);
  writeGrid(WRITER_POINTS, points.y, overflow);
  writeGrid(WRITER_STRETCHES, sides.x, overflow);
  writeGrid(WRITER_SIDE_POINTS, sides.y, overflow);
  writeGrid(WRITER_CELLS, cells.x, overflow);
  writeGrid(WRITER_WALKS, cells.y, overflow);
  writeGrid(WRITER_INFO, total.y / 2u, overflow);
}

// ---- The writers' common part: a thread's item and its face. ----

// A writer thread's item number (the grid is 2D past 65535 workgroups).
fn writerItem(id: vec3u, groups: vec3u) -> u32 {
  return id.x + id.y * groups.x * WRITE_THREADS;
}

// Writer w's items: pair k's component comp (0: x, 1: y) of faceWork, in that component's
// units (writeInfo's are triangles, two per item).
fn writerPair(w: u32) -> vec2u {
  var kc = array<vec2u, 7>(vec2u(1u, 0u), vec2u(1u, 1u), vec2u(2u, 0u), vec2u(2u, 1u), vec2u(3u, 0u), vec2u(3u, 1u), vec2u(0u, 1u));
  return kc[w];
}

// After the scan, a thread per face: for each writer, the face of every ITEM_BLOCK-th item
// (blockFace), so that a writer thread searches only the faces of its own block.
@compute @workgroup_size(64)
fn markBlocks(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let f = id.x + id.y * groups.x * 64u;
  let nF = plan[H_NUM_FACES];
  if (f >= nF) { return; }
  for (var w = 0u; w < 7u; w++) {
    let kc = writerPair(w);
    let first = kc.x * nF;
    let base = faceWork[first][kc.y];
    let s = faceWork[first + f][kc.y] - base;
    let e = faceWork[first + f + 1u][kc.y] - base;
    let stride = tess.blockStride;
    let b0 = (s + ITEM_BLOCK - 1u) / ITEM_BLOCK;
    let b1 = min((e + ITEM_BLOCK - 1u) / ITEM_BLOCK, stride);
    for (var b = b0; b < b1; b++) {
      blockFace[w * stride + b] = f;
    }
  }
}

// Writer w's item at v (its component's units): the face holding it — the last face whose
// offset is at most v (faces with none share the next face's offset and lose to it), between
// the faces of v's block and the next block (blockFace) — and v's place within that face, or
// nF when v is past the total (the grid's last workgroup). A binary search by powers of two with
// a select per step, not a branch (an emulator runs every block of a loop body each step).
fn findItem(w: u32, v: u32) -> vec2u {
  let kc = writerPair(w);
  let nF = plan[H_NUM_FACES];
  let first = kc.x * nF;
  let base = faceWork[first][kc.y];
  let total = faceWork[first + nF][kc.y] - base;
  if (v >= total) { return vec2u(nF, 0u); }
  let b = v / ITEM_BLOCK;
  var f = blockFace[w * tess.blockStride + b];
  let last = select(nF - 1u, blockFace[w * tess.blockStride + b + 1u], (b + 1u) * ITEM_BLOCK < total);
  let span = last - f;
  for (var step = select(0u, 1u << firstLeadingBit(span), span > 0u); step > 0u; step >>= 1u) {
    let next = f + step;
    f = select(f, next, (next <= last) & (faceWork[first + min(next, last)][kc.y] - base <= v));
  }
  return vec2u(f, v - (faceWork[first + f][kc.y] - base));
}

// Where face f's FaceRegions are in faceWork (after the scanned pairs and the total).
fn regionsAt(f: u32) -> u32 {
  return WORK_KINDS * plan[H_NUM_FACES] + 1u + 2u * f;
}

// Face f's FaceRegions, as countFaces found them.
fn regionsOf(f: u32) -> FaceRegions {
  let at = regionsAt(f);
  let a = faceWork[at];
  let b = faceWork[at + 1u];
  var fr: FaceRegions;
  fr.n = a.x;
  fr.patches = a.y;
  fr.coarse = b.x;
  fr.subs = b.y;
  return fr;
}

// What every writer reads of its face f.
struct Face {
  f: u32,
  o: u32,
  n: u32,
  kind: u32,
  p0: u32,
  K: u32,
  quad: bool,
  S: u32,
  subs: u32,
  block: u32,      // the first slot of its vertex block
  first: u32,      // its first triangle
  interior: u32,   // the first slot of its sub-faces' interior points
};

fn faceOf(f: u32) -> Face {
  var fc: Face;
  fc.f = f;
  fc.o = faceWord(f, 0u);
  fc.n = faceWord(f, 1u);
  fc.p0 = faceWord(f, 2u);
  fc.kind = faceWord(f, 3u);
  fc.K = tess.segments;
  fc.quad = fc.n == 4u;
  fc.S = select(fc.K / 2u, fc.K, fc.quad);
  fc.subs = select(fc.n, 1u, fc.quad);
  fc.block = faceSection(fc.K) + faceWork[f].x;
  fc.first = faceWork[f].y;
  fc.interior = select(fc.block + 1u + fc.n * (fc.S - 1u), fc.block, fc.quad);
  return fc;
}

// Triangles of cell (i, j) of sub-face c (corner slots a, b, cc, d), at index 2·(c·S² + i + j·S).
fn writeCell(S: u32, first: u32, c: u32, i: u32, j: u32, a: u32, b: u32, cc: u32, d: u32) {
  let t = first + 2u * (c * S * S + i + j * S);
  if (t + 1u >= tess.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = cc;
  indices[3u * t + 3u] = a;
  indices[3u * t + 4u] = cc;
  indices[3u * t + 5u] = d;
}

// The region code of every cell of ptex face `ptex` when it is one (when the ptex face is a
// single region that is not a ring or local region), else 0xffffffff.
fn constantCode(faceKind: u32, ptex: u32, S: u32) -> u32 {
  if (plan[plan[H_PTEX] + 2u * ptex] != 0u) { return 0xffffffffu; }
  let k = plan[plan[H_REGION_KIND] + plan[plan[H_PTEX] + 2u * ptex + 1u]];
  if (k == 2u || k == 3u) { return 0xffffffffu; }
  return (faceKind - 1u) | (min(S, 255u) << 8u);
}

// ---- The triangles: two per cell of each sub-face's S×S grid. ----

// Interior cells (i, j) ∈ [1, S−2]², a thread each: their slots by arithmetic.
@compute @workgroup_size(WRITE_THREADS)
fn writeCells(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_CELLS, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let S = fc.S;
  let inner = S - 1u;
  let cin = S - 2u;
  let c = it.y / (cin * cin);
  let r = it.y - c * cin * cin;
  let i = r % cin + 1u;
  let j = r / cin + 1u;
  let a = fc.interior + c * inner * inner + (i - 1u) + (j - 1u) * inner;
  writeCell(S, fc.first, c, i, j, a, a + 1u, a + 1u + inner, a + inner);
}

// Boundary cells, a thread per side of a sub-face walking its cells (S = 1: a thread per
// sub-face's one cell, all four corners on the boundary). Side 0's cell t is (t, 0), side 1's
// (S−1, t), side 2's (S−1−t, S−1), side 3's (0, S−1−t), for t < S − 1: between the side's points
// t and t + 1, with one interior corner and one that is interior but for t = 0 (the previous
// side's last point); the side's points are looked up once each (ringSlot) and carried from one
// cell to the next.
@compute @workgroup_size(WRITE_THREADS)
fn writeWalks(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_WALKS, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let f = fc.f;
  let o = fc.o;
  let n = fc.n;
  let K = fc.K;
  let S = fc.S;
  let block = fc.block;
  let first = fc.first;
  let inner = S - 1u;
  if (S == 1u) {
    let c = it.y;
    writeCell(S, first, c, 0u, 0u, ringSlot(f, o, n, block, c, 0u, 0u, K).slot, ringSlot(f, o, n, block, c, 1u, 0u, K).slot,
              ringSlot(f, o, n, block, c, 2u, 0u, K).slot, ringSlot(f, o, n, block, c, 3u, 0u, K).slot);
    return;
  }
  let c = it.y / 4u;
  let side = it.y % 4u;
  let i0 = fc.interior + c * inner * inner;
  let last = sideSlot(sideSlots(f, o, n, block, c, (side + 3u) % 4u, K), S - 1u).slot;
  let along = sideSlots(f, o, n, block, c, side, K);
  var here = along.first.slot;
  for (var t = 0u; t + 1u < S; t++) {
    let next = sideSlot(along, t + 1u).slot;
    // g: the cell (i, j); the always-interior corner and the other one (sidePoint's order: a, b, cc, d).
    var g: vec2u;
    var w: vec4u;
    if (side == 0u) {
      g = vec2u(t, 0u);
      w = vec4u(here, next, i0 + t, select(i0 + t - 1u, last, t == 0u));                 // a, b, cc = (t+1, 1), d = (t, 1)
    } else if (side == 1u) {
      g = vec2u(S - 1u, t);
      w = vec4u(select(i0 + (S - 2u) + (t - 1u) * inner, last, t == 0u), here, next, i0 + (S - 2u) + t * inner);
    } else if (side == 2u) {
      g = vec2u(S - 1u - t, S - 1u);
      w = vec4u(i0 + (S - 2u - t) + (S - 2u) * inner, select(i0 + (S - 1u - t) + (S - 2u) * inner, last, t == 0u), here, next);
    } else {
      g = vec2u(0u, S - 1u - t);
      w = vec4u(next, i0 + (S - 2u - t) * inner, select(i0 + (S - 1u - t) * inner, last, t == 0u), here);
    }
    writeCell(S, first, c, g.x, g.y, w.x, w.y, w.z, w.w);
    here = next;
  }
}

// The region code of each cell (triangleInfo), a thread per cell, with the hidden diagonal of
// its two triangles: the face's one code where it has one, else the code at the cell's centre.
// Recorded only when the caller asks (TessellationSettings.triangleInfo).
@compute @workgroup_size(WRITE_THREADS)
fn writeInfo(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_INFO, 2u * writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let S = fc.S;
  let idx = it.y / 2u;
  let t = fc.first + it.y;
  if (t + 1u >= tess.maxTriangles) { return; }
  let cells = S * S;
  let c = idx / cells;
  let r = idx - c * cells;
  var code = select(0xffffffffu, constantCode(fc.kind, fc.p0, S), fc.quad);
  if (code == 0xffffffffu) {
    code = regionCode(fc.kind, fc.p0 + c, (f32(r % S) + 0.5) / f32(S), (f32(r / S) + 0.5) / f32(S)) | (min(S, 255u) << 8u);
  }
  triangleInfo[t] = code | HIDE_EDGE_1;
  triangleInfo[t + 1u] = code | HIDE_EDGE_2;
}

// ---- Interior points of a face by lines of its patches (writeRows, writePoints, below). ----
//
// A ptex face splits into line regions (plan/lineRegions.ts: 2^L × 2^L, L ≤ LINE_DEPTH: a
// quad's regions or, next to a ring cell, their quarters; a sub-face's, L ≤ 1). A line region
// that is one stored patch or part of one (lineRegionPatch; a ring cell's quarters away from
// the EV are the ring's block patches) goes by lines of the patch: its interior points by rows,
// a work item a run of up to ROW_RUN points of a row, the patch reduced once per item
// (patchLineReduce). Every other point — at EVs, in local regions, deeper faces, sub-faces on
// coarse grids — goes point by point (evaluatePtex). Each kind has a loop of its own over a flat
// list of its work (an item found by a scan over at most 32 sub-face regions), not a branch per
// point or a loop per region: an emulator runs both sides of every branch and every loop's body
// at least once (SwiftShader runs each block under a lane mask, taken or not), a GPU every side
// its wave diverges on.

// Interior points of one row per work item (GpuSubdivision sets it, rowRunLength: a whole row on a
// CPU emulator, where a row's reduction serves every sample; a few on a GPU, whose many threads
// per face need more work items than rows).
override ROW_RUN: u32 = 4u;

// Deepest line regions (a face with deeper regions, rare, goes point by point): LINE_DEPTH and
// NO_LINES, plan/records.ts.

fn lineDepth(ptex: u32) -> u32 {
  return plan[plan[H_LINE_REGIONS] + 2u * ptex];
}

// Line region (x, y) of ptex face `ptex` (DescentEvaluator.linePatch): its patch id (−1: none)
// and shift (the patch spans 2^shift × 2^shift line regions: its domain is 2^(L − shift) per side).
fn lineRegionPatch(ptex: u32, x: u32, y: u32) -> vec2i {
  let n = 1u << lineDepth(ptex);
  let e = planI32(plan[H_LINE_ENTRIES] + plan[plan[H_LINE_REGIONS] + 2u * ptex + 1u] + y * n + x);
  return select(vec2i(e >> 1u, e & 1), vec2i(-1, 0), e < 0);
}

// The first grid index (of 0..S) in region x of n along one direction: regionPoint's
// min(n − 1, floor(u·n)) at u = i/S, in integers (the same split: i·n/S is a dyadic rational
// exactly where it is an integer, and at least 1/S from one elsewhere).
fn regionFirst(x: u32, n: u32, S: u32) -> u32 {
  return (x * S + n - 1u) >> countTrailingZeros(n); // n: a power of two
}

// Interior grid indices [x, y) of region q of n along one direction.
fn regionInterior(q: u32, n: u32, S: u32) -> vec2u {
  let a = max(1u, regionFirst(q, n, S));
  return vec2u(a, max(a, min(S, regionFirst(q + 1u, n, S))));
}

// A face's line regions: n per side of each of its `subs` sub-faces (1 where it has none), which
// are one stored patch or part of one (bit c·n² + y·n + x for sub-face c: a quad's 16 at most, a
// sub-face's 4 at most, 8 sub-faces at most: lineRegions.ts), and whether they are the line
// regions' parents (coarse).
struct FaceRegions {
  n: u32,
  subs: u32,
  patches: u32,
  coarse: u32,
};

// Below this many samples per side a line region of a quarter of a region — a quad's next to a
// ring cell, any of a sub-face's at n = 2 — holds too few points to pay for its reduction
// (SwiftShader, Monster Frog at K = 6: 1.27× the time; Big Guy at K = 10: 0.78×): a quad then
// takes its coarse regions (the line regions' parents). A sub-face goes by lines from
// SUB_FACE_LINES_S samples per side (since the writers read its regions, found once per face),
// point by point below. FINE_LINES_S, SUB_FACE_LINES_S: src/gpu/layout.ts.

// Whether sub-faces of triangles and n-gons have line regions in this pipeline (GpuSubdivision
// makes one with and one without and takes this one where K/2 ≥ SUB_FACE_LINES_S). Without,
// every sub-face of a face has the same work and the scans below start at its own (a constant
// the shader compiler folds: SwiftShader runs spirv-opt, whose dead-branch pass drops the rest).
override SUB_FACE_LINES: bool = true;

fn faceRegions(quad: bool, p0: u32, subs: u32, S: u32) -> FaceRegions {
  let depth = lineDepth(p0);
  let lines = depth <= LINE_DEPTH && (quad || (SUB_FACE_LINES && S >= SUB_FACE_LINES_S));
  var fr: FaceRegions;
  fr.subs = subs;
  fr.coarse = select(0u, depth - plan[plan[H_PTEX] + 2u * p0], quad && lines && S < FINE_LINES_S);
  fr.n = select(1u, 1u << (min(depth, LINE_DEPTH) - fr.coarse), lines);
  fr.patches = 0u;
  let per = fr.n * fr.n;
  for (var cr = 0u; cr < select(0u, subs * per, lines); cr++) {
    let r = cr % per;
    if (regionLinePatch(fr, p0 + cr / per, r % fr.n, r / fr.n).x >= 0) { fr.patches |= 1u << cr; }
  }
  return fr;
}

// Region (x, y) of ptex face p's regions: its patch (−1: none) and shift (the patch spans
// 2^shift × 2^shift of these regions: its domain is n >> shift per side).
fn regionLinePatch(fr: FaceRegions, p: u32, x: u32, y: u32) -> vec2i {
  let e = lineRegionPatch(p, x << fr.coarse, y << fr.coarse);
  return select(vec2i(-1, 0), vec2i(e.x, e.y - i32(fr.coarse)), e.x >= 0 && e.y >= i32(fr.coarse));
}

fn isLineRegion(fr: FaceRegions, cr: u32) -> bool {
  return ((fr.patches >> cr) & 1u) != 0u;
}

// Interior work of the face's S×S grids: (runs of rows in patch regions, points elsewhere).
fn interiorWork(fr: FaceRegions, S: u32) -> vec2u {
  var work = vec2u(0u);
  let per = fr.n * fr.n;
  for (var cr = 0u; cr < fr.subs * per; cr++) {
    let r = cr & (per - 1u);
    let ri = regionInterior(r & (fr.n - 1u), fr.n, S);
    let rj = regionInterior(r >> countTrailingZeros(fr.n), fr.n, S);
    let cols = ri.y - ri.x;
    if (isLineRegion(fr, cr)) {
      work.x += (rj.y - rj.x) * ((cols + ROW_RUN - 1u) / ROW_RUN);
    } else {
      work.y += (rj.y - rj.x) * cols;
    }
  }
  return work;
}

// The interior points (i, j) ∈ [1, S−1]² of the face's sub-faces p0 + c, point (i, j) of
// sub-face c at slot fc.interior + c·(S−1)² + (i−1) + (j−1)(S−1), below the capacity.

// Rows of patch regions, a thread per run of up to ROW_RUN points of a row: the item's sub-face
// and region cr found by a scan over the face's regions, the patch reduced once for the run.
@compute @workgroup_size(WRITE_THREADS)
fn writeRows(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_ROWS, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let S = fc.S;
  let fr = regionsOf(fc.f);
  let inner = S - 1u;
  let nInner = inner * inner;
  let fsf = f32(S);
  let nr = fr.n;
  let per = nr * nr;
  var k = it.y;
  var cr = 0u;
  var ri = vec2u(0u);
  var rj = vec2u(0u);
  var runs = 0u;
  for (; cr < fr.subs * per; cr++) {
    let r = cr & (per - 1u);
    ri = regionInterior(r & (nr - 1u), nr, S);
    rj = regionInterior(r >> countTrailingZeros(nr), nr, S);
    runs = (ri.y - ri.x + ROW_RUN - 1u) / ROW_RUN;
    let count = select(0u, (rj.y - rj.x) * runs, isLineRegion(fr, cr));
    if (k < count) { break; }
    k -= count;
  }
  let c = cr >> countTrailingZeros(per);
  let rx = cr & (nr - 1u);
  let ry = (cr & (per - 1u)) >> countTrailingZeros(nr);
  // The patch's coordinates: its domain is n >> shift per side, at (rx, ry) >> shift.
  let lp = regionLinePatch(fr, fc.p0 + c, rx, ry);
  let pid = lp.x;
  let pn = f32(nr >> u32(lp.y));
  let j = rj.x + k / runs;
  let i0 = ri.x + (k % runs) * ROW_RUN;
  let i1 = min(i0 + ROW_RUN, ri.y);
  patchLineReduce(pid, (f32(j) / fsf) * pn - f32(ry >> u32(lp.y)), false);
  let rowSlot = fc.interior + c * nInner + (j - 1u) * inner - 1u; // + i
  // Along a line with no sharpness the samples' weights are plain B-spline weights (the same
  // numbers curveWeights gives there); a loop each, so a run pays for curveWeights' loop only
  // where the line has sharpness.
  let plain = patchLineSmooth(pid);
  for (var i = i0; i < select(i0, i1, plain); i++) {
    let smp = patchLineSampleWith(bsplineWeights((f32(i) / fsf) * pn - f32(rx >> u32(lp.y))), pn);
    if (rowSlot + i < tess.maxVertices) { storeSample(rowSlot + i, smp); }
  }
  for (var i = i0; i < select(i1, i0, plain); i++) {
    let smp = patchLineSample(pid, (f32(i) / fsf) * pn - f32(rx >> u32(lp.y)), pn);
    if (rowSlot + i < tess.maxVertices) { storeSample(rowSlot + i, smp); }
  }
}

// Interior points elsewhere, a thread each: the sub-face and region found by a scan (without
// sub-face lines, the sub-face by a division: each has the same points).
@compute @workgroup_size(WRITE_THREADS)
fn writePoints(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_POINTS, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let S = fc.S;
  let fr = regionsOf(fc.f);
  let inner = S - 1u;
  let nInner = inner * inner;
  let fsf = f32(S);
  let nr = fr.n;
  let per = nr * nr;
  let all = faceWork[plan[H_NUM_FACES] + fc.f + 1u].y - faceWork[plan[H_NUM_FACES] + fc.f].y; // this face's points
  let each = select(it.y / (all / fr.subs), 0u, SUB_FACE_LINES);
  var k = it.y - each * (all / fr.subs);
  var cr = each * per;
  var ri = vec2u(0u);
  var rj = vec2u(0u);
  for (; cr < select(each + 1u, fr.subs, SUB_FACE_LINES) * per; cr++) {
    let r = cr & (per - 1u);
    ri = regionInterior(r & (nr - 1u), nr, S);
    rj = regionInterior(r >> countTrailingZeros(nr), nr, S);
    let count = select((rj.y - rj.x) * (ri.y - ri.x), 0u, isLineRegion(fr, cr));
    if (k < count) { break; }
    k -= count;
  }
  let c = cr >> countTrailingZeros(per);
  let cols = ri.y - ri.x;
  let i = ri.x + k % cols;
  let j = rj.x + k / cols;
  storeVertex(fc.interior + c * nInner + (j - 1u) * inner + i - 1u, tess.maxVertices, fc.p0 + c, f32(i) / fsf, f32(j) / fsf);
}

// ---- The points on each sub-face's grid boundary that this face owns (face-points.wgsl's
// ringSlot): in patch regions a thread per stretch of a side, the patch reduced once for it;
// elsewhere a thread per point. ----

// Grid coordinates a ∈ [x, y) along side `side` in region q of n (sides 0 and 1 hold a = t of
// [0, S), sides 2 and 3 a = S − t of (0, S]; sidePoint's numbering).
fn sideStretch(side: u32, q: u32, n: u32, S: u32) -> vec2u {
  let lo = max(select(0u, 1u, side >= 2u), regionFirst(q, n, S));
  let hi = min(select(S, S + 1u, side >= 2u), select(regionFirst(q + 1u, n, S), S + 1u, q + 1u == n));
  return vec2u(lo, max(lo, hi));
}

// Region (x, y) of side `side`'s stretch q: q along the side, the first or the last across it.
fn sideRegion(side: u32, q: u32, n: u32) -> vec2u {
  let across = select(0u, n - 1u, side == 1u || side == 2u);
  return select(vec2u(q, across), vec2u(across, q), side == 1u || side == 3u);
}

// The boundary work of the face's grids: (stretches of sides in patch regions, side points elsewhere).
fn sideWork(fr: FaceRegions, S: u32) -> vec2u {
  var work = vec2u(0u);
  let n = fr.n;
  let l = countTrailingZeros(n); // n: a power of two
  for (var cu = 0u; cu < fr.subs * 4u * n; cu++) {
    let u = cu & (4u * n - 1u);
    let g = sideRegion(u >> l, u & (n - 1u), n);
    let st = sideStretch(u >> l, u & (n - 1u), n, S);
    if (isLineRegion(fr, ((cu >> (l + 2u)) << (2u * l)) + g.y * n + g.x)) { work.x += 1u; } else { work.y += st.y - st.x; }
  }
  return work;
}

// Boundary stretches in patch regions, sub-face c's side `side`, stretch q: the points this
// face owns.
@compute @workgroup_size(WRITE_THREADS)
fn writeStretches(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_STRETCHES, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let f = fc.f;
  let S = fc.S;
  let K = fc.K;
  let fr = regionsOf(fc.f);
  let fsf = f32(S);
  let nr = fr.n;
  let l = countTrailingZeros(nr); // nr: a power of two
  var k = it.y;
  var cu = 0u;
  for (; cu < fc.subs * 4u * nr; cu++) {
    let u = cu & (4u * nr - 1u);
    let g = sideRegion(u >> l, u & (nr - 1u), nr);
    if (isLineRegion(fr, ((cu >> (l + 2u)) << (2u * l)) + g.y * nr + g.x)) {
      if (k == 0u) { break; }
      k -= 1u;
    }
  }
  let c = cu >> (l + 2u);
  let side = (cu & (4u * nr - 1u)) >> l;
  let q = cu & (nr - 1u);
  let g = sideRegion(side, q, nr);
  let lp = regionLinePatch(fr, fc.p0 + c, g.x, g.y);
  let pid = lp.x;
  let pn = f32(nr >> u32(lp.y));
  let st = sideStretch(side, q, nr, S);
  let far = side == 1u || side == 2u; // on i = S or j = S (the patch's far edge too: it ends where the face does)
  patchLineReduce(pid, select(0.0, 1.0, far), side == 1u || side == 3u);
  // As writeRows: a loop for a line without sharpness, one for a line with. The side's slots
  // are looked up once (sideSlots; without sub-face lines only quads have these stretches).
  let plain = patchLineSmooth(pid);
  let ss = sideSlots(f, fc.o, select(4u, fc.n, SUB_FACE_LINES), fc.block, c, side, K);
  for (var a = st.x; a < select(st.x, st.y, plain); a++) {
    let p = sideSlot(ss, select(a, S - a, side >= 2u));
    let smp = patchLineSampleWith(bsplineWeights((f32(a) / fsf) * pn - f32(q >> u32(lp.y))), pn);
    if (p.write && p.slot < tess.maxVertices) { storeSample(p.slot, smp); }
  }
  for (var a = st.x; a < select(st.y, st.x, plain); a++) {
    let p = sideSlot(ss, select(a, S - a, side >= 2u));
    let smp = patchLineSample(pid, (f32(a) / fsf) * pn - f32(q >> u32(lp.y)), pn);
    if (p.write && p.slot < tess.maxVertices) { storeSample(p.slot, smp); }
  }
}

// Boundary points elsewhere, a thread each: sub-face c and its stretch found by a scan (without
// sub-face lines, the sub-face by a division).
@compute @workgroup_size(WRITE_THREADS)
fn writeSidePoints(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let it = findItem(WRITER_SIDE_POINTS, writerItem(id, groups));
  if (it.x >= plan[H_NUM_FACES]) { return; }
  let fc = faceOf(it.x);
  let f = fc.f;
  let S = fc.S;
  let subs = fc.subs;
  let fr = regionsOf(f);
  let fsf = f32(S);
  let nr = fr.n;
  let l = countTrailingZeros(nr); // nr: a power of two
  let all = faceWork[2u * plan[H_NUM_FACES] + f + 1u].y - faceWork[2u * plan[H_NUM_FACES] + f].y; // this face's points
  let each = select(it.y / (all / subs), 0u, SUB_FACE_LINES);
  var k = it.y - each * (all / subs);
  var cu = each * 4u * nr;
  var st = vec2u(0u);
  for (; cu < select(each + 1u, subs, SUB_FACE_LINES) * 4u * nr; cu++) {
    let u = cu & (4u * nr - 1u);
    let g = sideRegion(u >> l, u & (nr - 1u), nr);
    st = sideStretch(u >> l, u & (nr - 1u), nr, S);
    let count = select(st.y - st.x, 0u, isLineRegion(fr, ((cu >> (l + 2u)) << (2u * l)) + g.y * nr + g.x));
    if (k < count) { break; }
    k -= count;
  }
  let c = cu >> (l + 2u);
  let side = (cu & (4u * nr - 1u)) >> l;
  let a = st.x + k;
  let t = select(a, S - a, side >= 2u);
  let p = ringSlot(f, fc.o, fc.n, fc.block, c, side, t, fc.K);
  let g = sidePoint(side, t, S);
  if (p.write) { storeVertex(p.slot, tess.maxVertices, fc.p0 + c, f32(g.x) / fsf, f32(g.y) / fsf); }
}
