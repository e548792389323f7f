/**
 * Sharpness arithmetic and vertex rules (src/rules/crease.ts), against hand-computed values.
 * The semantics are OpenSubdiv's `Sdc::Crease`; float32 rounding is part of the contract.
 */
import { describe, expect, it } from 'vitest';
import {
  Rule,
  SHARPNESS_INFINITE,
  SHARPNESS_SMOOTH,
  chaikinEdgeSharpnessAtVertex,
  creaseEnds,
  decrementSharpness,
  fractionalWeightAtVertex,
  isInfinite,
  isSemiSharp,
  isSharp,
  isSmooth,
  subdivideEdgeSharpnessAtVertex,
  vertexRule,
} from '../../src/rules/crease.js';

const f32 = Math.fround;
const F = (...s: number[]) => Float32Array.from(s);

describe('sharpness predicates', () => {
  it('classify smooth, semisharp and infinite values at the thresholds', () => {
    expect(SHARPNESS_SMOOTH).toBe(0);
    expect(SHARPNESS_INFINITE).toBe(10);
    expect([isSmooth(0), isSmooth(-1), isSmooth(0.001)]).toEqual([true, true, false]);
    expect([isSharp(0), isSharp(0.001), isSharp(10)]).toEqual([false, true, true]);
    expect([isInfinite(9.999), isInfinite(10), isInfinite(12)]).toEqual([false, true, true]);
    expect([isSemiSharp(0), isSemiSharp(0.5), isSemiSharp(9.999), isSemiSharp(10)]).toEqual([false, true, true, false]);
  });
});

describe('decrementSharpness (uniform decay)', () => {
  it.each([
    [0, 0],
    [-2, 0],
    [0.5, 0],
    [1, 0], // exactly 1 decays to smooth, not to a tiny positive value
    [1.5, 0.5],
    [2.5, 1.5],
    [9.5, 8.5],
    [10, 10],
    [12, 10], // anything infinite comes out as exactly SHARPNESS_INFINITE
  ])('%f → %f', (s, expected) => {
    expect(decrementSharpness(s)).toBe(expected);
  });

  it('rounds the result to float32', () => {
    const s = f32(1.4);
    // fround(1.4) − 1 is exact in float32 (0.39999997…), and is not fround(0.4).
    expect(decrementSharpness(s)).toBe(f32(s - 1));
    expect(decrementSharpness(s)).toBe(0.3999999761581421);
    expect(decrementSharpness(s)).not.toBe(f32(0.4));
    // A float64 input whose difference is not a float32 gets rounded.
    expect(decrementSharpness(1.1)).toBe(f32(1.1 - 1));
    expect(decrementSharpness(1.1)).not.toBe(1.1 - 1);
  });

  it('reaches smooth after ceil(s) levels for a semisharp s', () => {
    let s = f32(2.7);
    const seq = [s];
    while (isSharp(s)) seq.push((s = decrementSharpness(s)));
    expect(seq.length - 1).toBe(3);
    expect(seq[1]).toBe(f32(f32(2.7) - 1));
  });
});

describe('vertexRule', () => {
  it.each([
    // vertex sharpness, sharp edge count, rule
    [0, 0, Rule.Smooth],
    [0, 1, Rule.Dart],
    [0, 2, Rule.Crease],
    [0, 3, Rule.Corner],
    [0, 7, Rule.Corner],
    [0.25, 0, Rule.Corner], // any sharp vertex is a corner
    [0.25, 2, Rule.Corner],
    [10, 1, Rule.Corner],
    [-1, 2, Rule.Crease], // negative vertex sharpness is smooth
  ])('vertex %f with %i sharp edges', (vs, n, rule) => {
    expect(vertexRule(vs, n)).toBe(rule);
  });

  it('uses the bit values of Sdc::Crease::Rule', () => {
    expect(Rule).toEqual({ Unknown: 0, Smooth: 1, Dart: 2, Crease: 4, Corner: 8 });
  });
});

describe('chaikinEdgeSharpnessAtVertex', () => {
  it('two semisharp edges: 3/4 own + 1/4 other − 1', () => {
    // 0.75·2 + 0.25·4 − 1 = 1.5, and for the other edge 0.75·4 + 0.25·2 − 1 = 2.5.
    expect(chaikinEdgeSharpnessAtVertex(2, F(2, 4), 2)).toBe(1.5);
    expect(chaikinEdgeSharpnessAtVertex(4, F(2, 4), 2)).toBe(2.5);
  });

  it('ignores smooth and infinitely sharp edges in the average', () => {
    expect(chaikinEdgeSharpnessAtVertex(2, F(0, 2, 10, 4, 0), 5)).toBe(1.5);
  });

  it('averages over all other semisharp edges', () => {
    // Edge 1 with others 2 and 3: average 2.5; 0.75 + 0.625 − 1 = 0.375.
    expect(chaikinEdgeSharpnessAtVertex(1, F(1, 2, 3), 3)).toBe(0.375);
  });

  it('rounds each step to float32', () => {
    const a = f32(1.3);
    const b = f32(2.9);
    const avg = f32(f32(f32(a + b) - a) / 1);
    const expected = f32(f32(f32(0.75 * a) + f32(0.25 * avg)) - 1);
    expect(chaikinEdgeSharpnessAtVertex(a, F(a, b), 2)).toBe(expected);
  });

  it('a single semisharp edge at the vertex decays as uniform', () => {
    expect(chaikinEdgeSharpnessAtVertex(2, F(2, 0, 10), 3)).toBe(1);
    expect(chaikinEdgeSharpnessAtVertex(2.5, F(2.5), 1)).toBe(1.5);
    expect(chaikinEdgeSharpnessAtVertex(0.5, F(0.5, 0), 2)).toBe(0);
  });

  it('infinite stays infinite and smooth stays smooth, whatever the neighbours', () => {
    expect(chaikinEdgeSharpnessAtVertex(10, F(10, 2, 4), 3)).toBe(10);
    expect(chaikinEdgeSharpnessAtVertex(0, F(0, 2, 4), 3)).toBe(0);
  });

  it('clamps results at or below zero to smooth', () => {
    // 0.75·0.5 + 0.25·0.5 − 1 = −0.5 → 0; 0.75·1 + 0.25·1 − 1 = 0 → 0.
    expect(chaikinEdgeSharpnessAtVertex(0.5, F(0.5, 0.5), 2)).toBe(0);
    expect(chaikinEdgeSharpnessAtVertex(1, F(1, 1), 2)).toBe(0);
  });

  it('only reads the first incidentCount entries', () => {
    expect(chaikinEdgeSharpnessAtVertex(2, F(2, 4, 8, 8), 2)).toBe(1.5);
  });

  it('subdivideEdgeSharpnessAtVertex dispatches on the creasing method', () => {
    expect(subdivideEdgeSharpnessAtVertex(true, 2, F(2, 4), 2)).toBe(1.5);
    expect(subdivideEdgeSharpnessAtVertex(false, 2, F(2, 4), 2)).toBe(1);
  });
});

