/**
 * Errors are values with a kind, a message and a location (docs/architecture.md, Conventions).
 * Every failure the library reports on user input is a `CcError`; anything else
 * escaping the library is a bug.
 */

/** What went wrong, in categories a caller can switch on. */
export type CcErrorKind =
  | 'parse' // malformed OBJ text
  | 'topology' // faces that do not form a mesh we can subdivide
  | 'geometry' // NaN / Inf coordinates and similar
  | 'option' // an invalid option value
  | 'io' // file system (Node-only helpers and CLI)
  | 'limit' // a size or budget exceeded
  | 'gpu'; // WebGPU unavailable, or a GPU resource the caller passed that cannot be used

/** Where it went wrong; every field optional, the more the better. */
export interface CcLocation {
  file?: string;
  /** 1-based line number in `file`. */
  line?: number;
  /** 0-based face index in the cage. */
  face?: number;
  /** 0-based vertex index in the cage. */
  vertex?: number;
  /** 0-based edge index in the topology. */
  edge?: number;
}

export class CcError extends Error {
  readonly kind: CcErrorKind;
  readonly location: CcLocation;
  readonly detail: string;

  constructor(kind: CcErrorKind, detail: string, location: CcLocation = {}) {
    super(formatLocation(location) + detail);
    this.name = 'CcError';
    this.kind = kind;
    this.detail = detail;
    this.location = location;
  }
}

/** `file:line: ` / `face 3: ` prefix, empty when nothing is known. */
export function formatLocation(loc: CcLocation): string {
  const parts: string[] = [];
  if (loc.file !== undefined) parts.push(loc.line !== undefined ? `${loc.file}:${loc.line}` : loc.file);
  else if (loc.line !== undefined) parts.push(`line ${loc.line}`);
  if (loc.face !== undefined) parts.push(`face ${loc.face}`);
  if (loc.vertex !== undefined) parts.push(`vertex ${loc.vertex}`);
  if (loc.edge !== undefined) parts.push(`edge ${loc.edge}`);
  return parts.length ? `${parts.join(': ')}: ` : '';
}

export function isCcError(e: unknown): e is CcError {
  return e instanceof CcError;
}
