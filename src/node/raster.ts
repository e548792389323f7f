/**
 * A small CPU rasteriser for documentation pictures (Node only): indexed triangles with
 * per-vertex normals, z-buffered, headlight Blinn-Phong, optional per-triangle colours and
 * wireframe, written as PNG. The camera follows docs/architecture.md: +Y up, vertical fov in degrees,
 * row 0 at the top; without an eye it frames the model (target = bounding-box centre, eye on
 * +Z at the distance where the bounding sphere + 10 % fits the view).
 * The real renderer is the WebGPU pipeline; this only makes the docs' figures reproducible.
 */
import { deflateSync } from 'node:zlib';
import { crc32 } from '../image/png.js';

export interface RasterOptions {
  width: number;
  height: number;
  fovDeg?: number;
  eye?: [number, number, number];
  target?: [number, number, number];
  /** RGB in 0..1 per triangle (default light grey). */
  triangleColors?: Float32Array;
  /** Draw triangle edges darker (a wireframe overlay). */
  wireframe?: boolean;
}

export function rasterize(positions: Float64Array, normals: Float64Array, triangles: Uint32Array, o: RasterOptions): Uint8Array {
  return encodePng(rasterizeRgb(positions, normals, triangles, o), o.width, o.height);
}

/** The picture rasterize encodes, as 8-bit RGB rows (row 0 at the top): for comparing pictures pixel by pixel. */
export function rasterizeRgb(positions: Float64Array, normals: Float64Array, triangles: Uint32Array, o: RasterOptions): Uint8Array {
  const W = o.width;
  const H = o.height;
  const fov = ((o.fovDeg ?? 45) * Math.PI) / 180;
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let c = 0; c < 3; c++) {
      lo[c] = Math.min(lo[c]!, positions[i + c]!);
      hi[c] = Math.max(hi[c]!, positions[i + c]!);
    }
  }
  const centre = [0, 1, 2].map((c) => (lo[c]! + hi[c]!) / 2) as [number, number, number];
  const radius = 1.1 * 0.5 * Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
  const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * (W / H)));
  const target = o.target ?? centre;
  const eye = o.eye ?? [target[0], target[1], target[2] + radius / Math.sin(fit / 2)];
  // Camera basis: forward f, right r, up u (+Y up).
  const f = norm([target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]]);
  let r = cross(f, [0, 1, 0]);
  if (Math.hypot(...r) < 1e-9) r = [1, 0, 0];
  r = norm(r);
  const u = cross(r, f);
  const focal = H / 2 / Math.tan(fov / 2);

  const n = positions.length / 3;
  const sx = new Float64Array(n);
  const sy = new Float64Array(n);
  const sz = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const d = [positions[3 * i]! - eye[0], positions[3 * i + 1]! - eye[1], positions[3 * i + 2]! - eye[2]];
    const z = dot(d, f);
    sz[i] = z;
    sx[i] = W / 2 + (focal * dot(d, r)) / z;
    sy[i] = H / 2 - (focal * dot(d, u)) / z;
  }
  const depth = new Float64Array(W * H).fill(Infinity);
  const rgb = new Uint8Array(W * H * 3).fill(255);
  const light = [-f[0], -f[1], -f[2]];
  for (let t = 0; t < triangles.length / 3; t++) {
    const a = triangles[3 * t]!;
    const b = triangles[3 * t + 1]!;
    const c = triangles[3 * t + 2]!;
    if (sz[a]! <= 0 || sz[b]! <= 0 || sz[c]! <= 0) continue;
    const area = (sx[b]! - sx[a]!) * (sy[c]! - sy[a]!) - (sx[c]! - sx[a]!) * (sy[b]! - sy[a]!);
    if (area === 0) continue;
    const col = o.triangleColors
      ? [o.triangleColors[3 * t]!, o.triangleColors[3 * t + 1]!, o.triangleColors[3 * t + 2]!]
      : [0.8, 0.8, 0.82];
    const x0 = Math.max(0, Math.floor(Math.min(sx[a]!, sx[b]!, sx[c]!)));
    const x1 = Math.min(W - 1, Math.ceil(Math.max(sx[a]!, sx[b]!, sx[c]!)));
    const y0 = Math.max(0, Math.floor(Math.min(sy[a]!, sy[b]!, sy[c]!)));
    const y1 = Math.min(H - 1, Math.ceil(Math.max(sy[a]!, sy[b]!, sy[c]!)));
    for (let y = y0; y <= y1; y++) {
      for (let x = x0; x <= x1; x++) {
        const px = x + 0.5;
        const py = y + 0.5;
        const w0 = ((sx[b]! - px) * (sy[c]! - py) - (sx[c]! - px) * (sy[b]! - py)) / area;
        const w1 = ((sx[c]! - px) * (sy[a]! - py) - (sx[a]! - px) * (sy[c]! - py)) / area;
        const w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const z = w0 * sz[a]! + w1 * sz[b]! + w2 * sz[c]!;
        const k = y * W + x;
        if (z >= depth[k]!) continue;
        depth[k] = z;
        const nn = norm(
          [0, 1, 2].map((q) => w0 * normals[3 * a + q]! + w1 * normals[3 * b + q]! + w2 * normals[3 * c + q]!) as [number, number, number],
        );
        const lambert = Math.abs(dot(nn, light)); // two-sided: back faces of open meshes show too
        const spec = lambert ** 40;
        const edge =
          o.wireframe &&
          (Math.min(w0, w1, w2) * Math.abs(area)) / Math.max(...[dist(a, b, sx, sy), dist(b, c, sx, sy), dist(c, a, sx, sy)]) < 0.6;
        for (let q = 0; q < 3; q++) {
          let v = col[q]! * (0.15 + 0.7 * lambert) + 0.15 * spec;
          if (edge) v *= 0.35;
          rgb[3 * k + q] = Math.max(0, Math.min(255, Math.round(255 * v)));
        }
      }
    }
  }
  return rgb;
}

