// The uniform tessellation pass (mirror: tessellateUniform in src/tess/uniform.ts, whose
// header comment is the layout contract). Three steps: `countFaces` writes each face's
// (vertex block, triangle count); a prefix sum (scan.wgsl) turns them into offsets;
// `finish` writes the totals and the indirect draw arguments; `writeFaces` (one workgroup per
// face) evaluates every point the face owns and writes its triangles. Prepended: evaluate.wgsl,
// tess-common.wgsl.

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
@group(0) @binding(2) var<storage, read> points: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> faceCounts: array<vec2u>; // counts, then (scanned) offsets
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>;    // position, normal
@group(0) @binding(5) var<storage, read_write> indices: array<u32>;
@group(0) @binding(6) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(7) var<storage, read_write> stats: Stats;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32, 4>;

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

fn edgeSection() -> u32 {
  return plan[H_NUM_USED_VERTICES];
}

fn faceSection() -> u32 {
  return plan[H_NUM_USED_VERTICES] + plan[H_NUM_USED_EDGES] * (tess.segments - 1u);
}

@compute @workgroup_size(1)
fn finish() {
  let nF = plan[H_NUM_FACES];
  var total = vec2u(0u);
  if (nF > 0u) {
    total = faceCounts[nF - 1u] + faceCount(nF - 1u);
  }
  let nv = faceSection() + total.x;
  stats.vertices = nv;
  stats.triangles = total.y;
  let overflow = nv > tess.maxVertices || total.y > tess.maxTriangles;
  stats.overflow = select(0u, 1u, overflow);
  drawArgs[0] = select(3u * total.y, 0u, overflow);
  drawArgs[1] = 1u;
  drawArgs[2] = 0u;
  drawArgs[3] = 0u;
}

struct Point {
  slot: u32,
  write: bool,   // this grid point is where the slot is evaluated (tessLayout's "who evaluates")
};

// Cage vertex at local corner k of face f (o = its first corner, n corners).
fn cornerPoint(f: u32, o: u32, n: u32, k: u32) -> Point {
  let v = plan[plan[H_FACE_VERTICES] + o + k];
  var p: Point;
  p.slot = u32(planI32(plan[H_VERTEX_SLOT] + v));
  // The owner face writes it, at its lowest local corner holding v.
  p.write = planI32(plan[H_VERTEX_OWNER] + v) == i32(f);
  for (var q = 0u; q < k; q++) {
    if (plan[plan[H_FACE_VERTICES] + o + q] == v) { p.write = false; }
  }
  return p;
}

// The point tk steps (0 < tk < K) along local edge k of face f, measured from corner k.
fn edgePoint(f: u32, o: u32, k: u32, tk: u32) -> Point {
  let K = tess.segments;
  let e = plan[plan[H_FACE_EDGES] + o + k];
  let corner = plan[plan[H_FACE_VERTICES] + o + k];
  let s = select(K - tk, tk, plan[plan[H_EDGE_VERTICES] + 2u * e] == corner);
  var p: Point;
  p.slot = edgeSection() + u32(planI32(plan[H_EDGE_RANK] + e)) * (K - 1u) + s - 1u;
  p.write = planI32(plan[H_EDGE_OWNER] + e) == i32(f);
  return p;
}

// Grid point (i, j) of a quad face (grid 0..K).
fn quadPoint(f: u32, o: u32, block: u32, i: u32, j: u32) -> Point {
  let K = tess.segments;
  if (j == 0u && i == 0u) { return cornerPoint(f, o, 4u, 0u); }
  if (j == 0u && i == K) { return cornerPoint(f, o, 4u, 1u); }
  if (j == K && i == K) { return cornerPoint(f, o, 4u, 2u); }
  if (j == K && i == 0u) { return cornerPoint(f, o, 4u, 3u); }
  if (j == 0u) { return edgePoint(f, o, 0u, i); }
  if (i == K) { return edgePoint(f, o, 1u, j); }
  if (j == K) { return edgePoint(f, o, 2u, K - i); }
  if (i == 0u) { return edgePoint(f, o, 3u, K - j); }
  var p: Point;
  p.slot = block + (i - 1u) + (j - 1u) * (K - 1u);
  p.write = true;
  return p;
}

