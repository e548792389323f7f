// The adaptive tessellation pass: per-edge and per-face factors from the camera (mirror:
// adaptiveFactors in src/tess/factors.ts), the budget step (scaleFactors), the counts, their
// prefix sum (scan.wgsl, over faces then edges), and the writing of points and triangles in the
// layout of tessellateAdaptive (src/tess/adaptive.ts, whose header is the contract).
// Prepended: evaluate.wgsl, tess-common.wgsl.
//
// With a displacement map (GpuDisplacement.encodeAdaptive, src/gpu/displacement.ts; `ad.displaced`
// = 1): the factors' samples are read from `factorSurface`, where displace.wgsl's
// `displaceSamples` put the displaced surface (position and normal, DisplacedEvaluator's) and the
// smooth limit point of every factor sample (slots: factorSlot); the metric runs on the displaced
// points, the frustum test on the smooth ones grown to balls of radius `ad.cullRadius` (the map's
// largest displacement; tess/factors.ts has the argument), the back-face test on the displaced
// normals. And writeAdaptive stores each vertex's (ptex, u, v) instead of evaluating it (the
// displacement pass evaluates and displaces it): (f32(ptex), u, v) in the position's place.

struct Adaptive {
  viewProjection: mat4x4f,
  eye: vec4f,
  viewport: vec2f,
  errorPx: f32,
  maxSegmentPx: f32,
  maxFactor: u32,
  maxTriangles: u32,   // the budget and the capacity of `indices`
  maxVertices: u32,    // the capacity of `vertices`
  round: u32,          // 0: first count (may scale); 1: after the budget step
  cullMargin: f32,
  backfaceCos: f32,
  displaced: u32,      // 1: driven by GpuDisplacement (header)
  cullRadius: f32,     // the map's largest displacement (displaced only)
};

@group(0) @binding(0) var<uniform> ad: Adaptive;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read_write> counts: array<vec2u>;   // faces, then edges
@group(0) @binding(4) var<storage, read_write> factors: array<u32>;    // edges, faces, then CONTROL words
@group(0) @binding(5) var<storage, read_write> vertices: array<f32>;
@group(0) @binding(6) var<storage, read_write> indices: array<u32>;
@group(0) @binding(7) var<storage, read_write> triangleInfo: array<u32>;
@group(0) @binding(8) var<storage, read_write> drawArgs: array<u32>;   // 4 draw words, then vertices, triangles, overflow; [8..12] the indexed draw's 5 words
// Displaced only (edgeFactors, faceFactors): per factor sample the displaced position, the
// displaced normal and the smooth limit point (3 vec4f; displace.wgsl displaceSamples).
@group(0) @binding(9) var<storage, read> factorSurface: array<vec4f>;

// Samples per side of the grid a face's interior factor is estimated on (factors.ts FACE_GRID).
const FACE_GRID = 5u;
// factors.ts ERROR_SAFETY: the sampled second differences are multiplied by it.
const ERROR_SAFETY = 4.0;

// Control words after the factors: the budget scale (f32 bits), the edge-section size.
const C_SCALE = 0u;
const C_EDGE_TOTAL = 1u;

fn numFaces() -> u32 { return plan[H_NUM_FACES]; }
fn numEdges() -> u32 { return plan[H_NUM_EDGES]; }
fn edgeFactor(e: u32) -> u32 { return factors[e]; }
fn faceFactor(f: u32) -> u32 { return factors[numEdges() + f]; }
fn control(k: u32) -> u32 { return factors[numEdges() + numFaces() + k]; }

// Pixel position of p (x, y) and whether it is in front of the eye.
fn project(p: vec3f) -> vec3f {
  let c = ad.viewProjection * vec4f(p, 1.0);
  if (!(c.w > 1e-9)) { return vec3f(0.0, 0.0, 0.0); }
  return vec3f((c.x / c.w * 0.5 + 0.5) * ad.viewport.x, (0.5 - c.y / c.w * 0.5) * ad.viewport.y, 1.0);
}

// Where the point at t along local edge k (from corner k) of face f lies (edgeSampleParam).
fn edgeParam(f: u32, k: u32, t: f32) -> vec3f {
  let n = faceWord(f, 1u);
  let p0 = f32(faceWord(f, 2u));
  if (n == 4u) {
    if (k == 0u) { return vec3f(p0, t, 0.0); }
    if (k == 1u) { return vec3f(p0, 1.0, t); }
    if (k == 2u) { return vec3f(p0, 1.0 - t, 1.0); }
    return vec3f(p0, 0.0, 1.0 - t);
  }
  if (t <= 0.5) { return vec3f(p0 + f32(k), 2.0 * t, 0.0); }
  return vec3f(p0 + f32((k + 1u) % n), 0.0, 2.0 * (1.0 - t));
}

