/**
 * The georeferencing and metadata tags of Berann's GeoTIFFs and the floating-point predictor, shared by the strip
 * writer (geotiff-writer.ts) and the tiled streaming writer (tiled-writer.ts), so GDAL and geotiff.js recover the
 * same geotransform, CRS, band descriptions and nodata from either file.
 */
import { DemError, type Georef } from '../dem';
import { predictFloatRowsWasm } from '../raster-passes';

export const TiffType = { ASCII: 2, SHORT: 3, LONG: 4, DOUBLE: 12, LONG8: 16 } as const;
export type TiffType = (typeof TiffType)[keyof typeof TiffType];

export interface TiffEntry {
  tag: number;
  type: TiffType;
  /** Numbers for SHORT/LONG/LONG8/DOUBLE; the string (without NUL, added when written) for ASCII. */
  values: number[] | string;
}

export const TYPE_SIZE: Record<TiffType, number> = {
  [TiffType.ASCII]: 1, [TiffType.SHORT]: 2, [TiffType.LONG]: 4, [TiffType.DOUBLE]: 8, [TiffType.LONG8]: 8,
};

const GEOKEY = {
  GTModelType: 1024, GTRasterType: 1025, GTCitation: 1026,
  GeographicType: 2048, GeogAngularUnits: 2054,
  ProjectedCSType: 3072, ProjLinearUnits: 3076,
} as const;
const TAG_GEO_ASCII = 34737;
const USER_DEFINED = 32767;
const LINEAR_UNIT_CODE: Partial<Record<Georef['unit'], number>> = { metre: 9001, foot: 9002, 'us-survey-foot': 9003 };

/** ModelPixelScale + ModelTiepoint for a north-up grid, ModelTransformation otherwise, and the GeoKeys. */
export function georefEntries(g: Georef): TiffEntry[] {
  const t = g.transform;
  const out: TiffEntry[] = [];
  const northUp = t[2] === 0 && t[4] === 0 && t[1] > 0 && t[5] < 0;
  if (northUp) {
    out.push({ tag: 33550, type: TiffType.DOUBLE, values: [t[1], -t[5], 0] });
    out.push({ tag: 33922, type: TiffType.DOUBLE, values: [0, 0, 0, t[0], t[3], 0] });
  } else {
    out.push({ tag: 34264, type: TiffType.DOUBLE, values: [t[1], t[2], 0, t[0], t[4], t[5], 0, t[3], 0, 0, 0, 0, 0, 0, 0, 1] });
  }
  const keys: Array<[number, number | string]> = [
    [GEOKEY.GTModelType, g.geographic ? 2 : 1],
    [GEOKEY.GTRasterType, 1], // PixelIsArea: the transform we hold is for cell corners
  ];
  if (g.epsg === null && g.wkt !== null) keys.push([GEOKEY.GTCitation, `ESRI PE String = ${g.wkt}`]);
  if (g.geographic) {
    if (g.epsg !== null) keys.push([GEOKEY.GeographicType, g.epsg]);
    keys.push([GEOKEY.GeogAngularUnits, 9102]);
  } else {
    keys.push([GEOKEY.ProjectedCSType, g.epsg ?? USER_DEFINED]);
    const unit = LINEAR_UNIT_CODE[g.unit];
    if (unit !== undefined) keys.push([GEOKEY.ProjLinearUnits, unit]);
  }
  keys.sort((a, b) => a[0] - b[0]);
  const dir: number[] = [1, 1, 0, keys.length];
  let ascii = '';
  for (const [id, v] of keys) {
    if (typeof v === 'string') {
      const s = `${v.replace(/\|/g, '/')}|`;
      dir.push(id, TAG_GEO_ASCII, s.length, ascii.length);
      ascii += s;
    } else {
      if (v > 0xffff) throw new DemError(`EPSG code ${v} does not fit a GeoTIFF key.`);
      dir.push(id, 0, 1, v);
    }
  }
  out.push({ tag: 34735, type: TiffType.SHORT, values: dir });
  if (ascii.length > 0) out.push({ tag: TAG_GEO_ASCII, type: TiffType.ASCII, values: ascii });
  return out;
}

/** GDAL_METADATA: dataset items, then each band's description and unit; null when there is nothing to say. */
export function gdalMetadata(description: readonly string[] | undefined, unit: string | undefined, spp: number,
  dataset: Record<string, string> | undefined): string | null {
  const items: string[] = [];
  for (const [name, value] of Object.entries(dataset ?? {})) items.push(`  <Item name="${xml(name)}">${xml(value)}</Item>`);
  for (let b = 0; b < spp; b++) {
    const d = description?.[b];
    if (d !== undefined) items.push(`  <Item name="DESCRIPTION" sample="${b}" role="description">${xml(d)}</Item>`);
    if (unit !== undefined) items.push(`  <Item name="UNITTYPE" sample="${b}" role="unittype">${xml(unit)}</Item>`);
  }
  return items.length === 0 ? null : `<GDALMetadata>\n${items.join('\n')}\n</GDALMetadata>\n`;
}

function xml(s: string): string {
  return s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');
}

