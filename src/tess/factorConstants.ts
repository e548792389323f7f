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
