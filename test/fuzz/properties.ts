/**
 * The fuzz properties (fast-check) of the reader, topology, refiner, plan builder, limit
 * evaluator and descent: every input either succeeds or ends in a `CcError` — never another
 * exception, never NaN from finite input (except where a face has no surface). Shared by the
 * short pass in `make test` (fuzz.test.ts, vitest) and the long runs of `make fuzz`
 * (scripts/fuzz.mjs, in worker threads: worker.ts), which run the same property objects.
 *
 * Cost per case is the run's throughput: a case plans and compiles the descent of its cage
 * down to its finest level, which costs about 4× per level (6.5, 12 and 31 ms per random
 * topology at finest levels 2, 3 and 4 on this machine), so each case draws its finest level,
 * mostly 2 or 3 — every level is still fuzzed, and the plan option with it.
 */
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import fc from 'fast-check';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { poleCage } from '../../src/mesh/builtin.js';
import { type Cage, FACE_VARYING_MODES, makeCage } from '../../src/mesh/cage.js';
import { CcError } from '../../src/mesh/errors.js';
import { decodeObjBytes } from '../../src/mesh/fileKind.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { CpuTessellator } from '../../src/cpu/tessellator.js';
import { frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { BUILTIN_CAGES } from '../../src/mesh/builtin.js';
import { cellSize, compileDescent } from '../../src/plan/descent.js';
import { type Plan, buildPlan } from '../../src/plan/plan.js';
import { refineUniform } from '../../src/refine/uniform.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import type { AdaptiveSettings } from '../../src/tess/factors.js';
import { type Tessellation, tessellateUniform } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { topologyStats } from '../../src/topology/stats.js';

const shapesDir = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/', import.meta.url));
const seeds = existsSync(shapesDir)
  ? readdirSync(shapesDir)
      .filter((f) => f.endsWith('.obj'))
      .sort()
      .map((f) => readFileSync(shapesDir + f, 'utf8'))
      .filter((t) => t.length < 6000)
  : ['v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n'];

/** What a run found so far: outcomes (ok, or a CcError kind), cases per property, the slowest case, hangs. */
export class Tally {
  outcomes: Record<string, number> = {};
  casesBy: Record<string, number> = {};
  /** Time spent in each property's cases (ms). */
  msBy: Record<string, number> = {};
  slowestMs = 0;
  /** The slowest case: its property and index within it (fast-check replays it from the seed). */
  slowest = '';
  hangs = 0;
  /** Cases slower than this count as hangs (FUZZ_HANG_MS, default 10 s). */
  hangMs = Number(process.env.FUZZ_HANG_MS ?? 10_000);
  property = '';
  /** Called before every case with the property's case count (the runner's watchdog). */
  onCase: ((index: number) => void) | null = null;
  /** Called every `every` cases or 5 s (progress for the runner's tally). */
  onProgress: (() => void) | null = null;
  every = 500;
  private sinceProgress = 0;
  private lastProgress = performance.now();

  get cases(): number {
    return Object.values(this.casesBy).reduce((a, b) => a + b, 0);
  }

  /** Runs one case: a CcError is an accepted outcome, anything else fails the property. */
  run(f: () => void): boolean {
    const t0 = performance.now();
    const index = (this.casesBy[this.property] = (this.casesBy[this.property] ?? 0) + 1);
    this.onCase?.(index);
    try {
      f();
      this.outcomes.ok = (this.outcomes.ok ?? 0) + 1;
      return true;
    } catch (e) {
      if (e instanceof CcError) {
        this.outcomes[e.kind] = (this.outcomes[e.kind] ?? 0) + 1;
        return true;
      }
      this.outcomes.crash = (this.outcomes.crash ?? 0) + 1;
      throw e;
    } finally {
      const ms = performance.now() - t0;
      this.msBy[this.property] = (this.msBy[this.property] ?? 0) + ms;
      if (ms > this.slowestMs) {
        this.slowestMs = ms;
        this.slowest = `${this.property} #${index}`;
      }
      if (ms > this.hangMs) this.hangs++;
      // Every `every` cases or 5 s, whichever first (a run stopped by a signal keeps its tally).
      const now = performance.now();
      if (++this.sinceProgress >= this.every || now - this.lastProgress > 5000) {
        this.sinceProgress = 0;
        this.lastProgress = now;
        this.onProgress?.();
      }
    }
  }
}

/** Build everything from a cage (the GPU's descent too) and sample its limit surface with both evaluators; checks finiteness. */
function exercise(cage: Cage, samples: [number, number, number][], finestLevel: number): void {
  const r = refineUniform(cage, 2, { maxFaces: 1 << 16 });
  for (const P of r.positions) for (const x of P) if (!Number.isFinite(x)) throw new Error('non-finite refined position');
  const plan = buildPlan(cage, { finestLevel });
  const ev = new LimitEvaluator(plan, cage.positions);
  const nPtex = ev.numPtexFaces;
  const want = samples.map(() => new Float64Array(12));
  const has = samples.map(([p, u, v], i) => {
    const ptex = p % nPtex;
    const out = want[i]!;
    if (ev.evaluate(ptex, u, v, out)) {
      for (let k = 0; k < 12; k++) if (!Number.isFinite(out[k]!)) throw new Error(`non-finite limit sample at ptex ${ptex} (${u}, ${v})`);
      return true;
    }
    if (ev.lastSampleKind !== 0) throw new Error('no surface but a sample kind');
    return false;
  });
  // The descent the GPU runs (its CPU mirror): compiles, its cell records walk to the end, and
  // it has a surface exactly where the limit evaluator has one, finite there.
  const descent = compileDescent(plan);
  let c = 0;
  while (c < descent.cells.length) c += cellSize(descent.cells[c]!, descent.cells[c + 5]);
  if (c !== descent.cells.length) throw new Error('cell records overrun the cells');
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const out = new Float64Array(12);
  samples.forEach(([p, u, v], i) => {
    const ptex = p % nPtex;
    if (mirror.evaluate(ptex, u, v, out) !== has[i])
      throw new Error(
        `the descent ${has[i] ? 'has no' : 'has a'} surface at ptex ${ptex} (${u}, ${v}), the limit evaluator ${has[i] ? 'has' : 'not'}`,
      );
    if (has[i])
      for (let k = 0; k < 12; k++) if (!Number.isFinite(out[k]!)) throw new Error(`non-finite descent sample at ptex ${ptex} (${u}, ${v})`);
  });
}

/** Every position and normal finite (finite cage in, finite surface out). */
function expectFinite(t: Tessellation, what: string): void {
  for (const a of [t.positions, t.normals])
    for (let i = 0; i < a.length; i++)
      if (!Number.isFinite(a[i]!)) throw new Error(`${what}: non-finite output at vertex ${Math.floor(i / 3)}`);
}

/** Every undirected edge in exactly two triangles, once each way: closed as indexed (no cracks, no T-junctions). */
function expectClosed(tris: Uint32Array, what: string): void {
  const directed = new Map<number, number>();
  const key = (a: number, b: number) => a * 0x100000 + b;
  for (let t = 0; t < tris.length; t += 3)
    for (let k = 0; k < 3; k++) {
      const e = key(tris[t + k]!, tris[t + ((k + 1) % 3)]!);
      directed.set(e, (directed.get(e) ?? 0) + 1);
    }
  for (const [e, n] of directed) {
    const a = Math.floor(e / 0x100000);
    const b = e % 0x100000;
    if (n !== 1 || directed.get(key(b, a)) !== 1) throw new Error(`${what}: edge ${a}–${b} not shared by exactly two triangles`);
  }
}

/** The fast CPU tessellator (src/cpu/) against the reference tessellators (src/tess/) over the descent mirror: same triangles, positions to 1e-12 × the cage's scale. */
function expectSame(fast: Tessellation, ref: Tessellation, scale: number, what: string): void {
  if (fast.triangles.length !== ref.triangles.length || fast.triangles.some((x, i) => x !== ref.triangles[i]))
    throw new Error(`${what}: the fast CPU tessellator's triangles differ from the reference's`);
  if (fast.positions.length !== ref.positions.length)
    throw new Error(`${what}: ${fast.positions.length / 3} vertices, reference ${ref.positions.length / 3}`);
  for (let i = 0; i < ref.positions.length; i++)
    if (!(Math.abs(fast.positions[i]! - ref.positions[i]!) <= 1e-12 * scale))
      throw new Error(`${what}: vertex ${Math.floor(i / 3)} at ${fast.positions[i]}, reference ${ref.positions[i]}`);
}

/** A random camera around the cage: direction, distance (in bounding radii), picture size, error target, culling. */
export interface FuzzCamera {
  azimuth: number;
  elevation: number;
  distance: number;
  width: number;
  height: number;
  errorPx: number;
  cull: boolean;
}
export const cameraArb: fc.Arbitrary<FuzzCamera> = fc.record({
  azimuth: fc.double({ min: 0, max: 2 * Math.PI, noNaN: true }),
  elevation: fc.double({ min: -1.5, max: 1.5, noNaN: true }),
  distance: fc.double({ min: 1.2, max: 6, noNaN: true }),
  width: fc.integer({ min: 16, max: 640 }),
  height: fc.integer({ min: 16, max: 480 }),
  errorPx: fc.double({ min: 0.25, max: 8, noNaN: true }),
  cull: fc.boolean(),
});

/** The adaptive settings of a fuzz camera over a cage's bounding box. */
export function cameraSettings(positions: Float64Array, c: FuzzCamera): AdaptiveSettings {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i++) {
    lo[i % 3] = Math.min(lo[i % 3]!, positions[i]!);
    hi[i % 3] = Math.max(hi[i % 3]!, positions[i]!);
  }
  const centre = [0, 1, 2].map((k) => (lo[k]! + hi[k]!) / 2) as [number, number, number];
  const r = Math.max(1e-3, 0.5 * Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!));
  const d = c.distance * r;
  const eye: [number, number, number] = [
    centre[0] + d * Math.cos(c.elevation) * Math.cos(c.azimuth),
    centre[1] + d * Math.sin(c.elevation),
    centre[2] + d * Math.cos(c.elevation) * Math.sin(c.azimuth),
  ];
  const camera = frameCamera(lo, hi, c.width, c.height, { eye, target: centre });
  return {
    viewProjection: viewProjection(camera, c.width, c.height),
    eye,
    width: c.width,
    height: c.height,
    errorPx: c.errorPx,
    cull: c.cull,
  };
}

