#!/usr/bin/env node
/**
 * The `ccsubdiv` command. Every failure is one line on stderr and a non-zero exit:
 * 1 for bad input (the message names file, line, face or vertex), 2 for bad usage,
 * 70 for an internal error (a bug: please report it). Never a stack trace.
 */
import { performance } from 'node:perf_hooks';
import { type Cage, type SubdivisionOptions, makeCage } from '../mesh/cage.js';
import { BUILTIN_CAGES } from '../mesh/builtin.js';
import { CcError } from '../mesh/errors.js';
import { writeObj } from '../mesh/obj.js';
import { readBinaryFile, readObjFile, readTextFile, writeTextFile } from '../node/files.js';
import { decodePng } from '../node/pngDecode.js';
import { uploadUVs } from '../gpu/surface.js';
import { refineUniform } from '../refine/uniform.js';
import { refinedCage } from '../refine/output.js';
import { buildTopology } from '../topology/build.js';
import { topologyStats } from '../topology/stats.js';
import { FaceKind, type Plan, buildPlan, planStats } from '../plan/plan.js';
import { LimitEvaluator } from '../eval/limit.js';
import { type Tessellation, tessLayout, tessellateUniform } from '../tess/uniform.js';
import { GpuSubdivision } from '../gpu/subdivision.js';
import { type Camera, type Vec3, bounds, frameCamera, parseCamera, viewProjection } from '../gpu/camera.js';
import { ADAPTIVE_DEFAULTS, adaptiveFactors } from '../tess/factors.js';
import { type AdaptiveFactors, tessellateAdaptive } from '../tess/adaptive.js';
import { type UVTessellation, tessellateUVAdaptive, tessellateUVUniform } from '../tess/uv.js';
import { type UVPlan, buildUVPlan } from '../eval/uv.js';
import { DisplacedEvaluator, type DisplacementMap, type DisplacementOptions } from '../eval/displacement.js';
import { GpuDisplacement } from '../gpu/displacement.js';
import { loadDisplacementMap } from '../node/displacementMap.js';
import { buildUVCage, hasUVs, parseFaceVarying, refineUV } from '../refine/faceVarying.js';
import { type NodeDevice, requestNodeDevice } from '../node/gpu.js';
import { parseSize, renderToPng } from '../node/renderPng.js';
import { type BenchMode, type BenchModel, benchMarkdown, runBench } from '../node/bench.js';
import { spawnSync } from 'node:child_process';
import { basename } from 'node:path';

import { mkdirSync, readFileSync } from 'node:fs';
import { PLAN_USAGE, cmdPlan } from './commands/plan.js';
import { join } from 'node:path';

/** The package's version (package.json, two levels up from src/cli and from dist/cli alike). */
const VERSION = (JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as { version: string }).version;

class UsageError extends Error {}

const USAGE = `usage: ccsubdiv <command> [options]

commands:
  refine IN.obj --level N -o OUT.obj   uniform Catmull-Clark refinement (OpenSubdiv-exact)
         [--boundary none|edge|edge-and-corner] [--creasing uniform|chaikin]
         [--triangles catmark|smooth] [--force]
         [--uv-interpolation MODE] [--no-uvs]
                                       a cage with vt: the refined UVs as vt, faces v/vt
  (refine, info, limit and tessellate take --boundary, --creasing, --triangles)
  info IN.obj [--json]                 what the cage is made of (and its patch plan)
  limit IN.obj (--grid N | --samples FILE) -o OUT.txt
                                       limit positions and normals, one line per sample:
                                       ptexFace u v x y z nx ny nz
  tessellate IN.obj (--segments K | --adaptive [--error-px E] [--camera …] [--size WxH])
         -o OUT.obj [--backend gpu|cpu] [--uv-interpolation MODE] [--no-uvs]
                                       the limit surface, K×K per ptex face (K/2 for the
                                       ptex faces of triangles and n-gons), shared vertices;
                                       on the GPU when WebGPU is available (the default);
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
                                       the displaced surface, culling allows for the map
  render IN.obj -o OUT.png [--size WxH] [--segments K | --adaptive [--error-px E]]
         [--wireframe] [--color shaded|regions|factors|normals|uv|texture]
         [--texture IMAGE.png] [--uv-interpolation MODE]
         [--displacement MAP.png|MAP.pfm [--displacement-scale S] [--displacement-mid M] [--vector]]
         [--camera eye=x,y,z,target=x,y,z,fov=deg] [--force]
                                       a picture of the limit surface (WebGPU); without a
                                       camera it frames the model; uv: a checkerboard in
                                       the cage's limit UVs, texture: IMAGE.png (8/16-bit
                                       grey/RGB/RGBA) mapped by them; --displacement: the
                                       displaced surface and its normals (--segments K or
                                       --adaptive: factors measured on the displaced surface)
  bench [IN.obj ...] [--mesh NAME,...] [--models DIR] [--frames N] [--warmup N]
         [--tris N | --segments K] [--mode fixed|adaptive|both] [--animated yes|no|both]
         [--error-px E] [--size WxH] [--no-limit] [--no-peers] [--osd PATH] [--wall] [--json]
                                       the performance table: GPU pass times (timestamp
                                       queries; --wall: the wall clock), the same-device
                                       write limit, CPU peers
${PLAN_USAGE}
  demo [--out DIR] [--level N]         refine the built-in cages, tessellate their limit surfaces, report
  help                                 this text
  version                              the version

Options given on the command line override the cage's own tags.`;

interface Args {
  positional: string[];
  options: Map<string, string | true>;
}

