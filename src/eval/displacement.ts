/**
 * Displaced limit surfaces (issue 9, items 3–5; CPU): the limit surface moved by a map looked
 * up at the limit UVs (src/eval/uv.ts) —
 *
 * - scalar: P' = P + s·(h(U, V) − mid)·N, N the unit limit normal (mid 0 unless given);
 * - vector (tangent space): P' = P + s·(d.x·T + d.y·B + d.z·N), with T the unit tangent along
 *   the texture's U (∂P/∂U from the position and UV derivatives, made orthogonal to N) and
 *   B = N × T — the convention of tangent-space vector displacement maps.
 *
 * The map is sampled bilinearly with repeat wrapping at texel centres, row 0 at the top (V = 0
 * is the image's bottom row, as for OBJ texture coordinates). The displaced normal comes from
 * central differences of P' in ptex (u, v) (one-sided at the domain's edges), so it accounts for
 * the map's slope. `DisplacedEvaluator` has `LimitEvaluator`'s `evaluate`, so the tessellators
 * (uniform, adaptive) and the adaptive factors (which then see the displaced surface) take it
 * unchanged; each output vertex is evaluated once by its owner face, so the displaced output
 * stays watertight by index, on UV seams too (the owner's UV decides there).
 */
import { CcError } from '../mesh/errors.js';
import type { LimitEvaluator } from './limit.js';
import type { UVEvaluator } from './uv.js';

export interface DisplacementMap {
  width: number;
  height: number;
  /** 1 (scalar) or 3 (vector) values per texel. */
  channels: number;
  /** width × height × channels values, rows top to bottom. */
  data: Float32Array;
}

export interface DisplacementOptions {
  /** Multiplies the displacement (default 1). */
  scale?: number;
  /** Vector displacement in the tangent frame (3-channel map); default scalar along the normal. */
  vector?: boolean;
  /**
   * Scalar maps: the map value of no displacement, subtracted before scaling (default 0; 0.5
   * for 8/16-bit exports with a mid-grey zero, such as ZBrush's Mid 0.5). Not used by vector maps.
   */
  mid?: number;
}

/** Bilinear sample of channel c..c+n of `map` at texture coordinates (U, V) into out[0..n). */
export function sampleMap(map: DisplacementMap, U: number, V: number, out: Float64Array, n = map.channels): void {
  const { width: W, height: H, channels: C, data } = map;
  const x = U * W - 0.5;
  const y = (1 - V) * H - 0.5;
  const x0 = Math.floor(x);
  const y0 = Math.floor(y);
  const fx = x - x0;
  const fy = y - y0;
  const wrap = (i: number, m: number) => ((i % m) + m) % m;
  const xa = wrap(x0, W),
    xb = wrap(x0 + 1, W),
    ya = wrap(y0, H),
    yb = wrap(y0 + 1, H);
  for (let c = 0; c < n; c++) {
    const a = data[(ya * W + xa) * C + c]!;
    const b = data[(ya * W + xb) * C + c]!;
    const d = data[(yb * W + xa) * C + c]!;
    const e = data[(yb * W + xb) * C + c]!;
    out[c] = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * d + fx * e);
  }
}

export function validateDisplacementMap(map: DisplacementMap, vector: boolean): void {
  if (!(Number.isInteger(map.width) && Number.isInteger(map.height) && map.width >= 1 && map.height >= 1)) {
    throw new CcError('option', `displacement map size must be whole texels, got ${map.width}×${map.height}`);
  }
  if (map.data.length !== map.width * map.height * map.channels)
    throw new CcError('option', `displacement map: ${map.data.length} values for ${map.width}×${map.height}×${map.channels}`);
  if (vector && map.channels < 3)
    throw new CcError('option', `vector displacement needs a map with 3 channels (RGB), this one has ${map.channels}`);
}

/**
 * The largest distance the map moves a point: |scale| × max |value − mid| over the texels
 * (scalar), |scale| × the longest texel vector (vector; the tangent frame is orthonormal). The
 * bilinear lookup never leaves the texels' range (or their vectors' convex hull), so this
 * bounds every displacement exactly as sampled, not only at texel centres. The adaptive
 * tessellation grows its culling bounds by it (tess/factors.ts, gpu/shaders/adaptive.wgsl).
 */
export function displacementBound(map: DisplacementMap, opts: DisplacementOptions = {}): number {
  return Math.abs(opts.scale ?? 1) * maxDisplacementValue(map, opts.vector ?? false, opts.mid ?? 0);
}