/** GDAL writes nodata with enough digits to round-trip a float32; NaN as "nan". */
export function formatNodata(v: number): string {
  if (Number.isNaN(v)) return 'nan';
  return String(Math.fround(v) === v ? v : Math.fround(v));
}

/** TIFF ASCII is 7-bit; anything else is replaced rather than written as invalid bytes. */
export function asciiBytes(s: string): Uint8Array {
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) {
    const c = s.charCodeAt(i);
    out[i] = c < 128 ? c : 0x3f;
  }
  return out;
}

export function entryCount(e: TiffEntry): number {
  return typeof e.values === 'string' ? asciiBytes(e.values).length + 1 : e.values.length;
}

export function entryBytes(e: TiffEntry): number {
  return entryCount(e) * TYPE_SIZE[e.type];
}

/** Writes an entry's values at `at`, little-endian. LONG8 values are JavaScript numbers: exact below 2⁵³. */
export function writeEntryValues(view: DataView, at: number, e: TiffEntry): void {
  if (typeof e.values === 'string') {
    const b = asciiBytes(e.values);
    for (let i = 0; i < b.length; i++) view.setUint8(at + i, b[i]);
    view.setUint8(at + b.length, 0);
    return;
  }
  const v = e.values;
  for (let i = 0; i < v.length; i++) {
    if (e.type === TiffType.SHORT) view.setUint16(at + 2 * i, v[i], true);
    else if (e.type === TiffType.LONG) view.setUint32(at + 4 * i, v[i], true);
    else if (e.type === TiffType.LONG8) view.setBigUint64(at + 8 * i, BigInt(v[i]), true);
    else view.setFloat64(at + 8 * i, v[i], true);
  }
}

/** TIFF predictor 3 (as libtiff writes it): each row's bytes regrouped most-significant byte first across the row,
 *  then byte-wise horizontal differencing. `bytes` holds little-endian float32 values of `rows` rows. By the kernel's
 *  module where there is one (src/core/raster-passes.ts: the same bytes, fast from the first call); `byModule` false:
 *  in JavaScript whatever (the tests compare the two). */
export function predictFloatRows(bytes: Uint8Array, out: Uint8Array, width: number, rows: number, byModule = true): void {
  if (byModule && HOST_LITTLE_ENDIAN && predictFloatRowsWasm(bytes, out, width, rows)) return;
  if (HOST_LITTLE_ENDIAN && width % 4 === 0 && bytes.byteOffset % 4 === 0 && out.byteOffset % 4 === 0) {
    predictFloatRowsByWord(bytes, out, width, rows);
    return;
  }
  const rowBytes = width * 4;
  for (let r = 0; r < rows; r++) {
    const base = r * rowBytes;
    for (let i = 0; i < width; i++) {
      const s = base + 4 * i;
      out[base + i] = bytes[s + 3];
      out[base + width + i] = bytes[s + 2];
      out[base + 2 * width + i] = bytes[s + 1];
      out[base + 3 * width + i] = bytes[s];
    }
    for (let k = base + rowBytes - 1; k > base; k--) out[k] = (out[k] - out[k - 1]) & 0xff;
  }
}

const HOST_LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** predictFloatRows a 32-bit word at a time (rows of a multiple of 4 cells, aligned buffers, little-endian host): four
 *  values give one word of each byte plane, and the differencing subtracts four bytes at once without borrows between
 *  them. The same bytes, 3–4× faster: a large part of writing a float GeoTIFF. */
function predictFloatRowsByWord(bytes: Uint8Array, out: Uint8Array, width: number, rows: number): void {
  const src = new Uint32Array(bytes.buffer, bytes.byteOffset, width * rows);
  const dst = new Uint32Array(out.buffer, out.byteOffset, width * rows);
  const q = width >> 2;
  for (let r = 0; r < rows; r++) {
    const s0 = r * width, d0 = r * width;
    for (let i = 0; i < q; i++) {
      const a = src[s0 + 4 * i], b = src[s0 + 4 * i + 1], c = src[s0 + 4 * i + 2], d = src[s0 + 4 * i + 3];
      dst[d0 + i] = (a >>> 24) | ((b >>> 24) << 8) | ((c >>> 24) << 16) | ((d >>> 24) << 24);
      dst[d0 + q + i] = ((a >>> 16) & 0xff) | (((b >>> 16) & 0xff) << 8) | (((c >>> 16) & 0xff) << 16) | ((d >>> 16) << 24);
      dst[d0 + 2 * q + i] = ((a >>> 8) & 0xff) | (((b >>> 8) & 0xff) << 8) | (((c >>> 8) & 0xff) << 16) | (((d >>> 8) & 0xff) << 24);
      dst[d0 + 3 * q + i] = (a & 0xff) | ((b & 0xff) << 8) | ((c & 0xff) << 16) | ((d & 0xff) << 24);
    }
    // Each byte minus the one before it (the row's first byte stays): x − (x << 8 | the previous word's top byte).
    let prev = 0;
    for (let w = d0; w < d0 + width; w++) {
      const x = dst[w], y = ((x << 8) | prev) >>> 0;
      dst[w] = (((x | 0x80808080) - (y & 0x7f7f7f7f)) ^ ((x ^ ~y) & 0x80808080)) >>> 0;
      prev = x >>> 24;
    }
  }
}
