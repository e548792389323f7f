// What the uniform and adaptive tessellation passes share: the plan table's tessellation
// sections (after evaluate.wgsl's header words), face records and the region colour codes.
// Included after evaluate.wgsl by shaders that bind `plan`.

// Further header words of `plan` (after evaluate.wgsl's).
const H_FACE_INFO = 6u;        // per face: first corner, size n, first ptex, face kind (0 = hole)
const H_FACE_VERTICES = 7u;
const H_FACE_EDGES = 8u;
const H_EDGE_VERTICES = 9u;    // 2 per edge
const H_VERTEX_OWNER = 10u;    // i32 per vertex
const H_VERTEX_SLOT = 11u;     // i32 per vertex
const H_EDGE_OWNER = 12u;      // i32 per edge
const H_EDGE_RANK = 13u;       // i32 per edge
const H_NUM_FACES = 14u;       // value
const H_NUM_USED_VERTICES = 15u; // value
const H_NUM_USED_EDGES = 16u;  // value
const H_REGION_KIND = 17u;     // per region: RegionKind
const H_EDGE_FLAGS = 18u;      // per edge: 1 when a non-hole triangle or n-gon has it (even factors)
const H_NUM_EDGES = 19u;       // value
const H_FACE_ORDER = 24u;      // faces in the order the adaptive factors take them (one-patch quads first)
const H_EDGE_ORDER = 25u;      // edges likewise (those whose owner is a one-patch quad first)
// triangleInfo bits 3–4 (render.ts TriangleInfo): the grid cell's diagonal a–c is not drawn in
// the wireframe; it is opposite corner 1 of (a, b, c) and corner 2 of (a, c, d).
const HIDE_EDGE_1 = 16u;
const HIDE_EDGE_2 = 24u;

// Threads of the one-workgroup-per-face entry points (GpuSubdivision sets it from the adapter:
// 64 on a GPU; 4 — one SIMD group — on a CPU emulator such as SwiftShader, which runs every
// invocation of a workgroup in turn, idle or not, so that a face's few points do not pay for
// 60 idle threads: 1.7× on Big Guy at K = 10, 6.8× at K = 2, see docs/benchmarks.md).
override FACE_THREADS: u32 = 64u;

fn faceWord(f: u32, k: u32) -> u32 {
  return plan[plan[H_FACE_INFO] + 4u * f + k];
}

// Region colour code of the cell around (u, v) of a ptex face: the face kind (0 regular,
// 1 Subdiv-1, 2 Subdiv-2, 3 triangle, 4 n-gon), or 5 in a ring region, 6 in a local one, those
// two with their ring level in bits 16–19.
fn regionCode(faceKind: u32, ptex: u32, u: f32, v: f32) -> u32 {
  let depth = plan[plan[H_PTEX] + 2u * ptex];
  let n = 1u << depth;
  let x = min(n - 1u, u32(floor(u * f32(n))));
  let y = min(n - 1u, u32(floor(v * f32(n))));
  let kind = plan[plan[H_REGION_KIND] + plan[plan[H_PTEX] + 2u * ptex + 1u] + y * n + x];
  if (kind == 2u) { return 5u | (ringLevel(ptex, u, v) << 16u); }
  if (kind == 3u) { return 6u | (ringLevel(ptex, u, v) << 16u); }
  return faceKind - 1u;
}

// How many times the cell tree of (u, v)'s region halves before it reaches a patch or an inner
// cell (0..15): the ring level, for the 'regions' colouring (triangleInfo bits 16–19).
fn ringLevel(ptex: u32, u: f32, v: f32) -> u32 {
  let rp = regionPoint(ptex, u, v);
  var s = rp.s;
  var t = rp.t;
  var c = rp.cell;
  var level = 0u;
  loop {
    if (c >= 0 && cellWord(c, 0u) == CELL_RING) {
      // A ring cell halves toward its EV corner until the sample leaves it or the finest block.
      let r = u32(cellWord(c, 1u));
      let k0 = u32(cellWord(c, 3u));
      for (var block = 0u; block + 1u < ringWord(r, 2u) && level < 15u; block++) {
        let qx = select(1u, 0u, s < 0.5);
        let qy = select(1u, 0u, t < 0.5);
        s = 2.0 * s - f32(qx);
        t = 2.0 * t - f32(qy);
        level++;
        if (quadrantCorner(qx, qy) != k0) { break; }
      }
      break;
    }
    if (c < 0 || cellWord(c, 0u) != CELL_SPLIT || level >= 15u) { break; }
    let qx = select(1u, 0u, s < 0.5);
    let qy = select(1u, 0u, t < 0.5);
    c = cellWord(c, 1u + qy * 2u + qx);
    s = 2.0 * s - f32(qx);
    t = 2.0 * t - f32(qy);
    level++;
  }
  return level;
}


// Output vertex `slot` (below `capacity`): the limit position and normal at (ptex, u, v).
// Included by shaders that bind `vertices: array<f32>` (6 per vertex).
fn storeVertex(slot: u32, capacity: u32, ptex: u32, u: f32, v: f32) {
  if (slot >= capacity) { return; }
  storeSample(slot, evaluatePtex(ptex, u, v));
}

// Output vertex `slot` (the caller checked the capacity): sample s's position and normal.
fn storeSample(slot: u32, s: Sample) {
  vertices[6u * slot] = s.position.x;
  vertices[6u * slot + 1u] = s.position.y;
  vertices[6u * slot + 2u] = s.position.z;
  vertices[6u * slot + 3u] = s.normal.x;
  vertices[6u * slot + 4u] = s.normal.y;
  vertices[6u * slot + 5u] = s.normal.z;
}

