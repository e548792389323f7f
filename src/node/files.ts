/**
 * Node-only file helpers with the project's error conventions: every failure is a `CcError`
 * of kind 'io' naming the path; nothing the user has is overwritten unless asked.
 */
import { existsSync, readFileSync, realpathSync, renameSync, statSync, writeFileSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { CcError } from '../mesh/errors.js';
import { type ObjParseResult, parseObj } from '../mesh/obj.js';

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
  return parseObj(readTextFile(path), { file: inputName(path) });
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
