/**
 * The ring iteration of the subdivision pass (ring.wgsl; DescentEvaluator's ringCopy, ringStep
 * and ringLimits are its line-for-line mirror) with the lattice lookups done once per topology:
 * each sector thread's 12 input slots (lattice points a ∈ [0, 2], b ∈ [−1, 2] of its sector,
 * `ringSlotAround`) and its 12 own slots are tabled, so a step is plain array arithmetic — the
 * mirror resolves each slot through closures per coordinate, about 40 ms a frame on Big Guy
 * against well under one here. Same formulas, same order of sums as the mirror.
 */
import { CcError } from '../mesh/errors.js';
import { unitCross } from '../eval/descentEval.js';
import { type Descent, RING_NORMAL_SLOT, RING_SECTOR_LIMITS, RING_STRIDE, ringSectorGregory, ringSectorNormal } from '../plan/descent.js';
import { tangentCoefficient } from '../plan/gregoryMasks.js';
import { RING_SECTOR_POINTS, ringBlockSize, ringSlotAround } from '../plan/sectorRing.js';

/** Input lattice point (a, b), a ∈ [0, 2], b ∈ [−1, 2], at table index 3(b + 1) + a. */
const IN = (a: number, b: number): number => 3 * (b + 1) + a;
// A sector's own slot of (a, b), a ∈ [1, 3], b ∈ [0, 3], is 1 + 12i + 3b + a − 1 (ringSlotAround for the sector itself).

export class FastRings {
  /** Per sector thread: its ring's valence, blocks, first point id, block size, first extra point, sector. */
  private readonly thread: Int32Array;
  /** Per sector thread: 12 input slots (relative to the block's first point). */
  private readonly slots: Int32Array;
  /** Block 0's copies: (destination point, source point) pairs, sector thread th's from pair copyAt[th]. */
  private readonly copies: Int32Array;
  private readonly copyAt: Int32Array;
  /**
   * The rings in sector-thread order: ring k's threads are [ringFirst[k], ringFirst[k + 1]), and
   * ringWork[k] the points rings [0, k) write (a prefix sum: the work to split between threads).
   */
  readonly ringFirst: Int32Array;
  readonly ringWork: Float64Array;
  private readonly cosSin: Float32Array;
  /** Two tangents (a, b) of the normal being made: scratch of limits(). */
  private readonly tangents = new Float64Array(6);
  /** The current ring's cos kθ, θ = 2π/n, at k + n for k ∈ [−n, n] (sectorGregory's Math.cos calls, made once per ring). */
  private cosK = new Float64Array(0);
  /** The current ring's sectorGregory constants: cos θ, its tangent scale tc and 4 tc (1 + cos θ). */
  private cos0 = 0;
  private tc = 0;
  private edgeScale = 0;
  /** Three regular corners' Gregory points (P, Ep, Em, Rp, Rm each): scratch of gregory(). */
  private readonly corners = new Float64Array(15);

