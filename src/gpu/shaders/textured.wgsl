// The textured output: the mesh's vertices and its UV tessellation welded into one vertex per
// UV vertex (position, normal, uv: 8 floats), indexed by the UV stream. A line-by-line mirror of
// weldUVs (src/tess/uvWeld.ts): every UV vertex lies on one mesh vertex, so the threads that
// meet at a UV vertex write the same values and the result does not depend on their order.

// #include "layout.wgsl"
// struct Textured: src/gpu/layout.ts (TEXTURED_UNIFORM).

@group(0) @binding(0) var<uniform> weld: Textured;
@group(0) @binding(1) var<storage, read> meshVertices: array<f32>;
@group(0) @binding(2) var<storage, read> meshIndices: array<u32>;
@group(0) @binding(3) var<storage, read> uvVertices: array<f32>;
@group(0) @binding(4) var<storage, read> uvIndices: array<u32>;
@group(0) @binding(5) var<storage, read_write> vertices: array<f32>;
@group(0) @binding(6) var<storage, read_write> indices: array<u32>;

// One thread per triangle corner: corner c's UV vertex takes its mesh vertex's position and
// normal and its own u, v; the index stream is the UV one.
@compute @workgroup_size(64)
fn weldUVs(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let c = id.x + id.y * groups.x * 64u;
  if (c >= weld.corners) { return; }
  let m = meshIndices[c];
  let t = uvIndices[c];
  if (m >= weld.meshVertices || t >= weld.uvVertices) { return; } // out of range: weldUVs throws, the GPU skips
  for (var k = 0u; k < 6u; k++) {
    vertices[8u * t + k] = meshVertices[6u * m + k];
  }
  vertices[8u * t + 6u] = uvVertices[weld.uvStride * t];
  vertices[8u * t + 7u] = uvVertices[weld.uvStride * t + 1u];
  indices[c] = t;
}

// The hard-edged output: the mesh's vertices and its split normals (the normal cage's output,
// src/tess/hardEdges.ts) welded into one vertex per normal vertex (position, normal: 6 floats),
// indexed by the normal stream. A line-by-line mirror of weldNormals (src/tess/hardEdges.ts):
// the position is the mesh vertex's (bit-identical across a hard edge), the normal its side's.
// `weld.uvVertices` counts the normal vertices, `weld.uvStride` the floats per one (normal at 3).
@compute @workgroup_size(64)
fn weldNormals(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let c = id.x + id.y * groups.x * 64u;
  if (c >= weld.corners) { return; }
  let m = meshIndices[c];
  let t = uvIndices[c];
  if (m >= weld.meshVertices || t >= weld.uvVertices) { return; } // out of range: weldNormals throws, the GPU skips
  for (var k = 0u; k < 3u; k++) {
    vertices[6u * t + k] = meshVertices[6u * m + k];
    vertices[6u * t + 3u + k] = uvVertices[weld.uvStride * t + 3u + k];
  }
  indices[c] = t;
}

// The textured hard-edged output: the mesh's vertices, its UVs and the textured normal cage's
// output (split along hard edges and UV seams: src/tess/hardEdges.ts normalCage(base, uvBase))
// welded into one vertex per normal vertex (position, normal, uv: 8 floats), indexed by the
// normal stream. A line-by-line mirror of weldShadedUVs (src/tess/uvWeld.ts): every such vertex
// lies on one mesh vertex and one UV vertex, so the threads that meet at it write the same values.
@group(0) @binding(7) var<storage, read> normalVertices: array<f32>;
@group(0) @binding(8) var<storage, read> normalIndices: array<u32>;

@compute @workgroup_size(64)
fn weldShadedUVs(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) groups: vec3u) {
  let c = id.x + id.y * groups.x * 64u;
  if (c >= weld.corners) { return; }
  let m = meshIndices[c];
  let t = uvIndices[c];
  let s = normalIndices[c];
  if (m >= weld.meshVertices || t >= weld.uvVertices || s >= weld.normalVertices) { return; } // out of range: weldShadedUVs throws, the GPU skips
  for (var k = 0u; k < 3u; k++) {
    vertices[8u * s + k] = meshVertices[6u * m + k];
    vertices[8u * s + 3u + k] = normalVertices[6u * s + 3u + k];
  }
  vertices[8u * s + 6u] = uvVertices[weld.uvStride * t];
  vertices[8u * s + 7u] = uvVertices[weld.uvStride * t + 1u];
  indices[c] = s;
}