// Grid point (i, j) of sub-face c of an n-corner face (grid 0..M).
fn subPoint(f: u32, o: u32, n: u32, block: u32, c: u32, i: u32, j: u32) -> Point {
  let K = tess.segments;
  let M = K / 2u;
  var p: Point;
  if (i == M && j == M) { // the centre, written by sub-face 0
    p.slot = block;
    p.write = c == 0u;
    return p;
  }
  if (i == 0u && j == 0u) { return cornerPoint(f, o, n, c); }
  if (j == 0u) { return edgePoint(f, o, c, i); } // edge c from corner c, midpoint included
  let prev = (c + n - 1u) % n;
  if (i == 0u) { // edge c−1 from corner c: K − j steps from corner c−1
    p = edgePoint(f, o, prev, K - j);
    p.write = p.write && j < M; // its midpoint is sub-face c−1's (M, 0)
    return p;
  }
  if (i == M) { // spoke c, sample j
    p.slot = block + 1u + c * (M - 1u) + (j - 1u);
    p.write = true;
    return p;
  }
  if (j == M) { // spoke c−1, sample i (written by sub-face c−1)
    p.slot = block + 1u + prev * (M - 1u) + (i - 1u);
    p.write = false;
    return p;
  }
  p.slot = block + 1u + n * (M - 1u) + c * (M - 1u) * (M - 1u) + (i - 1u) + (j - 1u) * (M - 1u);
  p.write = true;
  return p;
}

fn writeVertex(slot: u32, ptex: u32, u: f32, v: f32) {
  storeVertex(slot, tess.maxVertices, ptex, u, v);
}

fn writeTriangle(t: u32, a: u32, b: u32, c: u32, code: u32) {
  if (t >= tess.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = c;
  triangleInfo[t] = code;
}

@compute @workgroup_size(64)
fn writeFaces(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let f = wid.x + wid.y * groups.x;
  if (f >= plan[H_NUM_FACES] || stats.overflow != 0u) { return; }
  let kind = faceWord(f, 3u);
  if (kind == 0u) { return; }
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let K = tess.segments;
  let block = faceSection() + faceCounts[f].x;
  let firstTriangle = faceCounts[f].y;
  if (n == 4u) {
    let side = K + 1u;
    for (var idx = lid; idx < side * side; idx += 64u) {
      let i = idx % side;
      let j = idx / side;
      let p = quadPoint(f, o, block, i, j);
      if (p.write) { writeVertex(p.slot, p0, f32(i) / f32(K), f32(j) / f32(K)); }
    }
    for (var idx = lid; idx < K * K; idx += 64u) {
      let i = idx % K;
      let j = idx / K;
      let a = quadPoint(f, o, block, i, j).slot;
      let b = quadPoint(f, o, block, i + 1u, j).slot;
      let c = quadPoint(f, o, block, i + 1u, j + 1u).slot;
      let d = quadPoint(f, o, block, i, j + 1u).slot;
      let code = regionCode(kind, p0, (f32(i) + 0.5) / f32(K), (f32(j) + 0.5) / f32(K)) | (min(K, 255u) << 8u);
      writeTriangle(firstTriangle + 2u * idx, a, b, c, code | HIDE_EDGE_1);
      writeTriangle(firstTriangle + 2u * idx + 1u, a, c, d, code | HIDE_EDGE_2);
    }
    return;
  }
  let M = K / 2u;
  let side = M + 1u;
  for (var idx = lid; idx < n * side * side; idx += 64u) {
    let c = idx / (side * side);
    let r = idx % (side * side);
    let i = r % side;
    let j = r / side;
    let p = subPoint(f, o, n, block, c, i, j);
    if (p.write) { writeVertex(p.slot, p0 + c, f32(i) / f32(M), f32(j) / f32(M)); }
  }
  for (var idx = lid; idx < n * M * M; idx += 64u) {
    let c = idx / (M * M);
    let r = idx % (M * M);
    let i = r % M;
    let j = r / M;
    let a = subPoint(f, o, n, block, c, i, j).slot;
    let b = subPoint(f, o, n, block, c, i + 1u, j).slot;
    let cc = subPoint(f, o, n, block, c, i + 1u, j + 1u).slot;
    let d = subPoint(f, o, n, block, c, i, j + 1u).slot;
    let code = regionCode(kind, p0 + c, (f32(i) + 0.5) / f32(M), (f32(j) + 0.5) / f32(M)) | (min(M, 255u) << 8u);
    writeTriangle(firstTriangle + 2u * idx, a, b, cc, code | HIDE_EDGE_1);
    writeTriangle(firstTriangle + 2u * idx + 1u, a, cc, d, code | HIDE_EDGE_2);
  }
}
