/**
 * Hard edges: the normal split where the limit surface has more than one tangent plane at a
 * point — along infinitely sharp creases and at corner vertices — while the positions stay
 * shared (docs/limit.md, "Hard edges").
 *
 * The split is topological, like the UV seams of tess/uv.ts: the **normal cage** is the mesh's
 * level 0 with each cage vertex split into one vertex per *side* and the edges split where they
 * carry a crease, and the canonical layout (uniform.ts header) applied to it — evaluated with
 * the **mesh's** plan and evaluator — is the normal output: a second vertex array and a second
 * index stream, triangle for triangle and corner for corner the mesh's. Each normal-cage vertex
 * and edge is owned (evaluated) by the lowest non-hole face on its side, so each side's normal is
 * that side's one-sided limit normal (docs/limit.md, "One-sided limit normals at features").
 *
 * Sides of a cage vertex v (its face corners, grouped):
 * - a *corner* — infinite vertex sharpness (the corner tag, a boundary corner under
 *   edge-and-corner, non-manifold vertices) or three or more infinitely sharp edges (a boundary
 *   vertex with an infinitely sharp interior edge included) — is a cone point: every face
 *   corner is its own side;
 * - otherwise two face corners at v are on one side when they are joined, around v, through
 *   edges that are not infinitely sharp (sharpness < 10, manifold): a smooth vertex, a dart
 *   or a semisharp crease (smooth in the limit) has one side, an infinitely sharp crease
 *   through v (or a boundary vertex with no sharp interior edge) one per sector between the
 *   sharp edges.
 * Edges: an infinitely sharp (or non-manifold) edge gets one normal-cage edge per face corner,
 * from that face's side of its start to its side of its end; any other edge stays one edge
 * (the surface is smooth across its interior), recorded from its first face corner's ends.
 * Where an end of such an edge is split (a corner), the other face's side of that end is not
 * the recorded one — harmless: the layout only asks whether a face's corner k is the edge's
 * recorded start (uniform.ts, "t steps along edge(k) from corner k"), and a face that runs a
 * manifold edge the other way starts at the other end, which is not the recorded start either.
 *
 * Every normal-cage vertex lies on one mesh vertex and every normal-cage edge on one mesh edge,
 * so every normal output vertex lies on one mesh output vertex (the weld of tess/uvWeld.ts):
 * `weldNormals` makes one vertex per normal output vertex with the position copied from its
 * mesh vertex — bit-identical across a hard edge — and the normal of its side.
 */
import type { LimitEvaluator } from '../eval/limit.js';
import { CcError } from '../mesh/errors.js';
import type { Plan } from '../plan/plan.js';
import { isInfinite } from '../rules/crease.js';
import { type Level, invertCorners, ownersOf } from '../topology/level.js';
import { type AdaptiveFactors, tessellateAdaptive } from './adaptive.js';
import { type Tessellation, tessellateUniform } from './uniform.js';
import { uvFactors } from './uv.js';

/** The mesh's level 0 split into sides (header comment): a Level whose topology the tessellation layout reads. */
export interface NormalCage {
  /**
   * The normal cage: the mesh's faces in order over one vertex per (vertex, side). Its
   * connectivity is what the tessellation layout reads (faces, face edges, edge ends and faces);
   * a soft edge at a split end keeps one recorded end (header comment), and the sharpness and
   * rule arrays are copied from the mesh vertex and edge under each.
   */
  level: Level;
  /** The mesh vertex of each normal-cage vertex. */
  meshVertex: Uint32Array;
  /** The mesh edge of each normal-cage edge. */
  meshEdge: Uint32Array;
  /** Whether anything is split (false: the normal output is the mesh's own). */
  split: boolean;
}

/** The normals of a tessellation, split along hard edges: a second index stream like the UVs'. */
export interface NormalTessellation {
  /** Unit normal per normal vertex (x, y, z). */
  normals: Float64Array;
  /** Three normal-vertex indices per triangle, in the order of the mesh tessellation's triangles. */
  normalTriangles: Uint32Array;
}

