/**
 * Displacement maps from files (Node only): PNG (8- or 16-bit grey, grey + alpha, RGB, RGBA;
 * src/node/pngDecode.ts) and PFM (Portable Float Map: float32, "Pf" one channel or "PF" three,
 * rows bottom to top in the file, endianness from the scale's sign).
 *
 * Values: a PFM's floats as they are. A PNG's samples in [0, 1] are the height as they are for
 * scalar maps (0 = no displacement); for vector maps (tangent space, RGB) each channel is
 * 2·value − 1, so mid-grey is no displacement — the convention of tangent-space maps.
 * A scalar map with colour uses its first channel; alpha is ignored.
 */
import { CcError } from '../mesh/errors.js';
import type { DisplacementMap } from '../eval/displacement.js';
import { readBinaryFile } from './files.js';
import { decodePngSamples } from './pngDecode.js';

export function parsePfm(bytes: Uint8Array, file = 'map.pfm'): DisplacementMap {
  const fail = (what: string): never => {
    throw new CcError('parse', `${what} (PFM float map)`, { file });
  };
  // Header: three whitespace-separated tokens after the magic, then one whitespace byte.
  let p = 0;
  const token = (): string => {
    while (p < bytes.length && /\s/.test(String.fromCharCode(bytes[p]!))) p++;
    const s = p;
    while (p < bytes.length && !/\s/.test(String.fromCharCode(bytes[p]!))) p++;
    return String.fromCharCode(...bytes.subarray(s, p));
  };
  const magic = token();
  if (magic !== 'PF' && magic !== 'Pf') fail(`not a PFM file (magic '${magic.slice(0, 8)}', expected PF or Pf)`);
  const width = Number(token());
  const height = Number(token());
  const scale = Number(token());
  p++; // the single whitespace byte before the data
  if (!(Number.isInteger(width) && Number.isInteger(height) && width >= 1 && height >= 1 && width <= 16384 && height <= 16384)) fail(`bad size ${width}×${height}`);
  if (!Number.isFinite(scale) || scale === 0) fail(`bad scale '${scale}'`);
  const channels = magic === 'PF' ? 3 : 1;
  const n = width * height * channels;
  if (bytes.length - p < 4 * n) fail(`data is short: ${bytes.length - p} bytes for ${width}×${height}×${channels} floats`);
  const view = new DataView(bytes.buffer, bytes.byteOffset + p, 4 * n);
  const little = scale < 0;
  const data = new Float32Array(n);
  for (let y = 0; y < height; y++) {
    const src = (height - 1 - y) * width * channels; // file rows run bottom to top
    for (let i = 0; i < width * channels; i++) {
      const v = view.getFloat32(4 * (src + i), little);
      if (!Number.isFinite(v)) fail(`value ${v} at texel (${i / channels | 0}, ${height - 1 - y}) is not finite`);
      data[y * width * channels + i] = v;
    }
  }
  return { width, height, channels, data };
}

/** A PFM file's bytes for a map (rows written bottom to top, little-endian): for tests and tools. */
export function encodePfm(map: DisplacementMap): Uint8Array {
  if (map.channels !== 1 && map.channels !== 3) throw new CcError('option', `PFM holds 1 or 3 channels, not ${map.channels}`);
  const head = new TextEncoder().encode(`${map.channels === 3 ? 'PF' : 'Pf'}\n${map.width} ${map.height}\n-1\n`);
  const out = new Uint8Array(head.length + 4 * map.data.length);
  out.set(head);
  const view = new DataView(out.buffer, head.length);
  const row = map.width * map.channels;
  for (let y = 0; y < map.height; y++) {
    for (let i = 0; i < row; i++) view.setFloat32(4 * ((map.height - 1 - y) * row + i), map.data[y * row + i]!, true);
  }
  return out;
}

export function loadDisplacementMap(path: string, vector: boolean): DisplacementMap {
  const bytes = readBinaryFile(path);
  const lower = path.toLowerCase();
  if (lower.endsWith('.pfm')) return parsePfm(bytes, path);
  if (!lower.endsWith('.png')) throw new CcError('option', 'displacement maps are .png (8 or 16 bits) or .pfm (float32)', { file: path });
  const img = decodePngSamples(bytes, path);
  const want = vector ? 3 : 1;
  if (vector && img.channels < 3) throw new CcError('option', `vector displacement needs an RGB map; this PNG has ${img.channels === 1 ? 'grey' : 'grey + alpha'} samples`, { file: path });
  const data = new Float32Array(img.width * img.height * want);
  for (let p = 0; p < img.width * img.height; p++) {
    for (let c = 0; c < want; c++) {
      const v = img.data[p * img.channels + c]!;
      data[p * want + c] = vector ? 2 * v - 1 : v;
    }
  }
  return { width: img.width, height: img.height, channels: want, data };
}
