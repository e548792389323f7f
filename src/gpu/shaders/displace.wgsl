// GPU displacement, position side (src/gpu/displacement.ts; CPU reference: DisplacedEvaluator
// in src/eval/displacement.ts). Prepended: evaluate.wgsl (bound to the positions' plan),
// tess-common.wgsl. Two entry points around displace-uv.wgsl's `sampleMap`:
//
// 1. `sampleFaces` (one workgroup per face): the (ptex, u, v) at which the uniform
//    tessellation evaluates each output vertex — the same "who evaluates" rule as
//    tessellate.wgsl's writeFaces (layout contract: header of src/tess/uniform.ts), so on UV
//    seams the owner face's sample (and so its UV) decides, as on the CPU.
// 2. (displace-uv.wgsl `sampleMap` on the UV plan: the map at the UVs of the vertex and of its
//    four normal-difference neighbours, plus the vector frame's UV coefficients.)
// 3. `displaceVertices` (one thread per vertex): P' = P + D, D = s·(h − mid)·N (scalar) or
//    s·(d.x·T + d.y·B + d.z·N) (vector), and the displaced normal from the central
//    differences of P' at (u ± h, v), (u, v ± h) (one-sided at ptex edges) as the CPU does; the
//    smooth part of the difference by the trapezoid rule over the analytic ∂P (float32 keeps
//    its precision that way; direct differences at ptex corners, where ∂P may be singular).
//
// After an adaptive tessellation (GpuDisplacement.encodeAdaptive; adaptive.wgsl's header):
// - `displaceSamples` (one thread per factor sample, before the adaptive pass): the same
//   displaced point and normal at the factor samples into `surface`, with the smooth limit point
//   (the frustum test's), for adaptive.wgsl's edgeFactors and faceFactors;
// - `prepareAdaptive` (one thread, after it): the adaptive output's vertex count (0 on overflow)
//   and the indirect dispatch grid of the passes below, from the draw arguments;
// - `gatherSamples` (indirect): the (ptex, u, v) writeAdaptive left in each vertex's place into
//   `samples`; then `sampleMap` and `displaceVertices` as for uniform, dispatched indirect.

// struct Disp and the difference stencil: displace-common.wgsl.

@group(0) @binding(0) var<uniform> disp: Disp;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
@group(0) @binding(2) var<storage, read> points: array<vec4f>;
@group(0) @binding(3) var<storage, read> faceCounts: array<vec2u>;   // the tessellation's scanned offsets
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>; // the tessellation's output: position, normal
@group(0) @binding(5) var<storage, read_write> samples: array<vec4u>; // per vertex: ptex, u, v (f32 bits)
@group(0) @binding(6) var<storage, read> mapped: array<f32>;         // per vertex: MAPPED_STRIDE (displace-uv.wgsl)
@group(0) @binding(7) var<storage, read_write> surface: array<vec4f>; // per factor sample: displaced position, normal, smooth point
@group(0) @binding(8) var<storage, read> drawArgs: array<u32>;       // the adaptive pass's: 4 draw words, vertices, triangles, overflow
@group(0) @binding(9) var<storage, read_write> dispatch: array<u32>; // indirect grid (x, y, z), then the vertex count

const MAPPED_STRIDE = 25u;

// --- the uniform layout's "who evaluates" (tessellate.wgsl's cornerPoint … subPoint) ---

struct DPoint {
  slot: u32,
  write: bool,
};

fn dEdgeSection() -> u32 {
  return plan[H_NUM_USED_VERTICES];
}

fn dFaceSection() -> u32 {
  return plan[H_NUM_USED_VERTICES] + plan[H_NUM_USED_EDGES] * (disp.segments - 1u);
}

fn dCornerPoint(f: u32, o: u32, k: u32) -> DPoint {
  let v = plan[plan[H_FACE_VERTICES] + o + k];
  var p: DPoint;
  p.slot = u32(planI32(plan[H_VERTEX_SLOT] + v));
  p.write = planI32(plan[H_VERTEX_OWNER] + v) == i32(f);
  for (var q = 0u; q < k; q++) {
    if (plan[plan[H_FACE_VERTICES] + o + q] == v) { p.write = false; }
  }
  return p;
}

fn dEdgePoint(f: u32, o: u32, k: u32, tk: u32) -> DPoint {
  let K = disp.segments;
  let e = plan[plan[H_FACE_EDGES] + o + k];
  let corner = plan[plan[H_FACE_VERTICES] + o + k];
  let s = select(K - tk, tk, plan[plan[H_EDGE_VERTICES] + 2u * e] == corner);
  var p: DPoint;
  p.slot = dEdgeSection() + u32(planI32(plan[H_EDGE_RANK] + e)) * (K - 1u) + s - 1u;
  p.write = planI32(plan[H_EDGE_OWNER] + e) == i32(f);
  return p;
}

