/**
 * The camera convention of docs/architecture.md, as pure math (no GPU): right-handed, +Y up, `fovDeg` the
 * vertical field of view, perspective with square pixels, image row 0 at the top. Without an
 * eye the model is framed: target = bounding-box centre, eye on +Z from the target at the
 * distance where the bounding sphere (+10 %) fits the view. The rule is the one of
 * src/node/raster.ts, number for number, so a GPU render and a CPU raster of the same mesh
 * compare pixel for pixel.
 */
import { CcError } from '../mesh/errors.js';

export type Vec3 = [number, number, number];

export interface Camera {
  eye: Vec3;
  target: Vec3;
  /** Vertical field of view in degrees (default 45). */
  fovDeg: number;
  /** Near / far clip distances along the view direction; `frameCamera` sets them from the bounding sphere. */
  near?: number;
  far?: number;
}

export const DEFAULT_FOV_DEG = 45;

const KEYS = { eye: 3, target: 3, fov: 1 } as const;
type Key = keyof typeof KEYS;

/**
 * Parses the CLI syntax `eye=x,y,z,target=x,y,z,fov=deg`: every key optional, in any order,
 * each at most once; an empty string is the default camera. Throws a `CcError` of kind
 * 'option' naming the bad key or value.
 */
export function parseCamera(spec: string): Partial<Camera> {
  const out: Partial<Camera> = {};
  const text = spec.trim();
  if (text === '') return out;
  const values = new Map<Key, string[]>();
  let current: Key | undefined;
  for (const raw of text.split(',')) {
    let token = raw.trim();
    const eq = token.indexOf('=');
    if (eq >= 0) {
      const key = token.slice(0, eq).trim();
      if (!(key in KEYS)) throw new CcError('option', `--camera: unknown key '${key}' (expected eye, target, fov)`);
      current = key as Key;
      if (values.has(current)) throw new CcError('option', `--camera: key '${current}' given twice`);
      values.set(current, []);
      token = token.slice(eq + 1).trim();
    } else if (current === undefined) {
      throw new CcError('option', `--camera: '${token}' before any key (expected eye=x,y,z,target=x,y,z,fov=deg)`);
    }
    values.get(current)!.push(token);
  }
  const numbers = (key: Key): number[] => {
    const v = values.get(key)!;
    const want = KEYS[key];
    if (v.length !== want) {
      throw new CcError(
        'option',
        `--camera: ${key} needs ${want === 1 ? 'one number' : `${want} numbers`}, got ${v.length} ('${key}=${v.join(',')}')`,
      );
    }
    return v.map((s) => {
      const x = s === '' ? NaN : Number(s);
      if (!Number.isFinite(x)) throw new CcError('option', `--camera: ${key}: '${s}' is not a finite number`);
      return x;
    });
  };
  if (values.has('eye')) out.eye = numbers('eye') as Vec3;
  if (values.has('target')) out.target = numbers('target') as Vec3;
  if (values.has('fov')) {
    const fov = numbers('fov')[0]!;
    if (!(fov > 0 && fov < 180)) throw new CcError('option', `--camera: fov must be between 0 and 180 degrees (exclusive), got ${fov}`);
    out.fovDeg = fov;
  }
  if (out.eye && out.target && out.eye.every((x, i) => x === out.target![i])) {
    throw new CcError('option', `--camera: eye and target are the same point (${out.eye.join(',')})`);
  }
  return out;
}

/** Axis-aligned bounds (min, max corners) of x, y, z triples. Empty input gives the unit cube at the origin. */
export function bounds(positions: ArrayLike<number>): { min: Vec3; max: Vec3 } {
  const min: Vec3 = [Infinity, Infinity, Infinity];
  const max: Vec3 = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i + 2 < positions.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      const x = positions[i + c]!;
      if (x < min[c]!) min[c] = x;
      if (x > max[c]!) max[c] = x;
    }
  }
  if (!(min[0] <= max[0])) return { min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5] };
  return { min, max };
}

/**
 * The full camera for a model with the given bounds, filling in what `partial` leaves out
 * (docs/architecture.md's framing, exactly as src/node/raster.ts does it): target = bounding-box centre,
 * eye = target + (0, 0, r / sin(fit / 2)) with r = 1.1 × half the box diagonal and fit the
 * smaller of the vertical and horizontal field of view. Near and far enclose the bounding
 * sphere (+10 %) as seen from the eye, so nothing of the model is clipped.
 */
