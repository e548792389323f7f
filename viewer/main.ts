/**
 * The ccsubdiv viewer: a cage's limit surface tessellated and drawn by the library's WebGPU
 * passes every frame, into a full-window canvas. Uses the library's public API only
 * (`ccsubdiv` is src/index.ts); the viewer's own GPU work is the crease lines (creases.ts) and
 * the pass timestamps (gpuTimer.ts).
 *
 * `window.__ccsubdiv` is the page's state (camera, size, stats, ...) for tests and the console.
 */
import {
  BUILTIN_CAGES,
  type Cage,
  type Camera,
  CcError,
  type ColorMode,
  GpuSurface,
  type SurfacePlan,
  SurfaceRenderer,
  type DisplacementMap,
  planSurface,
  mapFromRgba,
  mapFromSamples,
  pngSamples,
  readPngChunks,
  type DecodedSamples,
  parsePfm,
  numFaces,
  numVertices,
  parseObj,
  readCage,
  splitTessellation,
  writeGlb,
  type CagePart,
  viewProjection,
  type BakedPlan,
  loadPlan,
  hasUVs,
  buildUVPlan,
  compileDescent,
  FaceKind,
} from 'ccsubdiv';
import { CreaseLines } from './creases.js';
import { PassTimer } from './gpuTimer.js';
import { type Box, Orbit } from './orbit.js';

// ---------------------------------------------------------------------------------------
// Page elements and settings

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const canvas = $<HTMLCanvasElement>('view');
const form = $<HTMLFormElement>('controls');
const picker = $<HTMLSelectElement>('model');
const fileInput = $<HTMLInputElement>('file');
const segmentsInput = $<HTMLInputElement>('segments');
const errorInput = $<HTMLInputElement>('error-px');
const alertBox = $<HTMLDivElement>('alert');
const statusLine = $<HTMLParagraphElement>('status');

interface Settings {
  mode: 'fixed' | 'adaptive';
  segments: number;
  errorPx: number;
  color: ColorMode;
  wireframe: boolean;
  creases: boolean;
  animate: boolean;
  displace: boolean;
  displaceVector: boolean;
  /** 0..1 of a tenth of the model's bounding-box diagonal. */
  displacementScale: number;
}

function readSettings(): Settings {
  const data = new FormData(form);
  return {
    mode: data.get('mode') === 'adaptive' ? 'adaptive' : 'fixed',
    segments: Number(segmentsInput.value),
    errorPx: Number(errorInput.value),
    color: (['regions', 'factors', 'normals', 'uv', 'texture'] as const).find((c) => c === data.get('color')) ?? 'shaded',
    wireframe: $<HTMLInputElement>('wireframe').checked,
    creases: $<HTMLInputElement>('creases').checked,
    animate: $<HTMLInputElement>('animate').checked,
    displace: $<HTMLInputElement>('displace').checked,
    displaceVector: $<HTMLInputElement>('displace-vector').checked,
    displacementScale: Number($<HTMLInputElement>('displacement-scale').value),
  };
}

/** Output size the overlay shows, with the settings that produced it. */
interface Stats {
  model: string;
  mode: 'fixed' | 'adaptive';
  /** Fixed: K asked for, and K used (lower when the output would not fit). */
  segments?: number;
  segmentsUsed?: number;
  errorPx?: number;
  vertices: number;
  triangles: number;
  overflow?: boolean;
}

/** The page's state for tests and the console (`window.__ccsubdiv`). */
const state = {
  adapter: '',
  device: null as GPUDevice | null,
  /** Name of the model on screen; `loads` counts finished loads. */
  model: '',
  loads: 0,
  /** Whether the model on screen came from a baked .ccplan file (no plan build, no descent compile). */
  baked: false,
  loading: false,
  settings: readSettings(),
  /** The camera and canvas size of the last frame drawn. */
  camera: null as Camera | null,
  width: 0,
  height: 0,
  stats: null as Stats | null,
  timings: { subdivisionMs: null as number | null, tessellationMs: null as number | null, available: false },
  /** Frames whose GPU work finished. */
  frames: 0,
  /** The model has UVs (the textured modes draw them); the texture image's size, if one was opened. */
  uvs: false,
  texture: null as { width: number; height: number } | null,
  /** The colour mode of the last frame drawn (textured modes fall back to shaded without UVs or in adaptive mode). */
  drawnColor: 'shaded' as ColorMode,
  /** The displacement map's size, if one was opened; whether the last frame drew the displaced surface. */
  displacement: null as { width: number; height: number; channels: number; depth: number } | null,
  drawnDisplaced: false,
  /** The last GLB saved (Save .glb). */
  saved: null as { name: string; bytes: number; meshes: number; triangles: number } | null,
  error: '',
  /** Nothing left to draw or read back, no load running. */
  get idle(): boolean {
    return !dirty && !inFlight && !settings.animate && !this.loading && !statsReading && adaptiveUnread === null && pendingSize === null;
  },
};
declare global {
  interface Window {
    __ccsubdiv: typeof state;
  }
}
window.__ccsubdiv = state;

