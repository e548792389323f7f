#!/usr/bin/env node
// The fast CPU tessellator (src/cpu/, src/node/cpuThreads.ts) beside OpenSubdiv's
// PatchTable::EvaluateBasis (bench/osd_bench.cpp) at the same thread count and the same number
// of (ptex, u, v) points: uniform at the bench's K and adaptive at 0.5 px (1024×768, framed as
// the CLI frames it). A frame is the subdivision pass (setCage) plus the tessellation; the
// adaptive row also gives the factor pass (tess/factors.ts on the pool's threads) on its own. OpenSubdiv's
// frame is its stencils plus EvaluateBasis at our output vertex count (no triangles, no layout).
// One model per run (results kept in build/cpu-bench.json; the table shows every model kept).
//
// Threads: at most --threads (default every core), as many as CpuThreads picks for the output
// (fewer for small ones), and OpenSubdiv on the same number.
//
// Warm-up: frames until --warmup-ms (default 1000) have passed, at least 3 and at most 100 — a
// JIT-compiled frame reaches its steady speed only after V8 has optimised its functions (a small
// adaptive frame took 10–15 frames, on every worker); OpenSubdiv's side is compiled ahead of time.
// Each of our frames writes into the previous frame's arrays (`into`), as a renderer would.
//
// usage: node bench/cpu.mjs [--model suzanne|bigguy|monsterfrog|imrod] [--threads N] [--min-work W] [--reps R] [--idle-ms MS] [--warmup-ms MS] [--no-doc]
// (--min-work: CpuThreads' minWorkPerThread, to compare thread choices; default the library's)
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { cpus, loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { commitOf, replaceSection } from './doc.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
const opt = (k, d) => {
  const i = argv.indexOf(`--${k}`);
  return i >= 0 ? argv[i + 1] : d;
};
const K_OF = { suzanne: 18, bigguy: 10, monsterfrog: 11, imrod: 6 };
const models = opt('model') ? [opt('model')] : Object.keys(K_OF);
const threads = Number(opt('threads', String(cpus().length)));
const minWork = opt('min-work') === undefined ? undefined : Number(opt('min-work'));
const reps = Number(opt('reps', '7'));
const writeDoc = !argv.includes('--no-doc');
/** Milliseconds idle before each timed frame (ours; OpenSubdiv's frames start a fresh process). */
const IDLE_MS = Number(opt('idle-ms', '50'));
/** Milliseconds of warm-up frames before the timed ones (at least 3 frames, at most 100). */
const WARMUP_MS = Number(opt('warmup-ms', '1000'));

const { parseObj } = await import('../dist/mesh/obj.js');
const { buildPlan } = await import('../dist/plan/plan.js');
const { compileDescent } = await import('../dist/plan/descent.js');
const { CpuThreads } = await import('../dist/node/cpuThreads.js');
const { bounds, frameCamera, viewProjection } = await import('../dist/gpu/camera.js');
const { osdTopologyText } = await import('../dist/node/bench.js');

const osdBin = join(root, 'build', 'osd_bench');
const store = join(root, 'build', 'cpu-bench.json');
const kept = existsSync(store) ? JSON.parse(readFileSync(store, 'utf8')) : {};
const load0 = loadavg()[0];

function osd(cage, points, threads) {
  if (!existsSync(osdBin)) return null;
  const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-cpu-bench-'));
  try {
    const topo = join(dir, 'm.topo');
    writeFileSync(topo, osdTopologyText(cage));
    // One frame per run (after its own warm-up frame), best of `reps` runs: the same statistic as ours.
    let best = null;
    for (let k = 0; k < reps; k++) {
      const r = spawnSync(osdBin, ['evaluate', topo, '--points', String(points), '--threads', String(threads), '--reps', '1'], {
        encoding: 'utf8',
        timeout: 600_000,
      });
      if (r.status !== 0) throw new Error(`osd_bench failed: ${r.stderr}`);
      const j = JSON.parse(r.stdout);
      const frame = {
        ms: j.stencilMs + j.evaluateMs,
        stencilMs: j.stencilMs,
        evaluateMs: j.evaluateMs,
        threads: j.threads,
        points: j.points,
      };
      if (!best || frame.ms < best.ms) best = frame;
    }
    return best;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

for (const name of models) {
  const K = K_OF[name];
  if (!K) throw new Error(`unknown model ${name}`);
  const file = join(root, '..', 'shared', 'meshes', 'models', `${name}.obj`);
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const t = performance.now();
  const plan = buildPlan(cage);
  const descent = compileDescent(plan);
  const setupMs = performance.now() - t;
  // The library's own choice of threads (at most `threads`; fewer for small outputs, where a worker's messages cost more than its work), OpenSubdiv then on as many.
  const pool = new CpuThreads(plan, cage.positions, { descent, threads, ...(minWork === undefined ? {} : { minWorkPerThread: minWork }) });
  const frames = async (fn) => {
    // Warm-up: worker start, then V8's tiers (interpreter, baseline, optimised) on every thread.
    const w0 = performance.now();
    for (let k = 0; k < 100 && (k < 3 || performance.now() - w0 < WARMUP_MS); k++) await fn();
    const ms = [];
    for (let r = 0; r < reps; r++) {
      // An idle gap before each frame, as OpenSubdiv's side has (a fresh process per frame): on a
      // loaded machine the scheduler runs a task that just woke at once, and preempts one that has
      // run for seconds, so back-to-back frames would be timed under a handicap the peer has not.
      await new Promise((resolve) => setTimeout(resolve, IDLE_MS));
      const t0 = performance.now();
      await fn();
      ms.push(performance.now() - t0);
    }
    return Math.min(...ms);
  };
  // Uniform.
  let out;
  const uniformMs = await frames(async () => {
    pool.setCage(cage.positions);
    out = await pool.uniform(K, { into: out });
  });
  const uniform = { K, vertices: out.positions.length / 3, triangles: out.triangles.length / 3, threads: out.threads, ms: uniformMs };
  // Adaptive: framed by the K = 2 surface, as `ccsubdiv tessellate --adaptive`.
  const box = bounds((await pool.uniform(2)).positions);
  const camera = frameCamera(box.min, box.max, 1024, 768);
  const settings = { viewProjection: viewProjection(camera, 1024, 768), eye: camera.eye, width: 1024, height: 768, errorPx: 0.5 };
  let factors;
  const factorMs = await frames(async () => {
    factors = await pool.factors(settings);
  });
  const tessMs = await frames(async () => {
    pool.setCage(cage.positions);
    out = await pool.adaptive(factors, { into: out });
  });
  const adaptive = {
    vertices: out.positions.length / 3,
    triangles: out.triangles.length / 3,
    threads: out.threads,
    ms: tessMs,
    factorMs,
    factorThreads: factors.threads,
  };
  await pool.close();
  const osdUniform = osd(cage, uniform.vertices, uniform.threads);
  const osdAdaptive = osd(cage, adaptive.vertices, adaptive.threads);
  // The row with the factor pass: OpenSubdiv on as many threads as the more of our two stages used.
  const allThreads = Math.max(adaptive.threads, adaptive.factorThreads);
  const osdAdaptiveAll = allThreads === adaptive.threads ? osdAdaptive : osd(cage, adaptive.vertices, allThreads);
  kept[name] = {
    setupMs,
    uniform: { ...uniform, osd: osdUniform },
    adaptive: { ...adaptive, osd: osdAdaptive, osdAll: osdAdaptiveAll },
    date: new Date().toISOString().slice(0, 10),
    commit: commitOf(root),
    load: [load0, loadavg()[0]],
    threadsAsked: threads,
  };
  console.error(
    `bench/cpu: ${name}: uniform ${uniformMs.toFixed(2)} ms, adaptive ${tessMs.toFixed(2)} + factors ${factorMs.toFixed(2)} ms`,
  );
}
mkdirSync(join(root, 'build'), { recursive: true });
writeFileSync(store, `${JSON.stringify(kept, null, 1)}\n`);

const f = (x, d = 2) => (x === null || x === undefined ? '—' : x.toFixed(d));
const n = (x) => Math.round(x).toLocaleString('en-US');
const rows = [];
for (const [name, r] of Object.entries(kept)) {
  for (const mode of ['uniform', 'adaptive']) {
    const m = r[mode];
    const o = m.osd;
    const ours = m.triangles / m.ms;
    const peer = o ? m.triangles / o.ms : null;
    const what = mode === 'uniform' ? `uniform K = ${m.K}` : 'adaptive 0.5 px';
    rows.push(
      `| ${name} | ${what} | ${n(m.triangles)} | ${n(m.vertices)} | ${m.threads} | ${f(m.ms)} | ${f((m.ms * 1e6) / m.vertices, 0)} | ${n(ours)} | ${o ? `${f(o.ms)} (${f(o.stencilMs)} + ${f(o.evaluateMs)})` : '—'} | ${o ? f((o.ms * 1e6) / m.vertices, 0) : '—'} | ${peer ? n(peer) : '—'} | ${peer ? f(ours / peer) : '—'} |`,
    );
    if (mode === 'adaptive') {
      const all = m.ms + m.factorMs;
      const ft = m.factorThreads ?? 1;
      const oa = m.osdAll ?? o;
      const peerAll = oa ? m.triangles / oa.ms : null;
      rows.push(
        `| ${name} | adaptive 0.5 px, with the factor pass (${f(m.factorMs)} ms, ${ft} thread${ft > 1 ? 's' : ''}) | ${n(m.triangles)} | ${n(m.vertices)} | ${Math.max(m.threads, ft)} | ${f(all)} | ${f((all * 1e6) / m.vertices, 0)} | ${n(m.triangles / all)} | ${oa ? f(oa.ms) : '—'} | ${oa ? f((oa.ms * 1e6) / m.vertices, 0) : '—'} | ${peerAll ? n(peerAll) : '—'} | ${peerAll ? f(m.triangles / all / peerAll) : '—'} |`,
      );
    }
  }
}
const first = Object.values(kept)[0];
const table = `Measured ${first?.date ?? ''}, commit ${first?.commit ?? ''}, ${cpus()[0]?.model ?? 'CPU'} × ${cpus().length}, Node ${process.version}, OpenSubdiv 3.5; load average ${Object.values(
  kept,
)
  .map((r) => `${r.load[0].toFixed(1)} → ${r.load[1].toFixed(1)}`)
  .join(
    ', ',
  )} (other jobs on the machine slow both sides alike; ratios are from the same run of each model). Both sides on the same threads (the threads column: at most ${threads}; the CPU tessellator's own choice${minWork === undefined ? '' : ` with minWorkPerThread ${minWork}`} — fewer for outputs under ${(minWork ?? 25_000).toLocaleString('en-US')} vertices + triangles per thread, the caller's thread one of them — and OpenSubdiv on as many); the best of ${reps} frames after a warm-up on both sides (ours: ${WARMUP_MS} ms of frames, at least 3 — V8 optimises a function only after it has run a while, on each worker — each frame writing into the previous frame's arrays as a renderer does; OpenSubdiv's: one frame of compiled code), each of ours after ${IDLE_MS} ms idle as OpenSubdiv's each start a fresh process (on a loaded machine the scheduler preempts a task that has run for seconds, not one that just woke); on a machine this loaded a median moves by ±50 % from run to run; the best frame is the least disturbed one.

| mesh | mode | tris | vertices | threads | ours ms / frame | ours ns / vertex | ours tri/ms | OpenSubdiv ms (stencils + EvaluateBasis) | OpenSubdiv ns / vertex | OpenSubdiv tri/ms | ours / OpenSubdiv |
| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |
${rows.join('\n')}

Ours: \`CpuThreads\` (src/node/cpuThreads.ts, docs/cpu.md) — a frame is the subdivision pass (setCage: plan stencils, descent waves, ring iteration, float64, one thread) and the tessellation (every output vertex's position and normal and every triangle, float64, on the threads shown); the adaptive rows reuse the factors of the framed view (1024×768, 0.5 px), and the second adaptive row adds the factor pass (tess/factors.ts boundFaces on the threads shown in its label, the factors combined on one; its threads column and OpenSubdiv's threads: the more of the two stages'). OpenSubdiv: bench/osd_bench.cpp \`evaluate\` at our output vertex count — stencils (Far::StencilTable::UpdateValues) + PatchMap::FindPatch and PatchTable::EvaluateBasis with position, derivatives and normal per point (float), no triangles, on the same threads. Written by \`bench/cpu.mjs\` (one model per run: \`node bench/cpu.mjs --model bigguy\`).`;
console.log(table);
if (writeDoc) replaceSection(join(root, 'docs', 'benchmarks.md'), 'CPU tessellator vs OpenSubdiv (`bench/cpu.mjs`)', table);
