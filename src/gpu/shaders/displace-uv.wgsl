// GPU displacement, UV side (src/gpu/displacement.ts): `sampleMap`, one thread per output
// vertex, evaluates the UV plan (evaluate.wgsl, bound to the UV cage's plan and
// points — its ptex faces are the mesh's) at the vertex's (ptex, u, v) from displace.wgsl's
// `sampleFaces` and at its four difference neighbours (u ± h, v), (u, v ± h), and writes per
// sample the map's value there (bilinear, texel centres, repeat wrapping, V = 0 the bottom row:
// sampleMap in src/eval/displacement.ts) and the coefficients (a, b) of the vector frame's
// tangent T ∝ a·∂P/∂u + b·∂P/∂v (∂P/∂U by the chain rule, oriented by the UV map's sign).
// The neighbours' UVs are the centre's plus the trapezoid rule over the UV derivatives, and the
// map is sampled relative to the centre's texel, so the small differences keep float32's
// precision.

// #include "evaluate.wgsl"
// #include "displace-common.wgsl"
// struct Disp and the difference stencil: displace-common.wgsl.

@group(0) @binding(0) var<uniform> disp: Disp;
@group(0) @binding(1) var<storage, read> plan: array<u32>;
// Binding 2: the points (src/gpu/points.ts declares them and pointAt).
@group(0) @binding(3) var<storage, read> samples: array<vec4u>;
@group(0) @binding(4) var<storage, read> dmap: array<f32>;
@group(0) @binding(5) var<storage, read_write> mapped: array<f32>;


fn wrapIndex(i: i32, m: i32) -> i32 {
  return ((i % m) + m) % m;
}

fn texel(x: i32, y: i32, c: u32) -> f32 {
  let W = i32(disp.width);
  let H = i32(disp.height);
  return dmap[(u32(wrapIndex(y, H)) * disp.width + u32(wrapIndex(x, W))) * disp.channels + c];
}

// The map at (U, V) + (dU, dV), the offset added in texel units after the centre's cell is found.
fn sampleAt(U: f32, V: f32, dU: f32, dV: f32) -> vec3f {
  let xc = U * f32(disp.width) - 0.5;
  let yc = (1.0 - V) * f32(disp.height) - 0.5;
  var x0 = i32(floor(xc));
  var y0 = i32(floor(yc));
  var fx = (xc - f32(x0)) + dU * f32(disp.width);
  var fy = (yc - f32(y0)) - dV * f32(disp.height);
  let sx = floor(fx);
  let sy = floor(fy);
  x0 += i32(sx);
  y0 += i32(sy);
  fx -= sx;
  fy -= sy;
  var out = vec3f(0.0);
  let n = select(1u, 3u, disp.vector != 0u);
  for (var c = 0u; c < n; c++) {
    let a = texel(x0, y0, c);
    let b = texel(x0 + 1, y0, c);
    let d = texel(x0, y0 + 1, c);
    let e = texel(x0 + 1, y0 + 1, c);
    out[c] = (1.0 - fy) * ((1.0 - fx) * a + fx * b) + fy * ((1.0 - fx) * d + fx * e);
  }
  return out;
}

fn putMapped(i: u32, k: u32, m: vec3f, s: Sample) {
  // ∂P/∂U ∝ P_u·V_v − P_v·V_u, negated where det(∂UV) < 0.
  let Uu = s.du.x;
  let Vu = s.du.y;
  let Uv = s.dv.x;
  let Vv = s.dv.y;
  let sgn = select(1.0, -1.0, Uu * Vv - Uv * Vu < 0.0);
  let o = MAPPED_STRIDE * i + 5u * k;
  mapped[o] = m.x;
  mapped[o + 1u] = m.y;
  mapped[o + 2u] = m.z;
  mapped[o + 3u] = sgn * Vv;
  mapped[o + 4u] = -sgn * Vu;
}

// UV(b) − UV(c): trapezoid over the derivatives, or the direct difference at a ptex corner.
fn uvDelta(sc: Sample, sb: Sample, dc: vec3f, db: vec3f, tc: f32, tb: f32, corner: bool) -> vec2f {
  if (corner) { return (sb.position - sc.position).xy; }
  return (0.5 * (tb - tc) * (dc + db)).xy;
}

@compute @workgroup_size(64)
fn sampleMap(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let i = id.x + id.y * groups.x * 64u;
  if (i >= disp.numVertices) { return; }
  let st = stencilAt(samples[i]);
  let ss = stencilSamples(st);
  let U = ss.c.position.x;
  let V = ss.c.position.y;
  putMapped(i, 0u, sampleAt(U, V, 0.0, 0.0), ss.c);
  var d = uvDelta(ss.c, ss.u0, ss.c.du, ss.u0.du, st.u, st.u0, st.corner);
  putMapped(i, 1u, sampleAt(U, V, d.x, d.y), ss.u0);
  d = uvDelta(ss.c, ss.u1, ss.c.du, ss.u1.du, st.u, st.u1, st.corner);
  putMapped(i, 2u, sampleAt(U, V, d.x, d.y), ss.u1);
  d = uvDelta(ss.c, ss.v0, ss.c.dv, ss.v0.dv, st.v, st.v0, st.corner);
  putMapped(i, 3u, sampleAt(U, V, d.x, d.y), ss.v0);
  d = uvDelta(ss.c, ss.v1, ss.c.dv, ss.v1.dv, st.v, st.v1, st.corner);
  putMapped(i, 4u, sampleAt(U, V, d.x, d.y), ss.v1);
}
