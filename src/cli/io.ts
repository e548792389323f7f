/**
 * The CLI's inputs and outputs, one place each: `loadCage` reads every input mesh, `writeMesh`
 * writes every output mesh, `writeOutput` every other output; `-` is standard input or output.
 * A new mesh format (by file extension) is a change to these two functions only.
 */
import { readFileSync } from 'node:fs';
import { type Cage, makeCage } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { capWarnings } from '../mesh/fileKind.js';
import { type CagePart, type UsdStageInfo, extensionOf } from '../mesh/formats.js';
import { type ObjWriteOptions, writeObj } from '../mesh/obj.js';
import { writeUsda } from '../mesh/usdaWrite.js';
import { type MeshOutput, inputName, meshOutputFormat, objNormals, readCageFile, writeMeshFile, writeTextFile } from '../node/files.js';
import { type NodeDevice, requestNodeDevice } from '../node/gpu.js';
import { type Args, inputOptions } from './args.js';

/** The package's version: package.json, two levels up from src/cli and from dist/cli alike. */
export const VERSION = (JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as { version: string }).version;

/** Prints parse and topology warnings, one line each, naming the file (and line). */
export function printWarnings(warnings: { line?: number; message: string }[], file: string): void {
  // At most 5 per file, then "and N more"; messages escaped (mesh/fileKind.ts capWarnings).
  const { shown, more } = capWarnings(warnings);
  for (const w of shown) console.error(`ccsubdiv: warning: ${file}${w.line !== undefined ? `:${w.line}` : ''}: ${w.message}`);
  if (more > 0) console.error(`ccsubdiv: warning: ${file}: and ${more} more warning${more === 1 ? '' : 's'}`);
}

export interface LoadedCage {
  cage: Cage;
  /** Parse warnings, not yet printed. */
  warnings: { line?: number; message: string }[];
  /** The name messages give it (`<stdin>` for `-`). */
  name: string;
  /** Which vertices and faces came from which mesh (USD Mesh prims; one part for OBJ). */
  parts: CagePart[];
  /** USD: the stage's upAxis and metersPerUnit. */
  stage?: UsdStageInfo;
}

/**
 * Reads the input mesh at `path` (`-`: standard input) in any format src/mesh/formats.ts
 * knows, by extension: OBJ, USD text, usdz (binary USD is an error naming usdcat); `args`
 * brings --time and --prim. For USD, the stage's units and the meshes read go to stderr.
 * Errors name the file and line (and prim).
 */
export function loadCage(path: string, args?: Args): LoadedCage {
  const r = readCageFile(path, args ? inputOptions(args) : {});
  const name = inputName(path);
  if (r.stage) {
    const st = r.stage;
    const fallback = (authored: boolean) => (authored ? '' : " (not authored: USD's fallback)");
    const n = r.parts.length;
    console.error(
      `ccsubdiv: ${name}: USD stage, upAxis ${st.upAxis}${fallback(st.upAxisAuthored)}, metersPerUnit ${st.metersPerUnit}${fallback(st.metersPerUnitAuthored)}; ${n} mesh${n === 1 ? '' : 'es'}: ${r.parts.map((p) => p.path).join(', ')}`,
    );
  }
  return { cage: r.cage, warnings: r.warnings, name, parts: r.parts, ...(r.stage ? { stage: r.stage } : {}) };
}

export interface OutputOptions {
  force?: boolean;
  /** Paths never written (the inputs; `-` is no path). */
  protect?: string[];
}

/** Writes `content` to `out`, or to standard output for `-`. Returns whether standard output took it (status lines then stay off stdout). */
export function writeOutput(out: string, content: string | Uint8Array, opts: OutputOptions = {}): boolean {
  if (out === '-') {
    process.stdout.write(content);
    return true;
  }
  writeTextFile(out, content, { force: opts.force ?? false, protect: (opts.protect ?? []).filter((p) => p !== '-') });
  return false;
}

/** An output cage's format by extension (`-`: OBJ): .obj or .usda; a CcError for any other. */
export function cageOutputFormat(out: string): 'obj' | 'usda' {
  const ext = out === '-' ? '.obj' : extensionOf(out);
  if (ext === '.obj' || ext === '.usda') return ext === '.obj' ? 'obj' : 'usda';
  throw new CcError(
    'option',
    `unknown output format '${ext || '(no extension)'}' for a cage: write .obj or .usda (or - for OBJ on standard output)`,
    { file: out },
  );
}

/** Writes an output mesh (a cage: OBJ, or USD text for .usda) to `out` (`-`: standard output); see writeOutput. */
export function writeMesh(out: string, cage: Cage, format: ObjWriteOptions, opts: OutputOptions = {}): boolean {
  const text =
    cageOutputFormat(out) === 'usda' ? writeUsda(cage, format.header !== undefined ? { doc: format.header } : {}) : writeObj(cage, format);
  return writeOutput(out, text, opts);
}

/**
 * Writes a tessellation by the extension of `out`: OBJ (`v`, `vt`, `vn`, `f v/vt/vn`;
 * `-`: standard output) through writeMesh, glTF (`.gltf` + `.bin`) or `.glb` with one mesh per
 * cage part (node/files.ts writeMeshFile). Check `meshOutputFormat(out)` before the work.
 */
export async function writeSurface(
  out: string,
  surface: MeshOutput,
  opts: OutputOptions = {},
): Promise<{ stdout: boolean; files: string[]; vertices: number; repairedNormals: number }> {
  const { mesh } = surface;
  if (meshOutputFormat(out) === 'obj') {
    const faces: number[][] = [];
    for (let i = 0; i < mesh.triangles.length; i += 3) faces.push([mesh.triangles[i]!, mesh.triangles[i + 1]!, mesh.triangles[i + 2]!]);
    const uv = surface.uv ?? null;
    const outCage = makeCage(mesh.positions, faces, uv ? { uvs: Float64Array.from(uv.uvs), faceUVs: uv.uvTriangles } : {});
    const format: ObjWriteOptions = {
      ...objNormals(surface),
      ...(surface.header !== undefined ? { header: surface.header } : {}),
      ...(surface.precision !== undefined ? { precision: surface.precision } : {}),
    };
    const stdout = writeMesh(out, outCage, format, opts);
    return { stdout, files: stdout ? [] : [out], vertices: mesh.positions.length / 3, repairedNormals: 0 };
  }
  const r = await writeMeshFile(out, surface, { force: opts.force ?? false, protect: (opts.protect ?? []).filter((p) => p !== '-') });
  return { stdout: false, ...r };
}

/** A WebGPU device for the CLI, or null when there is none and the caller may fall back. */
export async function cliDevice(required: boolean): Promise<NodeDevice | null> {
  try {
    return await requestNodeDevice();
  } catch (e) {
    if (required || !(e instanceof CcError)) throw e;
    return null;
  }
}