/** `--key value`, `--key=value`, `-o value`, bare `--flag`s listed in `flags`. */
function parseArgs(argv: string[], valued: string[], flags: string[]): Args {
  const positional: string[] = [];
  const options = new Map<string, string | true>();
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i]!;
    if (a === '--') {
      positional.push(...argv.slice(i + 1));
      break;
    }
    if (a.startsWith('-') && a !== '-') {
      let key = a.replace(/^--?/, '');
      let value: string | undefined;
      const eq = key.indexOf('=');
      if (eq >= 0) {
        value = key.slice(eq + 1);
        key = key.slice(0, eq);
      }
      if (flags.includes(key)) {
        if (value !== undefined) throw new UsageError(`--${key} takes no value`);
        options.set(key, true);
      } else if (valued.includes(key)) {
        if (value === undefined) {
          value = argv[++i];
          if (value === undefined) throw new UsageError(`${a} needs a value`);
        }
        options.set(key, value);
      } else {
        throw new UsageError(`unknown option ${a}`);
      }
    } else {
      positional.push(a);
    }
  }
  return { positional, options };
}

function str(args: Args, key: string): string | undefined {
  const v = args.options.get(key);
  return typeof v === 'string' ? v : undefined;
}

function intOption(args: Args, key: string, min: number, max: number, fallback?: number): number {
  const v = str(args, key);
  if (v === undefined) {
    if (fallback === undefined) throw new UsageError(`--${key} is required`);
    return fallback;
  }
  if (!/^\d+$/.test(v) || +v < min || +v > max) throw new UsageError(`--${key} must be an integer from ${min} to ${max}, got '${v}'`);
  return +v;
}

function choice<T extends string>(args: Args, key: string, map: Record<string, T>): T | undefined {
  const v = str(args, key);
  if (v === undefined) return undefined;
  const r = map[v];
  if (r === undefined) throw new UsageError(`--${key} must be one of ${Object.keys(map).join(', ')}, got '${v}'`);
  return r;
}

function overrides(args: Args): Partial<SubdivisionOptions> {
  const o: Partial<SubdivisionOptions> = {};
  const b = choice(args, 'boundary', { none: 'none', edge: 'edge-only', 'edge-only': 'edge-only', 'edge-and-corner': 'edge-and-corner' } as const);
  const c = choice(args, 'creasing', { uniform: 'uniform', normal: 'uniform', chaikin: 'chaikin' } as const);
  const t = choice(args, 'triangles', { catmark: 'catmark', smooth: 'smooth' } as const);
  if (b) o.boundary = b;
  if (c) o.creasing = c;
  if (t) o.triangles = t;
  return o;
}

function oneInput(args: Args, command: string): string {
  if (args.positional.length !== 1) throw new UsageError(`${command} takes exactly one input file`);
  return args.positional[0]!;
}

function printWarnings(warnings: { line?: number; message: string }[], file: string): void {
  for (const w of warnings) console.error(`ccsubdiv: warning: ${file}${w.line !== undefined ? `:${w.line}` : ''}: ${w.message}`);
}

function cmdRefine(argv: string[]): void {
  const args = parseArgs(argv, ['level', 'o', 'output', 'boundary', 'creasing', 'triangles', 'uv-interpolation'], ['force', 'no-uvs']);
  const input = oneInput(args, 'refine');
  const level = intOption(args, 'level', 0, 8);
  const out = str(args, 'o') ?? str(args, 'output');
  if (out === undefined) throw new UsageError('refine needs an output file: -o OUT.obj (or -o - for standard output)');
  const { cage, warnings } = readObjFile(input);
  printWarnings(warnings, input);
  const t0 = performance.now();
  const r = refineUniform(cage, level, { ...overrides(args), file: input });
  const ms = performance.now() - t0;
  printWarnings(r.warnings.map((message) => ({ message })), input);
  const uvName = str(args, 'uv-interpolation');
  const withUVs = hasUVs(cage) && !args.options.has('no-uvs');
  if (!hasUVs(cage) && uvName !== undefined) throw new UsageError(`--uv-interpolation needs a cage with texture coordinates (${input} has none)`);
  const uvR = withUVs ? refineUV(buildUVCage({ ...cage, options: r.options }, { ...(uvName !== undefined ? { mode: parseFaceVarying(uvName) } : {}), file: input }), level) : undefined;
  const refined = refinedCage(r, level, uvR);
  const text = writeObj(refined, {
    header: `ccsubdiv ${VERSION}: ${input} refined to level ${level} (boundary ${r.options.boundary}, creasing ${r.options.creasing}, triangles ${r.options.triangles})`,
  });
  if (out === '-') process.stdout.write(text);
  else writeTextFile(out, text, { force: args.options.has('force'), protect: [input] });
  const nF = refined.faceOffsets.length - 1;
  const uvNote = refined.uvs ? `, ${refined.uvs.length / 2} UVs` : '';
  if (out !== '-') console.log(`${out}: ${refined.positions.length / 3} vertices, ${nF} faces${uvNote} (level ${level}, ${ms.toFixed(1)} ms)`);
}

