// The adaptive tessellation pass: per-edge and per-face factors from the camera (mirror:
// adaptiveFactors in src/tess/factors.ts), the budget step (scaleFactors), the counts, their
// prefix sum (scan.wgsl, over faces then edges), and the writing of points and triangles in the
// layout of tessellateAdaptive (src/tess/adaptive.ts, whose header is the contract).
//
// With a displacement map (GpuDisplacement.encodeAdaptive, src/gpu/displacement.ts; `ad.displaced`
// = 1): the factors' samples are read from `factorSurface`, where displace.wgsl's
// `displaceSamples` put the displaced surface (position and normal, DisplacedEvaluator's) and the
// smooth limit point of every factor sample (slots: factorSlot); the metric runs on the displaced
// points, the frustum test on the smooth ones grown to balls of radius `ad.cullRadius` (the map's
// largest displacement; tess/factors.ts has the argument), the back-face test on the displaced
// normals. And writeAdaptivePoints stores each vertex's (ptex, u, v) instead of evaluating it (the
// displacement pass evaluates and displaces it): (f32(ptex), u, v) in the position's place.

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"
// struct Adaptive: src/gpu/layout.ts (ADAPTIVE_UNIFORM).

@group(0) @binding(0) var<uniform> ad: Adaptive;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read_write> counts: array<vec2u>;   // faces, edges, then faces' points by form (countAdaptive)
@group(0) @binding(4) var<storage, read_write> factors: array<u32>;    // edges, faces, then CONTROL words
@group(0) @binding(5) var<storage, read_write> vertices: array<f32>;
@group(0) @binding(6) var<storage, read_write> indices: array<u32>;
@group(0) @binding(7) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32>;   // 4 draw words, then vertices, triangles, overflow; [8..12] the indexed draw's 5 words
@group(0) @binding(11) var<storage, read_write> writeArgs: array<u32>;  // the writers' indirect grids (points, triangles, patch points: 3 words each)
// The second count round's indirect grids (layout.ts RECOUNT; the first round's bind group only).
@group(0) @binding(12) var<storage, read_write> recount: array<u32>;
// Displaced only (edgeFactors, faceFactors): per factor sample the displaced position, the
// displaced normal and the smooth limit point (3 vec4f; displace.wgsl displaceSamples).
@group(0) @binding(9) var<storage, read> factorSurface: array<vec4f>;
// Without a map (the leaf and bound entry points): the factor leaves and their results (src/gpu/factorLeaves.ts).
@group(0) @binding(10) var<storage, read_write> leafTable: array<u32>;

// FACE_GRID (samples per side of the grid a face's interior factor is estimated on) and
// ERROR_SAFETY (the sampled second differences are multiplied by it): tess/factorConstants.ts.

// Control words after the factors (C_SCALE: the budget scale, f32 bits; C_EDGE_TOTAL: the
// edge-section size; C_FACE_BLOCKS, C_TRIANGLES: the face blocks' points and the triangles to
// write): src/gpu/layout.ts ADAPTIVE_CONTROL.

// Threads per workgroup of the writers (writeWorkgroupSize), and whether they write triangleInfo.
override WRITE_THREADS: u32 = 64u;
override WRITE_INFO: bool = false;

// The indirect grid of n threads of WRITE_THREADS at writeArgs[at] (none when n = 0).
fn writeGrid(at: u32, n: u32) {
  let groups = (n + WRITE_THREADS - 1u) / WRITE_THREADS;
  let x = min(groups, 65535u);
  writeArgs[at] = x;
  writeArgs[at + 1u] = select(0u, (groups + x - 1u) / max(x, 1u), x > 0u);
  writeArgs[at + 2u] = 1u;
}

fn numFaces() -> u32 { return plan[H_NUM_FACES]; }
fn numEdges() -> u32 { return plan[H_NUM_EDGES]; }
fn edgeFactor(e: u32) -> u32 { return factors[e]; }
fn faceFactor(f: u32) -> u32 { return factors[numEdges() + f]; }
fn control(k: u32) -> u32 { return factors[numEdges() + numFaces() + k]; }

// The factors (edgeFactors, faceFactors, scaleFactors and their helpers):
// #include "adaptive-factors.wgsl"

