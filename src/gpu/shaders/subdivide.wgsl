// The subdivision pass (mirror: DescentEvaluator.setCage in src/eval/descentEval.ts).
// Every row of one CSR table is a point of the point buffer: the plan's points (stencils over
// the cage, which sits at the front of the same buffer) and then the descent's derived points,
// wave after wave. One dispatch per wave; one thread per point.

// #include "layout.wgsl"
// struct Rows (rows [begin, end) of the table; row r writes point dstBase + r): src/gpu/layout.ts WAVE_ROWS.

@group(0) @binding(0) var<uniform> rows: Rows;
@group(0) @binding(1) var<storage, read> rowOffsets: array<u32>;
@group(0) @binding(2) var<storage, read> sources: array<u32>;
// The weights, once per distinct row (StencilRows in src/gpu/subdivision.ts): row r's start.
@group(0) @binding(3) var<storage, read> weightOffsets: array<u32>;
@group(0) @binding(4) var<storage, read> weights: array<f32>;
// Binding 5: the points, read_write (src/gpu/points.ts declares them and pointAt / setPointAt).

@compute @workgroup_size(64)
fn applyRows(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let r = rows.begin + id.x + id.y * groups.x * 64u;
  if (r >= rows.end) {
    return;
  }
  var p = vec3f(0.0);
  let first = rowOffsets[r];
  let w = weightOffsets[r];
  for (var k = first; k < rowOffsets[r + 1u]; k++) {
    p += weights[w + (k - first)] * pointAt(sources[k]).xyz;
  }
  setPointAt(rows.dstBase + r, vec4f(p, 1.0));
}