// Factor sample slots (the order GpuDisplacement builds them in): the 5 samples of edge e at
// 5e + i, the 5×5 grid of ptex face p at 5·numEdges + 25p + 5j + i.
fn edgeSampleSlot(e: u32, i: u32) -> u32 { return 5u * e + i; }
fn gridSampleSlot(p: u32, i: u32, j: u32) -> u32 { return 5u * numEdges() + 25u * p + FACE_GRID * j + i; }

// A factor sample: the surface the factors measure (position, normal) and the point the
// frustum test takes (the same, or with a map the smooth limit point).
struct FactorSample {
  position: vec3f,
  normal: vec3f,
  base: vec3f,
};

fn factorSample(slot: u32, ptex: u32, u: f32, v: f32) -> FactorSample {
  var fs: FactorSample;
  if (ad.displaced != 0u) {
    fs.position = factorSurface[3u * slot].xyz;
    fs.normal = factorSurface[3u * slot + 1u].xyz;
    fs.base = factorSurface[3u * slot + 2u].xyz;
    return fs;
  }
  let s = evaluatePtex(ptex, u, v);
  fs.position = s.position;
  fs.normal = s.normal;
  fs.base = s.position;
  return fs;
}

// Lipschitz constants of the frustum test's plane functions (tess/factors.ts cullSlopes):
// left/right, bottom/top, behind the eye, far.
fn cullSlopes() -> vec4f {
  let m = ad.viewProjection;
  let k = 1.0 + ad.cullMargin;
  let rw = length(vec3f(m[0].w, m[1].w, m[2].w));
  return vec4f(length(vec3f(m[0].x, m[1].x, m[2].x)) + k * rw, length(vec3f(m[0].y, m[1].y, m[2].y)) + k * rw, rw,
               length(vec3f(m[0].z, m[1].z, m[2].z)) + k * rw);
}

fn inNonQuad(e: u32) -> bool {
  return plan[plan[H_EDGE_FLAGS] + e] != 0u;
}

// The stored patch face f is when it is a quad that is one (depth 0; the faces plan table
// section H_FACE_ORDER puts first), or −1; −1 with a map too (the samples are read, not evaluated).
fn linePatch(f: u32) -> i32 {
  let p0 = faceWord(f, 2u);
  return select(-1, regionPatch(p0, 0u, 0u), faceWord(f, 1u) == 4u && plan[plan[H_PTEX] + 2u * p0] == 0u && ad.displaced == 0u);
}

@compute @workgroup_size(64)
fn edgeFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numEdges()) { return; }
  let e = plan[plan[H_EDGE_ORDER] + thread];
  let owner = planI32(plan[H_EDGE_OWNER] + e);
  if (owner < 0) { factors[e] = 0u; return; }
  let f = u32(owner);
  let o = faceWord(f, 0u);
  var k = 0u;
  while (k < faceWord(f, 1u) && plan[plan[H_FACE_EDGES] + o + k] != e) { k++; }
  var px: array<vec3f, 5>;
  var behind = false;
  // On a quad that is one stored patch, the edge is a line of it (side k: 0 the row v = 0, 1 the
  // column u = 1, 2 the row v = 1, 3 the column u = 0, run from corner k); elsewhere sample by sample.
  let pid = linePatch(f);
  let line = u32(pid >= 0);
  // Reduced once, before the loops (for the other edges too: a loop would run it 5 times).
  patchLineReduce(max(pid, 0), select(0.0, 1.0, k == 1u || k == 2u), k == 1u || k == 3u);
  for (var i = 0u; i < 5u * line; i++) {
    let t = f32(i) / 4.0;
    px[i] = project(patchLineSample(pid, select(t, 1.0 - t, k >= 2u), 1.0).position);
    if (px[i].z == 0.0) { behind = true; }
  }
  for (var i = 0u; i < 5u * (1u - line); i++) {
    let q = edgeParam(f, k, f32(i) / 4.0);
    let s = factorSample(edgeSampleSlot(e, i), u32(q.x), q.y, q.z);
    px[i] = project(s.position);
    if (px[i].z == 0.0) { behind = true; }
  }
  var factor = ad.maxFactor;
  if (!behind) {
    var d = 0.0;
    var len = 0.0;
    for (var i = 1u; i < 4u; i++) { d = max(d, length(px[i - 1u].xy - 2.0 * px[i].xy + px[i + 1u].xy)); }
    for (var i = 0u; i < 4u; i++) { len += length(px[i + 1u].xy - px[i].xy); }
    var fk = max(1.0, ceil(sqrt(2.0 * ERROR_SAFETY * d / ad.errorPx)));
    if (ad.maxSegmentPx > 0.0) { fk = max(fk, ceil(len / ad.maxSegmentPx)); }
    factor = u32(min(fk, f32(ad.maxFactor)));
  }
  if (inNonQuad(e) && (factor % 2u) != 0u) { factor = select(factor + 1u, factor - 1u, factor + 1u > ad.maxFactor); }
  if (inNonQuad(e) && factor < 2u) { factor = 2u; }
  factors[e] = factor;
}

