/**
 * What a worker thread of the fast CPU tessellator does, whatever the thread API (Node's
 * worker_threads: src/node/cpuWorker.ts; a browser's Web Worker would post the same messages):
 * `init` brings the plan, its descent and the shared point buffer (the subdivision pass runs
 * once, on the caller's thread, into a SharedArrayBuffer); `job` the offsets of one output and
 * its shared output arrays, or `bounds` the settings of an adaptive factor pass and its shared
 * per-face measurements (tess/factors.ts boundFaces), or `rings` the ring iteration of the
 * subdivision pass (FastRings, into the shared points); `claim` the ranges of faces to write or
 * to measure, or of rings to run: the worker claims them one at a time from a shared counter
 * (Atomics.add, as the caller's thread and the other workers do) until none is left, replying
 * `done` per range. Every face writes only its own output, so the bytes do not depend on which
 * thread wrote which range.
 */
import type { Descent } from '../plan/descent.js';
import type { Plan } from '../plan/plan.js';
import { type AdaptiveSettings, type FaceBounds, boundFaces } from '../tess/factors.js';
import { type TessLayout, tessLayout } from '../tess/uniform.js';
import { FastSurface } from './surface.js';
import { type TessJob, type TessOutput, writeFaces } from './tessellate.js';

export type WorkerRequest =
  | { kind: 'init'; plan: Plan; descent: Descent; points: Float64Array }
  | { kind: 'job'; job: TessJob; out: TessOutput }
  | { kind: 'bounds'; settings: AdaptiveSettings; out: FaceBounds }
  | { kind: 'rings'; from: number; to: number }
  /**
   * Ranges [bounds[c], bounds[c + 1]) for c = Atomics.add(next, 0, 1) while c < bounds.length − 1
   * (`next`: a counter in shared memory, fresh per job, that every thread of the job claims from).
   */
  | { kind: 'claim'; next: Int32Array; bounds: Int32Array };

export type WorkerReply = { kind: 'done'; id: number } | { kind: 'error'; id: number; message: string };

/** A worker's state and its message handler (`reply`: posts to the pool — per claimed range, none for the other messages). */
export function workerHandler(reply: (r: WorkerReply) => void): (m: WorkerRequest) => void {
  let surface: FastSurface | null = null;
  let plan: Plan | null = null;
  let layout: TessLayout | null = null;
  let job: TessJob | null = null;
  let out: TessOutput | null = null;
  let bounds: { settings: AdaptiveSettings; out: FaceBounds } | null = null;
  let rings: { from: number; to: number } | null = null;
  return (m) => {
    if (m.kind === 'init') {
      plan = m.plan;
      surface = new FastSurface(m.plan, m.descent, null, m.points);
      layout = tessLayout(m.plan, m.plan.base);
      return;
    }
    if (m.kind === 'job' || m.kind === 'bounds' || m.kind === 'rings') {
      rings = m.kind === 'rings' ? { from: m.from, to: m.to } : null;
      job = m.kind === 'job' ? m.job : null;
      out = m.kind === 'job' ? m.out : null;
      bounds = m.kind === 'bounds' ? { settings: m.settings, out: m.out } : null;
      surface?.pointsChanged(); // a new frame: the caller may have run setCage on the shared points
      return;
    }
    const chunks = m.bounds.length - 1;
    for (let c = Atomics.add(m.next, 0, 1); c < chunks; c = Atomics.add(m.next, 0, 1)) {
      const start = m.bounds[c]!;
      const end = m.bounds[c + 1]!;
      try {
        if (!surface || !plan || !layout || !((job && out) || bounds || rings)) throw new Error('worker: faces before init and job');
        if (rings) surface.rings.runRings(surface.points, start, end, rings.from, rings.to);
        else if (bounds) boundFaces(plan, plan.base, layout, surface, bounds.settings, start, end, bounds.out);
        else writeFaces(surface, plan, plan.base, layout, job!, start, end, out!);
      } catch (e) {
        reply({ kind: 'error', id: c, message: e instanceof Error ? e.message : String(e) });
        return;
      }
      reply({ kind: 'done', id: c });
    }
  };
}
