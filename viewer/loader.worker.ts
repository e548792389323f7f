/**
 * The viewer's loader: parses a file (OBJ, USD, or a baked .ccplan), builds the patch plan and
 * compiles the descent (and the UV channel's) off the main thread, reporting each stage's
 * progress, then posts the result back with its typed arrays transferred. One load at a time:
 * the page terminates the worker to cancel. See loader.ts for the messages.
 */
import {
  type Cage,
  type CagePart,
  CcError,
  FaceKind,
  buildUVPlan,
  compileDescent,
  gpuTables,
  hasUVs,
  loadPlan,
  numFaces,
  planSurface,
  readCage,
} from 'ccsubdiv';
import { type LoadReply, type LoadRequest, type PreparedModel, buffersOf } from './loader.js';

const post = (m: LoadReply, transfer: Transferable[] = []) => (self as unknown as Worker).postMessage(m, transfer);
const progress = (stage: string, fraction: number) => post({ type: 'progress', stage, fraction });

function prepare({ name, source, chunkPoints }: LoadRequest): PreparedModel {
  const ms: Record<string, number> = {};
  let t = performance.now();
  const lap = (stage: string) => {
    const now = performance.now();
    ms[stage] = now - t;
    t = now;
  };
  progress('parse', 0);
  let cage: Cage;
  let parts: CagePart[] | null = null;
  let baked: ReturnType<typeof loadPlan> | null = null;
  if ('cage' in source) cage = source.cage;
  else if (name.toLowerCase().endsWith('.ccplan')) {
    baked = loadPlan(new Uint8Array(source.bytes), { file: name });
    cage = { ...baked.cage, options: baked.plan.options };
  } else {
    const read = readCage(name, new Uint8Array(source.bytes));
    cage = read.cage;
    parts = read.parts;
  }
  if (numFaces(cage) === 0) throw new CcError('parse', 'no faces: nothing to subdivide', { file: name });
  lap('parse');
  progress('parse', 1);
  if (baked) {
    // A baked plan brings its plan and descent: only the GPU tables and a UV channel are made here.
    progress('tables', 0);
    const tables = gpuTables(baked.plan, baked.descent, chunkPoints);
    lap('tables');
    let uv: PreparedModel['uv'] = null;
    if (hasUVs(cage)) {
      const u = buildUVPlan(cage, { file: name, onProgress: (s, f) => progress(`uv ${s}`, f) });
      uv = { ...u, descent: compileDescent(u.plan, { onProgress: (s, f) => progress(`uv ${s}`, f) }) };
      lap('uv');
    }
    const nonQuads = baked.plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon);
    return { cage, plan: baked.plan, descent: baked.descent, tables, uv, nonQuads, baked: true, parts, ms };
  }
  const prepared = planSurface(cage, { file: name, onProgress: progress });
  lap('plan');
  const descent = compileDescent(prepared.plan, { onProgress: progress });
  lap('descent');
  progress('tables', 0);
  const tables = gpuTables(prepared.plan, descent, chunkPoints);
  lap('tables');
  let uv: PreparedModel['uv'] = null;
  if (prepared.uv) {
    const { uv: uvCage, plan } = prepared.uv;
    uv = { uv: uvCage, plan, descent: compileDescent(plan, { onProgress: (s, f) => progress(`uv ${s}`, f) }) };
    lap('uv descent');
  }
  return { cage: prepared.cage, plan: prepared.plan, descent, tables, uv, nonQuads: prepared.nonQuads, baked: false, parts, ms };
}

self.onmessage = (e: MessageEvent<LoadRequest>) => {
  try {
    const model = prepare(e.data);
    post({ type: 'done', model }, buffersOf(model));
  } catch (err) {
    const ccError = err instanceof CcError;
    post({ type: 'error', message: err instanceof Error ? err.message : String(err), ccError });
  }
};