  constructor(private readonly d: Descent) {
    const T = d.ringThreads.length;
    this.thread = new Int32Array(7 * T);
    this.slots = new Int32Array(12 * T);
    this.cosSin = new Float32Array(3 * T);
    const copies: number[] = [];
    this.copyAt = new Int32Array(T + 1);
    const firsts: number[] = [];
    const work: number[] = [0];
    const f32 = new Float32Array(d.rings.buffer, d.rings.byteOffset, d.rings.length);
    for (let th = 0; th < T; th++) {
      const r = d.ringThreads[th]!;
      const R = RING_STRIDE * r;
      const n = d.rings[R]!;
      const blocks = d.rings[R + 2]!;
      const first = d.ringPointBase + d.rings[R + 4]!;
      const size = ringBlockSize(n);
      const i = th - d.rings[R + 5]!;
      if (i === 0) {
        firsts.push(th);
        work.push(work[work.length - 1]! + blocks * size);
      }
      this.copyAt[th] = copies.length / 2;
      const im = i === 0 ? n - 1 : i - 1;
      const ip = i + 1 === n ? 0 : i + 1;
      const ip2 = ip + 1 === n ? 0 : ip + 1;
      this.thread.set([n, blocks, first, size, first + blocks * size, i, ip], 7 * th);
      for (let b = -1; b <= 2; b++) for (let a = 0; a <= 2; a++) this.slots[12 * th + IN(a, b)] = ringSlotAround(i, im, ip, ip2, a, b);
      for (let k = 0; k < 3; k++) this.cosSin[3 * th + k] = f32[R + 6 + k]!;
      const src = d.rings[R + 3]!;
      if (i === 0) copies.push(first, d.ringSources[src]!);
      for (let k = 0; k < 6; k++) {
        const [a, b] = RING_SECTOR_POINTS[k]!;
        copies.push(first + ringSlotAround(i, im, ip, ip2, a, b), d.ringSources[src + 1 + 6 * i + k]!);
      }
    }
    this.copies = Int32Array.from(copies);
    this.copyAt[T] = copies.length / 2;
    firsts.push(T);
    this.ringFirst = Int32Array.from(firsts);
    this.ringWork = Float64Array.from(work);
  }

  /** Rings in the descent. */
  get numRings(): number {
    return this.ringFirst.length - 1;
  }

  /** Every ring's blocks and limit points into P (x, y, z per point id), from its sources already in P. */
  run(P: Float64Array): void {
    this.runRings(P, 0, this.numRings);
  }

  /**
   * Rings [r0, r1) (in ringFirst's order) into P, block steps [from, to) of each (to: at most its
   * own blocks − 1): from = 0 copies block 0 from the sources and makes the first block's limit
   * points; a ring that reaches its last block gets that block's limit points, normals and
   * Gregory points. So a pass may stop short (a uniform grid reads no deeper:
   * plan/descent.ts gridRingSteps, as the GPU's ringStepsFor) and a later one complete it.
   * A ring reads only its sources (plan and derived points) and its own points, so rings can go
   * to different threads in any split, and the steps to any passes: the same bits.
   */
  runRings(P: Float64Array, r0: number, r1: number, from = 0, to = Number.POSITIVE_INFINITY): void {
    const d = this.d;
    if (P.length < 3 * (d.ringPointBase + d.numRingPoints)) throw new CcError('option', 'FastRings: the point buffer is too short');
    const c = this.copies;
    const rf = this.ringFirst;
    if (from === 0) {
      for (let k = 2 * this.copyAt[rf[r0]!]!, end = 2 * this.copyAt[rf[r1]!]!; k < end; k += 2) {
        const to = 3 * c[k]!;
        const from = 3 * c[k + 1]!;
        P[to] = P[from]!;
        P[to + 1] = P[from + 1]!;
        P[to + 2] = P[from + 2]!;
      }
    }
    // Ring by ring (its sectors' threads are contiguous): every step of one ring while its blocks
    // are in cache — the GPU's order (step by step over all rings) streams every ring's points
    // once per step (Imrod: 6000 rings, 56 MB). A ring's steps read only its own points.
    for (let r = r0; r < r1; r++) {
      const first = rf[r]!;
      const R = RING_STRIDE * d.ringThreads[first]!;
      const n = d.rings[R]!;
      const full = d.rings[R + 2]! - 1;
      if (from > 0 && from >= full) continue; // complete since an earlier pass
      const end = Math.min(to, full);
      for (let step = from; step < end; step++) for (let th = first; th < first + n; th++) this.step(P, th, step);
      const last = end === full;
      if (last) this.ringConstants(n);
      for (let th = first; th < first + n; th++) this.limits(P, th, from === 0, last);
    }
  }