// Sides of domain c of face f (tessellateAdaptive): segments of side 0..3.
fn domainSides(f: u32, c: u32) -> vec4u {
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let m = faceFactor(f);
  if (n == 4u) {
    return vec4u(edgeFactor(plan[plan[H_FACE_EDGES] + o]), edgeFactor(plan[plan[H_FACE_EDGES] + o + 1u]),
                 edgeFactor(plan[plan[H_FACE_EDGES] + o + 2u]), edgeFactor(plan[plan[H_FACE_EDGES] + o + 3u]));
  }
  let prev = (c + n - 1u) % n;
  return vec4u(edgeFactor(plan[plan[H_FACE_EDGES] + o + c]) / 2u, m, m, edgeFactor(plan[plan[H_FACE_EDGES] + o + prev]) / 2u);
}

fn domainTriangles(sides: vec4u, m: u32) -> u32 {
  return 2u * (m - 2u) * (m - 2u) + sides.x + sides.y + sides.z + sides.w + 4u * (m - 2u);
}

// (vertex block, triangles) of face f; 0 for holes and culled faces.
fn adaptiveFaceCount(f: u32) -> vec2u {
  let m = faceFactor(f);
  if (faceWord(f, 3u) == 0u || m == 0u) { return vec2u(0u); }
  let n = faceWord(f, 1u);
  if (n == 4u) { return vec2u((m - 1u) * (m - 1u), domainTriangles(domainSides(f, 0u), m)); }
  var t = 0u;
  for (var c = 0u; c < n; c++) { t += domainTriangles(domainSides(f, c), m); }
  return vec2u(1u + n * (m - 1u) + n * (m - 1u) * (m - 1u), t);
}

fn edgeCount(e: u32) -> u32 {
  let k = edgeFactor(e);
  return select(0u, k - 1u, k > 0u);
}

// ---- The face blocks' points by form (GPU only: the points writer's work split) ----
// A sub-face's interior grid points (i, j)/m, i, j ∈ [1, m − 1], that fall in a region whose root
// cell is a stored patch are written by writeAdaptivePatchPoints, which evaluates that patch and
// nothing else (storedPatchSample); the other points of the blocks, a non-quad's centre and
// spokes, the cage corners and the edge samples by writeAdaptivePoints (evaluatePtex). An
// emulator runs every form evaluatePtex may end in for every point (both sides of each branch), a
// GPU every form its wave diverges on; most of a character mesh is stored patches (docs/gpu.md).
// countAdaptive counts each face's share of the two lists in counts' third section (after the
// edges: patch points in x, the others in y), scanned with the rest; the writers find a point's
// face there by binary search, its region by a walk over the face's regions.

// The first grid index i ∈ [1, m] of region column x of 2^depth (regionPoint's x = ⌊(i/m)·2^depth⌋):
// ⌈x·m/2^depth⌉, one more where the float quotient lands below x/2^depth (an exact quotient might,
// within WGSL's division accuracy; an inexact one is at least 1/(m·2^depth) from it, far beyond
// rounding); 1 for x = 0, m for x = 2^depth. Branch free: an emulator runs every branch.
fn regionStart(x: u32, depth: u32, m: u32) -> u32 {
  let nr = 1u << depth;
  let b = (x * m + nr - 1u) >> depth;
  return max(1u, select(b, b + 1u, u32(floor(f32(b) / f32(m) * f32(nr))) < x));
}

// (points in stored-patch regions, the other points) of face f's block; 0 for holes and culled faces.
fn facePatchSplit(f: u32) -> vec2u {
  let m = faceFactor(f);
  if (faceWord(f, 3u) == 0u || m == 0u) { return vec2u(0u); }
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  var onPatches = 0u;
  for (var c = 0u; c < select(n, 1u, n == 4u); c++) {
    let depth = plan[plan[H_PTEX] + 2u * (p0 + c)];
    let nr = 1u << depth;
    for (var k = 0u; k < nr * nr; k++) {
      let x = k % nr;
      let y = k / nr;
      let w = regionStart(x + 1u, depth, m) - regionStart(x, depth, m);
      let h = regionStart(y + 1u, depth, m) - regionStart(y, depth, m);
      onPatches += select(0u, w * h, regionPatch(p0 + c, x, y) >= 0);
    }
  }
  let block = select(1u + n * (m - 1u) + n * (m - 1u) * (m - 1u), (m - 1u) * (m - 1u), n == 4u);
  return vec2u(onPatches, block - onPatches);
}