function cmdInfo(argv: string[]): void {
  const args = parseArgs(argv, ['boundary', 'creasing', 'triangles'], ['json']);
  const input = oneInput(args, 'info');
  const { cage, warnings } = readObjFile(input);
  const options = { ...cage.options, ...overrides(args) };
  const topo = buildTopology({ ...cage, options }, { file: input });
  const s = topologyStats(topo.level, cage);
  const t0 = performance.now();
  const plan = planStats(buildPlan(cage, { ...options, file: input }));
  const planMs = performance.now() - t0;
  const allWarnings = [...warnings.map((w) => `${input}:${w.line}: ${w.message}`), ...topo.warnings.map((w) => `${input}: ${w}`)];
  if (args.options.has('json')) {
    console.log(JSON.stringify({ file: input, options, ...s, plan: { ...plan, buildMs: planMs }, warnings: allWarnings }));
    return;
  }
  const hist = (h: Record<string, number>) =>
    Object.keys(h).length
      ? Object.entries(h)
          .sort((a, b) => +a[0] - +b[0])
          .map(([k, v]) => `${k}:${v}`)
          .join(' ')
      : 'none';
  const lines = [
    `file                 ${input}`,
    `vertices             ${s.vertices}${s.unusedVertices ? ` (${s.unusedVertices} unused)` : ''}`,
    `faces                ${s.faces} (by size ${hist(s.facesBySize)})`,
    `edges                ${s.edges}`,
    `boundary edges       ${s.boundaryEdges} in ${s.boundaryLoops} loop${s.boundaryLoops === 1 ? '' : 's'}`,
    `extraordinary verts  ${s.extraordinaryVertices} (by valence ${hist(s.extraordinaryByValence)})`,
    `max valence          ${s.maxValence}`,
    `creases              ${s.semiSharpEdges} semisharp, ${s.infinitelySharpCreaseEdges} infinitely sharp edges`,
    `corners              ${s.corners}`,
    `holes                ${s.holes}`,
    `non-manifold         ${s.nonManifoldEdges} edges, ${s.nonManifoldVertices} vertices (handled as OpenSubdiv does: made sharp)`,
    `components           ${s.components}`,
    `closed manifold      ${s.closedManifold ? 'yes' : 'no'}`,
    `options              boundary ${options.boundary}, creasing ${options.creasing}, triangles ${options.triangles}`,
    `plan                 ${plan.bytes} bytes, built in ${planMs.toFixed(1)} ms`,
    `  faces              ${hist(plan.faces)}`,
    `  ptex faces         ${plan.ptexFaces}`,
    `  regions            ${plan.regions.patch} patches, ${plan.regions.ring} ring sections, ${plan.regions.local} local, ${plan.regions.none} without surface`,
    `  rings              ${plan.rings} irregular rings, ${plan.localMeshes} local meshes`,
    `  points             ${plan.points} (${plan.stencilEntries} stencil entries)`,
  ];
  console.log(lines.join('\n'));
  for (const w of allWarnings) console.error(`ccsubdiv: warning: ${w}`);
}

function loadPlan(input: string, args: Args) {
  const { cage, warnings } = readObjFile(input);
  printWarnings(warnings, input);
  const options = { ...cage.options, ...overrides(args) };
  const plan = buildPlan(cage, { ...options, file: input });
  return { cage: { ...cage, options }, plan, evaluator: new LimitEvaluator(plan, cage.positions) };
}

function num(x: number): string {
  return Number.isNaN(x) ? 'nan' : String(x);
}

function cmdLimit(argv: string[]): void {
  const args = parseArgs(argv, ['grid', 'samples', 'o', 'output', 'boundary', 'creasing', 'triangles'], ['force']);
  const input = oneInput(args, 'limit');
  const out = str(args, 'o') ?? str(args, 'output');
  if (out === undefined) throw new UsageError('limit needs an output file: -o OUT.txt (or -o - for standard output)');
  const samplesFile = str(args, 'samples');
  if ((samplesFile === undefined) === (str(args, 'grid') === undefined)) throw new UsageError('limit needs exactly one of --grid N and --samples FILE');
  const grid = samplesFile === undefined ? intOption(args, 'grid', 2, 1025) : 0;
  const { evaluator } = loadPlan(input, args);
  const lines: string[] = [];
  const o = new Float64Array(12);
  const emit = (p: number, u: number, v: number) => {
    const ok = evaluator.evaluate(p, u, v, o);
    const vals = ok ? [o[0]!, o[1]!, o[2]!, o[9]!, o[10]!, o[11]!] : [NaN, NaN, NaN, NaN, NaN, NaN];
    lines.push(`${p} ${num(u)} ${num(v)} ${vals.map(num).join(' ')}`);
  };
  if (samplesFile !== undefined) {
    const text = readTextFile(samplesFile);
    text.split(/\r?\n/).forEach((line, i) => {
      const t = line.trim();
      if (!t || t.startsWith('#')) return;
      const parts = t.split(/\s+/);
      const p = Number(parts[0]);
      const u = Number(parts[1]);
      const v = Number(parts[2]);
      if (parts.length !== 3 || !Number.isInteger(p) || p < 0 || p >= evaluator.numPtexFaces || !(u >= 0 && u <= 1) || !(v >= 0 && v <= 1)) {
        throw new CcError('parse', `expected 'ptexFace u v' with 0 <= ptexFace < ${evaluator.numPtexFaces} and u, v in [0, 1], got '${t}'`, { file: samplesFile, line: i + 1 });
      }
      emit(p, u, v);
    });
  } else {
    for (let p = 0; p < evaluator.numPtexFaces; p++) {
      for (let j = 0; j < grid; j++) for (let i = 0; i < grid; i++) emit(p, i / (grid - 1), j / (grid - 1));
    }
  }
  const text = lines.join('\n') + (lines.length ? '\n' : '');
  if (out === '-') process.stdout.write(text);
  else {
    writeTextFile(out, text, { force: args.options.has('force'), protect: [input, ...(samplesFile ? [samplesFile] : [])] });
    console.log(`${out}: ${lines.length} samples`);
  }
}

