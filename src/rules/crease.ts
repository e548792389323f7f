/**
 * Semisharp creasing: sharpness values, their decay under subdivision and the vertex rules
 * they select. Semantics follow OpenSubdiv's `Sdc::Crease` (DeRose, Kass, Truong,
 * "Subdivision Surfaces in Character Animation", SIGGRAPH 1998, for the semisharp rules;
 * Chaikin decay as in RenderMan/OpenSubdiv).
 *
 * Sharpness is float32 throughout, as in OpenSubdiv: every arithmetic step here is rounded
 * with `Math.fround` so that the decayed values and the fractional weights are bit-identical
 * to the reference, which matters where a value lands exactly on 0 or 1.
 */

export const SHARPNESS_SMOOTH = 0;
export const SHARPNESS_INFINITE = 10;

/** Vertex rules; the numeric values are those of `Sdc::Crease::Rule` (a bit per rule). */
export const Rule = {
  Unknown: 0,
  Smooth: 1,
  Dart: 2,
  Crease: 4,
  Corner: 8,
} as const;
export type Rule = (typeof Rule)[keyof typeof Rule];

export const isSmooth = (s: number): boolean => s <= SHARPNESS_SMOOTH;
export const isSharp = (s: number): boolean => s > SHARPNESS_SMOOTH;
export const isInfinite = (s: number): boolean => s >= SHARPNESS_INFINITE;
export const isSemiSharp = (s: number): boolean => s > SHARPNESS_SMOOTH && s < SHARPNESS_INFINITE;

const f32 = Math.fround;

/** Uniform decay: one level of subdivision removes one unit of sharpness. */
export function decrementSharpness(s: number): number {
  if (isSmooth(s)) return SHARPNESS_SMOOTH;
  if (isInfinite(s)) return SHARPNESS_INFINITE;
  if (s > 1) return f32(s - 1);
  return SHARPNESS_SMOOTH;
}

/**
 * The rule of a vertex from its own sharpness and the number of sharp edges around it:
 * a sharp vertex or 3+ sharp edges → corner, 2 → crease, 1 → dart, 0 → smooth.
 */
export function vertexRule(vertexSharpness: number, sharpEdgeCount: number): Rule {
  if (isSharp(vertexSharpness)) return Rule.Corner;
  if (sharpEdgeCount > 2) return Rule.Corner;
  return sharpEdgeCount === 2 ? Rule.Crease : sharpEdgeCount === 1 ? Rule.Dart : Rule.Smooth;
}

/**
 * Chaikin decay of one edge's sharpness at one of its end vertices: 3/4 of its own
 * sharpness plus 1/4 of the average of the other semisharp edges there, minus one.
 * `incident` holds the sharpness of all edges at that vertex (the edge itself included).
 */
export function chaikinEdgeSharpnessAtVertex(edgeSharpness: number, incident: ArrayLike<number>, incidentCount: number): number {
  if (incidentCount < 2) return decrementSharpness(edgeSharpness);
  if (isSmooth(edgeSharpness)) return SHARPNESS_SMOOTH;
  if (isInfinite(edgeSharpness)) return SHARPNESS_INFINITE;
  let sum = 0;
  let count = 0;
  for (let i = 0; i < incidentCount; i++) {
    const s = incident[i]!;
    if (isSemiSharp(s)) {
      count++;
      sum = f32(sum + s);
    }
  }
  let s = edgeSharpness;
  if (count > 1) {
    const otherAverage = f32(f32(sum - s) / (count - 1));
    s = f32(f32(0.75 * s) + f32(0.25 * otherAverage));
  }
  s = f32(s - 1);
  return isSharp(s) ? s : SHARPNESS_SMOOTH;
}

/** The child sharpness of an edge at its end vertex, by the cage's creasing method. */
export function subdivideEdgeSharpnessAtVertex(
  chaikin: boolean,
  edgeSharpness: number,
  incident: ArrayLike<number>,
  incidentCount: number,
): number {
  return chaikin ? chaikinEdgeSharpnessAtVertex(edgeSharpness, incident, incidentCount) : decrementSharpness(edgeSharpness);
}

/**
 * Weight of the parent's (sharper) mask where a vertex's rule changes between levels:
 * the average sharpness of the features (the vertex itself and its edges) that become
 * smooth in this step, clamped to 1. `childEdge` is only read for Chaikin creasing.
 */
export function fractionalWeightAtVertex(
  chaikin: boolean,
  parentVertexSharpness: number,
  childVertexSharpness: number,
  parentEdge: ArrayLike<number>,
  childEdge: ArrayLike<number>,
  edgeCount: number,
): number {
  let count = 0;
  let sum = 0;
  if (isSharp(parentVertexSharpness) && isSmooth(childVertexSharpness)) {
    count = 1;
    sum = parentVertexSharpness;
  }
  for (let i = 0; i < edgeCount; i++) {
    const p = parentEdge[i]!;
    const transitions = chaikin ? isSharp(p) && isSmooth(childEdge[i]!) : isSharp(p) && p <= 1;
    if (transitions) {
      sum = f32(sum + p);
      count++;
    }
  }
  if (count === 0) return 0;
  const w = f32(sum / count);
  return Math.min(1, w);
}

/** Indices (into an incident-edge list) of the first and last sharp edge: the two edges of a crease. */
export function creaseEnds(edgeSharpness: ArrayLike<number>, edgeCount: number, out: Int32Array): void {
  let a = 0;
  while (a < edgeCount - 1 && isSmooth(edgeSharpness[a]!)) a++;
  let b = edgeCount - 1;
  while (b > 0 && isSmooth(edgeSharpness[b]!)) b--;
  out[0] = a;
  out[1] = b;
}
