/**
 * Camera math (src/gpu/camera.ts, no GPU): the --camera syntax and its errors, framing as
 * docs/architecture.md and src/node/raster.ts define it, and a view-projection that puts points on the
 * pixels the CPU raster puts them on, with depth in [0, 1] over the whole bounding sphere.
 */
import { describe, expect, it } from 'vitest';
import { type Camera, bounds, frameCamera, parseCamera, transformPoint, viewProjection } from '../../src/gpu/camera.js';
import { thrown } from '../helpers.js';

describe('parseCamera', () => {
  it('reads every key, in any order, each optional', () => {
    expect(parseCamera('')).toEqual({});
    expect(parseCamera('eye=1,2,3,target=0,0.5,-1,fov=30')).toEqual({ eye: [1, 2, 3], target: [0, 0.5, -1], fovDeg: 30 });
    expect(parseCamera(' fov = 60 , eye=0,0,5')).toEqual({ fovDeg: 60, eye: [0, 0, 5] });
    expect(parseCamera('target=1e-1,-2,3')).toEqual({ target: [0.1, -2, 3] });
  });

  it('names the bad key or value', () => {
    const cases: [string, RegExp][] = [
      ['up=0,1,0', /unknown key 'up'/],
      ['eye=1,2', /eye needs 3 numbers, got 2/],
      ['eye=1,2,3,4', /eye needs 3 numbers, got 4/],
      ['fov=30,40', /fov needs one number, got 2/],
      ['eye=1,x,3', /eye: 'x' is not a finite number/],
      ['target=1,,3', /target: '' is not a finite number/],
      ['fov=abc', /fov: 'abc' is not a finite number/],
      ['fov=0', /fov must be between 0 and 180/],
      ['fov=180', /fov must be between 0 and 180/],
      ['eye=Infinity,0,0', /eye: 'Infinity' is not a finite number/],
      ['1,2,3', /'1' before any key/],
      ['fov=30,fov=40', /'fov' given twice/],
      ['eye=1,1,1,target=1,1,1', /eye and target are the same point/],
    ];
    for (const [spec, re] of cases) {
      const e = thrown(() => parseCamera(spec));
      expect(e.kind, spec).toBe('option');
      expect(e.message, spec).toMatch(re);
    }
  });
});

describe('frameCamera', () => {
  it('targets the box centre from +Z at the distance where the sphere + 10 % fits (raster.ts rule)', () => {
    const c = frameCamera([-1, -2, -3], [3, 2, 1], 200, 100);
    const r = 1.1 * 0.5 * Math.hypot(4, 4, 4);
    // Wide image: the vertical fov is the tighter one.
    const d = r / Math.sin(Math.PI / 8);
    expect(c.target).toEqual([1, 0, -1]);
    expect(c.eye[0]).toBe(1);
    expect(c.eye[1]).toBe(0);
    expect(c.eye[2]).toBeCloseTo(-1 + d, 12);
    expect(c.fovDeg).toBe(45);
    // Tall image: the horizontal fov is.
    const tall = frameCamera([-1, -1, -1], [1, 1, 1], 50, 100);
    const fit = 2 * Math.atan(Math.tan(Math.PI / 8) * 0.5);
    expect(tall.eye[2]).toBeCloseTo((1.1 * Math.sqrt(3)) / Math.sin(fit / 2), 12);
  });

  it('keeps what the caller gave, and offsets a default eye from a given target', () => {
    const c = frameCamera([0, 0, 0], [1, 1, 1], 64, 64, { target: [5, 5, 5], fovDeg: 30 });
    expect(c.target).toEqual([5, 5, 5]);
    expect(c.fovDeg).toBe(30);
    expect(c.eye.slice(0, 2)).toEqual([5, 5]);
    const e = frameCamera([0, 0, 0], [1, 1, 1], 64, 64, { eye: [0, 9, 0] });
    expect(e.eye).toEqual([0, 9, 0]);
    expect(e.target).toEqual([0.5, 0.5, 0.5]);
  });

  it('puts near and far around the whole bounding sphere', () => {
    const lo = [-1, -1, -1];
    const hi = [1, 1, 1];
    for (const partial of [{}, { eye: [3, 4, 5] as [number, number, number] }, { eye: [0.2, 0, 0] as [number, number, number] }]) {
      const c = frameCamera(lo, hi, 80, 60, partial);
      const m = viewProjection(c, 80, 60);
      // Points on the sphere of radius 1.1 × half-diagonal around the centre, in front of the eye.
      const r = 1.1 * Math.sqrt(3);
      for (let k = 0; k < 200; k++) {
        const z = 2 * ((k * 0.618034) % 1) - 1;
        const phi = k * 2.39996;
        const p = [r * Math.sqrt(1 - z * z) * Math.cos(phi), r * Math.sqrt(1 - z * z) * Math.sin(phi), r * z];
        const q = transformPoint(m, p);
        if (q[3] <= 0) continue; // behind the eye (eye inside the sphere)
        const depth = q[2] / q[3];
        expect(depth).toBeGreaterThanOrEqual(0);
        expect(depth).toBeLessThanOrEqual(1);
      }
    }
  });

  it('gives the unit box for no points', () => {
    expect(bounds([])).toEqual({ min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5] });
    expect(bounds([1, 2, 3, -1, 5, 0])).toEqual({ min: [-1, 2, 0], max: [1, 5, 3] });
  });
});

