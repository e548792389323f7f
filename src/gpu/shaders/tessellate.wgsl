// The uniform tessellation pass (mirror: tessellateUniform in src/tess/uniform.ts, whose
// header comment is the layout contract). Three steps: `countFaces` writes each face's
// (vertex block, triangle count); a prefix sum (scan.wgsl) turns them into offsets;
// `finish` writes the totals and the indirect draw arguments; `writeFaces` (one workgroup per
// face) evaluates every point the face owns and writes its triangles.
//
// Written for an emulator as much as for a GPU: SwiftShader runs each block of a shader under a
// lane mask whether any lane takes it or not (both sides of every branch, every loop body at
// least once), so work of different kinds goes in loops of its own over flat work lists, each
// empty for the faces that have none of it, rather than behind a branch per point.

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"
// #include "face-points.wgsl"
// struct Tess, struct Stats: src/gpu/layout.ts (TESS_UNIFORM, TESS_STATS).

@group(0) @binding(0) var<uniform> tess: Tess;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read_write> faceCounts: array<vec2u>; // counts, then (scanned) offsets
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>;    // position, normal
@group(0) @binding(5) var<storage, read_write> indices: array<u32>;
@group(0) @binding(6) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(7) var<storage, read_write> stats: Stats;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32, 13>; // [0..3] drawIndirect; [8..12] drawIndexedIndirect (GpuSubdivision.INDEXED_DRAW_ARGS_OFFSET)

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

@compute @workgroup_size(64)
fn countFaces(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let f = id.x + id.y * groups.x * 64u;
  if (f < plan[H_NUM_FACES]) {
    faceCounts[f] = faceCount(f);
  }
}

@compute @workgroup_size(1)
fn finish() {
  let nF = plan[H_NUM_FACES];
  var total = vec2u(0u);
  if (nF > 0u) {
    total = faceCounts[nF - 1u] + faceCount(nF - 1u);
  }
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
}

