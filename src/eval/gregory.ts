/**
 * OpenSubdiv's Gregory end cap of an innermost cell on the CPU: its 20 control points (from
 * plan/gregoryMasks.ts, GregoryConverter's construction) and the patch's position and
 * derivatives at (s, t) — EvalBasisGregory (far/patchBasis.cpp): the Bézier patch whose four
 * interior points are the rational blends of the face-point pairs, with that patch's
 * derivatives (OpenSubdiv's default, not the rational derivative). Our own code.
 *
 * Point layout (5 per corner c, corner c of the cell): point 5c + i for i = 0 P, 1 Ep (toward
 * corner c + 1), 2 Em (toward c − 1), 3 Fp, 4 Fm; as positions G[15c + 3i + x].
 */
import { gregoryPatchRows } from '../plan/gregoryMasks.js';
import type { Level } from '../topology/level.js';

/**
 * The 20 control points of OpenSubdiv's Gregory end cap of quad `face` of level `lv`
 * (positions P, x, y, z per vertex) into G (60 numbers, layout in the file comment). False
 * where a corner's faces are not all quads (G is then unset).
 */
export function gregoryPatchPoints(lv: Level, P: Float64Array, face: number, G: Float64Array): boolean {
  const rows = gregoryPatchRows(lv, face);
  if (!rows) return false;
  G.fill(0);
  for (let i = 0; i < 20; i++) {
    for (const [v, w] of rows[i]!) {
      for (let x = 0; x < 3; x++) G[3 * i + x]! += w * P[3 * v + x]!;
    }
  }
  return true;
}

/** Bézier grid (column, row) of each Gregory point 5c + i (EvalBasisGregory's layout). */
const GREGORY_COL = [0, 1, 0, 1, 1, 3, 3, 2, 2, 2, 3, 2, 3, 2, 2, 0, 0, 1, 1, 1];
const GREGORY_ROW = [0, 0, 1, 1, 1, 0, 1, 0, 1, 1, 3, 3, 2, 2, 2, 3, 2, 3, 2, 2];

const bs = new Float64Array(4);
const dbs = new Float64Array(4);
const bt = new Float64Array(4);
const dbt = new Float64Array(4);

function bezier(x: number, b: Float64Array, db: Float64Array): void {
  const y = 1 - x;
  b[0] = y * y * y;
  b[1] = 3 * x * y * y;
  b[2] = 3 * x * x * y;
  b[3] = x * x * x;
  db[0] = -3 * y * y;
  db[1] = 3 * y * y - 6 * x * y;
  db[2] = 6 * x * y - 3 * x * x;
  db[3] = 3 * x * x;
}

/** Position, ∂s, ∂t of the Gregory patch G at (s, t) into out[0..8] (unscaled). */
function gregorySum(G: Float64Array, s: number, t: number, out: Float64Array): void {
  bezier(s, bs, dbs);
  bezier(t, bt, dbt);
  const sc = 1 - s;
  const tc = 1 - t;
  // The weight of Fp at each corner (Fm's is one minus it): a quotient, not a product with the
  // reciprocal, which overflows beside a corner (s + t subnormal); 0 on the corner itself.
  const ratio = (n: number, d: number) => (d > 0 ? n / d : 0);
  const gp = [ratio(s, s + t), ratio(t, sc + t), ratio(sc, sc + tc), ratio(tc, s + tc)];
  out.fill(0, 0, 9);
  for (let i = 0; i < 20; i++) {
    const c = (i / 5) | 0;
    const r = i % 5;
    const g = r === 3 ? gp[c]! : r === 4 ? 1 - gp[c]! : 1;
    const col = GREGORY_COL[i]!;
    const row = GREGORY_ROW[i]!;
    const w = g * bs[col]! * bt[row]!;
    const wu = g * dbs[col]! * bt[row]!;
    const wv = g * bs[col]! * dbt[row]!;
    const at = 15 * c + 3 * r;
    for (let x = 0; x < 3; x++) {
      const p = G[at + x]!;
      out[x]! += w * p;
      out[3 + x]! += wu * p;
      out[6 + x]! += wv * p;
    }
  }
}

/**
 * The Gregory patch G at (s, t): position, ∂u, ∂v (times `scale`: ∂/∂(s, t) to ∂/∂(u, v)),
 * unit normal du × dv into out[0..11]. The interior pairs blend rationally, Fp·s/(s + t) +
 * Fm·t/(s + t) at corner 0 and so on around; the derivatives are the Bézier patch's with those
 * blended points (evaluate.wgsl gregorySample).
 *
 * Returns whether (s, t) is exactly on a corner of `vanishing` (bit q: cell corner q,
 * plan/gregoryMasks.ts vanishingCorners): one whose one-sided limit tangents are parallel —
 * an interior valence-2 vertex, a smooth boundary corner with one face — where du × dv is zero
 * (OpenSubdiv's too) and in float32 only rounding noise. The evaluators then take that
 * sample's normal from inside the face (DescentEvaluator.evaluate, VANISHING_STEP). The choice
 * is by topology, never by the size of du × dv, so the GPU and the CPU take it alike.
 */
export function evaluateGregory(G: Float64Array, s: number, t: number, scale: number, out: Float64Array, vanishing = 0): boolean {
  gregorySum(G, s, t, out);
  for (let i = 3; i < 9; i++) out[i]! *= scale;
  crossInto(out, out);
  const len = Math.hypot(out[9]!, out[10]!, out[11]!);
  for (let i = 9; i < 12; i++) out[i] = len > 0 ? out[i]! / len : 0;
  const q = cornerAt(s, t);
  return q >= 0 && ((vanishing >> q) & 1) !== 0;
}

/** The cell corner (s, t) is exactly on (0 at (0, 0), counter-clockwise), or −1. */
export function cornerAt(s: number, t: number): number {
  if (!((s === 0 || s === 1) && (t === 0 || t === 1))) return -1;
  return s === 0 ? (t === 0 ? 0 : 3) : t === 0 ? 1 : 2;
}

/** ∂s × ∂t of `from` into out[9..11]. */
function crossInto(from: Float64Array, out: Float64Array): void {
  const x = from[4]! * from[8]! - from[5]! * from[7]!;
  const y = from[5]! * from[6]! - from[3]! * from[8]!;
  const z = from[3]! * from[7]! - from[4]! * from[6]!;
  out[9] = x;
  out[10] = y;
  out[11] = z;
}
