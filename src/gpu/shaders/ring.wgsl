// The ring iteration of the subdivision pass (mirror: DescentEvaluator.ringCopy, ringStep and
// ringLimits in src/eval/descentEval.ts): smooth irregular rings (plan/sectorRing.ts) refined
// in closed form, one thread per sector, the sectors of many rings packed into each 64-thread
// workgroup (a ring of valence > 64 simply spans workgroups: threads share nothing but the
// previous block). Included after evaluate.wgsl (header constants, ringPointId, point).

struct RingPass {
  // Threads (sector threads, or rings for ringLimits) this dispatch covers, and the step.
  count: u32,
  step: u32,
  pad0: u32,
  pad1: u32,
};

@group(0) @binding(0) var<uniform> pass_: RingPass;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
@group(0) @binding(2) var<storage, read_write> points: array<vec4f>;

fn storePoint(p: i32, v: vec3f) {
  points[u32(p) + plan[H_NUM_BASE]] = vec4f(v, 1.0);
}

fn threadIndex(id: vec3u, groups: vec3u) -> u32 {
  return id.x + id.y * groups.x * 64u;
}

// Block 0 of a sector: its six points (and the EV, sector 0) from the ring's sources.
@compute @workgroup_size(64)
fn ringCopy(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let th = threadIndex(id, groups);
  if (th >= pass_.count) { return; }
  let r = plan[plan[H_RING_THREADS] + th];
  let i = th - ringWord(r, 5u);
  let src = plan[H_RING_SOURCES] + ringWord(r, 3u);
  if (i == 0u) { storePoint(ringPointId(r, 0u, 0u, 0, 0), point(i32(plan[src]))); }
  storePoint(ringPointId(r, 0u, i, 1, 0), point(i32(plan[src + 1u + 6u * i])));
  storePoint(ringPointId(r, 0u, i, 2, 0), point(i32(plan[src + 2u + 6u * i])));
  storePoint(ringPointId(r, 0u, i, 1, 1), point(i32(plan[src + 3u + 6u * i])));
  storePoint(ringPointId(r, 0u, i, 2, 1), point(i32(plan[src + 4u + 6u * i])));
  storePoint(ringPointId(r, 0u, i, 1, 2), point(i32(plan[src + 5u + 6u * i])));
  storePoint(ringPointId(r, 0u, i, 2, 2), point(i32(plan[src + 6u + 6u * i])));
}

// One Catmull-Clark step of a sector: block `step` → its 12 points (and the EV) of block step + 1.
@compute @workgroup_size(64)
fn ringStep(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let th = threadIndex(id, groups);
  if (th >= pass_.count) { return; }
  let r = plan[plan[H_RING_THREADS] + th];
  let n = ringWord(r, 0u);
  let i = th - ringWord(r, 5u);
  let b = pass_.step;
  let p00 = point(ringPointId(r, b, i, 0, 0));
  let p10 = point(ringPointId(r, b, i, 1, 0));
  let p20 = point(ringPointId(r, b, i, 2, 0));
  let p01 = point(ringPointId(r, b, i, 0, 1));
  let p11 = point(ringPointId(r, b, i, 1, 1));
  let p21 = point(ringPointId(r, b, i, 2, 1));
  let p02 = point(ringPointId(r, b, i, 0, 2));
  let p12 = point(ringPointId(r, b, i, 1, 2));
  let p22 = point(ringPointId(r, b, i, 2, 2));
  let p0m = point(ringPointId(r, b, i, 0, -1));
  let p1m = point(ringPointId(r, b, i, 1, -1));
  let p2m = point(ringPointId(r, b, i, 2, -1));
  // Face points of the level's quads (0,0), (1,0), (0,1), (1,1), (0,−1), (1,−1).
  let f00 = (p00 + p10 + p11 + p01) / 4.0;
  let f10 = (p10 + p20 + p21 + p11) / 4.0;
  let f01 = (p01 + p11 + p12 + p02) / 4.0;
  let f11 = (p11 + p21 + p22 + p12) / 4.0;
  let f0m = (p00 + p10 + p1m + p0m) / 4.0;
  let f1m = (p10 + p20 + p2m + p1m) / 4.0;
  let o = b + 1u;
  storePoint(ringPointId(r, o, i, 1, 1), f00);
  storePoint(ringPointId(r, o, i, 3, 1), f10);
  storePoint(ringPointId(r, o, i, 1, 3), f01);
  storePoint(ringPointId(r, o, i, 3, 3), f11);
  // Edge points: the two ends and the two new face points.
  storePoint(ringPointId(r, o, i, 1, 0), (p00 + p10 + f00 + f0m) / 4.0);
  storePoint(ringPointId(r, o, i, 3, 0), (p10 + p20 + f10 + f1m) / 4.0);
  storePoint(ringPointId(r, o, i, 2, 1), (p10 + p11 + f00 + f10) / 4.0);
  storePoint(ringPointId(r, o, i, 1, 2), (p01 + p11 + f00 + f01) / 4.0);
  storePoint(ringPointId(r, o, i, 3, 2), (p11 + p21 + f10 + f11) / 4.0);
  storePoint(ringPointId(r, o, i, 2, 3), (p11 + p12 + f01 + f11) / 4.0);
  // Vertex points of the two valence-4 vertices e_i = (1,0) and f_i = (1,1).
  storePoint(ringPointId(r, o, i, 2, 0), (9.0 / 16.0) * p10 + (3.0 / 32.0) * (p00 + p20 + p11 + p1m) + (1.0 / 64.0) * (p01 + p21 + p2m + p0m));
  storePoint(ringPointId(r, o, i, 2, 2), (9.0 / 16.0) * p11 + (3.0 / 32.0) * (p10 + p01 + p21 + p12) + (1.0 / 64.0) * (p00 + p20 + p22 + p02));
  if (i == 0u) {
    // The EV: (1 − 7/(4n)) v + 3/(2n²) Σ e_j + 1/(4n²) Σ f_j, as v plus sums of offsets
    // from v (the weights sum to one: no cancellation of large positions in float32).
    var se = vec3f(0.0);
    var sf = vec3f(0.0);
    for (var j = 0u; j < n; j++) {
      se += point(ringPointId(r, b, j, 1, 0)) - p00;
      sf += point(ringPointId(r, b, j, 1, 1)) - p00;
    }
    let nf = f32(n);
    storePoint(ringPointId(r, o, 0u, 0, 0), p00 + (3.0 / (2.0 * nf * nf)) * se + (1.0 / (4.0 * nf * nf)) * sf);
  }
}

