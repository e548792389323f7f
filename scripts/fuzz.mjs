#!/usr/bin/env node
// `make fuzz`: one long fuzz run of the properties in test/fuzz/properties.ts with a fresh seed,
// and its tally — seed, cases, crashes, hangs, time — appended to the table in
// docs/robustness.md ("Fuzz tally"), with the cumulative count.
//
// The cases run in worker threads (test/fuzz/worker.ts, TypeScript through tsx): no test runner
// and no process per case. One worker by default — the machine is shared — `--workers N` (or
// FUZZ_WORKERS) splits every property's cases over N threads, each with its own seed (seed + i).
// A crash is a case that ended in anything but a CcError (fast-check's report — seed, path,
// shrunk case — is printed; that property stops, the others go on); a hang is a case slower than
// FUZZ_HANG_MS (10 s), or one that never returns: the watchdog stops a worker whose case count
// has not moved for FUZZ_STALL_MS (5 min) and names the case it was in. Ctrl-C or SIGTERM stops
// the run and still writes the tally of the cases done.
//
// usage: node scripts/fuzz.mjs [--runs N] [--workers N] [--no-doc]   (FUZZ_RUNS, FUZZ_SEED, FUZZ_WORKERS)
import { readFileSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
let runs = Number(process.env.FUZZ_RUNS ?? 20000);
let workers = Number(process.env.FUZZ_WORKERS ?? 1);
let writeDoc = true;
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--runs') runs = Number(argv[++i]);
  else if (argv[i] === '--workers') workers = Number(argv[++i]);
  else if (argv[i] === '--no-doc') writeDoc = false;
}
if (!(runs > 0) || !(workers >= 1)) throw new Error('usage: node scripts/fuzz.mjs [--runs N] [--workers N] [--no-doc]');
const seed = Number(process.env.FUZZ_SEED ?? ((Date.now() ^ (process.pid << 10)) >>> 0) % 2 ** 31);
const stallMs = Number(process.env.FUZZ_STALL_MS ?? 300_000);
const load0 = loadavg()[0];
const t0 = Date.now();

// Per worker: its last tally, its progress words (property, case, cases started), and how it ended.
const state = Array.from({ length: workers }, (_, i) => ({
  seed: (seed + i) % 2 ** 31,
  tally: null,
  words: new Int32Array(new SharedArrayBuffer(12)),
  lastCount: -1,
  lastMove: Date.now(),
  crashes: [],
  hung: null,
  ended: false,
}));
const propertyNames = [];
let finished = 0;
let resolveAll;
const allDone = new Promise((r) => {
  resolveAll = r;
});
const threads = state.map((s, i) => {
  const w = new Worker(join(root, 'test/fuzz/boot.mjs'), {
    workerData: {
      module: new URL('../test/fuzz/worker.ts', import.meta.url).href,
      seed: s.seed,
      runs: Math.ceil(runs / workers),
      long: true,
      progress: s.words.buffer,
    },
  });
  w.on('message', (m) => {
    if (m.type === 'crash') {
      s.crashes.push(m);
      console.error(`\nfuzz: CRASH in property '${m.property}' (worker ${i}, seed ${s.seed}):\n${m.message}\n`);
    }
    s.tally = m;
    for (const k of Object.keys(m.casesBy)) if (!propertyNames.includes(k)) propertyNames.push(k);
    if (m.type === 'done') end(i);
  });
  w.on('error', (e) => {
    // An exception outside any case (the worker itself failed): a crash of the run.
    s.crashes.push({ property: '(worker)', message: String(e?.stack ?? e) });
    console.error(`fuzz: worker ${i} failed: ${e?.stack ?? e}`);
    end(i);
  });
  w.on('exit', () => end(i));
  return w;
});
function end(i) {
  if (state[i].ended) return;
  state[i].ended = true;
  if (++finished === workers) resolveAll();
}

// Watchdog: a worker whose case count has not moved for stallMs is in a case that hangs.
const watchdog = setInterval(() => {
  const now = Date.now();
  state.forEach((s, i) => {
    if (s.ended) return;
    const count = Atomics.load(s.words, 2);
    if (count !== s.lastCount) {
      s.lastCount = count;
      s.lastMove = now;
      return;
    }
    if (now - s.lastMove < stallMs) return;
    s.hung = `worker ${i} (seed ${s.seed}) stuck ${Math.round((now - s.lastMove) / 1000)} s in case #${Atomics.load(s.words, 1)} of property ${Atomics.load(s.words, 0)}`;
    console.error(`fuzz: HANG: ${s.hung}`);
    threads[i].terminate();
    end(i);
  });
}, 1000);

