// The adaptive pass's factors (mirror: adaptiveFactors and scaleFactors in src/tess/factors.ts):
// `edgeFactors` and `faceFactors` from the camera (or, displaced, from the surface GpuDisplacement
// left in `factorSurface`), then the budget step `scaleFactors`. Included by adaptive.wgsl, whose
// bindings (`ad`, `plan`, `factors`, `factorSurface`) and accessors (numEdges, control, …) it uses.

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"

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
      let slot = gridSampleSlot(p0 + c, q % FACE_GRID, q / FACE_GRID);
      gridSamples[q] = factorSample(slot, p0 + c, f32(q % FACE_GRID) / f32(FACE_GRID - 1u), f32(q / FACE_GRID) / f32(FACE_GRID - 1u));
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