// ---------------------------------------------------------------------------------------
// Messages: progress in the status line, errors in the alert (role="alert")

function progress(text: string): void {
  statusLine.textContent = text;
}

function showError(text: string, action?: { label: string; run: () => void }): void {
  state.error = text;
  alertBox.replaceChildren(text);
  const button = document.createElement('button');
  button.type = 'button';
  button.textContent = action?.label ?? 'Dismiss';
  button.addEventListener('click', action?.run ?? clearError);
  alertBox.append(button);
}

function clearError(): void {
  state.error = '';
  alertBox.replaceChildren();
}

const describe = (e: unknown) => (e instanceof CcError ? e.message : `internal error: ${e instanceof Error ? e.message : String(e)}`);

/** Resolves after the browser has had a chance to paint (so progress text shows during long steps). */
const paint = () => new Promise<void>((r) => requestAnimationFrame(() => setTimeout(r, 0)));

// ---------------------------------------------------------------------------------------
// WebGPU

interface Gpu {
  device: GPUDevice;
  context: GPUCanvasContext;
  format: GPUTextureFormat;
  renderer: SurfaceRenderer;
  creases: CreaseLines;
  /** null: the adapter has no 'timestamp-query'. */
  timer: PassTimer | null;
}

let gpu: Gpu | null = null;
let lost = false;

function noWebGpu(why: string): void {
  const main = document.createElement('main');
  main.className = 'no-webgpu';
  main.setAttribute('role', 'alert');
  main.innerHTML = `<h1>This viewer needs WebGPU</h1><p></p>
    <p>WebGPU is available in Chrome and Edge 113 or later (Windows, macOS, ChromeOS; Android from 121;
    on Linux behind <code>chrome://flags/#enable-unsafe-webgpu</code>), Safari 26 or later (macOS, iOS, iPadOS)
    and Firefox 141 or later on Windows. The page must be served over HTTPS or from localhost.</p>`;
  main.querySelector('p')!.textContent = why;
  document.body.replaceChildren(main);
  state.error = main.textContent ?? why;
}

function adapterName(adapter: GPUAdapter): string {
  const i = adapter.info;
  const head = [i.vendor, i.architecture].filter((s) => s).join(' ');
  const detail = i.description || i.device;
  return [head, detail ? `(${detail})` : ''].filter((s) => s).join(' ') || 'unknown adapter';
}

async function createGpu(): Promise<Gpu> {
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new CcError('gpu', 'no WebGPU adapter (the browser has WebGPU, but no GPU it can use)');
  // Timestamps only when offered; storage limits raised to the adapter's (big models need them).
  const requiredFeatures: GPUFeatureName[] = adapter.features.has('timestamp-query') ? ['timestamp-query'] : [];
  const { maxStorageBufferBindingSize, maxBufferSize, maxStorageBuffersPerShaderStage } = adapter.limits;
  const device = await adapter.requestDevice({
    label: 'ccsubdiv viewer',
    requiredFeatures,
    requiredLimits: { maxStorageBufferBindingSize, maxBufferSize, maxStorageBuffersPerShaderStage },
  });
  void device.lost.then((info) => {
    if (gpu?.device !== device) return;
    lost = true;
    showError(
      `The GPU device was lost (${info.reason}${info.message ? `: ${info.message}` : ''}). Reload recreates the device and the model.`,
      { label: 'Reload', run: () => void reload() },
    );
  });
  device.onuncapturederror = (e) => showError(`GPU error: ${e.error.message}`);
  const context = canvas.getContext('webgpu');
  if (!context) throw new CcError('gpu', 'the canvas has no WebGPU context');
  const format = navigator.gpu.getPreferredCanvasFormat();
  context.configure({ device, format, alphaMode: 'opaque' });
  const size = canvasSize();
  state.adapter = adapterName(adapter);
  state.device = device;
  state.timings.available = requiredFeatures.length > 0;
  return {
    device,
    context,
    format,
    renderer: new SurfaceRenderer(device, { ...size, format }),
    creases: new CreaseLines(device, format),
    timer: PassTimer.create(device),
  };
}

