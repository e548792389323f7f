/**
 * What the three examples share, kept apart so each example's file is just its engine's
 * recipe: the deforming cage (a torus whose cage vertices wave), the camera (the library's
 * frameCamera / viewProjection, so every engine draws the same view), and the hook the browser
 * test reads (`?t=SECONDS` freezes time and draws one frame; window.__example then says what
 * was drawn).
 */
import { type Camera, type Cage, frameCamera, torusCage, viewProjection } from 'ccsubdiv';

export const cage: Cage = torusCage();
/** Segments per face edge of the fixed tessellation every example draws. */
export const SEGMENTS = 8;

/** The cage at time t seconds: a travelling wave in its distance from the axis (y) and in its thickness. */
export function deform(t: number, out: Float32Array<ArrayBuffer> = new Float32Array(cage.positions.length)): Float32Array<ArrayBuffer> {
  const p = cage.positions;
  for (let i = 0; i < p.length; i += 3) {
    const angle = Math.atan2(p[i + 2]!, p[i]!);
    const s = 1 + 0.15 * Math.sin(3 * angle + 2 * t);
    out[i] = p[i]! * s;
    out[i + 1] = p[i + 1]! * (1 + 0.4 * Math.cos(2 * angle - t));
    out[i + 2] = p[i + 2]! * s;
  }
  return out;
}

/** A camera that frames the cage's widest pose from above and to the side. */
export function camera(width: number, height: number): Camera {
  return frameCamera([-1.6, -0.45, -1.6], [1.6, 0.45, 1.6], width, height, { eye: [2.2, 3.0, 3.4] });
}

/** Column-major clip-from-world matrix of `camera` (WebGPU depth 0..1). */
export function cameraMatrix(width: number, height: number): Float32Array<ArrayBuffer> {
  return new Float32Array(viewProjection(camera(width, height), width, height));
}

/** `?t=` from the URL (null: animate). */
export function frozenTime(): number | null {
  const t = new URLSearchParams(location.search).get('t');
  return t === null ? null : Number(t);
}

/** Runs `frame(t)` every animation frame, or once at the URL's `?t=` and then reports for the test. */
export function loop(frame: (t: number) => Promise<void> | void, engine: string): void {
  const t = frozenTime();
  if (t !== null) {
    void (async () => {
      try {
        await frame(t);
        (window as unknown as { __example: unknown }).__example = {
          engine,
          ready: true,
          t,
          segments: SEGMENTS,
          positions: Array.from(deform(t)),
          camera: camera(innerWidth, innerHeight),
          width: innerWidth,
          height: innerHeight,
        };
      } catch (e) {
        (window as unknown as { __example: unknown }).__example = { engine, ready: true, error: String(e) };
      }
    })();
    return;
  }
  const start = performance.now();
  const tick = async () => {
    await frame((performance.now() - start) / 1000);
    requestAnimationFrame(() => void tick());
  };
  void tick();
}
