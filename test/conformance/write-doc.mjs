#!/usr/bin/env node
// Summarises the conformance tables the tests write (build/conformance/*.json) into
// docs/conformance.md, one row per shape. Run by `make docs` after the conformance tests.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { replaceSection } from '../../bench/doc.mjs';

const root = fileURLToPath(new URL('../..', import.meta.url));
const doc = join(root, 'docs', 'conformance.md');
const refinePath = join(root, 'build', 'conformance', 'refine.json');
const anyTable = ['refine', 'limit', 'fvar'].some((t) => existsSync(join(root, 'build', 'conformance', `${t}.json`)));
if (!anyTable) {
  console.error('write-doc: build/conformance/*.json are missing; run the conformance tests first (make docs does)');
  process.exit(1);
}
const rows = existsSync(refinePath) ? JSON.parse(readFileSync(refinePath, 'utf8')) : null;
if (rows) {
  const byShape = new Map();
  for (const r of rows) {
    const s = byShape.get(r.shape) ?? { modes: new Set(), levels: 0, maxRel: 0, faces: 0, fails: [] };
    s.modes.add(r.boundary);
    s.levels = Math.max(s.levels, r.level);
    s.maxRel = Math.max(s.maxRel, r.relError || 0);
    s.faces = Math.max(s.faces, r.faces);
    if (!r.ok) s.fails.push(`${r.boundary} L${r.level}: ${r.problem}`);
    byShape.set(r.shape, s);
  }
  const failing = [...byShape.values()].filter((s) => s.fails.length).length;
  const lines = [
    `${byShape.size} shapes, ${rows.length} shape × boundary × level comparisons, ${failing} shapes failing.`,
    'Each row: the shape under its own tags and with its boundary mode switched, levels 1 to the',
    'last level listed; "same topology" means identical vertex, face and edge counts, identical',
    'face-vertex and edge-vertex lists (index for index), identical hole flags and identical',
    'float32 edge and vertex sharpness at every level. Error: max |Δ coordinate| / bbox diagonal.',
    '',
    '| shape | boundary modes | levels | faces at last level | max error / diag | result |',
    '| --- | --- | ---: | ---: | ---: | --- |',
  ];
  for (const [shape, s] of [...byShape].sort((a, b) => a[0].localeCompare(b[0]))) {
    lines.push(
      `| ${shape} | ${[...s.modes].join(', ')} | 1–${s.levels} | ${s.faces} | ${s.maxRel.toExponential(1)} | ${s.fails.length ? `FAIL: ${s.fails.join('; ')}` : 'same topology, ok'} |`,
    );
  }
  replaceSection(doc, 'Uniform refinement vs OpenSubdiv Far (table)', lines.join('\n'));
  console.log(`wrote ${doc}`);
}

/** Kinds of feature, by the OpenSubdiv regression shapes named for them. */
const FEATURE_KINDS = [
  ['infinitely sharp creases', /inf_crease|infsharp/],
  ['semisharp creases', /_creases\d|single_crease|bishop|helmet|car\b|pawn/],
  ['Chaikin creases', /chaikin/],
  ['darts', /dart/],
  ['corners', /corner\d/],
  [
    'boundaries (edge-only, edge-and-corner, none; holes, face-varying test shapes)',
    /_edge(only|corner|none)|hole|flap|tent\b|quadstrips|fvar|xord_boundary|hedit/,
  ],
  ['interior valence 2', /val2/],
  ['non-manifold', /nonman|fan/],
  [
    'smooth extraordinary vertices, poles, triangles (models included)',
    /gregory|pole\d|cube\b|pyramid\b|handed|smoothtris|toroidal|torus\b|xord_interior|models\//,
  ],
];

