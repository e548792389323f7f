/**
 * The adaptive factors' two constants, shared by the CPU metric (tess/factors.ts) and
 * adaptive.wgsl (src/gpu/layout.ts hands them to scripts/wgsl.mjs, which declares them in
 * WGSL). A leaf module: no imports, so that the generator can load it without a TypeScript
 * loader.
 */

/**
 * The sampled second differences underestimate the deviation where curvature is concentrated
 * (semisharp creases, extraordinary vertices, silhouettes): measured without it, the largest
 * on-screen error was 1.9–6× the target (docs/adaptive.md). Δ is multiplied by this.
 */
export const ERROR_SAFETY = 4;

/** Samples per side of the grid each ptex face of a face is sampled on for its interior factor. */
export const FACE_GRID = 5;

/**
 * Factors from bounds (tess/factors.ts boundedFactors): the cells that are no stored patch (at
 * an extraordinary vertex: ring sectors, inner cells) are estimated from a 3 × 3 grid of samples,
 * whose second differences are multiplied by this. Measured (docs/adaptive.md): 1 leaves the
 * cube at 1.5–2.6× the target, 1.5 keeps every shape and model within 1.2×.
 */
export const CELL_SAFETY = 1.5;

/**
 * A ring sector of valence 3 is also estimated on the 1/2 and 1/4 of it at its extraordinary
 * vertex (levels 0 … CELL_LEVELS − 1): there the curvature of Catmull-Clark's limit surface grows
 * without bound (its subsubdominant eigenvalue exceeds the square of the subdominant one), so one
 * grid over the whole sector underestimates it.
 */
export const CELL_LEVELS = 3;

/**
 * Levels a ring sector of any other valence is estimated on (1: one grid over the sector; 2: also
 * the ½ of it at its vertex). The curvature stays bounded there, but the second derivatives in
 * the ptex parameters grow toward the vertex (like (2λ)² per halving, λ > ½ the subdominant
 * eigenvalue at valence ≥ 5). Measured (400 × 300, 0.5 px, two seeded cameras): 2 takes
 * `catmark_fvar_bound3` (valence 6) from 2.5× to 1.8× the target and `catmark_gregory_test5`
 * from 1.7× to 1.2×, for 34 % more triangles on Suzanne, 14 % on Big Guy and twice as many on
 * `catmark_bishop` (320 × 240, 1 px), whose errors were within the target already: so 1.
 */
export const RING_LEVELS = 1;

/** Most leaf cells one region's cell tree gives the factor bound (factors.ts cellLeaves, its stack too). */
export const MAX_CELL_LEAVES = 48;

/**
 * The finest leaf cells the factor bound descends to: 1/LEAF_CELLS of a ptex face per side. Below
 * it (the cells down to the plan's level 10 at an extraordinary or feature vertex) a split cell is
 * taken as one leaf and estimated from samples over its whole extent. A segment of the output is
 * never shorter than 1/64 of a face (the largest factor), so its chord error is the curvature at
 * that scale; and the deeper cells' second differences, of samples 2^−11 of a face apart, are
 * float32 rounding noise on the GPU times N² (10⁶ at level 10): `catmark_fan` got factors of 5–7
 * on the GPU where the CPU's float64 gave 1–2.
 */
export const LEAF_CELLS = 64;
