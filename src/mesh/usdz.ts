/**
 * The root layer of a `.usdz` package. A usdz is a zip archive whose entries are stored
 * uncompressed (the USDZ specification requires it, so layers can be read in place); its
 * first entry is the root layer. This reads the zip's central directory, nothing else: no
 * inflate, no zip64. Library code: no Node imports.
 */
import { CcError } from './errors.js';

export interface UsdzEntry {
  name: string;
  data: Uint8Array;
}

const EOCD = 0x06054b50,
  CENTRAL = 0x02014b50,
  LOCAL = 0x04034b50;

/** The package's root layer (its first entry), as bytes and its name inside the archive. */
export function usdzRootLayer(bytes: Uint8Array, file?: string): UsdzEntry {
  const where = file !== undefined ? { file } : {};
  const bad = (why: string): never => {
    throw new CcError('parse', `not a readable usdz package: ${why}`, where);
  };
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const u32 = (o: number) => (o + 4 <= bytes.length ? dv.getUint32(o, true) : bad('truncated'));
  const u16 = (o: number) => (o + 2 <= bytes.length ? dv.getUint16(o, true) : bad('truncated'));
  if (bytes.length < 22 || u32(0) !== LOCAL) bad('it does not start with a zip entry');
  // The end-of-central-directory record: the last 22 bytes, or earlier when a comment follows.
  let eocd = -1;
  for (let o = bytes.length - 22; o >= Math.max(0, bytes.length - 22 - 0xffff); o--) {
    if (dv.getUint32(o, true) === EOCD) {
      eocd = o;
      break;
    }
  }
  if (eocd < 0) bad('no zip central directory');
  const count = u16(eocd + 10);
  let at = u32(eocd + 16);
  if (count === 0xffff || at === 0xffffffff) bad('zip64 archives are not supported');
  let first: { name: string; method: number; size: number; local: number } | null = null;
  for (let i = 0; i < count; i++) {
    if (u32(at) !== CENTRAL) bad(`central directory entry ${i} is damaged`);
    const method = u16(at + 10);
    const size = u32(at + 20);
    const nameLen = u16(at + 28),
      extraLen = u16(at + 30),
      commentLen = u16(at + 32);
    const local = u32(at + 42);
    if (at + 46 + nameLen > bytes.length) bad('truncated');
    const name = new TextDecoder().decode(bytes.subarray(at + 46, at + 46 + nameLen));
    if (first === null || local < first.local) first = { name, method, size, local };
    at += 46 + nameLen + extraLen + commentLen;
  }
  if (first === null) bad('the archive is empty');
  const e = first!;
  if (e.method !== 0) bad(`its root layer ${e.name} is compressed (method ${e.method}); usdz entries must be stored uncompressed`);
  if (u32(e.local) !== LOCAL) bad(`the local header of ${e.name} is damaged`);
  const start = e.local + 30 + u16(e.local + 26) + u16(e.local + 28);
  if (start + e.size > bytes.length) bad(`${e.name} runs past the end of the file`);
  return { name: e.name, data: bytes.subarray(start, start + e.size) };
}

/** A zip of stored entries (the usdz layout, 64-byte aligned data): for tests and tools. */
export function writeUsdz(entries: UsdzEntry[]): Uint8Array {
  const enc = new TextEncoder();
  const chunks: Uint8Array[] = [];
  const central: Uint8Array[] = [];
  let offset = 0;
  for (const { name, data } of entries) {
    const nameBytes = enc.encode(name);
    const headerLen = 30 + nameBytes.length;
    // Pad the extra field so the data starts on a 64-byte boundary.
    const pad = (64 - ((offset + headerLen + 4) % 64)) % 64;
    const extraLen = 4 + pad;
    const crc = crc32(data);
    const local = new Uint8Array(headerLen + extraLen);
    const lv = new DataView(local.buffer);
    lv.setUint32(0, LOCAL, true);
    lv.setUint16(4, 20, true);
    lv.setUint32(14, crc, true);
    lv.setUint32(18, data.length, true);
    lv.setUint32(22, data.length, true);
    lv.setUint16(26, nameBytes.length, true);
    lv.setUint16(28, extraLen, true);
    local.set(nameBytes, 30);
    lv.setUint16(headerLen, 0x1986, true); // an unregistered extra-field id for the padding
    lv.setUint16(headerLen + 2, pad, true);
    const c = new Uint8Array(46 + nameBytes.length);
    const cv = new DataView(c.buffer);
    cv.setUint32(0, CENTRAL, true);
    cv.setUint16(4, 20, true);
    cv.setUint16(6, 20, true);
    cv.setUint32(16, crc, true);
    cv.setUint32(20, data.length, true);
    cv.setUint32(24, data.length, true);
    cv.setUint16(28, nameBytes.length, true);
    cv.setUint32(42, offset, true);
    c.set(nameBytes, 46);
    central.push(c);
    chunks.push(local, data);
    offset += local.length + data.length;
  }
  const cdSize = central.reduce((s, c) => s + c.length, 0);
  const end = new Uint8Array(22);
  const ev = new DataView(end.buffer);
  ev.setUint32(0, EOCD, true);
  ev.setUint16(8, entries.length, true);
  ev.setUint16(10, entries.length, true);
  ev.setUint32(12, cdSize, true);
  ev.setUint32(16, offset, true);
  const out = new Uint8Array(offset + cdSize + 22);
  let p = 0;
  for (const c of [...chunks, ...central, end]) {
    out.set(c, p);
    p += c.length;
  }
  return out;
}

let CRC_TABLE: Uint32Array | null = null;
function crc32(data: Uint8Array): number {
  if (!CRC_TABLE) {
    CRC_TABLE = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      CRC_TABLE[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = 0; i < data.length; i++) c = CRC_TABLE[(c ^ data[i]!) & 0xff]! ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
