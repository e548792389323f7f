/**
 * The PNG decoder (src/node/pngDecode.ts): round trip with encodePng; grey, grey + alpha, RGB,
 * RGBA at 8 and 16 bits with every row filter (files written here by a tiny encoder); clear
 * errors for palette, interlaced, 4-bit, damaged and non-PNG input.
 */
import { deflateSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { encodePng } from '../../src/node/raster.js';
import { decodePng, decodePngSamples } from '../../src/node/pngDecode.js';
import { thrown } from '../helpers.js';

function crc32(b: Uint8Array): number {
  let c = 0xffffffff;
  for (const x of b) {
    c ^= x;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  return (c ^ 0xffffffff) >>> 0;
}
function chunk(type: string, data: Uint8Array): Buffer {
  const out = Buffer.alloc(12 + data.length);
  out.writeUInt32BE(data.length, 0);
  out.write(type, 4, 'latin1');
  Buffer.from(data).copy(out, 8);
  out.writeUInt32BE(crc32(out.subarray(4, 8 + data.length)), 8 + data.length);
  return out;
}
/** A PNG of `samples` (channels × depth-bit values per pixel, row-major) with row filter `filter` on every row. */
function png(w: number, h: number, color: number, depth: number, samples: number[], filter: number, interlace = 0): Uint8Array {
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
      const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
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
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', deflateSync(Buffer.from(raw))), chunk('IEND', new Uint8Array(0))]);
}

describe('decodePng', () => {
  it('reads back what encodePng writes', () => {
    const rgb = Uint8Array.from({ length: 3 * 5 * 3 }, (_, i) => (i * 37) & 255);
    const img = decodePng(encodePng(rgb, 5, 3));
    expect([img.width, img.height]).toEqual([5, 3]);
    for (let i = 0; i < 15; i++) expect([img.rgba[4 * i], img.rgba[4 * i + 1], img.rgba[4 * i + 2], img.rgba[4 * i + 3]]).toEqual([rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 255]);
  });
  const W = 4, H = 3;
  for (const [color, ch] of [[0, 1], [4, 2], [2, 3], [6, 4]] as const) {
    for (const depth of [8, 16]) {
      it(`colour type ${color}, ${depth} bits, every filter`, () => {
        const max = depth === 16 ? 65535 : 255;
        const samples = Array.from({ length: W * H * ch }, (_, i) => (i * 7919 + 13) % (max + 1));
        for (let filter = 0; filter <= 4; filter++) {
          const img = decodePng(png(W, H, color, depth, samples, filter));
          for (let p = 0; p < W * H; p++) {
            const s = (k: number) => (depth === 16 ? Math.round((samples[p * ch + k]! / 65535) * 255) : samples[p * ch + k]!);
            const want = ch === 1 ? [s(0), s(0), s(0), 255] : ch === 2 ? [s(0), s(0), s(0), s(1)] : ch === 3 ? [s(0), s(1), s(2), 255] : [s(0), s(1), s(2), s(3)];
            expect(Array.from(img.rgba.subarray(4 * p, 4 * p + 4))).toEqual(want);
          }
          // Full precision: every sample / (2^depth − 1).
          const full = decodePngSamples(png(W, H, color, depth, samples, filter));
          expect(full.channels).toBe(ch);
          expect(Array.from(full.data)).toEqual(samples.map((x) => Math.fround(x / max)));
        }
      });
    }
  }
  it('clear errors', () => {
    expect(thrown(() => decodePng(new Uint8Array([1, 2, 3]), 'x.png')).message).toMatch(/x\.png.*not a PNG/);
    expect(thrown(() => decodePng(png(2, 2, 3, 8, [0, 0, 0, 0], 0))).message).toContain('palette');
    expect(thrown(() => decodePng(png(2, 2, 2, 8, new Array(12).fill(0), 0, 1))).message).toContain('interlaced');
    const bad = png(2, 2, 2, 8, new Array(12).fill(9), 0);
    bad[bad.length - 20] ^= 0xff;
    expect(thrown(() => decodePng(bad)).message).toMatch(/CRC|damaged/);
    const four = png(2, 2, 0, 8, [0, 0, 0, 0], 0);
    four[24] = 4; // bit depth 4 (the CRC is then wrong too: patch it)
    const dv = new DataView(four.buffer, four.byteOffset);
    dv.setUint32(29, crc32(four.subarray(12, 29)));
    expect(thrown(() => decodePng(four)).message).toContain('4-bit');
  });
});
