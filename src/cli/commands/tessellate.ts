import { availableParallelism } from 'node:os';
import { performance } from 'node:perf_hooks';
import { DisplacedEvaluator } from '../../eval/displacement.js';
import { uvSamples } from '../../eval/uv.js';
import type { LimitEvaluator } from '../../eval/limit.js';
import { isCpuEmulatorInfo } from '../../gpu/adapter.js';
import { CpuThreads } from '../../node/cpuThreads.js';
import { type ProgressLine, progressLine } from '../progress.js';
import { bounds } from '../../gpu/camera.js';
import { GpuSurface, type SurfacePlan, planSurface } from '../../gpu/gpuSurface.js';
import { CcError } from '../../mesh/errors.js';
import { hasUVs, parseFaceVarying } from '../../refine/faceVarying.js';
import { tessellateAdaptive } from '../../tess/adaptive.js';
import { adaptiveFactors } from '../../tess/factors.js';
import { type Tessellation, tessellateUniform } from '../../tess/uniform.js';
import { type UVTessellation, uvFactors } from '../../tess/uv.js';
import { type NormalTessellation, normalCage, tessellateNormalsAdaptive, tessellateNormalsUniform } from '../../tess/hardEdges.js';
import { frameCamera, viewProjection } from '../../gpu/camera.js';
import {
  type Command,
  SUBDIVISION_HELP,
  SUBDIVISION_OPTIONS,
  UsageError,
  choice,
  intOption,
  oneInput,
  outputOption,
  overrides,
  parseArgs,
  str,
} from '../args.js';
import { VERSION, cliDevice, loadCage, printWarnings, writeSurface } from '../io.js';
import { meshOutputFormat } from '../../node/files.js';
import {
  DISPLACEMENT_HELP,
  DISPLACEMENT_OPTIONS,
  type DisplacementArgs,
  displacementArgs,
  displacementNote,
  viewArgs,
} from '../surfaceArgs.js';

type View = ReturnType<typeof viewArgs>;

/** On the GPU through the surface façade: uniform at K, or adaptive framed by the K = 2 surface. */
async function onGpu(
  device: GPUDevice,
  sp: SurfacePlan,
  K: number,
  view: View | null,
  displaced: DisplacementArgs | null,
  hardEdges: boolean,
) {
  const surface = new GpuSurface(device, sp, displaced ? { displacement: { map: displaced.map, ...displaced.opts } } : {});
  try {
    if (view) {
      await surface.measureBounds(2);
      const v = surface.view(view.width, view.height, { camera: view.camera, errorPx: view.errorPx });
      const enc = device.createCommandEncoder();
      surface.encodeAdaptive(enc, { ...v.settings, cull: view.cull });
      device.queue.submit([enc.finish()]);
      return {
        ...(await surface.read('raise --error-px', { hardEdges })),
        what: `adaptive, ${view.errorPx} px at ${view.width}×${view.height}`,
      };
    }
    const enc = device.createCommandEncoder();
    const r = surface.encode(enc, { segments: K, hardEdges });
    device.queue.submit([enc.finish()]);
    if (r.segments !== K) console.error(`ccsubdiv: warning: the output for ${K} segments does not fit this device; used ${r.segments}`);
    if (surface.hasUVs && !r.uvs && r.segments > 0)
      throw new CcError('limit', `the UVs for ${r.segments} segments do not fit this device; use fewer --segments`);
    return { ...(await surface.read(undefined, { hardEdges })), what: `${r.segments} segments per ptex face` };
  } finally {
    surface.destroy();
  }
}

/**
 * On the CPU: the fast tessellator (src/cpu/: the GPU's compiled plan, float64, on `threads`
 * worker threads), positions and UVs alike; with a displacement map the reference tessellators
 * over the displaced fast surface (one thread).
 */
