import { inflateSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { encodePng, rasterize } from '../../src/node/raster.js';

/** Chunks of a PNG file: [type, data]. */
function chunks(png: Uint8Array): [string, Uint8Array][] {
  const out: [string, Uint8Array][] = [];
  const dv = new DataView(png.buffer, png.byteOffset, png.byteLength);
  for (let o = 8; o < png.length; ) {
    const len = dv.getUint32(o);
    out.push([String.fromCharCode(...png.subarray(o + 4, o + 8)), png.subarray(o + 8, o + 8 + len)]);
    o += 12 + len;
  }
  return out;
}

describe('encodePng', () => {
  it('writes a PNG whose pixels inflate back to the input', () => {
    const w = 3;
    const h = 2;
    const rgb = Uint8Array.from({ length: w * h * 3 }, (_, i) => (i * 37) & 255);
    const png = encodePng(rgb, w, h);
    expect(Array.from(png.subarray(0, 8))).toEqual([137, 80, 78, 71, 13, 10, 26, 10]);
    const c = chunks(png);
    expect(c.map(([t]) => t)).toEqual(['IHDR', 'IDAT', 'IEND']);
    const ihdr = new DataView(c[0]![1].buffer, c[0]![1].byteOffset);
    expect([ihdr.getUint32(0), ihdr.getUint32(4), c[0]![1][8], c[0]![1][9]]).toEqual([w, h, 8, 2]);
    const raw = inflateSync(c[1]![1]);
    for (let y = 0; y < h; y++) {
      expect(raw[y * (3 * w + 1)]).toBe(0); // filter type none
      expect(Array.from(raw.subarray(y * (3 * w + 1) + 1, (y + 1) * (3 * w + 1)))).toEqual(
        Array.from(rgb.subarray(3 * w * y, 3 * w * (y + 1))),
      );
    }
  });
});

describe('rasterize', () => {
  it('draws a framed triangle facing the camera in the middle of the image, background white', () => {
    const positions = Float64Array.from([-1, -1, 0, 1, -1, 0, 0, 1, 0]);
    const normals = Float64Array.from([0, 0, 1, 0, 0, 1, 0, 0, 1]);
    const png = rasterize(positions, normals, Uint32Array.of(0, 1, 2), { width: 32, height: 32 });
    const raw = inflateSync(chunks(png)[1]![1]);
    const px = (x: number, y: number) => Array.from(raw.subarray(y * 97 + 1 + 3 * x, y * 97 + 4 + 3 * x));
    expect(px(0, 0)).toEqual([255, 255, 255]);
    const centre = px(16, 18);
    expect(centre[0]).toBeLessThan(255);
    expect(centre[0]).toBeGreaterThan(50);
  });
});
