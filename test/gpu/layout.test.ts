/**
 * The CPU↔GPU layout has one source (src/gpu/layout.ts) and scripts/wgsl.mjs declares it in
 * WGSL: every layout name a shader uses is one TypeScript defines, no shader defines one of them
 * itself, and the includes resolve (a missing one is an error, each file comes in once). No
 * device needed: the shaders are read as text.
 */
import { describe, expect, it } from 'vitest';
import { LAYOUT_INCLUDE, layoutWgsl, loadTsModule, resolveIncludes, shaderSources } from '../../scripts/wgsl.mjs';
import {
  ADAPTIVE_UNIFORM,
  DISP_UNIFORM,
  TABLE_HEADER_WORDS,
  TABLE_SECTIONS,
  TriangleInfo,
  WGSL_CONSTANTS,
  WGSL_STRUCTS,
  fieldOffset,
  packStruct,
  wgslStruct,
} from '../../src/gpu/layout.js';
import { CellKind, LINE_DEPTH, NO_LINES, RING_STRIDE } from '../../src/plan/records.js';
import { ERROR_SAFETY, FACE_GRID } from '../../src/tess/factorConstants.js';

const sources = shaderSources();
const layout = layoutWgsl();

/** WGSL without comments (line comments; the shaders have no block comments). */
const code = (text: string) => text.replace(/\/\/[^\n]*/g, '');
/** Names declared at module scope by `const`, `override` or `struct`. */
const declared = (text: string) => [...code(text).matchAll(/^\s*(?:const|override|struct)\s+([A-Za-z_]\w*)/gm)].map((m) => m[1]!);
/** ALL_CAPS identifiers used (the constants' naming: H_*, CELL_*, RING_STRIDE, …). */
const constantsUsed = (text: string) =>
  new Set([...code(text).matchAll(/\b([A-Z][A-Z0-9]*_[A-Z0-9_]+|[A-Z]{2,}[0-9]*)\b/g)].map((m) => m[1]!));
/** Struct type names used in declarations (`var<uniform> x: Name`, `x: Name,`, `-> Name`). */
const typesUsed = (text: string) => new Set([...code(text).matchAll(/(?::|->)\s*([A-Z][A-Za-z0-9]*)\b/g)].map((m) => m[1]!));

/** Every name the generated layout declares. */
const layoutNames = new Set(declared(layout));
const sectionNames = new Set(TABLE_SECTIONS.map((s) => `H_${s.name}`));

describe('the layout source', () => {
  it('generates one header word per table section, the shared constants and the structs', () => {
    expect(TABLE_SECTIONS.length).toBeLessThanOrEqual(TABLE_HEADER_WORDS);
    TABLE_SECTIONS.forEach((s, i) => expect(layout).toContain(`const H_${s.name} = ${i}u;`));
    for (const c of WGSL_CONSTANTS) expect(layoutNames.has(c.name)).toBe(true);
    for (const s of WGSL_STRUCTS) expect(layout).toContain(`struct ${s.name} {`);
    // The values are TypeScript's: the generated WGSL agrees with the CPU's constants.
    expect(layout).toContain(`const RING_STRIDE = ${RING_STRIDE}u;`);
    expect(layout).toContain(`const CELL_RING = ${CellKind.Ring};`);
    expect(layout).toContain(`const NO_LINES = ${NO_LINES}u;`);
    expect(layout).toContain(`const LINE_DEPTH = ${LINE_DEPTH}u;`);
    expect(layout).toContain(`const FACE_GRID = ${FACE_GRID}u;`);
    expect(layout).toContain(`const ERROR_SAFETY = ${ERROR_SAFETY}.0;`);
    expect(layout).toContain(`const HIDE_EDGE_2 = ${TriangleInfo.HIDE_EDGE_2}u;`);
  });

  it('lays structs out by WGSL rules and packs fields by name', () => {
    // 64 (mat4x4f) + 16 (vec4f) + 8 (vec2f) + 10 scalars = 128 bytes, maxFactor at 96.
    expect(ADAPTIVE_UNIFORM.size).toBe(128);
    expect(fieldOffset(ADAPTIVE_UNIFORM, 'maxFactor')).toBe(96);
    expect(fieldOffset(ADAPTIVE_UNIFORM, 'cullRadius')).toBe(124);
    expect(DISP_UNIFORM.size).toBe(48);
    // Alignment: a vec4f after a u32 starts at 16; the size rounds up to the struct's alignment.
    const s = wgslStruct('T', '', { a: ['u32', ''], b: ['vec4f', ''], c: ['vec2u', ''] });
    expect(s.fields.map((f) => f.offset)).toEqual([0, 16, 32]);
    expect(s.size).toBe(48);
    const data = new ArrayBuffer(ADAPTIVE_UNIFORM.size);
    packStruct(ADAPTIVE_UNIFORM, { maxFactor: 64, errorPx: 0.5, eye: [1, 2, 3, 1] }, data);
    expect(new Uint32Array(data)[24]).toBe(64);
    expect(new Float32Array(data)[22]).toBe(0.5);
    expect(Array.from(new Float32Array(data, 64, 4))).toEqual([1, 2, 3, 1]);
    expect(() => packStruct(ADAPTIVE_UNIFORM, { eye: [1, 2, 3] }, data)).toThrow(/eye takes 4 numbers/);
  });

  it('the generator loads only leaf modules', () => {
    expect(() => loadTsModule(new URL('../../src/gpu/planTable.ts', import.meta.url).pathname)).toThrow(/not among the layout modules/);
  });
});

