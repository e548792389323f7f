/**
 * How far a tessellation is from the limit surface on screen: every output triangle in the
 * (ptex, u, v) of its own domain (the patterns of uniform.ts and adaptive.ts, rebuilt here in
 * parameter space), and the largest projected distance, over each triangle's centroid and edge
 * midpoints, between the limit surface there and the triangle's linear interpolation of its
 * corners' limit points. This is the error `errorPx` bounds (docs/adaptive.md); used by the
 * tests and by bench/adaptive.mjs.
 */
import type { Plan } from '../plan/plan.js';
import type { Level } from '../topology/level.js';
import type { AdaptiveFactors } from './adaptive.js';

/** Anything that evaluates the limit surface: LimitEvaluator or DescentEvaluator. */
export interface SurfaceEvaluator {
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean;
}

/** Nine numbers per triangle: (ptex, u, v) of its three corners, in output order. */
export function domainTriangles(plan: Plan, base: Level, tess: { factors: AdaptiveFactors } | { segments: number }): Float64Array {
  const out: number[] = [];
  const push = (p: number, u: number, v: number) => out.push(p, u, v);
  const grid = (ptex: number, K: number) => {
    for (let j = 0; j < K; j++) {
      for (let i = 0; i < K; i++) {
        push(ptex, i / K, j / K), push(ptex, (i + 1) / K, j / K), push(ptex, (i + 1) / K, (j + 1) / K);
        push(ptex, i / K, j / K), push(ptex, (i + 1) / K, (j + 1) / K), push(ptex, i / K, (j + 1) / K);
      }
    }
  };
  const domain = (ptex: number, m: number, sides: number[]) => {
    const P = (i: number, j: number) => push(ptex, i / m, j / m);
    for (let j = 1; j <= m - 2; j++) {
      for (let i = 1; i <= m - 2; i++) {
        P(i, j), P(i + 1, j), P(i + 1, j + 1);
        P(i, j), P(i + 1, j + 1), P(i, j + 1);
      }
    }
    for (let k = 0; k < 4; k++) {
      const sk = sides[k]!;
      const O = (a: number) =>
        k === 0
          ? push(ptex, a / sk, 0)
          : k === 1
            ? push(ptex, 1, a / sk)
            : k === 2
              ? push(ptex, (sk - a) / sk, 1)
              : push(ptex, 0, (sk - a) / sk);
      const I = (b: number) => (k === 0 ? P(b + 1, 1) : k === 1 ? P(m - 1, b + 1) : k === 2 ? P(m - 1 - b, m - 1) : P(1, m - 1 - b));
      let a = 0;
      let b = 0;
      while (a < sk || b < m - 2) {
        if (b === m - 2 || (a < sk && (a + 1) * m <= (b + 2) * sk)) {
          O(a), O(a + 1), I(b);
          a++;
        } else {
          O(a), I(b + 1), I(b);
          b++;
        }
      }
    }
  };
  for (let f = 0; f < base.numFaces; f++) {
    const p0 = plan.facePtexOffset[f]!;
    if (plan.regionKind[plan.ptexRegionOffset[p0]!] === 0) continue; // hole
    const o = base.faceOffsets[f]!;
    const n = base.faceOffsets[f + 1]! - o;
    if ('segments' in tess) {
      const K = tess.segments;
      if (n === 4) grid(p0, K);
      else for (let c = 0; c < n; c++) grid(p0 + c, K / 2);
      continue;
    }
    const F = tess.factors;
    const m = F.face[f]!;
    if (m === 0) continue; // culled
    const e = (k: number) => F.edge[base.faceEdges[o + ((k + n) % n)]!]!;
    if (n === 4) domain(p0, m, [e(0), e(1), e(2), e(3)]);
    else for (let c = 0; c < n; c++) domain(p0 + c, m, [e(c) / 2, m, m, e(c - 1) / 2]);
  }
  return Float64Array.from(out);
}

export interface ScreenErrorOptions {
  viewProjection: ArrayLike<number>;
  width: number;
  height: number;
}

/**
 * Max and mean on-screen distance (pixels) between the limit surface and the tessellation's
 * triangles (domainTriangles), at each triangle's centroid and edge midpoints; samples behind
 * the eye or outside the image (with a 10 % margin) are skipped.
 */
export function screenError(
  evaluator: SurfaceEvaluator,
  triangles: Float64Array,
  o: ScreenErrorOptions,
): { max: number; mean: number; samples: number } {
  const m = o.viewProjection;
  const s = new Float64Array(12);
  const corner = [new Float64Array(3), new Float64Array(3), new Float64Array(3)];
  const pix = (x: number, y: number, z: number): [number, number] | null => {
    const cx = m[0]! * x + m[4]! * y + m[8]! * z + m[12]!;
    const cy = m[1]! * x + m[5]! * y + m[9]! * z + m[13]!;
    const cw = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
    if (!(cw > 1e-9) || Math.abs(cx) > 1.1 * cw || Math.abs(cy) > 1.1 * cw) return null;
    return [((cx / cw) * 0.5 + 0.5) * o.width, (0.5 - (cy / cw) * 0.5) * o.height];
  };
  let max = 0;
  let sum = 0;
  let count = 0;
  const BARY = [
    [1 / 3, 1 / 3, 1 / 3],
    [0.5, 0.5, 0],
    [0, 0.5, 0.5],
    [0.5, 0, 0.5],
  ];
  for (let t = 0; t < triangles.length; t += 9) {
    const p = triangles[t]!;
    let ok = true;
    for (let k = 0; k < 3; k++) {
      ok = evaluator.evaluate(triangles[t + 3 * k]!, triangles[t + 3 * k + 1]!, triangles[t + 3 * k + 2]!, s) && ok;
      corner[k]!.set(s.subarray(0, 3));
    }
    if (!ok) continue;
    for (const [a, b, c] of BARY) {
      // Same ptex face for all three corners (a triangle lies in one domain).
      const u = a! * triangles[t + 1]! + b! * triangles[t + 4]! + c! * triangles[t + 7]!;
      const v = a! * triangles[t + 2]! + b! * triangles[t + 5]! + c! * triangles[t + 8]!;
      if (!evaluator.evaluate(p, u, v, s)) continue;
      const lin = [0, 1, 2].map((q) => a! * corner[0]![q]! + b! * corner[1]![q]! + c! * corner[2]![q]!);
      const ps = pix(s[0]!, s[1]!, s[2]!);
      const pl = pix(lin[0]!, lin[1]!, lin[2]!);
      if (!ps || !pl) continue;
      const d = Math.hypot(ps[0] - pl[0], ps[1] - pl[1]);
      max = Math.max(max, d);
      sum += d;
      count++;
    }
  }
  return { max, mean: count ? sum / count : 0, samples: count };
}