/** --displacement MAP [--displacement-scale S] [--displacement-mid M] [--vector]: the map and options, or null without --displacement. */
function displacementArgs(args: Args): { file: string; map: DisplacementMap; opts: DisplacementOptions & { scale: number; vector: boolean } } | null {
  const file = str(args, 'displacement');
  if (file === undefined) {
    for (const k of ['displacement-scale', 'displacement-mid', 'vector']) if (args.options.has(k)) throw new UsageError(`--${k} needs --displacement MAP`);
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
  if (vector && args.options.has('displacement-mid')) throw new UsageError('--displacement-mid is for scalar maps (vector PNG maps are 2v − 1 already)');
  return { file, map: loadDisplacementMap(file, vector), opts: { scale, vector, ...(mid !== 0 ? { mid } : {}) } };
}

/** A WebGPU device for the CLI, or null when there is none and the caller may fall back. */
async function cliDevice(required: boolean): Promise<NodeDevice | null> {
  try {
    return await requestNodeDevice();
  } catch (e) {
    if (required || !(e instanceof CcError)) throw e;
    return null;
  }
}

/** Uniform tessellation on the GPU: the passes, then the output read back. */
async function gpuTessellation(device: GPUDevice, cage: Cage, plan: Plan, K: number): Promise<{ gpu: GpuSubdivision; mesh: Tessellation; segments: number }> {
  const gpu = new GpuSubdivision(device, plan, buildTopology(cage).level);
  gpu.setCage(cage.positions);
  const enc = device.createCommandEncoder();
  const r = gpu.encode(enc, { segments: K });
  device.queue.submit([enc.finish()]);
  if (r.segments !== K) console.error(`ccsubdiv: warning: the output for ${K} segments does not fit this device; used ${r.segments}`);
  return { gpu, mesh: await gpu.readTessellation(), segments: r.segments };
}

/**
 * Uniform tessellation displaced on the GPU: the positions' and the UV cage's GpuSubdivision
 * (the UV one's output is the UV index stream), then GpuDisplacement, then the output read back.
 */
async function gpuDisplacedTessellation(device: GPUDevice, cage: Cage, plan: Plan, uvp: UVPlan, K: number, map: DisplacementMap, opts: DisplacementOptions) {
  const gpu = new GpuSubdivision(device, plan, buildTopology(cage).level);
  const uvGpu = new GpuSubdivision(device, uvp.plan, buildTopology(uvp.uv.cage).level);
  const disp = new GpuDisplacement(device, gpu, uvGpu, map, opts);
  gpu.setCage(cage.positions);
  uvGpu.setCage(uvp.uv.cage.positions);
  const enc = device.createCommandEncoder();
  const r = gpu.encode(enc, { segments: K });
  const ru = uvGpu.encode(enc, { segments: r.segments || K });
  disp.encode(enc);
  device.queue.submit([enc.finish()]);
  await disp.ready(); // a scratch buffer the device refused is a gpu error here, not garbage
  if (r.segments !== K) console.error(`ccsubdiv: warning: the output for ${K} segments does not fit this device; used ${r.segments}`);
  if (ru.segments !== r.segments) throw new CcError('limit', `the UVs for ${r.segments} segments do not fit this device; use fewer --segments`);
  const destroy = () => {
    disp.destroy();
    uvGpu.destroy();
    gpu.destroy();
  };
  return { gpu, uvGpu, disp, mesh: await gpu.readTessellation(), uvMesh: await uvGpu.readTessellation(), segments: r.segments, destroy };
}

/** --adaptive's view: --size WxH (default 1024x768), --camera (framed from the limit surface's bounds), --error-px. */
function adaptiveView(args: Args, box: { min: Vec3; max: Vec3 }) {
  const { width, height } = parseSize(str(args, 'size') ?? '1024x768');
  const partial: Partial<Camera> = str(args, 'camera') !== undefined ? parseCamera(str(args, 'camera')!) : {};
  const camera = frameCamera(box.min, box.max, width, height, partial);
  const e = str(args, 'error-px');
  const errorPx = e === undefined ? ADAPTIVE_DEFAULTS.errorPx : Number(e);
  if (!(errorPx > 0 && errorPx <= 1000)) throw new UsageError(`--error-px must be a number of pixels in (0, 1000], got '${e}'`);
  const vp = viewProjection(camera, width, height);
  return { width, height, camera, errorPx, viewProjection: vp, settings: { viewProjection: vp, eye: camera.eye, width, height, errorPx } };
}

/**
 * One adaptive pass on the GPU — GpuDisplacement's when there is a map (factors and culling on
 * the displaced surface, its output displaced) — read back; output past the buffers is a
 * `limit` error.
 */
async function gpuAdaptive(device: GPUDevice, gpu: GpuSubdivision, disp: GpuDisplacement | null, view: ReturnType<typeof adaptiveView>): Promise<Tessellation> {
  const enc = device.createCommandEncoder();
  if (disp) disp.encodeAdaptive(enc, view.settings);
  else gpu.encodeAdaptive(enc, view.settings);
  device.queue.submit([enc.finish()]);
  await disp?.ready();
  const stats = await gpu.readStats();
  if (stats.overflow) throw new CcError('limit', `the adaptive tessellation (${stats.triangles} triangles, ${stats.vertices} vertices) does not fit the triangle budget${disp ? " or the displacement's vertex capacity" : ''}; raise --error-px`);
  return gpu.readTessellation();
}

/** The UVs of a UV-cage tessellation (its positions' x, y) for writeObj's `vt`. */
function uvChannel(uvMesh: Tessellation): { uvs: Float64Array; uvTriangles: Uint32Array } {
  return { uvs: Float64Array.from({ length: (uvMesh.positions.length / 3) * 2 }, (_, i) => uvMesh.positions[3 * (i >> 1) + (i & 1)]!), uvTriangles: uvMesh.triangles };
}

async function cmdTessellate(argv: string[]): Promise<void> {
  const args = parseArgs(argv, ['segments', 'o', 'output', 'boundary', 'creasing', 'triangles', 'backend', 'error-px', 'camera', 'size', 'uv-interpolation', 'displacement', 'displacement-scale', 'displacement-mid'], ['force', 'adaptive', 'no-uvs', 'vector']);
  const input = oneInput(args, 'tessellate');
  const out = str(args, 'o') ?? str(args, 'output');
  if (out === undefined) throw new UsageError('tessellate needs an output file: -o OUT.obj (or -o - for standard output)');
  const adaptive = args.options.has('adaptive');
  if (!adaptive) for (const k of ['error-px', 'camera', 'size']) if (args.options.has(k)) throw new UsageError(`--${k} needs --adaptive`);
  if (adaptive && args.options.has('segments')) throw new UsageError('--segments and --adaptive exclude each other');
  const K = adaptive ? 2 : intOption(args, 'segments', 1, 1024);
  const backend = choice(args, 'backend', { gpu: 'gpu', cpu: 'cpu' } as const);
  const { cage, plan, evaluator } = loadPlan(input, args);
  if (K % 2 && plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon)) {
    throw new CcError('option', `segments must be even for a cage with triangles or n-gons (each of their ptex faces gets K/2), got ${K}`);
  }
  const uvModeName = str(args, 'uv-interpolation');
  const uvMode = uvModeName === undefined ? undefined : parseFaceVarying(uvModeName);
  const displacementFile = str(args, 'displacement');
  if (displacementFile === undefined) displacementArgs(args);
  if (displacementFile !== undefined && !hasUVs(cage)) throw new CcError('option', `--displacement needs texture coordinates, and ${input} has no vt with per-corner indices`);
  const wantUVs = hasUVs(cage) && (!args.options.has('no-uvs') || displacementFile !== undefined);
  if (!hasUVs(cage) && uvMode !== undefined) throw new UsageError(`--uv-interpolation needs a cage with texture coordinates (${input} has none)`);
  const uvp = wantUVs ? buildUVPlan(cage, { ...(uvMode ? { mode: uvMode } : {}), file: input }) : null;
  const uvBase = uvp ? buildTopology(uvp.uv.cage).level : null;
  const uvLimit = uvp ? new LimitEvaluator(uvp.plan, uvp.uv.cage.positions) : null;
  let uvOut: UVTessellation | null = null;
  /** UVs on the CPU for the mesh's factors (adaptive) or segments. */
  const cpuUVs = (factors: AdaptiveFactors | null, k: number, meshBase: ReturnType<typeof buildTopology>['level']) =>
    factors ? tessellateUVAdaptive(uvp!.plan, uvBase!, uvLimit!, meshBase, factors) : tessellateUVUniform(uvp!.plan, uvBase!, uvLimit!, k);
  // Displacement (CPU): the limit surface moved by the map at the limit UVs; the tessellators and the adaptive factors see the displaced surface.
  let surface: Pick<LimitEvaluator, 'evaluate'> = evaluator;
  let displacementNote = '';
  let displaced: { map: DisplacementMap; opts: DisplacementOptions } | null = null;
  if (displacementFile !== undefined) {
    const { map, opts } = displacementArgs(args)!;
    const { scale, vector } = opts;
    const t = new Float64Array(12);
    const uvSamples = { evaluate: (p: number, u: number, v: number, out: Float64Array) => { const ok = uvLimit!.evaluate(p, u, v, t); out[0] = t[0]!; out[1] = t[1]!; out[2] = t[3]!; out[3] = t[4]!; out[4] = t[6]!; out[5] = t[7]!; return ok; } };
    surface = new DisplacedEvaluator(evaluator, uvSamples, map, opts);
    displaced = { map, opts };
    displacementNote = `, displaced by ${displacementFile} (${vector ? 'vector' : 'scalar'}, scale ${scale}${opts.mid !== undefined ? `, mid ${opts.mid}` : ''})`;
  }
  const nd = backend === 'cpu' ? null : await cliDevice(backend === 'gpu');
  const t0 = performance.now();
  let mesh: Tessellation;
  let segments = K;
  let what = `${K} segments per ptex face`;
  if (nd) {
    console.error(`ccsubdiv: tessellating on the GPU: ${nd.adapterName}`);
    try {
      if (displaced) {
        // Displacement on the GPU (GpuDisplacement): the same OBJ as the CPU's DisplacedEvaluator.
        const d = await gpuDisplacedTessellation(nd.device, cage, plan, uvp!, K, displaced.map, displaced.opts);
        try {
          mesh = d.mesh;
          segments = d.segments;
          what = `${segments} segments per ptex face`;
          uvOut = uvChannel(d.uvMesh);
          if (adaptive) {
            // Adaptive on the displaced surface, framed by the displaced K = 2 tessellation.
            const view = adaptiveView(args, bounds(mesh.positions.length ? mesh.positions : cage.positions));
            mesh = await gpuAdaptive(nd.device, d.gpu, d.disp, view);
            what = `adaptive, ${view.errorPx} px at ${view.width}×${view.height}`;
            uvOut = cpuUVs(await d.gpu.readFactors(), segments, buildTopology(cage).level);
          }
        } finally {
          d.destroy();
        }
      } else {
        const r = await gpuTessellation(nd.device, cage, plan, K);
        mesh = r.mesh;
        segments = r.segments;
        what = `${segments} segments per ptex face`;
        if (adaptive) {
          const view = adaptiveView(args, bounds(mesh.positions.length ? mesh.positions : cage.positions));
          mesh = await gpuAdaptive(nd.device, r.gpu, null, view);
          what = `adaptive, ${view.errorPx} px at ${view.width}×${view.height}`;
          // UVs for the GPU's factors (the CPU mirror is index for index the same tessellation).
          if (uvp) uvOut = cpuUVs(await r.gpu.readFactors(), segments, buildTopology(cage).level);
        } else if (uvp) {
          // The UV cage through the same GPU passes: a second GpuSubdivision over the UV plan.
          const u = await gpuTessellation(nd.device, uvp.uv.cage, uvp.plan, segments);
          u.gpu.destroy();
          uvOut = uvChannel(u.mesh);
        }
        r.gpu.destroy();
      }
    } finally {
      nd.device.destroy();
    }
  } else {
    if (backend === undefined) console.error('ccsubdiv: no WebGPU adapter: tessellating on the CPU');
    const base = buildTopology(cage).level;
    mesh = tessellateUniform(plan, base, surface, K);
    if (adaptive) {
      const view = adaptiveView(args, bounds(mesh.positions.length ? mesh.positions : cage.positions));
      const factors = adaptiveFactors(plan, base, tessLayout(plan, base), surface, { viewProjection: view.viewProjection, eye: view.camera.eye, width: view.width, height: view.height, errorPx: view.errorPx });
      mesh = tessellateAdaptive(plan, base, surface, factors);
      what = `adaptive, ${view.errorPx} px at ${view.width}×${view.height}`;
      if (uvp) uvOut = cpuUVs(factors, K, base);
    } else if (uvp) uvOut = cpuUVs(null, K, base);
  }
  if (uvOut && uvOut.uvTriangles.length !== mesh.triangles.length) {
    throw new Error(`UV tessellation has ${uvOut.uvTriangles.length / 3} triangles, the surface ${mesh.triangles.length / 3}`);
  }
  const ms = performance.now() - t0;
  const faces: number[][] = [];
  for (let i = 0; i < mesh.triangles.length; i += 3) faces.push([mesh.triangles[i]!, mesh.triangles[i + 1]!, mesh.triangles[i + 2]!]);
  if (args.options.has('no-uvs')) uvOut = null;
  what += displacementNote;
  const outCage = makeCage(mesh.positions, faces, uvOut ? { uvs: uvOut.uvs, faceUVs: uvOut.uvTriangles } : {});
  const text = writeObj(outCage, {
    normals: mesh.normals,
    header: `ccsubdiv ${VERSION}: limit surface of ${input}, ${what}`,
    // float32 from the GPU: the 9 digits that read back to the same float32.
    ...(nd ? { precision: 9 } : {}),
  });
  if (out === '-') process.stdout.write(text);
  else {
    writeTextFile(out, text, { force: args.options.has('force'), protect: [input] });
    const uvNote = uvOut ? `, ${uvOut.uvs.length / 2} UVs (${uvp!.uv.mode})` : '';
    console.log(`${out}: ${mesh.positions.length / 3} vertices, ${faces.length} triangles${uvNote} (${ms.toFixed(1)} ms)`);
  }
}

