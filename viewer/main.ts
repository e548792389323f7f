/**
 * The ccsubdiv viewer: a cage's limit surface tessellated and drawn by the library's WebGPU
 * passes every frame, into a full-window canvas. Uses the library's public API only
 * (`ccsubdiv` is src/index.ts); the viewer's own GPU work is the frame's pass with its panes
 * (one, or three in the split view), the cage lines (cage.ts) and the pass timestamps
 * (gpuTimer.ts). Files are parsed, planned and compiled in a worker (loader.ts), never here.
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
  mapFromRgba,
  mapFromSamples,
  pngSamples,
  readPngChunks,
  type DecodedSamples,
  parsePfm,
  numFaces,
  numVertices,
  splitTessellation,
  writeGlb,
  type CagePart,
  type GpuTables,
  pointsPerBinding,
  viewProjection,
} from 'ccsubdiv';
import { CageLines } from './cage.js';
import { HISTORY_MS, PassTimer } from './gpuTimer.js';
import { LoadCancelled, type LoadSource, type RunningLoad, STAGES, overall, startLoad } from './loader.js';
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
  /** The cage's edges over the surface, creases coloured by sharpness. */
  cage: boolean;
  /** Three panes: fixed K and adaptive with their wireframes, and the surface shaded. */
  split: boolean;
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
    cage: $<HTMLInputElement>('cage').checked,
    split: $<HTMLInputElement>('split').checked,
    animate: $<HTMLInputElement>('animate').checked,
    displace: $<HTMLInputElement>('displace').checked,
    displaceVector: $<HTMLInputElement>('displace-vector').checked,
    displacementScale: Number($<HTMLInputElement>('displacement-scale').value),
  };
}