/** Whether a cage edge is a hard edge: infinitely sharp (boundaries included) or non-manifold. */
export function isHardEdge(base: Level, e: number): boolean {
  return isInfinite(base.edgeSharpness[e]!) || base.edgeNonManifold[e] === 1;
}

/** Whether a cage vertex is a cone point: every face corner there has its own normal. */
export function isCornerVertex(base: Level, v: number): boolean {
  if (isInfinite(base.vertexSharpness[v]!) || base.vertexNonManifold[v] === 1) return true;
  let hard = 0;
  for (let k = base.vertexEdgeOffsets[v]!; k < base.vertexEdgeOffsets[v + 1]!; k++) if (isHardEdge(base, base.vertexEdges[k]!)) hard++;
  return hard >= 3;
}

/**
 * The normal cage of a level 0 (header comment). With `uv`, the UV cage of the same faces
 * (`buildUVPlan`'s level 0, corner for corner the mesh's): split along its seams too — the
 * **textured normal cage**, one vertex per (position, normal side, UV vertex), whose output is
 * the vertex set of the textured hard-edged output (`weldShadedUVs`). Two face corners at a
 * vertex are then one side only where a soft edge joins them whose UV is continuous at that
 * end, and a soft edge is split per face where its UV is not at either end (a seam), as a hard
 * one is. Each side is owned by the lowest face on it, which lies on the normal side it splits:
 * its normal is that side's one-sided limit normal.
 */