describe('viewProjection', () => {
  /** Pixel position the CPU raster (raster.ts) gives a point. */
  function rasterPixel(c: Camera, W: number, H: number, p: number[]): [number, number] {
    const f = norm(c.target.map((t, i) => t - c.eye[i]!));
    let r = cross(f, [0, 1, 0]);
    if (Math.hypot(...r) < 1e-9) r = [1, 0, 0];
    r = norm(r);
    const u = cross(r, f);
    const d = p.map((x, i) => x - c.eye[i]!);
    const z = dot(d, f);
    const focal = H / 2 / Math.tan((c.fovDeg * Math.PI) / 360);
    return [W / 2 + (focal * dot(d, r)) / z, H / 2 - (focal * dot(d, u)) / z];
  }

  it('maps points to the pixels the CPU raster maps them to (row 0 at the top)', () => {
    const W = 96;
    const H = 72;
    for (const cam of [
      { eye: [0, 0, 5], target: [0, 0, 0], fovDeg: 45 },
      { eye: [2, 3, -4], target: [0.5, -0.2, 0.1], fovDeg: 60 },
      { eye: [0, 6, 0], target: [0, 0, 0], fovDeg: 40 }, // straight down: the raster's fallback basis
    ] as Camera[]) {
      const m = viewProjection(cam, W, H, 0.1, 100);
      for (const p of [
        [0, 0, 0],
        [0.3, 0.7, -0.2],
        [-0.9, 0.1, 0.4],
      ]) {
        const q = transformPoint(m, p);
        const x = ((q[0] / q[3] + 1) / 2) * W;
        const y = ((1 - q[1] / q[3]) / 2) * H;
        const [ex, ey] = rasterPixel(cam, W, H, p);
        expect(x).toBeCloseTo(ex, 3);
        expect(y).toBeCloseTo(ey, 3);
      }
    }
  });

  it('is column-major with depth 0 at near and 1 at far', () => {
    const m = viewProjection({ eye: [0, 0, 0], target: [0, 0, -1], fovDeg: 90 }, 100, 100, 1, 10);
    // Translation sits in the last column, w = −z_view in the last row.
    expect(Array.from(m.slice(12, 16))).toEqual([0, 0, expect.closeTo(-10 / 9, 6), 0]);
    expect(m[11]).toBe(-1);
    const atNear = transformPoint(m, [0, 0, -1]);
    const atFar = transformPoint(m, [0, 0, -10]);
    expect(atNear[2] / atNear[3]).toBeCloseTo(0, 6);
    expect(atFar[2] / atFar[3]).toBeCloseTo(1, 6);
    // +Y up, +X right for a camera looking down −Z; 90° fov: the frustum edge at x = −z.
    const corner = transformPoint(m, [2, 2, -2]);
    expect([corner[0] / corner[3], corner[1] / corner[3]]).toEqual([expect.closeTo(1, 6), expect.closeTo(1, 6)]);
  });

  it('refuses a degenerate camera', () => {
    expect(thrown(() => viewProjection({ eye: [1, 1, 1], target: [1, 1, 1], fovDeg: 45 }, 10, 10)).message).toMatch(/same point/);
    expect(thrown(() => viewProjection({ eye: [0, 0, 1], target: [0, 0, 0], fovDeg: 45 }, 10, 10, 2, 1)).message).toMatch(/near < far/);
  });
});

const dot = (a: number[], b: number[]) => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
const cross = (a: number[], b: number[]) => [a[1]! * b[2]! - a[2]! * b[1]!, a[2]! * b[0]! - a[0]! * b[2]!, a[0]! * b[1]! - a[1]! * b[0]!];
const norm = (v: number[]) => {
  const l = Math.hypot(v[0]!, v[1]!, v[2]!);
  return v.map((x) => x / l);
};
