/**
 * Odd files named for what they are (mesh/fileKind.ts), before any parse: compressed files,
 * UTF-16/UTF-32 by byte order mark and by NUL pattern, binary data, empty and whitespace-only
 * files; NUL and control bytes in messages escaped; warnings capped.
 */
import { gzipSync } from 'node:zlib';
import { describe, expect, it } from 'vitest';
import { capWarnings, decodeObjBytes, describeBinary, describeEmpty, printable } from '../../src/mesh/fileKind.js';
import { parseObj } from '../../src/mesh/obj.js';
import { thrown } from '../helpers.js';

const OBJ = 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n';
const ascii = (s: string) => new TextEncoder().encode(s);

function utf16(s: string, bigEndian: boolean, bom: boolean): Uint8Array {
  const t = (bom ? '\ufeff' : '') + s;
  const b = new Uint8Array(2 * t.length);
  for (let i = 0; i < t.length; i++) {
    const c = t.charCodeAt(i);
    b[2 * i + (bigEndian ? 1 : 0)] = c & 255;
    b[2 * i + (bigEndian ? 0 : 1)] = c >> 8;
  }
  return b;
}

function utf32(s: string, bigEndian: boolean, bom: boolean): Uint8Array {
  const t = (bom ? '\ufeff' : '') + s;
  const b = new Uint8Array(4 * t.length);
  const view = new DataView(b.buffer);
  for (let i = 0; i < t.length; i++) view.setUint32(4 * i, t.charCodeAt(i), !bigEndian);
  return b;
}

/** Deterministic noise (an xorshift), like a binary file's bytes. */
function noise(n: number): Uint8Array {
  const b = new Uint8Array(n);
  let x = 0x9e3779b9;
  for (let i = 0; i < n; i++) {
    x ^= x << 13;
    x ^= x >>> 17;
    x ^= x << 5;
    b[i] = x & 255;
  }
  return b;
}

describe('describeBinary', () => {
  it('text is text: ASCII, UTF-8 with a byte order mark, a Latin-1 comment, one stray NUL', () => {
    expect(describeBinary(ascii(OBJ))).toBeNull();
    expect(describeBinary(Uint8Array.from([0xef, 0xbb, 0xbf, ...ascii(OBJ)]))).toBeNull();
    expect(describeBinary(Uint8Array.from([...ascii('# caf'), 0xe9, ...ascii(`\n${OBJ}`)]))).toBeNull();
    expect(describeBinary(ascii(`v 1 2\u00003\n${OBJ}`))).toBeNull(); // left to the parser, which locates it
    expect(describeBinary(new Uint8Array(0))).toBeNull(); // describeEmpty's
  });

  it('compressed files and archives by magic number', () => {
    expect(describeBinary(gzipSync(OBJ))).toBe('a gzip-compressed file; decompress it first (gunzip)');
    expect(describeBinary(Uint8Array.from([0x50, 0x4b, 3, 4, 20, 0, 0, 0]))).toMatch(/^a zip archive/);
    expect(describeBinary(Uint8Array.from([0x42, 0x5a, 0x68, 0x39, 0x31]))).toMatch(/^a bzip2-compressed file/);
    expect(describeBinary(Uint8Array.from([0xfd, 0x37, 0x7a, 0x58, 0x5a, 0, 0]))).toMatch(/^an xz-compressed file/);
    expect(describeBinary(Uint8Array.from([0x28, 0xb5, 0x2f, 0xfd, 0]))).toMatch(/^a zstd-compressed file/);
  });

  it('UTF-16 and UTF-32, both byte orders, by byte order mark and by NUL pattern', () => {
    for (const big of [false, true]) {
      const order = big ? 'BE' : 'LE';
      expect(describeBinary(utf16(OBJ, big, true))).toBe(`UTF-16${order} text (byte order mark); save it as UTF-8`);
      expect(describeBinary(utf16(OBJ, big, false))).toMatch(new RegExp(`^UTF-16${order} text \\(no byte order mark`));
      expect(describeBinary(utf32(OBJ, big, true))).toBe(`UTF-32${order} text (byte order mark); save it as UTF-8`);
      expect(describeBinary(utf32(OBJ, big, false))).toMatch(new RegExp(`^UTF-32${order} text \\(no byte order mark`));
    }
  });

  it('binary data: random bytes, and a text header followed by them', () => {
    expect(describeBinary(noise(5000))).toMatch(/^binary data: \d+% of the first 5000 bytes are NUL or control bytes$/);
    expect(describeBinary(Uint8Array.from([...ascii(OBJ), ...noise(2000)]))).toMatch(/^binary data/);
  });

  it('looks at a bounded prefix: a gigabyte-sized file costs the same as a small one', () => {
    const big = new Uint8Array(64 << 20).fill(32);
    const t0 = performance.now();
    expect(describeBinary(big)).toBeNull();
    expect(performance.now() - t0).toBeLessThan(1000);
  });
});