// faceFactors' grid of samples of one domain.
var<private> gridSamples: array<FactorSample, 25>;

@compute @workgroup_size(64)
fn faceFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numFaces()) { return; }
  let f = plan[plan[H_FACE_ORDER] + thread];
  let at = numEdges() + f;
  if (faceWord(f, 3u) == 0u) { factors[at] = 0u; return; }
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let domains = select(n, 1u, n == 4u);
  var d = 0.0;
  var outside = 63u;
  var allBack = true;
  var behind = false;
  var grid: array<vec3f, 25>;
  // The frustum test's balls (displaced: radius the map's bound; else 0, the plain point test).
  let R = select(0.0, ad.cullRadius, ad.displaced != 0u);
  let L = R * cullSlopes();
  // A quad that is one stored patch samples its grid by rows of the patch, the others sample by
  // sample (two loops, each empty for the other kind: see tessellate.wgsl's writeInteriorPoints).
  let pid = linePatch(f);
  let line = u32(pid >= 0);
  for (var c = 0u; c < domains; c++) {
    // The grid's samples, then their tests.
    for (var j = 0u; j < FACE_GRID * line; j++) {
      patchLineReduce(pid, f32(j) / f32(FACE_GRID - 1u), false);
      for (var i = 0u; i < FACE_GRID; i++) {
        let ls = patchLineSample(pid, f32(i) / f32(FACE_GRID - 1u), 1.0);
        gridSamples[FACE_GRID * j + i] = FactorSample(ls.position, ls.normal, ls.position);
      }
    }
    for (var q = 0u; q < FACE_GRID * FACE_GRID * (1u - line); q++) {
      gridSamples[q] = factorSample(gridSampleSlot(p0 + c, q % FACE_GRID, q / FACE_GRID), p0 + c, f32(q % FACE_GRID) / f32(FACE_GRID - 1u), f32(q / FACE_GRID) / f32(FACE_GRID - 1u));
    }
    for (var j = 0u; j < FACE_GRID; j++) {
      for (var i = 0u; i < FACE_GRID; i++) {
        let s = gridSamples[FACE_GRID * j + i];
        let cl = ad.viewProjection * vec4f(s.base, 1.0);
        let w = abs(cl.w) * (1.0 + ad.cullMargin);
        var bits = 0u;
        if (cl.x < -w - L.x) { bits |= 1u; }
        if (cl.x > w + L.x) { bits |= 2u; }
        if (cl.y < -w - L.y) { bits |= 4u; }
        if (cl.y > w + L.y) { bits |= 8u; }
        if (cl.w <= -L.z) { bits |= 16u; }
        if (cl.z > w + L.w) { bits |= 32u; }
        outside &= bits;
        let toEye = ad.eye.xyz - s.position;
        let l = length(toEye);
        var dn = 0.0;
        if (l > 0.0) { dn = dot(s.normal, toEye) / l; }
        if (!(dn < -ad.backfaceCos)) { allBack = false; }
        grid[FACE_GRID * j + i] = project(s.position);
        if (grid[FACE_GRID * j + i].z == 0.0) { behind = true; }
      }
    }
    if (!behind) {
      // Second differences along u (rows) and along v (columns).
      for (var r = 0u; r < FACE_GRID; r++) {
        for (var q = 1u; q < FACE_GRID - 1u; q++) {
          let a = FACE_GRID * r + q;
          d = max(d, length(grid[a - 1u].xy - 2.0 * grid[a].xy + grid[a + 1u].xy));
          let b = FACE_GRID * q + r;
          d = max(d, length(grid[b - FACE_GRID].xy - 2.0 * grid[b].xy + grid[b + FACE_GRID].xy));
        }
      }
    }
  }
  let culled = (ad.cullMargin >= 0.0 && outside != 0u) || (ad.backfaceCos < 1.0 && allBack);
  if (culled) { factors[at] = 0u; return; }
  var sides = 0u;
  for (var k = 0u; k < n; k++) { sides += edgeFactor(plan[plan[H_FACE_EDGES] + o + k]); }
  var mean = f32(sides) / 4.0;
  if (n != 4u) { mean = f32(sides) / (2.0 * f32(n)); }
  var mf = f32(ad.maxFactor);
  // Spacing h = 1/(G−1): |P''| ≈ Δ/h², a chord over 1/m deviates |P''|/(8m²).
  let h2 = f32((FACE_GRID - 1u) * (FACE_GRID - 1u));
  if (!behind) { mf = max(ceil(sqrt(ERROR_SAFETY * h2 * d / (8.0 * ad.errorPx))), ceil(mean)); }
  factors[at] = u32(min(max(mf, 2.0), f32(ad.maxFactor)));
}