let interrupted = false;
for (const sig of ['SIGINT', 'SIGTERM']) {
  process.on(sig, () => {
    interrupted = true;
    console.error(`fuzz: ${sig}: stopping, writing the tally of the cases done`);
    for (const w of threads) w.terminate();
    for (let i = 0; i < workers; i++) end(i);
  });
}
// Progress on the terminal (not in the doc): cases so far, every 30 s.
const ticker = setInterval(() => {
  const started = state.reduce((n, s) => n + Atomics.load(s.words, 2), 0);
  const sec = (Date.now() - t0) / 1000;
  console.log(`fuzz: ${started} cases in ${sec.toFixed(0)} s (${(started / sec).toFixed(0)}/s)`);
}, 30_000);

await allDone;
clearInterval(watchdog);
clearInterval(ticker);
const wallMs = Date.now() - t0;

const sum = (f) => state.reduce((n, s) => n + f(s), 0);
// Cases: those the tallies counted; a worker stopped by the watchdog or a signal also did the
// cases it started after its last tally (its progress words), less the one it hung in.
const cases = sum((s) => Math.max(s.tally?.cases ?? 0, Atomics.load(s.words, 2) - (s.hung ? 1 : 0)));
const crashes = sum((s) => s.crashes.length);
const hangs = sum((s) => (s.tally?.hangs ?? 0) + (s.hung ? 1 : 0));
const slowest = state.reduce((best, s) => (s.tally && s.tally.slowestMs > (best?.slowestMs ?? -1) ? s.tally : best), null);
const casesBy = {};
const msBy = {};
const outcomes = {};
for (const s of state) {
  for (const [k, v] of Object.entries(s.tally?.msBy ?? {})) msBy[k] = (msBy[k] ?? 0) + v;
  for (const [k, v] of Object.entries(s.tally?.casesBy ?? {})) casesBy[k] = (casesBy[k] ?? 0) + v;
  for (const [k, v] of Object.entries(s.tally?.outcomes ?? {})) outcomes[k] = (outcomes[k] ?? 0) + v;
}
const min = Math.floor(wallMs / 60000),
  sec = Math.round((wallMs % 60000) / 1000);
const rate = cases / (wallMs / 1000);
const notes = [
  `${workers} worker${workers > 1 ? 's' : ''}, ${rate.toFixed(0)} cases/s, load ${load0.toFixed(1)} at start on ${cpus().length} cores`,
  ...state.filter((s) => s.hung).map((s) => `hang: ${s.hung}`),
  ...state.flatMap((s) => s.crashes.map((c) => `crash in ${c.property} (seed ${s.seed})`)),
  ...(interrupted ? ['stopped by a signal: the cases done are counted'] : []),
];
const perProperty = `${Object.entries(casesBy)
  .map(([k, v]) => `${k} ${v}`)
  .join(', ')} (${notes.join('; ')})`;
console.log(`fuzz: cases by property: ${perProperty}`);
console.log(
  `fuzz: ms per case by property: ${Object.entries(msBy)
    .map(([k, v]) => `${k} ${(v / casesBy[k]).toFixed(2)}`)
    .join(', ')}`,
);
console.log(
  `fuzz: seed ${seed}, ${cases} cases, ${crashes} crashes, ${hangs} hangs, ${min} min ${sec} s, ${rate.toFixed(0)} cases/s (slowest case ${Math.round(slowest?.slowestMs ?? 0)} ms: ${slowest?.slowest ?? '?'}), outcomes ${JSON.stringify(outcomes)}`,
);

if (writeDoc && cases > 0) {
  const doc = join(root, 'docs', 'robustness.md');
  const text = readFileSync(doc, 'utf8');
  const head = '| date (UTC) | seed | cases | crashes | hangs | time | slowest case | cases by property | cumulative cases |';
  if (!text.includes(head)) throw new Error('docs/robustness.md has no fuzz tally table');
  // The cumulative count: the last row's, plus this run's.
  const rows = text.split('\n').filter((l) => /^\| \d{4}-\d\d-\d\d /.test(l));
  const last = rows.length ? Number(rows[rows.length - 1].split('|').at(-2).trim().replace(/,/g, '')) : 0;
  const fmt = (n) => n.toLocaleString('en-US');
  const row = `| ${new Date().toISOString().slice(0, 16).replace('T', ' ')} | ${seed} | ${fmt(cases)} | ${crashes} | ${hangs} | ${min} min ${sec} s | ${Math.round(slowest?.slowestMs ?? 0)} ms | ${perProperty} | ${fmt(last + cases)} |`;
  const lines = text.split('\n');
  let at = lines.indexOf(head) + 2;
  while (at < lines.length && lines[at].startsWith('|')) at++;
  lines.splice(at, 0, row);
  writeFileSync(doc, lines.join('\n'));
  console.log('appended to docs/robustness.md');
}
process.exit(crashes || hangs ? 1 : 0);