/** After device loss: a new device, renderer and GpuSurface for the same model (its SurfacePlan, with the plan and descent, is reused). */
async function reload(): Promise<void> {
  clearError();
  progress('Recreating the GPU device…');
  try {
    gpu = await createGpu();
    if (textureImage) gpu.renderer.setTexture(textureImage.rgba, textureImage.width, textureImage.height);
    surface = null; // its buffers belonged to the lost device
    if (model) installModel(model, await createSurface(model.prepared), false);
    lost = false;
    dirty = true;
    progress('');
  } catch (e) {
    progress('');
    showError(`Could not recreate the GPU device: ${describe(e)}`, { label: 'Reload', run: () => void reload() });
  }
}

// ---------------------------------------------------------------------------------------
// Models

interface Model {
  name: string;
  /** The picker's option value. */
  key: string;
  cage: Cage;
  /** The CPU half of the surface (plan, descent, the UV cage's plan where the cage has vt). */
  prepared: SurfacePlan;
  /** Bounds of the limit surface (what the CLI frames). */
  box: Box;
}

let model: Model | null = null;
/** The model on the GPU (mesh, UV cage and displacement passes): src/gpu/gpuSurface.ts. */
let surface: GpuSurface | null = null;
/** The map and vector mode the surface's displacement was made for. */
let displacementKey = '';
/** The displacement map as opened: float values (PFM) or an 8-bit image. */
let displacementSource:
  | { pfm: DisplacementMap }
  | { samples: DecodedSamples }
  | { rgba: Uint8Array; width: number; height: number }
  | null = null;
/** Bumped whenever a new displacement map is opened. */
let mapVersion = 0;
/** The texture image (kept for device loss). */
let textureImage: { width: number; height: number; rgba: Uint8Array } | null = null;
let loadSeq = 0;
/** Opened local files by option value, so they can be picked again. */
const opened = new Map<string, Cage | BakedPlan>();

/** The model's GpuSurface and the limit surface's bounds from one 2×2 tessellation (as the CLI frames). */
async function createSurface(prepared: SurfacePlan): Promise<{ surface: GpuSurface; box: Box }> {
  const made = new GpuSurface(gpu!.device, prepared);
  const box = await made.measureBounds(2);
  made.setCage(prepared.cage.positions); // the first frame runs (and times) the subdivision pass
  return { surface: made, box };
}

/** A baked plan as the SurfacePlan a GpuSurface takes: its plan and descent as loaded (only a UV channel, where the cage has one, is planned here). */
function bakedSurface(baked: BakedPlan, file: string): SurfacePlan {
  const cage = { ...baked.cage, options: baked.plan.options };
  let uv: SurfacePlan['uv'] = null;
  if (hasUVs(cage)) {
    const u = buildUVPlan(cage, { file });
    let descent: ReturnType<typeof compileDescent> | undefined;
    uv = {
      ...u,
      get descent() {
        return (descent ??= compileDescent(u.plan));
      },
    };
  }
  const nonQuads = baked.plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon);
  return { cage, plan: baked.plan, descent: baked.descent, uv, nonQuads, ms: { plan: 0, descent: 0, uv: 0 } };
}

/** Parses, plans and uploads a cage; on any error the model on screen stays and the error shows. */
async function load(name: string, key: string, read: () => Promise<Cage | BakedPlan> | Cage | BakedPlan): Promise<boolean> {
  const seq = ++loadSeq;
  const stale = () => seq !== loadSeq;
  state.loading = true;
  try {
    progress(`Opening ${name}…`);
    await paint();
    const got = await read();
    // A baked plan (.ccplan) brings its plan and descent: only the topology is built here.
    const baked = 'plan' in got ? got : null;
    const cage = baked ? baked.cage : (got as Cage);
    if (numFaces(cage) === 0) throw new CcError('parse', 'no faces: nothing to subdivide', { file: name });
    if (stale()) return false;
    if (!baked) progress(`Building the patch plan (${numFaces(cage)} faces, ${numVertices(cage)} vertices)…`);
    await paint();
    const prepared = baked ? bakedSurface(baked, name) : planSurface(cage, { file: name });
    if (stale()) return false;
    if (!baked) progress(`Compiling the subdivision tables of ${prepared.plan.faceKind.length} faces…`);
    await paint();
    void prepared.descent; // compiled here (the status line says so), not inside the upload
    void prepared.uv?.descent;
    if (stale()) return false;
    progress('Uploading to the GPU…');
    await paint();
    const made = await createSurface(prepared);
    if (stale() || lost) {
      made.surface.destroy();
      return false;
    }
    installModel({ name, key, cage, prepared, box: made.box }, made, true);
    clearError();
    state.baked = baked !== null;
    state.loads++;
    return true;
  } catch (e) {
    if (!stale() && !lost) {
      showError(`Could not open ${name}: ${describe(e)}`);
      if (model) picker.value = model.key;
    }
    return false;
  } finally {
    if (!stale()) {
      state.loading = false;
      progress('');
    }
  }
}

