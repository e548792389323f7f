// Limit evaluation at (ptex, u, v): a line-by-line mirror of DescentEvaluator.evaluate and
// its helpers (src/eval/descentEval.ts) and of curveWeights (src/eval/bspline.ts). Included
// by shaders that bind `plan` (array<u32>: the header below, then the sections it points at)
// and the points (`pointAt(i)`, src/gpu/points.ts: the cage, then the plan's points, the derived
// points and the ring points, vec4f each, in one storage binding or several).

// The plan table's header words (H_*), the cell kinds and the ring record (CELL_*, RING_*):
// src/gpu/layout.ts.
// #include "layout.wgsl"
const TANGENT_SIN = 1e-3;        // tangents closer to parallel than this sine give no corner normal (descentEval.ts TANGENT_SIN)
const TANGENT_RATIO = 1e-2;      // nor does a tangent shorter than this times the other (TANGENT_RATIO)

struct Sample {
  position: vec3f,
  du: vec3f,
  dv: vec3f,
  normal: vec3f,
  ok: bool,
  vanishing: bool, // on a corner without a normal of its own (gregorySample): evaluatePtex looks inside
};

fn planI32(i: u32) -> i32 {
  return bitcast<i32>(plan[i]);
}

// Plan point p (ids as in the plan and descent: the cage comes first in the buffer).
fn point(p: i32) -> vec3f {
  return pointAt(u32(p) + plan[H_NUM_BASE]).xyz;
}

fn cellWord(c: i32, k: u32) -> i32 {
  return planI32(plan[H_CELLS] + u32(c) + k);
}

fn decrementSharpness(s: f32) -> f32 {
  if (s <= 0.0) { return 0.0; }
  if (s >= 10.0) { return 10.0; }
  if (s > 1.0) { return s - 1.0; }
  return 0.0;
}

struct Curve {
  w: vec4f,
  dw: vec4f,
};

// Weights on P0..P3 of the segment P1–P2 at t with sharpness s1 at P1, s2 at P2 (bspline.ts).
fn curveWeights(t0: f32, s1: f32, s2: f32) -> Curve {
  // m: the current local control points as rows of weights on P0..P3 (starts as identity).
  var m = array<vec4f, 4>(vec4f(1.0, 0.0, 0.0, 0.0), vec4f(0.0, 1.0, 0.0, 0.0), vec4f(0.0, 0.0, 1.0, 0.0), vec4f(0.0, 0.0, 0.0, 1.0));
  var t = t0;
  var scale = 1.0;
  var a = s1;
  var b = s2;
  for (var step = 0; step < 32; step++) {
    if (a >= 10.0) { m[0] = 2.0 * m[1] - m[2]; } // phantom Q0 = 2 Q1 − Q2
    if (b >= 10.0) { m[3] = 2.0 * m[2] - m[1]; } // phantom Q3 = 2 Q2 − Q1
    let aDone = a <= 0.0 || a >= 10.0;
    let bDone = b <= 0.0 || b >= 10.0;
    if (aDone && bDone) { break; }
    let wa = min(a, 1.0);
    let wb = min(b, 1.0);
    let q0 = m[0];
    let q1 = m[1];
    let q2 = m[2];
    let q3 = m[3];
    let e01 = 0.5 * (q0 + q1);
    let e12 = 0.5 * (q1 + q2);
    let e23 = 0.5 * (q2 + q3);
    let v1 = wa * q1 + (1.0 - wa) * ((q0 + 6.0 * q1 + q2) / 8.0);
    let v2 = wb * q2 + (1.0 - wb) * ((q1 + 6.0 * q2 + q3) / 8.0);
    if (t < 0.5) {
      m = array<vec4f, 4>(e01, v1, e12, v2);
      t = 2.0 * t;
      a = decrementSharpness(a);
      b = 0.0;
    } else {
      m = array<vec4f, 4>(v1, e12, v2, e23);
      t = 2.0 * t - 1.0;
      a = 0.0;
      b = decrementSharpness(b);
    }
    scale *= 2.0;
  }
  let bw = bsplineWeights(t);
  var out: Curve;
  out.w = bw.w.x * m[0] + bw.w.y * m[1] + bw.w.z * m[2] + bw.w.w * m[3];
  out.dw = scale * (bw.dw.x * m[0] + bw.dw.y * m[1] + bw.dw.z * m[2] + bw.dw.w * m[3]);
  return out;
}

