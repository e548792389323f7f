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
if (!existsSync(refinePath)) {
  console.error('write-doc: build/conformance/refine.json is missing; run the conformance tests first (make docs does)');
  process.exit(1);
}
const rows = JSON.parse(readFileSync(refinePath, 'utf8'));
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
  lines.push(`| ${shape} | ${[...s.modes].join(', ')} | 1–${s.levels} | ${s.faces} | ${s.maxRel.toExponential(1)} | ${s.fails.length ? 'FAIL: ' + s.fails.join('; ') : 'same topology, ok'} |`);
}
replaceSection(doc, 'Uniform refinement vs OpenSubdiv Far (table)', lines.join('\n'));
console.log(`wrote ${doc}`);

const limitPath = join(root, 'build', 'conformance', 'limit.json');
if (existsSync(limitPath)) {
  const lrows = JSON.parse(readFileSync(limitPath, 'utf8'));
  const worst = (k) => Math.max(...lrows.map((r) => r[k] || 0));
  const out = [
    `${lrows.length} shapes, ${lrows.reduce((s, r) => s + r.samples, 0)} samples (9×9 per ptex face), ${lrows.filter((r) => !r.ok).length} failing.`,
    `Worst over all shapes: position ${worst('maxError').toExponential(1)} × diagonal overall (bound 1e-4), ${worst('maxRegularError').toExponential(1)} on OpenSubdiv's regular patches (bound 1e-6), normals ${worst('maxNormalDeg').toFixed(3)}° where both sides evaluate regular patches (bound 0.5°).`,
    '',
    '| shape | samples | max error / diag | on regular patches | normals checked | max normal error ° | result |',
    '| --- | ---: | ---: | ---: | ---: | ---: | --- |',
    ...lrows.map((r) => `| ${r.shape} | ${r.samples} | ${r.maxError.toExponential(1)} | ${r.maxRegularError.toExponential(1)} | ${r.normalsChecked} | ${r.maxNormalDeg.toFixed(3)} | ${r.ok ? 'ok' : 'FAIL: ' + r.problem} |`),
  ];
  replaceSection(doc, 'Limit surface vs OpenSubdiv PatchTable (table)', out.join('\n'));
  console.log(`wrote the limit table to ${doc}`);
}
