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
 * The fixed tessellation at the same accuracy as an adaptive one (`ccsubdiv bench --mode both`):
 * the smallest K (a multiple of `step`: 2 where the cage has non-quads) whose largest on-screen
 * error (screenError, same view) is at most `adaptiveMax` — doubling, then halving the interval
 * (the error falls with K) — with that error, or null when even K = 64 is less accurate.
 */
export function matchingFixedK(
  evaluator: SurfaceEvaluator,
  plan: Plan,
  base: Level,
  view: ScreenErrorOptions,
  adaptiveMax: number,
  step: number,
): { segments: number; maxPx: number } | null {
  const errors = new Map<number, number>();
  const fixedMax = (k: number) => {
    if (!errors.has(k)) errors.set(k, screenError(evaluator, domainTriangles(plan, base, { segments: k }), view).max);
    return errors.get(k)!;
  };
  let hi = step;
  while (hi < 64 && fixedMax(hi) > adaptiveMax) hi *= 2;
  let lo = hi / 2;
  if (fixedMax(hi) <= adaptiveMax) {
    while (hi - lo > step) {
      const mid = lo + step * Math.floor((hi - lo) / (2 * step));
      if (fixedMax(mid) <= adaptiveMax) hi = mid;
      else lo = mid;
    }
  }
  return fixedMax(hi) <= adaptiveMax ? { segments: hi, maxPx: fixedMax(hi) } : null;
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

/** A tessellation's output with the (ptex, u, v) each vertex was evaluated at (−1: none recorded). */
export interface LocatedMesh {
  positions: Float64Array;
  triangles: Uint32Array;
  ptex: Int32Array;
  uv: Float64Array;
}

/**
 * Runs a tessellator with an evaluator that records every (ptex, u, v) it is asked for, and
 * gives each output vertex the parameters whose limit point it holds (matched by position, bit
 * for bit: the writers store the evaluator's doubles). Nothing of the tessellator's pattern is
 * used — only what it evaluated and what it wrote; a vertex the writer did not take from the
 * evaluator keeps ptex −1 and is located by `meshScreenError` from its triangle's other corners.
 */
export function locatedTessellation<T extends { positions: Float64Array; triangles: Uint32Array }>(
  evaluator: SurfaceEvaluator,
  run: (recording: SurfaceEvaluator) => T,
): { tess: T; mesh: LocatedMesh } {
  const calls = new Map<string, [number, number, number]>();
  const tess = run({
    evaluate(ptex, u, v, out) {
      const ok = evaluator.evaluate(ptex, u, v, out);
      if (ok) calls.set(`${out[0]},${out[1]},${out[2]}`, [ptex, u, v]);
      return ok;
    },
  });
  const n = tess.positions.length / 3;
  const ptex = new Int32Array(n).fill(-1);
  const uv = new Float64Array(2 * n);
  const P = tess.positions;
  for (let i = 0; i < n; i++) {
    const c = calls.get(`${P[3 * i]},${P[3 * i + 1]},${P[3 * i + 2]}`);
    if (c) (ptex[i] = c[0]), (uv[2 * i] = c[1]), (uv[2 * i + 1] = c[2]);
  }
  return { tess, mesh: { positions: tess.positions, triangles: tess.triangles, ptex, uv } };
}

/** Gauss-Newton for the (u, v) ∈ [0,1]² of ptex face p whose limit point is nearest x, from (u0, v0); returns |S(u, v) − x|. */
function invert(ev: SurfaceEvaluator, p: number, x: ArrayLike<number>, u0: number, v0: number, at: Float64Array, s: Float64Array): number {
  let u = u0;
  let v = v0;
  let best = Number.POSITIVE_INFINITY;
  for (let it = 0; it < 40; it++) {
    if (!ev.evaluate(p, u, v, s)) return Number.POSITIVE_INFINITY;
    const r0 = s[0]! - x[0]!;
    const r1 = s[1]! - x[1]!;
    const r2 = s[2]! - x[2]!;
    const d = Math.hypot(r0, r1, r2);
    if (d < best) (best = d), (at[0] = u), (at[1] = v);
    else if (it > 0) break; // not improving: keep the best
    const a = s[3]! * s[3]! + s[4]! * s[4]! + s[5]! * s[5]!;
    const b = s[3]! * s[6]! + s[4]! * s[7]! + s[5]! * s[8]!;
    const c = s[6]! * s[6]! + s[7]! * s[7]! + s[8]! * s[8]!;
    const gu = r0 * s[3]! + r1 * s[4]! + r2 * s[5]!;
    const gv = r0 * s[6]! + r1 * s[7]! + r2 * s[8]!;
    const damp = 1e-12 * (a + c) + 1e-300;
    const det = (a + damp) * (c + damp) - b * b;
    if (!(det > 0)) break;
    const du = -((c + damp) * gu - b * gv) / det;
    const dv = -((a + damp) * gv - b * gu) / det;
    const nu = Math.min(1, Math.max(0, u + du));
    const nv = Math.min(1, Math.max(0, v + dv));
    if (Math.abs(nu - u) + Math.abs(nv - v) < 1e-15) break;
    (u = nu), (v = nv);
  }
  return best;
}

/** Barycentric sites per triangle: corners, edge midpoints, centroid, and the three (4, 1, 1)/6 points. */
const SITES = [
  [1, 0, 0],
  [0, 1, 0],
  [0, 0, 1],
  [0.5, 0.5, 0],
  [0, 0.5, 0.5],
  [0.5, 0, 0.5],
  [1 / 3, 1 / 3, 1 / 3],
  [4 / 6, 1 / 6, 1 / 6],
  [1 / 6, 4 / 6, 1 / 6],
  [1 / 6, 1 / 6, 4 / 6],
] as const;

/**
 * On-screen error of a tessellation's actual output against a reference evaluator of the limit
 * surface (issue 26 item 3: independent of `domainTriangles` and of the tessellator's pattern).
 * Every output triangle is put in one ptex face's (u, v): the face of one of its corners whose
 * limit surface holds all three (a corner recorded on another face — a neighbour's edge sample,
 * an n-gon's centre — is found on it by Gauss-Newton from the other corners and the domain's
 * corners). At ten barycentric sites (corners, edge midpoints, centroid, (4, 1, 1)/6) the
 * triangle's point and the reference surface at the same barycentric (u, v) are projected, and
 * their distance in pixels is the error there — at the corners it is how far the written
 * vertex is off the surface. `unlocated` counts triangles none of whose corners was recorded.
 */
export function meshScreenError(
  reference: SurfaceEvaluator,
  mesh: LocatedMesh,
  o: ScreenErrorOptions,
): { max: number; mean: number; samples: number; unlocated: number; worst: number } {
  const m = o.viewProjection;
  const pix = (x: number, y: number, z: number, out: Float64Array): boolean => {
    const cx = m[0]! * x + m[4]! * y + m[8]! * z + m[12]!;
    const cy = m[1]! * x + m[5]! * y + m[9]! * z + m[13]!;
    const cw = m[3]! * x + m[7]! * y + m[11]! * z + m[15]!;
    if (!(cw > 1e-9) || Math.abs(cx) > 1.1 * cw || Math.abs(cy) > 1.1 * cw) return false;
    out[0] = ((cx / cw) * 0.5 + 0.5) * o.width;
    out[1] = (0.5 - (cy / cw) * 0.5) * o.height;
    return true;
  };
  const { positions: X, triangles: T, ptex, uv } = mesh;
  const s = new Float64Array(12);
  const at = new Float64Array(2);
  const cu = new Float64Array(3);
  const cv = new Float64Array(3);
  const best = new Float64Array(6);
  const ps = new Float64Array(2);
  const pl = new Float64Array(2);
  const x = new Float64Array(3);
  let max = 0;
  let sum = 0;
  let count = 0;
  let unlocated = 0;
  let worst = -1;
  /** (vertex, ptex face) → (u, v, residual) found by Gauss-Newton. */
  const located = new Map<number, [number, number, number]>();
  const cornersDone = new Set<number>();
  // Per vertex, the ptex faces its triangles' corners were recorded on: where a triangle's own
  // corners name no face that holds it (all three recorded on neighbours: the cell at a cube's
  // corner), the faces around them do.
  const around: number[][] = [];
  const aroundOf = (v: number): number[] => {
    let a = around[v];
    if (!a) around[v] = a = [];
    return a;
  };
  for (let t = 0; t < T.length; t += 3) {
    for (let q = 0; q < 3; q++) {
      const a = aroundOf(T[t + q]!);
      for (let w = 0; w < 3; w++) {
        const p = ptex[T[t + w]!]!;
        if (p >= 0 && !a.includes(p)) a.push(p);
      }
    }
  }
  for (let t = 0; t < T.length; t += 3) {
    // The ptex face: among the corners' own faces, the one that holds all three corners best,
    // the face of two corners first (a triangle lies in one face: it holds them to rounding).
    let face = -1;
    let faceResidual = Number.POSITIVE_INFINITY;
    const p0 = ptex[T[t]!]!;
    const p1 = ptex[T[t + 1]!]!;
    const p2 = ptex[T[t + 2]!]!;
    // Distinct candidates, the majority first.
    const order =
      p1 === p2 && p1 !== p0
        ? [p1, p0]
        : p0 === p1 || p0 === p2
          ? p0 === p1 && p1 === p2
            ? [p0]
            : [p0, p0 === p1 ? p2 : p1]
          : [p0, p1, p2];
    const tol = 1e-9 * (1 + Math.hypot(X[3 * T[t]!]!, X[3 * T[t]! + 1]!, X[3 * T[t]! + 2]!));
    const corners = order.length;
    // A face that holds all three corners (to rounding) with the smallest (u, v) triangle: where
    // the surface folds over itself (catmark_val2_foldover), a corner of a neighbouring sub-face
    // is also on this one's other sheet, far away in (u, v) — a triangle across the fold, not the
    // small one the tessellation wrote in its own domain.
    let faceSpread = Number.POSITIVE_INFINITY;
    for (let j = 0; j < corners || faceResidual > tol; j++) {
      // None of the corners' own faces holds the triangle: then the faces around its corners.
      if (j === corners) for (let q = 0; q < 3; q++) for (const p of around[T[t + q]!]!) if (!order.includes(p)) order.push(p);
      if (j >= order.length) break;
      const p = order[j]!;
      if (p < 0) continue;
      let residual = 0;
      for (let q = 0; q < 3; q++) {
        const vq = T[t + q]!;
        if (ptex[vq] === p) {
          (cu[q] = uv[2 * vq]!), (cv[q] = uv[2 * vq + 1]!);
          continue;
        }
        const key = vq * 0x100000000 + p;
        const known = located.get(key);
        // Reused only near this triangle: a face that repeats a vertex has it at two corners.
        let near = -1;
        for (let w = 0; w < 3 && near < 0; w++) if (ptex[T[t + w]!] === p) near = T[t + w]!;
        if (known && Math.max(Math.abs(known[0] - uv[2 * near]!), Math.abs(known[1] - uv[2 * near + 1]!)) <= 0.25) {
          (cu[q] = known[0]), (cv[q] = known[1]), (residual = Math.max(residual, known[2]));
          continue;
        }
        // Start from each corner recorded on p and from the domain's corners; keep the nearest.
        let r = Number.POSITIVE_INFINITY;
        const xq = X.subarray(3 * vq, 3 * vq + 3);
        const starts: number[] = [];
        for (let w = 0; w < 3; w++) if (ptex[T[t + w]!] === p) starts.push(uv[2 * T[t + w]!]!, uv[2 * T[t + w]! + 1]!);
        starts.push(0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5);
        const tol = 1e-9 * (1 + Math.hypot(xq[0]!, xq[1]!, xq[2]!));
        for (let i = 0; i < starts.length && r > tol; i += 2) {
          const d = invert(reference, p, xq, starts[i]!, starts[i + 1]!, at, s);
          if (d < r) (r = d), (cu[q] = at[0]!), (cv[q] = at[1]!);
        }
        residual = Math.max(residual, r);
        located.set(key, [cu[q]!, cv[q]!, r]);
      }
      const spread = Math.max(
        Math.abs(cu[0]! - cu[1]!),
        Math.abs(cu[1]! - cu[2]!),
        Math.abs(cu[2]! - cu[0]!),
        Math.abs(cv[0]! - cv[1]!),
        Math.abs(cv[1]! - cv[2]!),
        Math.abs(cv[2]! - cv[0]!),
      );
      const holds = residual <= tol;
      if (holds ? !(faceResidual <= tol) || spread < faceSpread : residual < faceResidual) {
        faceResidual = residual;
        faceSpread = spread;
        face = p;
        best.set([cu[0]!, cu[1]!, cu[2]!, cv[0]!, cv[1]!, cv[2]!]);
      }
    }
    if (face < 0) {
      unlocated++;
      continue;
    }
    for (let site = 0; site < SITES.length; site++) {
      const [a, b, c] = SITES[site]!;
      if (site < 3) {
        // A corner: how far the written vertex is off the surface, once per vertex and face.
        const key = T[t + site]! * 0x100000000 + face;
        if (cornersDone.has(key)) continue;
        cornersDone.add(key);
      }
      const u = a * best[0]! + b * best[1]! + c * best[2]!;
      const v = a * best[3]! + b * best[4]! + c * best[5]!;
      if (!reference.evaluate(face, Math.min(1, Math.max(0, u)), Math.min(1, Math.max(0, v)), s)) continue;
      for (let q = 0; q < 3; q++) x[q] = a * X[3 * T[t]! + q]! + b * X[3 * T[t + 1]! + q]! + c * X[3 * T[t + 2]! + q]!;
      if (!pix(s[0]!, s[1]!, s[2]!, ps) || !pix(x[0]!, x[1]!, x[2]!, pl)) continue;
      const d = Math.hypot(ps[0]! - pl[0]!, ps[1]! - pl[1]!);
      if (d > max) (max = d), (worst = t / 3);
      sum += d;
      count++;
    }
  }
  return { max, mean: count ? sum / count : 0, samples: count, unlocated, worst };
}
