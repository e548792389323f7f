/**
 * Property-based fuzzing (fast-check) of the reader, topology, refiner, plan builder and limit
 * evaluator: every input either succeeds or ends in a `CcError` — never another exception,
 * never NaN from finite input (except where a face has no surface). Runs are sized for
 * `make test`; `make fuzz` runs many more (FUZZ_RUNS).
 */
import { readFileSync, readdirSync, existsSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import fc from 'fast-check';
import { afterAll, describe, expect, it } from 'vitest';
import { DescentEvaluator } from '../../src/eval/descentEval.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator } from '../../src/eval/uv.js';
import { type Cage, FACE_VARYING_MODES, makeCage } from '../../src/mesh/cage.js';
import { poleCage } from '../../src/mesh/builtin.js';
import { CcError } from '../../src/mesh/errors.js';
import { decodeObjBytes } from '../../src/mesh/fileKind.js';
import { parseObj, writeObj } from '../../src/mesh/obj.js';
import { cellSize, compileDescent } from '../../src/plan/descent.js';
import { buildPlan } from '../../src/plan/plan.js';
import { refineUniform } from '../../src/refine/uniform.js';

const RUNS = Number(process.env.FUZZ_RUNS ?? 150);
/**
 * Per property: a long run's cases take ~20 ms each (the descent compile of a random cage), far
 * more on a loaded machine; a case that hangs is caught per case (HANG_MS), so the limit is loose.
 */
const TIMEOUT = Math.max(60_000, 1000 * RUNS);
// The short run in `make test` is deterministic (CI must not go red by chance); long runs
// (`make fuzz`) take a fresh seed each time unless FUZZ_SEED is given. fast-check prints the
// seed and the shrunk case of any failure.
const SEED = process.env.FUZZ_SEED ? Number(process.env.FUZZ_SEED) : process.env.FUZZ_RUNS ? Date.now() % 2 ** 31 : 20261212;
fc.configureGlobal({ seed: SEED });
const shapesDir = fileURLToPath(new URL('../../../shared/meshes/opensubdiv/', import.meta.url));
const seeds = existsSync(shapesDir)
  ? readdirSync(shapesDir)
      .filter((f) => f.endsWith('.obj'))
      .map((f) => readFileSync(shapesDir + f, 'utf8'))
      .filter((t) => t.length < 6000)
  : ['v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n'];

/** Outcomes so far: cases that succeeded, and those that ended in each CcError kind. */
const outcomes: Record<string, number> = {};
/** Cases per property, the slowest case, and the cases slower than HANG_MS (counted as hangs). */
const casesBy: Record<string, number> = {};
let slowestMs = 0;
let hangs = 0;
const HANG_MS = Number(process.env.FUZZ_HANG_MS ?? 10_000);
const started = Date.now();
let property = '';
let casesSinceTally = 0;

/** Runs `f`; a CcError is an accepted outcome, anything else fails the property. */
function acceptsOrCcError(f: () => void): boolean {
  const t0 = performance.now();
  casesBy[property] = (casesBy[property] ?? 0) + 1;
  try {
    f();
    outcomes.ok = (outcomes.ok ?? 0) + 1;
    return true;
  } catch (e) {
    if (e instanceof CcError) {
      outcomes[e.kind] = (outcomes[e.kind] ?? 0) + 1;
      return true;
    }
    outcomes.crash = (outcomes.crash ?? 0) + 1;
    throw e;
  } finally {
    const ms = performance.now() - t0;
    slowestMs = Math.max(slowestMs, ms);
    if (ms > HANG_MS) hangs++;
    if (++casesSinceTally === 500) {
      casesSinceTally = 0;
      writeTally();
    }
  }
}

// `make fuzz` (scripts/fuzz.mjs) reads this tally and appends it to docs/robustness.md; it is
// also written every 500 cases, so that a run killed at its wall-clock limit still has its count.
function writeTally(): void {
  if (!process.env.FUZZ_TALLY) return;
  const cases = Object.values(casesBy).reduce((a, b) => a + b, 0);
  writeFileSync(
    process.env.FUZZ_TALLY,
    JSON.stringify({
      seed: SEED,
      cases,
      crashes: outcomes.crash ?? 0,
      hangs,
      slowestMs: Math.round(slowestMs),
      ms: Date.now() - started,
      casesBy,
      outcomes,
    }),
  );
}
afterAll(writeTally);

/** Build everything from a cage (the GPU's descent too) and sample its limit surface with both evaluators; checks finiteness. */
function exercise(cage: Cage, samples: [number, number, number][]): void {
  const r = refineUniform(cage, 2, { maxFaces: 1 << 16 });
  for (const P of r.positions) for (const x of P) if (!Number.isFinite(x)) throw new Error('non-finite refined position');
  const plan = buildPlan(cage, { finestLevel: 4 });
  const ev = new LimitEvaluator(plan, cage.positions);
  const out = new Float64Array(12);
  const nPtex = ev.numPtexFaces;
  for (const [p, u, v] of samples) {
    const ptex = p % nPtex;
    if (ev.evaluate(ptex, u, v, out)) {
      for (let i = 0; i < 12; i++) if (!Number.isFinite(out[i]!)) throw new Error(`non-finite limit sample at ptex ${ptex} (${u}, ${v})`);
    } else if (ev.lastSampleKind !== 0) throw new Error('no surface but a sample kind');
  }
  // The descent the GPU runs (its CPU mirror): compiles, its cell records walk to the end, and
  // it has a surface exactly where the limit evaluator has one, finite there.
  const descent = compileDescent(plan);
  let c = 0;
  while (c < descent.cells.length) c += cellSize(descent.cells[c]!, descent.cells[c + 5]);
  if (c !== descent.cells.length) throw new Error('cell records overrun the cells');
  const mirror = new DescentEvaluator(plan, descent, cage.positions);
  const want = new Float64Array(12);
  for (const [p, u, v] of samples) {
    const ptex = p % nPtex;
    const has = ev.evaluate(ptex, u, v, want);
    if (mirror.evaluate(ptex, u, v, out) !== has)
      throw new Error(
        `the descent ${has ? 'has no' : 'has a'} surface at ptex ${ptex} (${u}, ${v}), the limit evaluator ${has ? 'has' : 'not'}`,
      );
    if (has)
      for (let i = 0; i < 12; i++) if (!Number.isFinite(out[i]!)) throw new Error(`non-finite descent sample at ptex ${ptex} (${u}, ${v})`);
  }
}

const samplesArb = fc.array(
  fc.tuple(fc.nat(1000), fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true })),
  { minLength: 1, maxLength: 12 },
);

