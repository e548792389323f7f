/**
 * Face-varying cases the shared shapes do not have, generated here and compared with
 * OpenSubdiv in all six modes (compareFVar): a seam through the middle of a grid with a
 * semisharp crease inside one value's span (OpenSubdiv's "dependent sharpness" at the seam
 * vertex in corners-plus1/2), the same with an infinitely sharp crease, and a seam that ends
 * inside the surface (a dart) next to a semisharp crease.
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
      const c = [[x, y], [x + 1, y], [x + 1, y + 1], [x, y + 1]].map(([a, b]) => `${b! * 5 + a! + 1}/${uvOf(a!, b!, right || (x >= 2 && a! > 2))}`);
      faces.push(`f ${c.join(' ')}`);
    }
  }
  return [...lines, ...uvLines, ...faces, ...creases].join('\n') + '\n';
}

const CASES: Record<string, string> = {
  // Vertex (2,2) = 12 has two values; the edge 12–11 (left of it) is semisharp: dependent sharpness in plus1/2.
  'seam-semisharp': seamGrid(['t crease 2/1/0 12 11 2.5']),
  'seam-semisharp-fraction': seamGrid(['t crease 2/1/0 12 11 0.6']),
  'seam-infsharp': seamGrid(['t crease 2/1/0 12 11 10']),
  // The seam stops at (2,2): a dart there, with a semisharp edge at it.
  'dart-semisharp': seamGrid(['t crease 2/1/0 12 7 1.5'], 2),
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
    expect(uv.cage.positions.length / 3).toBeGreaterThan(25);
    if (name.startsWith('seam-semisharp')) expect(Array.from(uv.cage.cornerSharpness).filter((x) => x > 0 && x < 10).length).toBeGreaterThan(0);
    const failures: string[] = [];
    for (let m = 0; m < 6; m++) {
      const { row, problems } = compareFVar(name, file, cage, m, 3, 9);
      if (problems.length) failures.push(`${row.mode}: ${problems.join('; ')}`);
    }
    expect(failures).toEqual([]);
  });
});