function dist(a: number, b: number, sx: Float64Array, sy: Float64Array): number {
  return Math.hypot(sx[a]! - sx[b]!, sy[a]! - sy[b]!);
}
const dot = (a: number[], b: number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
const cross = (a: number[], b: number[]): [number, number, number] => [
  a[1]! * b[2]! - a[2]! * b[1]!,
  a[2]! * b[0]! - a[0]! * b[2]!,
  a[0]! * b[1]! - a[1]! * b[0]!,
];
function norm(v: number[]): [number, number, number] {
  const l = Math.hypot(v[0]!, v[1]!, v[2]!) || 1;
  return [v[0]! / l, v[1]! / l, v[2]! / l];
}

/** 8-bit RGB PNG (filter 0 rows, zlib from node:zlib). */
export function encodePng(rgb: Uint8Array, width: number, height: number): Uint8Array {
  const raw = new Uint8Array((3 * width + 1) * height);
  for (let y = 0; y < height; y++) raw.set(rgb.subarray(3 * width * y, 3 * width * (y + 1)), y * (3 * width + 1) + 1);
  const chunk = (type: string, data: Uint8Array): Uint8Array => {
    const out = new Uint8Array(12 + data.length);
    const dv = new DataView(out.buffer);
    dv.setUint32(0, data.length);
    for (let i = 0; i < 4; i++) out[4 + i] = type.charCodeAt(i);
    out.set(data, 8);
    dv.setUint32(8 + data.length, crc32(out.subarray(4, 8 + data.length)));
    return out;
  };
  const ihdr = new Uint8Array(13);
  const dv = new DataView(ihdr.buffer);
  dv.setUint32(0, width);
  dv.setUint32(4, height);
  ihdr[8] = 8; // bit depth
  ihdr[9] = 2; // RGB
  const parts = [
    Uint8Array.of(137, 80, 78, 71, 13, 10, 26, 10),
    chunk('IHDR', ihdr),
    chunk('IDAT', new Uint8Array(deflateSync(raw))),
    chunk('IEND', new Uint8Array(0)),
  ];
  const png = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let o = 0;
  for (const p of parts) {
    png.set(p, o);
    o += p.length;
  }
  return png;
}
