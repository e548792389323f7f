// The adaptive pass's factors (mirror: adaptiveFactors and scaleFactors in src/tess/factors.ts):
// `edgeFactors` and `faceFactors` from the camera — from bounds on the stored patches' control
// nets (boundEdgeFactor, boundFaceFactor: boundedFactors), or, displaced, from the samples of the
// surface GpuDisplacement left in `factorSurface` (sampledEdgeFactor, sampledFaceFactor:
// sampledFactors) — then the budget step `scaleFactors`. Included by adaptive.wgsl, whose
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

// The even rule of edges of triangles and n-gons (their halves belong to two ptex faces).
fn evenEdgeFactor(e: u32, factor: u32) -> u32 {
  var k = factor;
  if (inNonQuad(e) && (k % 2u) != 0u) { k = select(k + 1u, k - 1u, k + 1u > ad.maxFactor); }
  if (inNonQuad(e) && k < 2u) { k = 2u; }
  return k;
}

// The edge's owner face and its local side (k), or none: (owner, k, 0) / (0, 0, 1).
fn edgeOwnerSide(e: u32) -> vec3u {
  let owner = planI32(plan[H_EDGE_OWNER] + e);
  if (owner < 0) { return vec3u(0u, 0u, 1u); }
  let f = u32(owner);
  let o = faceWord(f, 0u);
  var k = 0u;
  while (k < faceWord(f, 1u) && plan[plan[H_FACE_EDGES] + o + k] != e) { k++; }
  return vec3u(f, k, 0u);
}

// Edge factors from bounds: each edge's faces' sides, read from their leaves' results
// (leafPatches, leafEstimates ran before). One entry point per path (bounds, samples): an
// emulator would run both sides of a branch between them.
@compute @workgroup_size(64)
fn edgeFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numEdges()) { return; }
  let e = plan[plan[H_EDGE_ORDER] + thread];
  let os = edgeOwnerSide(e);
  if (os.z != 0u) { factors[e] = 0u; return; }
  factors[e] = evenEdgeFactor(e, boundEdgeFactor(e, os.x));
}

// Edge factors of the displaced surface, from its samples (GpuDisplacement).
@compute @workgroup_size(64)
fn sampledEdgeFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numEdges()) { return; }
  let e = plan[plan[H_EDGE_ORDER] + thread];
  let os = edgeOwnerSide(e);
  if (os.z != 0u) { factors[e] = 0u; return; }
  factors[e] = evenEdgeFactor(e, sampledEdgeFactor(e, os.x, os.y));
}

@compute @workgroup_size(64)
fn faceFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numFaces()) { return; }
  let f = plan[plan[H_FACE_ORDER] + thread];
  let at = numEdges() + f;
  if (faceWord(f, 3u) == 0u) { factors[at] = 0u; return; }
  factors[at] = boundFaceFactor(f);
}

@compute @workgroup_size(64)
fn sampledFaceFactors(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= numFaces()) { return; }
  let f = plan[plan[H_FACE_ORDER] + thread];
  let at = numEdges() + f;
  if (faceWord(f, 3u) == 0u) { factors[at] = 0u; return; }
  factors[at] = sampledFaceFactor(f);
}

