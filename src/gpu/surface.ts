/**
 * CPU triangles → the buffers SurfaceRenderer draws (src/gpu/render.ts): interleaved
 * position/normal vertices, indices, one region code per triangle, and the indirect draw
 * arguments [3 × triangles, 1, 0, 0] written on the CPU. For a CPU tessellation
 * (src/tess/uniform.ts) or any indexed mesh; the GPU tessellator writes the same layout itself.
 */
import { CcError } from '../mesh/errors.js';
import { type Vec3, bounds } from './camera.js';
import { RegionCode, type SurfaceBuffers, TriangleInfo } from './render.js';

export interface SurfaceMesh {
  /** x, y, z per vertex. */
  positions: ArrayLike<number>;
  /** x, y, z per vertex (need not be unit length). */
  normals: ArrayLike<number>;
  /** Three vertex indices per triangle, counter-clockwise. */
  triangles: ArrayLike<number>;
  /** One region code per triangle, or one code for all (default RegionCode.Other); the TriangleInfo layout. */
  triangleInfo?: ArrayLike<number> | number;
  /**
   * Mark quad diagonals as hidden edges for the wireframe (default true): every consecutive
   * pair (a,b,c), (a,c,d) — how src/tess/uniform.ts splits a quad — whose info has no hidden
   * edge yet gets HIDE_EDGE_1 on the first and HIDE_EDGE_2 on the second.
   */
  hideQuadDiagonals?: boolean;
  /** Optional UVs (u, v per UV vertex) and the UV vertex of every triangle corner (src/tess/uv.ts), for the 'uv' and 'texture' colour modes. */
  uvs?: ArrayLike<number>;
  uvTriangles?: ArrayLike<number>;
}

export interface UploadedSurface
  extends Required<Omit<SurfaceBuffers, 'uvs' | 'uvIndices' | 'uvStride'>>,
    Pick<SurfaceBuffers, 'uvs' | 'uvIndices' | 'uvStride'> {
  vertexCount: number;
  triangleCount: number;
  /** Bounding box of the positions (for camera framing). */
  bounds: { min: Vec3; max: Vec3 };
  /** Destroys the four buffers. */
  destroy(): void;
}

/** Uploads a mesh; every buffer also has COPY_DST so it can be rewritten in place (animation). */
export function uploadSurface(device: GPUDevice, mesh: SurfaceMesh): UploadedSurface {
  const nv = mesh.positions.length / 3;
  const nt = mesh.triangles.length / 3;
  if (!Number.isInteger(nv) || mesh.normals.length !== mesh.positions.length) {
    throw new CcError(
      'option',
      `surface: positions (${mesh.positions.length}) and normals (${mesh.normals.length}) must be the same multiple of 3`,
    );
  }
  if (!Number.isInteger(nt)) throw new CcError('option', `surface: triangle indices (${mesh.triangles.length}) must be a multiple of 3`);
  const info = mesh.triangleInfo ?? RegionCode.Other;
  if (typeof info !== 'number' && info.length !== nt)
    throw new CcError('option', `surface: ${info.length} triangle codes for ${nt} triangles`);

  const vertexData = new Float32Array(Math.max(6, 6 * nv));
  for (let i = 0; i < nv; i++) {
    for (let c = 0; c < 3; c++) {
      vertexData[6 * i + c] = mesh.positions[3 * i + c]!;
      vertexData[6 * i + 3 + c] = mesh.normals[3 * i + c]!;
    }
  }
  const indexData = new Uint32Array(Math.max(3, 3 * nt));
  for (let i = 0; i < 3 * nt; i++) {
    const v = mesh.triangles[i]!;
    if (!(Number.isInteger(v) && v >= 0 && v < nv))
      throw new CcError('option', `surface: triangle ${Math.floor(i / 3)} uses vertex ${v}, the mesh has ${nv}`);
    indexData[i] = v;
  }
  const infoData = new Uint32Array(Math.max(1, nt));
  if (typeof info === 'number') infoData.fill(info);
  else infoData.set(Array.from(info));
  if (mesh.hideQuadDiagonals ?? true) markQuadDiagonals(indexData, infoData, nt);

  const make = (label: string, data: ArrayBufferView, usage: number): GPUBuffer => bufferWithData(device, label, data, usage);
  // Interleaved position + normal, 6 f32 per vertex (vertex pulling).
  const vertices = make('ccsubdiv surface vertices', vertexData, GPUBufferUsage.STORAGE | GPUBufferUsage.VERTEX);
  // Triangle corners, 3 u32 per triangle (an index buffer too).
  const indices = make('ccsubdiv surface indices', indexData, GPUBufferUsage.STORAGE | GPUBufferUsage.INDEX);
  // Region code per triangle.
  const triangleInfo = make('ccsubdiv surface triangle info', infoData, GPUBufferUsage.STORAGE);
  // Indirect draw arguments: vertexCount, instanceCount, firstVertex, firstInstance; then the
  // indexed draw's indexCount, instanceCount, firstIndex, baseVertex, firstInstance (at byte 16).
  const drawArgs = make(
    'ccsubdiv surface draw args',
    Uint32Array.of(3 * nt, 1, 0, 0, 3 * nt, 1, 0, 0, 0),
    GPUBufferUsage.INDIRECT | GPUBufferUsage.STORAGE,
  );
  let uv: Pick<SurfaceBuffers, 'uvs' | 'uvIndices' | 'uvStride'> = {};
  if (mesh.uvs !== undefined && mesh.uvTriangles !== undefined) {
    if (mesh.uvTriangles.length !== 3 * nt)
      throw new CcError('option', `surface: ${mesh.uvTriangles.length} UV indices for ${nt} triangles`);
    const { uvs, uvIndices, uvStride } = uploadUVs(device, mesh.uvs, mesh.uvTriangles);
    uv = { uvs, uvIndices, uvStride };
  }
  return {
    ...uv,
    vertices,
    indices,
    triangleInfo,
    drawArgs,
    drawArgsOffset: 0,
    indexedDrawArgsOffset: 16,
    vertexCount: nv,
    triangleCount: nt,
    bounds: bounds(mesh.positions),
    destroy() {
      vertices.destroy();
      indices.destroy();
      triangleInfo.destroy();
      drawArgs.destroy();
      uv.uvs?.destroy();
      uv.uvIndices?.destroy();
    },
  };
}

