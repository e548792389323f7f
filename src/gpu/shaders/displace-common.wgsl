// Shared by displace.wgsl and displace-uv.wgsl (both include it): the displacement uniform's
// binding and a vertex's difference stencil.

// #include "evaluate.wgsl"

// struct Disp: src/gpu/layout.ts (DISP_UNIFORM).

// A vertex's difference stencil (DisplacedEvaluator): its (ptex, u, v) from `sampleFaces` and
// the neighbours (u ± h, v), (u, v ± h) clamped to the face, h the step (a larger one at ptex
// corners, where float32 loses digits at extraordinary vertices).
struct Stencil {
  ptex: u32,
  u: f32,
  v: f32,
  u0: f32,
  u1: f32,
  v0: f32,
  v1: f32,
  corner: bool,
};

fn stencilAt(q: vec4u) -> Stencil {
  var st: Stencil;
  st.ptex = q.x;
  st.u = bitcast<f32>(q.y);
  st.v = bitcast<f32>(q.z);
  st.corner = (st.u == 0.0 || st.u == 1.0) && (st.v == 0.0 || st.v == 1.0);
  let h = select(disp.step, disp.cornerStep, st.corner);
  st.u0 = max(0.0, st.u - h);
  st.u1 = min(1.0, st.u + h);
  st.v0 = max(0.0, st.v - h);
  st.v1 = min(1.0, st.v + h);
  return st;
}

// The five limit samples of a stencil, from the plan `evaluatePtex` is bound to.
struct StencilSamples {
  c: Sample,
  u0: Sample,
  u1: Sample,
  v0: Sample,
  v1: Sample,
};

fn stencilSamples(st: Stencil) -> StencilSamples {
  var ss: StencilSamples;
  ss.c = evaluatePtex(st.ptex, st.u, st.v);
  ss.u0 = evaluatePtex(st.ptex, st.u0, st.v);
  ss.u1 = evaluatePtex(st.ptex, st.u1, st.v);
  ss.v0 = evaluatePtex(st.ptex, st.u, st.v0);
  ss.v1 = evaluatePtex(st.ptex, st.u, st.v1);
  return ss;
}