function installModel(m: Model, made: { surface: GpuSurface }, frame: boolean): void {
  surface?.destroy();
  surface = made.surface;
  displacementKey = '';
  state.uvs = made.surface.hasUVs;
  for (const c of ['uv', 'texture']) {
    const radio = form.querySelector<HTMLInputElement>(`input[name="color"][value="${c}"]`)!;
    radio.disabled = !state.uvs;
    radio.title = state.uvs ? '' : 'this model has no texture coordinates (vt)';
  }
  model = m;
  state.model = m.name;
  state.stats = null;
  adaptiveUnread = null;
  picker.value = m.key;
  animated = new Float64Array(m.cage.positions.length);
  cageChanged = true;
  gpu!.creases.setCage(m.cage);
  gpu!.timer?.reset();
  // K must be even on cages with triangles or n-gons (their ptex faces get K/2).
  segmentsInput.min = m.prepared.nonQuads ? '2' : '1';
  segmentsInput.step = m.prepared.nonQuads ? '2' : '1';
  if (m.prepared.nonQuads && Number(segmentsInput.value) % 2) segmentsInput.value = String(Number(segmentsInput.value) + 1);
  settingsChanged();
  if (frame) orbit.frame(m.box, canvasSize().width, canvasSize().height);
  $('stat-cage').textContent = `${numVertices(m.cage)} vertices, ${numFaces(m.cage)} faces`;
}

function addOption(group: HTMLOptGroupElement, value: string, label: string): void {
  const o = document.createElement('option');
  o.value = value;
  o.textContent = label;
  group.append(o);
}

function optGroup(label: string): HTMLOptGroupElement {
  const g = document.createElement('optgroup');
  g.label = label;
  picker.append(g);
  return g;
}

/** The dev server lists ../shared/meshes at meshes/index.json; a static build has none (built-ins only). */
async function listSharedMeshes(): Promise<void> {
  let files: string[] = [];
  try {
    const r = await fetch(new URL('meshes/index.json', document.baseURI));
    if (r.ok && (r.headers.get('content-type') ?? '').includes('json')) files = ((await r.json()) as { meshes?: string[] }).meshes ?? [];
  } catch {
    return; // not served: built-ins only
  }
  const groups = new Map<string, HTMLOptGroupElement>();
  for (const f of files) {
    const folder = f.includes('/') ? f.slice(0, f.lastIndexOf('/')) : '';
    if (!groups.has(folder))
      groups.set(folder, optGroup(folder === 'models' ? 'Models' : folder === 'opensubdiv' ? 'OpenSubdiv shapes' : folder || 'Meshes'));
    addOption(groups.get(folder)!, `mesh:${f}`, f.slice(f.lastIndexOf('/') + 1).replace(/\.obj$/, ''));
  }
  if (model) picker.value = model.key;
}

async function fetchCage(path: string, name: string): Promise<Cage> {
  const r = await fetch(new URL(`meshes/${path}`, document.baseURI));
  if (!r.ok) throw new CcError('io', `HTTP ${r.status} ${r.statusText}`, { file: name });
  return parseObj(await r.text(), { file: name }).cage;
}

function pick(key: string): void {
  const label = picker.selectedOptions[0]?.textContent ?? key;
  if (key.startsWith('builtin:')) void load(key.slice(8), key, () => BUILTIN_CAGES[key.slice(8)]!());
  else if (key.startsWith('mesh:'))
    void load(key.slice(5).split('/').pop()!, key, () => fetchCage(key.slice(5), key.slice(5).split('/').pop()!));
  else if (opened.has(key)) void load(label, key, () => opened.get(key)!);
}

let openedGroup: HTMLOptGroupElement | null = null;
let openedCount = 0;

/** Mesh prims of cages read from USD (for the GLB's one mesh per prim). */
const cageParts = new WeakMap<Cage, CagePart[]>();

/** A local OBJ or USD file (readCage picks the format), or a baked .ccplan (file dialog or drop): on success it joins the picker under "Opened". */
async function openFile(file: File): Promise<void> {
  const key = `local:${++openedCount}`;
  const read: { cage?: Cage | BakedPlan } = {};
  const ok = await load(file.name, key, async () => {
    const bytes = new Uint8Array(await file.arrayBuffer());
    if (file.name.toLowerCase().endsWith('.ccplan')) return (read.cage = loadPlan(bytes, { file: file.name }));
    const r = readCage(file.name, bytes);
    cageParts.set(r.cage, r.parts);
    return (read.cage = r.cage);
  });
  if (!ok || !read.cage) return;
  opened.set(key, read.cage);
  openedGroup ??= optGroup('Opened');
  addOption(openedGroup, key, file.name);
  picker.value = key;
}