async function onCpu(
  sp: SurfacePlan,
  K: number,
  view: View | null,
  displaced: DisplacementArgs | null,
  threads: number,
  progress: ProgressLine,
  hardEdges: boolean,
) {
  const { plan, cage } = sp;
  const base = plan.base;
  const pool = new CpuThreads(plan, cage.positions, { descent: sp.descent, threads });
  const uvPool = sp.uv ? new CpuThreads(sp.uv.plan, sp.uv.uv.cage.positions, { descent: sp.uv.descent, threads }) : null;
  const toUV = (t: Tessellation): UVTessellation => {
    const uvs = new Float64Array((2 * t.positions.length) / 3);
    for (let i = 0; i < uvs.length / 2; i++) {
      uvs[2 * i] = t.positions[3 * i]!;
      uvs[2 * i + 1] = t.positions[3 * i + 1]!;
    }
    return { uvs, uvTriangles: t.triangles };
  };
  try {
    const report = { onProgress: progress.report };
    let surface: Pick<LimitEvaluator, 'evaluate'> = pool.surface;
    if (displaced) {
      // The limit surface moved by the map at the limit UVs; the tessellators and the adaptive factors see the displaced surface.
      surface = new DisplacedEvaluator(surface as LimitEvaluator, uvSamples(uvPool!.surface), displaced.map, displaced.opts);
    }
    let mesh: Tessellation & { threads?: number } = displaced ? tessellateUniform(plan, base, surface, K) : await pool.uniform(K, report);
    let uvs: UVTessellation | null = null;
    let normals: NormalTessellation | null = null;
    let what = `${K} segments per ptex face`;
    if (view) {
      const box = bounds(mesh.positions.length ? mesh.positions : cage.positions);
      const camera = frameCamera(box.min, box.max, view.width, view.height, view.camera);
      const vp = viewProjection(camera, view.width, view.height);
      const settings = {
        viewProjection: vp,
        eye: camera.eye,
        width: view.width,
        height: view.height,
        errorPx: view.errorPx,
        cull: view.cull,
      };
      // The limit surface's factors on the pool's threads; a displaced surface's from samples, on this one.
      const factors = displaced ? adaptiveFactors(plan, base, pool.layout, surface, settings) : await pool.factors(settings);
      mesh = displaced ? tessellateAdaptive(plan, base, surface, factors) : await pool.adaptive(factors, report);
      what = `adaptive, ${view.errorPx} px at ${view.width}×${view.height}`;
      if (uvPool) uvs = toUV(await uvPool.adaptive(uvFactors(base, sp.uv!.plan.base, factors), report));
      // Displaced: each side's normal from the displaced surface seen from its own faces (one thread).
      if (hardEdges)
        normals = displaced ? tessellateNormalsAdaptive(plan, normalCage(base), surface, factors) : pool.splitNormals({ factors });
    } else {
      if (uvPool) uvs = toUV(await uvPool.uniform(K, report));
      if (hardEdges)
        normals = displaced ? tessellateNormalsUniform(plan, normalCage(base), surface, K) : pool.splitNormals({ segments: K });
    }
    return { mesh, uvs, normals, what, threads: mesh.threads ?? 1 };
  } finally {
    progress.done();
    await pool.close();
    await uvPool?.close();
  }
}