  /** One Catmull-Clark step of a sector: block `step` → block step + 1 (ringStep). */
  private step(P: Float64Array, th: number, step: number): void {
    const t = this.thread;
    const n = t[7 * th]!;
    const size = t[7 * th + 3]!;
    const i = t[7 * th + 5]!;
    const from = t[7 * th + 2]! + step * size;
    const to = from + size;
    const s = this.slots;
    const at = 12 * th;
    // Input slots: 3(b + 1) + a (IN), as point offsets ×3 from the block's first point.
    const q00 = 3 * (from + s[at + 3]!);
    const q10 = 3 * (from + s[at + 4]!);
    const q20 = 3 * (from + s[at + 5]!);
    const q01 = 3 * (from + s[at + 6]!);
    const q11 = 3 * (from + s[at + 7]!);
    const q21 = 3 * (from + s[at + 8]!);
    const q02 = 3 * (from + s[at + 9]!);
    const q12 = 3 * (from + s[at + 10]!);
    const q22 = 3 * (from + s[at + 11]!);
    const q0m = 3 * (from + s[at]!);
    const q1m = 3 * (from + s[at + 1]!);
    const q2m = 3 * (from + s[at + 2]!);
    // Own slots of block step + 1: OWN(i, a, b) = 12i + 3b + a.
    const o = 3 * (to + 12 * i);
    for (let c = 0; c < 3; c++) {
      const p00 = P[q00 + c]!;
      const p10 = P[q10 + c]!;
      const p20 = P[q20 + c]!;
      const p01 = P[q01 + c]!;
      const p11 = P[q11 + c]!;
      const p21 = P[q21 + c]!;
      const p02 = P[q02 + c]!;
      const p12 = P[q12 + c]!;
      const p22 = P[q22 + c]!;
      const p0m = P[q0m + c]!;
      const p1m = P[q1m + c]!;
      const p2m = P[q2m + c]!;
      const f00 = (p00 + p10 + p11 + p01) / 4;
      const f10 = (p10 + p20 + p21 + p11) / 4;
      const f01 = (p01 + p11 + p12 + p02) / 4;
      const f11 = (p11 + p21 + p22 + p12) / 4;
      const f0m = (p00 + p10 + p1m + p0m) / 4;
      const f1m = (p10 + p20 + p2m + p1m) / 4;
      // (a, b) at o + 3(3b + a) + c.
      P[o + 3 * 4 + c] = f00; // (1, 1)
      P[o + 3 * 6 + c] = f10; // (3, 1)
      P[o + 3 * 10 + c] = f01; // (1, 3)
      P[o + 3 * 12 + c] = f11; // (3, 3)
      P[o + 3 * 1 + c] = (p00 + p10 + f00 + f0m) / 4; // (1, 0)
      P[o + 3 * 3 + c] = (p10 + p20 + f10 + f1m) / 4; // (3, 0)
      P[o + 3 * 5 + c] = (p10 + p11 + f00 + f10) / 4; // (2, 1)
      P[o + 3 * 7 + c] = (p01 + p11 + f00 + f01) / 4; // (1, 2)
      P[o + 3 * 9 + c] = (p11 + p21 + f10 + f11) / 4; // (3, 2)
      P[o + 3 * 11 + c] = (p11 + p12 + f01 + f11) / 4; // (2, 3)
      P[o + 3 * 2 + c] = (9 / 16) * p10 + (3 / 32) * (p00 + p20 + p11 + p1m) + (1 / 64) * (p01 + p21 + p2m + p0m); // (2, 0)
      P[o + 3 * 8 + c] = (9 / 16) * p11 + (3 / 32) * (p10 + p01 + p21 + p12) + (1 / 64) * (p00 + p20 + p22 + p02); // (2, 2)
      if (i === 0) {
        // The EV: v plus the sums of offsets from v (ringStep's form).
        let se = 0;
        let sf = 0;
        for (let j = 0; j < n; j++) {
          se += P[3 * (from + 1 + 12 * j) + c]! - p00;
          sf += P[3 * (from + 1 + 12 * j + 3) + c]! - p00;
        }
        P[3 * to + c] = p00 + (3 / (2 * n * n)) * se + (1 / (4 * n * n)) * sf;
      }
    }
  }