async function cmdRender(argv: string[]): Promise<void> {
  const args = parseArgs(argv, ['segments', 'o', 'output', 'size', 'color', 'camera', 'boundary', 'creasing', 'triangles', 'error-px', 'texture', 'uv-interpolation', 'displacement', 'displacement-scale', 'displacement-mid'], ['force', 'wireframe', 'adaptive', 'vector']);
  const input = oneInput(args, 'render');
  const out = str(args, 'o') ?? str(args, 'output');
  if (out === undefined) throw new UsageError('render needs an output file: -o OUT.png');
  if (!out.toLowerCase().endsWith('.png')) throw new UsageError(`render writes PNG: the output file must end in .png, got '${out}'`);
  const K = intOption(args, 'segments', 1, 1024, 8);
  const textureFile = str(args, 'texture');
  const colorMode = choice(args, 'color', { shaded: 'shaded', regions: 'regions', factors: 'factors', normals: 'normals', uv: 'uv', texture: 'texture' } as const) ?? (textureFile !== undefined ? 'texture' : 'shaded');
  if (textureFile !== undefined && colorMode !== 'texture') throw new UsageError(`--texture draws the texture: it goes with --color texture (or no --color), not --color ${colorMode}`);
  const { width, height } = parseSize(str(args, 'size') ?? '1024x768');
  const camera: Partial<Camera> = str(args, 'camera') !== undefined ? parseCamera(str(args, 'camera')!) : {};
  const { cage, plan } = loadPlan(input, args);
  const displacementFile = str(args, 'displacement');
  if (displacementFile !== undefined && !hasUVs(cage)) throw new CcError('option', `--displacement needs texture coordinates, and ${input} has no vt with per-corner indices`);
  const displaced = displacementArgs(args);
  const needUVs = colorMode === 'uv' || colorMode === 'texture' || displaced !== null;
  if (needUVs && !hasUVs(cage)) throw new CcError('option', `--color ${colorMode} needs texture coordinates, and ${input} has no vt with per-corner indices`);
  if (!needUVs && args.options.has('uv-interpolation')) throw new UsageError('--uv-interpolation needs --color uv or texture (or --texture)');
  const uvModeName = str(args, 'uv-interpolation');
  const uvp = needUVs ? buildUVPlan(cage, { ...(uvModeName !== undefined ? { mode: parseFaceVarying(uvModeName) } : {}), file: input }) : null;
  const texture = textureFile !== undefined ? decodePng(readBinaryFile(textureFile), textureFile) : undefined;
  const hasNonQuads = plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon);
  const segments = hasNonQuads && K % 2 ? K + 1 : K;
  const nd = (await cliDevice(true))!;
  try {
    const t0 = performance.now();
    const adaptive = args.options.has('adaptive');
    if (adaptive && args.options.has('segments')) throw new UsageError('--segments and --adaptive exclude each other');
    if (!adaptive && args.options.has('error-px')) throw new UsageError('--error-px needs --adaptive');
    const dt = displaced ? await gpuDisplacedTessellation(nd.device, cage, plan, uvp!, adaptive ? 2 : segments, displaced.map, displaced.opts) : null;
    const { gpu, mesh } = dt ?? (await gpuTessellation(nd.device, cage, plan, adaptive ? 2 : segments));
    const box = mesh.positions.length ? bounds(mesh.positions) : bounds(cage.positions);
    let triangles = mesh.triangles.length / 3;
    let what = `${segments} segments`;
    if (adaptive) {
      const view = adaptiveView(args, box);
      const enc = nd.device.createCommandEncoder();
      // With a map: GpuDisplacement's adaptive pass (factors and culling on the displaced surface, its output displaced).
      if (dt) dt.disp.encodeAdaptive(enc, view.settings);
      else gpu.encodeAdaptive(enc, view.settings);
      nd.device.queue.submit([enc.finish()]);
      await dt?.disp.ready();
      const stats = await gpu.readStats();
      triangles = stats.overflow ? 0 : stats.triangles;
      if (stats.overflow) console.error(`ccsubdiv: warning: the adaptive tessellation (${stats.triangles} triangles) does not fit the triangle budget${dt ? " or the displacement's vertex capacity" : ''}: nothing drawn; raise --error-px`);
      what = `adaptive, ${view.errorPx} px`;
    }
    // UVs: a second GpuSubdivision over the UV cage's plan (fixed K), or the CPU's UV tessellation for the GPU's adaptive factors.
    let uvBuffers: { uvs?: GPUBuffer; uvIndices?: GPUBuffer; uvStride?: number } = {};
    let uvDestroy = () => {};
    const colorUVs = colorMode === 'uv' || colorMode === 'texture';
    if (dt && !adaptive) {
      uvBuffers = { uvs: dt.uvGpu.buffers.vertices, uvIndices: dt.uvGpu.buffers.indices, uvStride: 6 };
      uvDestroy = () => dt.destroy();
    } else if (uvp && (!dt || colorUVs)) {
      // (Displaced adaptive: the UV cage's GpuSubdivision holds K = 2 UVs, not the adaptive ones.)
      if (dt) uvDestroy = () => dt.destroy();
      if (adaptive) {
        const uvBase = buildTopology(uvp.uv.cage).level;
        const t = tessellateUVAdaptive(uvp.plan, uvBase, new LimitEvaluator(uvp.plan, uvp.uv.cage.positions), buildTopology(cage).level, await gpu.readFactors());
        const up = uploadUVs(nd.device, t.uvs, t.uvTriangles);
        uvBuffers = up;
        const before = uvDestroy;
        uvDestroy = () => (up.destroy(), before());
      } else {
        const u = await gpuTessellation(nd.device, uvp.uv.cage, uvp.plan, segments);
        if (u.mesh.triangles.length !== mesh.triangles.length) throw new CcError('limit', `the UVs for ${segments} segments do not fit this device; use fewer --segments`);
        uvBuffers = { uvs: u.gpu.buffers.vertices, uvIndices: u.gpu.buffers.indices, uvStride: 6 };
        uvDestroy = () => u.gpu.destroy();
      }
    } else if (dt) {
      uvDestroy = () => dt.destroy();
    }
    if (dt) what += `, displaced by ${displacementFile} (${displaced!.opts.vector ? 'vector' : 'scalar'}, scale ${displaced!.opts.scale}${displaced!.opts.mid !== undefined ? `, mid ${displaced!.opts.mid}` : ''})`;
    const png = await renderToPng(nd.device, { ...gpu.buffers, ...uvBuffers, bounds: box }, { width, height, camera, wireframe: args.options.has('wireframe'), colorMode, ...(texture ? { texture } : {}) });
    uvDestroy();
    if (!dt) gpu.destroy();
    writeTextFile(out, png, { force: args.options.has('force'), protect: [input] });
    console.log(`${out}: ${width}×${height}, ${triangles} triangles (${what}, ${(performance.now() - t0).toFixed(0)} ms on ${nd.adapterName})`);
  } finally {
    nd.device.destroy();
  }
}