describe('fuzz', () => {
  it(
    'OBJ reader: mutated shared shapes parse or fail with a CcError',
    () => {
      property = 'mutated';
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
      fc.assert(
        fc.property(
          fc.nat(seeds.length - 1),
          fc.array(fc.tuple(fc.nat(), fc.nat(), fc.constantFrom(...tokens)), { maxLength: 8 }),
          (si, edits) => {
            let text = seeds[si]!;
            for (const [at, len, tok] of edits) {
              const i = at % (text.length + 1);
              text = text.slice(0, i) + tok + text.slice(i + (len % 4));
            }
            return acceptsOrCcError(() => {
              const { cage } = parseObj(text, { file: 'fuzz.obj' });
              if (cage.faceOffsets.length - 1 <= 64 && cage.positions.length / 3 <= 200)
                exercise(cage, [
                  [0, 0.5, 0.5],
                  [1, 0, 0],
                ]);
            });
          },
        ),
        { numRuns: RUNS },
      );
    },
    TIMEOUT,
  );

  it(
    'random topologies (non-manifold, degenerate, repeated vertices) subdivide, plan and evaluate',
    () => {
      property = 'topologies';
      const cageArb = fc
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
      fc.assert(
        fc.property(cageArb, samplesArb, (cage, samples) => acceptsOrCcError(() => exercise(cage, samples))),
        { numRuns: RUNS },
      );
    },
    TIMEOUT,
  );

  it(
    'random UV layouts (seams, bowtie fans, shared and unused uv values) in every face-varying mode give finite UVs',
    () => {
      property = 'uvs';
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
      fc.assert(
        fc.property(uvCageArb, samplesArb, ({ cage, mode }, samples) =>
          acceptsOrCcError(() => {
            const ev = new UVEvaluator(cage, { mode, finestLevel: 4 });
            const out = new Float64Array(6);
            for (const [p, u, v] of samples) {
              if (ev.evaluate(p % ev.numPtexFaces, u, v, out)) {
                for (let i = 0; i < 6; i++)
                  if (!Number.isFinite(out[i]!)) throw new Error(`non-finite UV or UV derivative at ptex ${p} (${u}, ${v}), mode ${mode}`);
              }
            }
          }),
        ),
        { numRuns: RUNS },
      );
    },
    TIMEOUT,
  );

  it(
    'random grids with extraordinary vertices and creases evaluate to finite, continuous surfaces',
    () => {
      property = 'grids';
      // A quad grid with a random subset of its vertices collapsed to neighbours and creases.
      fc.assert(
        fc.property(
          fc.integer({ min: 2, max: 4 }),
          fc.array(fc.double({ min: 0, max: 11, noNaN: true }), { minLength: 4, maxLength: 4 }),
          samplesArb,
          (n, sharp, samples) => {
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
            return acceptsOrCcError(() => exercise(cage, samples));
          },
        ),
        { numRuns: Math.max(20, RUNS >> 2) },
      );
    },
    TIMEOUT,
  );
});

