/**
 * Uniform cubic B-spline weights, and the same for a curve segment whose end vertices carry
 * a crease: smooth (0), semisharp (0 < s < 10) or infinitely sharp (s ≥ 10).
 *
 * A regular patch whose only features are full crease lines along its grid lines is, under
 * the Catmull-Clark crease rules, a tensor product of two such curves (the crease vertex rule
 * is the curve rule along the line times "stay put" across it, and the semisharp blends
 * factor the same way). Infinitely sharp ends are B-spline boundaries (the phantom point
 * 2·P1 − P2); semisharp ends are evaluated exactly by halving the segment toward the crease
 * until the sharpness has decayed — the change of basis of Nießner, Loop, Greiner,
 * "Efficient Evaluation of Semi-Smooth Creases in Catmull-Clark Subdivision Surfaces"
 * (Eurographics 2012), here done as at most ten 4×4 steps of the 1D rules.
 */
import { decrementSharpness, isInfinite, isSmooth } from '../rules/crease.js';

/** B(t) and B'(t) of the segment between control points 1 and 2. */
export function bsplineWeights(t: number, w: Float64Array, dw: Float64Array): void {
  const s = 1 - t;
  const t2 = t * t;
  w[0] = (s * s * s) / 6;
  w[1] = (3 * t2 * t - 6 * t2 + 4) / 6;
  w[2] = (-3 * t2 * t + 3 * t2 + 3 * t + 1) / 6;
  w[3] = (t2 * t) / 6;
  dw[0] = (-s * s) / 2;
  dw[1] = (3 * t2 - 4 * t) / 2;
  dw[2] = (-3 * t2 + 2 * t + 1) / 2;
  dw[3] = t2 / 2;
}

/**
 * Weights on the four original control points P0..P3 of the curve segment P1–P2 at t ∈ [0,1],
 * with sharpness `s1` at P1 and `s2` at P2 (and their derivative weights, d/dt).
 * P0 (P3) gets weight 0 when s1 (s2) is infinite: a missing point there is fine.
 */
export function curveWeights(t: number, s1: number, s2: number, w: Float64Array, dw: Float64Array): void {
  // M: the current local control points as rows of weights on P0..P3 (starts as identity).
  const m = M;
  m.fill(0);
  m[0] = m[5] = m[10] = m[15] = 1;
  let scale = 1;
  let a = s1;
  let b = s2;
  for (;;) {
    if (isInfinite(a)) setRow(m, 0, 2, m, 1, -1, m, 2); // phantom Q0 = 2 Q1 − Q2
    if (isInfinite(b)) setRow(m, 3, 2, m, 2, -1, m, 1); // phantom Q3 = 2 Q2 − Q1
    const aDone = isSmooth(a) || isInfinite(a);
    const bDone = isSmooth(b) || isInfinite(b);
    if (aDone && bDone) break;
    // One step of the 1D rules on Q0..Q3: edge points are midpoints; a vertex with sharpness
    // s stays put with weight min(s, 1) and otherwise follows (Q− + 6Q + Q+)/8.
    const wa = Math.min(a, 1);
    const wb = Math.min(b, 1);
    for (let c = 0; c < 4; c++) {
      const q0 = m[c]!;
      const q1 = m[4 + c]!;
      const q2 = m[8 + c]!;
      const q3 = m[12 + c]!;
      const e01 = 0.5 * (q0 + q1);
      const e12 = 0.5 * (q1 + q2);
      const e23 = 0.5 * (q2 + q3);
      const v1 = wa * q1 + (1 - wa) * ((q0 + 6 * q1 + q2) / 8);
      const v2 = wb * q2 + (1 - wb) * ((q1 + 6 * q2 + q3) / 8);
      if (t < 0.5) {
        m[c] = e01;
        m[4 + c] = v1;
        m[8 + c] = e12;
        m[12 + c] = v2;
      } else {
        m[c] = v1;
        m[4 + c] = e12;
        m[8 + c] = v2;
        m[12 + c] = e23;
      }
    }
    if (t < 0.5) {
      t = 2 * t;
      a = decrementSharpness(a);
      b = 0;
    } else {
      t = 2 * t - 1;
      a = 0;
      b = decrementSharpness(b);
    }
    scale *= 2;
  }
  bsplineWeights(t, BW, BD);
  for (let c = 0; c < 4; c++) {
    w[c] = BW[0]! * m[c]! + BW[1]! * m[4 + c]! + BW[2]! * m[8 + c]! + BW[3]! * m[12 + c]!;
    dw[c] = scale * (BD[0]! * m[c]! + BD[1]! * m[4 + c]! + BD[2]! * m[8 + c]! + BD[3]! * m[12 + c]!);
  }
}

const M = new Float64Array(16);
const BW = new Float64Array(4);
const BD = new Float64Array(4);

/** Row `dst` of m := ka · row `ra` + kb · row `rb`. */
function setRow(m: Float64Array, dst: number, ka: number, _a: Float64Array, ra: number, kb: number, _b: Float64Array, rb: number): void {
  for (let c = 0; c < 4; c++) m[4 * dst + c] = ka * m[4 * ra + c]! + kb * m[4 * rb + c]!;
}