/** The article's four models, from ../shared/meshes/models (or --models DIR). */
const BENCH_MODELS = ['suzanne', 'bigguy', 'monsterfrog', 'imrod'];

async function cmdBench(argv: string[]): Promise<void> {
  const args = parseArgs(argv, ['mesh', 'models', 'frames', 'warmup', 'tris', 'segments', 'mode', 'animated', 'error-px', 'size', 'osd'], ['json', 'no-limit', 'no-peers', 'wall']);
  if (args.options.has('tris') && args.options.has('segments')) throw new UsageError('--tris and --segments exclude each other');
  const dir = str(args, 'models') ?? join('..', 'shared', 'meshes', 'models');
  const files = args.positional.length ? args.positional : (str(args, 'mesh')?.split(',') ?? BENCH_MODELS).map((n) => join(dir, `${n}.obj`));
  const models: BenchModel[] = files.map((file) => ({ name: basename(file, '.obj'), cage: readObjFile(file).cage }));
  const modeName = choice(args, 'mode', { fixed: 'fixed', adaptive: 'adaptive', both: 'both' } as const);
  const mode: BenchMode[] | undefined = modeName === 'both' ? ['fixed', 'adaptive'] : modeName ? [modeName] : undefined;
  const anim = choice(args, 'animated', { yes: 'yes', no: 'no', both: 'both' } as const);
  const animated = anim === 'both' ? [true, false] : anim ? [anim === 'yes'] : undefined;
  const e = str(args, 'error-px');
  if (e !== undefined && !(Number(e) > 0)) throw new UsageError(`--error-px must be a positive number of pixels, got '${e}'`);
  const size = str(args, 'size') !== undefined ? parseSize(str(args, 'size')!) : undefined;
  const osd = str(args, 'osd') ?? join('build', 'osd_bench');
  const git = spawnSync('git', ['rev-parse', '--short', 'HEAD'], { encoding: 'utf8' });
  const nd = (await cliDevice(true))!;
  try {
    const json = args.options.has('json');
    const report = await runBench(nd.device, models, {
      adapterName: nd.adapterName,
      ...(args.options.has('frames') ? { frames: intOption(args, 'frames', 1, 10000) } : {}),
      ...(args.options.has('warmup') ? { warmup: intOption(args, 'warmup', 0, 10000) } : {}),
      ...(args.options.has('tris') ? { targetTris: intOption(args, 'tris', 1, 2 ** 31) } : {}),
      ...(args.options.has('segments') ? { segments: intOption(args, 'segments', 1, 1024) } : {}),
      ...(mode ? { modes: mode } : {}),
      ...(animated ? { animated } : {}),
      ...(e !== undefined ? { errorPx: Number(e) } : {}),
      ...(size ? { width: size.width, height: size.height } : {}),
      limit: !args.options.has('no-limit'),
      wall: args.options.has('wall'),
      cpuPeer: !args.options.has('no-peers'),
      ...(args.options.has('no-peers') ? {} : { osdBench: osd }),
      commit: git.status === 0 ? git.stdout.trim() : 'unknown',
      log: (line) => console.error(line),
    });
    if (json) console.log(JSON.stringify(report));
    else console.log(benchMarkdown(report));
  } finally {
    nd.device.destroy();
  }
}