// The budget step (scaleFactors): every factor times the scale finish() wrote, rounded down.
@compute @workgroup_size(64)
fn scaleFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  let scale = bitcast<f32>(control(C_SCALE));
  if (scale >= 1.0 || i >= numEdges() + numFaces()) { return; }
  let k = factors[i];
  if (k == 0u) { return; }
  if (i < numEdges()) {
    var s = max(1u, u32(floor(f32(k) * scale)));
    if (inNonQuad(i)) { s = max(2u, s - (s % 2u)); }
    factors[i] = s;
  } else {
    factors[i] = max(2u, u32(floor(f32(k) * scale)));
  }
}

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

@compute @workgroup_size(64)
fn countAdaptive(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  let nF = numFaces();
  if (i < nF) {
    counts[i] = adaptiveFaceCount(i);
  } else if (i < nF + numEdges()) {
    counts[i] = vec2u(edgeCount(i - nF), 0u);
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
  }
  let overflow = nv > ad.maxVertices || nt > ad.maxTriangles;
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
    // The displacement pass evaluates it (header): the sample, ptex as a float (exact below 2^24).
    if (slot >= ad.maxVertices) { return; }
    vertices[6u * slot] = f32(ptex);
    vertices[6u * slot + 1u] = u;
    vertices[6u * slot + 2u] = v;
    return;
  }
  storeVertex(slot, ad.maxVertices, ptex, u, v);
}

fn emit(t: u32, a: u32, b: u32, c: u32, code: u32) {
  if (t >= ad.maxTriangles) { return; }
  indices[3u * t] = a;
  indices[3u * t + 1u] = b;
  indices[3u * t + 2u] = c;
  triangleInfo[t] = code;
}

fn ownsEdge(f: u32, e: u32) -> bool {
  return planI32(plan[H_EDGE_OWNER] + e) == i32(f);
}