// Triangles of cell (i, j) of sub-face c (corner slots a, b, cc, d), at index 2·(c·S² + i + j·S);
// their region code too unless it is 0xffffffff (writeCellCodes writes it).
fn writeCell(S: u32, first: u32, c: u32, i: u32, j: u32, a: u32, b: u32, cc: u32, d: u32, code: u32) {
  let t = first + 2u * (c * S * S + i + j * S);
  if (t + 1u >= tess.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = cc;
  indices[3u * t + 3u] = a;
  indices[3u * t + 4u] = cc;
  indices[3u * t + 5u] = d;
  if (code != 0xffffffffu) {
    triangleInfo[t] = code | HIDE_EDGE_1;
    triangleInfo[t + 1u] = code | HIDE_EDGE_2;
  }
}

// One workgroup per face: its points (writeFacePoints), then its triangles (writeFaceCells).
@compute @workgroup_size(FACE_THREADS)
fn writeFaces(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let f = wid.x + wid.y * groups.x;
  if (f >= plan[H_NUM_FACES] || stats.overflow != 0u) { return; }
  let kind = faceWord(f, 3u);
  if (kind == 0u) { return; }
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let K = tess.segments;
  let block = faceSection(K) + faceCounts[f].x;
  writeFacePoints(f, lid, o, n, p0, K, block);
  writeFaceCells(f, lid, o, n, kind, p0, K, block, faceCounts[f].y);
}

// The region code of every cell of ptex face `ptex` when it is one (when the ptex face is a
// single region that is not a ring or local region), else 0xffffffff.
fn constantCode(faceKind: u32, ptex: u32, S: u32) -> u32 {
  if (plan[plan[H_PTEX] + 2u * ptex] != 0u) { return 0xffffffffu; }
  let k = plan[plan[H_REGION_KIND] + plan[plan[H_PTEX] + 2u * ptex + 1u]];
  if (k == 2u || k == 3u) { return 0xffffffffu; }
  return (faceKind - 1u) | (min(S, 255u) << 8u);
}

// ---- The triangles of one face (writeFaces): two per cell of each sub-face's S×S grid. ----
//
// Interior cells take their four slots by arithmetic. The boundary cells are walked side by side,
// a work item per side: its S points looked up once each (ringSlot) and carried from one cell to
// the next, plus the previous side's last point (4(S − 1) cells per sub-face, S = 1 one cell).
// The region code is the face's one code when it has one (constantCode: a quad that is one patch
// region); the other faces' codes, which vary (a ring walk per cell, regionCode), are written by
// writeCellCodes in a loop of their own, so that only they pay for it (an emulator runs every
// branch: see writeFacePoints).
fn writeFaceCells(f: u32, lid: u32, o: u32, n: u32, kind: u32, p0: u32, K: u32, block: u32, first: u32) {
  let quad = n == 4u;
  let S = select(K / 2u, K, quad);
  let subs = select(n, 1u, quad);
  let inner = S - 1u;
  let nInner = inner * inner;
  let interiorBase = select(block + 1u + n * inner, block, quad);
  let code = select(0xffffffffu, constantCode(kind, p0, S), quad);
  // Interior cells: (i, j) ∈ [1, S−2]².
  let cin = select(0u, S - 2u, S > 2u);
  let nCin = cin * cin;
  for (var idx = lid; idx < subs * nCin; idx += FACE_THREADS) {
    let c = idx / nCin;
    let r = idx - c * nCin;
    let i = r % cin + 1u;
    let j = r / cin + 1u;
    let a = interiorBase + c * nInner + (i - 1u) + (j - 1u) * inner;
    writeCell(S, first, c, i, j, a, a + 1u, a + 1u + inner, a + inner, code);
  }
  // Boundary cells, side by side. Side 0's cell t is (t, 0), side 1's (S−1, t), side 2's
  // (S−1−t, S−1), side 3's (0, S−1−t), for t < S − 1: between the side's points t and t + 1,
  // with one interior corner and one that is interior but for t = 0 (the previous side's last point).
  for (var idx = lid; idx < select(subs * 4u, 0u, S == 1u); idx += FACE_THREADS) {
    let c = idx / 4u;
    let side = idx % 4u;
    let i0 = interiorBase + c * nInner;
    let last = ringSlot(f, o, n, block, c, (side + 3u) % 4u, S - 1u, K).slot;
    var here = ringSlot(f, o, n, block, c, side, 0u, K).slot;
    for (var t = 0u; t + 1u < S; t++) {
      let next = ringSlot(f, o, n, block, c, side, t + 1u, K).slot;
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
      writeCell(S, first, c, g.x, g.y, w.x, w.y, w.z, w.w, code);
      here = next;
    }
  }
  // S = 1: one cell per sub-face, all four corners on the boundary.
  for (var c = lid; c < select(0u, subs, S == 1u); c += FACE_THREADS) {
    writeCell(S, first, c, 0u, 0u, ringSlot(f, o, n, block, c, 0u, 0u, K).slot, ringSlot(f, o, n, block, c, 1u, 0u, K).slot,
              ringSlot(f, o, n, block, c, 2u, 0u, K).slot, ringSlot(f, o, n, block, c, 3u, 0u, K).slot, code);
  }
  writeCellCodes(lid, kind, p0, S, subs, first, code);
}

// The region code of each cell of a face without one code (writeFaceCells; none for the others).
fn writeCellCodes(lid: u32, kind: u32, p0: u32, S: u32, subs: u32, first: u32, code: u32) {
  let cells = S * S;
  for (var idx = lid; idx < select(0u, subs * cells, code == 0xffffffffu); idx += FACE_THREADS) {
    let c = idx / cells;
    let r = idx - c * cells;
    let t = first + 2u * idx;
    if (t + 1u >= tess.maxTriangles) { continue; }
    let cellCode = regionCode(kind, p0 + c, (f32(r % S) + 0.5) / f32(S), (f32(r / S) + 0.5) / f32(S)) | (min(S, 255u) << 8u);
    triangleInfo[t] = cellCode | HIDE_EDGE_1;
    triangleInfo[t + 1u] = cellCode | HIDE_EDGE_2;
  }
}

// ---- Interior points of a face by lines of its patches (writeFacePoints, below). ----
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
  return (x * S + n - 1u) / n;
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
// takes its coarse regions (the line regions' parents), a sub-face goes point by point.
// FINE_LINES_S: src/gpu/layout.ts.

// Whether sub-faces of triangles and n-gons have line regions in this pipeline (GpuSubdivision
// makes one with and one without and takes this one where K/2 ≥ FINE_LINES_S). Without, every
// sub-face of a face has the same work and the scans below start at its own (a constant the
// shader compiler folds: SwiftShader runs spirv-opt, whose dead-branch pass drops the rest; the
// scans over all sub-faces cost Imrod 1.4× the time at K = 6, where no sub-face has lines).
override SUB_FACE_LINES: bool = true;

fn faceRegions(quad: bool, p0: u32, subs: u32, S: u32) -> FaceRegions {
  let depth = lineDepth(p0);
  let lines = depth <= LINE_DEPTH && (quad || (SUB_FACE_LINES && S >= FINE_LINES_S));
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
    let r = cr % per;
    let ri = regionInterior(r % fr.n, fr.n, S);
    let rj = regionInterior(r / fr.n, fr.n, S);
    let cols = ri.y - ri.x;
    if (isLineRegion(fr, cr)) {
      work.x += (rj.y - rj.x) * ((cols + ROW_RUN - 1u) / ROW_RUN);
    } else {
      work.y += (rj.y - rj.x) * cols;
    }
  }
  return work;
}

