/**
 * Long work says where it is (issue 19): the library's onProgress callbacks (buildPlan,
 * compileDescent, the CPU tessellator) run from 0 to 1 in order, and the CLI's progress line
 * (src/cli/progress.ts) says nothing for work under a second, then one line a second off a
 * terminal and one rewritten line on one.
 */
import { describe, expect, test } from 'vitest';
import { progressLine } from '../../src/cli/progress.js';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { cubeCage } from '../../src/mesh/builtin.js';
import { compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

function recorder() {
  const calls: [string, number][] = [];
  return { calls, onProgress: (stage: string, fraction: number) => calls.push([stage, fraction]) };
}
function expectRising(calls: [string, number][], stage: string) {
  const mine = calls.filter(([s]) => s === stage).map(([, f]) => f);
  expect(mine.length).toBeGreaterThan(1);
  for (let i = 1; i < mine.length; i++) expect(mine[i]!).toBeGreaterThanOrEqual(mine[i - 1]!);
  expect(mine[0]!).toBeGreaterThanOrEqual(0);
  expect(mine[mine.length - 1]).toBe(1);
}

describe('library progress callbacks', () => {
  test('buildPlan, compileDescent and the CPU tessellator report 0 … 1', () => {
    const cage = cubeCage();
    const r = recorder();
    const plan = buildPlan(cage, { onProgress: r.onProgress });
    expectRising(r.calls, 'plan');
    expectRising(r.calls, 'stencils');
    compileDescent(plan, { onProgress: r.onProgress });
    expectRising(r.calls, 'descent');
    new CpuTessellator(plan, cage.positions).uniform(4, { onProgress: r.onProgress });
    expectRising(r.calls, 'tessellate');
    expect(new Set(r.calls.map(([s]) => s))).toEqual(new Set(['plan', 'stencils', 'descent', 'tessellate']));
  });
});

describe('the CLI progress line', () => {
  const fake = (isTTY: boolean) => {
    const written: string[] = [];
    const stream = { isTTY, write: (s: string) => written.push(s) } as unknown as NodeJS.WriteStream;
    let t = 0;
    return { written, stream, now: () => t, at: (ms: number) => (t = ms) };
  };
  test('off a terminal: nothing under a second, then a line a second', () => {
    const f = fake(false);
    const p = progressLine(f.stream, f.now);
    p.report('plan', 0);
    f.at(500);
    p.report('plan', 0.5);
    f.at(900);
    p.report('plan', 1);
    expect(f.written).toEqual([]); // done in under a second: silent
    f.at(1000);
    p.report('tessellate', 0);
    f.at(2100);
    p.report('tessellate', 0.25);
    f.at(2500);
    p.report('tessellate', 0.4); // under a second since the last line
    f.at(3200);
    p.report('tessellate', 0.7);
    p.report('tessellate', 1);
    p.done();
    expect(f.written).toEqual(['ccsubdiv: tessellate 25 %\n', 'ccsubdiv: tessellate 70 %\n', 'ccsubdiv: tessellate 100 %\n']);
  });
  test('on a terminal: one line rewritten in place, cleared at the end', () => {
    const f = fake(true);
    const p = progressLine(f.stream, f.now);
    p.report('descent', 0);
    f.at(1500);
    p.report('descent', 0.5);
    p.report('descent', 1);
    p.done();
    expect(f.written).toEqual(['\rccsubdiv: descent 50 %\x1b[K', '\rccsubdiv: descent 100 %\x1b[K', '\r\x1b[K']);
  });
});
