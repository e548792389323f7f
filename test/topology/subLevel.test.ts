/**
 * Parts of a level (src/topology/subLevel.ts) and their refinement's global ids
 * (src/refine/childIds.ts), what the plan builder's chunks are made of: the part of all faces is
 * the level itself; a part's faces, and after refining, its children's vertices, name the same
 * global vertices as the whole level's refinement; faceRings grows by vertex-rings.
 */
import { describe, expect, it } from 'vitest';
import { gridCage, torusCage } from '../../src/mesh/builtin.js';
import { childIds, refinedGlobal } from '../../src/refine/childIds.js';
import { refineTopology } from '../../src/refine/refineLevel.js';
import { buildTopology } from '../../src/topology/build.js';
import type { Level } from '../../src/topology/level.js';
import { SubLevelScratch, faceRings, restrictLevel } from '../../src/topology/subLevel.js';

const global0 = (l: Level) => ({
  numVertices: l.numVertices,
  numFaces: l.numFaces,
  numEdges: l.numEdges,
  numCorners: l.faceVertices.length,
  firstCorner: (f: number) => l.faceOffsets[f]!,
});

describe('sub-levels', () => {
  it('the part of every face is the level itself', () => {
    const l = buildTopology(torusCage()).level;
    const part = restrictLevel(
      new SubLevelScratch(l),
      Uint32Array.from({ length: l.numFaces }, (_, i) => i),
    );
    for (const [k, v] of Object.entries(l)) expect((part.level as unknown as Record<string, unknown>)[k], k).toEqual(v);
  });

  it('a refined part names the whole refinement’s vertices, faces in the same order', () => {
    const l0 = buildTopology(gridCage(6)).level;
    const scratch = new SubLevelScratch(l0);
    const vmark = new Uint8Array(l0.numVertices);
    const fmark = new Uint8Array(l0.numFaces);
    const part = restrictLevel(scratch, faceRings(l0, [14], 1, fmark, vmark));
    expect(Array.from(part.faces)).toEqual([7, 8, 9, 13, 14, 15, 19, 20, 21]); // a 6 × 6 grid: face 14 and its 8 neighbours
    const whole1 = refineTopology(l0, 'uniform');
    const s1 = refineTopology(part.level, 'uniform');
    const ids1 = childIds(part.level, part, global0(l0), s1);
    const whole2 = refineTopology(whole1, 'uniform');
    const s2 = refineTopology(s1, 'uniform');
    const ids2 = childIds(s1, ids1, refinedGlobal(global0(l0)), s2);
    for (const [sub, ids, whole] of [
      [s1, ids1, whole1],
      [s2, ids2, whole2],
    ] as const) {
      expect(refinedGlobal(global0(l0)).numVertices).toBe(whole1.numVertices);
      for (let f = 0; f < sub.numFaces; f++) {
        const g = ids.faces[f]!;
        for (let j = 0; j < 4; j++) expect(ids.vertices[sub.faceVertices[4 * f + j]!]).toBe(whole.faceVertices[4 * g + j]);
        for (let j = 0; j < 4; j++) expect(ids.edges[sub.faceEdges[4 * f + j]!]).toBe(whole.faceEdges[4 * g + j]);
      }
      for (let i = 1; i < ids.vertices.length; i++) expect(ids.vertices[i]!).toBeGreaterThan(ids.vertices[i - 1]!);
    }
    expect(fmark.every((x) => x === 0) && vmark.every((x) => x === 0)).toBe(true);
  });

  it('faceRings adds a vertex-ring per step', () => {
    const l0 = buildTopology(gridCage(8)).level;
    const mark = new Uint8Array(l0.numFaces);
    const vmark = new Uint8Array(l0.numVertices);
    expect(faceRings(l0, [27], 0, mark, vmark).length).toBe(1);
    expect(faceRings(l0, [27], 1, mark, vmark).length).toBe(9);
    expect(faceRings(l0, [27], 2, mark, vmark).length).toBe(25);
  });
});