/**
 * Saves the tessellation on screen as GLB (one mesh per USD Mesh prim) through the surface
 * façade: fixed K is encoded once more with its UVs (the frame may have skipped the UV pass);
 * adaptive reads the last frame's output, its UVs from the CPU mirror for the GPU's factors.
 */
async function saveGlb(): Promise<void> {
  if (!model || !surface || !gpu) return;
  try {
    const s = readSettings();
    const m = model;
    if (s.mode === 'fixed') {
      const enc = gpu.device.createCommandEncoder({ label: 'viewer save' });
      surface.encode(enc, { segments: s.segments, uvs: true, displace: state.drawnDisplaced });
      gpu.device.queue.submit([enc.finish()]);
    }
    const { mesh, uvs } = await surface.read();
    const parts = cageParts.get(m.cage) ?? [{ path: m.name, firstVertex: 0, numVertices: numVertices(m.cage) }];
    const glb = await writeGlb(splitTessellation(m.cage, parts, mesh, uvs ?? undefined).meshes, { generator: 'ccsubdiv viewer' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([glb as Uint8Array<ArrayBuffer>], { type: 'model/gltf-binary' }));
    a.download = `${m.name.replace(/\.[^.]*$/, '')}.glb`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
    state.saved = { name: a.download, bytes: glb.length, meshes: parts.length, triangles: mesh.triangles.length / 3 };
  } catch (e) {
    showError(`Could not save the GLB: ${describe(e)}`);
  }
}

// ---------------------------------------------------------------------------------------
// The frame loop: draw when something changed (or every frame while animating), one frame in flight

const orbit = new Orbit(() => (dirty = true));
let settings = state.settings;
let dirty = true;
let inFlight = false;
/** setCage was called since the last encode: the next encode runs the subdivision pass. */
let cageChanged = false;
let animated = new Float64Array(0);
let pendingSize: { width: number; height: number } | null = null;
let lastDrawn = 0;
let frameMs: number | null = null;
/** Adaptive: the settings of the last encode whose triangle count is not read back yet. */
let adaptiveUnread: Stats | null = null;
let statsReading = false;
let lastStatsRead = -Infinity;
let lastOverlay = -Infinity;

function canvasSize(): { width: number; height: number } {
  return pendingSize ?? { width: canvas.width, height: canvas.height };
}

function settingsChanged(): void {
  const was = settings;
  settings = state.settings = readSettings();
  if (model?.prepared.nonQuads && settings.segments % 2) settings.segments++;
  $('segments-value').textContent = String(settings.segments);
  $('error-px-value').textContent = settings.errorPx.toFixed(1);
  $('displacement-scale-value').textContent = settings.displacementScale.toFixed(2);
  $('row-segments').hidden = settings.mode !== 'fixed';
  $('row-error').hidden = settings.mode !== 'adaptive';
  if (was.animate && !settings.animate && model && surface) {
    surface.setCage(model.cage.positions); // back to the cage at rest
    gpu?.creases.update(model.cage.positions);
    cageChanged = true;
  }
  dirty = true;
}

/** A gentle per-vertex sine wobble of the cage (1.5 % of its size), every frame while animating. */
function wobble(m: Model, now: number): Float64Array {
  const p = m.cage.positions;
  const a = 0.015 * Math.hypot(m.box.max[0] - m.box.min[0], m.box.max[1] - m.box.min[1], m.box.max[2] - m.box.min[2]);
  const t = now / 1000;
  for (let i = 0; i < p.length; i++) animated[i] = p[i]! + a * Math.sin(2.2 * t + 0.9 * i);
  return animated;
}

function draw(now: number): void {
  if (!gpu || !surface || !model || lost || inFlight || !(dirty || settings.animate)) return;
  const { device, renderer, creases, timer } = gpu;
  if (pendingSize) {
    canvas.width = pendingSize.width;
    canvas.height = pendingSize.height;
    renderer.resize(pendingSize.width, pendingSize.height);
    pendingSize = null;
  }
  dirty = false;
  const width = canvas.width;
  const height = canvas.height;
  if (settings.animate) {
    const p = wobble(model, now);
    surface.setCage(p);
    creases.update(p);
    cageChanged = true;
  }
  const camera = orbit.camera(width, height);
  const vp = viewProjection(camera, width, height);
  const encoder = device.createCommandEncoder({ label: 'viewer frame' });
  const timestampWrites = timer?.begin(now);
  let tessellated = true;
  // Displacement (GPU): the surface's GpuDisplacement moves the output after the UV cage's pass at
  // the same K (fixed), or measures factors and culls on the displaced surface (adaptive).
  const displace = settings.displace && surface.hasUVs && displacementSource !== null && displacementFor(model, settings);
  const textured = settings.color === 'uv' || settings.color === 'texture';
  if (settings.mode === 'fixed') {
    // Textured modes: the UV cage through its own passes at the same K.
    const r = surface.encode(encoder, { segments: settings.segments, timestampWrites, uvs: textured, displace });
    tessellated = r.segments > 0;
    adaptiveUnread = null;
    state.stats = {
      model: model.name,
      mode: 'fixed',
      segments: settings.segments,
      segmentsUsed: r.segments,
      vertices: r.vertices,
      triangles: r.triangles,
    };
    state.drawnDisplaced = r.displaced;
  } else {
    const adaptiveSettings = { viewProjection: vp, eye: camera.eye, width, height, errorPx: settings.errorPx, timestampWrites };
    state.drawnDisplaced = surface.encodeAdaptive(encoder, adaptiveSettings, { displace }).displaced;
    adaptiveUnread = { model: model.name, mode: 'adaptive', errorPx: settings.errorPx, vertices: 0, triangles: 0 };
  }
  // Adaptive: no UVs on the GPU (the factors come from the positions' pass), so textured modes draw shaded.
  const buffers = surface.buffers;
  const colorMode = textured && !buffers.uvs ? 'shaded' : settings.color;
  state.drawnColor = colorMode;
  const view = gpu.context.getCurrentTexture().createView();
  renderer.encode(encoder, buffers, { camera }, { wireframe: settings.wireframe, colorMode, target: view });
  if (settings.creases) creases.encode(encoder, view, vp);
  timer?.resolve(encoder);
  device.queue.submit([encoder.finish()]);
  timer?.read(cageChanged, tessellated, () => (lastOverlay = -Infinity));
  cageChanged = false;
  inFlight = true;
  const done = () => {
    inFlight = false;
    state.frames++;
  };
  device.queue.onSubmittedWorkDone().then(done, done);
  frameMs = lastDrawn && now - lastDrawn < 1000 ? (frameMs ?? now - lastDrawn) * 0.8 + (now - lastDrawn) * 0.2 : frameMs;
  lastDrawn = now;
  state.camera = camera;
  state.width = width;
  state.height = height;
}

/** Adaptive output sizes are known only on the GPU: read back at most 4 times a second, never waited on. */
function readAdaptiveStats(now: number): void {
  if (!adaptiveUnread || statsReading || lost || !surface || now - lastStatsRead < 250) return;
  const info = adaptiveUnread;
  const sub = surface;
  adaptiveUnread = null;
  statsReading = true;
  lastStatsRead = now;
  // The copy is recorded now, after the frame that encoded `info`: it reads that frame's totals.
  sub.readStats().then(
    (s) => {
      statsReading = false;
      if (sub === surface) state.stats = { ...info, vertices: s.vertices, triangles: s.overflow ? 0 : s.triangles, overflow: s.overflow };
    },
    () => (statsReading = false),
  );
}

function formatMs(ms: number | null): string {
  if (ms === null) return '—';
  return ms < 1 ? `${(ms * 1000).toFixed(0)} µs` : `${ms.toFixed(2)} ms`;
}

function updateOverlay(now: number): void {
  if (now - lastOverlay < 250) return;
  lastOverlay = now;
  $('stat-adapter').textContent = state.adapter || '—';
  const s = state.stats;
  const fmt = (n: number) => n.toLocaleString('en-US');
  $('stat-output').textContent = !s
    ? '—'
    : s.overflow
      ? 'over the triangle budget: nothing drawn'
      : `${fmt(s.vertices)} vertices, ${fmt(s.triangles)} triangles` +
        (s.segmentsUsed !== undefined && s.segmentsUsed !== s.segments ? ` (K lowered to ${s.segmentsUsed} to fit)` : '');
  const timer = gpu?.timer;
  state.timings.subdivisionMs = timer?.subdivisionMs ?? null;
  state.timings.tessellationMs = timer?.tessellationMs ?? null;
  $('stat-subdivision').textContent = !timer
    ? 'n/a (no timestamp-query)'
    : formatMs(timer.subdivisionMs) + (timer.subdivisionMs !== null && !settings.animate ? ' (last run)' : '');
  $('stat-tessellation').textContent = !timer ? 'n/a (no timestamp-query)' : formatMs(timer.tessellationMs);
  const recent = now - lastDrawn < 1000;
  $('stat-frame').textContent = recent && frameMs !== null ? `${frameMs.toFixed(1)} ms (${(1000 / frameMs).toFixed(0)} fps)` : 'idle';
}

function tick(now: number): void {
  requestAnimationFrame(tick);
  try {
    draw(now);
  } catch (e) {
    dirty = false;
    if (!lost) showError(`Drawing failed: ${describe(e)}`);
  }
  readAdaptiveStats(now);
  updateOverlay(now);
}

// ---------------------------------------------------------------------------------------
// Start

function watchSize(): void {
  const max = () => gpu?.device.limits.maxTextureDimension2D ?? 8192;
  const set = (w: number, h: number) => {
    const width = Math.max(1, Math.min(max(), Math.round(w)));
    const height = Math.max(1, Math.min(max(), Math.round(h)));
    if (width === canvas.width && height === canvas.height) pendingSize = null;
    else pendingSize = { width, height };
    dirty = true;
  };
  set(canvas.clientWidth * devicePixelRatio, canvas.clientHeight * devicePixelRatio);
  const observer = new ResizeObserver(([e]) => {
    const box = e?.devicePixelContentBoxSize?.[0];
    if (box) set(box.inlineSize, box.blockSize);
    else if (e) set(e.contentRect.width * devicePixelRatio, e.contentRect.height * devicePixelRatio);
  });
  try {
    observer.observe(canvas, { box: 'device-pixel-content-box' });
  } catch {
    observer.observe(canvas);
  }
}

function wireUi(): void {
  // Small screens start with the panel folded (its summary opens it).
  if (matchMedia('(max-width: 560px)').matches) document.querySelector('details')!.open = false;
  const builtin = $<HTMLOptGroupElement>('group-builtin');
  for (const name of Object.keys(BUILTIN_CAGES)) addOption(builtin, `builtin:${name}`, name);
  form.addEventListener('input', settingsChanged);
  form.addEventListener('change', settingsChanged);
  form.addEventListener('submit', (e) => e.preventDefault());
  picker.addEventListener('change', (e) => {
    e.stopPropagation();
    pick(picker.value);
  });
  const displacementInput = $<HTMLInputElement>('displacement');
  displacementInput.addEventListener('change', (e) => {
    e.stopPropagation();
    const f = displacementInput.files?.[0];
    if (f) void openDisplacement(f);
    displacementInput.value = '';
  });
  const textureInput = $<HTMLInputElement>('texture');
  textureInput.addEventListener('change', (e) => {
    e.stopPropagation();
    const f = textureInput.files?.[0];
    if (f) void openTexture(f);
    textureInput.value = '';
  });
  fileInput.addEventListener('change', (e) => {
    e.stopPropagation();
    const f = fileInput.files?.[0];
    if (f) void openFile(f);
    fileInput.value = '';
  });
  $('reset').addEventListener('click', () => model && orbit.frame(model.box, canvasSize().width, canvasSize().height));
  $('save-glb').addEventListener('click', () => void saveGlb());
  // Drop an OBJ anywhere on the window.
  const hasFiles = (e: DragEvent) => e.dataTransfer?.types.includes('Files') ?? false;
  window.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    document.body.classList.add('dropping');
  });
  window.addEventListener('dragleave', (e) => {
    if (e.relatedTarget === null) document.body.classList.remove('dropping');
  });
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    document.body.classList.remove('dropping');
    const f = e.dataTransfer?.files[0];
    // A map: any .pfm, or an image dropped on the displacement row (elsewhere an image is a texture).
    const onMapRow = e.target instanceof Node && $('displacement-drop').contains(e.target);
    if (f && (f.name.toLowerCase().endsWith('.pfm') || (onMapRow && f.type.startsWith('image/')))) void openDisplacement(f);
    else if (f?.type.startsWith('image/')) void openTexture(f);
    else if (f) void openFile(f);
  });
  orbit.attach(canvas);
}

