/**
 * A minimal GeoTIFF writer for float32 rasters, shared by the displacement and deformed-DEM exports.
 * See docs/geotiff-exports.md for what the files contain and why.
 *
 * Layout: classic little-endian TIFF, one IFD, PlanarConfiguration = 2 (one plane per band, so each band is copied
 * straight from its Float32Array), strips of about 256 KiB, optionally Deflate with the floating-point predictor
 * (TIFF predictor 3, which GDAL, libtiff and geotiff.js all decode). The georeferencing is written as GeoTIFF 1.0
 * keys (PixelIsArea, EPSG code, linear unit) with ModelPixelScale + ModelTiepoint for a north-up grid and
 * ModelTransformation otherwise, so GDAL and geotiff.js recover the same cell-corner geotransform we hold.
 */
import { type AsyncDeflate, type Deflate, clampLevel, fflateDeflate } from './compressor';
import { DemError, type Georef } from '../dem';
import {
  entryBytes, entryCount, formatNodata, gdalMetadata, georefEntries, predictFloatRows, TiffType, type TiffEntry,
  writeEntryValues,
} from './tiff-tags';

export interface GeoTiffOptions {
  width: number;
  height: number;
  /** One Float32Array of width·height values per band, row-major, row 0 at the top. */
  bands: Float32Array[];
  georef: Georef;
  /** When a number other than NaN: NaN cells are written as this value and it is declared in GDAL_NODATA.
   *  When NaN: NaN cells stay NaN and GDAL_NODATA says "nan". When null or absent: no nodata is declared. */
  nodata?: number | null;
  /** Band descriptions (GDAL_METADATA role="description"), one per band. */
  description?: string[];
  /** Unit of the band values (GDAL_METADATA role="unittype"), e.g. 'metre'. */
  unit?: string;
  /** Dataset-level GDAL_METADATA items (name → value), e.g. how to convert band values. */
  metadata?: Record<string, string>;
  /** 'deflate' (zlib + floating-point predictor) or 'none'; default 'deflate'. */
  compression?: 'none' | 'deflate';
  /** Deflate level 1…9; default 1: on SRTM-like data level 6 saves about 4 % of the size at four times the time. */
  level?: number;
  /** The zlib compressor (compressor.ts); default fflate. The CLI passes node:zlib, which is native and faster. */
  deflate?: Deflate;
}

/** Target uncompressed strip size: big enough that per-strip overhead is negligible, small enough for readers that
 *  decode a strip at a time. */
const STRIP_BYTES = 256 * 1024;


/** How the strips are cut, decided from the options alone, so that they can be compressed in any order. */
interface StripPlan {
  rowsPerStrip: number;
  stripsPerBand: number;
  nStrips: number;
  /** The float32 nodata value NaN cells are written as, or null to leave them NaN. */
  fill: number | null;
  deflate: boolean;
  level: number;
}

function planStrips(opts: GeoTiffOptions): StripPlan {
  const { width, height, bands } = opts;
  if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1) {
    throw new DemError(`Cannot write a GeoTIFF of ${width}×${height} cells.`);
  }
  if (bands.length === 0) throw new DemError('Cannot write a GeoTIFF without bands.');
  const n = width * height;
  for (const b of bands) {
    if (b.length !== n) throw new DemError(`A GeoTIFF band has ${b.length} values for a ${width}×${height} grid.`);
  }
  const nodata = opts.nodata ?? null;
  const rowsPerStrip = Math.max(1, Math.min(height, Math.floor(STRIP_BYTES / (width * 4))));
  const stripsPerBand = Math.ceil(height / rowsPerStrip);
  return {
    rowsPerStrip, stripsPerBand, nStrips: stripsPerBand * bands.length,
    fill: nodata !== null && !Number.isNaN(nodata) ? Math.fround(nodata) : null,
    deflate: (opts.compression ?? 'deflate') === 'deflate',
    level: clampLevel(opts.level ?? 1),
  };
}

/** Strip `i` (band-major) as the bytes TIFF Deflate compresses: nodata filled in, floating-point predictor applied.
 *  `scratch` (rowsPerStrip · width floats, only used to fill in nodata) may be reused from one strip to the next, as
 *  may `out` when the compressor copies. */