export function normalCage(base: Level, uv?: Level): NormalCage {
  const fo = base.faceOffsets;
  const fv = base.faceVertices;
  const fe = base.faceEdges;
  const nC = fv.length;
  if (uv && (uv.faceVertices.length !== nC || uv.numFaces !== base.numFaces))
    throw new CcError('option', `the UV cage has ${uv.faceVertices.length} face corners, the mesh ${nC}: build it from the same cage`);
  const uvOf = uv?.faceVertices;
  const faceOf = ownersOf(fo);
  const corner = new Uint8Array(base.numVertices);
  for (let v = 0; v < base.numVertices; v++) corner[v] = isCornerVertex(base, v) ? 1 : 0;

  // Union-find over face corners: two corners at v are one side when a soft edge at v joins them.
  const parent = new Uint32Array(nC);
  for (let k = 0; k < nC; k++) parent[k] = k;
  const find = (k: number): number => {
    while (parent[k] !== k) {
      parent[k] = parent[parent[k]!]!;
      k = parent[k]!;
    }
    return k;
  };
  /** The face corner at vertex u of the face holding local edge i at corner index c (faceVertices index). */
  const cornerAt = (c: number, u: number): number => {
    const f = faceOf[c]!;
    const n = fo[f + 1]! - fo[f]!;
    return fv[c] === u ? c : fo[f]! + ((c - fo[f]! + 1) % n);
  };
  /** Whether soft edge e (two faces) is a UV seam: its faces' UV vertices differ at one of its ends. */
  const seam = new Uint8Array(base.numEdges);
  for (let e = 0; e < base.numEdges; e++) {
    const a = base.edgeFaceOffsets[e]!;
    if (base.edgeFaceOffsets[e + 1]! - a !== 2 || isHardEdge(base, e)) continue;
    const c0 = fo[base.edgeFaces[a]!]! + base.edgeFaceEdge[a]!;
    const c1 = fo[base.edgeFaces[a + 1]!]! + base.edgeFaceEdge[a + 1]!;
    for (const u of [base.edgeVertices[2 * e]!, base.edgeVertices[2 * e + 1]!]) {
      const k0 = cornerAt(c0, u);
      const k1 = cornerAt(c1, u);
      if (uvOf && uvOf[k0] !== uvOf[k1]) {
        seam[e] = 1;
        continue;
      }
      if (corner[u]) continue;
      const r0 = find(k0);
      const r1 = find(k1);
      if (r0 !== r1) parent[Math.max(r0, r1)] = Math.min(r0, r1);
    }
  }

  // Sides numbered by mesh vertex, then by first corner (an unsplit cage keeps the mesh's numbers).
  const sideOfRoot = new Int32Array(nC).fill(-1);
  const sidesOf = new Uint32Array(base.numVertices + 1);
  for (let k = 0; k < nC; k++) {
    const r = find(k);
    if (sideOfRoot[r]! < 0) {
      sideOfRoot[r] = sidesOf[fv[k]! + 1]!++; // rank among v's sides, for now
    }
  }
  for (let v = 0; v < base.numVertices; v++) sidesOf[v + 1]! += sidesOf[v]!;
  const faceVertices = new Uint32Array(nC);
  for (let k = 0; k < nC; k++) faceVertices[k] = sidesOf[fv[k]!]! + sideOfRoot[find(k)]!;
  const meshVertexList = new Uint32Array(sidesOf[base.numVertices]!);
  for (let k = 0; k < nC; k++) meshVertexList[faceVertices[k]!] = fv[k]!;
  const numVertices = meshVertexList.length;
  const next = (k: number): number => {
    const f = faceOf[k]!;
    return fo[f]! + ((k - fo[f]! + 1) % (fo[f + 1]! - fo[f]!));
  };

  // Edges in order of first corner: a hard edge (or a seam) one per corner, a soft one whole.
  const faceEdges = new Uint32Array(nC).fill(0xffffffff);
  const edgeVerticesList: number[] = [];
  const meshEdgeList: number[] = [];
  for (let k = 0; k < nC; k++) {
    if (faceEdges[k] !== 0xffffffff) continue;
    const e = fe[k]!;
    const id = meshEdgeList.length;
    faceEdges[k] = id;
    edgeVerticesList.push(faceVertices[k]!, faceVertices[next(k)]!);
    meshEdgeList.push(e);
    if (isHardEdge(base, e) || seam[e]) continue;
    for (let q = base.edgeFaceOffsets[e]!; q < base.edgeFaceOffsets[e + 1]!; q++)
      faceEdges[fo[base.edgeFaces[q]!]! + base.edgeFaceEdge[q]!] = id;
  }
  const numEdges = meshEdgeList.length;
  const edgeVertices = Uint32Array.from(edgeVerticesList);
  const meshVertex = meshVertexList;
  const meshEdge = Uint32Array.from(meshEdgeList);

  const ef = invertCorners(numEdges, faceEdges);
  const vf = invertCorners(numVertices, faceVertices);
  const edgeEnds = new Uint32Array(2 * numEdges);
  for (let i = 0; i < 2 * numEdges; i++) edgeEnds[i] = edgeVertices[i]!;
  const ve = invertCorners(numVertices, edgeEnds);
  const level: Level = {
    numVertices,
    numFaces: base.numFaces,
    numEdges,
    faceOffsets: fo,
    faceVertices,
    faceEdges,
    edgeVertices,
    edgeFaceOffsets: ef.offsets,
    edgeFaces: Uint32Array.from(ef.corners, (c) => faceOf[c]!),
    edgeFaceEdge: Uint16Array.from(ef.corners, (c) => c - fo[faceOf[c]!]!),
    vertexFaceOffsets: vf.offsets,
    vertexFaces: Uint32Array.from(vf.corners, (c) => faceOf[c]!),
    vertexFaceCorner: Uint16Array.from(vf.corners, (c) => c - fo[faceOf[c]!]!),
    vertexEdgeOffsets: ve.offsets,
    vertexEdges: Uint32Array.from(ve.corners, (i) => i >> 1),
    vertexEdgeEnd: Uint8Array.from(ve.corners, (i) => i & 1),
    vertexOrdered: new Uint8Array(numVertices),
    edgeSharpness: Float32Array.from(meshEdge, (e) => base.edgeSharpness[e]!),
    vertexSharpness: Float32Array.from(meshVertex, (v) => base.vertexSharpness[v]!),
    vertexRule: Uint8Array.from(meshVertex, (v) => base.vertexRule[v]!),
    faceHole: base.faceHole,
    edgeNonManifold: Uint8Array.from(meshEdge, (e) => base.edgeNonManifold[e]!),
    vertexNonManifold: Uint8Array.from(meshVertex, (v) => base.vertexNonManifold[v]!),
  };
  let usedVertices = 0;
  for (let v = 0; v < base.numVertices; v++) if (sidesOf[v + 1]! > sidesOf[v]!) usedVertices++;
  const split = numVertices !== usedVertices || numEdges !== base.numEdges;
  return { level, meshVertex, meshEdge, split };
}

