#!/usr/bin/env node
// `make fuzz`: one long fuzz run (test/fuzz/fuzz.test.ts) with a fresh seed, and its tally —
// seed, cases, crashes, hangs, time — appended to the table in docs/robustness.md ("Fuzz
// tally"), with the cumulative count. A crash is a case that ended in anything but a CcError
// (the run fails and fast-check prints the seed and the shrunk case); a hang is a case slower
// than FUZZ_HANG_MS (10 s), or the whole run killed at its wall-clock limit.
//
// usage: node scripts/fuzz.mjs [--runs N] [--no-doc]     (FUZZ_RUNS, FUZZ_SEED also work)
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const argv = process.argv.slice(2);
let runs = Number(process.env.FUZZ_RUNS ?? 20000);
let writeDoc = true;
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '--runs') runs = Number(argv[++i]);
  else if (argv[i] === '--no-doc') writeDoc = false;
}
const seed = process.env.FUZZ_SEED ?? String(((Date.now() ^ (process.pid << 10)) >>> 0) % 2 ** 31);
const tallyFile = join(tmpdir(), `ccsubdiv-fuzz-${process.pid}.json`);
// Wall-clock limit: generous (a loaded machine: 2,000 runs per property took 10 min at load 12
// on 2 cores), so that only a real hang reaches it; FUZZ_WALL_MS overrides it.
const limitMs = Number(process.env.FUZZ_WALL_MS ?? Math.max(6 * 3600_000, 60 * runs));
const t0 = Date.now();
const r = spawnSync('npx', ['vitest', 'run', 'test/fuzz'], {
  cwd: root,
  env: { ...process.env, FUZZ_RUNS: String(runs), FUZZ_SEED: seed, FUZZ_TALLY: tallyFile },
  encoding: 'utf8',
  timeout: limitMs,
  maxBuffer: 64 << 20,
});
const wallMs = Date.now() - t0;
process.stdout.write(r.stdout ?? '');
process.stderr.write(r.stderr ?? '');
const killed = r.signal !== null || r.error?.code === 'ETIMEDOUT';
let tally = null;
if (existsSync(tallyFile)) {
  tally = JSON.parse(readFileSync(tallyFile, 'utf8'));
  rmSync(tallyFile);
}
const cases = tally?.cases ?? 0;
// Crashes as the cases counted them (a failing property stops at its first, then fast-check
// shrinks it); without a tally, a failed run counts as one.
const crashes = tally ? tally.crashes : r.status !== 0 && !killed ? 1 : 0;
const hangs = (tally?.hangs ?? 0) + (killed ? 1 : 0);
// Anything else that failed the run (a test's own time limit, a failed expectation) is noted in the row.
const otherFailure = r.status !== 0 && !killed && crashes === 0 && hangs === 0;
const min = Math.floor(wallMs / 60000),
  sec = Math.round((wallMs % 60000) / 1000);
const perProperty =
  (tally
    ? Object.entries(tally.casesBy)
        .map(([k, v]) => `${k} ${v}`)
        .join(', ')
    : 'no tally (run killed)') + (otherFailure ? '; the run failed otherwise, see its log' : '');
console.log(
  `fuzz: seed ${seed}, ${cases} cases, ${crashes} crashes, ${hangs} hangs, ${min} min ${sec} s (slowest case ${tally?.slowestMs ?? '?'} ms)`,
);

if (writeDoc) {
  const doc = join(root, 'docs', 'robustness.md');
  const text = readFileSync(doc, 'utf8');
  const head = '| date (UTC) | seed | cases | crashes | hangs | time | slowest case | cases by property | cumulative cases |';
  if (!text.includes(head)) throw new Error('docs/robustness.md has no fuzz tally table');
  // The cumulative count: the last row's, plus this run's.
  const rows = text.split('\n').filter((l) => /^\| \d{4}-\d\d-\d\d /.test(l));
  const last = rows.length ? Number(rows[rows.length - 1].split('|').at(-2).trim().replace(/,/g, '')) : 0;
  const fmt = (n) => n.toLocaleString('en-US');
  const row = `| ${new Date().toISOString().slice(0, 16).replace('T', ' ')} | ${seed} | ${fmt(cases)} | ${crashes} | ${hangs} | ${min} min ${sec} s | ${tally?.slowestMs ?? '?'} ms | ${perProperty} (${cpus().length} cores, shared) | ${fmt(last + cases)} |`;
  const lines = text.split('\n');
  let at = lines.indexOf(head) + 2;
  while (at < lines.length && lines[at].startsWith('|')) at++;
  lines.splice(at, 0, row);
  writeFileSync(doc, lines.join('\n'));
  console.log('appended to docs/robustness.md');
}
process.exit(crashes || hangs || otherFailure ? 1 : 0);
