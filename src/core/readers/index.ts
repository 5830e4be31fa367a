/**
 * The one entry point for reading a DEM from bytes: detects the format and hands over to its reader.
 * Every failure reaches the caller as a single DemError sentence naming the file; see docs/formats.md.
 */
import { type Dem, DemError, MAX_CELLS } from '../dem';
import { readAsc, looksLikeAsc } from './asc';
import { asDemError, reportProgress } from './common';
import { readGeoTiffBytes, readGeoTiffFromUrl } from './geotiff';
import { looksLikeHtml } from './html';
import { hgtCorner, hgtSizeFor, readHgt } from './hgt';
import { isPngSignature, readPngTile } from './png';
import { isTiffSignature } from './tiff-structure';

export interface ReadOptions {
  /** File name: used for format detection by extension, in messages, and for tile z/x/y. */
  name: string;
  /** Text of the .prj beside an .asc, when present. */
  prj?: string | null;
  /** Explicit tile position for Terrarium/Terrain-RGB PNGs. */
  tile?: { z: number; x: number; y: number };
  /** Explicit PNG encoding. */
  encoding?: 'terrarium' | 'terrainrgb';
  /** Largest grid to load (cells); default MAX_CELLS. */
  maxCells?: number;
  onProgress?: (fraction: number) => void;
}

export type DemFormat = 'geotiff' | 'hgt' | 'asc' | 'png';

export function detectFormat(bytes: Uint8Array, name: string): DemFormat | null {
  if (isTiffSignature(bytes)) return 'geotiff';
  if (isPngSignature(bytes)) return 'png';
  if (looksLikeAsc(bytes)) return 'asc';
  const ext = /\.([a-z0-9]+)$/i.exec(name)?.[1]?.toLowerCase();
  if (ext === 'hgt') return 'hgt';
  // An .hgt has no signature; a renamed one is still recognisable by its name and exact size.
  if (hgtSizeFor(bytes.length) !== null && hgtCorner(name) !== null) return 'hgt';
  return null;
}

export async function readDem(input: ArrayBuffer | Uint8Array, opts: ReadOptions): Promise<Dem> {
  const name = opts.name || 'the file';
  const bytes = input instanceof Uint8Array ? input : new Uint8Array(input);
  const maxCells = validMaxCells(opts.maxCells);
  reportProgress(opts.onProgress, 0);
  if (bytes.length === 0) throw new DemError(`${name} is empty.`);
  const format = detectFormat(bytes, name);
  try {
    let dem: Dem;
    switch (format) {
      case 'geotiff':
        dem = await readGeoTiffBytes(bytes, { name, maxCells, onProgress: opts.onProgress });
        break;
      case 'hgt':
        dem = readHgt(bytes, { name, maxCells });
        break;
      case 'asc':
        dem = readAsc(bytes, { name, prj: opts.prj, maxCells, onProgress: opts.onProgress });
        break;
      case 'png':
        dem = readPngTile(bytes, { name, tile: opts.tile, encoding: opts.encoding, maxCells });
        break;
      default:
        if (looksLikeHtml(bytes)) {
          throw new DemError(`${name} is a web page (HTML), not a DEM; it was probably saved from a download page. Download the DEM file itself.`);
        }
        throw new DemError(unknownFormatMessage(name, bytes));
    }
    reportProgress(opts.onProgress, 1);
    return dem;
  } catch (e) {
    throw asDemError(name, e);
  }
}

/** A (Cloud-Optimized) GeoTIFF over HTTP(S), read with range requests, for the app. An address with a user name or
 *  password is refused before any request; at most `maxBytes` (default MAX_REMOTE_BYTES, 1 GiB) are downloaded. */
export async function readGeoTiffUrl(
  url: string,
  opts: Omit<ReadOptions, 'prj' | 'tile' | 'encoding' | 'name'> & { name?: string; maxBytes?: number } = {},
): Promise<Dem> {
  const name = opts.name || url.split(/[?#]/)[0].split('/').pop() || url;
  return readGeoTiffFromUrl(url, { name, maxCells: validMaxCells(opts.maxCells), onProgress: opts.onProgress, maxBytes: opts.maxBytes });
}

function validMaxCells(m: number | undefined): number {
  if (m === undefined) return MAX_CELLS;
  if (!Number.isFinite(m) || m < 1) throw new DemError(`The cell limit must be a positive number, not ${m}.`);
  return Math.floor(m);
}

function unknownFormatMessage(name: string, b: Uint8Array): string {
  const head = b.subarray(0, Math.min(b.length, 512));
  let printable = 0;
  for (const c of head) if (c === 9 || c === 10 || c === 13 || (c >= 32 && c < 127)) printable++;
  const what = printable === head.length ? 'a text file' : 'a file';
  return (
    `${name} is ${what} that Berann does not recognise as a DEM; it reads GeoTIFF (.tif), SRTM .hgt, ` +
    `ESRI ASCII grid (.asc) and Terrarium or Terrain-RGB PNG tiles.`
  );
}

export { MAX_DECODED_CELLS } from './geotiff';
export { MAX_REMOTE_BYTES } from './remote';