/**
 * Closed as the tessellators index it: a closed manifold cage without holes whose faces name
 * each vertex once (a face repeating a vertex is degenerate: its triangles may collapse an edge).
 */
export function isClosedCage(cage: Cage): boolean {
  const level = buildTopology(cage).level;
  if (level.faceHole.some((h) => h !== 0)) return false;
  for (let f = 0; f + 1 < cage.faceOffsets.length; f++) {
    const vs = cage.faceVertices.subarray(cage.faceOffsets[f]!, cage.faceOffsets[f + 1]!);
    if (new Set(vs).size !== vs.length) return false;
  }
  return topologyStats(level, cage).closedManifold;
}

/** Uniform K per quad ptex face (made even where the cage has non-quads: tessellateUniform's rule). */
export function uniformSegments(plan: Plan, k: number): number {
  const quads = plan.ptexRootLevel.every((r) => r === 0);
  return quads ? k : 2 * Math.ceil(k / 2);
}

/**
 * The CPU tessellators on a cage: uniform at K and adaptive at a camera, by the reference
 * tessellators (src/tess/) and the fast one (src/cpu/); finite output, the fast one equal to
 * the reference, and closed as indexed where the cage is closed (adaptive only without culling).
 */
function tessellateAll(cage: Cage, finestLevel: number, k: number, cam: FuzzCamera): void {
  const plan = buildPlan(cage, { finestLevel });
  const descent = compileDescent(plan);
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const fast = new CpuTessellator(plan, cage.positions, descent);
  const diag = Math.hypot(
    ...[0, 1, 2].map((c) => {
      let lo = Infinity;
      let hi = -Infinity;
      for (let i = c; i < cage.positions.length; i += 3) {
        lo = Math.min(lo, cage.positions[i]!);
        hi = Math.max(hi, cage.positions[i]!);
      }
      return hi - lo;
    }),
  );
  // The bound's scale: the diagonal, but never below the coordinates' magnitude (a flat cage) nor
  // the subnormal range, where float64 rounding is absolute, not relative.
  let scale = Math.max(diag, 1e-290);
  for (const x of cage.positions) scale = Math.max(scale, Math.abs(x));
  const closed = isClosedCage(cage);
  const K = uniformSegments(plan, k);
  const refU = tessellateUniform(plan, plan.base, mirror, K);
  expectFinite(refU, `uniform K = ${K}`);
  const fastU = fast.uniform(K);
  expectFinite(fastU, `fast uniform K = ${K}`);
  expectSame(fastU, refU, scale, `uniform K = ${K}`);
  if (closed) expectClosed(refU.triangles, `uniform K = ${K}`);
  const settings = cameraSettings(cage.positions, cam);
  const factors = fast.factors(settings);
  const refA = tessellateAdaptive(plan, plan.base, mirror, factors);
  expectFinite(refA, 'adaptive');
  const fastA = fast.adaptive(factors);
  expectFinite(fastA, 'fast adaptive');
  expectSame(fastA, refA, scale, 'adaptive');
  if (closed && !cam.cull) expectClosed(refA.triangles, 'adaptive, not culled');
}