/** max |value − mid| (scalar) or the longest vector (vector) over the map's texels: displacementBound before the scale. */
export function maxDisplacementValue(map: DisplacementMap, vector: boolean, mid: number): number {
  const { data, channels: C } = map;
  let m = 0;
  for (let i = 0; i < data.length; i += C) {
    m = Math.max(m, vector ? Math.hypot(data[i]!, data[i + 1]!, data[i + 2]!) : Math.abs(data[i]! - mid));
  }
  return m;
}

export class DisplacedEvaluator {
  readonly scale: number;
  readonly vector: boolean;
  readonly mid: number;
  /** displacementBound: no displaced point is farther than this from its limit point. */
  readonly bound: number;
  private readonly s = new Float64Array(12);
  private readonly t = new Float64Array(6);
  private readonly m = new Float64Array(4);
  private readonly a = new Float64Array(3);
  private readonly b = new Float64Array(3);
  private readonly c = new Float64Array(3);
  private readonly d = new Float64Array(3);
  /** Step of the normal's central differences, in ptex units. */
  static readonly STEP = 1e-4;
  /**
   * The step at ptex corners (cage vertices, n-gon centres, edge midpoints of non-quads), where
   * the differences are one-sided and the limit's derivatives may vanish (extraordinary
   * vertices): larger, so float32 (the GPU's GpuDisplacement) keeps enough digits of them.
   */
  static readonly CORNER_STEP = 1e-2;

  constructor(
    readonly positions: Pick<LimitEvaluator, 'evaluate'>,
    readonly uvs: Pick<UVEvaluator, 'evaluate'>,
    readonly map: DisplacementMap,
    opts: DisplacementOptions = {},
  ) {
    this.scale = opts.scale ?? 1;
    this.vector = opts.vector ?? false;
    this.mid = opts.mid ?? 0;
    if (!Number.isFinite(this.mid)) throw new CcError('option', `displacement mid-level must be a finite number, got ${this.mid}`);
    if (!Number.isFinite(this.scale)) throw new CcError('option', `displacement scale must be a finite number, got ${this.scale}`);
    validateDisplacementMap(map, this.vector);
    this.bound = Math.abs(this.scale) * maxDisplacementValue(map, this.vector, this.mid);
  }

  /** The displaced point at (ptex, u, v) into p[0..3); false where the face has no surface. */
  point(ptex: number, u: number, v: number, p: Float64Array): boolean {
    const S = this.s;
    if (!this.positions.evaluate(ptex, u, v, S)) return false;
    const T = this.t;
    this.uvs.evaluate(ptex, u, v, T);
    const m = this.m;
    sampleMap(this.map, T[0]!, T[1]!, m, this.vector ? 3 : 1);
    const nx = S[9]!,
      ny = S[10]!,
      nz = S[11]!;
    if (!this.vector) {
      const h = this.scale * (m[0]! - this.mid);
      p[0] = S[0]! + h * nx;
      p[1] = S[1]! + h * ny;
      p[2] = S[2]! + h * nz;
      return true;
    }
    // ∂P/∂U = (P_u·V_v − P_v·V_u) / det, det = U_u·V_v − U_v·V_u (chain rule through the UV map).
    const Uu = T[2]!,
      Vu = T[3]!,
      Uv = T[4]!,
      Vv = T[5]!;
    const det = Uu * Vv - Uv * Vu;
    let tx = S[3]! * Vv - S[6]! * Vu;
    let ty = S[4]! * Vv - S[7]! * Vu;
    let tz = S[5]! * Vv - S[8]! * Vu;
    if (det < 0) [tx, ty, tz] = [-tx, -ty, -tz];
    const dn = tx * nx + ty * ny + tz * nz;
    tx -= dn * nx;
    ty -= dn * ny;
    tz -= dn * nz;
    const len = Math.hypot(tx, ty, tz);
    if (len > 0) {
      tx /= len;
      ty /= len;
      tz /= len;
    }
    const bx = ny * tz - nz * ty;
    const by = nz * tx - nx * tz;
    const bz = nx * ty - ny * tx;
    const s = this.scale;
    p[0] = S[0]! + s * (m[0]! * tx + m[1]! * bx + m[2]! * nx);
    p[1] = S[1]! + s * (m[0]! * ty + m[1]! * by + m[2]! * ny);
    p[2] = S[2]! + s * (m[0]! * tz + m[1]! * bz + m[2]! * nz);
    return true;
  }

