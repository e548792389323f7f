/** CRC-32 (the ZIP and PNG one) of `bytes`. */
export function crc32(bytes: Uint8Array): number;
/** The ZIP archive of `files`, as one Buffer. */
export function zipFiles(files: { name: string; data: Uint8Array }[]): Buffer;
/** The entries of a ZIP archive written by zipFiles (for tests). */
export function unzipFiles(zip: Uint8Array): Promise<{ name: string; data: Uint8Array }[]>;
