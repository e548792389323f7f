/**
 * Displacement (src/eval/displacement.ts) against a procedural exact displaced surface: a flat
 * grid cage (its limit surface is the plane z = 0 and, in UV mode none with UVs = xy, its limit
 * UV is the limit point's xy), displaced by maps rasterised from smooth periodic functions. The
 * displaced point must be the exact P + s·h(U, V)·N (scalar) or P + s·(a·T + b·B + c·N)
 * (vector; T = +x, B = +y, N = +z here) up to the bilinear sampling error of the raster
 * (≤ Δ²/8 · |h''| per axis), the normal the exact one of the height field up to the raster's
 * slope error (≈ s·|h''|·Δ); the tessellators take
 * the displaced evaluator unchanged; PFM and 16-bit PNG maps load with full precision.
 */
import { describe, expect, it } from 'vitest';
import { type DisplacementMap, DisplacedEvaluator, sampleMap } from '../../src/eval/displacement.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { makeCage } from '../../src/mesh/cage.js';
import { encodePfm, loadDisplacementMap, parsePfm } from '../../src/node/displacementMap.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { deflateSync } from 'node:zlib';
import { thrown } from '../helpers.js';

const TAU = 2 * Math.PI;
const h = (U: number, V: number) => 0.5 + 0.25 * Math.sin(TAU * U) * Math.cos(TAU * V);
const hU = (U: number, V: number) => 0.25 * TAU * Math.cos(TAU * U) * Math.cos(TAU * V);
const hV = (U: number, V: number) => -0.25 * TAU * Math.sin(TAU * U) * Math.sin(TAU * V);
const vec = (U: number, V: number): [number, number, number] => [0.1 * Math.cos(TAU * V), 0.2 * Math.sin(TAU * U), h(U, V)];

function raster(R: number, channels: number, f: (U: number, V: number) => number[]): DisplacementMap {
  const data = new Float32Array(R * R * channels);
  for (let y = 0; y < R; y++) for (let x = 0; x < R; x++) data.set(f((x + 0.5) / R, 1 - (y + 0.5) / R), (y * R + x) * channels);
  return { width: R, height: R, channels, data };
}

/** An n×n grid of unit-square quads scaled to [0,1]², z = 0, UVs = xy. */
function grid(n: number) {
  const pos: number[] = [];
  const uv: number[] = [];
  for (let j = 0; j <= n; j++) for (let i = 0; i <= n; i++) pos.push(i / n, j / n, 0), uv.push(i / n, j / n);
  const faces: number[][] = [];
  for (let j = 0; j < n; j++)
    for (let i = 0; i < n; i++) faces.push([j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i]);
  const cage = makeCage(pos, faces, { faceVarying: 'none' });
  cage.uvs = Float64Array.from(uv);
  cage.faceUVs = Uint32Array.from(faces.flat());
  return cage;
}

describe('displacement vs the exact displaced surface', () => {
  const cage = grid(4);
  const plan = buildPlan(cage);
  const pos = new LimitEvaluator(plan, cage.positions);
  const uvs = new UVEvaluator(cage);
  const R = 256;
  const bound = (2 * (0.25 * TAU * TAU)) / (8 * R * R); // Δ²/8 · (|h_UU| + |h_VV|)
  const samples: [number, number, number][] = [];
  // From k = 1: k = 0 is ptex 0's corner (0, 0), the grid's valence-2 boundary corner, where
  // ∂P/∂u ∥ ∂P/∂v (a singular point of the limit surface): no normal to compare there.
  for (let k = 1; k <= 400; k++) samples.push([k % 16, (((k * 0.618034) % 1) + 1) % 1, (((k * 0.414214) % 1) + 1) % 1]);

  it('the flat grid: limit UV = limit xy (so the exact surface is known)', () => {
    const P = new Float64Array(12);
    const T = new Float64Array(6);
    for (const [p, u, v] of samples) {
      pos.evaluate(p, u, v, P);
      uvs.evaluate(p, u, v, T);
      expect(Math.abs(P[0]! - T[0]!) + Math.abs(P[1]! - T[1]!) + Math.abs(P[2]!)).toBeLessThan(1e-14);
      expect(P[11]).toBeCloseTo(1, 12);
    }
  });

  it('scalar: P + s·h·N within the raster bound; the normal of the height field', () => {
    const s = 0.3;
    const ev = new DisplacedEvaluator(
      pos,
      uvs,
      raster(R, 1, (U, V) => [h(U, V)]),
      { scale: s },
    );
    const out = new Float64Array(12);
    const P = new Float64Array(12);
    let maxErr = 0;
    let maxDeg = 0;
    for (const [p, u, v] of samples) {
      expect(ev.evaluate(p, u, v, out)).toBe(true);
      pos.evaluate(p, u, v, P);
      expect(Math.abs(out[0]! - P[0]!) + Math.abs(out[1]! - P[1]!)).toBeLessThan(1e-14);
      maxErr = Math.max(maxErr, Math.abs(out[2]! - s * h(P[0]!, P[1]!)));
      const n = [-s * hU(P[0]!, P[1]!), -s * hV(P[0]!, P[1]!), 1];
      const len = Math.hypot(n[0]!, n[1]!, n[2]!);
      const dot = (out[9]! * n[0]! + out[10]! * n[1]! + out[11]! * n[2]!) / len;
      maxDeg = Math.max(maxDeg, (Math.acos(Math.min(1, dot)) * 180) / Math.PI);
    }
    expect(maxErr).toBeLessThanOrEqual(s * bound);
    // The slope of a bilinear raster is off by ≤ |h''|·Δ/2 per axis: the normal by about s·|h''|·Δ.
    expect(maxDeg).toBeLessThan(((s * 0.25 * TAU * TAU) / R) * (180 / Math.PI));
  });

  it('vector: P + s·(a T + b B + c N) with T = +x, B = +y, N = +z', () => {
    const s = 0.5;
    const ev = new DisplacedEvaluator(pos, uvs, raster(R, 3, vec), { scale: s, vector: true });
    const out = new Float64Array(12);
    const P = new Float64Array(12);
    let maxErr = 0;
    for (const [p, u, v] of samples) {
      ev.evaluate(p, u, v, out);
      pos.evaluate(p, u, v, P);
      const d = vec(P[0]!, P[1]!);
      for (let k = 0; k < 3; k++) maxErr = Math.max(maxErr, Math.abs(out[k]! - P[k]! - s * d[k]!));
    }
    expect(maxErr).toBeLessThanOrEqual(s * bound * 2);
  });

  it('the tessellators take it: same triangles, displaced vertices', () => {
    const base = buildTopology(cage).level;
    const flat = tessellateUniform(plan, base, pos, 4);
    const ev = new DisplacedEvaluator(
      pos,
      uvs,
      raster(64, 1, (U, V) => [h(U, V)]),
      { scale: 0.2 },
    );
    const up = tessellateUniform(plan, base, ev, 4);
    expect(Array.from(up.triangles)).toEqual(Array.from(flat.triangles));
    let minZ = Infinity;
    for (let i = 2; i < up.positions.length; i += 3) minZ = Math.min(minZ, up.positions[i]!);
    expect(minZ).toBeGreaterThan(0.2 * 0.24);
  });

  it('bad maps: a scalar map for vector displacement, a wrong size, a non-finite scale', () => {
    expect(
      thrown(
        () =>
          new DisplacedEvaluator(
            pos,
            uvs,
            raster(4, 1, () => [0]),
            { vector: true },
          ),
      ).message,
    ).toContain('3 channels');
    expect(
      thrown(() => new DisplacedEvaluator(pos, uvs, { width: 2, height: 2, channels: 1, data: new Float32Array(3) })).message,
    ).toContain('3 values');
    expect(
      thrown(
        () =>
          new DisplacedEvaluator(
            pos,
            uvs,
            raster(4, 1, () => [0]),
            { scale: NaN },
          ),
      ).message,
    ).toContain('finite');
  });
});