// Thread lid's share of the interior points (i, j) ∈ [1, S−1]² of the face's sub-faces p0 + c,
// point (i, j) of sub-face c at slot base + c·(S−1)² + (i−1) + (j−1)(S−1), below `capacity`.
fn writeInteriorPoints(lid: u32, fr: FaceRegions, p0: u32, S: u32, base: u32, capacity: u32) {
  let inner = S - 1u;
  let nInner = inner * inner;
  let fsf = f32(S);
  let nr = fr.n;
  let per = nr * nr;
  let work = interiorWork(fr, S);
  // Rows of patch regions: item k's sub-face and region cr (a scan) and its run.
  for (var idx = lid; idx < work.x; idx += FACE_THREADS) {
    var k = idx;
    var cr = 0u;
    var ri = vec2u(0u);
    var rj = vec2u(0u);
    var runs = 0u;
    for (; cr < fr.subs * per; cr++) {
      let r = cr % per;
      ri = regionInterior(r % nr, nr, S);
      rj = regionInterior(r / nr, nr, S);
      runs = (ri.y - ri.x + ROW_RUN - 1u) / ROW_RUN;
      let count = select(0u, (rj.y - rj.x) * runs, isLineRegion(fr, cr));
      if (k < count) { break; }
      k -= count;
    }
    let c = cr / per;
    let rx = (cr % per) % nr;
    let ry = (cr % per) / nr;
    // The patch's coordinates: its domain is n >> shift per side, at (rx, ry) >> shift.
    let lp = regionLinePatch(fr, p0 + c, rx, ry);
    let pid = lp.x;
    let pn = f32(nr >> u32(lp.y));
    let j = rj.x + k / runs;
    let i0 = ri.x + (k % runs) * ROW_RUN;
    let i1 = min(i0 + ROW_RUN, ri.y);
    patchLineReduce(pid, (f32(j) / fsf) * pn - f32(ry >> u32(lp.y)), false);
    let rowSlot = base + c * nInner + (j - 1u) * inner - 1u; // + i
    for (var i = i0; i < i1; i++) {
      let smp = patchLineSample(pid, (f32(i) / fsf) * pn - f32(rx >> u32(lp.y)), pn);
      if (rowSlot + i < capacity) { storeSample(rowSlot + i, smp); }
    }
  }
  // Interior points elsewhere: the sub-face and region found by a scan (without sub-face lines,
  // the sub-face by a division: each has the same points).
  for (var idx = lid; idx < work.y; idx += FACE_THREADS) {
    let each = select(idx / (work.y / fr.subs), 0u, SUB_FACE_LINES);
    var k = idx - each * (work.y / fr.subs);
    var cr = each * per;
    var ri = vec2u(0u);
    var rj = vec2u(0u);
    for (; cr < select(each + 1u, fr.subs, SUB_FACE_LINES) * per; cr++) {
      let r = cr % per;
      ri = regionInterior(r % nr, nr, S);
      rj = regionInterior(r / nr, nr, S);
      let count = select((rj.y - rj.x) * (ri.y - ri.x), 0u, isLineRegion(fr, cr));
      if (k < count) { break; }
      k -= count;
    }
    let c = cr / per;
    let cols = ri.y - ri.x;
    let i = ri.x + k % cols;
    let j = rj.x + k / cols;
    storeVertex(base + c * nInner + (j - 1u) * inner + i - 1u, capacity, p0 + c, f32(i) / fsf, f32(j) / fsf);
  }
}

