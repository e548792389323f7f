/**
 * PNG files in Node (node:zlib inflates; src/image/png.ts reads the chunks and the rows, and
 * says what is supported): `decodePng` gives RGBA, 8 bits per channel, row 0 at the top
 * (`render --texture`); `decodePngSamples` every channel at full precision as floats in [0, 1]
 * (16-bit displacement maps).
 */
import { inflateSync } from 'node:zlib';
import { CcError } from '../mesh/errors.js';
import { type DecodedSamples, pngSamples, readPngChunks } from '../image/png.js';

export type { DecodedSamples } from '../image/png.js';

export interface DecodedImage {
  width: number;
  height: number;
  /** 4 bytes per pixel (R, G, B, A), rows top to bottom. */
  rgba: Uint8Array;
}

export function decodePng(bytes: Uint8Array, file = 'image'): DecodedImage {
  const img = decodePngSamples(bytes, file);
  const { width, height, channels, data } = img;
  const rgba = new Uint8Array(4 * width * height);
  const byte = (x: number) => Math.round(x * 255);
  for (let p = 0; p < width * height; p++) {
    const s = p * channels;
    const d = 4 * p;
    if (channels <= 2) {
      rgba[d] = rgba[d + 1] = rgba[d + 2] = byte(data[s]!);
      rgba[d + 3] = channels === 2 ? byte(data[s + 1]!) : 255;
    } else {
      rgba[d] = byte(data[s]!);
      rgba[d + 1] = byte(data[s + 1]!);
      rgba[d + 2] = byte(data[s + 2]!);
      rgba[d + 3] = channels === 4 ? byte(data[s + 3]!) : 255;
    }
  }
  return { width, height, rgba };
}

export function decodePngSamples(bytes: Uint8Array, file = 'image'): DecodedSamples {
  const png = readPngChunks(bytes, file);
  let raw: Uint8Array;
  try {
    raw = inflateSync(png.compressed);
  } catch (e) {
    throw new CcError('parse', `image data does not inflate: ${(e as Error).message} (PNG decoding)`, { file });
  }
  return pngSamples(png, raw, file);
}
