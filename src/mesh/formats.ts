/**
 * One entry point for every cage format, chosen by the file name's extension: `.obj`
 * (parseObj), `.usda` (parseUsda), `.usd` (text or binary, by its first bytes), `.usdz` (its
 * root layer), `.usdc` (binary: a clear error that says how to convert). The CLI, the viewer
 * and the tests all read cages through `readCage`. Library code: no Node imports.
 */
import type { Cage } from './cage.js';
import { CcError } from './errors.js';
import { decodeObjBytes } from './fileKind.js';
import { parseObj } from './obj.js';
import { type CagePart, type UsdStageInfo, crateError, isUsdCrate, parseUsda } from './usda.js';
import { usdzRootLayer } from './usdz.js';

export type { CagePart, UsdStageInfo } from './usda.js';

/** Extensions `readCage` understands. */
export const CAGE_EXTENSIONS = ['.obj', '.usda', '.usd', '.usdc', '.usdz'] as const;

export interface ReadCageOptions {
  /** USD: the time code to read time-sampled attributes at. */
  time?: number;
  /** USD: only the meshes at or below this prim path. */
  prim?: string;
  /** Read as this format whatever the name says (standard input has no extension). */
  format?: 'obj' | 'usda';
}

export interface LoadedCage {
  cage: Cage;
  /** Warnings, with the 1-based line where known. */
  warnings: { line?: number; message: string }[];
  /** Which vertices and faces came from which mesh (one part for OBJ, named after the file). */
  parts: CagePart[];
  /** USD: the stage's upAxis and metersPerUnit. */
  stage?: UsdStageInfo;
  /** The format read. */
  format: 'obj' | 'usda';
}

export function extensionOf(name: string): string {
  const slash = Math.max(name.lastIndexOf('/'), name.lastIndexOf('\\'));
  const dot = name.lastIndexOf('.');
  return dot > slash ? name.slice(dot).toLowerCase() : '';
}

export function isCageFile(name: string): boolean {
  return (CAGE_EXTENSIONS as readonly string[]).includes(extensionOf(name));
}

/**
 * Reads a cage from a file's bytes; `name` is the file name (its extension picks the format;
 * errors name it). `time` and `prim` are for USD, and an error with OBJ.
 */
export function readCage(name: string, bytes: Uint8Array, options: ReadCageOptions = {}): LoadedCage {
  const ext = options.format !== undefined ? `.${options.format}` : extensionOf(name);
  const where = { file: name };
  if (ext === '.obj') {
    if (options.time !== undefined || options.prim !== undefined) {
      throw new CcError('option', `${options.time !== undefined ? '--time' : '--prim'} is for USD stages; ${name} is OBJ`, where);
    }
    // The bytes checked first: a compressed, UTF-16/32, binary or empty file is named (fileKind.ts).
    const r = parseObj(decodeObjBytes(bytes, name), { file: name });
    const nf = r.cage.faceOffsets.length - 1;
    return {
      cage: r.cage,
      warnings: r.warnings,
      parts: [
        {
          path: baseName(name),
          line: 1,
          firstVertex: 0,
          numVertices: r.cage.positions.length / 3,
          firstFace: 0,
          numFaces: nf,
          hasUVs: r.cage.uvs !== undefined,
        },
      ],
      format: 'obj',
    };
  }
  let text: string;
  let label = name;
  if (ext === '.usda') text = decode(bytes);
  else if (ext === '.usdc') throw crateError(name);
  else if (ext === '.usd') {
    if (isUsdCrate(bytes)) throw crateError(name);
    text = decode(bytes);
  } else if (ext === '.usdz') {
    const root = usdzRootLayer(bytes, name);
    label = `${name}[${root.name}]`;
    const rext = extensionOf(root.name);
    if (rext === '.usdc' || isUsdCrate(root.data)) throw crateError(name, `this usdz's root layer ${root.name} is binary USD, which`);
    if (rext !== '.usda' && rext !== '.usd') throw new CcError('parse', `the usdz's first entry ${root.name} is not a USD layer`, where);
    text = decode(root.data);
  } else {
    throw new CcError('option', `unknown cage format '${ext || '(no extension)'}': ccsubdiv reads ${CAGE_EXTENSIONS.join(', ')}`, where);
  }
  const r = parseUsda(text, {
    file: label,
    ...(options.time !== undefined ? { time: options.time } : {}),
    ...(options.prim !== undefined ? { prim: options.prim } : {}),
  });
  return { cage: r.cage, warnings: r.warnings, parts: r.parts, stage: r.stage, format: 'usda' };
}

function decode(bytes: Uint8Array): string {
  return new TextDecoder().decode(bytes);
}

function baseName(name: string): string {
  const slash = Math.max(name.lastIndexOf('/'), name.lastIndexOf('\\'));
  return name.slice(slash + 1);
}
