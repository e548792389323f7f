/**
 * PNG decoding without a platform (issue 9: 16-bit displacement maps in Node and in the
 * browser): the chunks, checked (signature, CRCs, IHDR), and the unfiltered samples; the
 * caller inflates the image data in between — node:zlib in src/node/pngDecode.ts, the
 * browser's DecompressionStream('deflate') in the viewer. 8- and 16-bit grey, grey + alpha,
 * RGB and RGBA, not interlaced, all five row filters (PNG specification, ISO/IEC 15948 §9).
 * Anything else (palette images, other bit depths, Adam7 interlacing, a damaged file) is a
 * `CcError` of kind 'parse' naming the file and what is wrong.
 */
import { CcError } from '../mesh/errors.js';

/** Samples of a PNG at full precision: `channels` (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA) values in [0, 1] per pixel, rows top to bottom. */
export interface DecodedSamples {
  width: number;
  height: number;
  channels: number;
  /** Bits per sample in the file (8 or 16). */
  depth: number;
  data: Float32Array;
}

/** What readPngChunks found: the image header and the compressed image data (the IDAT chunks, joined). */
export interface PngChunks {
  width: number;
  height: number;
  depth: number;
  channels: number;
  /** zlib stream of the filtered rows. */
  compressed: Uint8Array;
}

const SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
const CHANNELS: Record<number, number> = { 0: 1, 2: 3, 4: 2, 6: 4 };
const COLOR_NAMES: Record<number, string> = { 0: 'grey', 2: 'RGB', 3: 'palette', 4: 'grey + alpha', 6: 'RGBA' };

function failer(file: string) {
  return (what: string): never => {
    throw new CcError('parse', `${what} (PNG decoding)`, { file });
  };
}

/** The header and the compressed data of a PNG, every chunk's CRC checked. */
export function readPngChunks(bytes: Uint8Array, file = 'image'): PngChunks {
  const fail = failer(file);
  if (bytes.length < 8 || SIGNATURE.some((b, i) => bytes[i] !== b)) fail('not a PNG file (bad signature)');
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let p = 8;
  let width = 0;
  let height = 0;
  let depth = 0;
  let color = -1;
  const idat: Uint8Array[] = [];
  let ended = false;
  while (p + 12 <= bytes.length && !ended) {
    const len = view.getUint32(p);
    const type = String.fromCharCode(bytes[p + 4]!, bytes[p + 5]!, bytes[p + 6]!, bytes[p + 7]!);
    if (p + 12 + len > bytes.length) fail(`chunk ${type} is truncated`);
    const data = bytes.subarray(p + 8, p + 8 + len);
    if (crc32(bytes, p + 4, p + 8 + len) !== view.getUint32(p + 8 + len)) fail(`chunk ${type} has a bad CRC (damaged file)`);
    if (type === 'IHDR') {
      if (len !== 13) fail('IHDR chunk has the wrong size');
      width = view.getUint32(p + 8);
      height = view.getUint32(p + 12);
      depth = data[8]!;
      color = data[9]!;
      if (data[10] !== 0 || data[11] !== 0) fail('unknown compression or filter method');
      if (data[12] !== 0) fail('interlaced (Adam7) PNG is not supported; save it without interlacing');
      if (CHANNELS[color] === undefined)
        fail(`${COLOR_NAMES[color] ?? `colour type ${color}`} PNG is not supported; use grey, grey + alpha, RGB or RGBA`);
      if (depth !== 8 && depth !== 16) fail(`${depth}-bit samples are not supported; use 8 or 16 bits per channel`);
      if (width < 1 || height < 1 || width > 16384 || height > 16384) fail(`image size ${width}×${height} is outside 1..16384 a side`);
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      ended = true;
    }
    p += 12 + len;
  }
  if (color < 0) fail('no IHDR chunk');
  if (!idat.length) fail('no image data (IDAT)');
  const compressed = new Uint8Array(idat.reduce((n, d) => n + d.length, 0));
  let o = 0;
  for (const d of idat) {
    compressed.set(d, o);
    o += d.length;
  }
  return { width, height, depth, channels: CHANNELS[color]!, compressed };
}

/** The samples of `png` from its inflated image data `raw` (the filtered rows). */
export function pngSamples(png: PngChunks, raw: Uint8Array, file = 'image'): DecodedSamples {
  const fail = failer(file);
  const { width, height, depth, channels } = png;
  const bpp = (channels * depth) / 8; // bytes per pixel
  const stride = width * bpp;
  if (raw.length < height * (stride + 1)) fail(`image data is short: ${raw.length} bytes for ${width}×${height}`);
  const cur = new Uint8Array(stride);
  const prev = new Uint8Array(stride);
  const data = new Float32Array(width * height * channels);
  const maxValue = depth === 16 ? 65535 : 255;
  for (let y = 0; y < height; y++) {
    const o = y * (stride + 1);
    const filter = raw[o]!;
    for (let i = 0; i < stride; i++) {
      const x = raw[o + 1 + i]!;
      const a = i >= bpp ? cur[i - bpp]! : 0;
      const b = prev[i]!;
      const c = i >= bpp ? prev[i - bpp]! : 0;
      let v: number;
      switch (filter) {
        case 0:
          v = x;
          break;
        case 1:
          v = x + a;
          break;
        case 2:
          v = x + b;
          break;
        case 3:
          v = x + ((a + b) >> 1);
          break;
        case 4: {
          const pa = Math.abs(b - c);
          const pb = Math.abs(a - c);
          const pc = Math.abs(a + b - 2 * c);
          v = x + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
          break;
        }
        default:
          return fail(`row ${y} has an unknown filter type ${filter}`);
      }
      cur[i] = v & 0xff;
    }
    for (let x = 0; x < width * channels; x++) {
      data[y * width * channels + x] = (depth === 16 ? (cur[2 * x]! << 8) | cur[2 * x + 1]! : cur[x]!) / maxValue;
    }
    prev.set(cur);
  }
  return { width, height, channels, depth, data };
}

let crcTable: Uint32Array | undefined;
/** The CRC-32 of PNG chunks (ISO 3309) over bytes[start, end): the decoder here and the encoder (node/raster.ts). */
export function crc32(bytes: Uint8Array, start = 0, end = bytes.length): number {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = start; i < end; i++) c = crcTable[(c ^ bytes[i]!) & 0xff]! ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
