/**
 * A GeoTIFF read by windows of rows, at full resolution, for exports too big to hold whole (the CLI's streamed
 * exports). The header is read and checked as readGeoTiffBytes does (georeferencing, CRS, nodata, vertical units,
 * the blocks' byte ranges), but no raster is decoded until a window is asked for; each window decodes only the
 * blocks it touches. Rows come back north first, in metres, NaN where there is no data, exactly as the whole-file
 * reader would give them, so a streamed export equals the in-memory one.
 *
 * Pure core: the caller opens the file (geotiff.js fromFile in Node, or from bytes) and hands over the GeoTIFF.
 */
import type { GeoTIFF, GeoTIFFImage, TypedArray } from 'geotiff';
import { DemError, type GeoTransform, type Georef } from '../dem';
import { asDemError, checkDimensions, fmtCount } from './common';
import { crsFromGeoKeys, extentFitsDegrees, type GeoKeys, rawTransform, toCornerTransform, verticalScale } from './geokeys';

/** Compressions geotiff.js decodes (TIFF Compression tag values), as in geotiff.ts. */
const DECODABLE = new Set([1, 5, 6, 7, 8, 32946, 32773, 34887, 50000, 50001]);
/** Largest decoded block (tile or strip) accepted, as in geotiff.ts: 512 MiB. */
const MAX_BLOCK_BYTES = 512 * 1024 * 1024;
const MAX_BLOCK_OVERHEAD = 64 * 1024;

/** What a DEM's header says: everything of a Dem but its elevations. */
export interface DemHeader {
  name: string;
  width: number;
  height: number;
  georef: Georef;
  nodata: number | null;
  dtype: string;
  notices: string[];
  /** Rows per block (tile height or rows per strip): windows that are whole blocks decode each block once. */
  blockHeight: number;
}

export interface WindowedGeoTiff {
  header: DemHeader;
  /** Rows [row0, row1) (north first) in metres, NaN where there is no data: (row1 − row0) × width values. */
  readRows(row0: number, row1: number): Promise<Float32Array>;
  /** Cells taken as voids without a declared nodata (int16 −32768, floats beyond ±1e30) in the rows read so far. */
  readonly undeclaredVoids: number;
}

/** Opens the first image of `tiff` for windowed reading; `fileLength` (bytes) bounds the blocks' byte ranges. */
export async function openWindowedGeoTiff(tiff: GeoTIFF, name: string, fileLength: number): Promise<WindowedGeoTiff> {
  try {
    const image = await tiff.getImage(0);
    return await open(image, name, fileLength);
  } catch (e) {
    throw asDemError(name, e);
  }
}

async function open(image: GeoTIFFImage, name: string, fileLength: number): Promise<WindowedGeoTiff> {
  const fd = image.getFileDirectory();
  const W = Number(fd.getValue('ImageWidth')), H = Number(fd.getValue('ImageLength'));
  checkDimensions(name, W, H);
  const { dtype, blockHeight } = await checkLayout(name, image, W, H, fileLength);
  const notices: string[] = [];
  const keys = (image.getGeoKeys() ?? null) as GeoKeys | null;
  const pixelIsPoint = keys?.GTRasterTypeGeoKey === 2;
  const tags = {
    transformation: (await fd.loadValue('ModelTransformation')) as ArrayLike<number> | undefined,
    tiepoint: (await fd.loadValue('ModelTiepoint')) as ArrayLike<number> | undefined,
    pixelScale: (await fd.loadValue('ModelPixelScale')) as ArrayLike<number> | undefined,
  };
  let raw = rawTransform(name, tags);
  if (raw === null) {
    notices.push(`${name} has no georeferencing; each cell was taken as 1 × 1 metre.`);
    raw = [0, 1, 0, H, 0, -1];
  }
  const transform = toCornerTransform(raw, pixelIsPoint);
  const crs = keys || tags.tiepoint || tags.transformation
    ? crsFromGeoKeys(name, keys, transform, W, H, notices)
    : { epsg: null, geographic: false, unit: 'unknown' as const };
  if (crs.geographic && !extentFitsDegrees(transform, W, H)) {
    throw new DemError(`${name} declares a geographic CRS but its coordinates are not longitudes and latitudes.`);
  }
  const zScale = verticalScale(name, keys, notices);
  const nodata = parseNodata((await fd.loadValue('GDAL_NODATA')) as string | undefined);
  const nd = nodata === null ? null : dtype === 'float32' || dtype === 'float16' ? Math.fround(nodata) : nodata;
  // Stored south-up: row 0 of the result is the file's last row, as the whole-file reader flips it.
  const southUp = transform[2] === 0 && transform[4] === 0 && transform[5] > 0;
  const t: GeoTransform = southUp ? [transform[0], transform[1], 0, transform[3] + H * transform[5], 0, -transform[5]] : transform;
  let undeclared = 0;
  const result: WindowedGeoTiff = {
    header: {
      name, width: W, height: H, nodata, dtype, notices, blockHeight,
      georef: { transform: t, ...crs, wkt: null, rasterType: pixelIsPoint ? 'PixelIsPoint' : 'PixelIsArea' },
    },
    get undeclaredVoids() { return undeclared; },
    async readRows(row0, row1) {
      if (!(Number.isInteger(row0) && Number.isInteger(row1) && row0 >= 0 && row1 <= H && row0 < row1)) {
        throw new Error(`readRows: rows ${row0}…${row1} are not within 0…${H}`);
      }
      const [y0, y1] = southUp ? [H - row1, H - row0] : [row0, row1];
      let src: TypedArray;
      try {
        src = (await image.readRasters({ samples: [0], window: [0, y0, W, y1] }))[0] as TypedArray;
      } catch (e) {
        throw asDemError(name, e);
      }
      const out = toMetres(src, nd, zScale);
      if (southUp) flipRows(out, W, row1 - row0);
      if (nodata === null) undeclared += undeclaredNodata(out, dtype);
      return out;
    },
  };
  return result;
}

