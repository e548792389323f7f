// The uniform tessellation pass (mirror: tessellateUniform in src/tess/uniform.ts, whose
// header comment is the layout contract). Three steps: `countFaces` writes each face's
// (vertex block, triangle count); a prefix sum (scan.wgsl) turns them into offsets;
// `finish` writes the totals and the indirect draw arguments; `writeFaces` (one workgroup per
// face) evaluates every point the face owns and writes its triangles. Prepended: evaluate.wgsl,
// tess-common.wgsl, face-points.wgsl.

struct Tess {
  segments: u32,        // K (even when the cage has non-quads)
  maxVertices: u32,     // capacity of `vertices` (in vertices)
  maxTriangles: u32,    // capacity of `indices` (in triangles)
  pad: u32,
};

struct Stats {
  vertices: u32,        // the output's size for these settings …
  triangles: u32,
  overflow: u32,        // 1: it would not fit the buffers, nothing is written or drawn
  pad: u32,
};

@group(0) @binding(0) var<uniform> tess: Tess;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read_write> faceCounts: array<vec2u>; // counts, then (scanned) offsets
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>;    // position, normal
@group(0) @binding(5) var<storage, read_write> indices: array<u32>;
@group(0) @binding(6) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(7) var<storage, read_write> stats: Stats;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32, 4>;

// Interior points per work item of writeFaces: consecutive points of one row (GpuSubdivision
// sets it: a whole row on a CPU emulator, where a row's reduction is reused by every sample;
// a few on a GPU, whose many threads per face need more work items than rows).
override ROW_RUN: u32 = 4u;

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
}

