/**
 * What a file is, from its bytes, before it is read as OBJ text: a compressed file, a UTF-16 or
 * UTF-32 text, binary data or an empty file each get a one-line error that names it, instead of
 * a parse of garbage ("the mesh has no faces" for a gzip file, one warning per junk line for a
 * binary one). Library code (no Node imports): the Node reader (node/files.ts) and the viewer
 * both use `decodeObjBytes`.
 *
 * Compressed files are named, not decompressed ("decompress it first"): the reader stays
 * synchronous and dependency-free, and a `.obj.gz` is one `gunzip` away.
 */
import { CcError } from './errors.js';

/** How many leading bytes the checks look at (a few pages: enough for any pattern, O(1) cost). */
const SNIFF_BYTES = 1 << 16;

/** Magic numbers of the compressed and archive formats people send instead of an OBJ. */
const MAGICS: readonly { bytes: readonly number[]; what: string }[] = [
  { bytes: [0x1f, 0x8b], what: 'a gzip-compressed file; decompress it first (gunzip)' },
  { bytes: [0x50, 0x4b, 0x03, 0x04], what: 'a zip archive; extract the OBJ file from it first' },
  { bytes: [0x50, 0x4b, 0x05, 0x06], what: 'an empty zip archive' },
  { bytes: [0x42, 0x5a, 0x68], what: 'a bzip2-compressed file; decompress it first (bunzip2)' },
  { bytes: [0xfd, 0x37, 0x7a, 0x58, 0x5a, 0x00], what: 'an xz-compressed file; decompress it first (unxz)' },
  { bytes: [0x28, 0xb5, 0x2f, 0xfd], what: 'a zstd-compressed file; decompress it first (unzstd)' },
  { bytes: [0x37, 0x7a, 0xbc, 0xaf, 0x27, 0x1c], what: 'a 7z archive; extract the OBJ file from it first' },
];

function startsWith(b: Uint8Array, m: readonly number[]): boolean {
  if (b.length < m.length) return false;
  for (let i = 0; i < m.length; i++) if (b[i] !== m[i]) return false;
  return true;
}

/**
 * Why these bytes are not a text OBJ file, in a few words ("a gzip-compressed file; decompress it
 * first (gunzip)", "UTF-16LE text (byte order mark); save it as UTF-8", "binary data: 61% of the
 * first 4096 bytes are control bytes"), or null when they look like text (ASCII or UTF-8, with
 * perhaps a stray NUL or control byte, which the parser then reports where it is, escaped).
 * Empty and whitespace-only files are `describeEmpty`'s. O(1): looks at the first 64 KB.
 */
export function describeBinary(bytes: Uint8Array): string | null {
  for (const m of MAGICS) if (startsWith(bytes, m.bytes)) return m.what;
  // Byte order marks (UTF-32 first: its little-endian mark starts with UTF-16LE's).
  if (startsWith(bytes, [0xff, 0xfe, 0, 0])) return 'UTF-32LE text (byte order mark); save it as UTF-8';
  if (startsWith(bytes, [0, 0, 0xfe, 0xff])) return 'UTF-32BE text (byte order mark); save it as UTF-8';
  if (startsWith(bytes, [0xff, 0xfe])) return 'UTF-16LE text (byte order mark); save it as UTF-8';
  if (startsWith(bytes, [0xfe, 0xff])) return 'UTF-16BE text (byte order mark); save it as UTF-8';
  const n = Math.min(bytes.length, SNIFF_BYTES);
  if (n === 0) return null;
  // NUL bytes by position mod 4: ASCII as UTF-16 has a NUL in every other byte, as UTF-32 three in four.
  const nulAt = [0, 0, 0, 0];
  let control = 0;
  for (let i = 0; i < n; i++) {
    const c = bytes[i]!;
    if (c === 0) nulAt[i & 3]!++;
    else if (c < 32 && c !== 9 && c !== 10 && c !== 13 && c !== 11 && c !== 12) control++;
    else if (c === 127) control++;
  }
  const nul = nulAt[0]! + nulAt[1]! + nulAt[2]! + nulAt[3]!;
  const quarter = n / 4;
  if (n >= 8) {
    if (nulAt[1]! + nulAt[2]! + nulAt[3]! > 0.9 * 3 * quarter && nulAt[0]! < 0.1 * quarter)
      return 'UTF-32LE text (no byte order mark: NUL bytes in 3 of every 4); save it as UTF-8';
    if (nulAt[0]! + nulAt[1]! + nulAt[2]! > 0.9 * 3 * quarter && nulAt[3]! < 0.1 * quarter)
      return 'UTF-32BE text (no byte order mark: NUL bytes in 3 of every 4); save it as UTF-8';
    const odd = nulAt[1]! + nulAt[3]!,
      even = nulAt[0]! + nulAt[2]!;
    if (odd > 0.8 * (n / 2) && even < 0.1 * (n / 2)) return 'UTF-16LE text (no byte order mark: NUL in every other byte); save it as UTF-8';
    if (even > 0.8 * (n / 2) && odd < 0.1 * (n / 2)) return 'UTF-16BE text (no byte order mark: NUL in every other byte); save it as UTF-8';
  }
  // Text has next to no control bytes; binary data (an image, a mesh in a binary format, random
  // bytes) has them everywhere. A few in a text file are left to the parser to locate.
  const bad = nul + control;
  if (bad > 8 && bad > n / 64) return `binary data: ${Math.round((100 * bad) / n)}% of the first ${n} bytes are NUL or control bytes`;
  return null;
}