// ---- Interior points of a face by lines of its patches (the uniform writer, tessellate.wgsl,
// at S = K or K/2; the adaptive writer, adaptive.wgsl, at its face factor m). ----
//
// A quad's ptex face splits into regions (regionPoint's 2^depth × 2^depth; depth ≤ LINE_DEPTH).
// A region that is one stored patch (regionPatch) goes by lines of the patch: its interior points
// by rows, a work item a run of up to ROW_RUN points of a row, the patch reduced once per item
// (patchLineReduce). Every other point — in ring and local regions, deeper faces, the sub-faces
// of triangles and n-gons (never one patch: their centre corner is extraordinary) — goes point by
// point (evaluatePtex). Each kind has a loop of its own over a flat list of its work (an item
// found by a scan over at most 16 regions), not a branch per point or a loop per region: an
// emulator runs both sides of every branch and every loop's body at least once (SwiftShader runs
// each block under a lane mask, taken or not), a GPU every side its wave diverges on.

// Interior points of one row per work item (GpuSubdivision sets it, rowRunLength: a whole row on a
// CPU emulator, where a row's reduction serves every sample; a few on a GPU, whose many threads
// per face need more work items than rows).
override ROW_RUN: u32 = 4u;

// Deepest quad ptex faces whose regions are visited one by one (a deeper one, rare, goes point by point).
const LINE_DEPTH = 2u;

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

// A face's regions: n per side (1 unless a quad no deeper than LINE_DEPTH) and which are one
// stored patch (bit r = y·n + x).
struct FaceRegions {
  n: u32,
  patches: u32,
};

fn faceRegions(quad: bool, p0: u32) -> FaceRegions {
  let depth = plan[plan[H_PTEX] + 2u * p0];
  let lines = quad && depth <= LINE_DEPTH;
  var fr: FaceRegions;
  fr.n = select(1u, 1u << depth, lines);
  fr.patches = 0u;
  for (var r = 0u; r < select(0u, fr.n * fr.n, lines); r++) {
    if (regionPatch(p0, r % fr.n, r / fr.n) >= 0) { fr.patches |= 1u << r; }
  }
  return fr;
}

// Interior work of an S×S grid per sub-face: (runs of rows in patch regions, points elsewhere).
fn interiorWork(fr: FaceRegions, subs: u32, S: u32) -> vec2u {
  var work = vec2u(0u);
  for (var r = 0u; r < fr.n * fr.n; r++) {
    let ri = regionInterior(r % fr.n, fr.n, S);
    let rj = regionInterior(r / fr.n, fr.n, S);
    let cols = ri.y - ri.x;
    if (((fr.patches >> r) & 1u) != 0u) {
      work.x += (rj.y - rj.x) * ((cols + ROW_RUN - 1u) / ROW_RUN);
    } else {
      work.y += (rj.y - rj.x) * cols;
    }
  }
  return vec2u(work.x, work.y * subs);
}

// Thread lid's share of the interior points (i, j) ∈ [1, S−1]² of the `subs` ptex faces p0 + c,
// point (i, j) of sub-face c at slot base + c·(S−1)² + (i−1) + (j−1)(S−1), below `capacity`.
fn writeInteriorPoints(lid: u32, fr: FaceRegions, p0: u32, subs: u32, S: u32, base: u32, capacity: u32) {
  let inner = S - 1u;
  let nInner = inner * inner;
  let fsf = f32(S);
  let nr = fr.n;
  let nrf = f32(nr);
  let work = interiorWork(fr, subs, S);
  // Rows of patch regions: item k's region r (a scan) and its run.
  for (var idx = lid; idx < work.x; idx += FACE_THREADS) {
    var k = idx;
    var r = 0u;
    var ri = vec2u(0u);
    var rj = vec2u(0u);
    var runs = 0u;
    for (; r < nr * nr; r++) {
      ri = regionInterior(r % nr, nr, S);
      rj = regionInterior(r / nr, nr, S);
      runs = (ri.y - ri.x + ROW_RUN - 1u) / ROW_RUN;
      let count = select(0u, (rj.y - rj.x) * runs, ((fr.patches >> r) & 1u) != 0u);
      if (k < count) { break; }
      k -= count;
    }
    let rx = r % nr;
    let ry = r / nr;
    let pid = regionPatch(p0, rx, ry);
    let j = rj.x + k / runs;
    let i0 = ri.x + (k % runs) * ROW_RUN;
    let i1 = min(i0 + ROW_RUN, ri.y);
    patchLineReduce(pid, (f32(j) / fsf) * nrf - f32(ry), false);
    let rowSlot = base + (j - 1u) * inner - 1u; // + i
    for (var i = i0; i < i1; i++) {
      let smp = patchLineSample(pid, (f32(i) / fsf) * nrf - f32(rx), nrf);
      if (rowSlot + i < capacity) { storeSample(rowSlot + i, smp); }
    }
  }
  // Interior points elsewhere: sub-face c, then (for a quad) its non-patch region found by a scan.
  for (var idx = lid; idx < work.y; idx += FACE_THREADS) {
    let per = work.y / subs;
    let c = idx / per;
    var k = idx - c * per;
    var ri = vec2u(0u);
    var rj = vec2u(0u);
    for (var r = 0u; r < nr * nr; r++) {
      ri = regionInterior(r % nr, nr, S);
      rj = regionInterior(r / nr, nr, S);
      let count = select((rj.y - rj.x) * (ri.y - ri.x), 0u, ((fr.patches >> r) & 1u) != 0u);
      if (k < count) { break; }
      k -= count;
    }
    let cols = ri.y - ri.x;
    let i = ri.x + k % cols;
    let j = rj.x + k / cols;
    storeVertex(base + c * nInner + (j - 1u) * inner + i - 1u, capacity, p0 + c, f32(i) / fsf, f32(j) / fsf);
  }
}
