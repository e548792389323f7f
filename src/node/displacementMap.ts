/**
 * Displacement maps from files (Node only): PNG (8- or 16-bit grey, grey + alpha, RGB, RGBA;
 * src/node/pngDecode.ts) and PFM (Portable Float Map: float32, "Pf" one channel or "PF" three,
 * rows bottom to top in the file, endianness from the scale's sign).
 *
 * Values: a PFM's floats as they are; a PNG's samples as `mapFromSamples` (eval/displacement.ts)
 * takes them (scalar: the first channel as the height; vector: 2·value − 1 per channel).
 */
import { CcError } from '../mesh/errors.js';
import { type DisplacementMap, mapFromSamples, parsePfm } from '../eval/displacement.js';

export { encodePfm, parsePfm } from '../eval/displacement.js';
import { readBinaryFile } from './files.js';
import { decodePngSamples } from './pngDecode.js';

export function loadDisplacementMap(path: string, vector: boolean): DisplacementMap {
  const bytes = readBinaryFile(path);
  const lower = path.toLowerCase();
  if (lower.endsWith('.pfm')) return parsePfm(bytes, path);
  if (!lower.endsWith('.png')) throw new CcError('option', 'displacement maps are .png (8 or 16 bits) or .pfm (float32)', { file: path });
  return mapFromSamples(decodePngSamples(bytes, path), vector, path);
}