function stripInput(opts: GeoTiffOptions, plan: StripPlan, i: number, scratch: Float32Array, out: Uint8Array): Uint8Array {
  const { width, height } = opts;
  const band = opts.bands[Math.floor(i / plan.stripsPerBand)];
  const r0 = (i % plan.stripsPerBand) * plan.rowsPerStrip, rows = Math.min(plan.rowsPerStrip, height - r0);
  if (!LITTLE_ENDIAN) throw new Error('Deflate GeoTIFF export needs a little-endian host.');
  // Without a nodata value to fill in, the predictor reads the band itself: no copy.
  let src: Float32Array;
  if (plan.fill === null) src = band.subarray(r0 * width, (r0 + rows) * width);
  else { copyWithFill(band, r0 * width, rows * width, scratch, plan.fill); src = scratch; }
  predictFloatRows(new Uint8Array(src.buffer, src.byteOffset, rows * width * 4), out, width, rows);
  return out.subarray(0, rows * width * 4);
}

/** The GeoTIFF, written with `opts.deflate` (fflate by default) on the calling thread. */
export function writeGeoTiff(opts: GeoTiffOptions): Uint8Array {
  const plan = planStrips(opts);
  if (!plan.deflate) return assemble(opts, plan, null);
  const deflate = opts.deflate ?? fflateDeflate;
  const scratch = new Float32Array(plan.fill === null ? 0 : plan.rowsPerStrip * opts.width);
  const out = new Uint8Array(plan.rowsPerStrip * opts.width * 4);
  const compressed: Uint8Array[] = [];
  for (let i = 0; i < plan.nStrips; i++) compressed.push(deflate(stripInput(opts, plan, i, scratch, out), plan.level));
  return assemble(opts, plan, compressed);
}

/** Strips compressed at once by an off-thread compressor (node:zlib's threadpool in the CLI); default 8. */
export const DEFAULT_STRIP_CONCURRENCY = 8;

/**
 * The same file as writeGeoTiff, byte for byte when `deflate` produces the same streams, with the strips handed to
 * an asynchronous compressor up to `concurrency` at a time: strips are independent, so they compress in parallel
 * wherever the compressor runs off this thread. Each strip in flight has its own buffer.
 */
export async function writeGeoTiffAsync(opts: GeoTiffOptions, deflate: AsyncDeflate, concurrency = DEFAULT_STRIP_CONCURRENCY): Promise<Uint8Array> {
  const plan = planStrips(opts);
  if (!plan.deflate) return assemble(opts, plan, null);
  const compressed = new Array<Uint8Array>(plan.nStrips);
  const cells = plan.rowsPerStrip * opts.width;
  // stripInput is done with the scratch before a lane awaits, so one serves every lane.
  const scratch = new Float32Array(plan.fill === null ? 0 : cells);
  let next = 0;
  const lane = async () => {
    while (next < plan.nStrips) {
      const i = next++;
      compressed[i] = await deflate(stripInput(opts, plan, i, scratch, new Uint8Array(cells * 4)), plan.level);
    }
  };
  await Promise.all(Array.from({ length: Math.max(1, Math.min(concurrency, plan.nStrips)) }, lane));
  return assemble(opts, plan, compressed);
}