describe('decodeObjBytes: one error naming the file for what it is', () => {
  const cases: [string, Uint8Array, RegExp][] = [
    ['gzip', gzipSync(OBJ), /^m\.obj: not a text OBJ file: a gzip-compressed file; decompress it first \(gunzip\)$/],
    [
      'UTF-16LE with a byte order mark',
      utf16(OBJ, false, true),
      /^m\.obj: not a text OBJ file: UTF-16LE text \(byte order mark\); save it as UTF-8$/,
    ],
    ['UTF-16BE without', utf16(OBJ, true, false), /^m\.obj: not a text OBJ file: UTF-16BE text/],
    ['UTF-32LE without', utf32(OBJ, false, false), /^m\.obj: not a text OBJ file: UTF-32LE text/],
    ['binary', noise(3000), /^m\.obj: not a text OBJ file: binary data/],
    ['empty', new Uint8Array(0), /^m\.obj: empty OBJ file: an empty file \(no vertices, no faces\)$/],
    ['whitespace only', ascii(' \n\t\r\n  \n'), /^m\.obj: empty OBJ file: only whitespace \(no vertices, no faces\)$/],
    ['a byte order mark only', Uint8Array.from([0xef, 0xbb, 0xbf]), /^m\.obj: empty OBJ file: an empty file/],
  ];
  it.each(cases)('%s', (_, bytes, message) => {
    const e = thrown(() => decodeObjBytes(bytes, 'm.obj'));
    expect(e.kind).toBe('parse');
    expect(e.location).toEqual({ file: 'm.obj' });
    expect(e.message).toMatch(message);
    expect(e.message).not.toMatch(/[\x00-\x08\x0e-\x1f\x7f]/);
  });

  it('text decodes as UTF-8 and parses', () => {
    const text = decodeObjBytes(Uint8Array.from([0xef, 0xbb, 0xbf, ...ascii(OBJ)]), 'm.obj');
    expect(parseObj(text).cage.faceOffsets.length).toBe(2);
    expect(describeEmpty('# only a comment\n')).toBeNull(); // no faces: topology's error, not an empty file
  });
});

describe('NUL and control bytes in messages: escaped, never raw', () => {
  it('printable escapes NUL, control bytes and invisible format characters', () => {
    expect(printable('1\u00002')).toBe('1\\02');
    expect(printable('a\tb\u001b[31mc\u007f')).toBe('a\\tb\\x1b[31mc\\x7f');
    expect(printable('x\u200by\ufeffz')).toBe('x\\u200by\\ufeffz');
    expect(printable('é ✓')).toBe('é ✓');
    expect(printable('a'.repeat(100), 10)).toBe(`${'a'.repeat(10)}...`);
  });

  it('a NUL byte inside a number is shown as \\0 in the error', () => {
    const e = thrown(() => parseObj('v 0 0 0\nv 1 0\u00005 0\n', { file: 'm.obj' }));
    expect(e.message).toBe("m.obj:2: expected a number, got '0\\05' in 'v x y z [w]'");
  });

  it('an unknown statement of control bytes: escaped in its warning', () => {
    const r = parseObj(`\u0001\u001b[2J junk\n${OBJ}`);
    expect(r.warnings).toHaveLength(1);
    expect(r.warnings[0]!.message).toBe("unsupported '\\x01\\x1b[2J' statement ignored");
  });

  it('capWarnings: at most 5 shown, the rest counted, messages escaped', () => {
    const ws = Array.from({ length: 12 }, (_, i) => ({ line: i + 1, message: `w${i}\u0000` }));
    const { shown, more } = capWarnings(ws);
    expect(shown.map((w) => w.message)).toEqual(['w0\\0', 'w1\\0', 'w2\\0', 'w3\\0', 'w4\\0']);
    expect(more).toBe(7);
    expect(capWarnings(ws.slice(0, 3)).more).toBe(0);
  });
});