// Uniform cubic B-spline weights and derivatives at t (bspline.ts bsplineWeights): the curve
// of a segment with no sharpness at either end.
fn bsplineWeights(t: f32) -> Curve {
  let s = 1.0 - t;
  let t2 = t * t;
  var out: Curve;
  out.w = vec4f(s * s * s / 6.0, (3.0 * t2 * t - 6.0 * t2 + 4.0) / 6.0, (-3.0 * t2 * t + 3.0 * t2 + 3.0 * t + 1.0) / 6.0, t2 * t / 6.0);
  out.dw = vec4f(-s * s / 2.0, (3.0 * t2 - 4.0 * t) / 2.0, (-3.0 * t2 + 2.0 * t + 1.0) / 2.0, t2 / 2.0);
  return out;
}

// The 4×4 grid of point ids patchSum sums over (DescentEvaluator.grid): one per invocation at
// module scope, not an argument — an array argument is copied (10–24 % of the tessellation
// pass on SwiftShader).
var<private> patchGrid: array<i32, 16>;

// Σ over patchGrid (−1: beyond an infinitely sharp line, weight zero), row by row, each row's 4
// terms written out: constant indices into patchGrid and the weights (an emulator gathers every
// dynamically indexed element lane by lane; the same sums in the same order as a double loop).
fn patchSum(cu: Curve, cv: Curve, scale: f32) -> Sample {
  var out: Sample;
  out.position = vec3f(0.0);
  out.du = vec3f(0.0);
  out.dv = vec3f(0.0);
  patchRow(&out, 0u, cu, cv.w.x, cv.dw.x);
  patchRow(&out, 4u, cu, cv.w.y, cv.dw.y);
  patchRow(&out, 8u, cu, cv.w.z, cv.dw.z);
  patchRow(&out, 12u, cu, cv.w.w, cv.dw.w);
  out.du *= scale;
  out.dv *= scale;
  return out;
}

// Row j of patchSum (grid points k .. k + 3, k = 4j) with that row's weight wv and derivative dwv.
fn patchRow(out: ptr<function, Sample>, k: u32, cu: Curve, wv: f32, dwv: f32) {
  patchTerm(out, patchGrid[k], cu.w.x, cu.dw.x, wv, dwv);
  patchTerm(out, patchGrid[k + 1u], cu.w.y, cu.dw.y, wv, dwv);
  patchTerm(out, patchGrid[k + 2u], cu.w.z, cu.dw.z, wv, dwv);
  patchTerm(out, patchGrid[k + 3u], cu.w.w, cu.dw.w, wv, dwv);
}

// One term of patchSum: grid point id g (−1: none) with weights wu, dwu along u and wv, dwv along v.
fn patchTerm(out: ptr<function, Sample>, g: i32, wu: f32, dwu: f32, wv: f32, dwv: f32) {
  if (g < 0) { return; }
  let p = point(g);
  (*out).position += (wv * wu) * p;
  (*out).du += (wv * dwu) * p;
  (*out).dv += (dwv * wu) * p;
}

// ---- Lines of a stored patch (DescentEvaluator.patchLineReduce / patchLineSample): patchSum
// in tensor form for samples on one line of the patch, a row (v fixed) or a column (u fixed).
// Reduced once across the line, the 4×4 points become 4 points of the curve along it and 4 of its
// cross derivative; each sample on the line is then a 4-term sum (12 multiply-adds and no loads
// instead of 16 point loads and 48). ----

// The reduced line (patchLineReduce): its 4 + 4 points as matrix columns.
var<private> lineCurve: mat4x3f;
var<private> lineCurveAcross: mat4x3f;
var<private> lineColumn: bool;

// The word of stored patch `pid`'s first line sharpness [u = 0, u = 1, v = 0, v = 1]: patches
// share their distinct fours (Plan.patchSharpnessRows), so one offset per patch finds them.
fn patchSharpAt(pid: i32) -> u32 {
  return plan[H_PATCH_SHARP] + plan[plan[H_PATCH_SHARP_AT] + u32(pid)];
}

// Grid point of a stored patch (an id of −1, beyond an infinitely sharp line, weighs zero).
fn patchPoint(word: u32) -> vec3f {
  let g = planI32(word);
  return select(vec3f(0.0), point(max(g, 0)), g >= 0);
}

