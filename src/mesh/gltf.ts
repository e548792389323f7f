/**
 * A tessellation as glTF 2.0 (`.glb`, or `.gltf` + `.bin`) through @gltf-transform/core: one
 * mesh and one node per cage part (a USD Mesh prim, or the OBJ file), named after it; per
 * vertex POSITION, NORMAL and, with UVs, TEXCOORD_0; u16 indices where the part's vertices fit
 * (at most 65535: 65535 itself is the primitive-restart value glTF forbids), else u32; one
 * plain default material.
 *
 * glTF has one index per vertex, while a tessellation with UVs has two index streams (a
 * position vertex on a UV seam has one UV per side): each distinct (position, UV) pair of a
 * part becomes one glTF vertex. glTF's UV origin is the top-left corner, OBJ's and USD's the
 * bottom-left: v is written as 1 − v. Library code: no Node imports.
 */
import { Document, WebIO } from '@gltf-transform/core';
import type { Cage } from './cage.js';
import { CcError } from './errors.js';

/** What the tessellators return (tess/uniform.ts, gpu/subdivision.ts readTessellation). */
export interface TessellationLike {
  positions: ArrayLike<number>;
  normals: ArrayLike<number>;
  triangles: Uint32Array;
}

/** A UV tessellation: its own vertices (u, v) and a second index stream, triangle for triangle. */
export interface UVTessellationLike {
  uvs: ArrayLike<number>;
  uvTriangles: Uint32Array;
}

/** Split normals (tess/hardEdges.ts): their own vertices (x, y, z) and a third index stream, triangle for triangle. */
export interface NormalTessellationLike {
  normals: ArrayLike<number>;
  normalTriangles: Uint32Array;
}

/** A part of the cage: its vertex range (and name), as `CagePart` from the readers. */
export interface PartRange {
  path: string;
  firstVertex: number;
  numVertices: number;
}

/** One glTF mesh's data. */
export interface GltfMeshData {
  name: string;
  positions: Float32Array;
  normals: Float32Array;
  uvs?: Float32Array;
  indices: Uint16Array | Uint32Array;
}

export interface GltfOptions {
  /** Written as asset.generator. */
  generator?: string;
}

export interface GltfSplit {
  meshes: GltfMeshData[];
  /** Vertices whose normal was undefined (degenerate limit points), replaced by their triangles' average. */
  repairedNormals: number;
}

/**
 * Splits a tessellation of `cage` into one mesh per part and welds (position, UV) pairs.
 * Output vertices [0, B) are the used cage vertices in increasing order (tess/uniform.ts's
 * layout contract, which the adaptive and GPU tessellations share), so each part's triangles
 * are found from the cage vertices they reach: parts share no vertices, and every connected
 * piece of a tessellated face contains the face's corners.
 */
export function splitTessellation(
  cage: Cage,
  parts: PartRange[],
  mesh: TessellationLike,
  uv?: UVTessellationLike,
  split?: NormalTessellationLike,
): GltfSplit {
  const nT = mesh.triangles.length / 3;
  const nOut = mesh.positions.length / 3;
  if (uv && uv.uvTriangles.length !== mesh.triangles.length) {
    throw new CcError('option', `the UV tessellation has ${uv.uvTriangles.length / 3} triangles, the surface ${nT}`);
  }
  if (split && split.normalTriangles.length !== mesh.triangles.length) {
    throw new CcError('option', `the split normals have ${split.normalTriangles.length / 3} triangles, the surface ${nT}`);
  }
  const partOfTriangle = new Uint32Array(nT);
  if (parts.length > 1) {
    // Output vertex i < B is the i-th cage vertex that a non-hole face uses.
    const nv = cage.positions.length / 3;
    const used = new Uint8Array(nv);
    const holes = new Uint8Array(cage.faceOffsets.length - 1);
    for (const h of cage.holes) holes[h] = 1;
    for (let f = 0; f + 1 < cage.faceOffsets.length; f++) {
      if (holes[f]) continue;
      for (let k = cage.faceOffsets[f]!; k < cage.faceOffsets[f + 1]!; k++) used[cage.faceVertices[k]!] = 1;
    }
    const partOfVertex = new Uint32Array(nv);
    parts.forEach((p, i) => partOfVertex.fill(i, p.firstVertex, p.firstVertex + p.numVertices));
    const slotPart: number[] = [];
    for (let v = 0; v < nv; v++) if (used[v]) slotPart.push(partOfVertex[v]!);
    const B = slotPart.length;
    // Union-find over output vertices joined by triangles.
    const parent = new Uint32Array(nOut);
    for (let i = 0; i < nOut; i++) parent[i] = i;
    const find = (x: number): number => {
      while (parent[x] !== x) {
        parent[x] = parent[parent[x]!]!;
        x = parent[x]!;
      }
      return x;
    };
    const T = mesh.triangles;
    for (let t = 0; t < nT; t++) {
      const a = find(T[3 * t]!);
      for (let c = 1; c < 3; c++) {
        const b = find(T[3 * t + c]!);
        if (a !== b) parent[b] = a;
      }
    }
    const rootPart = new Int32Array(nOut).fill(-1);
    for (let i = 0; i < B && i < nOut; i++) rootPart[find(i)] = slotPart[i]!;
    for (let t = 0; t < nT; t++) {
      const p = rootPart[find(T[3 * t]!)]!;
      if (p < 0) throw new Error(`triangle ${t} reaches no cage vertex: the tessellation does not follow the layout contract`);
      partOfTriangle[t] = p;
    }
  }
  const meshes: GltfMeshData[] = [];
  let repairedNormals = 0;
  for (let part = 0; part < parts.length; part++) {
    const r = buildPart(parts[part]!.path, part, partOfTriangle, mesh, uv, split);
    if (!r) continue;
    repairedNormals += r.repaired;
    meshes.push(r.data);
  }
  return { meshes, repairedNormals };
}

