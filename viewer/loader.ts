/**
 * What the loader worker (loader.worker.ts) is asked and answers, and the main thread's side of
 * it: `startLoad` runs one load in a worker and settles with the prepared model, its typed
 * arrays transferred (not copied) back; `cancel()` terminates the worker at once (the next
 * load starts a new one; a finished load leaves its worker for the next).
 * Vite bundles the worker (one classic script) and inlines it (`?worker&inline`: a Blob URL),
 * so the same code runs from the static site and from the single-file build opened from disk.
 */
import type { Cage, CagePart, Descent, GpuTables, Plan, SurfacePlan } from 'ccsubdiv';
import LoaderWorker from './loader.worker.ts?worker&inline';

/** What to open: a file's bytes (OBJ, USD, .ccplan: the worker picks by name) or a ready cage. */
export type LoadSource = { bytes: ArrayBuffer } | { cage: Cage };

export interface LoadRequest {
  name: string;
  source: LoadSource;
  /** The device's points per storage binding (pointsPerBinding): the GPU tables are built for it. */
  chunkPoints: number;
}

/** The CPU half of the model, as the worker prepared it. */
export interface PreparedModel {
  cage: Cage;
  plan: Plan;
  descent: Descent;
  /** The mesh's plan table and stencil rows, built for the request's chunkPoints (the upload only copies them). */
  tables: GpuTables;
  uv: SurfacePlan['uv'];
  nonQuads: boolean;
  /** From a .ccplan: the plan and descent were read, not built. */
  baked: boolean;
  /** USD Mesh prims (for the GLB's one mesh per prim); null for OBJ and plans. */
  parts: CagePart[] | null;
  /** Worker milliseconds per stage. */
  ms: Record<string, number>;
}

export type LoadReply =
  | { type: 'progress'; stage: string; fraction: number }
  | { type: 'done'; model: PreparedModel }
  | { type: 'error'; message: string; ccError: boolean };

/** The stages in order, with their share of the bar (rough worker time on Imrod) and what the bar says. */
export const STAGES: Record<string, { at: number; share: number; label: string }> = {};
(
  [
    ['parse', 0.05, 'Reading the file'],
    ['plan', 0.15, 'Building the patch plan'],
    ['stencils', 0.1, 'Building the stencils'],
    ['uv plan', 0.08, 'Planning the UV layout'],
    ['uv stencils', 0.04, 'Building the UV stencils'],
    ['descent', 0.3, 'Compiling the subdivision tables'],
    ['tables', 0.03, 'Laying out the GPU tables'],
    ['uv descent', 0.15, 'Compiling the UV tables'],
    ['upload', 0.1, 'Uploading to the GPU'],
  ] as const
).reduce((at, [stage, share, label]) => {
  STAGES[stage] = { at, share, label };
  return at + share;
}, 0);

/** Overall fraction of a load at `fraction` through `stage`. */
export function overall(stage: string, fraction: number): number {
  const s = STAGES[stage];
  return s ? Math.min(1, s.at + s.share * Math.min(1, Math.max(0, fraction))) : 0;
}

/** Every distinct ArrayBuffer under `value` (typed arrays in plain objects and arrays): the transfer list. */
export function buffersOf(value: unknown, out = new Set<ArrayBuffer>()): ArrayBuffer[] {
  if (ArrayBuffer.isView(value)) {
    if (value.buffer instanceof ArrayBuffer) out.add(value.buffer);
  } else if (value && typeof value === 'object') {
    for (const v of Object.values(value)) buffersOf(v, out);
  }
  return [...out];
}

export class LoadCancelled extends Error {
  constructor() {
    super('cancelled');
  }
}

export interface RunningLoad {
  /** Settles with the model, or rejects: a LoadCancelled, or an Error whose `ccError` says it is the library's message. */
  done: Promise<PreparedModel>;
  cancel(): void;
}

/** A worker whose last load finished: the next load reuses it (its compiled code is warm). */
let idle: Worker | null = null;

/** Starts one load in a worker (the idle one, else a new one); `onProgress` hears its stages. */
export function startLoad(request: LoadRequest, onProgress: (stage: string, fraction: number) => void): RunningLoad {
  const worker = idle ?? new LoaderWorker();
  idle = null;
  let settle: { resolve: (m: PreparedModel) => void; reject: (e: unknown) => void } | null = null;
  const done = new Promise<PreparedModel>((resolve, reject) => (settle = { resolve, reject }));
  /** Done with this load: the worker goes back to idle (a finished load) or is terminated (cancelled, failed). */
  const finish = (keep: boolean) => {
    settle = null;
    worker.onmessage = null;
    worker.onerror = null;
    if (keep && !idle) idle = worker;
    else worker.terminate();
  };
  worker.onmessage = (e: MessageEvent<LoadReply>) => {
    const m = e.data;
    if (!settle) return;
    if (m.type === 'progress') onProgress(m.stage, m.fraction);
    else if (m.type === 'done') {
      settle.resolve(m.model);
      finish(true);
    } else {
      settle.reject(Object.assign(new Error(m.message), { ccError: m.ccError }));
      finish(true); // a bad file: the worker itself is fine
    }
  };
  worker.onerror = (e) => {
    e.preventDefault();
    settle?.reject(new Error(`the loader worker failed: ${e.message || 'it could not start'}`));
    finish(false);
  };
  const transfer = 'bytes' in request.source ? [request.source.bytes] : [];
  worker.postMessage(request, transfer);
  return {
    done,
    cancel() {
      if (!settle) return;
      settle.reject(new LoadCancelled());
      finish(false); // terminated at once, mid-work
    },
  };
}
