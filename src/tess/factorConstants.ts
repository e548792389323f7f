/**
 * The adaptive factors' constants, shared by the CPU metric (tess/factors.ts) and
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
 * Factors from bounds (tess/factors.ts boundedFactors): the leaf cells with no control net (inner
 * cells at an extraordinary vertex, split cells clipped at LEAF_CELLS) are estimated from a 3 × 3
 * grid of samples, whose second differences are multiplied by this (ring sectors are bounded on
 * their ring's patches instead). Measured when every cell at an extraordinary vertex was
 * estimated (docs/adaptive.md): 1 left the cube at 1.5–2.6× the target, 1.5 within 1.2×.
 */
export const CELL_SAFETY = 1.5;

/**
 * Where a ring sector's bound stops descending toward its extraordinary vertex (tess/factors.ts
 * ringLeafBound): at the level whose patches have a bound in their own parameters of at most
 * 8ε · RING_STOP, i.e. where the triangles the bound asks for are at least 1/√RING_STOP of a
 * patch across; the levels below are inside those triangles (estimated, not bounded). Measured
 * (200 × 150, 0.5 px, seed 1; meshScreenError / target, triangles): 1 gives
 * `catmark_smoothtris0` 0.72× with 789 k triangles and `catmark_pole360` 0.60× with 1.5 M (the
 * nets' bounds grow like (4λ)^level toward a vertex of valence > 4, and Filip's bound is not
 * tight); 4 gives 0.95× with 133 k and `catmark_fvar_bound3` 0.69× (1: 0.36× with 6× the
 * triangles); 16 leaves `catmark_smoothtris0` at 1.66×.
 */
export const RING_STOP = 4;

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