describe('the shaders and the layout', () => {
  for (const [file, text] of sources) {
    it(`${file}: uses only layout names TypeScript defines, and defines none itself`, () => {
      const own = declared(text);
      // No shader declares a layout name (it would be a second definition, or a redeclaration error).
      expect(
        own.filter((n) => layoutNames.has(n)),
        'declared in the shader and in src/gpu/layout.ts',
      ).toEqual([]);
      // Every header word it reads is a table section.
      const headerWords = [...constantsUsed(text)].filter((n) => n.startsWith('H_'));
      expect(
        headerWords.filter((n) => !sectionNames.has(n)),
        'H_* names with no section in TABLE_SECTIONS',
      ).toEqual([]);
      // Every constant and struct type the resolved module uses is declared in it: by the layout
      // (TypeScript) or by one of its own files.
      const resolved = resolveIncludes(file, sources, layout);
      const known = new Set(declared(resolved));
      const builtins = /^(?:vec|mat|array|atomic|ptr|texture|sampler)/;
      expect(
        [...constantsUsed(resolved)].filter((n) => !known.has(n)),
        'constants used but not declared',
      ).toEqual([]);
      expect(
        [...typesUsed(resolved)].filter((n) => !known.has(n) && !builtins.test(n)),
        'struct types used but not declared',
      ).toEqual([]);
      // A shader that reads the layout names the include (directly or through another shader).
      const usesLayout = [...constantsUsed(text)].some((n) => layoutNames.has(n)) || [...typesUsed(text)].some((n) => layoutNames.has(n));
      if (usesLayout) expect(resolved).toContain(`---- ${LAYOUT_INCLUDE} (included by`);
    });
  }
});

describe('includes', () => {
  const files = new Map([
    ['a.wgsl', '// #include "b.wgsl"\n// #include "c.wgsl"\nfn a() {}\n'],
    ['b.wgsl', '// #include "d.wgsl"\nfn b() {}\n'],
    ['c.wgsl', '// #include "d.wgsl"\n// #include "layout.wgsl"\nfn c() {}\n'],
    ['d.wgsl', '// #include "a.wgsl"\nfn d() {}\n'],
    ['bad.wgsl', 'fn x() {}\n// #include "missing.wgsl"\n'],
    ['typo.wgsl', '//#include missing.wgsl\n'],
  ]);

  it('brings each file in once, its own includes first (a cycle ends at a file already in)', () => {
    const out = resolveIncludes('a.wgsl', files, 'const L = 1u;\n');
    expect(out.match(/fn d\(\)/g)).toHaveLength(1);
    expect(out.match(/fn a\(\)/g)).toHaveLength(1);
    expect(out.match(/const L = 1u;/g)).toHaveLength(1);
    expect(out.indexOf('fn d()')).toBeLessThan(out.indexOf('fn b()'));
    expect(out.indexOf('fn b()')).toBeLessThan(out.indexOf('fn c()'));
  });

  it('a missing include is an error naming the file and line', () => {
    expect(() => resolveIncludes('bad.wgsl', files, '')).toThrow(/bad\.wgsl:2: includes "missing\.wgsl"/);
    expect(() => resolveIncludes('typo.wgsl', files, '')).toThrow(/typo\.wgsl:1: malformed include/);
  });

  it('the real shaders: each module holds evaluate.wgsl once where it needs it', () => {
    for (const file of ['tessellate.wgsl', 'adaptive.wgsl', 'displace.wgsl', 'ring.wgsl']) {
      const out = resolveIncludes(file, sources, layout);
      expect(out.match(/^fn evaluatePtex\(/gm), file).toHaveLength(1);
      expect(out.match(/^const H_PTEX = /gm), file).toHaveLength(1);
    }
  });
});