export const tessellate: Command = {
  name: 'tessellate',
  synopsis: `  tessellate IN.obj (--segments K | --adaptive [--error-px E] [--camera …] [--size WxH] [--no-cull])
         -o OUT.obj|OUT.gltf|OUT.glb [--backend gpu|cpu] [--threads N] [--uv-interpolation MODE] [--no-uvs]
         [--shared-normals]
                                       the limit surface, K×K per ptex face (K/2 for the
                                       ptex faces of triangles and n-gons), shared vertices,
                                       normals split along hard edges (f v//vn);
                                       on the GPU when one is available, else on every
                                       CPU core (also when the only WebGPU adapter is a
                                       CPU emulator such as SwiftShader);
                                       --adaptive: factors from the camera, E px (0.5) error;
                                       a cage with vt: limit UVs as vt, faces v/vt/vn (MODE:
                                       none|corners-only|corners-plus1|corners-plus2|
                                       boundaries|all or 0..5; default: the file's tag, else
                                       corners-plus1)
         [--displacement MAP.png|MAP.pfm [--displacement-scale S] [--displacement-mid M] [--vector]]
                                       the limit surface displaced by the map at the limit
                                       UVs (on the GPU when available, --adaptive too):
                                       along the normal, or --vector in the tangent frame
                                       (RGB, 2v−1 for PNG); --adaptive: the factors measure
                                       the displaced surface, culling allows for the map`,
  help: `options:
  IN.obj                  the cage (- reads standard input)
  --segments K            K×K triangles' grid per quad ptex face (1 to 1024; even with triangles or n-gons)
  --adaptive              factors from the camera instead (on-screen error)
  --error-px E            adaptive: the target error in pixels (default 0.5)
  --camera eye=x,y,z,target=x,y,z,fov=deg   adaptive: the camera (default: framing the model)
  --size WxH              adaptive: the view size (default 1024x768)
  --no-cull               adaptive: no frustum or back-face culling (the whole surface, closed
                          for a closed cage: the view's level of detail, for export)
  -o, --output OUT        the tessellation: .obj, .gltf (+ .bin beside it) or .glb (one
                          mesh per USD Mesh prim); - writes OBJ to standard output
  --force                 replace OUT.obj if it exists
  --backend gpu|cpu       WebGPU (default where a GPU is available) or the fast CPU tessellator
                          (default without one, or when the only adapter is a CPU emulator)
  --threads N             the CPU tessellator's threads at most (default: every core)
  --uv-interpolation MODE face-varying rule for the UVs; --no-uvs leaves them out
  --shared-normals        one normal per position, also on infinitely sharp creases and corners
                          (default: each side of a hard edge its own one-sided normal, positions
                          shared: OBJ f v//vn with a normal index per corner; with
                          --displacement each side's normal of the displaced surface)
${DISPLACEMENT_HELP}
${SUBDIVISION_HELP}`,
  async run(argv) {
    const args = parseArgs(
      argv,
      [
        'segments',
        'o',
        'output',
        ...SUBDIVISION_OPTIONS,
        'backend',
        'threads',
        'error-px',
        'camera',
        'size',
        'uv-interpolation',
        ...DISPLACEMENT_OPTIONS,
      ],
      ['force', 'adaptive', 'no-uvs', 'vector', 'no-cull', 'shared-normals'],
    );
    const input = oneInput(args, 'tessellate');
    const out = outputOption(args, 'tessellate', 'OUT.obj|OUT.gltf|OUT.glb');
    meshOutputFormat(out); // .obj, .gltf or .glb: an unknown extension fails before the work
    const adaptive = args.options.has('adaptive');
    if (!adaptive)
      for (const k of ['error-px', 'camera', 'size', 'no-cull']) if (args.options.has(k)) throw new UsageError(`--${k} needs --adaptive`);
    if (adaptive && args.options.has('segments')) throw new UsageError('--segments and --adaptive exclude each other');
    const K = adaptive ? 2 : intOption(args, 'segments', 1, 1024);
    const backend = choice(args, 'backend', { gpu: 'gpu', cpu: 'cpu' } as const);
    const { cage, warnings, name, parts } = loadCage(input, args);
    printWarnings(warnings, name);
    const options = { ...cage.options, ...overrides(args) };
    const uvModeName = str(args, 'uv-interpolation');
    const uvMode = uvModeName === undefined ? undefined : parseFaceVarying(uvModeName);
    const displacementFile = str(args, 'displacement');
    if (displacementFile === undefined) displacementArgs(args);
    if (displacementFile !== undefined && !hasUVs(cage))
      throw new CcError('option', `--displacement needs texture coordinates, and ${name} has no vt with per-corner indices`);
    if (!hasUVs(cage) && uvMode !== undefined)
      throw new UsageError(`--uv-interpolation needs a cage with texture coordinates (${name} has none)`);
    const wantUVs = hasUVs(cage) && (!args.options.has('no-uvs') || displacementFile !== undefined);
    const planProgress = progressLine();
    const sp = planSurface(cage, {
      ...options,
      file: name,
      uvs: wantUVs && (uvMode ? { mode: uvMode } : true),
      onProgress: planProgress.report,
    });
    if (K % 2 && sp.nonQuads)
      throw new CcError(
        'option',
        `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K}`,
      );
    const displaced = displacementFile !== undefined ? displacementArgs(args) : null;
    const view = adaptive ? viewArgs(args) : null;
    const threads = args.options.has('threads') ? intOption(args, 'threads', 1, 1024) : availableParallelism();
    if (backend === 'gpu' && args.options.has('threads')) throw new UsageError('--threads is for the CPU tessellator (--backend cpu)');
    // The descent (the CPU tessellator and the GPU both need it): the plan's progress line goes on.
    void sp.descent;
    planProgress.done();
    const progress = progressLine();
    let nd = backend === 'cpu' ? null : await cliDevice(backend === 'gpu');
    let emulator: string | null = null;
    if (nd && backend === undefined && isCpuEmulatorInfo(nd.adapter.info)) {
      // A CPU emulator runs the GPU passes on the CPU, slower than the CPU tessellator (pipeline creation alone takes seconds).
      emulator = nd.adapterName;
      nd.device.destroy();
      nd = null;
    }
    const t0 = performance.now();
    // Split normals where the cage has hard edges (displaced too: each side's normal of the displaced surface).
    const hardEdges = !args.options.has('shared-normals') && normalCage(sp.plan.base).split;
    let result: { mesh: Tessellation; uvs: UVTessellation | null; normals: NormalTessellation | null; what: string; threads?: number };
    if (nd) {
      console.error(`ccsubdiv: tessellating on the GPU: ${nd.adapterName}`);
      try {
        result = await onGpu(nd.device, sp, K, view, displaced, hardEdges);
      } finally {
        nd.device.destroy();
      }
    } else {
      const cpu = await onCpu(sp, K, view, displaced, threads, progress, hardEdges);
      const threadNote = `${cpu.threads} thread${cpu.threads === 1 ? '' : 's'}`;
      if (emulator)
        console.error(
          `ccsubdiv: the only WebGPU adapter is a CPU emulator (${emulator}): tessellating on the CPU (${threadNote}; --backend gpu to use it)`,
        );
      else if (backend === undefined) console.error(`ccsubdiv: no WebGPU adapter: tessellating on the CPU (${threadNote})`);
      result = cpu;
    }
    const { mesh } = result;
    const uvOut = args.options.has('no-uvs') ? null : result.uvs;
    if (uvOut && uvOut.uvTriangles.length !== mesh.triangles.length) {
      throw new Error(`UV tessellation has ${uvOut.uvTriangles.length / 3} triangles, the surface ${mesh.triangles.length / 3}`);
    }
    const ms = performance.now() - t0;
    const what = result.what + (displaced ? displacementNote(displaced) : '');
    // The one output function: OBJ, glTF or GLB by the extension (cli/io.ts writeSurface).
    const written = await writeSurface(
      out,
      {
        cage,
        parts,
        mesh,
        uv: uvOut,
        normals: result.normals,
        header: `ccsubdiv ${VERSION}: limit surface of ${name}, ${what}`,
        // float32 from the GPU: the 9 digits that read back to the same float32.
        ...(nd ? { precision: 9 } : {}),
        generator: `ccsubdiv ${VERSION}`,
      },
      { force: args.options.has('force'), protect: [input] },
    );
    if (written.stdout) return;
    if (written.repairedNormals)
      console.error(
        `ccsubdiv: warning: ${written.repairedNormals} vertices at degenerate limit points had no normal: their triangles' average normal was written`,
      );
    const uvNote = uvOut ? `, ${uvOut.uvs.length / 2} UVs (${sp.uv!.uv.mode})` : '';
    const normalNote = result.normals ? `, ${result.normals.normals.length / 3} normals (split along hard edges)` : '';
    const meshNote =
      meshOutputFormat(out) === 'obj' ? '' : `, ${parts.length} mesh${parts.length === 1 ? '' : 'es'}, ${written.vertices} glTF vertices`;
    console.log(
      `${written.files.join(' + ')}: ${mesh.positions.length / 3} vertices, ${mesh.triangles.length / 3} triangles${uvNote}${normalNote}${meshNote} (${ms.toFixed(1)} ms${result.threads ? `, ${result.threads} CPU thread${result.threads === 1 ? '' : 's'}` : ''})`,
    );
  },
};
