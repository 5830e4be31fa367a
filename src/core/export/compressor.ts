/**
 * The Deflate step of the GeoTIFF writers, as a function the caller injects.
 *
 * src/core stays pure (no node:*, no DOM), yet the CLI wants node:zlib (native, 2–4× faster than JavaScript) and the
 * browser may want CompressionStream. So the writers take a `Deflate` and default to fflate, which runs everywhere.
 * Whatever is injected must produce a zlib stream (RFC 1950: header, Deflate data, Adler-32), as TIFF compression 8
 * requires; the bytes may differ between implementations, the decoded strips may not.
 */
import { zlibSync } from 'fflate';

/** Compress `data` into a zlib stream (RFC 1950) at `level` 1…9. Must not keep or modify `data`. */
export type Deflate = (data: Uint8Array, level: number) => Uint8Array;

/** Like Deflate, for compressors that run off the calling thread (node:zlib's threadpool, CompressionStream). */
export type AsyncDeflate = (data: Uint8Array, level: number) => Promise<Uint8Array>;

/** fflate's zlib, pure JavaScript. fflate's default hash table for ~256 KiB inputs is far bigger than the cache;
 *  mem 3 measured 2–3× faster at level 1 on elevation data for the same size (±0.1 %). */
export const fflateDeflate: Deflate = (data, level) =>
  zlibSync(data, { level: clampLevel(level), mem: 3 });

/** Deflate levels are 1…9 here: 0 (stored) is what compression 'none' is for. */
export function clampLevel(l: number): 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 {
  return Math.max(1, Math.min(9, Math.round(l))) as 1;
}
