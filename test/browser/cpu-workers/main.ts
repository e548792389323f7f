/**
 * The page of test/browser/cpuWorkers.test.ts: the fast CPU tessellator on Web Workers
 * (CpuWorkers, the default worker factory) against the same tessellator on this thread
 * (CpuTessellator), uniform and adaptive, and after a new cage; the result in
 * `window.__cpuWorkers` (FNV-1a hashes of the bytes, so a byte anywhere differs).
 */
import {
  CpuTessellator,
  CpuWorkers,
  type Tessellation,
  bounds,
  buildPlan,
  compileDescent,
  creasedCubeCage,
  frameCamera,
  viewProjection,
} from 'ccsubdiv';

export interface PageResult {
  done: boolean;
  error?: string;
  isolated: boolean;
  threads: number;
  /** Per output: [what, hash on workers, hash on this thread, threads used]. */
  outputs: [string, string, string, number][];
}
const result: PageResult = { done: false, isolated: globalThis.crossOriginIsolated === true, threads: 0, outputs: [] };
(window as unknown as { __cpuWorkers: PageResult }).__cpuWorkers = result;

function hash(t: Tessellation): string {
  let h = 0x811c9dc5;
  for (const a of [t.positions, t.normals, t.triangles]) {
    const b = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
    for (let i = 0; i < b.length; i++) h = Math.imul(h ^ b[i]!, 0x01000193);
  }
  return `${(h >>> 0).toString(16)}:${t.positions.length / 3}v:${t.triangles.length / 3}t`;
}

async function run(): Promise<void> {
  const cage = creasedCubeCage();
  const plan = buildPlan(cage);
  const descent = compileDescent(plan);
  const single = new CpuTessellator(plan, cage.positions, descent);
  const pool = new CpuWorkers(plan, cage.positions, { descent, threads: 3, minWorkPerThread: 0 });
  result.threads = pool.threads;
  const box = bounds(cage.positions);
  const camera = frameCamera(box.min, box.max, 400, 300);
  const factors = single.factors({
    viewProjection: viewProjection(camera, 400, 300),
    eye: camera.eye,
    width: 400,
    height: 300,
    errorPx: 0.5,
  });
  const u = await pool.uniform(8);
  result.outputs.push(['uniform K = 8', hash(u), hash(single.uniform(8)), u.threads]);
  const a = await pool.adaptive(factors);
  result.outputs.push(['adaptive 0.5 px', hash(a), hash(single.adaptive(factors)), a.threads]);
  const moved = cage.positions.map((x, i) => x + 0.05 * Math.sin(3 * i));
  pool.setCage(moved);
  single.setCage(moved);
  const m = await pool.uniform(5);
  result.outputs.push(['moved cage, K = 5', hash(m), hash(single.uniform(5)), m.threads]);
  await pool.close();
}

run()
  .catch((e: unknown) => {
    result.error = e instanceof Error ? `${e.message}\n${e.stack}` : String(e);
  })
  .finally(() => {
    result.done = true;
  });
