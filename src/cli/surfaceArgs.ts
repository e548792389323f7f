/** Options tessellate and render share: the displacement map and the adaptive view. */
import { type DisplacementMap, type DisplacementOptions, validateDisplacementMap } from '../eval/displacement.js';
import { type Camera, parseCamera } from '../gpu/camera.js';
import { loadDisplacementMap } from '../node/displacementMap.js';
import { parseSize } from '../node/renderPng.js';
import { ADAPTIVE_DEFAULTS } from '../tess/factors.js';
import { type Args, UsageError, str } from './args.js';

export const DISPLACEMENT_OPTIONS = ['displacement', 'displacement-scale', 'displacement-mid'];

export const DISPLACEMENT_HELP = `  --displacement MAP      displace by MAP.png (8/16-bit) or MAP.pfm at the limit UVs
  --displacement-scale S  scale of the displacement (default 1)
  --displacement-mid M    the map value that does not move (scalar maps; default 0)
  --vector                vector map (RGB, 2v−1 for PNG) in the tangent frame`;

export type DisplacementArgs = { file: string; map: DisplacementMap; opts: DisplacementOptions & { scale: number; vector: boolean } };

/** --displacement MAP [--displacement-scale S] [--displacement-mid M] [--vector]: the map and options, or null without --displacement. */
export function displacementArgs(args: Args): DisplacementArgs | null {
  const file = str(args, 'displacement');
  if (file === undefined) {
    for (const k of ['displacement-scale', 'displacement-mid', 'vector'])
      if (args.options.has(k)) throw new UsageError(`--${k} needs --displacement MAP`);
    return null;
  }
  const number = (name: string, fallback: number) => {
    const v = str(args, name);
    const x = v === undefined ? fallback : Number(v);
    if (!Number.isFinite(x) || v === '') throw new UsageError(`--${name} must be a number, got '${v}'`);
    return x;
  };
  const scale = number('displacement-scale', 1);
  const mid = number('displacement-mid', 0);
  const vector = args.options.has('vector');
  if (vector && args.options.has('displacement-mid'))
    throw new UsageError('--displacement-mid is for scalar maps (vector PNG maps are 2v − 1 already)');
  const map = loadDisplacementMap(file, vector);
  validateDisplacementMap(map, vector); // before any device starts: a wrong map is the first error
  return { file, map, opts: { scale, vector, ...(mid !== 0 ? { mid } : {}) } };
}

/** How the output names a displacement: `, displaced by FILE (scalar, scale S[, mid M])`. */
export function displacementNote(d: DisplacementArgs): string {
  return `, displaced by ${d.file} (${d.opts.vector ? 'vector' : 'scalar'}, scale ${d.opts.scale}${d.opts.mid !== undefined ? `, mid ${d.opts.mid}` : ''})`;
}

/** --size WxH (default 1024x768), --camera (fields over the framing camera), --error-px, --no-cull (adaptive). */
export function viewArgs(args: Args): { width: number; height: number; camera: Partial<Camera>; errorPx: number; cull: boolean } {
  const { width, height } = parseSize(str(args, 'size') ?? '1024x768');
  const camera: Partial<Camera> = str(args, 'camera') !== undefined ? parseCamera(str(args, 'camera')!) : {};
  const e = str(args, 'error-px');
  const errorPx = e === undefined ? ADAPTIVE_DEFAULTS.errorPx : Number(e);
  if (!(errorPx > 0 && errorPx <= 1000)) throw new UsageError(`--error-px must be a number of pixels in (0, 1000], got '${e}'`);
  return { width, height, camera, errorPx, cull: !args.options.has('no-cull') };
}