/** Gives the surface the displacement of the current map and vector mode, its scale from the settings; false (and an error shown) when the map does not fit. */
function displacementFor(m: Model, s: Settings): boolean {
  const key = `${s.displaceVector}|${mapVersion}`;
  const diag = Math.hypot(m.box.max[0] - m.box.min[0], m.box.max[1] - m.box.min[1], m.box.max[2] - m.box.min[2]);
  const scale = 0.1 * diag * s.displacementScale;
  if (!surface!.displacement || displacementKey !== key) {
    const src = displacementSource!;
    try {
      const map =
        'pfm' in src
          ? src.pfm
          : 'samples' in src
            ? mapFromSamples(src.samples, s.displaceVector)
            : mapFromRgba(src.rgba, src.width, src.height, s.displaceVector);
      surface!.setDisplacement({ map, scale, vector: s.displaceVector });
      displacementKey = key;
    } catch (e) {
      displacementKey = '';
      showError(`Could not displace: ${describe(e)}`);
      $<HTMLInputElement>('displace').checked = false;
      settingsChanged();
      return false;
    }
  }
  surface!.displacement!.setScale(scale);
  return true;
}

/** A PNG at full precision (16-bit maps stay 16-bit; a canvas would give 8): our decoder, the browser's inflate. */
async function decodePngFile(bytes: Uint8Array, name: string): Promise<DecodedSamples> {
  const png = readPngChunks(bytes, name);
  let raw: Uint8Array;
  try {
    const stream = new Blob([new Uint8Array(png.compressed)]).stream().pipeThrough(new DecompressionStream('deflate'));
    raw = new Uint8Array(await new Response(stream).arrayBuffer());
  } catch (e) {
    throw new CcError('parse', `image data does not inflate: ${describe(e)} (PNG decoding)`, { file: name });
  }
  return pngSamples(png, raw, name);
}

