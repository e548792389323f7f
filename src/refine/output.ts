/**
 * A refined level as a cage again (for writing OBJ files): the faces with a surface, and their
 * refined UVs when the UV cage's refinement (refine/faceVarying.ts `refineUV`) is given.
 */
import { type Cage, makeCage } from '../mesh/cage.js';
import { isSharp } from '../rules/crease.js';
import type { UniformRefinement } from './uniform.js';

/**
 * The cage of refinement level L: faces with a surface (holes dropped), the vertices they
 * use (renumbered in order of first use), the sharpness that remains as crease/corner tags
 * and the options as tags. Without holes (and with boundary edge-only or edge-and-corner)
 * the written file describes the same limit surface as the input. Where faces were dropped,
 * their edges become boundaries of the written mesh, so its surface differs near them.
 */
export function refinedCage(r: UniformRefinement, level: number, uv?: UniformRefinement): Cage {
  const lv = r.levels[level]!;
  const P = r.positions[level]!;
  const remap = new Int32Array(lv.numVertices).fill(-1);
  const faces: number[][] = [];
  let nUsed = 0;
  for (let f = 0; f < lv.numFaces; f++) {
    if (lv.faceHole[f]) continue;
    const face: number[] = [];
    for (let k = lv.faceOffsets[f]!; k < lv.faceOffsets[f + 1]!; k++) {
      const v = lv.faceVertices[k]!;
      if (remap[v]! < 0) remap[v] = nUsed++;
      face.push(remap[v]!);
    }
    faces.push(face);
  }
  const positions = new Float64Array(nUsed * 3);
  for (let v = 0; v < lv.numVertices; v++) {
    const m = remap[v]!;
    if (m >= 0) positions.set(P.subarray(3 * v, 3 * v + 3), 3 * m);
  }
  const creaseVertices: number[] = [];
  const creaseSharpness: number[] = [];
  for (let e = 0; e < lv.numEdges; e++) {
    const s = lv.edgeSharpness[e]!;
    const faceCount = lv.edgeFaceOffsets[e + 1]! - lv.edgeFaceOffsets[e]!;
    // Boundary and non-manifold edges are sharp by rule; only interior tagged sharpness is written.
    if (!isSharp(s) || faceCount < 2 || lv.edgeNonManifold[e]) continue;
    const a = remap[lv.edgeVertices[2 * e]!]!;
    const b = remap[lv.edgeVertices[2 * e + 1]!]!;
    if (a < 0 || b < 0) continue;
    creaseVertices.push(a, b);
    creaseSharpness.push(s);
  }
  const cornerVertices: number[] = [];
  const cornerSharpness: number[] = [];
  for (let v = 0; v < lv.numVertices; v++) {
    if (isSharp(lv.vertexSharpness[v]!) && remap[v]! >= 0) {
      cornerVertices.push(remap[v]!);
      cornerSharpness.push(lv.vertexSharpness[v]!);
    }
  }
  // Refined UVs (refineUV of the cage's UV cage, same faces): the UV-cage vertices the written faces use.
  let uvExtra: { uvs?: Float64Array; faceUVs?: Uint32Array } = {};
  if (uv) {
    const ul = uv.levels[level]!;
    const UP = uv.positions[level]!;
    const uvRemap = new Int32Array(ul.numVertices).fill(-1);
    const faceUVs: number[] = [];
    const uvs: number[] = [];
    for (let f = 0; f < lv.numFaces; f++) {
      if (lv.faceHole[f]) continue;
      for (let k = ul.faceOffsets[f]!; k < ul.faceOffsets[f + 1]!; k++) {
        const w = ul.faceVertices[k]!;
        if (uvRemap[w]! < 0) {
          uvRemap[w] = uvs.length / 2;
          uvs.push(UP[3 * w]!, UP[3 * w + 1]!);
        }
        faceUVs.push(uvRemap[w]!);
      }
    }
    uvExtra = { uvs: Float64Array.from(uvs), faceUVs: Uint32Array.from(faceUVs) };
  }
  return makeCage(positions, faces, {
    ...uvExtra,
    creaseVertices: Uint32Array.from(creaseVertices),
    creaseSharpness: Float32Array.from(creaseSharpness),
    cornerVertices: Uint32Array.from(cornerVertices),
    cornerSharpness: Float32Array.from(cornerSharpness),
    options: r.options,
  });
}