function cmdDemo(argv: string[]): void {
  const args = parseArgs(argv, ['out', 'level'], []);
  if (args.positional.length) throw new UsageError('demo takes no input file');
  const dir = str(args, 'out') ?? join('build', 'demo');
  const level = intOption(args, 'level', 1, 6, 3);
  mkdirSync(dir, { recursive: true });
  console.log(`ccsubdiv ${VERSION} demo: the built-in cages, refined to level ${level} (float64 reference refiner)`);
  console.log('and their exact limit surfaces from the patch plan (8×8 per ptex face, watertight)\n');
  console.log('cage          cage V cage F | level-' + level + ' F  ms | plan: patches rings bytes   ms | limit tris   ms  files');
  for (const [name, make] of Object.entries(BUILTIN_CAGES)) {
    const cage = make();
    let t0 = performance.now();
    const r = refineUniform(cage, level);
    const refineMs = performance.now() - t0;
    const refined = refinedCage(r, level);
    const file = join(dir, `${name}-level${level}.obj`);
    writeTextFile(file, writeObj(refined, { header: `ccsubdiv demo: built-in cage '${name}' refined to level ${level}` }), { force: true });
    t0 = performance.now();
    const plan = buildPlan(cage);
    const planMs = performance.now() - t0;
    const stats = planStats(plan);
    t0 = performance.now();
    const mesh = tessellateUniform(plan, r.levels[0]!, new LimitEvaluator(plan, cage.positions), 8);
    const tessMs = performance.now() - t0;
    const tris: number[][] = [];
    for (let i = 0; i < mesh.triangles.length; i += 3) tris.push([mesh.triangles[i]!, mesh.triangles[i + 1]!, mesh.triangles[i + 2]!]);
    const limitFile = join(dir, `${name}-limit.obj`);
    writeTextFile(limitFile, writeObj(makeCage(mesh.positions, tris), { normals: mesh.normals, header: `ccsubdiv demo: limit surface of built-in cage '${name}'` }), { force: true });
    const cols = [
      name.padEnd(13),
      String(cage.positions.length / 3).padStart(6),
      String(cage.faceOffsets.length - 1).padStart(6),
      '|',
      String(refined.faceOffsets.length - 1).padStart(9),
      refineMs.toFixed(1).padStart(5),
      '|',
      String(stats.patches).padStart(13),
      String(stats.rings).padStart(5),
      String(stats.bytes).padStart(6),
      planMs.toFixed(1).padStart(5),
      '|',
      String(tris.length).padStart(10),
      tessMs.toFixed(1).padStart(5),
      ` ${file}, ${limitFile}`,
    ];
    console.log(cols.join(' '));
  }
  console.log(`\nNext: ccsubdiv info ${join(dir, 'creased-cube-level' + level + '.obj')}, or open the *-limit.obj files in any viewer.`);
}