/**
 * A buffer holding `data` from creation (mapped at creation, so no queue write): `usage` plus
 * COPY_DST; its size is the data's, rounded up to WebGPU's multiple of 4.
 */
export function bufferWithData(device: GPUDevice, label: string, data: ArrayBufferView, usage: number): GPUBuffer {
  const size = Math.max(4, Math.ceil(data.byteLength / 4) * 4);
  const buffer = device.createBuffer({ label, size, usage: usage | GPUBufferUsage.COPY_DST, mappedAtCreation: true });
  new Uint8Array(buffer.getMappedRange(0, size)).set(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  buffer.unmap();
  return buffer;
}

/** UVs (u, v per UV vertex) and the UV vertex of every triangle corner as the renderer's `uvs` / `uvIndices` buffers (stride 2). */
export function uploadUVs(
  device: GPUDevice,
  uvs: ArrayLike<number>,
  uvTriangles: ArrayLike<number>,
): { uvs: GPUBuffer; uvIndices: GPUBuffer; uvStride: number; destroy(): void } {
  const nuv = uvs.length / 2;
  if (!Number.isInteger(nuv) || uvTriangles.length % 3 !== 0)
    throw new CcError('option', `UVs: ${uvs.length} numbers (2 per UV vertex) and ${uvTriangles.length} indices (3 per triangle)`);
  const idx = new Uint32Array(Math.max(3, uvTriangles.length));
  for (let i = 0; i < uvTriangles.length; i++) {
    const w = uvTriangles[i]!;
    if (!(Number.isInteger(w) && w >= 0 && w < nuv))
      throw new CcError('option', `UVs: triangle ${Math.floor(i / 3)} uses UV vertex ${w}, there are ${nuv}`);
    idx[i] = w;
  }
  const data = new Float32Array(Math.max(2, 2 * nuv));
  for (let i = 0; i < uvs.length; i++) data[i] = uvs[i]!;
  const make = (label: string, d: Float32Array | Uint32Array): GPUBuffer => bufferWithData(device, label, d, GPUBufferUsage.STORAGE);
  // 2 f32 per UV vertex; 3 u32 (UV vertex per corner) per triangle.
  const u = make('ccsubdiv uvs', data);
  const i = make('ccsubdiv uv indices', idx);
  return { uvs: u, uvIndices: i, uvStride: 2, destroy: () => (u.destroy(), i.destroy()) };
}

/** Sets the hidden-edge bits of (a,b,c), (a,c,d) pairs that have none; returns how many pairs. */
export function markQuadDiagonals(indices: ArrayLike<number>, info: Uint32Array, triangleCount: number): number {
  const hidden = 3 << TriangleInfo.HIDDEN_EDGE_SHIFT;
  let pairs = 0;
  for (let t = 0; t + 1 < triangleCount; t++) {
    const o = 3 * t;
    if (indices[o + 3] !== indices[o] || indices[o + 4] !== indices[o + 2]) continue;
    if ((info[t]! & hidden) !== 0 || (info[t + 1]! & hidden) !== 0) continue;
    info[t] = info[t]! | TriangleInfo.HIDE_EDGE_1;
    info[t + 1] = info[t + 1]! | TriangleInfo.HIDE_EDGE_2;
    pairs++;
    t++;
  }
  return pairs;
}