const limitPath = join(root, 'build', 'conformance', 'limit.json');
if (existsSync(limitPath)) {
  const { summary, rows: lrows } = JSON.parse(readFileSync(limitPath, 'utf8'));
  const worst = (k) => Math.max(...lrows.map((r) => r[k] || 0));
  const sum = (k) => lrows.reduce((s, r) => s + (r[k] || 0), 0);
  const worstBut = (k, shape) => Math.max(...lrows.filter((r) => r.shape !== shape).map((r) => r[k] || 0));
  const rowOf = (shape, k) => lrows.find((r) => r.shape === shape)?.[k] ?? Number.NaN;
  const out = [
    `${lrows.length} shapes, ${sum('samples')} samples (9×9 per ptex face and 4 × 12 toward its corners), ${lrows.filter((r) => !r.ok).length} failing.`,
    `Worst over all shapes: position ${worst('maxError').toExponential(1)} × diagonal on the grid (bound 2e-6), ${worst('maxCornerError').toExponential(1)} toward the corners (our innermost cells' Gregory patches against OpenSubdiv's end caps, bound 1e-6), ${worst('maxRegularError').toExponential(1)} where both evaluate regular patches (bound 1e-13); du, dv there ${worst('maxDerivativeError').toExponential(1)} (relative, bound 5e-9), ${worstBut('maxInnerDerivativeError', 'opensubdiv/catmark_nonman_edges.obj').toExponential(1)} at every other sample, the exact corners included (relative, bound 1e-6; catmark_nonman_edges ${rowOf('opensubdiv/catmark_nonman_edges.obj', 'maxInnerDerivativeError').toExponential(1)}, bound 5e-2).`,
    summary
      ? `Normals at all ${summary.normals} samples where OpenSubdiv's du × dv does not vanish: p99 ${summary.p99Deg.toFixed(3)}°, p99.9 ${summary.p999Deg.toFixed(3)}° (bound 0.5°); max ${worst('maxNormalDeg').toFixed(3)}° (bound 2° per shape, no sample excluded but those), of which ${sum('innerNormalsChecked')} strictly inside the innermost cells (max ${worst('innerMaxNormalDeg').toFixed(4)}°; ${sum('innerTriaged')} over 2°) and ${sum('degenerateCapSamples')} in end caps at vertices without a normal (interior valence 2; max ${worst('maxDegenerateCapDeg').toFixed(4)}°); ${sum('zeroNormals')} samples where OpenSubdiv's du × dv vanishes (not compared).`
      : '',
    '',
    'By kind of feature (the shapes named for it, a shape with two kinds in both; all shapes at the end):',
    '',
    '| kind | shapes | normals compared | largest shape p99.9 ° | max ° | of which inside innermost cells: max ° |',
    '| --- | ---: | ---: | ---: | ---: | ---: |',
    ...FEATURE_KINDS.map(([kind, re]) => {
      const rs = lrows.filter((r) => re.test(r.shape));
      const n = rs.reduce((s, r) => s + r.normalsChecked, 0);
      const m = (k) => Math.max(...rs.map((r) => r[k] || 0));
      // The samples are not kept: the kind's p99.9 as the largest of its shapes' own.
      return `| ${kind} | ${rs.length} | ${n} | ${m('p999NormalDeg').toFixed(3)} | ${m('maxNormalDeg').toFixed(3)} | ${m('innerMaxNormalDeg').toFixed(3)} |`;
    }),
    '',
    '| shape | samples | max error / diag (grid) | toward corners | on regular patches | normals compared | normal p99.9 ° | max ° | inside innermost cells: samples, max ° | du × dv = 0 | result |',
    '| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |',
    ...lrows.map(
      (r) =>
        `| ${r.shape} | ${r.samples} | ${r.maxError.toExponential(1)} | ${r.maxCornerError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.normalsChecked} | ${r.p999NormalDeg.toFixed(3)} | ${r.maxNormalDeg.toFixed(3)} | ${r.innerNormalsChecked}, ${r.innerMaxNormalDeg.toFixed(3)} | ${r.zeroNormals} | ${r.ok ? 'ok' : `FAIL: ${r.problem}`} |`,
    ),
  ];
  replaceSection(doc, 'Limit surface vs OpenSubdiv PatchTable (table)', out.join('\n'));
  console.log(`wrote the limit table to ${doc}`);
}

const fvarPath = join(root, 'build', 'conformance', 'fvar.json');
if (existsSync(fvarPath)) {
  const frows = JSON.parse(readFileSync(fvarPath, 'utf8'));
  const worst = (k) => Math.max(...frows.map((r) => r[k] || 0));
  const shapes = new Map();
  for (const r of frows) {
    const s = shapes.get(r.shape) ?? { modes: [], refine: 0, limit: 0, regular: 0, samples: r.samples, levels: r.levels, notes: [] };
    s.modes.push(r.mode);
    s.refine = Math.max(s.refine, r.maxRefineError);
    s.limit = Math.max(s.limit, r.maxLimitError);
    s.regular = Math.max(s.regular, r.maxRegularError);
    if (!r.ok) s.notes.push(`${r.mode}: FAIL: ${r.problem}`);
    shapes.set(r.shape, s);
  }
  const out = [
    `${shapes.size} shapes with UVs, ${frows.length} shape × mode runs, ${frows.filter((r) => !r.ok).length} failing.`,
    `Worst over all runs (max |Δu|, |Δv|, UV units): refined ${worst('maxRefineError').toExponential(1)} (bound 4e-15), limit ${worst('maxLimitError').toExponential(1)} (bound 8e-5), on OpenSubdiv's regular and linear face-varying patches ${worst('maxRegularError').toExponential(1)} (bound 1e-14).`,
    '',
    '| shape | modes | levels | limit samples per mode | max refined error | max limit error | on regular patches | result |',
    '| --- | --- | ---: | ---: | ---: | ---: | ---: | --- |',
    ...[...shapes].map(
      ([name, s]) =>
        `| ${name} | ${s.modes.length === 6 ? 'all six' : s.modes.join(', ')} | 1–${s.levels} | ${s.samples} | ${s.refine.toExponential(1)} | ${s.limit.toExponential(1)} | ${s.regular.toExponential(1)} | ${s.notes.length ? s.notes.join('; ') : 'ok'} |`,
    ),
  ];
  replaceSection(doc, 'Face-varying UVs vs OpenSubdiv (table)', out.join('\n'));
  console.log(`wrote the face-varying table to ${doc}`);
}