// Reduce stored patch `pid` across a line: the row v = x (column: false), lineCurve's column i
// = Σ_j w_j(x) P(i, j); or the column u = x (true), lineCurve's column j = Σ_i w_i(x) P(i, j).
fn patchLineReduce(pid: i32, x: f32, column: bool) {
  let sh = patchSharpAt(pid) + select(2u, 0u, column);
  let cw = curveWeights(x, bitcast<f32>(plan[sh]), bitcast<f32>(plan[sh + 1u]));
  let base = plan[H_PATCH_POINTS] + 16u * u32(pid);
  // Grid word of (along a, across b): a row's P(a, b) is at 4b + a, a column's P(b, a) at 4a + b.
  let da = select(1u, 4u, column);
  let db = select(4u, 1u, column);
  var q = mat4x3f();
  var dq = mat4x3f();
  for (var b = 0u; b < 4u; b++) {
    let w = base + db * b;
    let pts = mat4x3f(patchPoint(w), patchPoint(w + da), patchPoint(w + 2u * da), patchPoint(w + 3u * da));
    q += pts * cw.w[b];
    dq += pts * cw.dw[b];
  }
  lineCurve = q;
  lineCurveAcross = dq;
  lineColumn = column;
}

// The sample at y along the reduced line of patch `pid` (patchSum's result, summed in another
// order), its derivatives times `scale` (∂/∂(s, t) to ∂/∂(u, v), as evaluatePtex's scale).
fn patchLineSample(pid: i32, y: f32, scale: f32) -> Sample {
  let sh = patchSharpAt(pid) + select(0u, 2u, lineColumn);
  return patchLineSampleWith(curveWeights(y, bitcast<f32>(plan[sh]), bitcast<f32>(plan[sh + 1u])), scale);
}

// Whether the reduced line of patch `pid` has no sharpness at either end of its samples'
// direction: its samples' weights are then bsplineWeights (curveWeights returns them as they are).
fn patchLineSmooth(pid: i32) -> bool {
  let sh = patchSharpAt(pid) + select(0u, 2u, lineColumn);
  return bitcast<f32>(plan[sh]) <= 0.0 && bitcast<f32>(plan[sh + 1u]) <= 0.0;
}

// patchLineSample from the samples' weights along the line.
fn patchLineSampleWith(cw: Curve, scale: f32) -> Sample {
  let along = lineCurve * cw.dw;
  let across = lineCurveAcross * cw.w;
  var out: Sample;
  out.position = lineCurve * cw.w;
  out.du = scale * select(along, across, lineColumn);
  out.dv = scale * select(across, along, lineColumn);
  out.ok = true;
  return withNormal(out);
}

// The stored patch that is region (x, y) of ptex face `ptex` at its depth (its root cell a
// patch), or −1 (DescentEvaluator.regionPatch).
fn regionPatch(ptex: u32, x: u32, y: u32) -> i32 {
  let n = 1u << plan[plan[H_PTEX] + 2u * ptex];
  let c = planI32(plan[H_REGION_CELL] + plan[plan[H_PTEX] + 2u * ptex + 1u] + y * n + x);
  if (c < 0 || cellWord(c, 0u) != CELL_PATCH) { return -1; }
  return cellWord(c, 1u);
}

// Stored patch `pid` at (s, t) of the region it is the root cell of, derivatives times `scale`:
// evaluateCells's patch form on its first level, the same operations in the same order, for
// a writer that knows its sample's region is that patch (adaptive.wgsl writeAdaptivePatchPoints)
// and so runs none of the other forms.
fn storedPatchSample(pid: i32, s: f32, t: f32, scale: f32) -> Sample {
  let sh = patchSharpAt(pid);
  let cu = curveWeights(s, bitcast<f32>(plan[sh]), bitcast<f32>(plan[sh + 1u]));
  let cv = curveWeights(t, bitcast<f32>(plan[sh + 2u]), bitcast<f32>(plan[sh + 3u]));
  let base = plan[H_PATCH_POINTS] + 16u * u32(pid);
  for (var i = 0u; i < 16u; i++) { patchGrid[i] = planI32(base + i); }
  var out = withNormal(patchSum(cu, cv, scale));
  out.ok = true;
  return out;
}

// normalFromDerivatives: du × dv normalised, zero where it vanishes.
fn withNormal(s: Sample) -> Sample {
  var out = s;
  let m = cross(s.du, s.dv);
  let len = length(m);
  out.normal = select(vec3f(0.0), m / len, len > 0.0);
  return out;
}