// Point r of face f's list of points in stored-patch regions (onPatches), or of its other points past
// a non-quad's centre and spokes: its place in the block, ptex face, grid (i, j) and region.
struct SplitPoint {
  at: u32,
  ptex: u32,
  i: u32,
  j: u32,
  x: u32,
  y: u32,
  nr: u32,
  pid: i32,
};

fn splitPoint(f: u32, r: u32, onPatches: bool) -> SplitPoint {
  let m = faceFactor(f);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  var sp: SplitPoint;
  var q = r;
  var c = 0u;
  var found = false;
  // Sub-face by sub-face, region by region in row order, as facePatchSplit counts them.
  for (var cc = 0u; cc < select(n, 1u, n == 4u) && !found; cc++) {
    let depth = plan[plan[H_PTEX] + 2u * (p0 + cc)];
    let nr = 1u << depth;
    for (var k = 0u; k < nr * nr && !found; k++) {
      let x = k % nr;
      let y = k / nr;
      let pid = regionPatch(p0 + cc, x, y);
      let x0 = regionStart(x, depth, m);
      let y0 = regionStart(y, depth, m);
      let w = regionStart(x + 1u, depth, m) - x0;
      let a = select(0u, w * (regionStart(y + 1u, depth, m) - y0), (pid >= 0) == onPatches);
      if (q < a) {
        found = true;
        c = cc;
        sp.i = x0 + q % w;
        sp.j = y0 + q / w;
        sp.x = x;
        sp.y = y;
        sp.nr = nr;
        sp.pid = pid;
      } else {
        q -= a;
      }
    }
  }
  sp.ptex = p0 + c;
  // interiorSlot(f, c, i, j) less faceBase(f).
  sp.at = select(1u + n * (m - 1u) + c * (m - 1u) * (m - 1u), 0u, n == 4u) + (sp.i - 1u) + (sp.j - 1u) * (m - 1u);
  return sp;
}

// The counts' sections: faces (vertex block, triangles), edges (samples, 0), faces again (facePatchSplit).
@compute @workgroup_size(64)
fn countAdaptive(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  let nF = numFaces();
  let nE = numEdges();
  if (i < nF) {
    counts[i] = adaptiveFaceCount(i);
  } else if (i < nF + nE) {
    counts[i] = vec2u(edgeCount(i - nF), 0u);
  } else if (i < 2u * nF + nE) {
    counts[i] = facePatchSplit(i - nF - nE);
  }
}

@compute @workgroup_size(1)
fn finishAdaptive() {
  let nF = numFaces();
  let nE = numEdges();
  if (nF + nE == 0u) { return; }
  let last = nF + nE - 1u;
  var lastCount = vec2u(0u);
  if (nE > 0u) { lastCount = vec2u(edgeCount(nE - 1u), 0u); } else if (nF > 0u) { lastCount = adaptiveFaceCount(nF - 1u); }
  let total = counts[last] + lastCount;
  var faceBlocks = total.x;
  if (nE > 0u) { faceBlocks = counts[nF].x; }
  let edgeTotal = total.x - faceBlocks;
  factors[nE + nF + C_EDGE_TOTAL] = edgeTotal;
  let nv = plan[H_NUM_USED_VERTICES] + edgeTotal + faceBlocks;
  let nt = total.y;
  if (ad.round == 0u) {
    var scale = 1.0;
    if (nt > ad.maxTriangles) { scale = sqrt(f32(ad.maxTriangles) / f32(nt)); }
    // The vertex capacity is a budget too (with a map it is the displacement's scratch, often the smaller).
    if (nv > ad.maxVertices) { scale = min(scale, sqrt(f32(ad.maxVertices) / f32(nv))); }
    factors[nE + nF + C_SCALE] = bitcast<u32>(scale);
    // The second round (budget step, count, prefix sum) runs only when the scale changes something.
    for (var w = 0u; w < RECOUNT_WORDS; w++) { recount[RECOUNT_ARGS + w] = select(0u, recount[RECOUNT_GRIDS + w], scale < 1.0); }
  }
  let overflow = nv > ad.maxVertices || nt > ad.maxTriangles;
  // The face blocks' points in stored-patch regions (the third section's x total).
  var patchPoints = 0u;
  if (nF > 0u) { patchPoints = counts[nF + nE + nF - 1u].x + facePatchSplit(nF - 1u).x - counts[nF + nE].x; }
  factors[nE + nF + C_FACE_BLOCKS] = faceBlocks;
  factors[nE + nF + C_TRIANGLES] = nt;
  factors[nE + nF + C_PATCH_POINTS] = patchPoints;
  writeGrid(0u, select(plan[H_NUM_BASE] + edgeTotal + faceBlocks - patchPoints, 0u, overflow));
  writeGrid(3u, select(nt, 0u, overflow));
  writeGrid(6u, select(patchPoints, 0u, overflow));
  drawArgs[0] = select(3u * nt, 0u, overflow);
  drawArgs[1] = 1u;
  drawArgs[2] = 0u;
  drawArgs[3] = 0u;
  drawArgs[4] = nv;
  drawArgs[5] = nt;
  drawArgs[6] = select(0u, 1u, overflow);
  drawArgs[8] = drawArgs[0];
  drawArgs[9] = 1u;
  drawArgs[10] = 0u;
  drawArgs[11] = 0u;
  drawArgs[12] = 0u;
}