fn dQuadPoint(f: u32, o: u32, block: u32, i: u32, j: u32) -> DPoint {
  let K = disp.segments;
  if (j == 0u && i == 0u) { return dCornerPoint(f, o, 0u); }
  if (j == 0u && i == K) { return dCornerPoint(f, o, 1u); }
  if (j == K && i == K) { return dCornerPoint(f, o, 2u); }
  if (j == K && i == 0u) { return dCornerPoint(f, o, 3u); }
  if (j == 0u) { return dEdgePoint(f, o, 0u, i); }
  if (i == K) { return dEdgePoint(f, o, 1u, j); }
  if (j == K) { return dEdgePoint(f, o, 2u, K - i); }
  if (i == 0u) { return dEdgePoint(f, o, 3u, K - j); }
  var p: DPoint;
  p.slot = block + (i - 1u) + (j - 1u) * (K - 1u);
  p.write = true;
  return p;
}

fn dSubPoint(f: u32, o: u32, n: u32, block: u32, c: u32, i: u32, j: u32) -> DPoint {
  let K = disp.segments;
  let M = K / 2u;
  var p: DPoint;
  if (i == M && j == M) {
    p.slot = block;
    p.write = c == 0u;
    return p;
  }
  if (i == 0u && j == 0u) { return dCornerPoint(f, o, c); }
  if (j == 0u) { return dEdgePoint(f, o, c, i); }
  let prev = (c + n - 1u) % n;
  if (i == 0u) {
    p = dEdgePoint(f, o, prev, K - j);
    p.write = p.write && j < M;
    return p;
  }
  if (i == M) {
    p.slot = block + 1u + c * (M - 1u) + (j - 1u);
    p.write = true;
    return p;
  }
  if (j == M) {
    p.slot = block + 1u + prev * (M - 1u) + (i - 1u);
    p.write = false;
    return p;
  }
  p.slot = block + 1u + n * (M - 1u) + c * (M - 1u) * (M - 1u) + (i - 1u) + (j - 1u) * (M - 1u);
  p.write = true;
  return p;
}

fn putSample(slot: u32, ptex: u32, u: f32, v: f32) {
  if (slot >= disp.numVertices) { return; }
  samples[slot] = vec4u(ptex, bitcast<u32>(u), bitcast<u32>(v), 0u);
}

@compute @workgroup_size(FACE_THREADS)
fn sampleFaces(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let f = wid.x + wid.y * groups.x;
  if (f >= plan[H_NUM_FACES]) { return; }
  if (faceWord(f, 3u) == 0u) { return; }
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let K = disp.segments;
  let block = dFaceSection() + faceCounts[f].x;
  if (n == 4u) {
    let side = K + 1u;
    for (var idx = lid; idx < side * side; idx += FACE_THREADS) {
      let i = idx % side;
      let j = idx / side;
      let p = dQuadPoint(f, o, block, i, j);
      if (p.write) { putSample(p.slot, p0, f32(i) / f32(K), f32(j) / f32(K)); }
    }
    return;
  }
  let M = K / 2u;
  let side = M + 1u;
  for (var idx = lid; idx < n * side * side; idx += FACE_THREADS) {
    let c = idx / (side * side);
    let r = idx % (side * side);
    let i = r % side;
    let j = r / side;
    let p = dSubPoint(f, o, n, block, c, i, j);
    if (p.write) { putSample(p.slot, p0 + c, f32(i) / f32(M), f32(j) / f32(M)); }
  }
}

// --- displacement ---

// The displacement vector at a limit sample with map values m and frame coefficients ab
// (T ∝ ab.x·∂P/∂u + ab.y·∂P/∂v, displace-uv.wgsl).
fn displacement(s: Sample, m: vec3f, ab: vec2f) -> vec3f {
  let n = s.normal;
  if (disp.vector == 0u) {
    return disp.scale * (m.x - disp.mid) * n;
  }
  var t = ab.x * s.du + ab.y * s.dv;
  t = t - dot(t, n) * n;
  let len = length(t);
  t = select(t, t / len, len > 0.0);
  let b = cross(n, t);
  return disp.scale * (m.x * t + m.y * b + m.z * n);
}

