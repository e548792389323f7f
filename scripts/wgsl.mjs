#!/usr/bin/env node
/**
 * WGSL as TypeScript strings: writes `src/gpu/shaders/generated.ts`, one exported const per
 * `src/gpu/shaders/*.wgsl` file, so shader source is an ordinary ES import under `tsc` (Node,
 * dist/), vitest and Vite alike — no loader, no `?raw`, no fs at run time.
 *
 *   src/gpu/shaders/render.wgsl     → export const renderWgsl = "…";
 *   src/gpu/shaders/tess-eval.wgsl  → export const tessEvalWgsl = "…";
 *   (file name without `.wgsl`, split at `-`, `_` and `.`, camelCased, plus `Wgsl`)
 *
 * Import it as `import { renderWgsl } from './shaders/generated.js';`.
 *
 * Includes: a line `// #include "x.wgsl"` is replaced by src/gpu/shaders/x.wgsl (its own
 * includes resolved the same way), each file at most once per shader (a second include of it is
 * dropped), so each shader names its own dependencies and the const holds the whole module
 * (the points' bindings, src/gpu/points.ts, are the one part added at run time). A missing file
 * is an error naming the including file and line.
 *
 * The layout: `// #include "layout.wgsl"` is not a file but the CPU↔GPU layout of
 * src/gpu/layout.ts (the plan table's H_* header words, the shared constants, the uniform
 * structs) declared in WGSL, so that TypeScript defines each of them once. Node 20 cannot import
 * .ts, so the generator transpiles layout.ts and the leaf modules it imports with the
 * `typescript` package (transpileModule: no type check, no loader hooks, synchronous — the
 * viewer's and vitest's configs call generateWgsl() at load) and evaluates them in a fresh VM
 * context; only relative imports are followed (layout.ts's header has the rules). It is also
 * exported as `layoutWgsl`, to read.
 *
 * Who runs it: `npm run build` and `npm run typecheck` (the `prebuild` / `pretypecheck`
 * scripts), and vitest (vitest.config.ts calls `generateWgsl()` when it loads and again when a
 * .wgsl file or the layout changes in watch mode). So adding a shader is: drop `name.wgsl` into
 * src/gpu/shaders/ and import `nameWgsl`. The generated file is in .gitignore — never edit it.
 * It is rewritten only when its content changes (files sorted by name: deterministic output).
 */
