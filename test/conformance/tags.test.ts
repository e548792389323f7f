/**
 * Tags that name nothing, against OpenSubdiv's regression harness (build/osd_harness): where the
 * harness warns and goes on (a crease on a vertex pair that is no edge, a corner on a vertex that
 * does not exist, a tag without indices), we give one warning naming the tag's line and refine to
 * OpenSubdiv's result for the same file (compareRefine: topology, sharpness, positions); where the
 * harness refuses the file (a crease or hole index out of range, value counts that do not add up,
 * an odd number of crease indices), so do we, naming the line.
 */
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { CcError } from '../../src/mesh/errors.js';
import { parseObj } from '../../src/mesh/obj.js';
import { compareRefine } from './compare.js';
import { runOsdRefine } from './osdResult.js';

// A 3×1 strip of quads with a raised middle (so that sharpness changes positions), 8 vertices.
const STRIP = 'v 0 0 0\nv 1 0 0.5\nv 2 0 0.5\nv 3 0 0\nv 0 1 0\nv 1 1 0.5\nv 2 1 0.5\nv 3 1 0\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\n';
const TAG_LINE = 12; // the first line after STRIP's 11

const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-tags-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

function fileWith(name: string, tags: string): string {
  const path = join(dir, name);
  writeFileSync(path, STRIP + tags);
  return path;
}

const warned: [string, string, RegExp, { creases: number; corners: number }][] = [
  [
    'crease on two vertices that share no edge',
    't crease 2/1/0 0 2 3\n',
    /^tag 'crease': vertices 0 and 2 share no edge; ignored$/,
    { creases: 0, corners: 0 },
  ],
  [
    'crease on a vertex and itself',
    't crease 2/1/0 1 1 3\n',
    /^tag 'crease': vertices 1 and 1 share no edge; ignored$/,
    { creases: 0, corners: 0 },
  ],
  [
    'crease tag with one real edge and two that are none',
    't crease 6/1/0 1 2 0 6 3 4 4\n',
    /^tag 'crease': 2 vertex pairs share no edge \(0 6, 3 4\); ignored$/,
    { creases: 1, corners: 0 },
  ],
  [
    'corner on a vertex past the last',
    't corner 1/1/0 8 3\n',
    /^tag 'corner': vertex 8 does not exist \(the file has 8 vertices; tag indices are 0-based\); ignored$/,
    { creases: 0, corners: 0 },
  ],
  [
    'corner on a negative vertex, beside a real one',
    't corner 2/1/0 -1 5 3\n',
    /^tag 'corner': vertex -1 does not exist/,
    { creases: 0, corners: 1 },
  ],
  ['crease tag without vertex pairs', 't crease 0/1/0 3\n', /^tag 'crease' names no vertex pairs; ignored$/, { creases: 0, corners: 0 }],
  ['corner tag without vertices', 't corner 0/1/0 3\n', /^tag 'corner' names no vertices; ignored$/, { creases: 0, corners: 0 }],
  ['hole tag without faces', 't hole 0/0/0\n', /^tag 'hole' names no faces; ignored$/, { creases: 0, corners: 0 }],
];

describe("tags that name nothing: one located warning, and OpenSubdiv's result", () => {
  test.each(warned)('%s', (name, tags, message, kept) => {
    const file = fileWith(`${name.replace(/\W+/g, '-')}.obj`, tags);
    const { cage, warnings } = parseObj(STRIP + tags, { file });
    expect(warnings).toHaveLength(1);
    expect(warnings[0]!.line).toBe(TAG_LINE);
    expect(warnings[0]!.message).toMatch(message);
    expect(cage.creaseSharpness.length).toBe(kept.creases);
    expect(cage.cornerSharpness.length).toBe(kept.corners);
    // The harness goes on too, and refines to what we refine to.
    const { problems } = compareRefine(name, file, cage, 2, cage.options.boundary);
    expect(problems).toEqual([]);
  });
});

const refused: [string, string, RegExp][] = [
  ['crease on a vertex past the last', 't crease 2/1/0 0 8 3\n', /vertex index 8 is out of range/],
  ['crease on a negative vertex', 't crease 2/1/0 -1 0 3\n', /vertex index -1 is out of range/],
  ['hole on a face past the last', 't hole 1/0/0 3\n', /face index 3 is out of range/],
  ['crease with an odd number of indices', 't crease 3/1/0 0 1 2 3\n', /odd/],
  ['a tag with fewer values than its counts announce', 't crease 2/1/0 0 1\n', /announce 3 values, found 2/],
  ['a tag with more values than its counts announce', 't corner 1/1/0 0 3 4\n', /announce 2 values, found 3/],
  ['corner with two sharpness values for three vertices', 't corner 3/2/0 0 1 2 3 4\n', /expected 1 sharpness or one per vertex/],
];

describe("tags OpenSubdiv's harness refuses: an error naming the line", () => {
  test.each(refused)('%s', (name, tags, message) => {
    const file = fileWith(`refused-${name.replace(/\W+/g, '-')}.obj`, tags);
    const e = (() => {
      try {
        parseObj(STRIP + tags, { file });
      } catch (err) {
        return err;
      }
      return null;
    })();
    expect(e).toBeInstanceOf(CcError);
    expect((e as CcError).kind).toBe('parse');
    expect((e as CcError).location).toEqual({ file, line: TAG_LINE });
    expect((e as CcError).message).toMatch(message);
    expect(() => runOsdRefine(file, 1)).toThrow(new RegExp(`${TAG_LINE}`));
  });
});
