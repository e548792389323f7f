/**
 * The CLI's inputs and outputs, one place each: `loadCage` reads every input mesh, `writeMesh`
 * writes every output mesh, `writeOutput` every other output; `-` is standard input or output.
 * A new mesh format (by file extension) is a change to these two functions only.
 */
import { readFileSync } from 'node:fs';
import type { Cage } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type ObjWarning, type ObjWriteOptions, writeObj } from '../mesh/obj.js';
import { inputName, readObjFile, writeTextFile } from '../node/files.js';
import { type NodeDevice, requestNodeDevice } from '../node/gpu.js';

/** The package's version: package.json, two levels up from src/cli and from dist/cli alike. */
export const VERSION = (JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as { version: string }).version;

/** Prints parse and topology warnings, one line each, naming the file (and line). */
export function printWarnings(warnings: { line?: number; message: string }[], file: string): void {
  for (const w of warnings) console.error(`ccsubdiv: warning: ${file}${w.line !== undefined ? `:${w.line}` : ''}: ${w.message}`);
}

export interface LoadedCage {
  cage: Cage;
  /** Parse warnings, not yet printed. */
  warnings: ObjWarning[];
  /** The name messages give it (`<stdin>` for `-`). */
  name: string;
}

/** Reads the input mesh at `path` (`-`: standard input; today OBJ). Errors name the file and line. */
export function loadCage(path: string): LoadedCage {
  const { cage, warnings } = readObjFile(path);
  return { cage, warnings, name: inputName(path) };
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

/** Writes an output mesh (today OBJ) to `out` (`-`: standard output); see writeOutput. */
export function writeMesh(out: string, cage: Cage, format: ObjWriteOptions, opts: OutputOptions = {}): boolean {
  return writeOutput(out, writeObj(cage, format), opts);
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
