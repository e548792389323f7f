import { readFileSync } from 'node:fs';
import { test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { buildUVCage } from '../../src/refine/faceVarying.js';
import { buildTopology } from '../../src/topology/build.js';
import { buildPlan } from '../../src/plan/plan.js';
test('dbg', () => {
  const file = '/work/shared/meshes/opensubdiv/catmark_bishop.obj';
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const plan = buildPlan(cage);
  let f = 0; while (plan.facePtexOffset[f + 1]! <= 400) f++;
  const o = cage.faceOffsets[f]!, n = cage.faceOffsets[f + 1]! - o;
  console.log('face', f, 'n', n, 'ptex0', plan.facePtexOffset[f], 'verts', [...cage.faceVertices.subarray(o, o + n)], 'uvs', [...cage.faceUVs!.subarray(o, o + n)]);
  const uv = buildUVCage(cage, { mode: 'none' });
  const L = buildTopology(cage).level;
  const v = cage.faceVertices[o + 2]!;
  const U = buildTopology(uv.cage).level;
  const w = uv.cage.faceVertices[o + 2]!;
  console.log('mesh v', v, 'faces', L.vertexFaceOffsets[v + 1]! - L.vertexFaceOffsets[v]!, 'edges', L.vertexEdgeOffsets[v + 1]! - L.vertexEdgeOffsets[v]!, 'sharp', L.vertexSharpness[v]);
  for (let k = L.vertexFaceOffsets[v]!; k < L.vertexFaceOffsets[v + 1]!; k++) { const g = L.vertexFaces[k]!; console.log('  face', g, 'uv', cage.faceUVs![cage.faceOffsets[g]! + L.vertexFaceCorner[k]!], 'w', uv.cage.faceVertices[cage.faceOffsets[g]! + L.vertexFaceCorner[k]!]); }
  console.log('uv w', w, 'faces', U.vertexFaceOffsets[w + 1]! - U.vertexFaceOffsets[w]!, 'nm', U.vertexNonManifold[w], 'sharp', U.vertexSharpness[w], 'rule', U.vertexRule[w]);
  console.log(cage.uvs);
});