function buildPart(
  name: string,
  part: number,
  partOfTriangle: Uint32Array,
  mesh: TessellationLike,
  uv: UVTessellationLike | undefined,
  split: NormalTessellationLike | undefined,
): { data: GltfMeshData; repaired: number } | null {
  const T = mesh.triangles,
    U = uv?.uvTriangles,
    S = split?.normalTriangles;
  const nT = T.length / 3;
  const nOut = mesh.positions.length / 3;
  // Weld: per position vertex a short chain of (uv index, normal index → glTF vertex) entries.
  const head = new Int32Array(nOut).fill(-1);
  let next = new Int32Array(1024),
    keyUV = new Uint32Array(1024),
    keyNormal = new Uint32Array(1024),
    keyPos = new Uint32Array(1024);
  let n = 0;
  let triCount = 0;
  for (let t = 0; t < nT; t++) if (partOfTriangle[t] === part) triCount++;
  if (triCount === 0) return null;
  const indices = new Uint32Array(3 * triCount);
  let w = 0;
  for (let t = 0; t < nT; t++) {
    if (partOfTriangle[t] !== part) continue;
    for (let c = 0; c < 3; c++) {
      const p = T[3 * t + c]!;
      const q = U ? U[3 * t + c]! : 0;
      const r = S ? S[3 * t + c]! : p;
      let e = head[p]!;
      while (e >= 0 && (keyUV[e] !== q || keyNormal[e] !== r)) e = next[e]!;
      if (e < 0) {
        if (n === next.length) {
          const grow = <A extends Int32Array | Uint32Array>(a: A): A => {
            const b = new (a.constructor as new (n: number) => A)(a.length * 2);
            b.set(a);
            return b;
          };
          next = grow(next);
          keyUV = grow(keyUV);
          keyNormal = grow(keyNormal);
          keyPos = grow(keyPos);
        }
        e = n++;
        keyUV[e] = q;
        keyNormal[e] = r;
        keyPos[e] = p;
        next[e] = head[p]!;
        head[p] = e;
      }
      indices[w++] = e;
    }
  }
  const P = mesh.positions,
    N = split ? split.normals : mesh.normals;
  const positions = new Float32Array(3 * n);
  const normals = new Float32Array(3 * n);
  const uvs = uv ? new Float32Array(2 * n) : undefined;
  let bad: number[] | null = null;
  for (let e = 0; e < n; e++) {
    const p = keyPos[e]!;
    for (let k = 0; k < 3; k++) positions[3 * e + k] = P[3 * p + k]!;
    const r = keyNormal[e]!;
    const nx = N[3 * r]!,
      ny = N[3 * r + 1]!,
      nz = N[3 * r + 2]!;
    const len = Math.hypot(nx, ny, nz);
    if (!(len > 1e-12) || !Number.isFinite(len)) (bad ??= []).push(e);
    else {
      normals[3 * e] = nx / len;
      normals[3 * e + 1] = ny / len;
      normals[3 * e + 2] = nz / len;
    }
    if (uvs) {
      const q = keyUV[e]!;
      uvs[2 * e] = uv!.uvs[2 * q]!;
      uvs[2 * e + 1] = 1 - uv!.uvs[2 * q + 1]!;
    }
  }
  const repaired = bad ? repairNormals(bad, positions, normals, indices) : 0;
  return {
    data: { name, positions, normals, ...(uvs ? { uvs } : {}), indices: n <= 65535 ? Uint16Array.from(indices) : indices },
    repaired,
  };
}