/** The notice the whole-file reader gives for undeclared voids (geotiff.ts), for `n` of them. */
export function undeclaredNotice(name: string, dtype: string, n: number): string {
  return `${name} declares no nodata value; its ${n.toLocaleString('en-US')} cells of ${dtype.startsWith('float') ? 'about ±3.4e38' : '−32768'} were taken as voids.`;
}

/** The sample type, block height, and the checks that keep geotiff.js from failing, looping or decoding absurdly. */
async function checkLayout(name: string, image: GeoTIFFImage, width: number, height: number, fileLength: number): Promise<{ dtype: string; blockHeight: number }> {
  const fd = image.getFileDirectory();
  const compression = Number((await fd.loadValue('Compression')) ?? 1);
  if (!DECODABLE.has(compression)) {
    throw new DemError(`${name} uses compression method ${compression}, which Berann cannot decode; re-save it with Deflate or LZW (e.g. gdal_translate -co COMPRESS=DEFLATE).`);
  }
  const spp = Number((await fd.loadValue('SamplesPerPixel')) ?? 1);
  const photometric = Number((await fd.loadValue('PhotometricInterpretation')) ?? 1);
  if ([2, 3, 5, 6, 8].includes(photometric)) throw new DemError(`${name} looks like an image (colours), not elevations; Berann needs a single-band elevation GeoTIFF.`);
  if (!Number.isInteger(spp) || spp < 1 || spp > 1024) throw new DemError(`${name} is corrupt: it declares ${spp} samples per pixel.`);
  const first = (v: unknown, d: number) => Number(v === undefined ? d : typeof v === 'number' ? v : (v as ArrayLike<number>)[0]);
  const bps = first(await fd.loadValue('BitsPerSample'), 1);
  const fmt = first(await fd.loadValue('SampleFormat'), 1);
  const kind = fmt === 1 ? 'uint' : fmt === 2 ? 'int' : fmt === 3 ? 'float' : null;
  if (kind === null || !(fmt === 3 ? [16, 32, 64] : [8, 16, 32]).includes(bps)) {
    throw new DemError(`${name} stores sample format ${fmt} with ${bps} bits, which Berann cannot read as elevations (it reads 8/16/32-bit integers and 16/32/64-bit floats).`);
  }
  const planar = Number((await fd.loadValue('PlanarConfiguration')) ?? 1);
  const tiled = fd.hasTag('TileWidth');
  const bw = tiled ? Number(await fd.loadValue('TileWidth')) : width;
  const bh = Math.min(height, tiled ? Number(await fd.loadValue('TileLength')) : Number((await fd.loadValue('RowsPerStrip')) ?? height));
  if (!Number.isInteger(bw) || !Number.isInteger(bh) || bw < 1 || bh < 1) throw new DemError(`${name} is corrupt: its blocks are ${bw} × ${bh} cells.`);
  const blockBytes = bw * bh * (bps / 8) * (planar === 2 ? 1 : spp);
  if (blockBytes > MAX_BLOCK_BYTES) {
    throw new DemError(`${name} stores its data in blocks of ${fmtCount(bw)} × ${fmtCount(bh)} cells, too large to decode; re-save it tiled (e.g. gdal_translate -co TILED=YES).`);
  }
  const blocks = Math.ceil(width / bw) * Math.ceil(height / bh) * (planar === 2 ? spp : 1);
  const offsets = (await fd.loadValue(tiled ? 'TileOffsets' : 'StripOffsets')) as ArrayLike<number> | number | undefined;
  const counts = (await fd.loadValue(tiled ? 'TileByteCounts' : 'StripByteCounts')) as ArrayLike<number> | number | undefined;
  const offs = typeof offsets === 'number' ? [offsets] : offsets, cnts = typeof counts === 'number' ? [counts] : counts;
  if (!offs || !cnts || offs.length < blocks || cnts.length < blocks) {
    throw new DemError(`${name} is corrupt: it lists ${offs?.length ?? 0} data blocks where its size needs ${fmtCount(blocks)}.`);
  }
  // Inside the file, no larger than their cells can need, and each its own (a "tile bomb" shares bytes).
  const maxCount = 2 * blockBytes + MAX_BLOCK_OVERHEAD;
  const used: number[] = [];
  for (let i = 0; i < blocks; i++) {
    const o = Number(offs[i]), c = Number(cnts[i]);
    if (!Number.isSafeInteger(o) || !Number.isSafeInteger(c) || o < 0 || c < 0) throw new DemError(`${name} is corrupt: data block ${fmtCount(i + 1)} lies at byte ${o} with ${c} bytes.`);
    if (c === 0) continue;
    if (c > maxCount) throw new DemError(`${name} is corrupt: data block ${fmtCount(i + 1)} declares ${fmtCount(c)} bytes, where a block of its size needs at most ${fmtCount(maxCount)}.`);
    if (o + c > fileLength) throw new DemError(`${name} is truncated: its data runs to byte ${fmtCount(o + c)} but the file has only ${fmtCount(fileLength)} bytes.`);
    used.push(i);
  }
  used.sort((a, b) => Number(offs[a]) - Number(offs[b]));
  for (let k = 1; k < used.length; k++) {
    if (Number(offs[used[k]]) < Number(offs[used[k - 1]]) + Number(cnts[used[k - 1]])) {
      throw new DemError(`${name} is corrupt or deliberately malformed: two of its data blocks point at the same bytes of the file, which real GeoTIFFs never do; Berann does not read it.`);
    }
  }
  return { dtype: `${kind}${bps}`, blockHeight: bh };
}