fn mappedAt(i: u32, k: u32) -> vec3f {
  let o = MAPPED_STRIDE * i + 5u * k;
  return vec3f(mapped[o], mapped[o + 1u], mapped[o + 2u]);
}

fn frameAt(i: u32, k: u32) -> vec2f {
  let o = MAPPED_STRIDE * i + 5u * k;
  return vec2f(mapped[o + 3u], mapped[o + 4u]);
}

// P(b) − P(a) along one parameter through the centre c (a ≤ c ≤ b): the trapezoid rule over
// the analytic derivatives (da, dc, db), or the direct difference at a ptex corner.
fn smoothDelta(pa: Sample, pc: Sample, pb: Sample, da: vec3f, dc: vec3f, db: vec3f, ta: f32, tc: f32, tb: f32, corner: bool) -> vec3f {
  if (corner) { return pb.position - pa.position; }
  return 0.5 * (tc - ta) * (da + dc) + 0.5 * (tb - tc) * (dc + db);
}

// The displaced surface at sample i: position, normal from the differences, and the smooth limit point.
struct Displaced {
  ok: bool,
  position: vec3f,
  normal: vec3f,
  base: vec3f,
};

fn displacedAt(i: u32) -> Displaced {
  var out: Displaced;
  let st = stencilAt(samples[i]);
  let ss = stencilSamples(st);
  out.ok = ss.c.ok;
  if (!ss.c.ok) { return out; }
  let dc = displacement(ss.c, mappedAt(i, 0u), frameAt(i, 0u));
  let du0 = displacement(ss.u0, mappedAt(i, 1u), frameAt(i, 1u));
  let du1 = displacement(ss.u1, mappedAt(i, 2u), frameAt(i, 2u));
  let dv0 = displacement(ss.v0, mappedAt(i, 3u), frameAt(i, 3u));
  let dv1 = displacement(ss.v1, mappedAt(i, 4u), frameAt(i, 4u));
  let pu = (smoothDelta(ss.u0, ss.c, ss.u1, ss.u0.du, ss.c.du, ss.u1.du, st.u0, st.u, st.u1, st.corner) + (du1 - du0)) / (st.u1 - st.u0);
  let pv = (smoothDelta(ss.v0, ss.c, ss.v1, ss.v0.dv, ss.c.dv, ss.v1.dv, st.v0, st.v, st.v1, st.corner) + (dv1 - dv0)) / (st.v1 - st.v0);
  let nrm = cross(pu, pv);
  let len = length(nrm);
  out.position = ss.c.position + dc;
  out.normal = select(vec3f(0.0), nrm / len, len > 0.0);
  out.base = ss.c.position;
  return out;
}

@compute @workgroup_size(64)
fn displaceVertices(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  if (i >= disp.numVertices) { return; }
  let d = displacedAt(i);
  if (!d.ok) { return; }
  let p = d.position;
  let nn = d.normal;
  vertices[6u * i] = p.x;
  vertices[6u * i + 1u] = p.y;
  vertices[6u * i + 2u] = p.z;
  vertices[6u * i + 3u] = nn.x;
  vertices[6u * i + 4u] = nn.y;
  vertices[6u * i + 5u] = nn.z;
}

@compute @workgroup_size(64)
fn displaceSamples(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  if (i >= disp.numVertices) { return; }
  let d = displacedAt(i);
  if (!d.ok) {
    // A hole's ptex face or an unused edge: never read (edgeFactors and faceFactors skip them).
    surface[3u * i] = vec4f(0.0);
    surface[3u * i + 1u] = vec4f(0.0);
    surface[3u * i + 2u] = vec4f(0.0);
    return;
  }
  surface[3u * i] = vec4f(d.position, 1.0);
  surface[3u * i + 1u] = vec4f(d.normal, 0.0);
  surface[3u * i + 2u] = vec4f(d.base, 1.0);
}

@compute @workgroup_size(1)
fn prepareAdaptive() {
  let n = select(drawArgs[4], 0u, drawArgs[6] != 0u);
  let groups = (n + 63u) / 64u;
  let x = min(groups, 65535u);
  dispatch[0] = x;
  dispatch[1] = select(0u, (groups + x - 1u) / max(x, 1u), x > 0u);
  dispatch[2] = 1u;
  dispatch[3] = n;
}

@compute @workgroup_size(64)
fn gatherSamples(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  if (i >= disp.numVertices) { return; }
  samples[i] = vec4u(u32(vertices[6u * i]), bitcast<u32>(vertices[6u * i + 1u]), bitcast<u32>(vertices[6u * i + 2u]), 0u);
}