  /** The limit points (and, sector 0, the EV's limit points and unit normal) a ring's cells read (ringLimits). */
  private limits(P: Float64Array, th: number, firstBlock: boolean, lastBlock: boolean): void {
    const t = this.thread;
    const n = t[7 * th]!;
    const blocks = t[7 * th + 1]!;
    const first = t[7 * th + 2]!;
    const size = t[7 * th + 3]!;
    const extra = t[7 * th + 4]!;
    const i = t[7 * th + 5]!;
    const s = this.slots;
    const at = 12 * th;
    for (let last = 0; last < 2; last++) {
      if (last ? !lastBlock : !firstBlock) continue;
      const from = first + (last ? blocks - 1 : 0) * size;
      for (let b = 0; b < 2; b++) {
        // The regular limit mask at (1, b), b = 0: e_i, b = 1: f_i; its 3 × 3 lattice at 3(y + 1) + x.
        const r = at + 3 * b; // row y = b − 1 of the lattice
        const qc = 3 * (from + s[r + 4]!);
        const e0 = 3 * (from + s[r + 3]!);
        const e1 = 3 * (from + s[r + 5]!);
        const e2 = 3 * (from + s[r + 1]!);
        const e3 = 3 * (from + s[r + 7]!);
        const d0 = 3 * (from + s[r]!);
        const d1 = 3 * (from + s[r + 2]!);
        const d2 = 3 * (from + s[r + 8]!);
        const d3 = 3 * (from + s[r + 6]!);
        const o = 3 * (extra + RING_SECTOR_LIMITS + 4 * i + 2 * last + b);
        for (let c = 0; c < 3; c++) {
          const edges = P[e0 + c]! + P[e1 + c]! + P[e2 + c]! + P[e3 + c]!;
          const diagonals = P[d0 + c]! + P[d1 + c]! + P[d2 + c]! + P[d3 + c]!;
          P[o + c] = (16 * P[qc + c]! + 4 * edges + diagonals) / 36;
        }
      }
    }
    // The unit limit normals of e_i and f_i at the last block (the innermost cells' corners):
    // the B-spline tangents along a and b of a regular vertex, (1, 4, 1)-weighted differences.
    const lastFrom = first + (blocks - 1) * size;
    for (let b = 0; b < 2 && lastBlock; b++) {
      const r = at + 3 * b;
      // Lattice slots 0..8 of row b − 1..b + 1 (no closures or arrays: this runs per sector and frame).
      const d0 = 3 * (lastFrom + s[r]!);
      const e2 = 3 * (lastFrom + s[r + 1]!);
      const d1 = 3 * (lastFrom + s[r + 2]!);
      const e0 = 3 * (lastFrom + s[r + 3]!);
      const e1 = 3 * (lastFrom + s[r + 5]!);
      const d3 = 3 * (lastFrom + s[r + 6]!);
      const e3 = 3 * (lastFrom + s[r + 7]!);
      const d2 = 3 * (lastFrom + s[r + 8]!);
      const T = this.tangents;
      for (let c = 0; c < 3; c++) {
        T[c] = P[d1 + c]! - P[d0 + c]! + 4 * (P[e1 + c]! - P[e0 + c]!) + P[d2 + c]! - P[d3 + c]!;
        T[3 + c] = P[d3 + c]! - P[d0 + c]! + 4 * (P[e3 + c]! - P[e2 + c]!) + P[d2 + c]! - P[d1 + c]!;
      }
      unitCross(T, P, 3 * (extra + ringSectorNormal(n, i, b)));
    }
    // The innermost cell's Gregory patch (DescentEvaluator.ringGregory), sectors i and i + 1 seen from each.
    if (lastBlock) this.gregory(P, th, n, i, lastFrom, extra + ringSectorGregory(n, i));
    if (i !== 0) return;
    for (let last = 0; last < 2; last++) {
      if (last ? !lastBlock : !firstBlock) continue;
      const from = first + (last ? blocks - 1 : 0) * size;
      for (let c = 0; c < 3; c++) {
        const v0 = P[3 * from + c]!;
        let se = 0;
        let sf = 0;
        for (let j = 0; j < n; j++) {
          se += P[3 * (from + 1 + 12 * j) + c]! - v0;
          sf += P[3 * (from + 1 + 12 * j + 3) + c]! - v0;
        }
        P[3 * (extra + last) + c] = v0 + (4 * se + sf) / (n * (n + 5));
      }
    }
    if (!firstBlock) return;
    // The EV's unit limit normal at the first block: the tangent masks (limitMasks.ts) on offsets from the EV.
    const cosT = this.cosSin[3 * th]!;
    const sinT = this.cosSin[3 * th + 1]!;
    const faceScale = this.cosSin[3 * th + 2]!;
    let t1x = 0;
    let t1y = 0;
    let t1z = 0;
    let t2x = 0;
    let t2y = 0;
    let t2z = 0;
    const vx = P[3 * first]!;
    const vy = P[3 * first + 1]!;
    const vz = P[3 * first + 2]!;
    let cj = 1;
    let sj = 0;
    for (let j = 0; j < n; j++) {
      const cNext = cj * cosT - sj * sinT;
      const cPrev = cj * cosT + sj * sinT;
      const e = 3 * (first + 1 + 12 * j);
      const f = e + 9;
      const a1 = 4 * cj;
      const b1 = faceScale * (cj + cNext);
      const a2 = 4 * cPrev;
      const b2 = faceScale * (cPrev + cj);
      const ex = P[e]! - vx;
      const ey = P[e + 1]! - vy;
      const ez = P[e + 2]! - vz;
      const fx = P[f]! - vx;
      const fy = P[f + 1]! - vy;
      const fz = P[f + 2]! - vz;
      t1x += a1 * ex + b1 * fx;
      t1y += a1 * ey + b1 * fy;
      t1z += a1 * ez + b1 * fz;
      t2x += a2 * ex + b2 * fx;
      t2y += a2 * ey + b2 * fy;
      t2z += a2 * ez + b2 * fz;
      const sNext = sj * cosT + cj * sinT;
      cj = cNext;
      sj = sNext;
    }
    const nx = t1y * t2z - t1z * t2y;
    const ny = t1z * t2x - t1x * t2z;
    const nz = t1x * t2y - t1y * t2x;
    const len = Math.hypot(nx, ny, nz);
    const o = 3 * (extra + RING_NORMAL_SLOT);
    P[o] = len > 0 ? nx / len : 0;
    P[o + 1] = len > 0 ? ny / len : 0;
    P[o + 2] = len > 0 ? nz / len : 0;
  }

