import { readFileSync } from 'node:fs';
import { test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { compareFVar } from './compare.js';
const S = '/work/shared/meshes/opensubdiv/';
test('try', () => {
  for (const name of (process.env.SHAPES ?? 'catmark_fvar_bound0').split(',')) {
    const file = name.includes('/') ? name : S + name + '.obj';
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    for (const m of (process.env.MODES ?? '0,1,2,3,4,5').split(',').map(Number)) {
      const { row } = compareFVar(name, file, cage, m, 3, 9);
      console.log(name, row.mode, row.maxRefineError.toExponential(1), row.maxLimitError.toExponential(1), row.maxRegularError.toExponential(1), row.ok ? 'ok' : row.problem);
    }
  }
}, 600000);
