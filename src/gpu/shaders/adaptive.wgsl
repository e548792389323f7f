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
// normals. And writeAdaptive stores each vertex's (ptex, u, v) instead of evaluating it (the
// displacement pass evaluates and displaces it): (f32(ptex), u, v) in the position's place.

// #include "evaluate.wgsl"
// #include "tess-common.wgsl"
// struct Adaptive: src/gpu/layout.ts (ADAPTIVE_UNIFORM).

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
// Without a map (the leaf and bound entry points): the factor leaves and their results (src/gpu/factorLeaves.ts).
@group(0) @binding(10) var<storage, read_write> leafTable: array<u32>;

// FACE_GRID (samples per side of the grid a face's interior factor is estimated on) and
// ERROR_SAFETY (the sampled second differences are multiplied by it): tess/factorConstants.ts.

// Control words after the factors (C_SCALE: the budget scale, f32 bits; C_EDGE_TOTAL: the
// edge-section size): src/gpu/layout.ts ADAPTIVE_CONTROL.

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