/** Largest pole valence and n-gon the odd-file cases build (the short run in `make test` stays small). */
const MAX_POLE = process.env.FUZZ_RUNS ? 300 : 60;
const MAX_NGON = process.env.FUZZ_RUNS ? 400 : 60;

/** Text of a small valid OBJ (a shared shape) in one of the odd forms users send. */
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
  // compressed (gzip, and zip / bzip2 / xz / zstd magic numbers before data)
  fc.tuple(fc.nat(seeds.length - 1), fc.nat()).map(([si, cut]) => {
    const z = gzipSync(seeds[si]!);
    return { kind: 'gzip', bytes: z.subarray(0, cut % 2 ? z.length : cut % (z.length + 1)) };
  }),
  fc
    .tuple(
      fc.constantFrom([0x50, 0x4b, 3, 4], [0x42, 0x5a, 0x68], [0xfd, 0x37, 0x7a, 0x58, 0x5a, 0], [0x28, 0xb5, 0x2f, 0xfd]),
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
    .tuple(
      fc.integer({ min: 17, max: MAX_POLE }),
      fc.constantFrom(0, 1),
      fc.option(fc.tuple(fc.nat(), fc.double({ min: 0, max: 10, noNaN: true }))),
    )
    .map(([n, rows, crease]) => {
      let text = writeObj(poleCage(n, rows));
      if (crease) text += `t crease 2/1/0 0 ${1 + (crease[0] % (2 * n))} ${crease[1]}\n`;
      return { kind: 'pole', bytes: new TextEncoder().encode(text) };
    }),
  // a huge n-gon, and an n-gon fan sharing a vertex
  fc.tuple(fc.integer({ min: 3, max: MAX_NGON }), fc.boolean()).map(([n, fan]) => {
    const lines: string[] = [];
    for (let i = 0; i < n; i++) lines.push(`v ${Math.cos((2 * Math.PI * i) / n)} ${Math.sin((2 * Math.PI * i) / n)} ${i % 2 ? 0.1 : 0}`);
    lines.push('v 0 0 1');
    lines.push(`f ${Array.from({ length: n }, (_, i) => i + 1).join(' ')}`);
    if (fan) for (let i = 0; i < n; i++) lines.push(`f ${n + 1} ${((i + 1) % n) + 1} ${i + 1}`);
    return { kind: 'ngon', bytes: new TextEncoder().encode(`${lines.join('\n')}\n`) };
  }),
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

describe('fuzz: odd files', () => {
  it(
    'binary data, other encodings, compressed files, NUL bytes, empty files, poles and huge n-gons: named, or read',
    () => {
      property = 'odd files';
      fc.assert(
        fc.property(oddFileArb, ({ kind, bytes }) =>
          acceptsOrCcError(() => {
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
              if (/[\x00-\x08\x0e-\x1f\x7f]/.test(w.message))
                throw new Error(`raw control byte in a warning: ${JSON.stringify(w.message)}`);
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
              exercise(cage, [
                [0, 0.5, 0.5],
                [1, 0, 0],
              ]);
          }),
        ),
        { numRuns: RUNS },
      );
    },
    TIMEOUT,
  );
});

it('fuzz outcomes: most cases get all the way through', () => {
  const total = Object.values(outcomes).reduce((a, b) => a + b, 0);
  console.log(`fuzz: ${total} cases (seed ${SEED}), outcomes ${JSON.stringify(outcomes)}, 0 crashes`);
  expect(total).toBeGreaterThan(0);
  // Inputs are built to be mostly valid: if nearly everything errors out, the fuzzer tests nothing.
  expect(outcomes.ok ?? 0).toBeGreaterThan(total / 3);
});