// Unit cross product of two tangents; zero where one is shorter than TANGENT_RATIO times the
// other or they are parallel to within TANGENT_SIN (descentEval.ts unitCross).
fn unitCross(a: vec3f, b: vec3f) -> vec3f {
  let m = cross(a, b);
  let len = length(m);
  let la = length(a);
  let lb = length(b);
  return select(vec3f(0.0), m / len, len > TANGENT_SIN * la * lb && min(la, lb) > TANGENT_RATIO * max(la, lb));
}

// The unit normal of the one-sided tangent points tn, tp (toward the next and the previous
// corner; tn < 0: none, zero) (DescentEvaluator.tangentNormal).
fn tangentNormal(tn: i32, tp: i32) -> vec3f {
  if (tn < 0) { return vec3f(0.0); }
  return unitCross(point(tn), point(tp));
}

// The unit normals at the four corners of the sample's cell (zero: none), for blendNormals:
// at module scope, not an argument (an array argument is copied).
var<private> cornerNormals: array<vec3f, 4>;

// The normal: the normalised blend Σ w_k cornerNormals[k], du and dv projected onto its tangent
// plane; where the blend vanishes, Σ cornerNormals[k]; where that does too, du × dv
// (descentEval.ts blendNormals).
fn blendNormals(s: Sample, w: vec4f) -> Sample {
  var m = w.x * cornerNormals[0] + w.y * cornerNormals[1] + w.z * cornerNormals[2] + w.w * cornerNormals[3];
  var len = length(m);
  if (!(len > 0.0)) {
    // On a corner without a normal: the mean of the other corners' (its chords are near parallel).
    m = cornerNormals[0] + cornerNormals[1] + cornerNormals[2] + cornerNormals[3];
    len = length(m);
  }
  if (!(len > 0.0)) { return withNormal(s); }
  let n = m / len;
  var out = s;
  out.du = s.du - dot(s.du, n) * n;
  out.dv = s.dv - dot(s.dv, n) * n;
  out.normal = n;
  return out;
}

// Cubic Bézier weights and their derivatives at x (eval/gregory.ts bezier).
fn bezierWeights(x: f32) -> Curve {
  let y = 1.0 - x;
  var c: Curve;
  c.w = vec4f(y * y * y, 3.0 * x * y * y, 3.0 * x * x * y, x * x * x);
  c.dw = vec4f(-3.0 * y * y, 3.0 * y * y - 6.0 * x * y, 6.0 * x * y - 3.0 * x * x, 3.0 * x * x);
  return c;
}

// Position, ∂s, ∂t of an innermost cell's Gregory patch (OpenSubdiv's end cap; eval/gregory.ts
// gregorySum): 20 points from point id `first`, 5 per patch corner m (P, Ep, Em, Fp, Fm), corner
// m at the cell's corner (m + k0) & 3. The face-point pairs blend rationally (Fp·s/(s + t) at
// corner 0 and so on around); du, dv are the derivatives of the Bézier patch with those blends.
fn gregorySum(first: i32, k0: u32, s: f32, t: f32) -> Sample {
  let bu = bezierWeights(s);
  let bv = bezierWeights(t);
  let sc = 1.0 - s;
  let tc = 1.0 - t;
  let d = vec4f(s + t, sc + t, sc + tc, s + tc);
  // A quotient, not a product with the reciprocal (which overflows beside a corner); 0 on it.
  let gp = select(vec4f(s, t, sc, tc) / d, vec4f(0.0), d <= vec4f(0.0));
  // Bézier column and row of point 5q + r (EvalBasisGregory's layout).
  var cols = array<u32, 20>(0u, 1u, 0u, 1u, 1u, 3u, 3u, 2u, 2u, 2u, 3u, 2u, 3u, 2u, 2u, 0u, 0u, 1u, 1u, 1u);
  var rows = array<u32, 20>(0u, 0u, 1u, 1u, 1u, 0u, 1u, 0u, 1u, 1u, 3u, 3u, 2u, 2u, 2u, 3u, 2u, 3u, 2u, 2u);
  var out: Sample;
  out.position = vec3f(0.0);
  out.du = vec3f(0.0);
  out.dv = vec3f(0.0);
  for (var i = 0u; i < 20u; i++) {
    let q = i / 5u;
    let r = i % 5u;
    var g = 1.0;
    if (r == 3u) { g = gp[q]; }
    if (r == 4u) { g = 1.0 - gp[q]; }
    let p = point(first + i32(5u * ((q + 4u - k0) & 3u) + r));
    let col = cols[i];
    let row = rows[i];
    out.position += (g * bu.w[col] * bv.w[row]) * p;
    out.du += (g * bu.dw[col] * bv.w[row]) * p;
    out.dv += (g * bu.w[col] * bv.dw[row]) * p;
  }
  return out;
}

