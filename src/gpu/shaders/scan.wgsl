// Exclusive prefix sum of vec2<u32> (per-face vertex block sizes and triangle counts), in
// place, in 1024-element blocks: `scanBlocks` scans each block and writes its total to
// `blockSums`; the sums are scanned the same way (recursively, by the caller); `addBlockSums`
// adds each block's scanned total back. Hillis–Steele over 256 threads × 4 elements.

// #include "layout.wgsl"
// struct Scan: src/gpu/layout.ts (SCAN_UNIFORM).

@group(0) @binding(0) var<uniform> scan: Scan;
@group(0) @binding(1) var<storage, read_write> data: array<vec2u>;
@group(0) @binding(2) var<storage, read_write> blockSums: array<vec2u>;

var<workgroup> partial: array<vec2u, 256>;

@compute @workgroup_size(256)
fn scanBlocks(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let block = wid.x + wid.y * groups.x;
  let first = block * 1024u + lid * 4u;
  var v: array<vec2u, 4>;
  var sum = vec2u(0u);
  for (var k = 0u; k < 4u; k++) {
    let i = first + k;
    v[k] = select(vec2u(0u), data[min(i, scan.count - 1u)], i < scan.count);
    sum += v[k];
  }
  partial[lid] = sum;
  workgroupBarrier();
  for (var d = 1u; d < 256u; d <<= 1u) {
    var add = vec2u(0u);
    if (lid >= d) { add = partial[lid - d]; }
    workgroupBarrier();
    partial[lid] += add;
    workgroupBarrier();
  }
  // partial[lid] is now inclusive: what comes before this thread's four is that minus its sum.
  var run = partial[lid] - sum;
  for (var k = 0u; k < 4u; k++) {
    let i = first + k;
    if (i < scan.count) { data[i] = run; }
    run += v[k];
  }
  if (lid == 255u) { blockSums[block] = partial[255]; }
}

@compute @workgroup_size(256)
fn addBlockSums(@builtin(workgroup_id) wid: vec3u, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) groups: vec3u) {
  let block = wid.x + wid.y * groups.x;
  let add = blockSums[block];
  for (var k = 0u; k < 4u; k++) {
    let i = block * 1024u + lid * 4u + k;
    if (i < scan.count) { data[i] += add; }
  }
}
