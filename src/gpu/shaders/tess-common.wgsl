// What the uniform and adaptive tessellation passes share: the plan table's tessellation
// sections (after evaluate.wgsl's header words), face records and the region colour codes.
// Included by shaders that bind `plan`.

// #include "evaluate.wgsl"

// The tessellation sections' header words (H_FACE_INFO …) and triangleInfo's HIDE_EDGE_1, HIDE_EDGE_2
// (opposite corner 1 of (a, b, c) and corner 2 of (a, c, d): a grid cell's diagonal): src/gpu/layout.ts.

// Threads of the one-workgroup-per-face entry points (GpuSubdivision sets it from the adapter:
// 64 on a GPU; 4 — one SIMD group — on a CPU emulator such as SwiftShader, which runs every
// invocation of a workgroup in turn, idle or not, so that a face's few points do not pay for
// 60 idle threads: 1.7× on Big Guy at K = 10, 6.8× at K = 2, see docs/benchmarks.md).
override FACE_THREADS: u32 = 64u;

fn faceWord(f: u32, k: u32) -> u32 {
  return plan[plan[H_FACE_INFO] + 4u * f + k];
}

// Region colour code of the cell around (u, v) of a ptex face: the face kind (0 regular,
// 1 Subdiv-1, 2 Subdiv-2, 3 triangle, 4 n-gon), or 5 in a ring region, 6 in a local one, those
// two with their ring level in bits 16–19.
fn regionCode(faceKind: u32, ptex: u32, u: f32, v: f32) -> u32 {
  let depth = plan[plan[H_PTEX] + 2u * ptex];
  let n = 1u << depth;
  let x = min(n - 1u, u32(floor(u * f32(n))));
  let y = min(n - 1u, u32(floor(v * f32(n))));
  let kind = plan[plan[H_REGION_KIND] + plan[plan[H_PTEX] + 2u * ptex + 1u] + y * n + x];
  if (kind == 2u) { return 5u | (ringLevel(ptex, u, v) << 16u); }
  if (kind == 3u) { return 6u | (ringLevel(ptex, u, v) << 16u); }
  return faceKind - 1u;
}

// How many times the cell tree of (u, v)'s region halves before it reaches a patch or an inner
// cell (0..15): the ring level, for the 'regions' colouring (triangleInfo bits 16–19).
fn ringLevel(ptex: u32, u: f32, v: f32) -> u32 {
  let rp = regionPoint(ptex, u, v);
  var s = rp.s;
  var t = rp.t;
  var c = rp.cell;
  var level = 0u;
  loop {
    if (c >= 0 && cellWord(c, 0u) == CELL_RING) {
      // A ring cell halves toward its EV corner until the sample leaves it or the finest block.
      let r = u32(cellWord(c, 1u));
      let k0 = u32(cellWord(c, 3u));
      for (var block = 0u; block + 1u < ringWord(r, 2u) && level < 15u; block++) {
        let qx = select(1u, 0u, s < 0.5);
        let qy = select(1u, 0u, t < 0.5);
        s = 2.0 * s - f32(qx);
        t = 2.0 * t - f32(qy);
        level++;
        if (quadrantCorner(qx, qy) != k0) { break; }
      }
      break;
    }
    if (c < 0 || cellWord(c, 0u) != CELL_SPLIT || level >= 15u) { break; }
    let qx = select(1u, 0u, s < 0.5);
    let qy = select(1u, 0u, t < 0.5);
    c = cellWord(c, 1u + qy * 2u + qx);
    s = 2.0 * s - f32(qx);
    t = 2.0 * t - f32(qy);
    level++;
  }
  return level;
}


// Output vertex `slot` (below `capacity`): the limit position and normal at (ptex, u, v).
// Included by shaders that bind `vertices: array<f32>` (6 per vertex).
fn storeVertex(slot: u32, capacity: u32, ptex: u32, u: f32, v: f32) {
  if (slot >= capacity) { return; }
  storeSample(slot, evaluatePtex(ptex, u, v));
}

// Output vertex `slot` (the caller checked the capacity): sample s's position and normal.
fn storeSample(slot: u32, s: Sample) {
  vertices[6u * slot] = s.position.x;
  vertices[6u * slot + 1u] = s.position.y;
  vertices[6u * slot + 2u] = s.position.z;
  vertices[6u * slot + 3u] = s.normal.x;
  vertices[6u * slot + 4u] = s.normal.y;
  vertices[6u * slot + 5u] = s.normal.z;
}
