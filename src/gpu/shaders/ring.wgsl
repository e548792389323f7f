// The ring iteration of the subdivision pass (mirror: DescentEvaluator.ringCopy, ringStep and
// ringLimits in src/eval/descentEval.ts): smooth irregular rings (plan/sectorRing.ts) refined
// in closed form, a sector per thread: block 0 copied from the ring's sources, each block
// stepped to the next, then the limit points the ring cells read. Two ways to run it
// (GpuSubdivision's ringDispatch):
// - 'one' (a GPU): ringRefine, one dispatch per chunk. Each workgroup takes whole rings
//   (GpuSubdivision's ringGroups: none spans two) through every step, a storage barrier
//   between blocks (a sector's step reads its neighbours' previous block). One dispatch instead
//   of one per block: on a GPU each costs microseconds of launch and drain, more than a small
//   mesh's whole iteration.
// - 'per-block' (a CPU emulator): ringCopyPass, ringStepPass per block, ringLimitsPass, a
//   sector thread each. SwiftShader runs a workgroup's invocations as coroutines that switch at
//   every barrier: the one dispatch was 1.7× slower there (Big Guy), so it keeps a dispatch per
//   block, whose threads are those with that block to step (a prefix: rings with more blocks first).

// #include "evaluate.wgsl"
// struct RingPass: src/gpu/layout.ts (RING_PASS).