/** The file around the strips: `compressed` in strip order, or null to copy the bands uncompressed. */
function assemble(opts: GeoTiffOptions, plan: StripPlan, compressed: Uint8Array[] | null): Uint8Array {
  const { width, height, bands, georef } = opts;
  const { rowsPerStrip, stripsPerBand, nStrips, fill, deflate } = plan;
  const n = width * height;
  const nodata = opts.nodata ?? null;
  const stripBytes = new Array<number>(nStrips);
  for (let i = 0; i < nStrips; i++) {
    stripBytes[i] = compressed !== null ? compressed[i].length : Math.min(rowsPerStrip, height - (i % stripsPerBand) * rowsPerStrip) * width * 4;
  }

  const spp = bands.length;
  const entries: TiffEntry[] = [
    { tag: 256, type: TiffType.LONG, values: [width] },
    { tag: 257, type: TiffType.LONG, values: [height] },
    { tag: 258, type: TiffType.SHORT, values: repeat(32, spp) },
    { tag: 259, type: TiffType.SHORT, values: [deflate ? 8 : 1] },
    { tag: 262, type: TiffType.SHORT, values: [1] }, // BlackIsZero
    { tag: 273, type: TiffType.LONG, values: repeat(0, nStrips) }, // StripOffsets, filled in below
    { tag: 277, type: TiffType.SHORT, values: [spp] },
    { tag: 278, type: TiffType.LONG, values: [rowsPerStrip] },
    { tag: 279, type: TiffType.LONG, values: stripBytes },
    { tag: 284, type: TiffType.SHORT, values: [2] }, // PlanarConfiguration: separate
    { tag: 305, type: TiffType.ASCII, values: 'Berann' },
  ];
  if (deflate) entries.push({ tag: 317, type: TiffType.SHORT, values: [3] }); // floating-point predictor
  if (spp > 1) entries.push({ tag: 338, type: TiffType.SHORT, values: repeat(0, spp - 1) }); // unspecified extras
  entries.push({ tag: 339, type: TiffType.SHORT, values: repeat(3, spp) }); // IEEE float
  entries.push(...georefEntries(georef));
  const meta = gdalMetadata(opts.description, opts.unit, spp, opts.metadata);
  if (meta !== null) entries.push({ tag: 42112, type: TiffType.ASCII, values: meta });
  if (nodata !== null) entries.push({ tag: 42113, type: TiffType.ASCII, values: formatNodata(nodata) });
  entries.sort((a, b) => a.tag - b.tag);

  // Layout: header, IFD, out-of-line values, strips.
  const ifdSize = 2 + entries.length * 12 + 4;
  let extra = 8 + ifdSize;
  const valueOffsets = entries.map((e) => {
    const size = entryBytes(e);
    if (size <= 4) return -1;
    extra = align(extra, 8);
    const at = extra;
    extra += size;
    return at;
  });
  const dataStart = align(extra, 8);
  const stripOffsets = entries.find((e) => e.tag === 273)!.values as number[];
  let total = dataStart;
  for (let i = 0; i < nStrips; i++) { stripOffsets[i] = total; total += stripBytes[i]; }
  if (total > 0xffffffff) {
    throw new DemError(`The GeoTIFF would be ${(total / 2 ** 30).toFixed(1)} GiB, more than a classic TIFF can hold.`);
  }

  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  out[0] = 0x49; out[1] = 0x49; // "II": little-endian
  view.setUint16(2, 42, true);
  view.setUint32(4, 8, true);
  view.setUint16(8, entries.length, true);
  entries.forEach((e, k) => {
    const p = 10 + k * 12;
    view.setUint16(p, e.tag, true);
    view.setUint16(p + 2, e.type, true);
    view.setUint32(p + 4, entryCount(e), true);
    if (valueOffsets[k] < 0) writeEntryValues(view, p + 8, e);
    else {
      view.setUint32(p + 8, valueOffsets[k], true);
      writeEntryValues(view, valueOffsets[k], e);
    }
  });
  view.setUint32(10 + entries.length * 12, 0, true); // no next IFD

  if (compressed !== null) {
    for (let i = 0; i < nStrips; i++) out.set(compressed[i], stripOffsets[i]);
  } else {
    // dataStart is 8-aligned, so each plane can be written through a Float32Array view (little-endian hosts).
    for (let b = 0; b < spp; b++) {
      const dst = new Float32Array(out.buffer, stripOffsets[b * stripsPerBand], n);
      if (LITTLE_ENDIAN) copyWithFill(bands[b], 0, n, dst, fill);
      else writeFloatsLE(view, stripOffsets[b * stripsPerBand], bands[b], fill);
    }
  }
  return out;
}

const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

function copyWithFill(src: Float32Array, from: number, len: number, dst: Float32Array, fill: number | null): void {
  dst.set(src.subarray(from, from + len));
  if (fill === null) return;
  for (let i = 0; i < len; i++) if (dst[i] !== dst[i]) dst[i] = fill;
}

function writeFloatsLE(view: DataView, at: number, src: Float32Array, fill: number | null): void {
  for (let i = 0; i < src.length; i++) {
    const v = src[i];
    view.setFloat32(at + 4 * i, v !== v && fill !== null ? fill : v, true);
  }
}

function repeat(v: number, n: number): number[] {
  return new Array<number>(n).fill(v);
}

function align(x: number, a: number): number {
  return Math.ceil(x / a) * a;
}
