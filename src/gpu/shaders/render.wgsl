// Surface renderer (src/gpu/render.ts): indexed triangles drawn by vertex pulling — no vertex
// buffers; the draw is non-indexed and indirect with vertexCount = 3 × triangles, and the vertex
// shader fetches indices[vertex_index] itself. Bindings (group 0):
//   0  uniform  Uniforms (below)
//   1  storage  vertices:     6 f32 per vertex — position xyz, normal xyz (normal need not be unit)
//   2  storage  indices:      3 u32 per triangle, counter-clockwise front faces
//   3  storage  triangleInfo: 1 u32 per triangle:
//               bits 0–2  region code, for the 'regions' colour mode (palette below)
//               bits 3–4  hidden edge for the wireframe: 0 none, k = 1..3 the edge opposite
//                         corner k − 1 (a quad's diagonal)
//               bits 5–7  free
//               bits 8–15 the triangle's tessellation factor (its domain's K or interior
//                         factor m, capped at 255), for the 'factors' heat map
//               bits 16–19 the ring level of ring/local regions (codes 5, 6): the 'regions'
//                         colour darkens by 12 % per level past the first, so the halving toward an
//                         extraordinary vertex shows
//               bits 20–31 free for the producer's own use (ignored here)
//   4  storage  uvs:          UV vertices, `mode.z` f32 per vertex, u and v first (a UV
//                             GpuSubdivision's vertex buffer has 6: u, v, 0, normal; a CPU
//                             upload 2); read only when mode.z != 0
//   5  storage  uvIndices:    3 u32 per triangle, the UV vertex of each corner (the second
//                             index stream of src/tess/uv.ts: UV vertices split on seams)
//   6  texture  image:        the 'texture' mode's picture (row 0 at the top; v = 0 is its
//                             bottom row, as OBJ texture coordinates have it), repeat-wrapped
//   7  sampler  imageSampler: linear, repeat
//
// Shading: a headlight — light from the eye along the view direction, as src/node/raster.ts
// does it (a point light at the eye where no view direction is known) — with Blinn-Phong (light
// and view coincide, so the half vector is the light direction), two-sided (|n·l|) so back
// faces of open meshes are not black: colour = material × (0.15 + 0.7 |n·l|) + 0.15 |n·l|^40,
// raster.ts's formula, so the two agree to within interpolation.
//
// Region codes and palette (the colours live in the uniform, written by render.ts from
// REGION_PALETTE, so TypeScript and the shader cannot disagree):
//   0 regular patch   soft blue        4 n-gon           violet
//   1 Subdiv-1        green            5 ring/irregular  magenta
//   2 Subdiv-2        amber            6 local           cyan
//   3 triangle        red              7 other           grey
//
// Wireframe: dark lines about 1 px wide from the screen-space derivatives of the barycentric
// coordinates, except along the triangle's hidden edge. A quad cell split as (a,b,c), (a,c,d)
// (src/tess/uniform.ts) has its diagonal a–c opposite corner 1 in the first triangle but
// opposite corner 2 in the second, so no fixed barycentric component can be skipped: the
// producer marks it: field values 2 and 3 (TriangleInfo.HIDE_EDGE_1 / HIDE_EDGE_2 in render.ts;
// src/gpu/surface.ts sets them for such pairs).

struct Uniforms {
  viewProjection: mat4x4<f32>,
  light: vec4<f32>,        // w = 1: xyz unit direction towards the light; w = 0: xyz the eye (point light)
  mode: vec4<u32>,         // x: wireframe (0/1), y: colour mode (0 shaded, 1 regions, 2 factors, 3 normals, 4 uv checkerboard, 5 texture), z: f32 per UV vertex (0: no UVs), w reserved
  material: vec4<f32>,     // rgb: the shaded mode's surface colour
  wire: vec4<f32>,         // x: line half-width in pixels, y: darkening factor on the line
  palette: array<vec4<f32>, 8>,
  model: mat4x4<f32>,      // object to world (RenderOptions.model; identity by default)
  normalMatrix: mat3x3<f32>, // the inverse transpose of model's 3×3
}

@group(0) @binding(0) var<uniform> u: Uniforms;
@group(0) @binding(1) var<storage, read> vertices: array<f32>;
@group(0) @binding(2) var<storage, read> indices: array<u32>;
@group(0) @binding(3) var<storage, read> triangleInfo: array<u32>;
@group(0) @binding(4) var<storage, read> uvs: array<f32>;
@group(0) @binding(5) var<storage, read> uvIndices: array<u32>;
@group(0) @binding(6) var image: texture_2d<f32>;
@group(0) @binding(7) var imageSampler: sampler;