@group(0) @binding(0) var<uniform> pass_: RingPass;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points, read_write (src/gpu/points.ts declares them, pointAt and, for the
// chunk of this module's rings, ringPointAt / setRingPointAt: a ring's points are all in one
// chunk, and each chunk's rings run in their own dispatch, so ring points need no chunk choice).
// Per workgroup of ringRefine: its sector threads [x, y) of the plan's ring threads (whole
// rings), and z, the most blocks any of its rings steps (rings are in order of blocks, so a
// group's are alike).
@group(0) @binding(3) var<storage, read> ringGroups: array<vec4u>;

// Ring point p (a plan point id, like evaluate.wgsl's point): read and written.
fn ringPoint(p: i32) -> vec3f {
  return ringPointAt(u32(p) + plan[H_NUM_BASE]).xyz;
}

fn storePoint(p: i32, v: vec3f) {
  setRingPointAt(u32(p) + plan[H_NUM_BASE], vec4f(v, 1.0));
}

// Block 0 of sector thread th: its six points (and the EV, sector 0) from the ring's sources.
fn ringCopy(th: u32) {
  let r = plan[plan[H_RING_THREADS] + th];
  let w = ringView(r, th - ringWord(r, 5u));
  let src = plan[H_RING_SOURCES] + ringWord(r, 3u) + 1u + 6u * w.i;
  if (w.i == 0u) { storePoint(ringAt(w, 0u, 0, 0), point(i32(plan[src - 1u]))); }
  storePoint(ringAt(w, 0u, 1, 0), point(i32(plan[src])));
  storePoint(ringAt(w, 0u, 2, 0), point(i32(plan[src + 1u])));
  storePoint(ringAt(w, 0u, 1, 1), point(i32(plan[src + 2u])));
  storePoint(ringAt(w, 0u, 2, 1), point(i32(plan[src + 3u])));
  storePoint(ringAt(w, 0u, 1, 2), point(i32(plan[src + 4u])));
  storePoint(ringAt(w, 0u, 2, 2), point(i32(plan[src + 5u])));
}

// One Catmull-Clark step of sector thread th: block b → its 12 points (and the EV) of block b + 1.
fn ringStep(th: u32, b: u32) {
  let r = plan[plan[H_RING_THREADS] + th];
  let w = ringView(r, th - ringWord(r, 5u));
  if (b + 1u >= w.blocks) { return; }
  let n = w.n;
  let p00 = ringPoint(ringAt(w, b, 0, 0));
  let p10 = ringPoint(ringAt(w, b, 1, 0));
  let p20 = ringPoint(ringAt(w, b, 2, 0));
  let p01 = ringPoint(ringAt(w, b, 0, 1));
  let p11 = ringPoint(ringAt(w, b, 1, 1));
  let p21 = ringPoint(ringAt(w, b, 2, 1));
  let p02 = ringPoint(ringAt(w, b, 0, 2));
  let p12 = ringPoint(ringAt(w, b, 1, 2));
  let p22 = ringPoint(ringAt(w, b, 2, 2));
  let p0m = ringPoint(ringAt(w, b, 0, -1));
  let p1m = ringPoint(ringAt(w, b, 1, -1));
  let p2m = ringPoint(ringAt(w, b, 2, -1));
  // Face points of the level's quads (0,0), (1,0), (0,1), (1,1), (0,−1), (1,−1).
  let f00 = (p00 + p10 + p11 + p01) / 4.0;
  let f10 = (p10 + p20 + p21 + p11) / 4.0;
  let f01 = (p01 + p11 + p12 + p02) / 4.0;
  let f11 = (p11 + p21 + p22 + p12) / 4.0;
  let f0m = (p00 + p10 + p1m + p0m) / 4.0;
  let f1m = (p10 + p20 + p2m + p1m) / 4.0;
  let o = b + 1u;
  storePoint(ringAt(w, o, 1, 1), f00);
  storePoint(ringAt(w, o, 3, 1), f10);
  storePoint(ringAt(w, o, 1, 3), f01);
  storePoint(ringAt(w, o, 3, 3), f11);
  // Edge points: the two ends and the two new face points.
  storePoint(ringAt(w, o, 1, 0), (p00 + p10 + f00 + f0m) / 4.0);
  storePoint(ringAt(w, o, 3, 0), (p10 + p20 + f10 + f1m) / 4.0);
  storePoint(ringAt(w, o, 2, 1), (p10 + p11 + f00 + f10) / 4.0);
  storePoint(ringAt(w, o, 1, 2), (p01 + p11 + f00 + f01) / 4.0);
  storePoint(ringAt(w, o, 3, 2), (p11 + p21 + f10 + f11) / 4.0);
  storePoint(ringAt(w, o, 2, 3), (p11 + p12 + f01 + f11) / 4.0);
  // Vertex points of the two valence-4 vertices e_i = (1,0) and f_i = (1,1).
  storePoint(ringAt(w, o, 2, 0), (9.0 / 16.0) * p10 + (3.0 / 32.0) * (p00 + p20 + p11 + p1m) + (1.0 / 64.0) * (p01 + p21 + p2m + p0m));
  storePoint(ringAt(w, o, 2, 2), (9.0 / 16.0) * p11 + (3.0 / 32.0) * (p10 + p01 + p21 + p12) + (1.0 / 64.0) * (p00 + p20 + p22 + p02));
  if (w.i == 0u) {
    // The EV: (1 − 7/(4n)) v + 3/(2n²) Σ e_j + 1/(4n²) Σ f_j, as v plus sums of offsets
    // from v (the weights sum to one: no cancellation of large positions in float32).
    var se = vec3f(0.0);
    var sf = vec3f(0.0);
    for (var j = 0u; j < n; j++) {
      se += ringPoint(i32(w.first + b * w.size + 1u + 12u * j)) - p00;
      sf += ringPoint(i32(w.first + b * w.size + 4u + 12u * j)) - p00;
    }
    let nf = f32(n);
    storePoint(ringAt(w, o, 0, 0), p00 + (3.0 / (2.0 * nf * nf)) * se + (1.0 / (4.0 * nf * nf)) * sf);
  }
}

// Regular limit mask (1/36 [1 4 1; 4 16 4; 1 4 1]) at lattice point (a, b) of a block.
fn regularLimit(w: RingView, block: u32, a: i32, b: i32) -> vec3f {
  let edges = ringPoint(ringAt(w, block, a - 1, b)) + ringPoint(ringAt(w, block, a + 1, b)) + ringPoint(ringAt(w, block, a, b - 1)) + ringPoint(ringAt(w, block, a, b + 1));
  let diagonals = ringPoint(ringAt(w, block, a - 1, b - 1)) + ringPoint(ringAt(w, block, a + 1, b - 1)) + ringPoint(ringAt(w, block, a + 1, b + 1)) + ringPoint(ringAt(w, block, a - 1, b + 1));
  return (16.0 * ringPoint(ringAt(w, block, a, b)) + 4.0 * edges + diagonals) / 36.0;
}

// Unit limit normal of the regular vertex at lattice point (a, b) of a block: the B-spline
// tangents along a and b, (1, 4, 1)-weighted differences (DescentEvaluator.ringLimits).
fn regularNormal(w: RingView, block: u32, a: i32, b: i32) -> vec3f {
  let ta = ringPoint(ringAt(w, block, a + 1, b - 1)) - ringPoint(ringAt(w, block, a - 1, b - 1)) + 4.0 * (ringPoint(ringAt(w, block, a + 1, b)) - ringPoint(ringAt(w, block, a - 1, b))) + ringPoint(ringAt(w, block, a + 1, b + 1)) - ringPoint(ringAt(w, block, a - 1, b + 1));
  let tb = ringPoint(ringAt(w, block, a - 1, b + 1)) - ringPoint(ringAt(w, block, a - 1, b - 1)) + 4.0 * (ringPoint(ringAt(w, block, a, b + 1)) - ringPoint(ringAt(w, block, a, b - 1))) + ringPoint(ringAt(w, block, a + 1, b + 1)) - ringPoint(ringAt(w, block, a + 1, b - 1));
  return unitCross(ta, tb);
}

// A regular corner's Gregory points at lattice point (a, b) of view w: P, Ep, Em and the R terms
// of its face points Fp, Fm, toward its next corner d1 and its previous d2 (sectorGregory's `regular`).
struct GregoryCorner {
  p: vec3f,
  ep: vec3f,
  em: vec3f,
  rp: vec3f,
  rm: vec3f,
};

fn gregoryRegular(w: RingView, block: u32, a: i32, b: i32, d1: vec2i, d2: vec2i) -> GregoryCorner {
  let x0 = ringPoint(ringAt(w, block, a, b));
  let xu = ringPoint(ringAt(w, block, a + d1.x, b + d1.y));
  let xmu = ringPoint(ringAt(w, block, a - d1.x, b - d1.y));
  let xv = ringPoint(ringAt(w, block, a + d2.x, b + d2.y));
  let xmv = ringPoint(ringAt(w, block, a - d2.x, b - d2.y));
  let xuv = ringPoint(ringAt(w, block, a + d1.x + d2.x, b + d1.y + d2.y));
  let xumv = ringPoint(ringAt(w, block, a + d1.x - d2.x, b + d1.y - d2.y));
  let xvmu = ringPoint(ringAt(w, block, a + d2.x - d1.x, b + d2.y - d1.y));
  let xmumv = ringPoint(ringAt(w, block, a - d1.x - d2.x, b - d1.y - d2.y));
  var g: GregoryCorner;
  g.p = (16.0 * x0 + 4.0 * (xu + xmu + xv + xmv) + xuv + xumv + xvmu + xmumv) / 36.0;
  g.ep = (4.0 / 9.0) * x0 + (2.0 / 9.0) * xu + (1.0 / 9.0) * (xv + xmv) + (1.0 / 18.0) * (xuv + xumv);
  g.em = (4.0 / 9.0) * x0 + (2.0 / 9.0) * xv + (1.0 / 9.0) * (xu + xmu) + (1.0 / 18.0) * (xuv + xvmu);
  g.rp = (1.0 / 9.0) * (xv - xmv) + (1.0 / 18.0) * (xuv - xumv);
  g.rm = (1.0 / 9.0) * (xmu - xu) + (1.0 / 18.0) * (xvmu - xuv);
  return g;
}

// The Gregory patch of sector w.i's innermost cell at the last block (DescentEvaluator.ringGregory,
// sectorGregory): OpenSubdiv's end cap of the quad EV, e_i, f_i, e_{i+1}; e_{i+1}'s neighbourhood
// in sector i + 1's frame. cos jθ by rotation from the ring's cos θ, sin θ.
fn ringGregory(r: u32, w: RingView) {
  let n = w.n;
  let nf = f32(n);
  let block = w.blocks - 1u;
  let wp = ringView(r, w.ip);
  let cosT = bitcast<f32>(ringWord(r, 6u));
  let sinT = bitcast<f32>(ringWord(r, 7u));
  // CatmarkLimits' tangent scale: 16 / (n (c + 5 + √((c + 9)(c + 1)))) · ½ / (n + 5), c = cos θ.
  let tc = 8.0 / (nf * (cosT + 5.0 + sqrt((cosT + 9.0) * (cosT + 1.0)))) / (nf + 5.0);
  let edgeScale = 4.0 * tc * (1.0 + cosT);
  let c1 = gregoryRegular(w, block, 1, 0, vec2i(0, 1), vec2i(-1, 0));
  let c2 = gregoryRegular(w, block, 1, 1, vec2i(-1, 0), vec2i(0, -1));
  let c3 = gregoryRegular(wp, block, 1, 0, vec2i(-1, 0), vec2i(0, -1));
  let ring = w.first + block * w.size + 1u;
  let v0 = ringPoint(ringAt(w, block, 0, 0));
  // cos((m − j)θ), sin((m − j)θ) from m = 0: j rotations back by θ.
  var ca = 1.0;
  var sa = 0.0;
  for (var q = 0u; q < w.i; q++) {
    let c = ca * cosT + sa * sinT;
    sa = sa * cosT - ca * sinT;
    ca = c;
  }
  var se = vec3f(0.0);
  var sf = vec3f(0.0);
  var tp = vec3f(0.0);
  var tm = vec3f(0.0);
  for (var m = 0u; m < n; m++) {
    let e = ringPoint(i32(ring + 12u * m)) - v0;
    let f = ringPoint(i32(ring + 12u * m + 3u)) - v0;
    let cn = ca * cosT - sa * sinT;
    let cp = ca * cosT + sa * sinT;
    se += e;
    sf += f;
    tp += edgeScale * ca * e + tc * (ca + cn) * f;
    tm += edgeScale * cp * e + tc * (cp + ca) * f;
    sa = sa * cosT + ca * sinT;
    ca = cn;
  }
  let p0 = v0 + (4.0 * se + sf) / (nf * (nf + 5.0));
  let ep0 = p0 + tp;
  let em0 = p0 + tm;
  let e = ringPoint(i32(ring + 12u * w.i)) - v0;
  let ePrev = ringPoint(i32(ring + 12u * w.im)) - v0;
  let eNext = ringPoint(i32(ring + 12u * w.ip)) - v0;
  let eNext2 = ringPoint(i32(ring + 12u * w.ip2)) - v0;
  let f = ringPoint(i32(ring + 12u * w.i + 3u)) - v0;
  let fPrev = ringPoint(i32(ring + 12u * w.im + 3u)) - v0;
  let fNext = ringPoint(i32(ring + 12u * w.ip + 3u)) - v0;
  let x1 = ringPoint(ringAt(w, block, 1, 0));
  let x2 = ringPoint(ringAt(w, block, 1, 1));
  let x3 = ringPoint(ringAt(w, block, 0, 1));
  // Face points: beside the EV rational (cos θ; a regular corner's is 0), else Bézier.
  let fp0 = ((3.0 - 2.0 * cosT) / 3.0) * ep0 + ((2.0 * cosT) / 3.0) * c1.em + (1.0 / 9.0) * (eNext - ePrev) + (1.0 / 18.0) * (f - fPrev);
  let fm0 = ((3.0 - 2.0 * cosT) / 3.0) * em0 + ((2.0 * cosT) / 3.0) * c3.ep - ((1.0 / 9.0) * (eNext2 - e) + (1.0 / 18.0) * (fNext - f));
  let fp1 = (4.0 / 9.0) * x1 + (2.0 / 9.0) * (v0 + x2) + (1.0 / 9.0) * x3;
  let fm1 = (cosT / 3.0) * c1.p + ((3.0 - cosT) / 3.0) * c1.em - c1.rm;
  let f2 = (4.0 / 9.0) * x2 + (2.0 / 9.0) * (x1 + x3) + (1.0 / 9.0) * v0;
  let fp3 = (cosT / 3.0) * c3.p + ((3.0 - cosT) / 3.0) * c3.ep + c3.rp;
  let fm3 = (4.0 / 9.0) * x3 + (2.0 / 9.0) * (x2 + v0) + (1.0 / 9.0) * x1;
  let first = ringSectorGregory(w, w.i);
  storePoint(first, p0);
  storePoint(first + 1, ep0);
  storePoint(first + 2, em0);
  storePoint(first + 3, fp0);
  storePoint(first + 4, fm0);
  storePoint(first + 5, c1.p);
  storePoint(first + 6, c1.ep);
  storePoint(first + 7, c1.em);
  storePoint(first + 8, fp1);
  storePoint(first + 9, fm1);
  storePoint(first + 10, c2.p);
  storePoint(first + 11, c2.ep);
  storePoint(first + 12, c2.em);
  storePoint(first + 13, f2);
  storePoint(first + 14, f2);
  storePoint(first + 15, c3.p);
  storePoint(first + 16, c3.ep);
  storePoint(first + 17, c3.em);
  storePoint(first + 18, fp3);
  storePoint(first + 19, fm3);
}

// Limit points the ring cells read, for sector thread th (DescentEvaluator.ringLimits): its
// sector's e_i and f_i at the first and last blocks (and their unit normals and its innermost
// cell's Gregory patch at the last), and (sector 0) the EV's limit point at
// both and its unit limit normal at the first (tangent masks of limitMasks.ts; cos jθ by
// rotation from the ring's cos θ, sin θ). The last block's only where the pass reached it
// (`steps`): short of it, samples that near the EV are not in the frame.
fn ringLimits(th: u32, steps: u32) {
  let r = plan[plan[H_RING_THREADS] + th];
  let w = ringView(r, th - ringWord(r, 5u));
  let n = w.n;
  let lasts = select(1u, 2u, w.blocks <= steps + 1u);
  for (var last = 0u; last < lasts; last++) {
    let block = select(0u, w.blocks - 1u, last == 1u);
    let at = i32(w.extra + RING_SECTOR_LIMITS + 4u * w.i + 2u * last);
    storePoint(at, regularLimit(w, block, 1, 0));
    storePoint(at + 1, regularLimit(w, block, 1, 1));
    if (last == 1u) {
      storePoint(ringSectorNormal(w, w.i, 0u), regularNormal(w, block, 1, 0));
      storePoint(ringSectorNormal(w, w.i, 1u), regularNormal(w, block, 1, 1));
      ringGregory(r, w);
    }
  }
  if (w.i != 0u) { return; }
  let nf = f32(n);
  for (var last = 0u; last < lasts; last++) {
    let block = select(0u, w.blocks - 1u, last == 1u);
    // (n² v + 4 Σ e_j + Σ f_j) / (n (n + 5)), as v plus offsets from v.
    let v0 = ringPoint(ringAt(w, block, 0, 0));
    var se = vec3f(0.0);
    var sf = vec3f(0.0);
    for (var j = 0u; j < n; j++) {
      se += ringPoint(i32(w.first + block * w.size + 1u + 12u * j)) - v0;
      sf += ringPoint(i32(w.first + block * w.size + 4u + 12u * j)) - v0;
    }
    storePoint(i32(w.extra + last), v0 + (4.0 * se + sf) / (nf * (nf + 5.0)));
  }
  let cosT = bitcast<f32>(ringWord(r, 6u));
  let sinT = bitcast<f32>(ringWord(r, 7u));
  let faceScale = bitcast<f32>(ringWord(r, 8u));
  var t1 = vec3f(0.0);
  var t2 = vec3f(0.0);
  // The masks sum to zero: applied to offsets from the EV (no cancellation of positions).
  let v = ringPoint(ringAt(w, 0u, 0, 0));
  var cj = 1.0;
  var sj = 0.0;
  for (var j = 0u; j < n; j++) {
    let cNext = cj * cosT - sj * sinT;
    let cPrev = cj * cosT + sj * sinT;
    let e = ringPoint(i32(w.first + 1u + 12u * j)) - v;
    let f = ringPoint(i32(w.first + 4u + 12u * j)) - v;
    t1 += 4.0 * cj * e + faceScale * (cj + cNext) * f;
    t2 += 4.0 * cPrev * e + faceScale * (cPrev + cj) * f;
    let sNext = sj * cosT + cj * sinT;
    cj = cNext;
    sj = sNext;
  }
  let nrm = cross(t1, t2);
  let len = length(nrm);
  storePoint(i32(w.extra) + RING_NORMAL_SLOT, select(vec3f(0.0), nrm / len, len > 0.0));
}

// One workgroup's rings: block 0, the steps (a barrier before each: a sector reads its
// neighbours' previous block, the EV every sector's), then the limits.
@compute @workgroup_size(64)
fn ringRefine(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let g = pass_.begin + wid.x + wid.y * groups.x;
  if (g >= pass_.end) { return; }
  let group = ringGroups[g];
  for (var th = group.x + lid; th < group.y; th += 64u) { ringCopy(th); }
  let steps = min(pass_.steps, group.z);
  for (var b = 0u; b < steps; b++) {
    storageBarrier();
    for (var th = group.x + lid; th < group.y; th += 64u) { ringStep(th, b); }
  }
  storageBarrier();
  for (var th = group.x + lid; th < group.y; th += 64u) { ringLimits(th, steps); }
}

// 'per-block': a sector thread each, over the dispatch's threads.
fn passThread(id: vec3u, groups: vec3u) -> u32 {
  return pass_.begin + id.x + id.y * groups.x * 64u;
}

@compute @workgroup_size(64)
fn ringCopyPass(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let th = passThread(id, groups);
  if (th < pass_.end) { ringCopy(th); }
}

@compute @workgroup_size(64)
fn ringStepPass(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let th = passThread(id, groups);
  if (th < pass_.end) { ringStep(th, pass_.step); }
}

@compute @workgroup_size(64)
fn ringLimitsPass(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let th = passThread(id, groups);
  if (th < pass_.end) { ringLimits(th, pass_.steps); }
}