function toMetres(src: TypedArray, nd: number | null, scale: number): Float32Array {
  const n = src.length;
  const out = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    const v = src[i];
    out[i] = v === nd ? NaN : scale === 1 ? v : v * scale;
  }
  return out;
}

function flipRows(z: Float32Array, w: number, h: number): void {
  const tmp = new Float32Array(w);
  for (let a = 0, b = h - 1; a < b; a++, b--) {
    tmp.set(z.subarray(a * w, a * w + w));
    z.copyWithin(a * w, b * w, b * w + w);
    z.set(tmp, b * w);
  }
}

/** As geotiff.ts: without a declared nodata, int16 −32768 and floats beyond ±1e30 are voids. Returns how many. */
function undeclaredNodata(z: Float32Array, dtype: string): number {
  let n = 0;
  if (dtype === 'int16') {
    for (let i = 0; i < z.length; i++) if (z[i] === -32768) { z[i] = NaN; n++; }
  } else if (dtype.startsWith('float')) {
    for (let i = 0; i < z.length; i++) if (z[i] < -1e30 || z[i] > 1e30) { z[i] = NaN; n++; }
  }
  return n;
}

/** GDAL_NODATA is ASCII, NUL-terminated; "nan" and friends mean NaN. */
function parseNodata(s: string | undefined): number | null {
  if (typeof s !== 'string') return null;
  const t = s.replace(/\0/g, '').trim();
  if (t === '') return null;
  const v = Number(t);
  if (Number.isNaN(v)) return /^[-+]?nan$/i.test(t) ? NaN : null;
  return v;
}