const PNG_SIGNATURE = [0x89, 0x50, 0x4e, 0x47];

/** A displacement map: a PFM (float32), a PNG (8 or 16 bits, at full precision) or another image the browser decodes (8 bits). Turns displacement on. */
async function openDisplacement(file: File): Promise<void> {
  try {
    const bytes = new Uint8Array(await file.arrayBuffer());
    if (file.name.toLowerCase().endsWith('.pfm')) {
      const pfm = parsePfm(bytes, file.name);
      displacementSource = { pfm };
      mapVersion++;
      state.displacement = { width: pfm.width, height: pfm.height, channels: pfm.channels, depth: 32 };
      $<HTMLInputElement>('displace-vector').checked = pfm.channels === 3;
    } else if (PNG_SIGNATURE.every((b, i) => bytes[i] === b)) {
      const samples = await decodePngFile(bytes, file.name);
      displacementSource = { samples };
      mapVersion++;
      state.displacement = { width: samples.width, height: samples.height, channels: samples.channels, depth: samples.depth };
    } else {
      const bitmap = await createImageBitmap(file, { imageOrientation: 'none', colorSpaceConversion: 'none' });
      const ctx = new OffscreenCanvas(bitmap.width, bitmap.height).getContext('2d');
      if (!ctx) throw new CcError('gpu', 'no 2D canvas to read the image');
      ctx.drawImage(bitmap, 0, 0);
      const rgba = new Uint8Array(ctx.getImageData(0, 0, bitmap.width, bitmap.height).data.buffer);
      displacementSource = { rgba, width: bitmap.width, height: bitmap.height };
      mapVersion++;
      state.displacement = { width: bitmap.width, height: bitmap.height, channels: 4, depth: 8 };
    }
    $<HTMLInputElement>('displace').checked = true;
    settingsChanged();
    clearError();
  } catch (e) {
    showError(`Could not open the displacement map ${file.name}: ${describe(e)}`);
  }
}