// The EV's limit point at the first and last blocks, and its unit limit normal at the first
// (tangent masks of limitMasks.ts; cos jθ by rotation from the ring's cos θ, sin θ); one thread per ring.
@compute @workgroup_size(64)
fn ringLimits(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let r = threadIndex(id, groups);
  if (r >= pass_.count) { return; }
  let n = ringWord(r, 0u);
  let blocks = ringWord(r, 2u);
  let extra = ringExtra(r);
  let nf = f32(n);
  let cosT = bitcast<f32>(ringWord(r, 6u));
  let sinT = bitcast<f32>(ringWord(r, 7u));
  let faceScale = bitcast<f32>(ringWord(r, 8u));
  for (var slot = 0u; slot < 2u; slot++) {
    let block = select(blocks - 1u, 0u, slot == 0u);
    // (n² v + 4 Σ e_j + Σ f_j) / (n (n + 5)), as v plus offsets from v.
    let v0 = point(ringPointId(r, block, 0u, 0, 0));
    var se = vec3f(0.0);
    var sf = vec3f(0.0);
    for (var j = 0u; j < n; j++) {
      se += point(ringPointId(r, block, j, 1, 0)) - v0;
      sf += point(ringPointId(r, block, j, 1, 1)) - v0;
    }
    storePoint(extra + i32(slot), v0 + (4.0 * se + sf) / (nf * (nf + 5.0)));
  }
  var t1 = vec3f(0.0);
  var t2 = vec3f(0.0);
  // The masks sum to zero: applied to offsets from the EV (no cancellation of positions).
  let v = point(ringPointId(r, 0u, 0u, 0, 0));
  var cj = 1.0;
  var sj = 0.0;
  for (var j = 0u; j < n; j++) {
    let cNext = cj * cosT - sj * sinT;
    let cPrev = cj * cosT + sj * sinT;
    let e = point(ringPointId(r, 0u, j, 1, 0)) - v;
    let f = point(ringPointId(r, 0u, j, 1, 1)) - v;
    t1 += 4.0 * cj * e + faceScale * (cj + cNext) * f;
    t2 += 4.0 * cPrev * e + faceScale * (cPrev + cj) * f;
    let sNext = sj * cosT + cj * sinT;
    cj = cNext;
    sj = sNext;
  }
  let nrm = cross(t1, t2);
  let len = length(nrm);
  storePoint(extra + RING_NORMAL_SLOT, select(vec3f(0.0), nrm / len, len > 0.0));
}