describe('maps from files', () => {
  it('sampleMap: texel centres exact, repeat wrapping, V = 0 at the bottom row', () => {
    const m: DisplacementMap = { width: 2, height: 2, channels: 1, data: Float32Array.of(1, 2, 3, 4) }; // top row 1 2, bottom 3 4
    const o = new Float64Array(1);
    sampleMap(m, 0.25, 0.25, o);
    expect(o[0]).toBe(3);
    sampleMap(m, 0.75, 0.75, o);
    expect(o[0]).toBe(2);
    sampleMap(m, 1.25, -0.75, o);
    expect(o[0]).toBe(3);
  });
  it('PFM round trip (1 and 3 channels), with clear errors', () => {
    for (const channels of [1, 3]) {
      const m = raster(5, channels, (U, V) => (channels === 1 ? [h(U, V)] : vec(U, V)));
      const back = parsePfm(encodePfm(m));
      expect([back.width, back.height, back.channels]).toEqual([5, 5, channels]);
      expect(Array.from(back.data)).toEqual(Array.from(m.data));
    }
    expect(thrown(() => parsePfm(new TextEncoder().encode('P6\n1 1\n255\n'), 'x.pfm')).message).toMatch(/x\.pfm.*not a PFM/);
    expect(thrown(() => parsePfm(new TextEncoder().encode('Pf\n4 4\n-1\nabc'))).message).toContain('short');
  });
  it('a 16-bit grey PNG keeps its precision; an RGB PNG for vector maps to 2v − 1', () => {
    const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-disp-'));
    const crc = (b: Uint8Array) => {
      let c = 0xffffffff;
      for (const x of b) {
        c ^= x;
        for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      }
      return (c ^ 0xffffffff) >>> 0;
    };
    const chunk = (type: string, data: Uint8Array) => {
      const out = Buffer.alloc(12 + data.length);
      out.writeUInt32BE(data.length, 0);
      out.write(type, 4, 'latin1');
      Buffer.from(data).copy(out, 8);
      out.writeUInt32BE(crc(out.subarray(4, 8 + data.length)), 8 + data.length);
      return out;
    };
    const png = (color: number, depth: number, raw: number[]) => {
      const ihdr = Buffer.alloc(13);
      ihdr.writeUInt32BE(1, 0);
      ihdr.writeUInt32BE(1, 4);
      ihdr[8] = depth;
      ihdr[9] = color;
      return Buffer.concat([
        Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]),
        chunk('IHDR', ihdr),
        chunk('IDAT', deflateSync(Buffer.from([0, ...raw]))),
        chunk('IEND', new Uint8Array(0)),
      ]);
    };
    writeFileSync(join(dir, 'h16.png'), png(0, 16, [0x12, 0x34]));
    const m = loadDisplacementMap(join(dir, 'h16.png'), false);
    expect(m.data[0]).toBe(Math.fround(0x1234 / 65535));
    writeFileSync(join(dir, 'v8.png'), png(2, 8, [255, 0, 128]));
    const v = loadDisplacementMap(join(dir, 'v8.png'), true);
    expect(Array.from(v.data)).toEqual([1, -1, Math.fround(2 * Math.fround(128 / 255) - 1)]);
    expect(thrown(() => loadDisplacementMap(join(dir, 'h16.png'), true)).message).toContain('RGB');
  });
});