// ---- writing ----

fn edgeSlot(e: u32, s: u32) -> u32 {
  return plan[H_NUM_USED_VERTICES] + counts[numFaces() + e].x - counts[numFaces()].x + s - 1u;
}

fn cornerSlot(f: u32, k: u32) -> u32 {
  let v = plan[plan[H_FACE_VERTICES] + faceWord(f, 0u) + k];
  return u32(planI32(plan[H_VERTEX_SLOT] + v));
}

// The point tk steps along local edge k of face f, measured from corner k (0 and k_e: corners).
fn edgePointSlot(f: u32, k: u32, tk: u32) -> u32 {
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let e = plan[plan[H_FACE_EDGES] + o + k];
  let ke = edgeFactor(e);
  if (tk == 0u) { return cornerSlot(f, k); }
  if (tk == ke) { return cornerSlot(f, (k + 1u) % n); }
  let s = select(ke - tk, tk, plan[plan[H_EDGE_VERTICES] + 2u * e] == plan[plan[H_FACE_VERTICES] + o + k]);
  return edgeSlot(e, s);
}

fn faceBase(f: u32) -> u32 {
  return plan[H_NUM_USED_VERTICES] + control(C_EDGE_TOTAL) + counts[f].x;
}

// Interior point (i, j) ∈ [1, m−1]² of domain c.
fn interiorSlot(f: u32, c: u32, i: u32, j: u32) -> u32 {
  let m = faceFactor(f);
  let n = faceWord(f, 1u);
  if (n == 4u) { return faceBase(f) + (i - 1u) + (j - 1u) * (m - 1u); }
  return faceBase(f) + 1u + n * (m - 1u) + c * (m - 1u) * (m - 1u) + (i - 1u) + (j - 1u) * (m - 1u);
}

// Spoke c sample j (0: the midpoint of edge c, m: the centre) of a non-quad face.
fn spokeSlot(f: u32, c: u32, j: u32) -> u32 {
  let o = faceWord(f, 0u);
  let m = faceFactor(f);
  if (j == m) { return faceBase(f); }
  if (j == 0u) { return edgePointSlot(f, c, edgeFactor(plan[plan[H_FACE_EDGES] + o + c]) / 2u); }
  return faceBase(f) + 1u + c * (m - 1u) + (j - 1u);
}

// Outer point a of side k of domain c.
fn outerSlot(f: u32, c: u32, k: u32, a: u32, sides: vec4u) -> u32 {
  let n = faceWord(f, 1u);
  let m = faceFactor(f);
  if (n == 4u) { return edgePointSlot(f, k, a); }
  let prev = (c + n - 1u) % n;
  if (k == 0u) { return edgePointSlot(f, c, a); }
  if (k == 1u) { return spokeSlot(f, c, a); }
  if (k == 2u) { return spokeSlot(f, prev, m - a); }
  return edgePointSlot(f, prev, sides.w + a); // k_{c−1}/2 + a steps from corner c−1
}

