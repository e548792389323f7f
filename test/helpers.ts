/** Shared test helpers (not a test file). */
import { expect } from 'vitest';
import { CcError } from '../src/mesh/errors.js';
import { type Level, faceSize } from '../src/topology/level.js';

/** The CcError thrown by `fn` (fails when nothing or something else is thrown). */
export function thrown(fn: () => unknown): CcError {
  try {
    fn();
  } catch (e) {
    expect(e).toBeInstanceOf(CcError);
    return e as CcError;
  }
  throw new Error('expected a CcError, nothing was thrown');
}

/**
 * Every back-reference of a level's incidence tables points where it claims: vertex → face
 * corners, vertex → edge ends, edge → face edges, face edges ↔ face vertices. Counts the
 * failures instead of asserting each one (levels have thousands of entries).
 */
export function expectConsistent(l: Level): void {
  const bad: string[] = [];
  const note = (s: string) => {
    if (bad.length < 5) bad.push(s);
  };
  expect(l.faceOffsets.length).toBe(l.numFaces + 1);
  expect(l.edgeVertices.length).toBe(2 * l.numEdges);
  expect(l.vertexFaceOffsets.length).toBe(l.numVertices + 1);
  expect(l.vertexEdgeOffsets.length).toBe(l.numVertices + 1);
  expect(l.edgeFaceOffsets.length).toBe(l.numEdges + 1);
  expect(l.vertexFaceOffsets[l.numVertices]).toBe(l.faceVertices.length);
  expect(l.vertexEdgeOffsets[l.numVertices]).toBe(2 * l.numEdges);
  expect(l.edgeFaceOffsets[l.numEdges]).toBe(l.faceVertices.length);
  for (let v = 0; v < l.numVertices; v++) {
    for (let k = l.vertexFaceOffsets[v]!; k < l.vertexFaceOffsets[v + 1]!; k++) {
      const f = l.vertexFaces[k]!;
      if (l.faceVertices[l.faceOffsets[f]! + l.vertexFaceCorner[k]!] !== v) note(`vertex ${v}: face ${f} corner`);
    }
    for (let k = l.vertexEdgeOffsets[v]!; k < l.vertexEdgeOffsets[v + 1]!; k++) {
      const e = l.vertexEdges[k]!;
      if (l.edgeVertices[2 * e + l.vertexEdgeEnd[k]!] !== v) note(`vertex ${v}: edge ${e} end`);
    }
  }
  for (let e = 0; e < l.numEdges; e++) {
    for (let k = l.edgeFaceOffsets[e]!; k < l.edgeFaceOffsets[e + 1]!; k++) {
      const f = l.edgeFaces[k]!;
      if (l.faceEdges[l.faceOffsets[f]! + l.edgeFaceEdge[k]!] !== e) note(`edge ${e}: face ${f} edge`);
    }
  }
  for (let f = 0; f < l.numFaces; f++) {
    const o = l.faceOffsets[f]!;
    const n = faceSize(l, f);
    for (let i = 0; i < n; i++) {
      const e = l.faceEdges[o + i]!;
      const a = l.faceVertices[o + i]!;
      const b = l.faceVertices[o + ((i + 1) % n)]!;
      const p = l.edgeVertices[2 * e]!;
      const q = l.edgeVertices[2 * e + 1]!;
      if (!((p === a && q === b) || (p === b && q === a))) note(`face ${f}: edge ${i} is ${p}–${q}, corners ${a}–${b}`);
    }
  }
  expect(bad).toEqual([]);
}

/** Length of the diagonal of the cage's bounding box (the scale conformance errors are relative to). */
export function bboxDiagonal(cage: { positions: Float64Array }): number {
  const p = cage.positions;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < p.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      lo[c] = Math.min(lo[c]!, p[i + c]!);
      hi[c] = Math.max(hi[c]!, p[i + c]!);
    }
  }
  return Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
}