/** Undefined normals (degenerate limit points) become the area-weighted average of their triangles' normals. */
function repairNormals(bad: number[], positions: Float32Array, normals: Float32Array, indices: Uint32Array): number {
  const isBad = new Uint8Array(positions.length / 3);
  for (const e of bad) isBad[e] = 1;
  const acc = new Float64Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const a = indices[t]!,
      b = indices[t + 1]!,
      c = indices[t + 2]!;
    if (!(isBad[a] || isBad[b] || isBad[c])) continue;
    const ux = positions[3 * b]! - positions[3 * a]!,
      uy = positions[3 * b + 1]! - positions[3 * a + 1]!,
      uz = positions[3 * b + 2]! - positions[3 * a + 2]!;
    const vx = positions[3 * c]! - positions[3 * a]!,
      vy = positions[3 * c + 1]! - positions[3 * a + 1]!,
      vz = positions[3 * c + 2]! - positions[3 * a + 2]!;
    const nx = uy * vz - uz * vy,
      ny = uz * vx - ux * vz,
      nz = ux * vy - uy * vx;
    for (const v of [a, b, c]) {
      acc[3 * v] += nx;
      acc[3 * v + 1] += ny;
      acc[3 * v + 2] += nz;
    }
  }
  for (const e of bad) {
    let x = acc[3 * e]!,
      y = acc[3 * e + 1]!,
      z = acc[3 * e + 2]!;
    let len = Math.hypot(x, y, z);
    if (!(len > 0)) {
      // No area around it either: any unit vector keeps the file valid; +z.
      x = 0;
      y = 0;
      z = 1;
      len = 1;
    }
    normals[3 * e] = x / len;
    normals[3 * e + 1] = y / len;
    normals[3 * e + 2] = z / len;
  }
  return bad.length;
}

/** The glTF document: one scene, a node and a mesh per part, one default material. */
export function gltfDocument(meshes: GltfMeshData[], options: GltfOptions = {}): Document {
  if (meshes.length === 0) throw new CcError('option', 'nothing to write: the tessellation has no triangles');
  const doc = new Document();
  doc.getRoot().getAsset().generator = options.generator ?? 'ccsubdiv';
  const buffer = doc.createBuffer('buffer');
  const material = doc.createMaterial('default').setBaseColorFactor([0.8, 0.8, 0.8, 1]).setMetallicFactor(0).setRoughnessFactor(0.5);
  const scene = doc.createScene('scene');
  doc.getRoot().setDefaultScene(scene);
  for (const m of meshes) {
    const prim = doc
      .createPrimitive()
      .setAttribute('POSITION', doc.createAccessor(`${m.name} positions`).setType('VEC3').setArray(m.positions).setBuffer(buffer))
      .setAttribute('NORMAL', doc.createAccessor(`${m.name} normals`).setType('VEC3').setArray(m.normals).setBuffer(buffer))
      .setIndices(doc.createAccessor(`${m.name} indices`).setType('SCALAR').setArray(m.indices).setBuffer(buffer))
      .setMaterial(material);
    if (m.uvs) prim.setAttribute('TEXCOORD_0', doc.createAccessor(`${m.name} uvs`).setType('VEC2').setArray(m.uvs).setBuffer(buffer));
    const gm = doc.createMesh(m.name).addPrimitive(prim);
    scene.addChild(doc.createNode(m.name).setMesh(gm));
  }
  return doc;
}

/** A `.glb` file's bytes. */
export async function writeGlb(meshes: GltfMeshData[], options: GltfOptions = {}): Promise<Uint8Array> {
  return new WebIO().writeBinary(gltfDocument(meshes, options));
}

/**
 * A `.gltf` file's JSON text and its one binary buffer, which the JSON names `binName` (a
 * file name beside it).
 */
export async function writeGltf(
  meshes: GltfMeshData[],
  binName: string,
  options: GltfOptions = {},
): Promise<{ json: string; bin: Uint8Array }> {
  const doc = gltfDocument(meshes, options);
  doc.getRoot().listBuffers()[0]!.setURI(binName);
  const { json, resources } = await new WebIO().writeJSON(doc);
  const bin = resources[binName];
  if (!bin) throw new Error(`glTF writer did not produce the buffer ${binName}`);
  return { json: JSON.stringify(json, null, 1), bin };
}
