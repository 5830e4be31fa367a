/**
 * The PNG file of a picture: fast-png's encoding plus a pHYs chunk that states the print resolution, so a layout
 * program places a 300 DPI picture at its print size. fast-png 8 reads pHYs but does not write it, so the chunk is
 * inserted here after IHDR (the PNG specification wants it before the first IDAT).
 */
import { encode } from 'fast-png';
import { crc32 } from '../../core/crc32';
import { isPngSignature } from '../../core/readers/png';

export interface RgbaImage { width: number; height: number; data: Uint8ClampedArray }

/** The DPI a PNG download states unless the user chooses another: the usual print resolution. */
export const DEFAULT_DPI = 300;
/** A sensible range: 1 DPI is a billboard seen from afar, 100 000 beyond any printer. */
export const MIN_DPI = 1;
export const MAX_DPI = 100_000;

/** PNG states resolution in pixels per metre (an integer); one inch is 0.0254 m. */
export const pixelsPerMetre = (dpi: number): number => Math.round(dpi / 0.0254);

export function isValidDpi(dpi: number): boolean {
  return Number.isFinite(dpi) && dpi >= MIN_DPI && dpi <= MAX_DPI;
}

const PNG_SIGNATURE_LENGTH = 8;
const IHDR_END = PNG_SIGNATURE_LENGTH + 8 + 13 + 4; // length, type, 13 data bytes, CRC

const chunkType = (png: Uint8Array, at: number) => String.fromCharCode(png[at + 4], png[at + 5], png[at + 6], png[at + 7]);

/** A pHYs chunk (length, type, data, CRC over type and data): the same density across and down, unit metre. */
function physChunk(dpi: number): Uint8Array {
  const ppm = pixelsPerMetre(dpi);
  const chunk = new Uint8Array(12 + 9);
  const v = new DataView(chunk.buffer);
  v.setUint32(0, 9);
  chunk.set([0x70, 0x48, 0x59, 0x73], 4); // "pHYs"
  v.setUint32(8, ppm);
  v.setUint32(12, ppm);
  chunk[16] = 1; // unit: the metre
  v.setUint32(17, crc32(chunk.subarray(4, 17)));
  return chunk;
}

/** The PNG with its resolution set to `dpi` (any pHYs chunk it had replaced). */
export function withDpi(png: Uint8Array, dpi: number): Uint8Array {
  if (!isValidDpi(dpi)) throw new RangeError(`${dpi} DPI is not a resolution a PNG can state; choose ${MIN_DPI} to ${MAX_DPI}.`);
  if (!isPngSignature(png) || png.length < IHDR_END || chunkType(png, PNG_SIGNATURE_LENGTH) !== 'IHDR') {
    throw new Error('The picture is not a PNG file.');
  }
  const view = new DataView(png.buffer, png.byteOffset, png.byteLength);
  // Keep every chunk but an earlier pHYs: they all come before the first IDAT, so the walk stops there.
  const kept: Array<[number, number]> = [];
  let at = IHDR_END, rest = IHDR_END;
  while (at + 12 <= png.length) {
    const type = chunkType(png, at);
    if (type === 'IDAT' || type === 'IEND') break;
    const end = at + 12 + view.getUint32(at);
    if (type === 'pHYs') { kept.push([rest, at]); rest = end; }
    at = end;
  }
  kept.push([rest, png.length]);
  const phys = physChunk(dpi);
  const keptLength = kept.reduce((n, [a, b]) => n + b - a, 0);
  const out = new Uint8Array(IHDR_END + phys.length + keptLength);
  out.set(png.subarray(0, IHDR_END));
  out.set(phys, IHDR_END);
  let o = IHDR_END + phys.length;
  for (const [a, b] of kept) { out.set(png.subarray(a, b), o); o += b - a; }
  return out;
}

/** The picture as an 8-bit RGBA PNG that states `dpi`. */
export function encodePng(img: RgbaImage, dpi: number): Uint8Array {
  return withDpi(encode({ width: img.width, height: img.height, data: img.data, depth: 8, channels: 4 }), dpi);
}
