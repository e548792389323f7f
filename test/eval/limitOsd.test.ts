/**
 * The limit evaluator (src/eval/limit.ts) against OpenSubdiv on small cages, one per kind of
 * vertex its descent treats apart — valence 3 (the cube), triangles around a valence-4 apex
 * (the pyramid), interior valence 2 (back to back), boundary corners with one face (the flap),
 * a fan of boundary valences, a pole of valence 8, semisharp Chaikin creases, an infinitely
 * sharp corner, a hole — with the conformance test's comparison (test/conformance/compare.ts
 * compareLimit: a 5 × 5 grid per ptex face and 12 samples toward each corner, 2^-1 … 2^-12,
 * positions, normals, du and dv at every sample), which the full conformance set runs at 9 × 9
 * over every shared shape. Fast enough for the mutation runs, whose module lists leave the
 * conformance files out.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { compareLimit } from '../conformance/compare.js';
import { repoRoot } from '../conformance/osdResult.js';
import { mutationSample } from '../helpers.js';

const SHAPES = [
  'catmark_cube.obj',
  'catmark_pyramid.obj',
  'catmark_val2_back2back.obj',
  'catmark_flap.obj',
  'catmark_fan.obj',
  'catmark_pole8.obj',
  'catmark_chaikin2.obj',
  'catmark_cube_corner4.obj',
  'catmark_gregory_test4.obj',
  'catmark_hole_test1.obj',
];

describe('the limit surface of small cages is OpenSubdiv’s (grid and corner samples, P, N, du, dv)', () => {
  // Under `make mutation` (CCSUBDIV_MUTATION=1) five of the ten (test/helpers.ts mutationSample).
  const shapes = mutationSample(SHAPES, [
    'catmark_cube.obj',
    'catmark_pyramid.obj',
    'catmark_flap.obj',
    'catmark_chaikin2.obj',
    'catmark_gregory_test4.obj',
  ]);
  it.each(shapes)(
    '%s',
    (name) => {
      const file = join(repoRoot, '..', 'shared', 'meshes', 'opensubdiv', name);
      const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
      const { row, problems } = compareLimit(`opensubdiv/${name}`, file, cage, 5);
      expect(problems).toEqual([]);
      // The same samples were compared: every one with a surface on both sides or neither.
      expect(row.samples).toBeGreaterThan(0);
      expect(row.normalsChecked).toBeGreaterThan(0);
    },
    120_000,
  );
});