  /** sectorGregory's per-ring values for valence n, the same expressions (so the same bits). */
  private ringConstants(n: number): void {
    if (this.cosK.length < 2 * n + 1) this.cosK = new Float64Array(2 * n + 1);
    const theta = (2 * Math.PI) / n;
    for (let k = -n; k <= n; k++) this.cosK[k + n] = Math.cos(theta * k);
    this.cos0 = Math.cos(theta);
    this.tc = (tangentCoefficient(n) * 0.5) / (n + 5);
    this.edgeScale = 4 * this.tc * (1 + this.cos0);
  }

  /**
   * sectorGregory (descentEval.ts; ring.wgsl ringGregory) for sector i of thread th at the block
   * from `lastFrom`, into points first..first + 19: the same sums in the same order, with the
   * lattice read through the tabled slots (sector i's, and sector i + 1's from its own thread)
   * instead of closures, and the cosines from the ring's table — the mirror's bits, without its
   * allocations (Imrod's 23 700 sectors: this was most of the ring pass).
   */
  private gregory(P: Float64Array, th: number, n: number, i: number, lastFrom: number, first: number): void {
    const s = this.slots;
    const at = 12 * th;
    const ip = this.thread[7 * th + 6]!;
    const atU = 12 * (th - i + ip); // sector i + 1's thread: a ring's threads are contiguous
    const ring = lastFrom + 1;
    const cosK = this.cosK;
    const { cos0, tc, edgeScale } = this;
    const C = this.corners;
    // e_m, f_m of sectors i − 1 .. i + 2 (the face points' differences), mod n.
    const ePrev = 3 * (ring + 12 * (i === 0 ? n - 1 : i - 1));
    const eI = 3 * (ring + 12 * i);
    const eNext = 3 * (ring + 12 * ip);
    const eNext2 = 3 * (ring + 12 * (ip + 1 === n ? 0 : ip + 1));
    const v = 3 * (lastFrom + s[at + IN(0, 0)]!);
    const x1At = 3 * (lastFrom + s[at + IN(1, 0)]!);
    const x2At = 3 * (lastFrom + s[at + IN(1, 1)]!);
    const x3At = 3 * (lastFrom + s[at + IN(0, 1)]!);
    for (let c = 0; c < 3; c++) {
      regularCorner(P, s, lastFrom, at, 1, 0, 0, 1, -1, 0, c, C, 0);
      regularCorner(P, s, lastFrom, at, 1, 1, -1, 0, 0, -1, c, C, 5);
      regularCorner(P, s, lastFrom, atU, 1, 0, -1, 0, 0, -1, c, C, 10);
      const v0 = P[v + c]!;
      let se = 0;
      let sf = 0;
      let tp = 0;
      let tm = 0;
      for (let m = 0; m < n; m++) {
        const em = P[3 * (ring + 12 * m) + c]! - v0;
        const fm = P[3 * (ring + 12 * m + 3) + c]! - v0;
        se += em;
        sf += fm;
        const ca = cosK[m - i + n]!;
        const cn = cosK[m - i + 1 + n]!;
        const cp = cosK[m - i - 1 + n]!;
        tp += edgeScale * ca * em + tc * (ca + cn) * fm;
        tm += edgeScale * cp * em + tc * (cp + ca) * fm;
      }
      const p0 = v0 + (4 * se + sf) / (n * (n + 5));
      const ep0 = p0 + tp;
      const em0 = p0 + tm;
      const x1 = P[x1At + c]!;
      const x2 = P[x2At + c]!;
      const x3 = P[x3At + c]!;
      const eC = P[eI + c]! - v0;
      const e1 = P[eNext + c]! - v0;
      const e2 = P[eNext2 + c]! - v0;
      const ePrevC = P[ePrev + c]! - v0;
      const f0 = P[eI + 9 + c]! - v0;
      const f1 = P[eNext + 9 + c]! - v0;
      const fPrevC = P[ePrev + 9 + c]! - v0;
      const fp0 = ((3 - 2 * cos0) / 3) * ep0 + ((2 * cos0) / 3) * C[2]! + (1 / 9) * (e1 - ePrevC) + (1 / 18) * (f0 - fPrevC);
      const fm0 = ((3 - 2 * cos0) / 3) * em0 + ((2 * cos0) / 3) * C[11]! - ((1 / 9) * (e2 - eC) + (1 / 18) * (f1 - f0));
      const fp1 = (4 / 9) * x1 + (2 / 9) * (v0 + x2) + (1 / 9) * x3;
      const fm1 = (cos0 / 3) * C[0]! + ((3 - cos0) / 3) * C[2]! - C[4]!;
      const f2 = (4 / 9) * x2 + (2 / 9) * (x1 + x3) + (1 / 9) * v0;
      const fp3 = (cos0 / 3) * C[10]! + ((3 - cos0) / 3) * C[11]! + C[13]!;
      const fm3 = (4 / 9) * x3 + (2 / 9) * (x2 + v0) + (1 / 9) * x1;
      const o = 3 * first + c;
      P[o] = p0;
      P[o + 3] = ep0;
      P[o + 6] = em0;
      P[o + 9] = fp0;
      P[o + 12] = fm0;
      P[o + 15] = C[0]!;
      P[o + 18] = C[1]!;
      P[o + 21] = C[2]!;
      P[o + 24] = fp1;
      P[o + 27] = fm1;
      P[o + 30] = C[5]!;
      P[o + 33] = C[6]!;
      P[o + 36] = C[7]!;
      P[o + 39] = f2;
      P[o + 42] = f2;
      P[o + 45] = C[10]!;
      P[o + 48] = C[11]!;
      P[o + 51] = C[12]!;
      P[o + 54] = fp3;
      P[o + 57] = fm3;
    }
  }
}

