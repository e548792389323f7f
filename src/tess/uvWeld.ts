/**
 * One index per vertex for a textured surface: the mesh's tessellation and its UV tessellation
 * (tess/uv.ts, a second index stream) welded into vertices that carry position, normal and UV —
 * the layout a vertex-buffer engine draws (docs/integration.md, "Textured output").
 *
 * The UV tessellation already has the right vertices: it is the same layout applied to the UV
 * cage, which shares samples exactly where the UVs are continuous and splits them along seams
 * (tess/uv.ts). Every UV-cage vertex is one (mesh vertex, face-varying sibling) pair
 * (refine/faceVarying.ts), so every UV output vertex lies on exactly one mesh output vertex:
 * the welded vertex `uvTriangles[c]` takes the position and normal of `triangles[c]` and its
 * own UV, and the welded index stream is `uvTriangles`. Across a seam the welded vertices have
 * bit-identical positions (copies of one mesh vertex), so the surface stays watertight in
 * position though not by index. The GPU pass (src/gpu/shaders/textured.wgsl) is this loop, one
 * thread per triangle corner.
 */
import { CcError } from '../mesh/errors.js';
import type { Level } from '../topology/level.js';
import type { NormalTessellation } from './hardEdges.js';
import type { UVTessellation } from './uv.js';
import type { Tessellation } from './uniform.js';

/** Floats per welded vertex: position (3), normal (3), uv (2) — 32 bytes as float32. */
export const TEXTURED_VERTEX_FLOATS = 8;

export interface TexturedTessellation {
  /** x, y, z, nx, ny, nz, u, v per vertex (TEXTURED_VERTEX_FLOATS). */
  vertices: Float32Array;
  /** Three vertex indices per triangle, counter-clockwise (the UV tessellation's). */
  indices: Uint32Array;
}

/**
 * Whether every UV output vertex lies on one mesh output vertex, at any K and any factors —
 * the condition of the weld — or why not. The tessellation layout shares samples by cage
 * vertex, cage edge and face (uniform.ts), so it holds when each UV-cage vertex and each
 * UV-cage edge lies on one mesh vertex and edge. It fails only where the UV cage joins what
 * the mesh keeps apart (at non-manifold vertices the UV cage has one vertex per uv index,
 * refine/faceVarying.ts); such a surface is drawn with two index streams instead.
 */
export function uvWeldable(meshBase: Level, uvBase: Level): { ok: true } | { ok: false; reason: string } {
  const vertexOf = new Int32Array(uvBase.numVertices).fill(-1);
  const edgeOf = new Int32Array(uvBase.numEdges).fill(-1);
  const n = meshBase.faceVertices.length;
  if (uvBase.faceVertices.length !== n) return { ok: false, reason: 'the UV cage has other faces than the mesh' };
  for (let k = 0; k < n; k++) {
    const pairs: [Int32Array, number, number, string, string][] = [
      [vertexOf, uvBase.faceVertices[k]!, meshBase.faceVertices[k]!, 'vertex', 'vertices'],
      [edgeOf, uvBase.faceEdges[k]!, meshBase.faceEdges[k]!, 'edge', 'edges'],
    ];
    for (const [of, u, m, what, plural] of pairs) {
      if (of[u] === -1) of[u] = m;
      else if (of[u] !== m)
        return { ok: false, reason: `UV-cage ${what} ${u} lies on mesh ${plural} ${of[u]} and ${m}, which the surface keeps apart` };
    }
  }
  return { ok: true };
}

/**
 * The welded vertices of a tessellation and its UVs (`weldUVs` of the GPU pass, on the CPU).
 * Throws when the two do not correspond: other triangle counts, an index out of range, or a
 * UV vertex on two different mesh vertices (UVs that are not the mesh's UV tessellation).
 */
