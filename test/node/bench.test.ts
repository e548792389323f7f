/**
 * `ccsubdiv bench` smoke test: a tiny model, 2 frames, `--json` parses and has the fields the
 * issue names, with a timing label. Benchmarks are never timed tests: nothing here checks a speed.
 * Runs the built CLI (`make build` first) on the WebGPU adapter of this machine (SwiftShader in CI).
 */
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { cubeCage } from '../../src/mesh/builtin.js';
import { writeObj } from '../../src/mesh/obj.js';
import { benchMarkdown, osdTopologyText, type BenchReport } from '../../src/node/bench.js';
import { NO_GPU } from '../gpu/device.js';

const CLI = fileURLToPath(new URL('../../dist/cli/main.js', import.meta.url));
let tmp = '';
beforeAll(() => {
  if (!existsSync(CLI)) throw new Error(`${CLI} is missing: run \`make build\` first`);
  tmp = mkdtempSync(join(tmpdir(), 'ccsubdiv-bench-'));
  writeFileSync(join(tmp, 'cube.obj'), writeObj(cubeCage()));
});
afterAll(() => {
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

describe.skipIf(NO_GPU)('ccsubdiv bench', () => {
  it('--json: device, date, commit and one result per mode × animated with every field and a timing label', () => {
    const r = spawnSync(
      process.execPath,
      [
        CLI,
        'bench',
        join(tmp, 'cube.obj'),
        '--frames',
        '2',
        '--warmup',
        '1',
        '--segments',
        '4',
        '--mode',
        'both',
        '--json',
        '--osd',
        join(tmp, 'none'),
      ],
      {
        encoding: 'utf8',
        timeout: 120_000,
      },
    );
    expect(r.status, r.stderr).toBe(0);
    const report = JSON.parse(r.stdout) as BenchReport;
    expect(typeof report.device).toBe('string');
    expect(report.date).toMatch(/^\d{4}-\d{2}-\d{2}$/);
    expect(typeof report.commit).toBe('string');
    expect(report.results).toHaveLength(4);
    for (const x of report.results) {
      expect(x.mesh).toBe('cube');
      expect(['fixed', 'adaptive']).toContain(x.mode);
      expect(typeof x.animated).toBe('boolean');
      expect(x.outputTris).toBeGreaterThan(0);
      for (const k of ['subdivisionMs', 'tessellationMs', 'triPerMs', 'limitFraction'] as const) expect(typeof x[k]).toBe('number');
      expect(['timestamp', 'wall']).toContain(x.timing);
    }
    const fixed = report.results.find((x) => x.mode === 'fixed' && x.animated)!;
    expect(fixed.outputTris).toBe(6 * 2 * 4 * 4); // six quads, K = 4
    // What each pass writes: 24 bytes a vertex, 12 a triangle (no triangleInfo asked for, either mode).
    for (const x of report.results) {
      expect(x.outputBytes).toBe(24 * x.outputVertices + 12 * x.outputTris);
      expect(x.nsPerVertex).toBeCloseTo((1e6 * x.tessellationMs) / x.outputVertices, 9);
    }
    expect(report.limits).toHaveLength(1);
    // The OpenSubdiv binary is missing here (--osd points nowhere): said so; our CPU evaluator still runs.
    expect(report.skipped.some((s) => s.includes('OpenSubdiv'))).toBe(true);
    expect(report.peers.map((p) => p.peer)).toEqual(['ccsubdiv-cpu', 'ccsubdiv-fast-cpu']);
    // --mode both: adaptive against the smallest K at least as accurate, timed in the same run.
    expect(report.matches.map((x) => x.animated).sort()).toEqual([false, true]);
    for (const x of report.matches) {
      expect(x.segments).toBeGreaterThan(0);
      expect(x.fixedMaxPx).toBeLessThanOrEqual(x.adaptiveMaxPx);
      expect(x.fixedTris).toBe(6 * 2 * x.segments! * x.segments!);
      expect(x.ratio).toBeCloseTo(x.adaptiveMs / x.fixedMs, 9);
    }
    const md = benchMarkdown(report);
    expect(md).toContain('| cube | fixed K=4 | yes |');
    expect(md).toContain('| adaptive / fixed |');
    expect(md).toContain('| of write kernel | ns/vertex | write kernel ns/vertex |');
    expect(md).toContain(report.device);
  }, 150_000); // the child's own limit is 120 s: a loaded machine takes over a minute

  it('--wall: the wall-clock fallback (devices without timestamp queries) is labelled so', () => {
    const r = spawnSync(
      process.execPath,
      [
        CLI,
        'bench',
        join(tmp, 'cube.obj'),
        '--frames',
        '2',
        '--warmup',
        '0',
        '--segments',
        '2',
        '--mode',
        'fixed',
        '--wall',
        '--no-peers',
        '--json',
      ],
      {
        encoding: 'utf8',
        timeout: 120_000,
      },
    );
    expect(r.status, r.stderr).toBe(0);
    const report = JSON.parse(r.stdout) as BenchReport;
    expect(report.results.map((x) => [x.animated, x.timing])).toEqual([
      [true, 'wall'],
      [false, 'wall'],
    ]);
    expect(report.limits[0]!.timing).toBe('wall');
    expect(report.peers).toEqual([]);
  });

  it('bad usage is one line and exit 2', () => {
    const r = spawnSync(process.execPath, [CLI, 'bench', join(tmp, 'cube.obj'), '--mode', 'sideways'], {
      encoding: 'utf8',
      timeout: 20_000,
    });
    expect(r.status).toBe(2);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
  });
});

describe('the OpenSubdiv topology text', () => {
  it('counts, positions, faces, then creases, corners, holes and options', () => {
    const lines = osdTopologyText(cubeCage()).trim().split('\n');
    expect(lines[0]).toBe('8 6');
    expect(lines[9]!.split(' ')[0]).toBe('4');
    expect(lines.at(-1)).toBe('edge-only uniform catmark');
  });
});