// The Gregory patch at (s, t) (eval/gregory.ts evaluateGregory): position, du, dv times
// `scale`, normal du × dv; `vanishing` set exactly on a cell corner whose tangents vanish (bit q
// of `vanishing`: an interior valence-2 vertex, a smooth boundary corner with one face), whose
// normal evaluatePtex then takes from inside the face.
fn gregorySample(first: i32, k0: u32, s: f32, t: f32, scale: f32, vanishing: u32) -> Sample {
  var out = gregorySum(first, k0, s, t);
  out.du *= scale;
  out.dv *= scale;
  out = withNormal(out);
  let q = cornerAt(s, t);
  out.vanishing = q >= 0 && ((vanishing >> u32(q)) & 1u) != 0u;
  return out;
}

// The cell corner (s, t) is exactly on (0 at (0, 0), counter-clockwise), or −1 (eval/gregory.ts cornerAt).
fn cornerAt(s: f32, t: f32) -> i32 {
  if (!((s == 0.0 || s == 1.0) && (t == 0.0 || t == 1.0))) { return -1; }
  return select(select(1, 2, t != 0.0), select(0, 3, t != 0.0), s == 0.0);
}

// Innermost cell without a Gregory patch: the position bilinear between the limit points of
// its four corners, the normal the blend of their unit normals (cornerNormals).
fn innerSample(p0: vec3f, p1: vec3f, p2: vec3f, p3: vec3f, s: f32, t: f32, scale: f32) -> Sample {
  var out: Sample;
  out.position = (1.0 - s) * (1.0 - t) * p0 + s * (1.0 - t) * p1 + s * t * p2 + (1.0 - s) * t * p3;
  out.du = scale * ((1.0 - t) * (p1 - p0) + t * (p2 - p3));
  out.dv = scale * ((1.0 - s) * (p3 - p0) + s * (p2 - p1));
  return blendNormals(out, vec4f((1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t));
}

// A sample on corner k of a cell: limit point lk; the normal n0 (the corner's unit one-sided
// limit normal), du, dv the chords to the neighbouring corners' limit points ln (next) and lp
// (previous) projected onto its tangent plane; where n0 is zero, du × dv.
fn cornerSample(lk: vec3f, ln: vec3f, lp: vec3f, k: u32, n0: vec3f, scale: f32) -> Sample {
  let a = ln - lk;
  let b = lp - lk;
  // Corner 0: next is +u, prev is +v; corner 1: next is +v, prev is −u; and so on around.
  var du = a;
  var dv = b;
  if (k == 1u) { du = -b; dv = a; }
  if (k == 2u) { du = -a; dv = -b; }
  if (k == 3u) { du = b; dv = -a; }
  var out: Sample;
  out.position = lk;
  out.du = scale * du;
  out.dv = scale * dv;
  cornerNormals = array<vec3f, 4>(n0, vec3f(0.0), vec3f(0.0), vec3f(0.0));
  return blendNormals(out, vec4f(1.0, 0.0, 0.0, 0.0));
}

// ---- Smooth irregular rings (plan/sectorRing.ts; DescentEvaluator.ringView and helpers). ----

fn ringWord(r: u32, k: u32) -> u32 {
  return plan[plan[H_RINGS] + RING_STRIDE * r + k];
}

// A ring as one sector's thread sees it (DescentEvaluator.ringView): valence, blocks, first
// point id, block size, first extra point, the sector and its neighbours.
struct RingView {
  n: u32,
  blocks: u32,
  first: u32,
  size: u32,
  extra: u32,
  i: u32,
  im: u32,
  ip: u32,
  ip2: u32,
};

fn ringView(r: u32, i: u32) -> RingView {
  var w: RingView;
  w.n = ringWord(r, 0u);
  w.blocks = ringWord(r, 2u);
  w.first = plan[H_RING_BASE] + ringWord(r, 4u);
  w.size = 12u * w.n + 1u;
  w.extra = w.first + w.blocks * w.size;
  w.i = i;
  w.im = select(i - 1u, w.n - 1u, i == 0u);
  w.ip = select(i + 1u, 0u, i + 1u == w.n);
  w.ip2 = select(w.ip + 1u, 0u, w.ip + 1u == w.n);
  return w;
}

// Slot of lattice point (a, b) of the view's sector in a block (sectorRing.ts ringSlotAround).
fn ringSlotAround(w: RingView, a: i32, b: i32) -> u32 {
  if (a == 0 && b == 0) { return 0u; }
  // (a, −1) is sector i − 1's (1, a).
  if (b < 0) { return 1u + 12u * w.im + 3u * u32(a); }
  // (−1, 0) is sector i + 1's (0, 1), which is sector i + 2's (1, 0); (a ≤ 0, b) is sector i + 1's (b, −a).
  if (a <= 0) { return select(1u + 12u * w.ip + 3u * u32(-a) + u32(b) - 1u, 1u + 12u * w.ip2, b == 0); }
  return 1u + 12u * w.i + 3u * u32(b) + u32(a) - 1u;
}

// Point id of lattice point (a, b) of the view's sector in block `block`.
fn ringAt(w: RingView, block: u32, a: i32, b: i32) -> i32 {
  return i32(w.first + block * w.size + ringSlotAround(w, a, b));
}

// Face corner k's position in its face's (u, v) frame; the corner of quadrant (qx, qy).
fn cornerX(k: u32) -> i32 { return select(0, 1, k == 1u || k == 2u); }
fn cornerY(k: u32) -> i32 { return select(0, 1, k >= 2u); }
fn quadrantCorner(qx: u32, qy: u32) -> u32 { return select(qx, 3u - qx, qy == 1u); }

// Point id of the unit limit normal of sector i's e_i (slot 0) or f_i (slot 1) at the last block (descent.ts ringSectorNormal).
fn ringSectorNormal(w: RingView, i: u32, slot: u32) -> i32 {
  return i32(w.extra + RING_SECTOR_LIMITS + 4u * w.n + 2u * i + slot);
}

// Point id of the first of sector i's innermost cell's 20 Gregory points (descent.ts ringSectorGregory).
fn ringSectorGregory(w: RingView, i: u32) -> i32 {
  return i32(w.extra + RING_SECTOR_LIMITS + 6u * w.n + 20u * i);
}

// Point id of the limit point at face corner k of a ring cell (EV at k0), at the first or the last block.
fn ringCornerLimit(w: RingView, k0: u32, k: u32, last: u32) -> i32 {
  let m = (k + 4u - k0) & 3u;
  if (m == 0u) { return i32(w.extra + last); }
  // e_i, f_i of this sector; e_{i+1} is sector i + 1's e.
  let sector = select(w.i, w.ip, m == 3u);
  return i32(w.extra + RING_SECTOR_LIMITS + 4u * sector + 2u * last + select(0u, 1u, m == 2u));
}

// The root cell of the region of ptex face `ptex` that (u, v) falls in (−1: no surface),
// (s, t) in that region and the scale from ∂/∂(s, t) to ∂/∂(u, v).
struct RegionPoint {
  cell: i32,
  s: f32,
  t: f32,
  scale: f32,
};

fn regionPoint(ptex: u32, u: f32, v: f32) -> RegionPoint {
  let depth = plan[plan[H_PTEX] + 2u * ptex];
  let n = 1u << depth;
  let nf = f32(n);
  let x = min(n - 1u, u32(floor(u * nf)));
  let y = min(n - 1u, u32(floor(v * nf)));
  var rp: RegionPoint;
  rp.s = u * nf - f32(x);
  rp.t = v * nf - f32(y);
  rp.cell = planI32(plan[H_REGION_CELL] + plan[plan[H_PTEX] + 2u * ptex + 1u] + y * n + x);
  rp.scale = nf;
  return rp;
}

// How evaluatePtex evaluates the sample once it has found its cell: every cell kind ends in
// one of three forms, each evaluated at one place (an emulator runs every branch a SIMD group
// diverges on, and a GPU a wave: one call site per form instead of one per cell kind).
const FORM_NONE = 0u;
const FORM_PATCH = 1u;   // 16 points: a stored patch (curve weights with its sharpness) or a ring block's regular patch
const FORM_INNER = 2u;   // bilinear between four limit points (an inner cell without a Gregory patch)
const FORM_CORNER = 3u;  // exactly on a cell corner: its limit point and the chords to its neighbours'
const FORM_GREGORY = 4u; // 20 points: the innermost cell's Gregory patch (OpenSubdiv's end cap)

// How far toward the ptex face's centre (a fraction of the way) the normal of a corner without
// one of its own is taken (eval/descentEval.ts VANISHING_STEP): 1/64 of the face from the corner,
// at a level whose float32 points resolve the tangents (a level-10 cell's do not, beside a
// vanishing derivative).
const VANISHING_STEP = 0.03125;

// The limit surface at ptex face `ptex`, (u, v) ∈ [0,1]² (DescentEvaluator.evaluate): the
// descent below, and on a corner whose tangents vanish (an interior valence-2 vertex, a smooth
// boundary corner with one face: OpenSubdiv's du × dv is zero there) the normal from a second
// pass VANISHING_STEP into the face. One call site in a loop: the descent is compiled once.
fn evaluatePtex(ptex: u32, u: f32, v: f32) -> Sample {
  var out: Sample;
  var at = vec2f(u, v);
  for (var attempt = 0u; attempt < 2u; attempt++) {
    let smp = evaluateCells(ptex, at.x, at.y);
    if (attempt == 0u) {
      out = smp;
    } else {
      out.normal = smp.normal;
    }
    if (!smp.vanishing) { break; }
    at = vec2f(u, v) + (vec2f(0.5) - vec2f(u, v)) * VANISHING_STEP;
  }
  out.vanishing = false;
  return out;
}

// The descent of evaluatePtex (DescentEvaluator.evaluateCells).
fn evaluateCells(ptex: u32, u: f32, v: f32) -> Sample {
  let rp = regionPoint(ptex, u, v);
  var s = rp.s;
  var t = rp.t;
  var c = rp.cell;
  var out: Sample;
  out.ok = false;
  if (c < 0) {
    return out;
  }
  var scale = rp.scale;
  var form = FORM_NONE;
  var pid = -1;            // FORM_PATCH: the stored patch, or −1: the ring block's patch around quadrant q
  var ids = vec4i(-1);     // FORM_INNER: the corners' limit points; FORM_CORNER: lk, ln, lp; FORM_GREGORY: its first point
  var k = 0u;              // FORM_CORNER: the corner; FORM_GREGORY: the cell corner of the patch's corner 0
  var nrm = vec3f(0.0);    // FORM_CORNER: the unit limit normal there (zero: none)
  var vanishing = 0u;      // FORM_GREGORY: the cell's corners whose tangents vanish (bits)
  // 1. Down the cell tree to a patch, an inner cell, a ring cell or an irregular corner.
  for (var level = 0; level < 32; level++) {
    let kind = cellWord(c, 0u);
    if (kind == CELL_PATCH) {
      form = FORM_PATCH;
      pid = cellWord(c, 1u);
      break;
    }
    if (kind == CELL_INNER && cellWord(c, 13u) >= 0) {
      form = FORM_GREGORY;
      ids.x = cellWord(c, 13u);
      vanishing = u32(cellWord(c, 1u));
      k = 0u; // stored in the cell's own corner order (a split above may have set k)
      break;
    }
    if (kind == CELL_INNER) {
      form = FORM_INNER;
      ids = vec4i(cellWord(c, 1u), cellWord(c, 2u), cellWord(c, 3u), cellWord(c, 4u));
      for (var q = 0u; q < 4u; q++) { cornerNormals[q] = tangentNormal(cellWord(c, 5u + 2u * q), cellWord(c, 6u + 2u * q)); }
      break;
    }
    if (kind == CELL_RING) {
      break;
    }
    // Split: a sample exactly on an irregular corner with an exact limit takes the short cut:
    // its normal from the exact one-sided limit tangents (cell words 10 + 2k, 11 + 2k).
    let mask = u32(cellWord(c, 5u));
    if (mask != 0u && (s == 0.0 || s == 1.0) && (t == 0.0 || t == 1.0)) {
      if (s == 0.0) { k = select(3u, 0u, t == 0.0); } else { k = select(2u, 1u, t == 0.0); }
      if (((mask >> k) & 1u) != 0u) {
        form = FORM_CORNER;
        ids = vec4i(cellWord(c, 6u + k), cellWord(c, 6u + ((k + 1u) & 3u)), cellWord(c, 6u + ((k + 3u) & 3u)), -1);
        nrm = tangentNormal(cellWord(c, 10u + 2u * k), cellWord(c, 11u + 2u * k));
        break;
      }
    }
    let qx = select(1u, 0u, s < 0.5);
    let qy = select(1u, 0u, t < 0.5);
    c = cellWord(c, 1u + qy * 2u + qx);
    s = 2.0 * s - f32(qx);
    t = 2.0 * t - f32(qy);
    scale *= 2.0;
  }
  // 2. A ring cell (DescentEvaluator's ring walk): halve toward the EV corner k0 until the
  // sample leaves it (a regular patch of the next block) or the finest block is reached
  // (its innermost cell's Gregory patch); exactly on the EV at the first block, the
  // corner sample with the ring's stored limit points and normal.
  var w: RingView;
  var block = 0u;
  var q = vec2u(0u);
  var k0 = 0u;
  if (form == FORM_NONE && cellWord(c, 0u) == CELL_RING) {
    w = ringView(u32(cellWord(c, 1u)), u32(cellWord(c, 2u)));
    k0 = u32(cellWord(c, 3u));
    // The walk itself decides only where it stops (an emulator runs a loop's whole body on every
    // pass of its slowest lane: the forms' ids are gathered once, after it).
    for (block = 0u; block < w.blocks; block++) {
      if (block == w.blocks - 1u) {
        form = FORM_GREGORY;
        break;
      }
      if (block == 0u && s == f32(cornerX(k0)) && t == f32(cornerY(k0))) {
        form = FORM_CORNER;
        break;
      }
      q = vec2u(select(1u, 0u, s < 0.5), select(1u, 0u, t < 0.5));
      s = 2.0 * s - f32(q.x);
      t = 2.0 * t - f32(q.y);
      scale *= 2.0;
      if (quadrantCorner(q.x, q.y) != k0) {
        form = FORM_PATCH;
        break;
      }
    }
    if (form == FORM_GREGORY) {
      ids.x = ringSectorGregory(w, w.i);
      k = k0;
    }
    if (form == FORM_CORNER) {
      k = k0;
      ids = vec4i(ringCornerLimit(w, k0, k0, 0u), ringCornerLimit(w, k0, (k0 + 1u) & 3u, 0u), ringCornerLimit(w, k0, (k0 + 3u) & 3u, 0u), -1);
      nrm = point(i32(w.extra) + RING_NORMAL_SLOT);
    }
  }
  // 3. Evaluate the form.
  if (form == FORM_PATCH) {
    var cu: Curve;
    var cv: Curve;
    if (pid >= 0) {
      let sh = patchSharpAt(pid);
      cu = curveWeights(s, bitcast<f32>(plan[sh]), bitcast<f32>(plan[sh + 1u]));
      cv = curveWeights(t, bitcast<f32>(plan[sh + 2u]), bitcast<f32>(plan[sh + 3u]));
      let base = plan[H_PATCH_POINTS] + 16u * u32(pid);
      for (var i = 0u; i < 16u; i++) { patchGrid[i] = planI32(base + i); }
    } else {
      // Block + 1's 4×4 grid around quadrant q of the cell, whose lattice (x, y) is [0, 2]² in
      // the face's frame, in sector coordinates: a toward corner k0 + 1, b toward corner k0 + 3.
      cu = bsplineWeights(s);
      cv = bsplineWeights(t);
      let ox = cornerX(k0);
      let oy = cornerY(k0);
      let ax = cornerX((k0 + 1u) & 3u) - ox;
      let ay = cornerY((k0 + 1u) & 3u) - oy;
      let bx = cornerX((k0 + 3u) & 3u) - ox;
      let by = cornerY((k0 + 3u) & 3u) - oy;
      for (var gj = 0; gj < 4; gj++) {
        for (var gi = 0; gi < 4; gi++) {
          let x = i32(q.x) - 1 + gi - 2 * ox;
          let y = i32(q.y) - 1 + gj - 2 * oy;
          patchGrid[4 * gj + gi] = ringAt(w, block + 1u, x * ax + y * ay, x * bx + y * by);
        }
      }
    }
    out = withNormal(patchSum(cu, cv, scale));
  } else if (form == FORM_GREGORY) {
    out = gregorySample(ids.x, k, s, t, scale, vanishing);
  } else if (form == FORM_INNER) {
    out = innerSample(point(ids.x), point(ids.y), point(ids.z), point(ids.w), s, t, scale);
  } else if (form == FORM_CORNER) {
    out = cornerSample(point(ids.x), point(ids.y), point(ids.z), k, nrm, scale);
  }
  out.ok = form != FORM_NONE;
  return out;
}
