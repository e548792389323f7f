/**
 * Face-varying cases the shared shapes do not have, generated here and compared with
 * OpenSubdiv in all six modes (compareFVar): a seam through the middle of a grid with a
 * semisharp crease inside one value's span (OpenSubdiv's "dependent sharpness" at the seam
 * vertex in corners-plus1/2), the same with an infinitely sharp crease, and a seam that ends
 * inside the surface (a dart) next to a semisharp crease; and *bowtie* UVs — fans of quads
 * around one vertex whose uv index there follows a pattern (`abab`: index b in two fans
 * separated by a's), closed and open, which OpenSubdiv 3.5 numbers as separate values in some
 * orders and not in others (`cornerSiblings` in src/refine/faceVarying.ts).
 */
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, test } from 'vitest';
import { parseObj } from '../../src/mesh/obj.js';
import { buildUVCage } from '../../src/refine/faceVarying.js';
import { compareFVar } from './compare.js';

const dir = mkdtempSync(join(tmpdir(), 'ccsubdiv-fvar-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** A 4×4 grid of quads; UVs = xy/4, shifted by 0.1 in u right of x = 2 for rows below `seamTo` (a seam up to there). */
function seamGrid(creases: string[], seamTo = 4): string {
  const lines: string[] = [];
  for (let y = 0; y <= 4; y++) for (let x = 0; x <= 4; x++) lines.push(`v ${x} ${y} ${0.1 * Math.sin(x + 2 * y)}`);
  const uv = new Map<string, number>();
  const uvLines: string[] = [];
  const uvOf = (x: number, y: number, right: boolean): number => {
    const shift = right && y <= seamTo && x === 2 ? 0.1 : right && x > 2 ? 0.1 : 0;
    const key = `${x},${y},${shift}`;
    if (!uv.has(key)) {
      uv.set(key, uv.size + 1);
      // Curved along the seam on both sides (linear UVs would make crease and corner rules agree).
      uvLines.push(`vt ${x / 4 + shift + (shift ? 0.03 : 0.01) * y * y} ${y / 4 + 0.02 * x * x}`);
    }
    return uv.get(key)!;
  };
  const faces: string[] = [];
  for (let y = 0; y < 4; y++) {
    for (let x = 0; x < 4; x++) {
      const right = x >= 2 && y < seamTo;
      const c = [
        [x, y],
        [x + 1, y],
        [x + 1, y + 1],
        [x, y + 1],
      ].map(([a, b]) => `${b! * 5 + a! + 1}/${uvOf(a!, b!, right || (x >= 2 && a! > 2))}`);
      faces.push(`f ${c.join(' ')}`);
    }
  }
  return `${[...lines, ...uvLines, ...faces, ...creases].join('\n')}\n`;
}

/**
 * A fan of quads around vertex 1 (closed, or open over 3/4 of a turn), face i in ring order
 * (vertex 1's face order is face order here); the uv index at vertex 1 in face i is letter i of
 * `pattern`. Faces next to each other with the same letter share the uv on their common edge
 * (one span); elsewhere every corner has its own uv (curved, so crease and corner rules differ).
 */
function uvFan(pattern: string, closed: boolean): string {
  const n = pattern.length;
  const nr = closed ? 2 * n : 2 * n + 1;
  const angle = (r: number) => ((closed ? 2 : 1.5) * Math.PI * r) / (closed ? nr : nr - 1);
  const lines = ['v 0 0 0.2'];
  for (let r = 0; r < nr; r++) lines.push(`v ${Math.cos(angle(r))} ${Math.sin(angle(r))} ${0.1 * Math.sin(3 * angle(r))}`);
  const centre: Record<string, string> = { a: '0.5 0.4', b: '0.5 0.6', c: '0.4 0.5' };
  const letters = [...new Set(pattern)];
  for (const l of letters) lines.push(`vt ${centre[l]}`);
  // Runs of one letter (a closed fan's last run joins its first).
  const run: number[] = [];
  for (let i = 0; i < n; i++) run.push(i === 0 ? 0 : pattern[i] === pattern[i - 1] ? run[i - 1]! : run[i - 1]! + 1);
  if (closed && n > 1 && pattern[n - 1] === pattern[0]) for (let i = n - 1; i > 0 && run[i] === run[n - 1]; i--) run[i] = 0;
  const uvOf = new Map<string, number>();
  const faces: string[] = [];
  for (let i = 0; i < n; i++) {
    const c = [`1/${letters.indexOf(pattern[i]!) + 1}`];
    for (const r of [2 * i, 2 * i + 1, (2 * i + 2) % nr]) {
      const key = r % 2 ? `${r}` : `${r}/${run[i]}`;
      if (!uvOf.has(key)) {
        uvOf.set(key, letters.length + uvOf.size + 1);
        lines.push(`vt ${0.5 + 0.4 * Math.cos(angle(r)) + 0.02 * run[i]!} ${0.5 + 0.4 * Math.sin(angle(r)) - 0.01 * run[i]! * run[i]!}`);
      }
      c.push(`${r + 2}/${uvOf.get(key)}`);
    }
    faces.push(`f ${c.join(' ')}`);
  }
  return `${[...lines, ...faces].join('\n')}\n`;
}

const CASES: Record<string, string> = {
  // Vertex (2,2) = 12 has two values; the edge 12–11 (left of it) is semisharp: dependent sharpness in plus1/2.
  'seam-semisharp': seamGrid(['t crease 2/1/0 12 11 2.5']),
  'seam-semisharp-fraction': seamGrid(['t crease 2/1/0 12 11 0.6']),
  'seam-infsharp': seamGrid(['t crease 2/1/0 12 11 10']),
  // The seam stops at (2,2): a dart there, with a semisharp edge at it.
  'dart-semisharp': seamGrid(['t crease 2/1/0 12 7 1.5'], 2),
  // b's second fan is a value of its own (3 values at vertex 1); a is in two fans (a corner).
  'bowtie-abab': uvFan('abab', true),
  'bowtie-abab-open': uvFan('abab', false),
  // The same with two-face fans of b: creases (not corners) in corners-only too.
  'bowtie-abbabb': uvFan('abbabb', true),
  // b's third fan joins its first: that value is in two fans, its second fan on its own.
  'bowtie-ababab': uvFan('ababab', true),
  // No separate value: b's two fans are one value in two fans (a corner).
  'bowtie-abcb': uvFan('abcb', true),
  'bowtie-aabab': uvFan('aabab', true),
};

describe.each(Object.keys(CASES))('%s', (name) => {
  test('all six modes match OpenSubdiv', { timeout: 120_000 }, () => {
    const file = join(dir, `${name}.obj`);
    writeFileSync(file, CASES[name]!);
    const { cage } = parseObj(CASES[name]!, { file });
    expect(cage.faceUVs).toBeDefined();
    // The seam is there (more UV values than vertices); with a semisharp crease inside one span,
    // corners-plus1 gives the other value the dependent vertex sharpness.
    const uv = buildUVCage(cage, { mode: 'corners-plus1' });
    expect(uv.cage.positions.length / 3).toBeGreaterThan(name.startsWith('bowtie') ? cage.positions.length / 3 : 25);
    if (name.startsWith('seam-semisharp'))
      expect(Array.from(uv.cage.cornerSharpness).filter((x) => x > 0 && x < 10).length).toBeGreaterThan(0);
    const failures: string[] = [];
    for (let m = 0; m < 6; m++) {
      const { row, problems } = compareFVar(name, file, cage, m, 3, 9);
      if (problems.length) failures.push(`${row.mode}: ${problems.join('; ')}`);
    }
    expect(failures).toEqual([]);
  });
});