export async function main(argv: string[]): Promise<number> {
  const [command, ...rest] = argv;
  try {
    switch (command) {
      case 'refine':
        cmdRefine(rest);
        return 0;
      case 'info':
        cmdInfo(rest);
        return 0;
      case 'limit':
        cmdLimit(rest);
        return 0;
      case 'tessellate':
        await cmdTessellate(rest);
        return 0;
      case 'render':
        await cmdRender(rest);
        return 0;
      case 'bench':
        await cmdBench(rest);
        return 0;
      case 'plan':
        cmdPlan(rest, VERSION);
        return 0;
      case 'demo':
        cmdDemo(rest);
        return 0;
      case undefined:
      case 'help':
      case '--help':
      case '-h':
        console.log(USAGE);
        return command === undefined ? 2 : 0;
      case 'version':
      case '--version':
        console.log(VERSION);
        return 0;
      default:
        throw new UsageError(`unknown command '${command}'`);
    }
  } catch (e) {
    if (e instanceof UsageError) {
      console.error(`ccsubdiv: ${e.message} (see 'ccsubdiv help')`);
      return 2;
    }
    if (e instanceof CcError) {
      console.error(`ccsubdiv: ${e.message}`);
      return 1;
    }
    const msg = e instanceof Error ? e.message : String(e);
    console.error(`ccsubdiv: internal error: ${msg.split('\n')[0]} (this is a bug; please report it with the input)`);
    return 70;
  }
}

process.exitCode = await main(process.argv.slice(2));
