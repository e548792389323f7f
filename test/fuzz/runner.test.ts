/**
 * `make fuzz`'s runner (scripts/fuzz.mjs): the properties run in a worker thread (TypeScript
 * through tsx, test/fuzz/boot.mjs) and the run reports its tally — a few cases, no doc row.
 */
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { expect, it } from 'vitest';

it('scripts/fuzz.mjs runs every property in a worker and reports seed, cases, crashes, hangs', { timeout: 300_000 }, () => {
  const root = fileURLToPath(new URL('../..', import.meta.url));
  const out = execFileSync(process.execPath, ['scripts/fuzz.mjs', '--runs', '8', '--no-doc'], {
    cwd: root,
    env: { ...process.env, FUZZ_SEED: '1234' },
    encoding: 'utf8',
  });
  // 8 cases per property (grids: a quarter, tessellators: a half), all counted by property.
  expect(out).toMatch(/fuzz: seed 1234, 38 cases, 0 crashes, 0 hangs/);
  expect(out).toMatch(/mutated 8, topologies 8, uvs 8, grids 2, odd files 8, tessellators 4/);
});
