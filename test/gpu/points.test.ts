/**
 * The point buffer's ring layout on the CPU (src/gpu/points.ts): the ring iteration's
 * workgroups take whole rings, cover every sector thread once, stay within a chunk's run of
 * threads, and know their deepest step.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, test } from 'vitest';
import { ringLayout, ringWorkgroups } from '../../src/gpu/points.js';
import { parseObj } from '../../src/mesh/obj.js';
import { RING_STRIDE, compileDescent, ringPointCount } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');

describe('ringWorkgroups', () => {
  // catmark_bishop: rings of 7 and of 3 blocks (the last workgroups step less than the first); catmark_pole360: a ring of valence 360.
  test.each(['catmark_bishop.obj', 'catmark_pole360.obj'])(
    '%s: whole rings, every thread once, in its chunk, the deepest step known',
    (name) => {
      const file = join(shapes, name);
      const plan = buildPlan(parseObj(readFileSync(file, 'utf8'), { file }).cage);
      const d = compileDescent(plan);
      // One chunk; then a third of the points per chunk (no less than the largest ring).
      let largest = 0;
      for (let r = 0; r < d.rings.length / RING_STRIDE; r++)
        largest = Math.max(largest, ringPointCount(d.rings[RING_STRIDE * r]!, d.rings[RING_STRIDE * r + 2]!));
      const total = plan.numBaseVertices + d.ringPointBase + d.numRingPoints;
      for (const chunkPoints of [1 << 26, Math.max(largest, Math.ceil(total / 3))]) {
        const layout = ringLayout(d, plan.numBaseVertices, chunkPoints);
        const W = ringWorkgroups(d, layout);
        const G = W.groups.length / 4;
        expect(W.groupBegin.length).toBe(layout.threadBegin.length);
        expect(W.groupBegin[W.groupBegin.length - 1]).toBe(G);
        let next = 0;
        let deepest = 0;
        for (let k = 0; k + 1 < W.groupBegin.length; k++) {
          for (let g = W.groupBegin[k]!; g < W.groupBegin[k + 1]!; g++) {
            const [begin, end, steps] = [W.groups[4 * g]!, W.groups[4 * g + 1]!, W.groups[4 * g + 2]!];
            expect(begin).toBe(next); // every thread once, in order
            expect(begin >= layout.threadBegin[k]! && end <= layout.threadBegin[k + 1]!).toBe(true);
            let most = 0;
            const rings = new Set<number>();
            for (let th = begin; th < end; th++) rings.add(d.ringThreads[th]!);
            for (const r of rings) {
              // Whole rings: its first sector thread and all n in the group.
              expect(d.rings[RING_STRIDE * r + 5]! >= begin && d.rings[RING_STRIDE * r + 5]! + d.rings[RING_STRIDE * r]! <= end).toBe(true);
              most = Math.max(most, d.rings[RING_STRIDE * r + 2]! - 1);
            }
            expect(end - begin <= 64 || rings.size === 1).toBe(true);
            expect(steps).toBe(most);
            deepest = Math.max(deepest, steps);
            next = end;
          }
        }
        expect(next).toBe(d.ringThreads.length);
        expect(W.maxSteps).toBe(deepest);
        expect(W.maxSteps).toBe(d.ringStepThreads.length);
        if (chunkPoints < 1 << 26 && name === 'catmark_bishop.obj') expect(W.groupBegin.length - 1).toBeGreaterThan(1);
      }
      // A ring over 64 sectors, in a group of its own.
      if (name === 'catmark_pole360.obj')
        expect(Array.from({ length: d.rings.length / RING_STRIDE }, (_, r) => d.rings[RING_STRIDE * r]!).some((n) => n > 64)).toBe(true);
    },
  );
});