// ---- The points of one face (writeFaces): the interior (writeInteriorPoints, above), then
// the points on each sub-face's grid boundary this face owns: in a quad's patch regions (see
// writeInteriorPoints) a work item per stretch of a side, the patch reduced once for it;
// elsewhere point by point. ----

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
  for (var cu = 0u; cu < fr.subs * 4u * n; cu++) {
    let u = cu % (4u * n);
    let g = sideRegion(u / n, u % n, n);
    let st = sideStretch(u / n, u % n, n, S);
    if (isLineRegion(fr, (cu / (4u * n)) * n * n + g.y * n + g.x)) { work.x += 1u; } else { work.y += st.y - st.x; }
  }
  return work;
}

fn writeFacePoints(f: u32, lid: u32, o: u32, n: u32, p0: u32, K: u32, block: u32) {
  let quad = n == 4u;
  let S = select(K / 2u, K, quad);
  let subs = select(n, 1u, quad);
  let inner = S - 1u;
  // Slots of sub-face c's interior (i, j) ∈ [1, S−1]² start at block (+ 1 + n(S−1)) + c·(S−1)².
  let fr = faceRegions(quad, p0, subs, S);
  writeInteriorPoints(lid, fr, p0, S, select(block + 1u + n * inner, block, quad), tess.maxVertices);
  let fsf = f32(S);
  let nr = fr.n;
  let work = sideWork(fr, S);
  // Boundary stretches in patch regions, sub-face c's side `side`, stretch q: the points this
  // face owns (face-points.wgsl's ringSlot).
  for (var idx = lid; idx < work.x; idx += FACE_THREADS) {
    var k = idx;
    var cu = 0u;
    for (; cu < subs * 4u * nr; cu++) {
      let u = cu % (4u * nr);
      let g = sideRegion(u / nr, u % nr, nr);
      if (isLineRegion(fr, (cu / (4u * nr)) * nr * nr + g.y * nr + g.x)) {
        if (k == 0u) { break; }
        k -= 1u;
      }
    }
    let c = cu / (4u * nr);
    let side = (cu % (4u * nr)) / nr;
    let q = cu % nr;
    let g = sideRegion(side, q, nr);
    let lp = regionLinePatch(fr, p0 + c, g.x, g.y);
    let pid = lp.x;
    let pn = f32(nr >> u32(lp.y));
    let st = sideStretch(side, q, nr, S);
    let far = side == 1u || side == 2u; // on i = S or j = S (the patch's far edge too: it ends where the face does)
    patchLineReduce(pid, select(0.0, 1.0, far), side == 1u || side == 3u);
    for (var a = st.x; a < st.y; a++) {
      // Without sub-face lines only quads have these stretches (quadSlot: ringSlot without the n-gon cases).
      var p = quadSlot(f, o, side, select(a, S - a, side >= 2u), K);
      if (SUB_FACE_LINES) { p = ringSlot(f, o, n, block, c, side, select(a, S - a, side >= 2u), K); }
      let smp = patchLineSample(pid, (f32(a) / fsf) * pn - f32(q >> u32(lp.y)), pn);
      if (p.write && p.slot < tess.maxVertices) { storeSample(p.slot, smp); }
    }
  }
  // Boundary points elsewhere: sub-face c and its stretch found by a scan (without sub-face
  // lines, the sub-face by a division).
  for (var idx = lid; idx < work.y; idx += FACE_THREADS) {
    let each = select(idx / (work.y / subs), 0u, SUB_FACE_LINES);
    var k = idx - each * (work.y / subs);
    var cu = each * 4u * nr;
    var st = vec2u(0u);
    for (; cu < select(each + 1u, subs, SUB_FACE_LINES) * 4u * nr; cu++) {
      let u = cu % (4u * nr);
      let g = sideRegion(u / nr, u % nr, nr);
      st = sideStretch(u / nr, u % nr, nr, S);
      let count = select(st.y - st.x, 0u, isLineRegion(fr, (cu / (4u * nr)) * nr * nr + g.y * nr + g.x));
      if (k < count) { break; }
      k -= count;
    }
    let c = cu / (4u * nr);
    let side = (cu % (4u * nr)) / nr;
    let a = st.x + k;
    let t = select(a, S - a, side >= 2u);
    let p = ringSlot(f, o, n, block, c, side, t, K);
    let g = sidePoint(side, t, S);
    if (p.write) { storeVertex(p.slot, tess.maxVertices, p0 + c, f32(g.x) / fsf, f32(g.y) / fsf); }
  }
}
