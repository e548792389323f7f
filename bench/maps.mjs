// The procedural displacement maps of the displacement benches (bench/displacement.mjs,
// bench/displacement-adaptive.mjs): generated, never fetched. R×R texels, rows top to bottom
// (V = 1 at the top row), the DisplacementMap shape of src/eval/displacement.ts.

const TAU = 2 * Math.PI;

/** Scalar bumps in [0, 1] (mid-level 0.5): ½ + ½ sin(48πU) sin(48πV). */
export function bumps(R) {
  const data = new Float32Array(R * R);
  for (let y = 0; y < R; y++)
    for (let x = 0; x < R; x++) {
      const U = (x + 0.5) / R,
        V = 1 - (y + 0.5) / R;
      data[y * R + x] = 0.5 + 0.5 * Math.sin(24 * TAU * U) * Math.sin(24 * TAU * V);
    }
  return { width: R, height: R, channels: 1, data };
}

/** A tangent-space vector pattern: (½ sin 32πV, ½ sin 32πU, ½ cos 32πU cos 32πV). */
export function swirl(R) {
  const data = new Float32Array(3 * R * R);
  for (let y = 0; y < R; y++)
    for (let x = 0; x < R; x++) {
      const U = (x + 0.5) / R,
        V = 1 - (y + 0.5) / R;
      data.set(
        [0.5 * Math.sin(16 * TAU * V), 0.5 * Math.sin(16 * TAU * U), 0.5 * Math.cos(16 * TAU * U) * Math.cos(16 * TAU * V)],
        3 * (y * R + x),
      );
    }
  return { width: R, height: R, channels: 3, data };
}