fn writeTriangle(t: u32, a: u32, b: u32, c: u32, code: u32) {
  if (t >= tess.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = c;
  triangleInfo[t] = code;
}


// The slot of grid point (i, j) of sub-face c (grid 0..S; its interior slots from `inner0`).
fn slotAt(f: u32, o: u32, n: u32, block: u32, c: u32, S: u32, inner0: u32, i: u32, j: u32) -> u32 {
  if (i > 0u && i < S && j > 0u && j < S) { return inner0 + (i - 1u) + (j - 1u) * (S - 1u); }
  var s = 3u;
  var t = S - j;
  if (j == S && i > 0u) { s = 2u; t = S - i; }
  if (i == S && j < S) { s = 1u; t = j; }
  if (j == 0u && i < S) { s = 0u; t = i; }
  return ringSlot(f, o, n, block, c, s, t, tess.segments).slot;
}

// Boundary cell r (0 ≤ r < max(1, 4(S−1))) of an S×S grid of cells.
fn ringCell(S: u32, r: u32) -> vec2u {
  if (S == 1u) { return vec2u(0u); }
  let L = S - 1u;
  let t = r % L;
  switch (r / L) {
    case 0u: { return vec2u(t, 0u); }
    case 1u: { return vec2u(L, t); }
    case 2u: { return vec2u(L - t, L); }
    default: { return vec2u(0u, L - t); }
  }
}

// Triangles of cell (i, j) of sub-face c (corner slots a, b, cc, d), at index 2·(c·S² + i + j·S).
fn writeCell(kind: u32, ptex: u32, S: u32, first: u32, c: u32, i: u32, j: u32, a: u32, b: u32, cc: u32, d: u32, faceCode: u32) {
  var code = faceCode;
  if (code == 0xffffffffu) {
    code = regionCode(kind, ptex, (f32(i) + 0.5) / f32(S), (f32(j) + 0.5) / f32(S)) | (min(S, 255u) << 8u);
  }
  let t = first + 2u * (c * S * S + i + j * S);
  writeTriangle(t, a, b, cc, code | HIDE_EDGE_1);
  writeTriangle(t + 1u, a, cc, d, code | HIDE_EDGE_2);
}

// One workgroup per face: its points (face-points.wgsl's visitFacePoints: interior points by
// arithmetic, the grid boundary's through ringSlot), then its triangles: the interior cells
// take their four slots by arithmetic and only the boundary cells look theirs up. The region code is
// one value for the whole sub-face when its ptex face is a single patch region (depth 0).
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
  let first = faceCounts[f].y;
  let quad = n == 4u;
  let S = select(K / 2u, K, quad);
  let subs = select(n, 1u, quad);
  let inner = S - 1u;
  // Slots of sub-face c's interior (i, j) ∈ [1, S−1]² start at interiorBase + c·(S−1)².
  let interiorBase = select(block + 1u + n * inner, block, quad);
  let nInner = inner * inner;
  // Its points. A quad that is one stored patch (singlePatch; a triangle's or n-gon's sub-faces
  // never are: their centre corner is extraordinary) goes by lines of the patch: its interior
  // by rows, a work item a run of up to ROW_RUN consecutive points of a row, and its four sides
  // a work item each, the patch reduced once per item (patchLineReduce). Every other face goes
  // point by point (evaluatePtex). Two sets of loops, each empty for the other kind of face,
  // not one loop with a branch per point: an emulator runs both sides of every branch
  // (SwiftShader runs each block under a lane mask, taken or not), a GPU every side its wave
  // diverges on.
  let pid = select(-1, singlePatch(p0), quad);
  let onePatch = u32(pid >= 0);
  let fsf = f32(S);
  let runs = (inner + ROW_RUN - 1u) / ROW_RUN;
  for (var idx = lid; idx < onePatch * inner * runs; idx += FACE_THREADS) {
    let j = idx / runs + 1u;
    let i0 = (idx % runs) * ROW_RUN + 1u;
    let i1 = min(i0 + ROW_RUN, S);
    patchLineReduce(pid, f32(j) / fsf, false);
    let rowSlot = interiorBase + (j - 1u) * inner - 1u; // + i
    for (var i = i0; i < i1; i++) {
      let smp = patchLineSample(pid, f32(i) / fsf);
      if (rowSlot + i < tess.maxVertices) { storeSample(rowSlot + i, smp); }
    }
  }
  // The sides' points this face owns (face-points.wgsl's ringSlot). Side 0: row v = 0, 1: column
  // u = 1, 2: row v = 1, 3: column u = 0; point t from the side's first corner (sidePoint).
  for (var side = lid; side < onePatch * 4u; side += FACE_THREADS) {
    patchLineReduce(pid, select(0.0, 1.0, side == 1u || side == 2u), side == 1u || side == 3u);
    for (var t = 0u; t < S; t++) {
      let p = ringSlot(f, o, n, block, 0u, side, t, K);
      let smp = patchLineSample(pid, select(f32(t), f32(S - t), side >= 2u) / fsf);
      if (p.write && p.slot < tess.maxVertices) { storeSample(p.slot, smp); }
    }
  }
  // Point by point: each sub-face's interior, then its grid boundary's points this face owns.
  for (var idx = lid; idx < (1u - onePatch) * subs * nInner; idx += FACE_THREADS) {
    let c = idx / nInner;
    let r = idx - c * nInner;
    storeVertex(interiorBase + idx, tess.maxVertices, p0 + c, f32(r % inner + 1u) / fsf, f32(r / inner + 1u) / fsf);
  }
  for (var idx = lid; idx < (1u - onePatch) * subs * 4u * S; idx += FACE_THREADS) {
    let c = idx / (4u * S);
    let r = idx - c * 4u * S;
    let side = r / S;
    let t = r % S;
    let p = ringSlot(f, o, n, block, c, side, t, K);
    let q = sidePoint(side, t, S);
    if (p.write) { storeVertex(p.slot, tess.maxVertices, p0 + c, f32(q.x) / fsf, f32(q.y) / fsf); }
  }
  // Interior cells: (i, j) ∈ [1, S−2]².
  let cin = select(0u, S - 2u, S > 2u);
  let nCin = cin * cin;
  for (var idx = lid; idx < subs * nCin; idx += FACE_THREADS) {
    let c = idx / nCin;
    let r = idx - c * nCin;
    let i = r % cin + 1u;
    let j = r / cin + 1u;
    let a = interiorBase + c * nInner + (i - 1u) + (j - 1u) * inner;
    writeCell(kind, p0 + c, S, first, c, i, j, a, a + 1u, a + 1u + inner, a + inner, constantCode(kind, p0 + c, S));
  }
  // Boundary cells: their corners on the grid's boundary go through ringSlot.
  let nRing = max(1u, 4u * inner);
  for (var idx = lid; idx < subs * nRing; idx += FACE_THREADS) {
    let c = idx / nRing;
    let q = ringCell(S, idx - c * nRing);
    let i0 = interiorBase + c * nInner;
    let a = slotAt(f, o, n, block, c, S, i0, q.x, q.y);
    let b = slotAt(f, o, n, block, c, S, i0, q.x + 1u, q.y);
    let cc = slotAt(f, o, n, block, c, S, i0, q.x + 1u, q.y + 1u);
    let d = slotAt(f, o, n, block, c, S, i0, q.x, q.y + 1u);
    writeCell(kind, p0 + c, S, first, c, q.x, q.y, a, b, cc, d, constantCode(kind, p0 + c, S));
  }
}

// The region code of every cell of ptex face `ptex` when it is one (when the ptex face is a
// single region that is not a ring or local region), else 0xffffffff.
fn constantCode(faceKind: u32, ptex: u32, S: u32) -> u32 {
  if (plan[plan[H_PTEX] + 2u * ptex] != 0u) { return 0xffffffffu; }
  let k = plan[plan[H_REGION_KIND] + plan[plan[H_PTEX] + 2u * ptex + 1u]];
  if (k == 2u || k == 3u) { return 0xffffffffu; }
  return (faceKind - 1u) | (min(S, 255u) << 8u);
}
