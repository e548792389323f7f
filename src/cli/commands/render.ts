import { performance } from 'node:perf_hooks';
import type { Camera } from '../../gpu/camera.js';
import { GpuSurface, planSurface } from '../../gpu/gpuSurface.js';
import { parseCamera } from '../../gpu/camera.js';
import { CcError } from '../../mesh/errors.js';
import { readBinaryFile } from '../../node/files.js';
import { decodePng } from '../../node/pngDecode.js';
import { parseSize, renderToPng } from '../../node/renderPng.js';
import { hasUVs, parseFaceVarying } from '../../refine/faceVarying.js';
import {
  type Command,
  SUBDIVISION_HELP,
  SUBDIVISION_OPTIONS,
  UsageError,
  choice,
  intOption,
  oneInput,
  overrides,
  parseArgs,
  str,
} from '../args.js';
import { cliDevice, loadCage, printWarnings, writeOutput } from '../io.js';
import { DISPLACEMENT_HELP, DISPLACEMENT_OPTIONS, displacementArgs, displacementNote, viewArgs } from '../surfaceArgs.js';

export const render: Command = {
  name: 'render',
  synopsis: `  render IN.obj -o OUT.png [--size WxH] [--segments K | --adaptive [--error-px E] [--no-cull]]
         [--wireframe] [--color shaded|regions|factors|normals|uv|texture]
         [--texture IMAGE.png] [--uv-interpolation MODE]
         [--displacement MAP.png|MAP.pfm [--displacement-scale S] [--displacement-mid M] [--vector]]
         [--camera eye=x,y,z,target=x,y,z,fov=deg] [--shared-normals] [--force]
                                       a picture of the limit surface (WebGPU); without a
                                       camera it frames the model; uv: a checkerboard in
                                       the cage's limit UVs, texture: IMAGE.png (8/16-bit
                                       grey/RGB/RGBA) mapped by them; --displacement: the
                                       displaced surface and its normals (--segments K or
                                       --adaptive: factors measured on the displaced surface)`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  -o, --output OUT.png    the picture (- writes the PNG to standard output)
  --force                 replace OUT.png if it exists
  --size WxH              picture size (default 1024x768)
  --segments K            K per quad ptex face (default 8; even with triangles or n-gons)
  --adaptive              factors from the camera instead; --error-px E: target error (0.5)
  --no-cull               adaptive: no frustum or back-face culling (the whole surface)
  --wireframe             draw the triangles' edges
  --color MODE            shaded (default), regions, factors, normals, uv, texture
  --texture IMAGE.png     the picture for --color texture (8/16-bit grey/RGB/RGBA)
  --uv-interpolation MODE face-varying rule of the UVs (uv and texture colours)
  --camera eye=x,y,z,target=x,y,z,fov=deg   the camera (default: framing the model)
  --shared-normals        one normal per position: hard edges (infinitely sharp creases, corners)
                          shaded soft (default: split normals)
${DISPLACEMENT_HELP}
${SUBDIVISION_HELP}`,
  async run(argv) {
    const args = parseArgs(
      argv,
      [
        'segments',
        'o',
        'output',
        'size',
        'color',
        'camera',
        ...SUBDIVISION_OPTIONS,
        'error-px',
        'texture',
        'uv-interpolation',
        ...DISPLACEMENT_OPTIONS,
      ],
      ['force', 'wireframe', 'adaptive', 'vector', 'no-cull', 'shared-normals'],
    );
    const input = oneInput(args, 'render');
    const out = str(args, 'o') ?? str(args, 'output');
    if (out === undefined) throw new UsageError('render needs an output file: -o OUT.png (or -o - for standard output)');
    if (out !== '-' && !out.toLowerCase().endsWith('.png'))
      throw new UsageError(`render writes PNG: the output file must end in .png, got '${out}'`);
    const K = intOption(args, 'segments', 1, 1024, 8);
    const textureFile = str(args, 'texture');
    const colorMode =
      choice(args, 'color', {
        shaded: 'shaded',
        regions: 'regions',
        factors: 'factors',
        normals: 'normals',
        uv: 'uv',
        texture: 'texture',
      } as const) ?? (textureFile !== undefined ? 'texture' : 'shaded');
    if (textureFile !== undefined && colorMode !== 'texture')
      throw new UsageError(`--texture draws the texture: it goes with --color texture (or no --color), not --color ${colorMode}`);
    const { width, height } = parseSize(str(args, 'size') ?? '1024x768');
    const camera: Partial<Camera> = str(args, 'camera') !== undefined ? parseCamera(str(args, 'camera')!) : {};
    const { cage, warnings, name } = loadCage(input, args);
    printWarnings(warnings, name);
    const options = { ...cage.options, ...overrides(args) };
    const displacementFile = str(args, 'displacement');
    if (displacementFile !== undefined && !hasUVs(cage))
      throw new CcError('option', `--displacement needs texture coordinates, and ${name} has no vt with per-corner indices`);
    const displaced = displacementArgs(args);
    const colorUVs = colorMode === 'uv' || colorMode === 'texture';
    const needUVs = colorUVs || displaced !== null;
    if (needUVs && !hasUVs(cage))
      throw new CcError('option', `--color ${colorMode} needs texture coordinates, and ${name} has no vt with per-corner indices`);
    if (!needUVs && args.options.has('uv-interpolation'))
      throw new UsageError('--uv-interpolation needs --color uv or texture (or --texture)');
    const uvModeName = str(args, 'uv-interpolation');
    const sp = planSurface(cage, {
      ...options,
      file: name,
      uvs: needUVs && (uvModeName !== undefined ? { mode: parseFaceVarying(uvModeName) } : true),
    });
    const texture = textureFile !== undefined ? decodePng(readBinaryFile(textureFile), textureFile) : undefined;
    const adaptive = args.options.has('adaptive');
    if (adaptive && args.options.has('segments')) throw new UsageError('--segments and --adaptive exclude each other');
    if (!adaptive && args.options.has('error-px')) throw new UsageError('--error-px needs --adaptive');
    if (!adaptive && args.options.has('no-cull')) throw new UsageError('--no-cull needs --adaptive');
    const errorPx = adaptive ? viewArgs(args).errorPx : 0;
    const cull = adaptive ? viewArgs(args).cull : true;
    const segments = sp.nonQuads && K % 2 ? K + 1 : K;
    const nd = (await cliDevice(true))!;
    try {
      const t0 = performance.now();
      const surface = new GpuSurface(nd.device, sp, displaced ? { displacement: { map: displaced.map, ...displaced.opts } } : {});
      try {
        // Framed by the surface itself: the K it draws (fixed), or K = 2 (adaptive); displaced where there is a map.
        // The triangles' codes only for what reads them: the wireframe's hidden diagonals, the 'regions' and 'factors' colours.
        const triangleInfo = args.options.has('wireframe') || colorMode === 'regions' || colorMode === 'factors';
        const box = await surface.measureBounds(adaptive ? 2 : segments, { uvs: !adaptive && needUVs, triangleInfo });
        const fixed = surface.encoded!;
        if (!adaptive && fixed.segments !== segments)
          console.error(`ccsubdiv: warning: the output for ${segments} segments does not fit this device; used ${fixed.segments}`);
        let triangles = fixed.triangles;
        let what = `${segments} segments`;
        if (adaptive) {
          const view = surface.view(width, height, { camera, errorPx });
          const enc = nd.device.createCommandEncoder();
          // With a map: GpuDisplacement's adaptive pass (factors and culling on the displaced surface, its output displaced).
          surface.encodeAdaptive(enc, { ...view.settings, cull, triangleInfo });
          nd.device.queue.submit([enc.finish()]);
          await surface.ready();
          const stats = await surface.readStats();
          triangles = stats.overflow ? 0 : stats.triangles;
          if (stats.overflow)
            console.error(
              `ccsubdiv: warning: the adaptive tessellation (${stats.triangles} triangles) does not fit the triangle budget${displaced ? " or the displacement's vertex capacity" : ''}: nothing drawn; raise --error-px`,
            );
          what = `adaptive, ${errorPx} px`;
        } else if (needUVs && !fixed.uvs) {
          throw new CcError('limit', `the UVs for ${segments} segments do not fit this device; use fewer --segments`);
        }
        if (displaced) what += displacementNote(displaced);
        // Hard edges (displaced too): the hard-edged output, whose vertices (one per position and
        // normal side, the same 24-byte layout) and indices are drawn — uniform: the K encoded
        // again with it; adaptive: the CPU's split normals for the GPU's factors, welded on the GPU.
        const hardEdges = !args.options.has('shared-normals') && surface.normalCage.split && triangles > 0;
        if (hardEdges && !adaptive) {
          const enc = nd.device.createCommandEncoder();
          surface.encode(enc, { segments: fixed.segments, uvs: needUVs, hardEdges: true, triangleInfo });
          nd.device.queue.submit([enc.finish()]);
          await surface.ready();
        }
        // UVs: the UV cage's pass at the same K (fixed), or the CPU's UVs for the GPU's factors (adaptive).
        let buffers = colorUVs ? await surface.renderBuffers() : surface.buffers;
        const split = !hardEdges ? null : adaptive ? await surface.weldAdaptiveNormals() : surface.hardEdgeBuffers;
        if (split) {
          buffers = { ...buffers, vertices: split.vertices, indices: split.indices };
          what += ', normals split along hard edges';
        }
        const png = await renderToPng(
          nd.device,
          { ...buffers, bounds: box },
          { width, height, camera, wireframe: args.options.has('wireframe'), colorMode, ...(texture ? { texture } : {}) },
        );
        if (writeOutput(out, png, { force: args.options.has('force'), protect: [input] })) return;
        console.log(
          `${out}: ${width}×${height}, ${triangles} triangles (${what}, ${(performance.now() - t0).toFixed(0)} ms on ${nd.adapterName})`,
        );
      } finally {
        surface.destroy();
      }
    } finally {
      nd.device.destroy();
    }
  },
};
