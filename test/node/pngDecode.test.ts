/**
 * The PNG decoder (src/node/pngDecode.ts): round trip with encodePng; grey, grey + alpha, RGB,
 * RGBA at 8 and 16 bits with every row filter (files written here by a tiny encoder); clear
 * errors for palette, interlaced, 4-bit, damaged and non-PNG input.
 */
import { describe, expect, it } from 'vitest';
import { encodePng } from '../../src/node/raster.js';
import { decodePng, decodePngSamples } from '../../src/node/pngDecode.js';
import { makePng, pngCrc32 as crc32, thrown } from '../helpers.js';

const png = makePng;

describe('decodePng', () => {
  it('reads back what encodePng writes', () => {
    const rgb = Uint8Array.from({ length: 3 * 5 * 3 }, (_, i) => (i * 37) & 255);
    const img = decodePng(encodePng(rgb, 5, 3));
    expect([img.width, img.height]).toEqual([5, 3]);
    for (let i = 0; i < 15; i++)
      expect([img.rgba[4 * i], img.rgba[4 * i + 1], img.rgba[4 * i + 2], img.rgba[4 * i + 3]]).toEqual([
        rgb[3 * i],
        rgb[3 * i + 1],
        rgb[3 * i + 2],
        255,
      ]);
  });
  const W = 4,
    H = 3;
  for (const [color, ch] of [
    [0, 1],
    [4, 2],
    [2, 3],
    [6, 4],
  ] as const) {
    for (const depth of [8, 16]) {
      it(`colour type ${color}, ${depth} bits, every filter`, () => {
        const max = depth === 16 ? 65535 : 255;
        const samples = Array.from({ length: W * H * ch }, (_, i) => (i * 7919 + 13) % (max + 1));
        for (let filter = 0; filter <= 4; filter++) {
          const img = decodePng(png(W, H, color, depth, samples, filter));
          for (let p = 0; p < W * H; p++) {
            const s = (k: number) => (depth === 16 ? Math.round((samples[p * ch + k]! / 65535) * 255) : samples[p * ch + k]!);
            const want =
              ch === 1
                ? [s(0), s(0), s(0), 255]
                : ch === 2
                  ? [s(0), s(0), s(0), s(1)]
                  : ch === 3
                    ? [s(0), s(1), s(2), 255]
                    : [s(0), s(1), s(2), s(3)];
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