function toNormals(t: Tessellation): NormalTessellation {
  return { normals: t.normals, normalTriangles: t.triangles };
}

/** Normals of `tessellateUniform(plan, plan.base, evaluator, segments)`, split along hard edges. */
export function tessellateNormalsUniform(
  plan: Plan,
  normals: NormalCage,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  segments: number,
): NormalTessellation {
  return toNormals(tessellateUniform(plan, normals.level, evaluator, segments));
}

/** The mesh's adaptive factors on the normal cage's edges (each lies on one mesh edge). */
export function normalFactors(meshBase: Level, normals: NormalCage, factors: AdaptiveFactors): AdaptiveFactors {
  return uvFactors(meshBase, normals.level, factors);
}

/** Normals of `tessellateAdaptive(plan, plan.base, evaluator, factors)`, split along hard edges. */
export function tessellateNormalsAdaptive(
  plan: Plan,
  normals: NormalCage,
  evaluator: Pick<LimitEvaluator, 'evaluate'>,
  factors: AdaptiveFactors,
): NormalTessellation {
  return toNormals(tessellateAdaptive(plan, normals.level, evaluator, normalFactors(plan.base, normals, factors)));
}

/** Floats per hard-edged vertex: position (3), normal (3) — 24 bytes as float32. */
export const SHADED_VERTEX_FLOATS = 6;

/** One vertex per normal vertex (x, y, z, nx, ny, nz), indexed by the normal stream. */
export interface ShadedTessellation {
  vertices: Float32Array;
  indices: Uint32Array;
}

/**
 * The welded vertices of a tessellation and its split normals (`weldNormals` of the GPU pass,
 * on the CPU): normal vertex t takes the position of the mesh vertex under it and its own
 * normal. Throws when the two do not correspond (other triangle counts, an index out of range,
 * a normal vertex on two mesh vertices).
 */
export function weldNormals(mesh: Tessellation, normals: NormalTessellation): ShadedTessellation {
  const tri = mesh.triangles;
  const nTri = normals.normalTriangles;
  if (tri.length !== nTri.length)
    throw new CcError('option', `normal weld: the mesh has ${tri.length / 3} triangles, its normals ${nTri.length / 3}`);
  const nMesh = mesh.positions.length / 3;
  const nNormal = normals.normals.length / 3;
  const source = new Int32Array(nNormal).fill(-1);
  for (let c = 0; c < tri.length; c++) {
    const m = tri[c]!;
    const t = nTri[c]!;
    if (m >= nMesh || t >= nNormal)
      throw new CcError('option', `normal weld: triangle ${Math.floor(c / 3)} uses vertex ${m} of ${nMesh} and normal ${t} of ${nNormal}`);
    if (source[t] === -1) source[t] = m;
    else if (source[t] !== m)
      throw new CcError('option', `normal weld: normal ${t} lies on mesh vertices ${source[t]} and ${m} (triangle ${Math.floor(c / 3)})`);
  }
  const out = new Float32Array(SHADED_VERTEX_FLOATS * nNormal);
  for (let t = 0; t < nNormal; t++) {
    const m = source[t]!;
    if (m < 0) continue;
    const o = SHADED_VERTEX_FLOATS * t;
    for (let k = 0; k < 3; k++) {
      out[o + k] = mesh.positions[3 * m + k]!;
      out[o + 3 + k] = normals.normals[3 * t + k]!;
    }
  }
  return { vertices: out, indices: nTri.slice() };
}
