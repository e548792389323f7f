// GPU displacement, position side (src/gpu/displacement.ts; CPU reference: DisplacedEvaluator
// in src/eval/displacement.ts). Includes evaluate.wgsl (bound to the positions' plan),
// tess-common.wgsl, face-points.wgsl. Two entry points around displace-uv.wgsl's `sampleMap`:
//
// 1. `sampleFaces` (one workgroup per face): the (ptex, u, v) at which the uniform
//    tessellation evaluates each output vertex — the same loop as tessellate.wgsl's writeFaces
//    (visitFacePoints below; layout contract: header of src/tess/uniform.ts), so on
//    UV seams the owner face's sample (and so its UV) decides, as on the CPU.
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

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"
// #include "face-points.wgsl"
// #include "displace-common.wgsl"
// struct Disp and the difference stencil: displace-common.wgsl.

@group(0) @binding(0) var<uniform> disp: Disp;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read> faceCounts: array<vec2u>;   // the tessellation's scanned offsets
@group(0) @binding(4) var<storage, read_write> vertices: array<f32>; // the tessellation's output: position, normal
@group(0) @binding(5) var<storage, read_write> samples: array<vec4u>; // per vertex: ptex, u, v (f32 bits)
@group(0) @binding(6) var<storage, read> mapped: array<f32>;         // per vertex: MAPPED_STRIDE (displace-uv.wgsl)
@group(0) @binding(7) var<storage, read_write> surface: array<vec4f>; // per factor sample: displaced position, normal, smooth point
@group(0) @binding(8) var<storage, read> drawArgs: array<u32>;       // the adaptive pass's: 4 draw words, vertices, triangles, overflow
@group(0) @binding(9) var<storage, read_write> dispatch: array<u32>; // indirect grid (x, y, z), then the vertex count


// visitFacePoints calls it for every point a face evaluates.
fn facePoint(slot: u32, ptex: u32, u: f32, v: f32) {
  if (slot >= disp.numVertices) { return; }
  samples[slot] = vec4u(ptex, bitcast<u32>(u), bitcast<u32>(v), 0u);
}

// Thread `lid` of FACE_THREADS's share of face f's output points at K (its vertex block at
// `block`): each ptex sub-face (the quad itself, or sub-face c of a triangle or n-gon) is an S×S
// grid (S = K, or M = K/2); its interior points are a contiguous run of slots this face writes,
// in order, with no topology lookups; only the 4S points on the grid's boundary go through
// ringSlot (corner and edge ownership). Calls `facePoint(slot, ptex, u, v)` for every point the
// face evaluates — facePoint records the sample.
fn visitFacePoints(f: u32, lid: u32, K: u32, block: u32) {
  let o = faceWord(f, 0u);
  let n = faceWord(f, 1u);
  let p0 = faceWord(f, 2u);
  let quad = n == 4u;
  let S = select(K / 2u, K, quad);
  let subs = select(n, 1u, quad);
  let inner = S - 1u;
  // Slots of sub-face c's interior (i, j) ∈ [1, S−1]² start at interiorBase + c·(S−1)².
  let interiorBase = select(block + 1u + n * inner, block, quad);
  let fsf = f32(S);
  // Interior points.
  let nInner = inner * inner;
  for (var idx = lid; idx < subs * nInner; idx += FACE_THREADS) {
    let c = idx / nInner;
    let r = idx - c * nInner;
    let i = r % inner + 1u;
    let j = r / inner + 1u;
    facePoint(interiorBase + idx, p0 + c, f32(i) / fsf, f32(j) / fsf);
  }
  // Boundary points (cage corners, edge samples, spokes and the centre): written by their owner.
  for (var idx = lid; idx < subs * 4u * S; idx += FACE_THREADS) {
    let c = idx / (4u * S);
    let r = idx - c * 4u * S;
    let side = r / S;
    let t = r % S;
    let p = ringSlot(f, o, n, block, c, side, t, K);
    let q = sidePoint(side, t, S);
    if (p.write) { facePoint(p.slot, p0 + c, f32(q.x) / fsf, f32(q.y) / fsf); }
  }
}

@compute @workgroup_size(FACE_THREADS)
fn sampleFaces(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let f = wid.x + wid.y * groups.x;
  if (f >= plan[H_NUM_FACES]) { return; }
  if (faceWord(f, 3u) == 0u) { return; }
  let K = disp.segments;
  visitFacePoints(f, lid, K, faceSection(K) + faceCounts[f].x);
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