/** Small closed cages (the built-ins and the small closed shared shapes), jittered, and random open topologies. */
export const closedSeeds = seeds.filter((t) => {
  try {
    const { cage } = parseObj(t);
    return cage.faceOffsets.length - 1 <= 48 && isClosedCage(cage);
  } catch {
    return false;
  }
});

const samplesArb = fc.array(
  fc.tuple(fc.nat(1000), fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true })),
  { minLength: 1, maxLength: 12 },
);
/** The plan's finest level, per case: mostly the cheap ones (see the file comment). */
const finestArb = fc.oneof(
  { arbitrary: fc.constant(2), weight: 4 },
  { arbitrary: fc.constant(3), weight: 3 },
  { arbitrary: fc.constant(4), weight: 2 },
);

function concat(a: Uint8Array, b: Uint8Array): Uint8Array {
  const out = new Uint8Array(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

function encode(text: string, enc: string, bom: boolean): Uint8Array {
  const s = (bom ? '\ufeff' : '') + text;
  const wide = enc.startsWith('utf32') ? 4 : 2;
  const out = new Uint8Array(s.length * wide);
  for (let i = 0; i < s.length; i++) {
    const c = s.charCodeAt(i);
    const big = enc.endsWith('be');
    for (let k = 0; k < wide; k++) out[i * wide + (big ? wide - 1 - k : k)] = k < 2 ? (c >> (8 * k)) & 255 : 0;
  }
  return out;
}

/** An n-gon (a circle of n corners, alternately raised), alone or with a fan of triangles around it, as OBJ text. */
export function ngonObj(n: number, fan: boolean): string {
  const lines: string[] = [];
  for (let i = 0; i < n; i++) lines.push(`v ${Math.cos((2 * Math.PI * i) / n)} ${Math.sin((2 * Math.PI * i) / n)} ${i % 2 ? 0.1 : 0}`);
  lines.push('v 0 0 1');
  lines.push(`f ${Array.from({ length: n }, (_, i) => i + 1).join(' ')}`);
  if (fan) for (let i = 0; i < n; i++) lines.push(`f ${n + 1} ${((i + 1) % n) + 1} ${i + 1}`);
  return `${lines.join('\n')}\n`;
}

export interface FuzzProperty {
  name: string;
  /** Share of the run's cases per property (1 = the run's count). */
  share: number;
  /** The property; `long` for `make fuzz` (bigger poles and n-gons than the short pass). */
  make(tally: Tally, long: boolean): fc.IPropertyWithHooks<unknown> | fc.IProperty<unknown>;
}

const tokens = [
  'f',
  'v',
  't',
  '/',
  '//',
  '-1',
  '0',
  '1e309',
  'nan',
  '#',
  '\\',
  '\n',
  ' ',
  'crease',
  '2/1/0',
  'hole',
  '9999999999',
  '-',
  '.',
];

/** Random topologies: up to 10 vertices, 8 faces of 3–6 corners, creases, corners, a hole, every option. */
const randomTopologyArb: fc.Arbitrary<Cage> = fc
  .record({
    nv: fc.integer({ min: 1, max: 10 }),
    faces: fc.array(fc.array(fc.nat(9), { minLength: 3, maxLength: 6 }), { minLength: 1, maxLength: 8 }),
    creases: fc.array(fc.tuple(fc.nat(9), fc.nat(9), fc.double({ min: 0, max: 12, noNaN: true })), { maxLength: 4 }),
    corners: fc.array(fc.tuple(fc.nat(9), fc.double({ min: 0, max: 12, noNaN: true })), { maxLength: 2 }),
    hole: fc.option(fc.nat(7)),
    boundary: fc.constantFrom('none', 'edge-only', 'edge-and-corner' as const),
    creasing: fc.constantFrom('uniform', 'chaikin' as const),
    triangles: fc.constantFrom('catmark', 'smooth' as const),
    coords: fc.array(fc.double({ min: -10, max: 10, noNaN: true }), { minLength: 30, maxLength: 30 }),
  })
  .map((r) => {
    const faces = r.faces.map((f) => f.map((v) => v % r.nv));
    return makeCage(r.coords.slice(0, 3 * r.nv), faces, {
      creaseVertices: Uint32Array.from(r.creases.flatMap(([a, b]) => [a % r.nv, b % r.nv])),
      creaseSharpness: Float32Array.from(r.creases.map(([, , s]) => s)),
      cornerVertices: Uint32Array.from(r.corners.map(([v]) => v % r.nv)),
      cornerSharpness: Float32Array.from(r.corners.map(([, s]) => s)),
      holes: r.hole === null ? new Uint32Array(0) : Uint32Array.of(r.hole % faces.length),
      options: { boundary: r.boundary, creasing: r.creasing, triangles: r.triangles },
    });
  });

/** A cage for the tessellators: a built-in or small closed shared shape with jittered corners. */
export const tessCageArb: fc.Arbitrary<Cage> = fc
  .record({
    which: fc.nat(Object.keys(BUILTIN_CAGES).length + closedSeeds.length - 1),
    jitter: fc.array(fc.double({ min: -0.2, max: 0.2, noNaN: true }), { minLength: 16, maxLength: 16 }),
  })
  .map(({ which, jitter }) => {
    const names = Object.keys(BUILTIN_CAGES);
    const cage = which < names.length ? BUILTIN_CAGES[names[which]!]!() : parseObj(closedSeeds[which - names.length]!).cage;
    const positions = cage.positions.slice();
    for (let i = 0; i < positions.length; i++) positions[i]! += jitter[i % 16]! * (1 + (i % 3));
    return { ...cage, positions };
  });

export const PROPERTIES: FuzzProperty[] = [
  {
    name: 'mutated',
    share: 1,
    make: (tally) =>
      fc.property(
        fc.nat(seeds.length - 1),
        fc.array(fc.tuple(fc.nat(), fc.nat(), fc.constantFrom(...tokens)), { maxLength: 8 }),
        finestArb,
        (si, edits, finest) => {
          let text = seeds[si]!;
          for (const [at, len, tok] of edits) {
            const i = at % (text.length + 1);
            text = text.slice(0, i) + tok + text.slice(i + (len % 4));
          }
          return tally.run(() => {
            const { cage } = parseObj(text, { file: 'fuzz.obj' });
            if (cage.faceOffsets.length - 1 <= 64 && cage.positions.length / 3 <= 200)
              exercise(
                cage,
                [
                  [0, 0.5, 0.5],
                  [1, 0, 0],
                ],
                finest,
              );
          });
        },
      ),
  },
  {
    name: 'topologies',
    share: 1,
    make: (tally) =>
      fc.property(randomTopologyArb, samplesArb, finestArb, (cage, samples, finest) => tally.run(() => exercise(cage, samples, finest))),
  },
  {
    name: 'uvs',
    share: 1,
    make: (tally) => {
      // Few uv values for many corners: indices repeat around vertices in every pattern (a b a b …).
      const uvCageArb = fc
        .record({
          nv: fc.integer({ min: 3, max: 9 }),
          faces: fc.array(fc.array(fc.nat(8), { minLength: 3, maxLength: 5 }), { minLength: 1, maxLength: 8 }),
          nuv: fc.integer({ min: 1, max: 6 }),
          cornerUV: fc.array(fc.nat(5), { minLength: 40, maxLength: 40 }),
          uvs: fc.array(fc.double({ min: -2, max: 2, noNaN: true }), { minLength: 12, maxLength: 12 }),
          mode: fc.constantFrom(...FACE_VARYING_MODES),
          coords: fc.array(fc.double({ min: -10, max: 10, noNaN: true }), { minLength: 27, maxLength: 27 }),
        })
        .map((r) => {
          const faces = r.faces.map((f) => f.map((v) => v % r.nv));
          const corners = faces.reduce((n, f) => n + f.length, 0);
          const cage = makeCage(r.coords.slice(0, 3 * r.nv), faces, {
            uvs: Float64Array.from(r.uvs.slice(0, 2 * r.nuv)),
            faceUVs: Uint32Array.from({ length: corners }, (_, k) => r.cornerUV[k % 40]! % r.nuv),
          });
          return { cage, mode: r.mode };
        });
      return fc.property(uvCageArb, samplesArb, finestArb, ({ cage, mode }, samples, finest) =>
        tally.run(() => {
          const ev = new UVEvaluator(cage, { mode, finestLevel: finest });
          const out = new Float64Array(6);
          for (const [p, u, v] of samples) {
            if (ev.evaluate(p % ev.numPtexFaces, u, v, out)) {
              for (let i = 0; i < 6; i++)
                if (!Number.isFinite(out[i]!)) throw new Error(`non-finite UV or UV derivative at ptex ${p} (${u}, ${v}), mode ${mode}`);
            }
          }
        }),
      );
    },
  },
  {
    name: 'grids',
    share: 0.25,
    // A quad grid with a non-manifold triangle over its first quad and random creases.
    make: (tally) =>
      fc.property(
        fc.integer({ min: 2, max: 4 }),
        fc.array(fc.double({ min: 0, max: 11, noNaN: true }), { minLength: 4, maxLength: 4 }),
        samplesArb,
        finestArb,
        (n, sharp, samples, finest) => {
          const p: number[] = [];
          for (let i = 0; i <= n; i++) for (let j = 0; j <= n; j++) p.push(j, Math.sin(i + j), i);
          const faces: number[][] = [];
          for (let i = 0; i < n; i++)
            for (let j = 0; j < n; j++)
              faces.push([i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1]);
          faces.push([0, 1, n + 2]); // a triangle overlapping the first quad: non-manifold
          const cage = makeCage(p, faces, {
            creaseVertices: Uint32Array.from([0, 1, 1, 2, n + 1, n + 2, n + 2, n + 3]),
            creaseSharpness: Float32Array.from(sharp),
          });
          return tally.run(() => exercise(cage, samples, finest));
        },
      ),
  },
  {
    name: 'odd files',
    share: 1,
    make: (tally, long) => {
      // Poles and n-gons: mostly small, now and then huge (the long run: valence to 2,000 and
      // n-gons to 5,000 — plan and samples linear in both, test/plan/valence.test.ts).
      const sizeArb = (min: number, small: number, huge: number) =>
        long
          ? fc.oneof(
              { arbitrary: fc.integer({ min, max: small }), weight: 30 },
              { arbitrary: fc.integer({ min: small, max: huge }), weight: 1 },
            )
          : fc.integer({ min, max: 60 });
      const oddFileArb = fc.oneof(
        // random bytes, and random bytes behind a text header
        fc.uint8Array({ minLength: 0, maxLength: 3000 }).map((b) => ({ kind: 'binary', bytes: b })),
        fc
          .tuple(fc.nat(seeds.length - 1), fc.uint8Array({ minLength: 1, maxLength: 2000 }))
          .map(([si, b]) => ({ kind: 'text+binary', bytes: concat(new TextEncoder().encode(seeds[si]!.slice(0, 400)), b) })),
        // the text in UTF-16 / UTF-32, with or without a byte order mark, perhaps cut short
        fc
          .tuple(fc.nat(seeds.length - 1), fc.constantFrom('utf16le', 'utf16be', 'utf32le', 'utf32be'), fc.boolean(), fc.nat())
          .map(([si, enc, bom, cut]) => {
            const b = encode(seeds[si]!, enc, bom);
            return { kind: 'encoding', bytes: b.subarray(0, cut % 3 === 0 ? b.length : cut % (b.length + 1)) };
          }),
        // compressed (gzip, and zip / bzip2 / xz / zstd / 7z magic numbers before data)
        fc.tuple(fc.nat(seeds.length - 1), fc.nat()).map(([si, cut]) => {
          const z = gzipSync(seeds[si]!);
          return { kind: 'gzip', bytes: z.subarray(0, cut % 2 ? z.length : cut % (z.length + 1)) };
        }),
        fc
          .tuple(
            fc.constantFrom(
              [0x50, 0x4b, 3, 4],
              [0x50, 0x4b, 5, 6],
              [0x42, 0x5a, 0x68],
              [0xfd, 0x37, 0x7a, 0x58, 0x5a, 0],
              [0x28, 0xb5, 0x2f, 0xfd],
              [0x37, 0x7a, 0xbc, 0xaf, 0x27, 0x1c],
            ),
            fc.uint8Array({ maxLength: 200 }),
          )
          .map(([m, b]) => ({ kind: 'archive', bytes: concat(Uint8Array.from(m), b) })),
        // NUL and control bytes (and invalid UTF-8) dropped into the text
        fc
          .tuple(
            fc.nat(seeds.length - 1),
            fc.array(fc.tuple(fc.nat(), fc.constantFrom(0, 1, 7, 8, 27, 127, 0x80, 0xc3, 0xff, 0xfe)), { minLength: 1, maxLength: 6 }),
          )
          .map(([si, edits]) => {
            const b = Array.from(new TextEncoder().encode(seeds[si]!));
            for (const [at, c] of edits) b.splice(at % (b.length + 1), 0, c);
            return { kind: 'nul-control', bytes: Uint8Array.from(b) };
          }),
        // empty and whitespace-only
        fc
          .array(fc.constantFrom(' ', '\t', '\n', '\r\n', '\f', '\ufeff'), { maxLength: 20 })
          .map((ws) => ({ kind: 'empty', bytes: new TextEncoder().encode(ws.join('')) })),
        // a pole of high valence (a fan of quads, or closed), perhaps tagged
        fc
          .tuple(sizeArb(17, 300, 2000), fc.constantFrom(0, 1), fc.option(fc.tuple(fc.nat(), fc.double({ min: 0, max: 10, noNaN: true }))))
          .map(([n, rows, crease]) => {
            let text = writeObj(poleCage(n, rows));
            if (crease) text += `t crease 2/1/0 0 ${1 + (crease[0] % (2 * n))} ${crease[1]}\n`;
            return { kind: 'pole', bytes: new TextEncoder().encode(text) };
          }),
        // a huge n-gon, and an n-gon fan sharing a vertex
        fc
          .tuple(sizeArb(3, 400, 5000), fc.boolean())
          .map(([n, fan]) => ({ kind: 'ngon', bytes: new TextEncoder().encode(ngonObj(n, fan)) })),
      );
      return fc.property(oddFileArb, ({ kind, bytes }) =>
        tally.run(() => {
          let text: string;
          try {
            text = decodeObjBytes(bytes, 'odd.obj');
          } catch (e) {
            // Every binary, foreign-encoded, compressed or empty file is a one-line parse error naming it.
            if (e instanceof CcError && e.kind === 'parse' && !/[\x00-\x08\x0e-\x1f]/.test(e.message)) throw e;
            throw new Error(`decodeObjBytes: ${String(e)}`);
          }
          if (kind === 'gzip' || kind === 'archive' || kind === 'empty' || kind === 'encoding') {
            if (bytes.length > 16 || kind === 'empty') throw new Error(`a ${kind} file of ${bytes.length} bytes was read as text`);
          }
          const { cage, warnings } = parseObj(text, { file: 'odd.obj' });
          for (const w of warnings)
            if (/[\x00-\x08\x0e-\x1f\x7f]/.test(w.message)) throw new Error(`raw control byte in a warning: ${JSON.stringify(w.message)}`);
          const nf = cage.faceOffsets.length - 1;
          if (kind === 'pole' || kind === 'ngon') {
            // Plan and a few limit samples (linear in valence and face size: must not take long).
            const plan = buildPlan(cage, { finestLevel: 4 });
            const ev = new LimitEvaluator(plan, cage.positions);
            const out = new Float64Array(12);
            for (let p = 0; p < Math.min(8, ev.numPtexFaces); p++)
              if (ev.evaluate(p, 0.3, 0.6, out))
                for (let i = 0; i < 12; i++) if (!Number.isFinite(out[i]!)) throw new Error('non-finite sample');
          } else if (nf <= 64 && cage.positions.length / 3 <= 200)
            exercise(
              cage,
              [
                [0, 0.5, 0.5],
                [1, 0, 0],
              ],
              3,
            );
        }),
      );
    },
  },
  {
    name: 'tessellators',
    share: 0.5,
    // The CPU tessellators, uniform (random K) and adaptive (random camera), reference and fast,
    // on jittered closed cages (closed-as-indexed output) and random topologies.
    make: (tally) =>
      fc.property(
        fc.oneof({ arbitrary: tessCageArb, weight: 2 }, { arbitrary: randomTopologyArb, weight: 1 }),
        fc.integer({ min: 1, max: 8 }),
        cameraArb,
        fc.constantFrom(2, 3),
        (cage, k, cam, finest) => tally.run(() => tessellateAll(cage, finest, k, cam)),
      ),
  },
];