/** An image file (PNG, JPEG, … whatever the browser decodes) as the 'texture' mode's picture; selects that mode where the model has UVs. */
async function openTexture(file: File): Promise<void> {
  try {
    const bitmap = await createImageBitmap(file, { imageOrientation: 'none', colorSpaceConversion: 'none' });
    const max = gpu?.device.limits.maxTextureDimension2D ?? 8192;
    const scale = Math.min(1, max / Math.max(bitmap.width, bitmap.height));
    const width = Math.max(1, Math.round(bitmap.width * scale));
    const height = Math.max(1, Math.round(bitmap.height * scale));
    const ctx = new OffscreenCanvas(width, height).getContext('2d');
    if (!ctx) throw new CcError('gpu', 'no 2D canvas to read the image');
    ctx.drawImage(bitmap, 0, 0, width, height);
    const rgba = new Uint8Array(ctx.getImageData(0, 0, width, height).data.buffer);
    textureImage = { width, height, rgba };
    gpu?.renderer.setTexture(rgba, width, height);
    state.texture = { width, height };
    if (state.uvs) form.querySelector<HTMLInputElement>('input[name="color"][value="texture"]')!.checked = true;
    settingsChanged();
    clearError();
  } catch (e) {
    showError(`Could not open the image ${file.name}: ${e instanceof CcError ? e.message : e instanceof Error ? e.message : String(e)}`);
  }
}

async function main(): Promise<void> {
  if (!('gpu' in navigator) || !navigator.gpu) {
    noWebGpu('This browser does not offer WebGPU (navigator.gpu is missing).');
    return;
  }
  watchSize();
  try {
    gpu = await createGpu();
  } catch (e) {
    noWebGpu(`WebGPU could not start: ${describe(e)}`);
    return;
  }
  wireUi();
  requestAnimationFrame(tick);
  void listSharedMeshes();
  await load('creased-cube', 'builtin:creased-cube', () => BUILTIN_CAGES['creased-cube']!());
}

void main();