import { readFileSync, readdirSync, writeFileSync, existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import vm from 'node:vm';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
export const SHADER_DIR = join(root, 'src', 'gpu', 'shaders');
export const LAYOUT_SOURCE = join(root, 'src', 'gpu', 'layout.ts');
const OUT = join(SHADER_DIR, 'generated.ts');
/**
 * The layout's modules: layout.ts and the leaves it imports (vitest regenerates when one of
 * them changes). Importing another module from them is an error: add it here when it is a leaf.
 */
export const LAYOUT_MODULES = [LAYOUT_SOURCE, join(root, 'src', 'plan', 'records.ts'), join(root, 'src', 'tess', 'factorConstants.ts')];
/** The include name of the generated layout. */
export const LAYOUT_INCLUDE = 'layout.wgsl';

/** `tess-eval` → `tessEvalWgsl`. */
export function constName(file) {
  const parts = file
    .replace(/\.wgsl$/, '')
    .split(/[-_.]+/)
    .filter(Boolean);
  const camel = parts.map((p, i) => (i === 0 ? p[0].toLowerCase() + p.slice(1) : p[0].toUpperCase() + p.slice(1))).join('');
  if (!/^[A-Za-z_$][\w$]*$/.test(camel)) throw new Error(`wgsl.mjs: cannot make an identifier from ${file}`);
  return `${camel}Wgsl`;
}

/**
 * The exports of a TypeScript module and the relative modules it imports, transpiled and run in a
 * fresh VM context (CommonJS inside; `.js` import specifiers name `.ts` files, as under tsc).
 */
export function loadTsModule(file, allowed = LAYOUT_MODULES) {
  const ts = createRequire(import.meta.url)('typescript');
  const cache = new Map();
  const load = (path) => {
    if (cache.has(path)) return cache.get(path).exports;
    const module = { exports: {} };
    cache.set(path, module);
    const source = readFileSync(path, 'utf8');
    const js = ts.transpileModule(source, {
      fileName: path,
      compilerOptions: { module: ts.ModuleKind.CommonJS, target: ts.ScriptTarget.ES2022, verbatimModuleSyntax: false },
    }).outputText;
    const require = (spec) => {
      const from = relative(root, path);
      if (!spec.startsWith('.')) throw new Error(`wgsl.mjs: ${from} imports '${spec}': layout modules import only relative leaves`);
      const target = join(dirname(path), spec.replace(/\.js$/, '.ts'));
      if (!allowed.includes(target)) {
        throw new Error(`wgsl.mjs: ${from} imports ${relative(root, target)}: not among the layout modules (LAYOUT_MODULES)`);
      }
      return load(target);
    };
    vm.runInNewContext(`(function (exports, require, module) {${js}\n})`, {}, { filename: path })(module.exports, require, module);
    return module.exports;
  };
  return load(file);
}

/** A WGSL literal for a layout constant of type `type` (src/gpu/layout.ts WgslScalar). */
function literal(type, value) {
  if (!Number.isFinite(value)) throw new Error(`wgsl.mjs: layout constant value ${value} is not finite`);
  if (type === 'float' || type === 'f32') {
    const text = Number.isInteger(value) ? `${value}.0` : String(value);
    return type === 'f32' ? `${text}f` : text;
  }
  if (!Number.isInteger(value)) throw new Error(`wgsl.mjs: ${type} layout constant ${value} is not an integer`);
  return type === 'u32' ? `${value}u` : type === 'i32' ? `${value}i` : String(value);
}

/** The layout (src/gpu/layout.ts) as WGSL declarations: header words, constants, structs. */
export function layoutWgsl(layout = loadTsModule(LAYOUT_SOURCE)) {
  const { TABLE_SECTIONS, TABLE_HEADER_WORDS, WGSL_CONSTANTS, WGSL_STRUCTS } = layout;
  if (TABLE_SECTIONS.length > TABLE_HEADER_WORDS) {
    throw new Error(`wgsl.mjs: ${TABLE_SECTIONS.length} table sections do not fit a header of ${TABLE_HEADER_WORDS} words`);
  }
  const lines = ['// layout.wgsl: generated by scripts/wgsl.mjs from src/gpu/layout.ts — edit that file, not this.', ''];
  lines.push('// Plan table header words (TABLE_SECTIONS): the offset of each section in `plan`, or (value) the number itself.');
  TABLE_SECTIONS.forEach((s, i) => lines.push(`const H_${s.name} = ${i}u; // ${s.kind === 'value' ? 'value: ' : ''}${s.doc}`));
  lines.push('', '// Shared constants (WGSL_CONSTANTS).');
  for (const c of WGSL_CONSTANTS) lines.push(`const ${c.name} = ${literal(c.type, c.value)};${c.doc ? ` // ${c.doc}` : ''}`);
  for (const s of WGSL_STRUCTS) {
    lines.push('', `// ${s.doc}: ${s.size} bytes.`, `struct ${s.name} {`);
    for (const f of s.fields) lines.push(`  ${f.name}: ${f.type}, // offset ${f.offset}${f.doc ? `: ${f.doc}` : ''}`);
    lines.push('};');
  }
  return `${lines.join('\n')}\n`;
}

/**
 * `file`'s text with its `// #include "x.wgsl"` lines resolved from `sources` (file name →
 * text), each file at most once (`seen` holds those already in); `LAYOUT_INCLUDE` is `layout`.
 */
export function resolveIncludes(file, sources, layout, seen = new Set()) {
  seen.add(file);
  const text = file === LAYOUT_INCLUDE ? layout : sources.get(file);
  if (text === undefined) throw new Error(`wgsl.mjs: no shader ${file}`);
  return text
    .split('\n')
    .map((line, i) => {
      const m = /^\s*\/\/\s*#include\s+"([^"]+)"\s*$/.exec(line);
      if (!m) {
        if (/#include/.test(line) && /^\s*\/\/\s*#/.test(line)) {
          throw new Error(`wgsl.mjs: ${file}:${i + 1}: malformed include (write // #include "x.wgsl")`);
        }
        return line;
      }
      const name = m[1];
      if (name !== LAYOUT_INCLUDE && !sources.has(name)) {
        throw new Error(`wgsl.mjs: ${file}:${i + 1}: includes "${name}", which is not in src/gpu/shaders/`);
      }
      if (seen.has(name)) return `// (${name}: included above)`;
      return `// ---- ${name} (included by ${file}) ----\n${resolveIncludes(name, sources, layout, seen)}// ---- end of ${name} ----`;
    })
    .join('\n');
}

/** Every src/gpu/shaders/*.wgsl file: name → text, sorted by name. */
export function shaderSources() {
  const files = readdirSync(SHADER_DIR)
    .filter((f) => f.endsWith('.wgsl'))
    .sort();
  return new Map(files.map((f) => [f, readFileSync(join(SHADER_DIR, f), 'utf8')]));
}

/** Regenerates the module; returns true when the file changed. */
export function generateWgsl() {
  const sources = shaderSources();
  if (sources.has(LAYOUT_INCLUDE)) {
    throw new Error(`wgsl.mjs: src/gpu/shaders/${LAYOUT_INCLUDE} is the generated layout's name: rename that file`);
  }
  const layout = layoutWgsl();
  const seen = new Map();
  let out = '// Generated by scripts/wgsl.mjs from src/gpu/shaders/*.wgsl and src/gpu/layout.ts — do not edit, do not commit.\n';
  out += `\n/** The CPU↔GPU layout (src/gpu/layout.ts) in WGSL: what \`// #include "${LAYOUT_INCLUDE}"\` brings in. */\n`;
  out += `export const layoutWgsl: string = ${JSON.stringify(layout)};\n`;
  seen.set('layoutWgsl', LAYOUT_INCLUDE);
  for (const f of sources.keys()) {
    const name = constName(f);
    if (seen.has(name)) throw new Error(`wgsl.mjs: ${f} and ${seen.get(name)} both map to ${name}`);
    seen.set(name, f);
    const text = resolveIncludes(f, sources, layout);
    out += `\n/** src/gpu/shaders/${f}, its includes resolved */\nexport const ${name}: string = ${JSON.stringify(text)};\n`;
  }
  if (existsSync(OUT) && readFileSync(OUT, 'utf8') === out) return false;
  writeFileSync(OUT, out);
  return true;
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) generateWgsl();