/**
 * sectorGregory's `regular`: a regular corner at (a, b) toward its next corner (ux, uy), its
 * previous (vx, vy): [P, Ep, Em, Rp, Rm] into out[k..k + 4], term for term. Lattice point
 * (a, b), a ∈ [0, 2], b ∈ [−1, 2], of thread `at`'s sector is slot s[at + IN(a, b)] of the block
 * from `from` (no closures: this runs 9 times per sector and frame).
 */
function regularCorner(
  P: Float64Array,
  s: Int32Array,
  from: number,
  at: number,
  a: number,
  b: number,
  ux: number,
  uy: number,
  vx: number,
  vy: number,
  c: number,
  out: Float64Array,
  k: number,
): void {
  const o = at + IN(a, b); // (a + dx, b + dy) at o + dx + 3 dy
  const f = 3 * from + c;
  const x0 = P[f + 3 * s[o]!]!;
  const xu = P[f + 3 * s[o + ux + 3 * uy]!]!;
  const xmu = P[f + 3 * s[o - ux - 3 * uy]!]!;
  const xv = P[f + 3 * s[o + vx + 3 * vy]!]!;
  const xmv = P[f + 3 * s[o - vx - 3 * vy]!]!;
  const xuv = P[f + 3 * s[o + ux + vx + 3 * (uy + vy)]!]!;
  const xumv = P[f + 3 * s[o + ux - vx + 3 * (uy - vy)]!]!;
  const xvmu = P[f + 3 * s[o + vx - ux + 3 * (vy - uy)]!]!;
  const x10 = P[f + 3 * s[o + 1]!]!;
  const xm0 = P[f + 3 * s[o - 1]!]!;
  const x01 = P[f + 3 * s[o + 3]!]!;
  const x0m = P[f + 3 * s[o - 3]!]!;
  const x11 = P[f + 3 * s[o + 4]!]!;
  const xm1 = P[f + 3 * s[o + 2]!]!;
  const x1m = P[f + 3 * s[o - 2]!]!;
  const xmm = P[f + 3 * s[o - 4]!]!;
  out[k] = (16 * x0 + 4 * (x10 + xm0 + x01 + x0m) + x11 + xm1 + x1m + xmm) / 36;
  out[k + 1] = (4 / 9) * x0 + (2 / 9) * xu + (1 / 9) * (xv + xmv) + (1 / 18) * (xuv + xumv);
  out[k + 2] = (4 / 9) * x0 + (2 / 9) * xv + (1 / 9) * (xu + xmu) + (1 / 18) * (xuv + xvmu);
  out[k + 3] = (1 / 9) * (xv - xmv) + (1 / 18) * (xuv - xumv);
  out[k + 4] = (1 / 9) * (xmu - xu) + (1 / 18) * (xvmu - xuv);
}