/** One pane of the split view (left to right). */
interface PaneState {
  kind: 'fixed' | 'adaptive' | 'shaded';
  x: number;
  width: number;
  triangles: number | null;
  subdivisionMs: number | null;
  tessellationMs: number | null;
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
  /** The load in progress: its stage, the fraction of that stage, and of the whole load. */
  progress: null as { model: string; stage: string; fraction: number; overall: number } | null,
  /** The last load's milliseconds: the worker's stages, and the main thread's synchronous steps (the GPU surface made, the bounds pass encoded, the model installed). */
  loadMs: null as { worker: Record<string, number>; surface: number; bounds: number; install: number } | null,
  /** Loads cancelled (the Cancel button, or a new load started while one ran). */
  cancelled: 0,
  settings: readSettings(),
  /** The camera and canvas size of the last frame drawn. */
  camera: null as Camera | null,
  width: 0,
  height: 0,
  stats: null as Stats | null,
  timings: { subdivisionMs: null as number | null, tessellationMs: null as number | null, available: false },
  /** The split view's panes as last drawn: what each shows, its output size and GPU times. */
  panes: [] as PaneState[],
  /** Bytes of GPU memory the viewer holds: the surfaces' buffers, the frame's targets, the cage lines. */
  gpuBytes: 0,
  /** Samples in the rolling plot of pass times. */
  plotSamples: 0,
  /** Of those, the points each pass's line has (a pass that did not run in a frame has none). */
  plotPoints: { subdivision: 0, tessellation: 0 },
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
  /** Whether the last frame drew normals split along hard edges (fixed K on a cage with infinitely sharp creases or corners). */
  drawnSplitNormals: false,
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

/** A library error (here or from the loader worker) is its message; anything else an internal error. */
const describe = (e: unknown) =>
  e instanceof CcError || (e instanceof Error && (e as { ccError?: boolean }).ccError)
    ? (e as Error).message
    : `internal error: ${e instanceof Error ? e.message : String(e)}`;

/** Resolves after the browser has had a chance to paint (so progress text shows during long steps). */
const paint = () => new Promise<void>((r) => requestAnimationFrame(() => setTimeout(r, 0)));

// ---------------------------------------------------------------------------------------
// WebGPU

interface Gpu {
  device: GPUDevice;
  context: GPUCanvasContext;
  format: GPUTextureFormat;
  /** One renderer per pane (each draw writes its renderer's uniforms). */
  renderers: SurfaceRenderer[];
  cage: CageLines;
  /** The frame's multisampled colour and depth targets (canvas size). */
  targets: { msaa: GPUTexture; depth: GPUTexture } | null;
  /** null: the adapter has no 'timestamp-query'. One per surface (the split view's adaptive one second). */
  timer: PassTimer | null;
  splitTimer: PassTimer | null;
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
  state.adapter = adapterName(adapter);
  state.device = device;
  state.timings.available = requiredFeatures.length > 0;
  // Drawn with encodeDraw into the frame's own pass: the renderers' own targets stay 1×1.
  const renderer = () => new SurfaceRenderer(device, { width: 1, height: 1, format });
  return {
    device,
    context,
    format,
    renderers: [renderer(), renderer(), renderer()],
    cage: new CageLines(device, format, SurfaceRenderer.depthFormat, SurfaceRenderer.sampleCount),
    targets: null,
    timer: PassTimer.create(device),
    splitTimer: PassTimer.create(device),
  };
}

/** After device loss: a new device, renderer and GpuSurface for the same model (its SurfacePlan, with the plan and descent, is reused). */
async function reload(): Promise<void> {
  clearError();
  progress('Recreating the GPU device…');
  try {
    gpu = await createGpu();
    if (textureImage) for (const r of gpu.renderers) r.setTexture(textureImage.rgba, textureImage.width, textureImage.height);
    surface = null; // its buffers belonged to the lost device
    splitSurface = null;
    if (model) installModel(model, await createSurface(model.prepared, model.tables), false);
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
  /** The mesh's GPU tables as the worker built them (for the split view's surface and after device loss). */
  tables: GpuTables;
  /** Bounds of the limit surface (what the CLI frames). */
  box: Box;
}

let model: Model | null = null;
/** The model on the GPU (mesh, UV cage and displacement passes): src/gpu/gpuSurface.ts. */
let surface: GpuSurface | null = null;
/** The split view's second surface (same plan): adaptive beside the first's fixed K. Made when the split view first draws. */
let splitSurface: GpuSurface | null = null;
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
const opened = new Map<string, File>();
/** The worker running the current load. */
let running: RunningLoad | null = null;

/** Resolves in a later task (the browser may paint and handle input in between). */
const nextTask = () => new Promise<void>((r) => setTimeout(r, 0));

/**
 * The model's GpuSurface (its tables built ahead by the worker: this only uploads) and the
 * limit surface's bounds from one 2×2 tessellation (as the CLI frames), in separate tasks.
 */
async function createSurface(
  prepared: SurfacePlan,
  tables: GpuTables,
  ms: { surface: number; bounds: number } = { surface: 0, bounds: 0 },
): Promise<{ surface: GpuSurface; box: Box }> {
  await gpu!.device.queue.onSubmittedWorkDone(); // the GPU side idle first (its queue drained)
  let t = performance.now();
  const made = new GpuSurface(gpu!.device, prepared, { gpu: { tables } });
  ms.surface = performance.now() - t;
  // Wait (without blocking) until the GPU side has taken the uploads and made the pipelines: a
  // slow shader compiler (SwiftShader) would otherwise hold the next commands, and this thread, up.
  await nextTask();
  await gpu!.device.queue.onSubmittedWorkDone();
  t = performance.now();
  const measured = made.measureBounds(2);
  ms.bounds = performance.now() - t;
  const box = await measured;
  made.setCage(prepared.cage.positions); // the first frame runs (and times) the subdivision pass
  return { surface: made, box };
}

const loadingBox = $<HTMLDivElement>('loading');
const loadingBar = $<HTMLProgressElement>('loading-bar');

/** The progress bar's state is set at once; the page shows it at the next animation frame (reports can come faster than frames). */
let progressShown = true;

/** The progress bar: the stage's name and its percentage, the bar at the whole load's fraction; null hides it. */
function showProgress(p: { model: string; stage: string; fraction: number } | null): void {
  // The bar never goes back within a load (a baked plan's stages come in another order).
  const was = state.progress && p && state.progress.model === p.model ? state.progress.overall : 0;
  state.progress = p && { ...p, overall: Math.max(was, overall(p.stage, p.fraction)) };
  if (progressShown) {
    progressShown = false;
    requestAnimationFrame(paintProgress);
  }
}

function paintProgress(): void {
  progressShown = true;
  const p = state.progress;
  loadingBox.hidden = p === null;
  if (!p) return;
  $('loading-stage').textContent = `${p.model}: ${STAGES[p.stage]?.label ?? p.stage}`;
  $('loading-percent').textContent = `${Math.round(100 * p.fraction)} %`;
  loadingBar.value = p.overall;
}

/** Stops the load in progress (its worker is terminated); the model on screen stays. */
function cancelLoad(): void {
  if (!state.loading) return;
  loadSeq++;
  running?.cancel();
  running = null;
  state.loading = false;
  state.cancelled++;
  showProgress(null);
  progress('Loading cancelled: the model on screen stays.');
  if (model) picker.value = model.key;
}

/**
 * Opens a model: the bytes (or cage) go to a loader worker, which parses, plans and compiles
 * the descent with progress reports; the result is uploaded here. A load started while one
 * runs cancels it. On any error the model on screen stays and the error shows.
 */
async function load(name: string, key: string, read: () => Promise<LoadSource> | LoadSource): Promise<boolean> {
  if (state.loading) {
    running?.cancel();
    running = null;
    state.cancelled++;
  }
  const seq = ++loadSeq;
  const stale = () => seq !== loadSeq;
  state.loading = true;
  progress('');
  showProgress({ model: name, stage: 'parse', fraction: 0 });
  try {
    const source = await read();
    if (stale()) return false;
    const chunkPoints = pointsPerBinding(gpu!.device.limits);
    const job = startLoad({ name, source, chunkPoints }, (stage, fraction) => {
      if (!stale()) showProgress({ model: name, stage, fraction });
    });
    running = job;
    const got = await job.done;
    if (stale()) return false;
    running = null;
    showProgress({ model: name, stage: 'upload', fraction: 0 });
    await paint();
    if (stale()) return false;
    const prepared: SurfacePlan = {
      cage: got.cage,
      plan: got.plan,
      descent: got.descent,
      uv: got.uv,
      nonQuads: got.nonQuads,
      ms: { plan: got.ms.plan ?? 0, descent: got.ms.descent ?? 0, uv: (got.ms.uv ?? 0) + (got.ms['uv descent'] ?? 0) },
    };
    if (got.parts) cageParts.set(got.cage, got.parts);
    const ms = { worker: got.ms, surface: 0, bounds: 0, install: 0 };
    const made = await createSurface(prepared, got.tables, ms);
    if (stale() || lost) {
      made.surface.destroy();
      return false;
    }
    const t = performance.now();
    installModel({ name, key, cage: got.cage, prepared, tables: got.tables, box: made.box }, made, true);
    ms.install = performance.now() - t;
    state.loadMs = ms;
    clearError();
    state.baked = got.baked;
    state.loads++;
    return true;
  } catch (e) {
    if (e instanceof LoadCancelled) return false;
    if (!stale() && !lost) {
      showError(`Could not open ${name}: ${describe(e)}`);
      if (model) picker.value = model.key;
    }
    return false;
  } finally {
    if (!stale()) {
      state.loading = false;
      running = null;
      showProgress(null);
    }
  }
}

function installModel(m: Model, made: { surface: GpuSurface }, frame: boolean): void {
  surface?.destroy();
  surface = made.surface;
  splitSurface?.destroy();
  splitSurface = null;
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
  gpu!.cage.setCage(m.cage);
  gpu!.timer?.reset();
  gpu!.splitTimer?.reset();
  // K must be even on cages with triangles or n-gons (their ptex faces get K/2).
  segmentsInput.min = m.prepared.nonQuads ? '2' : '1';
  segmentsInput.step = m.prepared.nonQuads ? '2' : '1';
  if (m.prepared.nonQuads && Number(segmentsInput.value) % 2) segmentsInput.value = String(Number(segmentsInput.value) + 1);
  settingsChanged();
  if (frame) frameModel();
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
  if (location.protocol === 'file:') return; // opened from disk (the single-file build): nothing to list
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

async function fetchMesh(path: string, name: string): Promise<LoadSource> {
  const r = await fetch(new URL(`meshes/${path}`, document.baseURI));
  if (!r.ok) throw new CcError('io', `HTTP ${r.status} ${r.statusText}`, { file: name });
  return { bytes: await r.arrayBuffer() };
}

function pick(key: string): void {
  const label = picker.selectedOptions[0]?.textContent ?? key;
  if (key.startsWith('builtin:')) void load(key.slice(8), key, () => ({ cage: BUILTIN_CAGES[key.slice(8)]!() }));
  else if (key.startsWith('mesh:')) {
    const name = key.slice(5).split('/').pop()!;
    void load(name, key, () => fetchMesh(key.slice(5), name));
  } else if (opened.has(key)) {
    const file = opened.get(key)!;
    void load(label, key, async () => ({ bytes: await file.arrayBuffer() }));
  }
}

let openedGroup: HTMLOptGroupElement | null = null;
let openedCount = 0;

/** Mesh prims of cages read from USD (for the GLB's one mesh per prim). */
const cageParts = new WeakMap<Cage, CagePart[]>();

/** A local OBJ or USD file, or a baked .ccplan (file dialog or drop): on success it joins the picker under "Opened". */
async function openFile(file: File): Promise<void> {
  const key = `local:${++openedCount}`;
  const ok = await load(file.name, key, async () => ({ bytes: await file.arrayBuffer() }));
  if (!ok) return;
  opened.set(key, file);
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
/** The same for the split view's second surface. */
let splitCageChanged = false;
let animated = new Float64Array(0);
let pendingSize: { width: number; height: number } | null = null;
let lastDrawn = 0;
let frameMs: number | null = null;
/** Adaptive: the settings of the last encode whose triangle count is not read back yet, and the surface (and split pane) it was drawn on. */
let adaptiveUnread: (Stats & { from: GpuSurface; pane: number | null }) | null = null;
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
    splitSurface?.setCage(model.cage.positions);
    gpu?.cage.update(model.cage.positions);
    cageChanged = true;
    splitCageChanged = true;
  }
  document.body.classList.toggle('split', settings.split);
  if (was.split !== settings.split) {
    state.panes = [];
    lastOverlay = -Infinity; // the pane labels now
    frameModel(); // the panes' aspect differs from the whole canvas's
  }
  dirty = true;
}

/** Canvas pixels left of the split view's panes: the open panel's column on a wide window (none on a narrow one). */
function splitInset(width: number): number {
  if (!$<HTMLDetailsElement>('panel-details').open || innerWidth < 900) return 0;
  const right = $('panel').getBoundingClientRect().right + 12;
  return Math.min(Math.round(right * (width / Math.max(1, canvas.clientWidth))), Math.floor(width / 2));
}

/** The panes of a frame in canvas pixels: the whole canvas, or three equal ones side by side right of the panel (stacked on a tall canvas). */
function paneRects(width: number, height: number, split: boolean): { x: number; y: number; w: number; h: number }[] {
  if (!split) return [{ x: 0, y: 0, w: width, h: height }];
  const inset = splitInset(width);
  if (width - inset >= height) {
    const w = Math.max(1, Math.floor((width - inset) / 3));
    return [0, 1, 2].map((i) => ({ x: inset + i * w, y: 0, w, h: height }));
  }
  const h = Math.max(1, Math.floor(height / 3));
  return [0, 1, 2].map((i) => ({ x: 0, y: i * h, w: width, h }));
}

/** Frames the model for the pane size (Reset view, f, a new model, the split view toggled). */
function frameModel(): void {
  if (!model) return;
  const { width, height } = canvasSize();
  const r = paneRects(width, height, settings.split)[0]!;
  orbit.frame(model.box, r.w, r.h);
}

/** The frame's multisampled colour and depth targets at the canvas size (remade when it changes). */
function frameTargets(g: Gpu, width: number, height: number): { msaa: GPUTexture; depth: GPUTexture } {
  const t = g.targets;
  if (t && t.msaa.width === width && t.msaa.height === height) return t;
  t?.msaa.destroy();
  t?.depth.destroy();
  const size = { width, height };
  const sampleCount = SurfaceRenderer.sampleCount;
  g.targets = {
    msaa: g.device.createTexture({
      label: 'viewer msaa colour',
      size,
      format: g.format,
      sampleCount,
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
    }),
    depth: g.device.createTexture({
      label: 'viewer depth',
      size,
      format: SurfaceRenderer.depthFormat,
      sampleCount,
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
    }),
  };
  return g.targets;
}

/** Bytes of GPU memory held: the surfaces' buffers, the frame's targets (4 samples of colour and depth), the cage lines. */
function gpuBytes(): number {
  const t = gpu?.targets;
  const targets = t ? 2 * 4 * SurfaceRenderer.sampleCount * t.msaa.width * t.msaa.height : 0;
  return (surface?.mesh.bufferBytes() ?? 0) + (splitSurface?.mesh.bufferBytes() ?? 0) + targets + (gpu?.cage.bufferBytes ?? 0);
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
  const { device, renderers, cage, timer, splitTimer } = gpu;
  if (pendingSize) {
    canvas.width = pendingSize.width;
    canvas.height = pendingSize.height;
    pendingSize = null;
  }
  dirty = false;
  const width = canvas.width;
  const height = canvas.height;
  const split = settings.split;
  if (split && !splitSurface) {
    splitSurface = new GpuSurface(device, model.prepared, { gpu: { tables: model.tables } });
    splitCageChanged = true;
  }
  if (settings.animate) {
    const p = wobble(model, now);
    surface.setCage(p);
    splitSurface?.setCage(p);
    cage.update(p);
    cageChanged = true;
    splitCageChanged = true;
  }
  const rects = paneRects(width, height, split);
  // Every pane has the same size: one camera and one matrix for all.
  const pw = rects[0]!.w;
  const ph = rects[0]!.h;
  const camera = orbit.camera(pw, ph);
  const vp = viewProjection(camera, pw, ph);
  const encoder = device.createCommandEncoder({ label: 'viewer frame' });
  // Displacement (GPU): the surface's GpuDisplacement moves the output after the UV cage's pass at
  // the same K (fixed), or measures factors and culls on the displaced surface (adaptive).
  const displace = settings.displace && surface.hasUVs && displacementSource !== null && displacementFor(model, settings);
  const textured = settings.color === 'uv' || settings.color === 'texture';
  const fixed = split || settings.mode === 'fixed';
  // The first surface: fixed K (or adaptive in the single view); the split view's adaptive pane is the second.
  const timestampWrites = timer?.begin(now);
  let tessellated = true;
  // The triangles' codes only where a pane reads them: a wireframe (the split view's are), the 'regions' and 'factors' colours.
  const triangleInfo = split || settings.wireframe || settings.color === 'regions' || settings.color === 'factors';
  if (fixed) {
    // Textured modes: the UV cage through its own passes at the same K.
    // Hard edges shaded hard: the normal cage's passes and weld where the cage has any (GpuSurface hardEdges).
    const r = surface.encode(encoder, {
      segments: settings.segments,
      timestampWrites,
      uvs: textured,
      displace,
      triangleInfo,
      hardEdges: true,
    });
    tessellated = r.segments > 0;
    if (!split) adaptiveUnread = null;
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
    const adaptiveSettings = {
      viewProjection: vp,
      eye: camera.eye,
      width: pw,
      height: ph,
      errorPx: settings.errorPx,
      timestampWrites,
      triangleInfo,
    };
    state.drawnDisplaced = surface.encodeAdaptive(encoder, adaptiveSettings, { displace }).displaced;
    const info = { model: model.name, mode: 'adaptive' as const, errorPx: settings.errorPx, vertices: 0, triangles: 0 };
    adaptiveUnread = { ...info, from: surface, pane: null };
  }
  let splitStamps: ReturnType<PassTimer['begin']>;
  if (split && splitSurface) {
    // The same camera and target error as the single adaptive view; no displacement here.
    splitStamps = splitTimer?.begin(now);
    const adaptiveSettings = {
      viewProjection: vp,
      eye: camera.eye,
      width: pw,
      height: ph,
      errorPx: settings.errorPx,
      timestampWrites: splitStamps,
      triangleInfo,
    };
    splitSurface.encodeAdaptive(encoder, adaptiveSettings, { displace: false });
    const info = { model: model.name, mode: 'adaptive' as const, errorPx: settings.errorPx, vertices: 0, triangles: 0 };
    adaptiveUnread = { ...info, from: splitSurface, pane: 1 };
  }
  // Adaptive: no UVs on the GPU (the factors come from the positions' pass), so textured modes draw shaded.
  const colorOf = (b: { uvs?: GPUBuffer }): ColorMode => (textured && !b.uvs ? 'shaded' : settings.color);
  // Fixed K: the hard-edged output's vertices and indices (the mesh's own where nothing splits);
  // adaptive frames draw one normal per position (their split normals would need the CPU each frame).
  const hard = fixed && surface.normalCage.split ? surface.hardEdgeBuffers : null;
  state.drawnSplitNormals = hard !== null;
  const first = hard ? { ...surface.buffers, vertices: hard.vertices, indices: hard.indices } : surface.buffers;
  const draws: { buffers: typeof first; wireframe: boolean; colorMode: ColorMode }[] = split
    ? [
        { buffers: first, wireframe: true, colorMode: colorOf(first) },
        { buffers: splitSurface!.buffers, wireframe: true, colorMode: colorOf(splitSurface!.buffers) },
        { buffers: splitSurface!.buffers, wireframe: false, colorMode: colorOf(splitSurface!.buffers) },
      ]
    : [{ buffers: first, wireframe: settings.wireframe, colorMode: colorOf(first) }];
  state.drawnColor = draws[draws.length - 1]!.colorMode;
  // One multisampled pass over the canvas, a viewport per pane; the cage tested against each pane's depth.
  const targets = frameTargets(gpu, width, height);
  const pass = encoder.beginRenderPass({
    label: 'viewer frame',
    colorAttachments: [
      {
        view: targets.msaa.createView(),
        resolveTarget: gpu.context.getCurrentTexture().createView(),
        clearValue: { r: 1, g: 1, b: 1, a: 1 },
        loadOp: 'clear',
        storeOp: 'discard',
      },
    ],
    depthStencilAttachment: { view: targets.depth.createView(), depthClearValue: 1, depthLoadOp: 'clear', depthStoreOp: 'discard' },
  });
  draws.forEach((d, i) => {
    const r = rects[i]!;
    pass.setViewport(r.x, r.y, r.w, r.h, 0, 1);
    pass.setScissorRect(r.x, r.y, r.w, r.h);
    renderers[i]!.encodeDraw(pass, d.buffers, { camera }, { wireframe: d.wireframe, colorMode: d.colorMode, width: pw, height: ph });
    if (settings.cage) cage.draw(pass, vp);
  });
  pass.end();
  timer?.resolve(encoder);
  if (split) splitTimer?.resolve(encoder);
  device.queue.submit([encoder.finish()]);
  const redraw = () => (lastOverlay = -Infinity);
  timer?.read(cageChanged, tessellated, redraw);
  if (split) splitTimer?.read(splitCageChanged, true, redraw);
  cageChanged = false;
  if (split) splitCageChanged = false;
  inFlight = true;
  const done = () => {
    inFlight = false;
    state.frames++;
  };
  device.queue.onSubmittedWorkDone().then(done, done);
  frameMs = lastDrawn && now - lastDrawn < 1000 ? (frameMs ?? now - lastDrawn) * 0.8 + (now - lastDrawn) * 0.2 : frameMs;
  lastDrawn = now;
  state.camera = camera;
  state.width = pw;
  state.height = ph;
  const paneOf = (kind: PaneState['kind'], i: number, t: PassTimer | null | undefined, triangles: number | null): PaneState => ({
    kind,
    x: rects[i]!.x,
    width: rects[i]!.w,
    triangles,
    subdivisionMs: t?.subdivisionMs ?? null,
    tessellationMs: t?.tessellationMs ?? null,
  });
  state.panes = split
    ? [
        paneOf('fixed', 0, timer, state.stats?.triangles ?? null),
        paneOf('adaptive', 1, splitTimer, state.panes[1]?.triangles ?? null),
        paneOf('shaded', 2, splitTimer, state.panes[1]?.triangles ?? null),
      ]
    : [];
}

/** Adaptive output sizes are known only on the GPU: read back at most 4 times a second, never waited on. */
function readAdaptiveStats(now: number): void {
  if (!adaptiveUnread || statsReading || lost || !surface || now - lastStatsRead < 250) return;
  const { from: sub, pane, ...info } = adaptiveUnread;
  adaptiveUnread = null;
  statsReading = true;
  lastStatsRead = now;
  // The copy is recorded now, after the frame that encoded `info`: it reads that frame's totals.
  sub.readStats().then(
    (s) => {
      statsReading = false;
      const triangles = s.overflow ? 0 : s.triangles;
      if (pane !== null) {
        if (sub === splitSurface && state.panes.length === 3) for (const p of [1, 2]) state.panes[p]!.triangles = triangles;
        lastOverlay = -Infinity;
      } else if (sub === surface) state.stats = { ...info, vertices: s.vertices, triangles, overflow: s.overflow };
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
  // Triangles the tessellation pass writes per GPU millisecond (the last sample's).
  const tess = timer?.tessellationMs ?? null;
  $('stat-rate').textContent = !timer
    ? 'n/a (no timestamp-query)'
    : s && !s.overflow && tess !== null && tess > 0
      ? `${fmt(Math.round(s.triangles / tess))}`
      : '—';
  state.gpuBytes = gpuBytes();
  $('stat-memory').textContent = `${(state.gpuBytes / 2 ** 20).toFixed(1)} MiB`;
  drawPlot(now);
  updatePaneLabels();
}

let plotContext: CanvasRenderingContext2D | null = null;

/**
 * The rolling plot: each pass's GPU times over the last HISTORY_MS (the first surface's, or both
 * in the split view, dashed), all scaled to the largest. Two lanes, subdivision above and
 * tessellation below, so that neither line hides the other when the passes take about as long.
 */
function drawPlot(now: number): void {
  const plot = $<HTMLCanvasElement>('plot');
  // A CPU-backed canvas: drawing it never waits on the GPU process (busy with the surface's work).
  plotContext ??= plot.getContext('2d', { willReadFrequently: true });
  const g = plotContext;
  const timers = [gpu?.timer, settings.split ? gpu?.splitTimer : null].filter((t): t is PassTimer => !!t);
  if (!g) return;
  const { width: W, height: H } = plot;
  g.clearRect(0, 0, W, H);
  g.fillStyle = '#f3f5f8';
  g.fillRect(0, 0, W, H);
  let max = 0;
  let samples = 0;
  const points = { subdivision: 0, tessellation: 0 };
  for (const t of timers) {
    for (const h of t.history) {
      if (h.t < now - HISTORY_MS) continue;
      samples++;
      if (h.subdivisionMs !== null) points.subdivision++;
      if (h.tessellationMs !== null) points.tessellation++;
      max = Math.max(max, h.subdivisionMs ?? 0, h.tessellationMs ?? 0);
    }
  }
  state.plotSamples = samples;
  state.plotPoints = points;
  $('plot-scale').textContent = timers.length === 0 ? 'n/a (no timestamp-query)' : samples ? `top ${formatMs(max)}` : 'no samples yet';
  const lane = H / 2;
  g.fillStyle = '#dde2ea';
  g.fillRect(0, Math.floor(lane), W, 1);
  if (!samples || max <= 0) return;
  const x = (t: number) => W - ((now - t) / HISTORY_MS) * W;
  timers.forEach((t, k) => {
    for (const [key, colour, bottom] of [
      ['subdivisionMs', '#d9731a', lane],
      ['tessellationMs', '#1a5fd6', H],
    ] as const) {
      const y = (ms: number) => bottom - 2 - (ms / max) * (lane - 5);
      g.strokeStyle = colour;
      g.fillStyle = colour;
      g.setLineDash(k ? [3, 2] : []);
      g.beginPath();
      let started = false;
      for (const h of t.history) {
        const v = h[key];
        if (v === null || h.t < now - HISTORY_MS) continue;
        if (started) g.lineTo(x(h.t), y(v));
        else g.moveTo(x(h.t), y(v));
        started = true;
        g.fillRect(x(h.t) - 1, y(v) - 1, 2, 2);
      }
      g.stroke();
    }
  });
}

/** The split view's labels over each pane: what it is, its triangles and its passes' GPU times. */
function updatePaneLabels(): void {
  const box = $('panes');
  const timers = [gpu?.timer, gpu?.splitTimer, gpu?.splitTimer];
  if (!settings.split || state.panes.length !== 3) {
    box.replaceChildren();
    return;
  }
  const scale = canvas.clientWidth / Math.max(1, canvas.width);
  const fmt = (n: number | null) => (n === null ? '…' : n.toLocaleString('en-US'));
  const labels = state.panes.map((p, i) => {
    const t = timers[i];
    p.subdivisionMs = t?.subdivisionMs ?? null;
    p.tessellationMs = t?.tessellationMs ?? null;
    const what =
      p.kind === 'fixed'
        ? `Fixed K = ${state.stats?.segmentsUsed ?? settings.segments}`
        : p.kind === 'adaptive'
          ? `Adaptive ${settings.errorPx.toFixed(1)} px`
          : `${settings.color === 'shaded' ? 'Shaded' : settings.color} (adaptive)`;
    const times = !t ? 'no GPU times' : `subdiv ${formatMs(p.subdivisionMs)} · tess ${formatMs(p.tessellationMs)}`;
    const div = document.createElement('div');
    div.className = `pane-label ${p.kind}`;
    div.style.left = `${p.x * scale}px`;
    div.style.width = `${p.width * scale}px`;
    const head = document.createElement('strong');
    head.textContent = what;
    div.append(head, ` ${fmt(p.triangles)} triangles`, document.createElement('br'), times);
    return div;
  });
  box.replaceChildren(...labels);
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
  const details = $<HTMLDetailsElement>('panel-details');
  if (matchMedia('(max-width: 560px)').matches) details.open = false;
  // The split view's panes start right of the open panel.
  details.addEventListener('toggle', () => {
    if (settings.split) frameModel();
    dirty = true;
  });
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
  $('reset').addEventListener('click', frameModel);
  $('cancel').addEventListener('click', cancelLoad);
  $('help-open').addEventListener('click', () => toggleHelp(true));
  $('help-close').addEventListener('click', () => toggleHelp(false));
  window.addEventListener('keydown', shortcut);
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

/** Shows or hides the keyboard help (focus goes to its Close button, and back to the canvas). */
function toggleHelp(show = $('help').hidden): void {
  const help = $('help');
  help.hidden = !show;
  if (show) $('help-close').focus();
  else canvas.focus();
}

/**
 * Keys for the common toggles: w wireframe, a adaptive / fixed, c cage, s split view, f frame,
 * ? help, Esc closes the help. Not while typing into a field or with a modifier held.
 */
function shortcut(e: KeyboardEvent): void {
  if (e.ctrlKey || e.metaKey || e.altKey || e.defaultPrevented) return;
  const t = e.target;
  if (
    t instanceof HTMLSelectElement ||
    (t instanceof HTMLInputElement && !['checkbox', 'radio', 'range', 'button', 'file'].includes(t.type))
  )
    return;
  const toggle = (id: string) => {
    const box = $<HTMLInputElement>(id);
    box.checked = !box.checked;
    settingsChanged();
  };
  switch (e.key) {
    case 'w':
      toggle('wireframe');
      break;
    case 'c':
      toggle('cage');
      break;
    case 's':
      toggle('split');
      break;
    case 'a': {
      const next = settings.mode === 'adaptive' ? 'fixed' : 'adaptive';
      form.querySelector<HTMLInputElement>(`input[name="mode"][value="${next}"]`)!.checked = true;
      settingsChanged();
      break;
    }
    case 'f':
      frameModel();
      break;
    case '?':
      toggleHelp();
      break;
    case 'Escape':
      if (!$('help').hidden) toggleHelp(false);
      else return;
      break;
    default:
      return;
  }
  e.preventDefault();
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
    $<HTMLDetailsElement>('maps').open = true;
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
    for (const r of gpu?.renderers ?? []) r.setTexture(rgba, width, height);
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
  await load('creased-cube', 'builtin:creased-cube', () => ({ cage: BUILTIN_CAGES['creased-cube']!() }));
}

void main();