export function frameCamera(
  bboxMin: ArrayLike<number>,
  bboxMax: ArrayLike<number>,
  width: number,
  height: number,
  partial: Partial<Camera> = {},
): Camera {
  const fovDeg = partial.fovDeg ?? DEFAULT_FOV_DEG;
  const fov = (fovDeg * Math.PI) / 180;
  const lo = [bboxMin[0]!, bboxMin[1]!, bboxMin[2]!];
  const hi = [bboxMax[0]!, bboxMax[1]!, bboxMax[2]!];
  const centre: Vec3 = [(lo[0]! + hi[0]!) / 2, (lo[1]! + hi[1]!) / 2, (lo[2]! + hi[2]!) / 2];
  const radius = 1.1 * 0.5 * Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
  const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * (width / height)));
  const target: Vec3 = partial.target ? [...partial.target] : centre;
  const eye: Vec3 = partial.eye ? [...partial.eye] : [target[0], target[1], target[2] + radius / Math.sin(fit / 2)];
  const d = Math.hypot(eye[0] - centre[0], eye[1] - centre[1], eye[2] - centre[2]);
  // A little slack past the sphere; the near plane never reaches the eye (depth precision).
  const R = Math.max(radius, 1e-6) * 1.01;
  const far = partial.far ?? d + R;
  const near = partial.near ?? Math.max(d - R, far * 1e-4);
  return { eye, target, fovDeg, near, far };
}

/** Camera basis as raster.ts builds it: forward f, right r, up u; +Y up, r = (1, 0, 0) when looking along ±Y. */
export function cameraBasis(camera: Camera): { forward: Vec3; right: Vec3; up: Vec3 } {
  const { eye, target } = camera;
  const f = normalize([target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]]);
  if (f === null) throw new CcError('option', `camera: eye and target are the same point (${eye.join(',')})`);
  let r = cross(f, [0, 1, 0]);
  if (Math.hypot(...r) < 1e-9) r = [1, 0, 0];
  r = normalize(r)!;
  return { forward: f, right: r, up: cross(r, f) };
}

/**
 * projection × view, column-major (WebGPU / WGSL `mat4x4<f32>` layout), for clip space with
 * z in [0, 1]: a right-handed view looking down −Z, +Y up, the vertical fov of the camera and
 * the aspect width / height. `near` / `far` default to the camera's (set by `frameCamera`), else
 * 1/1000 and 1000 × the eye–target distance.
 */
export function viewProjection(camera: Camera, width: number, height: number, near?: number, far?: number): Float32Array {
  const { forward: f, right: r, up: u } = cameraBasis(camera);
  const e = camera.eye;
  const dist = Math.hypot(camera.target[0] - e[0], camera.target[1] - e[1], camera.target[2] - e[2]);
  const n = near ?? camera.near ?? dist * 1e-3;
  const fa = far ?? camera.far ?? dist * 1e3;
  if (!(n > 0 && fa > n)) throw new CcError('option', `camera: need 0 < near < far, got near ${n}, far ${fa}`);
  const t = 1 / Math.tan((camera.fovDeg * Math.PI) / 360);
  const aspect = width / height;
  // View rows: r, u, −f (camera looks down −Z); translation −R·eye.
  const view = [
    [r[0], r[1], r[2], -dot(r, e)],
    [u[0], u[1], u[2], -dot(u, e)],
    [-f[0], -f[1], -f[2], dot(f, e)],
    [0, 0, 0, 1],
  ];
  // Perspective, depth to [0, 1]: view z = −near ↦ 0, z = −far ↦ 1; w = −z.
  const proj = [
    [t / aspect, 0, 0, 0],
    [0, t, 0, 0],
    [0, 0, fa / (n - fa), (n * fa) / (n - fa)],
    [0, 0, -1, 0],
  ];
  const m = new Float32Array(16);
  for (let row = 0; row < 4; row++) {
    for (let col = 0; col < 4; col++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += proj[row]![k]! * view[k]![col]!;
      m[col * 4 + row] = s;
    }
  }
  return m;
}

/** Applies a column-major 4×4 to (x, y, z, 1): clip coordinates. */
export function transformPoint(m: ArrayLike<number>, p: ArrayLike<number>): [number, number, number, number] {
  const out: [number, number, number, number] = [0, 0, 0, 0];
  for (let row = 0; row < 4; row++) out[row] = m[row]! * p[0]! + m[4 + row]! * p[1]! + m[8 + row]! * p[2]! + m[12 + row]!;
  return out;
}

const dot = (a: Vec3, b: Vec3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
function normalize(v: Vec3): Vec3 | null {
  const l = Math.hypot(v[0], v[1], v[2]);
  return l > 0 && Number.isFinite(l) ? [v[0] / l, v[1] / l, v[2] / l] : null;
}
