/** Shared test helpers (not a test file). */
import { deflateSync } from 'node:zlib';
import { expect } from 'vitest';
import { type Camera, bounds, frameCamera } from '../src/gpu/camera.js';
import type { Cage } from '../src/mesh/cage.js';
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

// ---- PNG files of any colour type, depth and row filter (a tiny encoder for the decoder's tests). ----

/** CRC-32 as PNG chunks use it (written here independently of src/image/png.ts). */
export function pngCrc32(b: Uint8Array): number {
  let c = 0xffffffff;
  for (const x of b) {
    c ^= x;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  return (c ^ 0xffffffff) >>> 0;
}
function pngChunk(type: string, data: Uint8Array): Buffer {
  const out = Buffer.alloc(12 + data.length);
  out.writeUInt32BE(data.length, 0);
  out.write(type, 4, 'latin1');
  Buffer.from(data).copy(out, 8);
  out.writeUInt32BE(pngCrc32(out.subarray(4, 8 + data.length)), 8 + data.length);
  return out;
}
/** A PNG of `samples` (channels × depth-bit values per pixel, row-major) with row filter `filter` on every row. */
export function makePng(w: number, h: number, color: number, depth: number, samples: number[], filter: number, interlace = 0): Uint8Array {
  const ch = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 }[color]!;
  const bpp = (ch * depth) / 8;
  const stride = w * bpp;
  const rows: number[][] = [];
  for (let y = 0; y < h; y++) {
    const r: number[] = [];
    for (let i = 0; i < w * ch; i++) {
      const s = samples[y * w * ch + i]!;
      if (depth === 16) r.push(s >> 8, s & 255);
      else r.push(s);
    }
    rows.push(r);
  }
  const raw: number[] = [];
  for (let y = 0; y < h; y++) {
    raw.push(filter);
    const cur = rows[y]!;
    const prev = y ? rows[y - 1]! : new Array<number>(stride).fill(0);
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? cur[i - bpp]! : 0;
      const b = prev[i]!;
      const c = i >= bpp ? prev[i - bpp]! : 0;
      const pa = Math.abs(b - c),
        pb = Math.abs(a - c),
        pc = Math.abs(a + b - 2 * c);
      const pred = [0, a, b, (a + b) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? b : c][filter]!;
      raw.push((cur[i]! - pred) & 255);
    }
  }
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr[8] = depth;
  ihdr[9] = color;
  ihdr[12] = interlace;
  return Buffer.concat([
    Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]),
    pngChunk('IHDR', ihdr),
    pngChunk('IDAT', deflateSync(Buffer.from(raw))),
    pngChunk('IEND', new Uint8Array(0)),
  ]);
}

/** A unit cube with the usual cross-shaped UV layout (14 vt, seams on 7 edges). */
export const UV_CUBE = `
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v -0.5 0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
vt 0.375 0
vt 0.625 0
vt 0.375 0.25
vt 0.625 0.25
vt 0.375 0.5
vt 0.625 0.5
vt 0.375 0.75
vt 0.625 0.75
vt 0.375 1
vt 0.625 1
vt 0.875 0
vt 0.875 0.25
vt 0.125 0
vt 0.125 0.25
f 1/1 2/2 4/4 3/3
f 3/3 4/4 6/6 5/5
f 5/5 6/6 8/8 7/7
f 7/7 8/8 2/10 1/9
f 2/2 8/11 6/12 4/4
f 7/13 1/1 3/3 5/14
`;

/**
 * A seeded camera on an orbit around the cage (the adaptive tests' "seeded cameras"): a
 * direction drawn uniformly on the sphere and a distance of 1.6–3.6 bounding radii, looking at
 * the box's centre, 45° field of view, framed for w × h.
 */
export function seededCamera(cage: Cage, seed: number, w: number, h: number): Camera {
  let x = seed * 7919 + 13;
  const rnd = () => (x = (x * 1103515245 + 12345) >>> 0) / 2 ** 32;
  const b = bounds(cage.positions);
  const c = [0, 1, 2].map((i) => (b.min[i]! + b.max[i]!) / 2) as [number, number, number];
  const r = 0.5 * Math.hypot(b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]);
  const th = 2 * Math.PI * rnd();
  const ph = Math.acos(2 * rnd() - 1);
  const d = r * (1.6 + 2 * rnd());
  return frameCamera(b.min, b.max, w, h, {
    eye: [c[0] + d * Math.sin(ph) * Math.cos(th), c[1] + d * Math.cos(ph), c[2] + d * Math.sin(ph) * Math.sin(th)],
    target: c,
    fovDeg: 45,
  });
}

/**
 * Under `make mutation` (vitest.mutation.config.ts sets CCSUBDIV_MUTATION=1) a loop over every
 * shared shape keeps only `sample`: each surviving mutant reruns every test that covers it, and
 * the full loops (every shape with UVs welded, every shape's adaptive error) cost minutes per
 * mutant. Elsewhere: `all`. Throws when the sample names something `all` lacks.
 */
export function mutationSample<T>(all: readonly T[], sample: readonly T[]): T[] {
  if (process.env.CCSUBDIV_MUTATION !== '1') return [...all];
  for (const s of sample) if (!all.includes(s)) throw new Error(`mutationSample: ${String(s)} is not in the list`);
  return all.filter((x) => sample.includes(x));
}
