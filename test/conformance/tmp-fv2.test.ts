import { readFileSync } from 'node:fs';
import { test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { runOsdFVar } from './osdResult.js';
import { buildUVPlan } from '../../src/eval/uv.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
test('sanity', () => {
  const file = '/work/shared/meshes/opensubdiv/catmark_fvar_bound1.obj';
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const a = runOsdFVar(file, 1, 9, 0).fvar, b = runOsdFVar(file, 1, 9, 5).fvar;
  let d = 0; for (let i = 0; i < a.uv.length; i++) d = Math.max(d, Math.abs(a.uv[i]! - b.uv[i]!));
  const p0 = buildUVPlan(cage, { mode: 'none' }), p5 = buildUVPlan(cage, { mode: 'all' });
  const e0 = new LimitEvaluator(p0.plan, p0.uv.cage.positions), e5 = new LimitEvaluator(p5.plan, p5.uv.cage.positions);
  const o0 = new Float64Array(12), o5 = new Float64Array(12); let d2 = 0;
  for (let p = 0; p < e0.numPtexFaces; p++) { e0.evaluate(p, 0.3, 0.7, o0); e5.evaluate(p, 0.3, 0.7, o5); d2 = Math.max(d2, Math.abs(o0[0]! - o5[0]!)); }
  console.log('osd none vs all', d, 'ours', d2, 'sharpened', p0.uv.sharpenedValues, buildUVPlan(cage, { mode: 'corners-plus2' }).uv.sharpenedValues);
});
