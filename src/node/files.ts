/**
 * Node-only file helpers with the project's error conventions: every failure is a `CcError`
 * of kind 'io' naming the path; nothing the user has is overwritten unless asked.
 */
import { existsSync, readFileSync, realpathSync, renameSync, statSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { CcError } from '../mesh/errors.js';
import { decodeObjBytes } from '../mesh/fileKind.js';
import { type ObjParseResult, parseObj, writeObj } from '../mesh/obj.js';
import { type LoadedCage, type ReadCageOptions, extensionOf, readCage } from '../mesh/formats.js';
import {
  type NormalTessellationLike,
  type PartRange,
  type TessellationLike,
  type UVTessellationLike,
  splitTessellation,
  writeGlb,
  writeGltf,
} from '../mesh/gltf.js';
import { type Cage, makeCage } from '../mesh/cage.js';

/** The name messages give an input path: `-` is standard input. */
export function inputName(path: string): string {
  return path === '-' ? '<stdin>' : path;
}

/** The file's text; `-` reads standard input. */
export function readTextFile(path: string): string {
  return readFile(path, 'utf8');
}

/** The file's bytes (a PNG texture); errors as readTextFile's. */
export function readBinaryFile(path: string): Uint8Array {
  return readFile(path, null);
}

function readFile(path: string, encoding: 'utf8'): string;
function readFile(path: string, encoding: null): Uint8Array;
function readFile(path: string, encoding: 'utf8' | null): string | Uint8Array {
  try {
    if (path === '-') return encoding ? readFileSync(0, encoding) : new Uint8Array(readFileSync(0));
    if (statSync(path).isDirectory()) throw new CcError('io', 'is a directory, not a file', { file: path });
    return encoding ? readFileSync(path, encoding) : new Uint8Array(readFileSync(path));
  } catch (e) {
    if (e instanceof CcError) throw e;
    const code = (e as NodeJS.ErrnoException).code;
    const why = code === 'ENOENT' ? 'no such file' : code === 'EACCES' ? 'permission denied' : (e as Error).message;
    throw new CcError('io', why, { file: inputName(path) });
  }
}

/** Reads and parses an OBJ file (`-`: standard input); errors name the file and line. */
export function readObjFile(path: string): ObjParseResult {
  // The bytes checked first (mesh/fileKind.ts): a compressed, UTF-16/32, binary or empty file is named.
  return parseObj(decodeObjBytes(readBinaryFile(path), inputName(path)), { file: inputName(path) });
}

/**
 * Reads a cage in any format `readCage` knows (OBJ, USD text, usdz with a text root layer),
 * chosen by the extension; errors name the file and line (and prim, for USD).
 */
export function readCageFile(path: string, options: ReadCageOptions = {}): LoadedCage {
  const bytes = readBinaryFile(path);
  if (path !== '-') return readCage(path, bytes, options);
  // Standard input has no extension: USD text by its header, else OBJ.
  const usda = new TextDecoder()
    .decode(bytes.subarray(0, 16))
    .replace(/^\uFEFF/, '')
    .startsWith('#usda');
  return readCage(inputName(path), bytes, { ...options, format: options.format ?? (usda ? 'usda' : 'obj') });
}

/** Output formats of `writeMeshFile`, by extension. */
export const MESH_OUTPUT_EXTENSIONS = ['.obj', '.gltf', '.glb'] as const;

/** The output format for `path` ('-' is OBJ on standard output); a CcError for any other extension. */
export function meshOutputFormat(path: string): 'obj' | 'gltf' | 'glb' {
  if (path === '-') return 'obj';
  const ext = extensionOf(path);
  if (ext === '.obj' || ext === '.gltf' || ext === '.glb') return ext.slice(1) as 'obj' | 'gltf' | 'glb';
  throw new CcError(
    'option',
    `unknown output format '${ext || '(no extension)'}': write ${MESH_OUTPUT_EXTENSIONS.join(', ')} (or - for OBJ on standard output)`,
    { file: path },
  );
}

export interface MeshOutput {
  /** The cage the tessellation came from and its parts (one glTF mesh each). */
  cage: Cage;
  parts: PartRange[];
  mesh: TessellationLike;
  uv?: UVTessellationLike | null;
  /** Normals split along hard edges (tess/hardEdges.ts), written instead of the mesh's shared ones. */
  normals?: NormalTessellationLike | null;
  /** OBJ: the header comment, and significant digits (9 for float32 GPU output). */
  header?: string;
  precision?: number;
  generator?: string;
}

/**
 * Writes a tessellation as OBJ (`v`, `vt`, `vn`, `f v/vt/vn`), glTF (`.gltf` + `.bin` beside
 * it) or GLB, by the extension of `path` ('-': OBJ to standard output). Returns what was
 * written, for the CLI's report.
 */
export async function writeMeshFile(
  path: string,
  out: MeshOutput,
  opts: WriteOptions = {},
): Promise<{ files: string[]; vertices: number; repairedNormals: number }> {
  const format = meshOutputFormat(path);
  const { mesh } = out;
  if (format === 'obj') {
    const faces: number[][] = [];
    for (let i = 0; i < mesh.triangles.length; i += 3) faces.push([mesh.triangles[i]!, mesh.triangles[i + 1]!, mesh.triangles[i + 2]!]);
    const uv = out.uv ?? null;
    const outCage = makeCage(mesh.positions, faces, uv ? { uvs: Float64Array.from(uv.uvs), faceUVs: uv.uvTriangles } : {});
    const text = writeObj(outCage, {
      ...objNormals(out),
      ...(out.header !== undefined ? { header: out.header } : {}),
      ...(out.precision !== undefined ? { precision: out.precision } : {}),
    });
    if (path === '-') process.stdout.write(text);
    else writeTextFile(path, text, opts);
    return { files: path === '-' ? [] : [path], vertices: mesh.positions.length / 3, repairedNormals: 0 };
  }
  const split = splitTessellation(out.cage, out.parts, mesh, out.uv ?? undefined, out.normals ?? undefined);
  const vertices = split.meshes.reduce((s, m) => s + m.positions.length / 3, 0);
  const generator = out.generator ?? 'ccsubdiv';
  if (format === 'glb') {
    writeTextFile(path, await writeGlb(split.meshes, { generator }), opts);
    return { files: [path], vertices, repairedNormals: split.repairedNormals };
  }
  const binPath = path.replace(/\.gltf$/i, '.bin');
  const { json, bin } = await writeGltf(split.meshes, basename(binPath), { generator });
  const protect = opts.protect ?? [];
  writeTextFile(binPath, bin, { ...opts, protect });
  writeTextFile(path, json, opts);
  return { files: [path, binPath], vertices, repairedNormals: split.repairedNormals };
}

/** The `vn` of a tessellation's OBJ: the split normals with a normal index per corner, else one per vertex. */
export function objNormals(out: Pick<MeshOutput, 'mesh' | 'normals'>): { normals: Float64Array; faceNormals?: Uint32Array } {
  const split = out.normals;
  if (!split) return { normals: Float64Array.from(out.mesh.normals) };
  if (split.normalTriangles.length !== out.mesh.triangles.length)
    throw new CcError(
      'option',
      `the split normals have ${split.normalTriangles.length / 3} triangles, the surface ${out.mesh.triangles.length / 3}`,
    );
  return { normals: Float64Array.from(split.normals), faceNormals: split.normalTriangles };
}

export interface WriteOptions {
  /** Replace an existing file (never one of `protect`). */
  force?: boolean;
  /** Paths that must never be written (the inputs). */
  protect?: string[];
}

function sameFile(a: string, b: string): boolean {
  try {
    return realpathSync(a) === realpathSync(b);
  } catch {
    return resolve(a) === resolve(b);
  }
}

/**
 * Writes `content` (text or bytes) to `path` via a temporary file and a rename, so a failed write never
 * leaves half a file. Refuses to replace an existing file without `force`, and an input
 * file ever.
 */
export function writeTextFile(path: string, content: string | Uint8Array, opts: WriteOptions = {}): void {
  for (const p of opts.protect ?? []) {
    if (existsSync(path) && sameFile(path, p)) {
      throw new CcError('io', 'refusing to overwrite the input file', { file: path });
    }
  }
  if (existsSync(path) && !opts.force) {
    throw new CcError('io', 'already exists; pass --force to replace it', { file: path });
  }
  const dir = dirname(path);
  if (!existsSync(dir)) throw new CcError('io', `directory ${dir} does not exist`, { file: path });
  const tmp = join(dir, `.${basename(path)}.${process.pid}.tmp`);
  try {
    writeFileSync(tmp, content);
    renameSync(tmp, path);
  } catch (e) {
    throw new CcError('io', (e as Error).message, { file: path });
  }
}