// The factor of local edge k of face f from its 5 samples (sampledFactors; before the even rule).
fn sampledEdgeFactor(e: u32, f: u32, k: u32) -> u32 {
  var px: array<vec3f, 5>;
  var behind = false;
  for (var i = 0u; i < 5u; i++) {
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
  return factor;
}

// sampledFaceFactor's grid of samples of one domain.
var<private> gridSamples: array<FactorSample, 25>;

// The interior factor of face f from 5×5 samples per domain, or 0 when culled (sampledFactors).
fn sampledFaceFactor(f: u32) -> u32 {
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
  for (var c = 0u; c < domains; c++) {
    for (var q = 0u; q < FACE_GRID * FACE_GRID; q++) {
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
  if (culled) { return 0u; }
  var sides = 0u;
  for (var k = 0u; k < n; k++) { sides += edgeFactor(plan[plan[H_FACE_EDGES] + o + k]); }
  var mean = f32(sides) / 4.0;
  if (n != 4u) { mean = f32(sides) / (2.0 * f32(n)); }
  var mf = f32(ad.maxFactor);
  // Spacing h = 1/(G−1): |P''| ≈ Δ/h², a chord over 1/m deviates |P''|/(8m²).
  let h2 = f32((FACE_GRID - 1u) * (FACE_GRID - 1u));
  if (!behind) { mf = max(ceil(sqrt(ERROR_SAFETY * h2 * d / (8.0 * ad.errorPx))), ceil(mean)); }
  return u32(min(max(mf, 2.0), f32(ad.maxFactor)));
}

// ---- Factors from bounds on the control nets (boundedFactors in tess/factors.ts, whose comments
// give the argument): each region of a ptex face down its cell tree; a stored patch measured on
// its projected control net, a ring sector on its ring's regular patches' nets, a leaf cell
// with no net (an inner cell, a clipped split cell) estimated from a few samples of its own. ----

// loadNet's 4×4 control net (index 4j + i, i along u), projectNet's pixels, the leaf being
// estimated (cell id, N, x, y), and the culling state of the leaf being measured.
var<private> net: array<vec3f, 16>;
var<private> netPx: array<vec2f, 16>;
var<private> leaves: array<vec4i, 1>;
// cellFaceEstimate's level-0 grid of samples in pixels and which of them are behind the eye.
var<private> gridPx: array<vec2f, 9>;
var<private> gridBehind: u32;
var<private> cullOutside: u32;
var<private> cullAllBack: bool;

fn patchSharp(pid: i32) -> vec4f {
  let sh = patchSharpAt(pid);
  return vec4f(bitcast<f32>(plan[sh]), bitcast<f32>(plan[sh + 1u]), bitcast<f32>(plan[sh + 2u]), bitcast<f32>(plan[sh + 3u]));
}

fn isInfiniteSharp(s: f32) -> bool { return s >= 10.0; }
fn isSemiSharp(s: f32) -> bool { return s > 0.0 && s < 10.0; }

// Stored patch pid's net in world space, with the phantom points (2·P1 − P2) of its infinitely sharp line ends.
fn loadNet(pid: i32) {
  let base = plan[H_PATCH_POINTS] + 16u * u32(pid);
  for (var g = 0u; g < 16u; g++) { net[g] = patchPoint(base + g); }
  let sh = patchSharp(pid);
  for (var j = 0u; j < 4u; j++) {
    if (isInfiniteSharp(sh.x)) { net[4u * j] = 2.0 * net[4u * j + 1u] - net[4u * j + 2u]; }
    if (isInfiniteSharp(sh.y)) { net[4u * j + 3u] = 2.0 * net[4u * j + 2u] - net[4u * j + 1u]; }
  }
  for (var i = 0u; i < 4u; i++) {
    if (isInfiniteSharp(sh.z)) { net[i] = 2.0 * net[4u + i] - net[8u + i]; }
    if (isInfiniteSharp(sh.w)) { net[12u + i] = 2.0 * net[8u + i] - net[4u + i]; }
  }
}

// The net in pixels; false when a point is behind the eye.
fn projectNet() -> bool {
  var front = true;
  for (var g = 0u; g < 16u; g++) {
    let q = project(net[g]);
    netPx[g] = q.xy;
    if (q.z == 0.0) { front = false; }
  }
  return front;
}

fn secondDifference(q: array<vec2f, 4>) -> f32 {
  return max(length(q[0] - 2.0 * q[1] + q[2]), length(q[1] - 2.0 * q[2] + q[3]));
}

struct CurveHalves {
  left: array<vec2f, 4>,
  right: array<vec2f, 4>,
};

// One halving of the segment Q1–Q2 by the 1D crease rules (curveWeights' step).
fn halveCurve(q: array<vec2f, 4>, a: f32, b: f32) -> CurveHalves {
  let wa = min(a, 1.0);
  let wb = min(b, 1.0);
  let e12 = 0.5 * (q[1] + q[2]);
  let v1 = wa * q[1] + (1.0 - wa) * ((q[0] + 6.0 * q[1] + q[2]) / 8.0);
  let v2 = wb * q[2] + (1.0 - wb) * ((q[1] + 6.0 * q[2] + q[3]) / 8.0);
  var h: CurveHalves;
  h.left = array<vec2f, 4>(0.5 * (q[0] + q[1]), v1, e12, v2);
  h.right = array<vec2f, 4>(v1, e12, v2, 0.5 * (q[2] + q[3]));
  return h;
}

fn curvePhantoms(q: array<vec2f, 4>, a: f32, b: f32) -> array<vec2f, 4> {
  var out = q;
  if (isInfiniteSharp(a)) { out[0] = 2.0 * q[1] - q[2]; }
  if (isInfiniteSharp(b)) { out[3] = 2.0 * q[2] - q[1]; }
  return out;
}

// sup |C''| of a crease curve segment, at most one end semisharp: halved toward it, each half
// left behind bounding 4^level · max |Δ²|.
fn sharpChain(q0: array<vec2f, 4>, a0: f32, b0: f32) -> f32 {
  var c = q0;
  var a = a0;
  var b = b0;
  var best = 0.0;
  var scale = 1.0;
  for (var step = 0; step < 32; step++) {
    c = curvePhantoms(c, a, b);
    if (!isSemiSharp(a) && !isSemiSharp(b)) {
      best = max(best, scale * secondDifference(c));
      break;
    }
    let h = halveCurve(c, a, b);
    if (isSemiSharp(a)) {
      best = max(best, 4.0 * scale * secondDifference(curvePhantoms(h.right, 0.0, decrementSharpness(b))));
      c = h.left;
      a = decrementSharpness(a);
      b = 0.0;
    } else {
      best = max(best, 4.0 * scale * secondDifference(curvePhantoms(h.left, decrementSharpness(a), 0.0)));
      c = h.right;
      b = decrementSharpness(b);
      a = 0.0;
    }
    scale *= 4.0;
  }
  return best;
}

fn curveBound(q: array<vec2f, 4>, a: f32, b: f32) -> f32 {
  if (isSemiSharp(a) && isSemiSharp(b)) {
    let h = halveCurve(q, a, b);
    return 4.0 * max(sharpChain(h.left, decrementSharpness(a), 0.0), sharpChain(h.right, 0.0, decrementSharpness(b)));
  }
  return sharpChain(q, a, b);
}

// (M_uu, M_vv, M_uv) of the projected net (Filip, Magedson, Markot 1986): the face's bound is
// M_uu + 2 M_uv + M_vv, a side along u's M_uu + 2 M_uv (every line of the net along the side:
// the strip along it reaches into the patch, and the twist), along v's M_vv + 2 M_uv
// (tess/factors.ts netLineBounds).
fn netBounds(sh: vec4f) -> vec3f {
  var muu = 0.0;
  var mvv = 0.0;
  var muv = 0.0;
  for (var r = 0u; r < 4u; r++) {
    muu = max(muu, curveBound(array<vec2f, 4>(netPx[4u * r], netPx[4u * r + 1u], netPx[4u * r + 2u], netPx[4u * r + 3u]), sh.x, sh.y));
    mvv = max(mvv, curveBound(array<vec2f, 4>(netPx[r], netPx[4u + r], netPx[8u + r], netPx[12u + r]), sh.z, sh.w));
  }
  for (var j = 0u; j < 3u; j++) {
    for (var i = 0u; i < 3u; i++) {
      let a = 4u * j + i;
      muv = max(muv, length(netPx[a + 5u] - netPx[a + 4u] - netPx[a + 1u] + netPx[a]));
    }
  }
  return vec3f(muu, mvv, muv);
}

// The chord length in pixels of the projected net's boundary curve on local side k (tess/factors.ts netSideLength).
fn netSideLength(k: u32, sh: vec4f) -> f32 {
  let alongU = k == 0u || k == 2u;
  let across = curveWeights(select(0.0, 1.0, k == 1u || k == 2u), select(sh.x, sh.z, alongU), select(sh.y, sh.w, alongU));
  var q: array<vec2f, 4>;
  for (var a = 0u; a < 4u; a++) {
    var p = vec2f(0.0);
    for (var b = 0u; b < 4u; b++) { p += across.w[b] * netPx[select(4u * a + b, 4u * b + a, alongU)]; }
    q[a] = p;
  }
  let sa = select(sh.z, sh.x, alongU);
  let sb = select(sh.w, sh.y, alongU);
  let w0 = curveWeights(0.0, sa, sb).w;
  let w1 = curveWeights(1.0, sa, sb).w;
  let p0 = w0.x * q[0] + w0.y * q[1] + w0.z * q[2] + w0.w * q[3];
  let p1 = w1.x * q[0] + w1.y * q[1] + w1.z * q[2] + w1.w * q[3];
  return length(p1 - p0);
}

// (u, v) of local (s, t) in cell (x, y) of N × N of a ptex face.
fn cellParam(n: i32, x: i32, y: i32, s: f32, t: f32) -> vec2f {
  return vec2f((f32(x) + s) / f32(n), (f32(y) + t) / f32(n));
}

// Local (s, t) of the point at t along side k of a cell, from its corner k.
fn cellSideParam(k: u32, t: f32) -> vec2f {
  if (k == 0u) { return vec2f(t, 0.0); }
  if (k == 1u) { return vec2f(1.0, t); }
  if (k == 2u) { return vec2f(1.0 - t, 1.0); }
  return vec2f(0.0, 1.0 - t);
}

// A point's frustum bits into cullOutside (all beyond one plane: culled).
fn cullPoint(p: vec3f) {
  let c = ad.viewProjection * vec4f(p, 1.0);
  let w = abs(c.w) * (1.0 + ad.cullMargin);
  var bits = 0u;
  if (c.x < -w) { bits |= 1u; }
  if (c.x > w) { bits |= 2u; }
  if (c.y < -w) { bits |= 4u; }
  if (c.y > w) { bits |= 8u; }
  if (c.w <= 0.0) { bits |= 16u; }
  if (c.z > w) { bits |= 32u; }
  cullOutside &= bits;
}

// A normal (any length) at p not facing away by more than backfaceCos: the face is not back-facing.
fn cullNormal(p: vec3f, n: vec3f) {
  let toEye = ad.eye.xyz - p;
  let l = length(toEye) * length(n);
  var dn = 0.0;
  if (l > 0.0) { dn = dot(n, toEye) / l; }
  if (!(dn < -ad.backfaceCos)) { cullAllBack = false; }
}

// The culling tests on the net: its 16 points (the patch is in their hull), its 9 facets' normals.
fn netCull() {
  for (var g = 0u; g < 16u; g++) { cullPoint(net[g]); }
  for (var j = 0u; j < 3u; j++) {
    for (var i = 0u; i < 3u; i++) {
      let a = 4u * j + i;
      cullNormal(0.25 * (net[a] + net[a + 1u] + net[a + 4u] + net[a + 5u]), cross(net[a + 5u] - net[a], net[a + 4u] - net[a + 1u]));
    }
  }
}

// The net of block `block`'s regular patch around quadrant (qx, qy) of a ring cell, its EV at
// corner k0, into `net` (tess/factors.ts loadRingNet): the lattice points evaluatePtex sums there.
fn loadRingNet(w: RingView, block: u32, k0: u32, qx: i32, qy: i32) {
  let ox = cornerX(k0);
  let oy = cornerY(k0);
  let ax = cornerX((k0 + 1u) & 3u) - ox;
  let ay = cornerY((k0 + 1u) & 3u) - oy;
  let bx = cornerX((k0 + 3u) & 3u) - ox;
  let by = cornerY((k0 + 3u) & 3u) - oy;
  for (var gj = 0; gj < 4; gj++) {
    for (var gi = 0; gi < 4; gi++) {
      let x = qx - 1 + gi - 2 * ox;
      let y = qy - 1 + gj - 2 * oy;
      net[4 * gj + gi] = point(ringAt(w, block, x * ax + y * ay, x * bx + y * by));
    }
  }
}

// ringLeafBound's results: the face's B, 1 when a point is behind the eye, per side k its M and length.
struct RingBound {
  b: f32,
  behind: f32,
  m: vec4f,
  len: vec4f,
};

// Bounds of a ring sector leaf from the nets of the ring iteration's regular patches, level by
// level toward its EV until they are no larger than about the triangles they ask for (RING_STOP), or than
// 1/LEAF_CELLS of the ptex face (tess/factors.ts ringLeafBound, which gives the argument); the
// sub-cell left at the EV takes the last level's side lengths and is culled on its limit point
// and normal.
fn ringLeafBound(cell: i32, nc: f32) -> RingBound {
  let w = ringView(u32(cellWord(cell, 1u)), u32(cellWord(cell, 2u)));
  let k0 = u32(cellWord(cell, 3u));
  let ox = f32(cornerX(k0));
  let oy = f32(cornerY(k0));
  let zero = vec4f(0.0);
  var rb: RingBound;
  rb.b = 0.0;
  rb.behind = 0.0;
  rb.m = zero;
  rb.len = zero;
  var last = zero;
  var need = 0.0;
  for (var block = 0u; block + 1u < w.blocks; block++) {
    let zc = 1.0 / f32(1u << block);
    let z = zc / 2.0;
    for (var q = 0u; q < 4u; q++) {
      let qx = q & 1u;
      let qy = q >> 1u;
      if (quadrantCorner(qx, qy) == k0) { continue; }
      loadRingNet(w, block + 1u, k0, i32(qx), i32(qy));
      netCull();
      if (!projectNet()) { rb.behind = 1.0; }
      let nb = netBounds(zero);
      let scale = 1.0 / (z * z);
      rb.b = max(rb.b, scale * (nb.x + 2.0 * nb.z + nb.y));
      // The cell sides the patch lies on (its extent in the cell: x0 … x0 + z, y0 … y0 + z).
      let x0 = ox * (1.0 - zc) + f32(qx) * z;
      let y0 = oy * (1.0 - zc) + f32(qy) * z;
      let on = select(0u, 1u, y0 == 0.0) | select(0u, 2u, x0 + z == 1.0) | select(0u, 4u, y0 + z == 1.0) | select(0u, 8u, x0 == 0.0);
      for (var k = 0u; k < 4u; k++) {
        if ((on & (1u << k)) == 0u) { continue; }
        let len = netSideLength(k, zero);
        rb.m[k] = max(rb.m[k], scale * (select(nb.y, nb.x, k == 0u || k == 2u) + 2.0 * nb.z));
        rb.len[k] = rb.len[k] + len;
        last[k] = len;
      }
    }
    need = max(need, max(rb.b, max(max(rb.m.x, rb.m.y), max(rb.m.z, rb.m.w))));
    if (need * z * z <= 8.0 * RING_STOP * ad.errorPx || nc / z >= f32(LEAF_CELLS)) { break; }
  }
  // The sub-cell left at the vertex: as long along its two sides as the last patch beside it.
  rb.len[k0] = rb.len[k0] + last[k0];
  rb.len[(k0 + 3u) & 3u] = rb.len[(k0 + 3u) & 3u] + last[(k0 + 3u) & 3u];
  let ev = point(i32(w.extra));
  cullPoint(ev);
  cullNormal(ev, point(i32(w.extra) + RING_NORMAL_SLOT));
  return rb;
}

// cellSideEstimate of a leaf with no net, from cellFaceEstimate's grid: side k's three
// samples and the three half the cell inside it are the grid's (the same (u, v), so the same
// points): the same numbers, no evaluation.
fn cellSideFromGrid(k: u32) -> vec3f {
  var px: array<vec2f, 6>;
  var behind = 0.0;
  for (var i = 0u; i < 6u; i++) {
    let j = i % 3u;
    let inner = i >= 3u;
    var q = select(j, 3u + j, inner);
    if (k == 1u) { q = 3u * j + select(2u, 1u, inner); }
    if (k == 2u) { q = select(8u - j, 5u - j, inner); }
    if (k == 3u) { q = select(6u - 3u * j, 7u - 3u * j, inner); }
    px[i] = gridPx[q];
    if ((gridBehind & (1u << q)) != 0u) { behind = 1.0; }
  }
  let side = length(px[0] - 2.0 * px[1] + px[2]);
  let inner = length(px[3] - 2.0 * px[4] + px[5]);
  let twist = length(px[5] - px[3] - px[2] + px[0]);
  let m = CELL_SAFETY * (4.0 * max(side, inner) + 4.0 * twist);
  let len = length(px[1] - px[0]) + length(px[2] - px[1]);
  return vec3f(m, len, behind);
}

// Estimated (M_uu + 2 M_uv + M_vv, 1: a sample behind the eye) of leaf `leaf`, a cell with no
// net (an inner cell, a split cell clipped at LEAF_CELLS); its samples culled.
fn cellFaceEstimate(p: u32, leaf: u32) -> vec2f {
  let cell = leaves[leaf];
  gridBehind = 0u;
  var behind = 0.0;
  for (var q = 0u; q < 9u; q++) {
    let uv = cellParam(cell.y, cell.z, cell.w, f32(q % 3u) / 2.0, f32(q / 3u) / 2.0);
    let s = evaluatePtex(p, uv.x, uv.y);
    cullPoint(s.position);
    cullNormal(s.position, s.normal);
    let pr = project(s.position);
    gridPx[q] = pr.xy;
    if (pr.z == 0.0) {
      behind = 1.0;
      gridBehind |= 1u << q;
    }
  }
  // The grid stays in gridPx for the sides (cellSideFromGrid).
  var muu = 0.0;
  var mvv = 0.0;
  for (var r = 0u; r < 3u; r++) {
    muu = max(muu, length(gridPx[3u * r] - 2.0 * gridPx[3u * r + 1u] + gridPx[3u * r + 2u]));
    mvv = max(mvv, length(gridPx[r] - 2.0 * gridPx[r + 3u] + gridPx[r + 6u]));
  }
  let muv = length(gridPx[8] - gridPx[6] - gridPx[2] + gridPx[0]);
  return vec2f(CELL_SAFETY * (4.0 * muu + 2.0 * muv + 4.0 * mvv), behind);
}

// ---- The leaves, a thread each (the table: src/gpu/factorLeaves.ts; `leafTable`'s header gives
// the offsets), then the faces and edges reading their results. ----

fn leafRecord(l: u32) -> u32 { return leafTable[0] + LEAF_WORDS * l; }
fn ptexLeaves(p: u32) -> vec2u { return vec2u(leafTable[LEAF_HEADER + p], leafTable[LEAF_HEADER + p + 1u]); }

// A leaf's results (words LEAF_RESULTS.. of its record): its face bound, flags (bits 0–5 the
// frustum planes all its points are beyond, bit 6 all its facets back-facing, bit 7 a point
// behind the eye, bit 8 + k: a point of side k behind the eye), the bound and the length of
// each local side k it is on.
fn storeLeaf(r: u32, b: f32, flags: u32) {
  leafTable[r + LEAF_RESULTS] = bitcast<u32>(b);
  leafTable[r + LEAF_RESULTS + 1u] = flags;
}

fn storeLeafSide(r: u32, k: u32, m: f32, len: f32) {
  leafTable[r + LEAF_RESULTS + 2u + k] = bitcast<u32>(m);
  leafTable[r + LEAF_RESULTS + 6u + k] = bitcast<u32>(len);
}

fn cullFlags(behind: bool) -> u32 {
  return cullOutside | select(0u, 64u, cullAllBack) | select(0u, 128u, behind);
}

// Every leaf that is a stored patch: its projected net (netBounds), culled on the net; the
// sides it is on from the same bounds.
@compute @workgroup_size(64)
fn leafPatches(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= leafTable[2]) { return; }
  let r = leafRecord(leafTable[leafTable[1] + thread]);
  let pid = cellWord(i32(leafTable[r]), 1u);
  loadNet(pid);
  cullOutside = 63u;
  cullAllBack = true;
  netCull();
  let front = projectNet();
  let sh = patchSharp(pid);
  let nb = netBounds(sh);
  var flags = cullFlags(!front);
  if (!front) { flags |= 0xf00u; }
  storeLeaf(r, nb.x + 2.0 * nb.z + nb.y, flags);
  // Only the sides it is on (a loop over their bits: no thread runs a side it is not on).
  var sides = leafTable[r + 5u] & 15u;
  while (sides != 0u) {
    let k = firstTrailingBit(sides);
    sides &= sides - 1u;
    storeLeafSide(r, k, select(nb.y, nb.x, k == 0u || k == 2u) + 2.0 * nb.z, netSideLength(k, sh));
  }
}

// Every leaf that has no net (an inner cell at an extraordinary vertex, a split cell clipped at
// LEAF_CELLS): estimated from a 3 × 3 grid of its samples (cellFaceEstimate), its sides from the
// same grid (cellSideFromGrid), culled on them.
// The leaf's face estimate (and its cull flags) into its results; its record offset.
fn leafFaceEstimate(list: u32, thread: u32) -> vec2u {
  let r = leafRecord(leafTable[list + thread]);
  let p = leafTable[r + 4u];
  leaves[0] = vec4i(i32(leafTable[r]), i32(leafTable[r + 1u]), i32(leafTable[r + 2u]), i32(leafTable[r + 3u]));
  cullOutside = 63u;
  cullAllBack = true;
  let es = cellFaceEstimate(p, 0u);
  storeLeaf(r, es.x, cullFlags(es.y != 0.0));
  return vec2u(r, p);
}

fn storeLeafSideEstimate(r: u32, k: u32, ss: vec3f) {
  if (ss.z != 0.0) { leafTable[r + LEAF_RESULTS + 1u] |= 256u << k; }
  storeLeafSide(r, k, ss.x, ss.y);
}

@compute @workgroup_size(64)
fn leafEstimates(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= leafTable[4]) { return; }
  let rp = leafFaceEstimate(leafTable[3], thread);
  var sides = leafTable[rp.x + 5u] & 15u;
  while (sides != 0u) {
    let k = firstTrailingBit(sides);
    sides &= sides - 1u;
    storeLeafSideEstimate(rp.x, k, cellSideFromGrid(k));
  }
}

// Every leaf that is a ring sector: bounded on the nets of its ring's regular patches
// (ringLeafBound), culled on them; the sides it is on from the same walk.
@compute @workgroup_size(64)
fn leafRings(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let thread = id.x + id.y * groups.x * 64u;
  if (thread >= leafTable[7]) { return; }
  let r = leafRecord(leafTable[leafTable[6] + thread]);
  cullOutside = 63u;
  cullAllBack = true;
  let rb = ringLeafBound(i32(leafTable[r]), f32(i32(leafTable[r + 1u])));
  var flags = cullFlags(rb.behind != 0.0);
  if (rb.behind != 0.0) { flags |= 0xf00u; }
  storeLeaf(r, rb.b, flags);
  var sides = leafTable[r + 5u] & 15u;
  while (sides != 0u) {
    let k = firstTrailingBit(sides);
    sides &= sides - 1u;
    storeLeafSide(r, k, rb.m[k], rb.len[k]);
  }
}

// Side k of face f: (N²·M over the leaf cells along it, its length in pixels, 1: a point behind
// the eye), from its leaves' results in walk order (tess/factors.ts faceSideBound).
fn faceSideBound(f: u32, k: u32) -> vec3f {
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  var behind = 0.0;
  var bound = 0.0;
  var len = 0.0;
  // A quad's side k is side k of its ptex face; a triangle's or n-gon's, side 0 of sub-face k and side 3 of the next.
  let halves = select(2u, 1u, n == 4u);
  for (var h = 0u; h < halves; h++) {
    var p = p0;
    var sk = k;
    var c = 1.0;
    if (n != 4u) {
      c = 2.0;
      p = select(p0 + (k + 1u) % n, p0 + k, h == 0u);
      sk = select(3u, 0u, h == 0u);
    }
    let range = ptexLeaves(p);
    for (var l = range.x; l < range.y; l++) {
      let r = leafRecord(l);
      if ((leafTable[r + 5u] & (1u << sk)) == 0u) { continue; }
      let m = bitcast<f32>(leafTable[r + LEAF_RESULTS + 2u + sk]);
      len += bitcast<f32>(leafTable[r + LEAF_RESULTS + 6u + sk]);
      if ((leafTable[r + LEAF_RESULTS + 1u] & (256u << sk)) != 0u) { behind = 1.0; }
      let nc = f32(i32(leafTable[r + 1u]));
      bound = max(bound, c * c * nc * nc * m);
    }
  }
  return vec3f(bound, len, behind);
}

// The factor of edge e (owner face `owner`) from bounds: every face on it bounds it, the owner
// gives its length (boundedFactors; before the even rule).
fn boundEdgeFactor(e: u32, owner: u32) -> u32 {
  var behind = false;
  var bound = 0.0;
  var len = 0.0;
  for (var i = plan[plan[H_EDGE_FACE_OFFSETS] + e]; i < plan[plan[H_EDGE_FACE_OFFSETS] + e + 1u]; i++) {
    let f = plan[plan[H_EDGE_FACE_SIDES] + 2u * i];
    if (faceWord(f, 3u) == 0u) { continue; }
    let sb = faceSideBound(f, plan[plan[H_EDGE_FACE_SIDES] + 2u * i + 1u]);
    bound = max(bound, sb.x);
    if (f == owner) { len = sb.y; }
    if (sb.z != 0.0) { behind = true; }
  }
  var factor = ad.maxFactor;
  if (!behind) {
    var fk = max(1.0, ceil(sqrt(bound / (8.0 * ad.errorPx))));
    if (ad.maxSegmentPx > 0.0) { fk = max(fk, ceil(len / ad.maxSegmentPx)); }
    factor = u32(min(fk, f32(ad.maxFactor)));
  }
  return factor;
}

// The interior factor of face f from bounds, or 0 when culled (boundedFactors): its leaves on
// the face walk, in walk order.
fn boundFaceFactor(f: u32) -> u32 {
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let domains = select(n, 1u, n == 4u);
  var outside = 63u;
  var allBack = true;
  var bound = 0.0;
  var behind = false;
  for (var c = 0u; c < domains; c++) {
    let range = ptexLeaves(p0 + c);
    for (var l = range.x; l < range.y; l++) {
      let r = leafRecord(l);
      if ((leafTable[r + 5u] & LEAF_ON_FACE) == 0u) { continue; }
      let flags = leafTable[r + LEAF_RESULTS + 1u];
      outside &= flags & 63u;
      if ((flags & 64u) == 0u) { allBack = false; }
      if ((flags & 128u) != 0u) { behind = true; }
      let nc = f32(i32(leafTable[r + 1u]));
      bound = max(bound, nc * nc * bitcast<f32>(leafTable[r + LEAF_RESULTS]));
    }
  }
  let culled = (ad.cullMargin >= 0.0 && outside != 0u) || (ad.backfaceCos < 1.0 && allBack);
  if (culled) { return 0u; }
  var sides = 0u;
  for (var k = 0u; k < n; k++) { sides += edgeFactor(plan[plan[H_FACE_EDGES] + o + k]); }
  var mean = f32(sides) / 4.0;
  if (n != 4u) { mean = f32(sides) / (2.0 * f32(n)); }
  var mf = f32(ad.maxFactor);
  if (!behind) { mf = max(ceil(sqrt(bound / (8.0 * ad.errorPx))), ceil(mean)); }
  return u32(min(max(mf, 2.0), f32(ad.maxFactor)));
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