  /** `LimitEvaluator.evaluate`'s layout: displaced position, its ∂/∂u and ∂/∂v (central differences) and unit normal. */
  evaluate(ptex: number, u: number, v: number, out: Float64Array): boolean {
    const { a, b, c, d } = this;
    if (!this.point(ptex, u, v, out)) {
      out.fill(NaN);
      return false;
    }
    const h = (u === 0 || u === 1) && (v === 0 || v === 1) ? DisplacedEvaluator.CORNER_STEP : DisplacedEvaluator.STEP;
    const u0 = Math.max(0, u - h),
      u1 = Math.min(1, u + h);
    const v0 = Math.max(0, v - h),
      v1 = Math.min(1, v + h);
    this.point(ptex, u0, v, a);
    this.point(ptex, u1, v, b);
    this.point(ptex, u, v0, c);
    this.point(ptex, u, v1, d);
    for (let k = 0; k < 3; k++) {
      out[3 + k] = (b[k]! - a[k]!) / (u1 - u0);
      out[6 + k] = (d[k]! - c[k]!) / (v1 - v0);
    }
    const nx = out[4]! * out[8]! - out[5]! * out[7]!;
    const ny = out[5]! * out[6]! - out[3]! * out[8]!;
    const nz = out[3]! * out[7]! - out[4]! * out[6]!;
    const len = Math.hypot(nx, ny, nz);
    out[9] = len > 0 ? nx / len : 0;
    out[10] = len > 0 ? ny / len : 0;
    out[11] = len > 0 ? nz / len : 0;
    return true;
  }
}

/** PFM (Portable Float Map: "Pf" one channel, "PF" three, float32, rows bottom to top, endianness from the scale's sign) as a map, rows top to bottom. */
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
  p = Math.min(p + 1, bytes.length); // the single whitespace byte before the data (none at the end of a bare header)
  if (!(Number.isInteger(width) && Number.isInteger(height) && width >= 1 && height >= 1 && width <= 16384 && height <= 16384))
    fail(`bad size ${width}×${height}`);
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
      if (!Number.isFinite(v)) fail(`value ${v} at texel (${(i / channels) | 0}, ${height - 1 - y}) is not finite`);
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

/**
 * A displacement map from decoded image samples in [0, 1] (a PNG at full precision: 8 or 16
 * bits; `channels` values per pixel, rows top to bottom): scalar maps take the first channel as
 * the height as it is (0 = no displacement unless a mid-level is given); vector maps (tangent
 * space, RGB) take 2·value − 1 per channel, so mid-grey is no displacement — the convention of
 * tangent-space maps. Alpha is ignored. `file` names the image in the error for a vector map
 * without colour.
 */
export function mapFromSamples(
  img: { width: number; height: number; channels: number; data: Float32Array },
  vector: boolean,
  file = 'image',
): DisplacementMap {
  const want = vector ? 3 : 1;
  if (vector && img.channels < 3)
    throw new CcError(
      'option',
      `vector displacement needs an RGB map; this image has ${img.channels === 1 ? 'grey' : 'grey + alpha'} samples`,
      { file },
    );
  const data = new Float32Array(img.width * img.height * want);
  for (let p = 0; p < img.width * img.height; p++) {
    for (let c = 0; c < want; c++) {
      const v = img.data[p * img.channels + c]!;
      data[p * want + c] = vector ? 2 * v - 1 : v;
    }
  }
  return { width: img.width, height: img.height, channels: want, data };
}

/** An 8-bit RGBA image (a browser's decoded picture) as a map: scalar = red / 255; vector = 2·channel/255 − 1 (RGB). */
export function mapFromRgba(rgba: Uint8Array | Uint8ClampedArray, width: number, height: number, vector: boolean): DisplacementMap {
  if (rgba.length !== 4 * width * height) throw new CcError('option', `image: ${rgba.length} bytes for ${width}×${height} RGBA pixels`);
  const channels = vector ? 3 : 1;
  const data = new Float32Array(width * height * channels);
  for (let p = 0; p < width * height; p++) {
    for (let c = 0; c < channels; c++) data[p * channels + c] = vector ? (2 * rgba[4 * p + c]!) / 255 - 1 : rgba[4 * p]! / 255;
  }
  return { width, height, channels, data };
}
