import { readFileSync } from 'node:fs';
import { test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { buildUVCage, refineUV, cornerUVs } from '../../src/refine/faceVarying.js';
import { runOsdFVar } from './osdResult.js';
test('dbg', () => {
  const file = '/work/shared/meshes/opensubdiv/catmark_pyramid.obj';
  const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
  const uv = buildUVCage(cage, { mode: 'all' });
  const r = refineUV(uv, 3);
  const o = runOsdFVar(file, 3, 2, 5).fvar;
  for (let l = 1; l <= 3; l++) {
    const a = cornerUVs(r.levels[l]!, r.positions[l]!), b = o.levels[l - 1]!;
    let m = 0, at = -1; for (let i = 0; i < a.length; i++) if (Math.abs(a[i]! - b[i]!) > m) { m = Math.abs(a[i]! - b[i]!); at = i; }
    console.log(l, m, at, a.slice(at - 1, at + 3), b.slice(at - 1, at + 3));
  }
});
