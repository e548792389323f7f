/**
 * src/gpu/shaders/README.md, the mirror table, against the sources: every `fn` of every shader
 * is listed under its file with its kind (entry point or helper), every listed function exists,
 * and every CPU mirror named exists in the TypeScript file named. No device needed.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { SHADER_DIR, shaderSources } from '../../scripts/wgsl.mjs';

const root = join(SHADER_DIR, '..', '..', '..');
const readme = readFileSync(join(SHADER_DIR, 'README.md'), 'utf8');

interface Row {
  fn: string;
  kind: string;
  mirror: string | null;
  where: string;
  line: number;
}

/** The table rows under each `## file.wgsl` heading. */
function parseTable(text: string): Map<string, Row[]> {
  const tables = new Map<string, Row[]>();
  let current: Row[] | null = null;
  text.split('\n').forEach((line, i) => {
    const heading = /^## (\S+\.wgsl)\s*$/.exec(line);
    if (heading) {
      current = [];
      tables.set(heading[1]!, current);
      return;
    }
    const row = /^\|\s*`(\w+)`\s*\|\s*(\w+)\s*\|\s*(?:`([\w.]+)`|—)\s*\|\s*(.*?)\s*\|\s*$/.exec(line);
    if (row && current) current.push({ fn: row[1]!, kind: row[2]!, mirror: row[3] ?? null, where: row[4]!, line: i + 1 });
  });
  return tables;
}

/** Each `fn` of a shader and whether an entry-point attribute precedes it. */
function functions(wgsl: string): Map<string, 'entry' | 'helper'> {
  const out = new Map<string, 'entry' | 'helper'>();
  const lines = wgsl.replace(/\/\/[^\n]*/g, '').split('\n');
  lines.forEach((line, i) => {
    const m = /^\s*fn\s+([A-Za-z_]\w*)\s*\(/.exec(line);
    if (!m) return;
    let k = i - 1;
    while (k >= 0 && lines[k]!.trim() === '') k--;
    const entry = k >= 0 && /@(compute|vertex|fragment)\b/.test(lines[k]!);
    out.set(m[1]!, entry ? 'entry' : 'helper');
  });
  return out;
}

/** Whether `name` is defined in TypeScript `source`: a function, a method, a field or a const. */
function definesName(source: string, name: string): boolean {
  const n = name.replace(/[$]/g, '\\$');
  const modifiers = '(?:(?:export|private|protected|public|static|readonly|async)\\s+)*';
  return new RegExp(`(?:function\\s+${n}\\b|^\\s*${modifiers}${n}\\s*[(<=:]|\\bconst\\s+${n}\\b)`, 'm').test(source);
}

const tables = parseTable(readme);
const sources = shaderSources();

describe('the mirror table (src/gpu/shaders/README.md)', () => {
  it('has a table for every shader and none for a shader that does not exist', () => {
    expect([...tables.keys()].sort()).toEqual([...sources.keys()].sort());
  });

  for (const [file, wgsl] of sources) {
    it(`${file}: every fn is listed with its kind, and every listed fn exists`, () => {
      const fns = functions(wgsl);
      const rows = tables.get(file) ?? [];
      const listed = new Map(rows.map((r) => [r.fn, r]));
      expect(
        [...fns.keys()].filter((f) => !listed.has(f)),
        'fn not in the table',
      ).toEqual([]);
      expect(
        rows.filter((r) => !fns.has(r.fn)).map((r) => `${r.fn} (README.md:${r.line})`),
        'in the table, not in the shader',
      ).toEqual([]);
      expect(
        rows.filter((r) => fns.has(r.fn) && fns.get(r.fn) !== r.kind).map((r) => `${r.fn}: ${r.kind}`),
        'wrong kind',
      ).toEqual([]);
      expect(rows.length, 'a function listed twice').toBe(listed.size);
    });

    it(`${file}: every CPU mirror exists in the TypeScript file named`, () => {
      const missing: string[] = [];
      for (const r of tables.get(file) ?? []) {
        if (r.mirror === null) {
          if (r.where === '') missing.push(`${r.fn}: no mirror and no word on what it is`);
          continue;
        }
        let source: string;
        try {
          source = readFileSync(join(root, r.where), 'utf8');
        } catch {
          missing.push(`${r.fn}: no file ${r.where}`);
          continue;
        }
        const [cls, method] = r.mirror.includes('.') ? r.mirror.split('.') : [null, r.mirror];
        if (cls && !new RegExp(`\\bclass\\s+${cls}\\b`).test(source)) missing.push(`${r.fn}: no class ${cls} in ${r.where}`);
        if (!definesName(source, method!)) missing.push(`${r.fn}: ${r.mirror} not defined in ${r.where}`);
      }
      expect(missing).toEqual([]);
    });
  }
});