describe('fractionalWeightAtVertex', () => {
  const none = F();

  it('is 0 when nothing becomes smooth', () => {
    expect(fractionalWeightAtVertex(false, 0, 0, F(0, 2, 10, 0), F(0, 1, 10, 0), 4)).toBe(0);
    expect(fractionalWeightAtVertex(false, 2, 1, none, none, 0)).toBe(0);
  });

  it('uniform: edges with 0 < s ≤ 1 and a vertex going sharp → smooth are averaged', () => {
    // Vertex 0.5 (→ 0), edges 0.25 and 0.75 (≤ 1); edge 2 (> 1), 0 and 10 do not count:
    // (0.5 + 0.25 + 0.75) / 3 = 0.5.
    expect(fractionalWeightAtVertex(false, 0.5, 0, F(0.25, 2, 0, 0.75, 10), none, 5)).toBe(0.5);
    // Exactly 1 counts.
    expect(fractionalWeightAtVertex(false, 0, 0, F(1, 0.5, 3), none, 3)).toBe(0.75);
    // A vertex that stays sharp does not count.
    expect(fractionalWeightAtVertex(false, 2, 1, F(0.4), none, 1)).toBe(f32(0.4));
  });

  it('uniform ignores the child edge sharpness', () => {
    const p = F(0.25, 0.75, 3);
    expect(fractionalWeightAtVertex(false, 0, 0, p, F(9, 9, 9), 3)).toBe(0.5);
    expect(fractionalWeightAtVertex(false, 0, 0, p, F(0, 0, 0), 3)).toBe(0.5);
  });

  it('clamps the weight to 1', () => {
    // Inconsistent on purpose (a vertex of sharpness 3 cannot decay to 0 in one step): the
    // average 3 is clamped.
    expect(fractionalWeightAtVertex(false, 3, 0, none, none, 0)).toBe(1);
    // Chaikin: an edge of 1.2 whose child became smooth (its neighbours are weak).
    expect(fractionalWeightAtVertex(true, 0, 0, F(f32(1.2)), F(0), 1)).toBe(1);
  });

  it('chaikin: an edge counts when its child is smooth, whatever its own sharpness', () => {
    // Parent 0.25 → child 0 counts; parent 0.5 → child 0.25 does not (still sharp), although
    // uniform decay would count it (0.5 ≤ 1).
    expect(fractionalWeightAtVertex(true, 0, 0, F(0.5, 0.25, 0), F(0.25, 0, 0), 3)).toBe(0.25);
    expect(fractionalWeightAtVertex(true, 0, 0, F(0.5, 0.25), F(0.25, 0.1), 2)).toBe(0);
    expect(fractionalWeightAtVertex(true, 0.5, 0, F(0.75), F(0), 1)).toBe(f32(1.25 / 2));
  });

  it('sums in float32', () => {
    const a = f32(0.1);
    const b = f32(0.7);
    expect(fractionalWeightAtVertex(false, 0, 0, F(a, b), none, 2)).toBe(f32(f32(a + b) / 2));
  });
});

describe('creaseEnds', () => {
  const ends = (s: number[]) => {
    const out = new Int32Array(2);
    creaseEnds(Float32Array.from(s), s.length, out);
    return Array.from(out);
  };

  it('finds the first and the last sharp edge', () => {
    expect(ends([0, 10, 0, 2, 0])).toEqual([1, 3]);
    expect(ends([10, 0, 0, 10])).toEqual([0, 3]);
    expect(ends([0, 0, 0.5, 0.5])).toEqual([2, 3]);
  });

  it('a single sharp edge is both ends', () => {
    expect(ends([0, 0, 3, 0])).toEqual([2, 2]);
    expect(ends([3, 0, 0])).toEqual([0, 0]);
    expect(ends([0, 0, 3])).toEqual([2, 2]);
  });

  it('only reads edgeCount entries', () => {
    const out = new Int32Array(2);
    creaseEnds(Float32Array.from([0, 1, 0, 0, 5]), 3, out);
    expect(Array.from(out)).toEqual([1, 1]);
  });
});
