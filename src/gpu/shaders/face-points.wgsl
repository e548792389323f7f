// The uniform tessellation's layout on the GPU (mirror: tessLayout and tessellateUniform in
// src/tess/uniform.ts, whose header comment is the contract): where each output point's slot
// is and which face evaluates it ("who evaluates"), and the (i, j) of a grid boundary's points.
// Shared by tessellate.wgsl (writeFaces evaluates the points and writes the triangles) and
// displace.wgsl (sampleFaces records where each point is evaluated).

// #include "tess-common.wgsl"

// Where the uniform layout's sections start: cage vertices, then K − 1 samples per edge, then the faces' blocks.
fn edgeSection() -> u32 {
  return plan[H_NUM_USED_VERTICES];
}

fn faceSection(K: u32) -> u32 {
  return plan[H_NUM_USED_VERTICES] + plan[H_NUM_USED_EDGES] * (K - 1u);
}

struct Point {
  slot: u32,
  write: bool,   // this grid point is where the slot is evaluated (tessLayout's "who evaluates")
};

// Cage vertex at local corner k of face f (o = its first corner, n corners).
fn cornerPoint(f: u32, o: u32, n: u32, k: u32) -> Point {
  let v = plan[plan[H_FACE_VERTICES] + o + k];
  var p: Point;
  p.slot = u32(planI32(plan[H_VERTEX_SLOT] + v));
  // The owner face writes it, at its lowest local corner holding v.
  p.write = planI32(plan[H_VERTEX_OWNER] + v) == i32(f);
  for (var q = 0u; q < k; q++) {
    if (plan[plan[H_FACE_VERTICES] + o + q] == v) { p.write = false; }
  }
  return p;
}

// The point tk steps (0 < tk < K) along local edge k of face f, measured from corner k.
fn edgePoint(f: u32, o: u32, k: u32, tk: u32, K: u32) -> Point {
  let e = plan[plan[H_FACE_EDGES] + o + k];
  let corner = plan[plan[H_FACE_VERTICES] + o + k];
  let s = select(K - tk, tk, plan[plan[H_EDGE_VERTICES] + 2u * e] == corner);
  var p: Point;
  p.slot = edgeSection() + u32(planI32(plan[H_EDGE_RANK] + e)) * (K - 1u) + s - 1u;
  p.write = planI32(plan[H_EDGE_OWNER] + e) == i32(f);
  return p;
}

// ringSlot for a quad (side s is its local edge s, from corner s): no case of the other faces'
// to run (an emulator runs every branch; see tessellate.wgsl's writeFacePoints).
fn quadSlot(f: u32, o: u32, s: u32, t: u32, K: u32) -> Point {
  if (t == 0u) { return cornerPoint(f, o, 4u, s); }
  return edgePoint(f, o, s, t, K);
}

// Boundary point t (0 ≤ t < S) along side s (0..3, counter-clockwise from (0, 0): row j = 0,
// column i = S, row j = S, column i = 0) of sub-face c's grid: the slot and whether this face
// writes it (tessLayout's grid points and "who evaluates", src/tess/uniform.ts), with the side
// known first, so one lookup runs per point (an emulator runs every branch a SIMD group diverges
// on; a per-point chain of cases costs all of them).
fn ringSlot(f: u32, o: u32, n: u32, block: u32, c: u32, s: u32, t: u32, K: u32) -> Point {
  if (n == 4u) { return quadSlot(f, o, s, t, K); }
  let M = K / 2u;
  let prev = (c + n - 1u) % n;
  var p: Point;
  switch (s) {
    case 0u: { // (t, 0): corner c, then edge c from corner c
      if (t == 0u) { return cornerPoint(f, o, n, c); }
      return edgePoint(f, o, c, t, K);
    }
    case 1u: { // (M, t): edge c's midpoint, then spoke c
      if (t == 0u) { return edgePoint(f, o, c, M, K); }
      p.slot = block + 1u + c * (M - 1u) + (t - 1u);
      p.write = true;
      return p;
    }
    case 2u: { // (M − t, M): the centre (sub-face 0 writes it), then spoke c − 1 (sub-face c − 1's)
      if (t == 0u) {
        p.slot = block;
        p.write = c == 0u;
        return p;
      }
      p.slot = block + 1u + prev * (M - 1u) + (M - t - 1u);
      p.write = false;
      return p;
    }
    default: { // (0, M − t): edge c − 1, M + t steps from corner c − 1; its midpoint is sub-face c − 1's
      p = edgePoint(f, o, prev, M + t, K);
      p.write = p.write && t > 0u;
      return p;
    }
  }
}

// Side s of sub-face c's grid boundary (ringSlot's numbering), looked up once for all its
// points: its point t = 0, and the others' slots base + t or base − t (every point past the first
// is on one edge of the face, a spoke or the spoke before, so its slot is linear in t) and
// whether this face writes them. The walks and stretches that step along a side read their
// points through it (sideSlot), one lookup per side instead of ringSlot's per point.
struct SideSlots {
  first: Point,
  base: u32,
  up: bool,      // base + t (else base − t)
  write: bool,   // for t > 0
};

fn sideSlots(f: u32, o: u32, n: u32, block: u32, c: u32, s: u32, K: u32) -> SideSlots {
  let M = K / 2u;
  let prev = (c + n - 1u) % n;
  let quad = n == 4u;
  // The edge the side runs along (sides 0 and 3, and a quad's every side), and from which step.
  let k = select(select(prev, c, s == 0u), s, quad);
  let e = plan[plan[H_FACE_EDGES] + o + k];
  let forward = plan[plan[H_EDGE_VERTICES] + 2u * e] == plan[plan[H_FACE_VERTICES] + o + k];
  let step0 = select(M, 0u, quad || s == 0u);      // edgePoint's tk = step0 + t
  let row = edgeSection() + u32(planI32(plan[H_EDGE_RANK] + e)) * (K - 1u);
  let owned = planI32(plan[H_EDGE_OWNER] + e) == i32(f);
  var ss: SideSlots;
  // edgePoint: row + (forward ? tk : K − tk) − 1.
  ss.base = select(row + K - step0 - 1u, row + step0 - 1u, forward);
  ss.up = forward;
  ss.write = owned;
  if (!quad && s == 1u) { // spoke c: block + 1 + c(M − 1) + (t − 1)
    ss.base = block + c * (M - 1u);
    ss.up = true;
    ss.write = true;
  }
  if (!quad && s == 2u) { // spoke c − 1 from the centre: block + 1 + prev(M − 1) + (M − t − 1)
    ss.base = block + prev * (M - 1u) + M;
    ss.up = false;
    ss.write = false;
  }
  ss.first = ringSlot(f, o, n, block, c, s, 0u, K);
  return ss;
}

// Point t of a side (sideSlots): ringSlot(…, s, t, K).
fn sideSlot(ss: SideSlots, t: u32) -> Point {
  var p: Point;
  p.slot = select(select(ss.base - t, ss.base + t, ss.up), ss.first.slot, t == 0u);
  p.write = select(ss.write, ss.first.write, t == 0u);
  return p;
}

// (i, j) of boundary point t along side s of an S×S grid (ringSlot's numbering).
fn sidePoint(s: u32, t: u32, S: u32) -> vec2u {
  var q = vec2u(0u, S - t);
  if (s == 0u) { q = vec2u(t, 0u); }
  if (s == 1u) { q = vec2u(S, t); }
  if (s == 2u) { q = vec2u(S - t, S); }
  return q;
}