export function weldUVs(mesh: Tessellation, uv: UVTessellation): TexturedTessellation {
  const tri = mesh.triangles;
  const uvTri = uv.uvTriangles;
  if (tri.length !== uvTri.length)
    throw new CcError('option', `UV weld: the mesh has ${tri.length / 3} triangles, its UVs ${uvTri.length / 3}`);
  const nMesh = mesh.positions.length / 3;
  const nUV = uv.uvs.length / 2;
  const source = new Int32Array(nUV).fill(-1); // the mesh vertex of each UV vertex
  for (let c = 0; c < tri.length; c++) {
    const m = tri[c]!;
    const t = uvTri[c]!;
    if (m >= nMesh || t >= nUV)
      throw new CcError('option', `UV weld: triangle ${Math.floor(c / 3)} uses vertex ${m} of ${nMesh} and UV vertex ${t} of ${nUV}`);
    if (source[t] === -1) source[t] = m;
    else if (source[t] !== m)
      throw new CcError('option', `UV weld: UV vertex ${t} lies on mesh vertices ${source[t]} and ${m} (triangle ${Math.floor(c / 3)})`);
  }
  const out = new Float32Array(TEXTURED_VERTEX_FLOATS * nUV);
  for (let t = 0; t < nUV; t++) {
    const m = source[t]!;
    if (m < 0) continue; // a UV vertex no triangle uses: zeros here, not written on the GPU
    const o = TEXTURED_VERTEX_FLOATS * t;
    for (let k = 0; k < 3; k++) {
      out[o + k] = mesh.positions[3 * m + k]!;
      out[o + 3 + k] = mesh.normals[3 * m + k]!;
    }
    out[o + 6] = uv.uvs[2 * t]!;
    out[o + 7] = uv.uvs[2 * t + 1]!;
  }
  return { vertices: out, indices: uvTri.slice() };
}

/**
 * The textured hard-edged output (`weldShadedUVs` of the GPU pass, on the CPU): the mesh's
 * tessellation, its UVs and the normals of the textured normal cage (`normalCage(base, uvBase)`,
 * tess/hardEdges.ts: split along hard edges and UV seams both) welded into one vertex per
 * normal vertex — the mesh vertex's position (bit-identical copies across a split), the
 * vertex's own one-sided normal and the UV vertex's uv — indexed by the normal stream. Every
 * textured-normal-cage vertex lies on one mesh vertex and one UV vertex; throws where the three
 * do not correspond (other triangle counts, an index out of range, a normal vertex on two mesh
 * or UV vertices).
 */
export function weldShadedUVs(mesh: Tessellation, uv: UVTessellation, normals: NormalTessellation): TexturedTessellation {
  const tri = mesh.triangles;
  const uvTri = uv.uvTriangles;
  const nTri = normals.normalTriangles;
  if (tri.length !== uvTri.length || tri.length !== nTri.length)
    throw new CcError(
      'option',
      `textured weld: the mesh has ${tri.length / 3} triangles, its UVs ${uvTri.length / 3}, its normals ${nTri.length / 3}`,
    );
  const nMesh = mesh.positions.length / 3;
  const nUV = uv.uvs.length / 2;
  const nNormal = normals.normals.length / 3;
  const meshOf = new Int32Array(nNormal).fill(-1);
  const uvOf = new Int32Array(nNormal).fill(-1);
  for (let c = 0; c < tri.length; c++) {
    const m = tri[c]!;
    const t = uvTri[c]!;
    const s = nTri[c]!;
    const at = `triangle ${Math.floor(c / 3)}`;
    if (m >= nMesh || t >= nUV || s >= nNormal)
      throw new CcError('option', `textured weld: ${at} uses vertex ${m} of ${nMesh}, UV ${t} of ${nUV} and normal ${s} of ${nNormal}`);
    if (meshOf[s] === -1) {
      meshOf[s] = m;
      uvOf[s] = t;
    } else if (meshOf[s] !== m || uvOf[s] !== t)
      throw new CcError('option', `textured weld: normal ${s} lies on mesh vertices ${meshOf[s]}, ${m} or UVs ${uvOf[s]}, ${t} (${at})`);
  }
  const out = new Float32Array(TEXTURED_VERTEX_FLOATS * nNormal);
  for (let s = 0; s < nNormal; s++) {
    const m = meshOf[s]!;
    if (m < 0) continue; // a normal vertex no triangle uses: zeros here, not written on the GPU
    const t = uvOf[s]!;
    const o = TEXTURED_VERTEX_FLOATS * s;
    for (let k = 0; k < 3; k++) {
      out[o + k] = mesh.positions[3 * m + k]!;
      out[o + 3 + k] = normals.normals[3 * s + k]!;
    }
    out[o + 6] = uv.uvs[2 * t]!;
    out[o + 7] = uv.uvs[2 * t + 1]!;
  }
  return { vertices: out, indices: nTri.slice() };
}