// Inner point b (0 .. m−2) of side k.
fn innerSlot(f: u32, c: u32, k: u32, b: u32) -> u32 {
  let m = faceFactor(f);
  if (k == 0u) { return interiorSlot(f, c, b + 1u, 1u); }
  if (k == 1u) { return interiorSlot(f, c, m - 1u, b + 1u); }
  if (k == 2u) { return interiorSlot(f, c, m - 1u - b, m - 1u); }
  return interiorSlot(f, c, 1u, m - 1u - b);
}

fn writeVertexAt(slot: u32, ptex: u32, u: f32, v: f32) {
  if (ad.displaced != 0u) {
    writeSampleAt(slot, ptex, u, v);
    return;
  }
  storeVertex(slot, ad.maxVertices, ptex, u, v);
}

// With a map: the displacement pass evaluates the vertex (header); the sample, ptex as a float (exact below 2^24).
fn writeSampleAt(slot: u32, ptex: u32, u: f32, v: f32) {
  if (slot >= ad.maxVertices) { return; }
  vertices[6u * slot] = f32(ptex);
  vertices[6u * slot + 1u] = u;
  vertices[6u * slot + 2u] = v;
}

fn emit(t: u32, a: u32, b: u32, c: u32, code: u32) {
  if (t >= ad.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = c;
  // The region codes only when asked for (the 'regions' and 'factors' colourings, the wireframe).
  if (WRITE_INFO) { triangleInfo[t] = code; }
}

// The last of `count` scanned entries from `first` of `counts` (component `y`, else `x`) whose
// offset, less `base`, is at most `i`: the one item i falls in.
fn lastAtMost(i: u32, first: u32, count: u32, y: bool, base: u32) -> u32 {
  var lo = 0u;
  var hi = count - 1u;
  while (lo < hi) {
    let mid = (lo + hi + 1u) / 2u;
    let at = select(counts[first + mid].x, counts[first + mid].y, y) - base;
    if (at <= i) { lo = mid; } else { hi = mid - 1u; }
  }
  return lo;
}

// The writers: a thread per output point (writeAdaptivePoints) and per triangle
// (writeAdaptiveTriangles), each finding its face, edge or vertex from the prefix sum, as the
// uniform pass's flat writers do; finishAdaptive sizes their indirect grids (none on overflow).
// Each branch below only chooses where and what: the one evaluation is after them.
@compute @workgroup_size(WRITE_THREADS)
fn writeAdaptivePoints(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * WRITE_THREADS;
  let nV = plan[H_NUM_BASE];
  let nF = numFaces();
  let edgeTotal = control(C_EDGE_TOTAL);
  if (i >= nV + edgeTotal + control(C_FACE_BLOCKS) - control(C_PATCH_POINTS)) { return; }
  var slot = 0u;
  var ptex = 0u;
  var uv = vec2f(0.0);
  var write = true;
  if (i < nV) {
    // Cage vertex i: its owner face writes it, at its lowest local corner holding it.
    let owner = planI32(plan[H_VERTEX_OWNER] + i);
    write = owner >= 0;
    let f = u32(max(owner, 0));
    let o = faceWord(f, 0u);
    let n = faceWord(f, 1u);
    let p0 = faceWord(f, 2u);
    var k = 0u;
    while (k + 1u < n && plan[plan[H_FACE_VERTICES] + o + k] != i) { k++; }
    let q = select(vec3f(f32(p0 + k), 0.0, 0.0), edgeParam(f, k, 0.0), n == 4u);
    slot = cornerSlot(f, k);
    ptex = select(p0 + k, u32(q.x), n == 4u);
    uv = q.yz;
  } else if (i < nV + edgeTotal) {
    // Sample s (1 .. k_e − 1 from the edge's first vertex) of edge e, written by its owner face.
    let r = i - nV;
    let e = lastAtMost(r, nF, numEdges(), false, counts[nF].x);
    let s = r - (counts[nF + e].x - counts[nF].x) + 1u;
    let f = u32(max(planI32(plan[H_EDGE_OWNER] + e), 0));
    let o = faceWord(f, 0u);
    let n = faceWord(f, 1u);
    let p0 = faceWord(f, 2u);
    var k = 0u;
    while (k + 1u < n && plan[plan[H_FACE_EDGES] + o + k] != e) { k++; }
    let ke = edgeFactor(e);
    let tk = select(ke - s, s, plan[plan[H_EDGE_VERTICES] + 2u * e] == plan[plan[H_FACE_VERTICES] + o + k]);
    ptex = p0;
    if (n == 4u) {
      // As tessellateAdaptive writes them: (k_e − t)/k_e on sides 2 and 3, not 1 − t/k_e.
      let a = f32(tk) / f32(ke);
      let b = f32(ke - tk) / f32(ke);
      uv = vec2f(a, 0.0);
      if (k == 1u) { uv = vec2f(1.0, a); }
      if (k == 2u) { uv = vec2f(b, 1.0); }
      if (k == 3u) { uv = vec2f(0.0, b); }
    } else if (tk <= ke / 2u) {
      ptex = p0 + k;
      uv = vec2f(f32(tk) / f32(ke / 2u), 0.0);
    } else {
      ptex = p0 + (k + 1u) % n;
      uv = vec2f(0.0, f32(ke - tk) / f32(ke / 2u));
    }
    slot = edgeSlot(e, s);
  } else {
    // Point r of face f's other points (facePatchSplit's y, scanned in counts' third section): a
    // non-quad's centre and spokes, then its sub-faces' interior points outside stored patches
    // (a quad: its interior points outside them).
    let s3 = nF + numEdges();
    let r0 = i - nV - edgeTotal;
    let f = lastAtMost(r0, s3, nF, true, counts[s3].y);
    let r = r0 - (counts[s3 + f].y - counts[s3].y);
    let m = faceFactor(f);
    let n = faceWord(f, 1u);
    let p0 = faceWord(f, 2u);
    let mf = f32(m);
    let spokes = select(1u + n * (m - 1u), 0u, n == 4u);
    if (r < spokes) {
      // r = 0: the centre (sub-face 0's (1, 1)); then spoke c on sub-face c's column u = 1.
      let c = select((r - 1u) / (m - 1u), 0u, r == 0u);
      let j = select((r - 1u) % (m - 1u) + 1u, m, r == 0u);
      ptex = p0 + c;
      uv = vec2f(1.0, f32(j) / mf);
      slot = faceBase(f) + r;
    } else {
      let sp = splitPoint(f, r - spokes, false);
      ptex = sp.ptex;
      uv = vec2f(f32(sp.i) / mf, f32(sp.j) / mf);
      slot = faceBase(f) + sp.at;
    }
  }
  if (write) { writeVertexAt(slot, ptex, uv.x, uv.y); }
}

// A thread per face-block point in a stored-patch region (facePatchSplit's x, scanned in counts'
// third section): that patch evaluated at it, and no other form (storedPatchSample).
@compute @workgroup_size(WRITE_THREADS)
fn writeAdaptivePatchPoints(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * WRITE_THREADS;
  if (i >= control(C_PATCH_POINTS)) { return; }
  let nF = numFaces();
  let s3 = nF + numEdges();
  let f = lastAtMost(i, s3, nF, false, counts[s3].x);
  let sp = splitPoint(f, i - (counts[s3 + f].x - counts[s3].x), true);
  let mf = f32(faceFactor(f));
  let u = f32(sp.i) / mf;
  let v = f32(sp.j) / mf;
  let slot = faceBase(f) + sp.at;
  // Not writeVertexAt: an emulator would run its evaluatePtex for every point (both sides of a branch).
  if (ad.displaced != 0u) {
    writeSampleAt(slot, sp.ptex, u, v);
  } else if (slot < ad.maxVertices) {
    // regionPoint's (s, t) and scale in region (x, y), as evaluatePtex finds them.
    let nf = f32(sp.nr);
    storeSample(slot, storedPatchSample(sp.pid, u * nf - f32(sp.x), v * nf - f32(sp.y), nf));
  }
}

// The step of a strip's walk at which it leaves outer point a (0 ≤ a < s_k): a, plus the inner
// points taken before it — those b < m − 2 with (b + 2)·s_k < (a + 1)·m, the walk's comparison
// with its ties to the outer side.
fn outerStep(a: u32, sk: u32, m: u32) -> u32 {
  let q = ((a + 1u) * m - 1u) / sk;
  return a + min(m - 2u, select(0u, q - 1u, q >= 1u));
}

// Slot of sample tk of edge e read from corner `corner` of its face, linear in tk (0 < tk < k_e):
// (base, +1 or −1 per step) — edgePointSlot's edge slots.
fn edgeLine(e: u32, corner: u32) -> vec2u {
  let e0 = edgeSlot(e, 0u);
  if (plan[plan[H_EDGE_VERTICES] + 2u * e] == corner) { return vec2u(e0, 1u); }
  return vec2u(e0 + edgeFactor(e), 0xffffffffu);
}

// The outer points of side k of domain c, looked up once for its strip: point 0, point s_k, and
// the ones between as base + step·a (outerSlot's slots: the side runs along one edge or spoke).
struct StripSlots {
  first: u32,
  last: u32,
  base: u32,
  step: u32,
};

fn stripSlots(f: u32, c: u32, k: u32, sides: vec4u, m: u32, block: u32) -> StripSlots {
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let quad = n == 4u;
  let prev = (c + n - 1u) % n;
  // The edge the side is on or starts from (quads: edge k; sub-faces: edge c or c − 1).
  let ek = select(select(prev, c, k <= 1u), k, quad);
  let e = plan[plan[H_FACE_EDGES] + o + ek];
  let line = edgeLine(e, plan[plan[H_FACE_VERTICES] + o + ek]);
  let half = edgeFactor(e) / 2u;
  var ss: StripSlots;
  ss.base = line.x;
  ss.step = line.y;
  if (quad) {
    ss.first = cornerSlot(f, k);
    ss.last = cornerSlot(f, (k + 1u) % n);
    return ss;
  }
  if (k == 0u) {
    ss.first = cornerSlot(f, c);
    ss.last = line.x + line.y * sides.x;
  } else if (k == 1u) {
    // Spoke c from the edge's midpoint to the centre (the block's first point).
    ss.first = line.x + line.y * half;
    ss.last = block;
    ss.base = block + c * (m - 1u);
    ss.step = 1u;
  } else if (k == 2u) {
    // Spoke c − 1 from the centre to edge c − 1's midpoint.
    ss.first = block;
    ss.last = line.x + line.y * half;
    ss.base = block + prev * (m - 1u) + m;
    ss.step = 0xffffffffu;
  } else {
    // Edge c − 1 from its midpoint (k_{c−1}/2 steps from corner c − 1) to corner c.
    ss.first = line.x + line.y * sides.w;
    ss.last = cornerSlot(f, c);
    ss.base = line.x + line.y * sides.w;
  }
  return ss;
}

fn stripOuter(ss: StripSlots, a: u32, sk: u32) -> u32 {
  return select(select(ss.base + ss.step * a, ss.last, a == sk), ss.first, a == 0u);
}

// The triangles' face table: after the scanned counts (faces, edges, faces again), entry b's x
// is the face of triangle b·ITEM_BLOCK (markTriangleBlocks), for as many blocks as the buffer
// holds (the triangle budget's).
fn triangleBlocksAt() -> u32 { return 2u * numFaces() + numEdges(); }
fn triangleBlockCount() -> u32 { return arrayLength(&counts) - triangleBlocksAt(); }

// After the counts, a thread per face: the face of every ITEM_BLOCK-th triangle it holds, so that
// a triangle writer thread searches only the faces of its own block (as tessellate.wgsl's markBlocks).
@compute @workgroup_size(64)
fn markTriangleBlocks(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let f = id.x + id.y * groups.x * 64u;
  let nF = numFaces();
  if (f >= nF) { return; }
  let s = counts[f].y;
  let e = select(control(C_TRIANGLES), counts[f + 1u].y, f + 1u < nF);
  let at = triangleBlocksAt();
  let b1 = min((e + ITEM_BLOCK - 1u) / ITEM_BLOCK, triangleBlockCount());
  for (var b = (s + ITEM_BLOCK - 1u) / ITEM_BLOCK; b < b1; b++) { counts[at + b].x = f; }
}

// The face of triangle t < C_TRIANGLES (the last face whose scanned triangle offset is at most
// t: lastAtMost over the faces' y), searched between the faces of t's block and the next
// (markTriangleBlocks): by powers of two with a select per step, as tessellate.wgsl's findItem.
fn triangleFace(t: u32) -> u32 {
  let nF = numFaces();
  let b = t / ITEM_BLOCK;
  let blocks = triangleBlockCount();
  let at = triangleBlocksAt();
  var f = select(0u, counts[at + min(b, blocks - 1u)].x, b < blocks);
  let inNext = b + 1u < blocks && (b + 1u) * ITEM_BLOCK < control(C_TRIANGLES);
  let last = select(nF - 1u, counts[at + min(b + 1u, blocks - 1u)].x, inNext);
  let span = last - f;
  for (var step = select(0u, 1u << firstLeadingBit(span), span > 0u); step > 0u; step >>= 1u) {
    let next = f + step;
    f = select(f, next, (next <= last) & (counts[min(next, last)].y <= t));
  }
  return f;
}

@compute @workgroup_size(WRITE_THREADS)
fn writeAdaptiveTriangles(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let t = id.x + id.y * groups.x * WRITE_THREADS;
  if (t >= control(C_TRIANGLES)) { return; }
  let f = triangleFace(t);
  let kind = faceWord(f, 3u);
  let m = faceFactor(f);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let domains = select(n, 1u, n == 4u);
  // Per domain its inner cells, then its four strips (tessellateAdaptive's order).
  var lt = t - counts[f].y;
  var c = 0u;
  var sides = domainSides(f, 0u);
  loop {
    let dt = domainTriangles(sides, m);
    if (lt < dt || c + 1u >= domains) { break; }
    lt -= dt;
    c++;
    sides = domainSides(f, c);
  }
  // The region code only when asked for (its ring walk would run for every triangle otherwise).
  var code = 0u;
  if (WRITE_INFO) { code = regionCode(kind, p0 + c, 0.5, 0.5) | (min(m, 255u) << 8u); }
  let block = faceBase(f);
  // interiorSlot(f, c, i, j) = interior + (i − 1) + (j − 1)(m − 1).
  let interior = select(block + 1u + n * (m - 1u) + c * (m - 1u) * (m - 1u), block, n == 4u);
  let cells = (m - 2u) * (m - 2u);
  if (lt < 2u * cells) {
    let idx = lt / 2u;
    let a = interior + idx % (m - 2u) + (idx / (m - 2u)) * (m - 1u);
    let odd = (lt & 1u) != 0u;
    // (i, j), (i + 1, j), (i + 1, j + 1); or (i, j), (i + 1, j + 1), (i, j + 1).
    emit(t, a, select(a + 1u, a + m, odd), select(a + m, a + m - 1u, odd), code | select(HIDE_EDGE_1, HIDE_EDGE_2, odd));
    return;
  }
  // Step st of strip k: the walk's state (a outer, b inner points behind it) from outerStep.
  var st = lt - 2u * cells;
  var k = 0u;
  loop {
    let len = sides[k] + m - 2u;
    if (st < len || k == 3u) { break; }
    st -= len;
    k++;
  }
  let sk = sides[k];
  var lo = 0u;
  var hi = sk;
  while (lo < hi) {
    let mid = (lo + hi) / 2u;
    if (outerStep(mid, sk, m) < st) { lo = mid + 1u; } else { hi = mid; }
  }
  let a = lo;
  let b = st - a;
  let ss = stripSlots(f, c, k, sides, m, block);
  // innerSlot(f, c, k, b) = innerBase + innerStep · b along the interior's outermost row.
  var innerBase = interior;
  var innerStep = 1u;
  if (k == 1u) { innerBase = interior + m - 2u; innerStep = m - 1u; }
  if (k == 2u) { innerBase = interior + (m - 2u) + (m - 2u) * (m - 1u); innerStep = 0xffffffffu; }
  if (k == 3u) { innerBase = interior + (m - 2u) * (m - 1u); innerStep = 1u - m; }
  // (outer a, outer a + 1, inner b) or (outer a, inner b + 1, inner b), as the walk's step.
  let outer = b == m - 2u || (a < sk && (a + 1u) * m <= (b + 2u) * sk);
  let second = select(innerBase + innerStep * (b + 1u), stripOuter(ss, a + 1u, sk), outer);
  emit(t, stripOuter(ss, a, sk), second, innerBase + innerStep * b, code);
}
