/**
 * Uniform tessellation of the limit surface on the CPU: every ptex face of a quad as a K×K
 * grid, every ptex face of a triangle or n-gon as a (K/2)×(K/2) grid (so the spacing along
 * a shared cage edge is the same on both sides), quads split into two triangles.
 *
 * Vertices on cage vertices, cage edges and the spokes inside n-gons are created once and
 * shared by every ptex face that touches them, so the indexed output of a closed cage is a
 * closed 2-manifold without any welding. Faces without a surface (holes) emit nothing.
 */
import { CcError } from '../mesh/errors.js';
import type { LimitEvaluator } from '../eval/limit.js';
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';

export interface Tessellation {
  /** x, y, z per vertex. */
  positions: Float64Array;
  /** Unit normal per vertex. */
  normals: Float64Array;
  /** Three vertex indices per triangle, counter-clockwise. */
  triangles: Uint32Array;
}

export function tessellateUniform(plan: Plan, base: Level, evaluator: LimitEvaluator, segments: number): Tessellation {
  const K = segments;
  if (!Number.isInteger(K) || K < 1 || K > 1024) throw new CcError('option', `segments must be an integer from 1 to 1024, got ${segments}`);
  const hasNonQuads = plan.faceKind.some((_, f) => base.faceOffsets[f + 1]! - base.faceOffsets[f]! !== 4);
  if (hasNonQuads && K % 2 !== 0) {
    throw new CcError('option', `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K}`);
  }
  const ids = new Map<string, number>();
  const positions: number[] = [];
  const normals: number[] = [];
  const triangles: number[] = [];
  const sample = new Float64Array(12);

  const vertex = (key: string, ptex: number, u: number, v: number): number => {
    let id = ids.get(key);
    if (id === undefined) {
      id = positions.length / 3;
      ids.set(key, id);
      evaluator.evaluate(ptex, u, v, sample);
      positions.push(sample[0]!, sample[1]!, sample[2]!);
      normals.push(sample[9]!, sample[10]!, sample[11]!);
    }
    return id;
  };
  // A sample t/K along cage edge e, counted from the edge's first vertex.
  const edgeKey = (e: number, from: number, t: number): string => {
    const first = base.edgeVertices[2 * e] === from;
    const s = first ? t : K - t;
    if (s === 0) return `v${base.edgeVertices[2 * e]}`;
    if (s === K) return `v${base.edgeVertices[2 * e + 1]}`;
    return `e${e}:${s}`;
  };

  const nF = base.numFaces;
  for (let f = 0; f < nF; f++) {
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    const p0 = plan.facePtexOffset[f]!;
    if (plan.regionKind[plan.ptexRegionOffset[p0]!] === 0 && n === 4) continue; // a hole
    const corner = (k: number) => base.faceVertices[o + (k % n)]!;
    const edge = (k: number) => base.faceEdges[o + ((k + n) % n)]!;
    if (n === 4) {
      const grid = new Int32Array((K + 1) * (K + 1));
      for (let j = 0; j <= K; j++) {
        for (let i = 0; i <= K; i++) {
          let key: string;
          if (j === 0) key = edgeKey(edge(0), corner(0), i);
          else if (i === K) key = edgeKey(edge(1), corner(1), j);
          else if (j === K) key = edgeKey(edge(2), corner(2), K - i);
          else if (i === 0) key = edgeKey(edge(3), corner(3), K - j);
          else key = `f${f}:${i},${j}`;
          grid[j * (K + 1) + i] = vertex(key, p0, i / K, j / K);
        }
      }
      emitGrid(grid, K, triangles);
    } else {
      const M = K / 2;
      for (let c = 0; c < n; c++) {
        const ptex = p0 + c;
        if (plan.regionKind[plan.ptexRegionOffset[ptex]!] === 0) continue;
        const grid = new Int32Array((M + 1) * (M + 1));
        for (let j = 0; j <= M; j++) {
          for (let i = 0; i <= M; i++) {
            let key: string;
            if (i === M && j === M) key = `c${f}`;
            else if (j === 0) key = edgeKey(edge(c), corner(c), i); // along cage edge c, from corner c
            else if (i === 0) key = edgeKey(edge(c - 1), corner(c), j); // along cage edge c−1, from corner c
            else if (i === M) key = `s${f}:${c}:${j}`; // spoke from the midpoint of edge c to the centre
            else if (j === M) key = `s${f}:${(c + n - 1) % n}:${i}`; // spoke from the midpoint of edge c−1
            else key = `f${f}:${c}:${i},${j}`;
            grid[j * (M + 1) + i] = vertex(key, ptex, i / M, j / M);
          }
        }
        emitGrid(grid, M, triangles);
      }
    }
  }
  return { positions: Float64Array.from(positions), normals: Float64Array.from(normals), triangles: Uint32Array.from(triangles) };
}

function emitGrid(grid: Int32Array, K: number, out: number[]): void {
  for (let j = 0; j < K; j++) {
    for (let i = 0; i < K; i++) {
      const a = grid[j * (K + 1) + i]!;
      const b = grid[j * (K + 1) + i + 1]!;
      const c = grid[(j + 1) * (K + 1) + i + 1]!;
      const d = grid[(j + 1) * (K + 1) + i]!;
      out.push(a, b, c, a, c, d);
    }
  }
}
