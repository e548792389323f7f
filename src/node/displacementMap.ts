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
import { type DisplacementMap, parsePfm } from '../eval/displacement.js';

export { encodePfm, parsePfm } from '../eval/displacement.js';
import { readBinaryFile } from './files.js';
import { decodePngSamples } from './pngDecode.js';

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
