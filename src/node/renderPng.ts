/**
 * One PNG from GPU surface buffers (Node only): what `ccsubdiv render` needs, in one call.
 * Frames the model from its bounds unless the camera says otherwise (docs/architecture.md's convention,
 * the same as src/node/raster.ts).
 */
import { type Camera, type Vec3, frameCamera } from '../gpu/camera.js';
import { type ColorMode, type SurfaceBuffers, SurfaceRenderer } from '../gpu/render.js';
import { CcError } from '../mesh/errors.js';
import { encodePng } from './raster.js';

export interface RenderPngOptions {
  width: number;
  height: number;
  /** Any of eye, target, fovDeg (e.g. from parseCamera); the rest is framed from `bounds`. */
  camera?: Partial<Camera>;
  wireframe?: boolean;
  colorMode?: ColorMode;
  /** The 'texture' mode's image (decodePng's output). */
  texture?: { width: number; height: number; rgba: Uint8Array };
}

/** Buffers to draw plus the model's bounding box (an UploadedSurface from src/gpu/surface.ts is one). */
export type BoundedSurfaceBuffers = SurfaceBuffers & { bounds: { min: Vec3; max: Vec3 } };

/** Renders once into a fresh SurfaceRenderer and returns the PNG file's bytes. */
export async function renderToPng(device: GPUDevice, mesh: BoundedSurfaceBuffers, o: RenderPngOptions): Promise<Uint8Array> {
  const rgb = await renderToRgb(device, mesh, o);
  return encodePng(rgb, o.width, o.height);
}

/** As renderToPng, the raw image: RGB, 3 bytes per pixel, row 0 at the top. */
export async function renderToRgb(device: GPUDevice, mesh: BoundedSurfaceBuffers, o: RenderPngOptions): Promise<Uint8Array> {
  const renderer = new SurfaceRenderer(device, { width: o.width, height: o.height });
  try {
    if (o.texture) renderer.setTexture(o.texture.rgba, o.texture.width, o.texture.height);
    const camera = frameCamera(mesh.bounds.min, mesh.bounds.max, o.width, o.height, o.camera);
    renderer.render(mesh, { camera }, { wireframe: o.wireframe ?? false, colorMode: o.colorMode ?? 'shaded' });
    return await renderer.readPixels();
  } finally {
    renderer.destroy();
  }
}

/** `--size WxH` (also `W×H`): whole pixels, 1 to 16384 a side. */
export function parseSize(spec: string): { width: number; height: number } {
  const m = /^\s*(\d+)\s*[x×X]\s*(\d+)\s*$/.exec(spec);
  const width = m ? Number(m[1]) : NaN;
  const height = m ? Number(m[2]) : NaN;
  if (!(width >= 1 && height >= 1 && width <= 16384 && height <= 16384)) {
    throw new CcError('option', `--size: expected WIDTHxHEIGHT in pixels (1 to 16384 each, e.g. 800x600), got '${spec}'`);
  }
  return { width, height };
}