@compute @workgroup_size(FACE_THREADS)
fn writeAdaptive(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let f = wid.x + wid.y * groups.x;
  if (f >= numFaces() || drawArgs[6] != 0u) { return; }
  let kind = faceWord(f, 3u);
  let m = faceFactor(f);
  if (kind == 0u) { return; }
  // A culled face (m = 0) emits no interior and no triangles, but still writes the edge
  // samples and corners it owns: its neighbours may be drawn.
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let quad = n == 4u;
  let domains = select(n, 1u, quad);
  let mf = f32(m);
  let drawn = m > 0u;
  // Interior points of every domain. (Not by lines of the patches, as the uniform writer's: at
  // the few interior points per face of 1 px, the extra loops cost more than they save on
  // SwiftShader — Big Guy 1.2x slower — which runs every loop body at least once.)
  for (var idx = lid; drawn && idx < domains * (m - 1u) * (m - 1u); idx += FACE_THREADS) {
    let c = idx / ((m - 1u) * (m - 1u));
    let r = idx % ((m - 1u) * (m - 1u));
    let i = r % (m - 1u) + 1u;
    let j = r / (m - 1u) + 1u;
    writeVertexAt(interiorSlot(f, c, i, j), p0 + c, f32(i) / mf, f32(j) / mf);
  }
  // Non-quads: the centre (sub-face 0) and spoke c on sub-face c's column u = 1.
  if (!quad && drawn) {
    for (var idx = lid; idx < 1u + n * (m - 1u); idx += FACE_THREADS) {
      let c = select((idx - 1u) / (m - 1u), 0u, idx == 0u);
      let j = select((idx - 1u) % (m - 1u) + 1u, m, idx == 0u); // the centre: sub-face 0's (1, 1)
      writeVertexAt(select(spokeSlot(f, c, j), faceBase(f), idx == 0u), p0 + c, 1.0, f32(j) / mf);
    }
  }
  // Edge samples this face owns (each local edge: tk = 1 .. k_e − 1 from corner k).
  var total = 0u;
  for (var k = 0u; k < n; k++) { total += edgeCount(plan[plan[H_FACE_EDGES] + o + k]); }
  for (var idx = lid; idx < total; idx += FACE_THREADS) {
    var k = 0u;
    var rest = idx;
    loop {
      let cnt = edgeCount(plan[plan[H_FACE_EDGES] + o + k]);
      if (rest < cnt) { break; }
      rest -= cnt;
      k++;
    }
    let e = plan[plan[H_FACE_EDGES] + o + k];
    if (!ownsEdge(f, e)) { continue; }
    let ke = edgeFactor(e);
    let tk = rest + 1u;
    // Where it is evaluated, chosen by selects and evaluated at one call (each branch holding a
    // call would run every call on an emulator: see tessellate.wgsl's header).
    var ptex = p0;
    var uv: vec2f;
    if (quad) {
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
    writeVertexAt(edgePointSlot(f, k, tk), ptex, uv.x, uv.y);
  }
  // Corners this face owns, at its lowest local corner holding the vertex.
  for (var k = lid; k < n; k += FACE_THREADS) {
    let v = plan[plan[H_FACE_VERTICES] + o + k];
    var first = planI32(plan[H_VERTEX_OWNER] + v) == i32(f);
    for (var q = 0u; q < k; q++) {
      if (plan[plan[H_FACE_VERTICES] + o + q] == v) { first = false; }
    }
    if (!first) { continue; }
    let q = select(vec3f(f32(p0 + k), 0.0, 0.0), edgeParam(f, k, 0.0), quad);
    writeVertexAt(cornerSlot(f, k), select(p0 + k, u32(q.x), quad), q.y, q.z);
  }
  if (!drawn) { return; }
  // Triangles: per domain its inner cells, then its four strips (one thread per strip).
  var t0 = counts[f].y;
  for (var c = 0u; c < domains; c++) {
    let sides = domainSides(f, c);
    let cells = (m - 2u) * (m - 2u);
    let code = regionCode(kind, p0 + c, 0.5, 0.5) | (min(m, 255u) << 8u);
    for (var idx = lid; idx < cells; idx += FACE_THREADS) {
      let i = idx % (m - 2u) + 1u;
      let j = idx / (m - 2u) + 1u;
      let a = interiorSlot(f, c, i, j);
      let b = interiorSlot(f, c, i + 1u, j);
      let cc = interiorSlot(f, c, i + 1u, j + 1u);
      let d = interiorSlot(f, c, i, j + 1u);
      emit(t0 + 2u * idx, a, b, cc, code | HIDE_EDGE_1);
      emit(t0 + 2u * idx + 1u, a, cc, d, code | HIDE_EDGE_2);
    }
    // The four strips side by side, a thread each (an emulator would run a strip per thread in
    // turn, the others masked); strip k's triangles follow strips 0 .. k − 1's.
    let ts = t0 + 2u * cells;
    for (var k = lid; k < 4u; k += FACE_THREADS) {
      var t = ts;
      for (var q = 0u; q < k; q++) { t += sides[q] + m - 2u; }
      let sk = sides[k];
      var a = 0u;
      var b = 0u;
      loop {
        if (a >= sk && b >= m - 2u) { break; }
        // (outer a, outer a + 1, inner b) or (outer a, inner b + 1, inner b): one expression for
        // both, not a branch whose sides would both run.
        let outer = b == m - 2u || (a < sk && (a + 1u) * m <= (b + 2u) * sk);
        let second = select(innerSlot(f, c, k, b + 1u), outerSlot(f, c, k, a + 1u, sides), outer);
        emit(t, outerSlot(f, c, k, a, sides), second, innerSlot(f, c, k, b), code);
        a += select(0u, 1u, outer);
        b += select(1u, 0u, outer);
        t++;
      }
    }
    t0 = ts + sides.x + sides.y + sides.z + sides.w + 4u * (m - 2u);
  }
}