/** "an empty file" / "only whitespace" when `text` has no statement at all, else null. */
export function describeEmpty(text: string): string | null {
  if (text.length === 0 || (text.length === 1 && text.charCodeAt(0) === 0xfeff)) return 'an empty file (no vertices, no faces)';
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    if (!(c === 32 || (c >= 9 && c <= 13) || c === 0xfeff)) return null;
  }
  return 'only whitespace (no vertices, no faces)';
}

/**
 * The bytes of an OBJ file as text, or a `parse` CcError naming the file for what it is: "not a
 * text OBJ file: a gzip-compressed file; decompress it first (gunzip)", "...: UTF-16LE text ...",
 * "...: binary data ...", or "empty OBJ file: ...". Invalid UTF-8 in an otherwise text file is
 * decoded with replacement characters (a Latin-1 comment is harmless; elsewhere the parser names
 * the token).
 */
export function decodeObjBytes(bytes: Uint8Array, file?: string): string {
  const at = file !== undefined ? { file } : {};
  const binary = describeBinary(bytes);
  if (binary !== null) throw new CcError('parse', `not a text OBJ file: ${binary}`, at);
  const text = new TextDecoder('utf-8').decode(bytes);
  const empty = describeEmpty(text);
  if (empty !== null) throw new CcError('parse', `empty OBJ file: ${empty}`, at);
  return text;
}

/**
 * `s` safe to print on a terminal, at most `max` characters: control and other non-printing
 * characters escaped (`\0`, `\t`, `\x1b`, `\u200b`), the rest as is.
 */
export function printable(s: string, max = 60): string {
  let out = '';
  for (const ch of s) {
    if (out.length >= max) return `${out}...`;
    const c = ch.codePointAt(0)!;
    if (c === 0) out += '\\0';
    else if (c === 9) out += '\\t';
    else if (c === 10) out += '\\n';
    else if (c === 13) out += '\\r';
    else if (c < 32 || (c >= 0x7f && c < 0xa0)) out += `\\x${c.toString(16).padStart(2, '0')}`;
    else if (
      (c >= 0x200b && c <= 0x200f) ||
      (c >= 0x2028 && c <= 0x202e) ||
      (c >= 0x2060 && c <= 0x206f) ||
      c === 0xfeff ||
      (c >= 0xfff9 && c <= 0xfffb)
    ) {
      out += `\\u${c.toString(16).padStart(4, '0')}`;
    } else out += ch;
  }
  return out;
}

/** Warnings for one file, at most `max` (then one "and N more"), each message printable. */
export function capWarnings<W extends { message: string }>(warnings: readonly W[], max = 5): { shown: W[]; more: number } {
  const shown = warnings.slice(0, max).map((w) => ({ ...w, message: printable(w.message, 200) }));
  return { shown, more: Math.max(0, warnings.length - max) };
}