struct VertexOut {
  @builtin(position) clip: vec4<f32>,
  @location(0) world: vec3<f32>,
  @location(1) normal: vec3<f32>,
  @location(2) barycentric: vec3<f32>,
  @location(3) @interpolate(flat) info: u32,
  @location(4) uv: vec2<f32>,
}

@vertex
fn vs(@builtin(vertex_index) vertexIndex: u32) -> VertexOut {
  let v = indices[vertexIndex];
  let p = vec3<f32>(vertices[6u * v], vertices[6u * v + 1u], vertices[6u * v + 2u]);
  let n = vec3<f32>(vertices[6u * v + 3u], vertices[6u * v + 4u], vertices[6u * v + 5u]);
  let corner = vertexIndex % 3u;
  var out: VertexOut;
  let world = (u.model * vec4<f32>(p, 1.0)).xyz;
  out.clip = u.viewProjection * vec4<f32>(world, 1.0);
  out.world = world;
  out.normal = u.normalMatrix * n;
  out.barycentric = vec3<f32>(f32(corner == 0u), f32(corner == 1u), f32(corner == 2u));
  out.info = triangleInfo[vertexIndex / 3u];
  out.uv = vec2<f32>(0.0);
  let stride = u.mode.z;
  if (stride != 0u) {
    let w = uvIndices[vertexIndex];
    out.uv = vec2<f32>(uvs[stride * w], uvs[stride * w + 1u]);
  }
  return out;
}

// Blue → cyan → green → yellow → red for t ∈ [0, 1].
fn heat(t: f32) -> vec3<f32> {
  return clamp(vec3<f32>(1.5 - abs(4.0 * t - 3.0), 1.5 - abs(4.0 * t - 2.0), 1.5 - abs(4.0 * t - 1.0)), vec3<f32>(0.0), vec3<f32>(1.0));
}

@fragment
fn fs(in: VertexOut) -> @location(0) vec4<f32> {
  // Derivatives first, in uniform control flow.
  let bw = fwidth(in.barycentric);
  let texel = textureSample(image, imageSampler, vec2<f32>(in.uv.x, 1.0 - in.uv.y));
  let len = length(in.normal);
  var n = vec3<f32>(0.0, 0.0, 1.0);
  if (len > 0.0) {
    n = in.normal / len;
  }
  var l = u.light.xyz;
  if (u.light.w == 0.0) {
    let toEye = u.light.xyz - in.world;
    l = toEye / max(length(toEye), 1e-30);
  }
  let lambert = abs(dot(n, l));
  let spec = pow(lambert, 40.0);
  var base = u.material.rgb;
  if (u.mode.y == 1u) {
    base = u.palette[in.info & 7u].rgb;
    if ((in.info & 7u) == 5u || (in.info & 7u) == 6u) {
      base *= 1.0 - 0.12 * f32(min(max((in.info >> 16u) & 15u, 1u) - 1u, 6u));
    }
  }
  if (u.mode.y == 2u) {
    // Heat map of the factor: log scale from 1 (dark blue) through 8 (green) to 64+ (red).
    base = heat(clamp(log2(max(f32((in.info >> 8u) & 255u), 1.0)) / 6.0, 0.0, 1.0));
  }
  if (u.mode.y == 4u) {
    // Checkerboard, 8 × 8 checks per unit square of UV space: seams and stretch show.
    let q = floor(in.uv * 8.0);
    let odd = (i32(q.x) + i32(q.y)) & 1;
    base = select(vec3<f32>(0.95, 0.93, 0.88), vec3<f32>(0.25, 0.35, 0.65), odd == 1);
  }
  if (u.mode.y == 5u) {
    base = texel.rgb;
  }
  var c = base * (0.15 + 0.7 * lambert) + vec3<f32>(0.15 * spec);
  if (u.mode.y == 3u) {
    c = 0.5 * n + vec3<f32>(0.5); // the unit normal as a colour, unlit
  }
  if (u.mode.x == 1u) {
    // Distance in pixels to each edge (edge k is opposite corner k); the hidden one is far away.
    var d = in.barycentric / max(bw, vec3<f32>(1e-8));
    let hidden = (in.info >> 3u) & 3u;
    if (hidden != 0u) {
      d[hidden - 1u] = 1e9;
    }
    let px = min(d.x, min(d.y, d.z));
    let onLine = 1.0 - smoothstep(u.wire.x - 0.5, u.wire.x + 0.5, px);
    c = c * mix(1.0, u.wire.y, onLine);
  }
  return vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
