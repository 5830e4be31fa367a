/**
 * ESRI ASCII grids (.asc), with the CRS from the .prj beside them. Values are scanned straight from the bytes
 * (no string splitting), so the 2.9 MB Front Range grid reads in tens of milliseconds.
 */
import { type Dem, DemError, type Georef, MAX_CELLS } from '../dem';
import { checkDimensions, decimateDem, fmtCount, type Progress, reportProgress, requireValid } from './common';
import { extentFitsDegrees, looksLikeDegrees } from './geokeys';
import { MAX_COORDINATE } from '../project/bounds';
import { crsFromWkt } from './wkt';

export interface AscReadOptions {
  name: string;
  prj?: string | null;
  maxCells?: number;
  onProgress?: Progress;
}

const HEADER_KEYS = new Set(['ncols', 'nrows', 'xllcorner', 'xllcenter', 'yllcorner', 'yllcenter', 'cellsize', 'dx', 'dy', 'nodata_value', 'nodata']);
const ESRI_DEFAULT_NODATA = -9999;
const POW10 = Array.from({ length: 23 }, (_, k) => 10 ** k);
/** A decimal number as ESRI writes one. Number() also takes "0x10", "Infinity" and "" (as 0), which no grid means. */
const DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
/** Smallest cell side, in CRS units: a tenth of a millimetre in degrees, far below any survey. Below it (1e-320 is a
 *  legal double) model-space steps underflow and cells collapse onto one place. */
const MIN_CELL_SIZE = 1e-9;
/** A cell must be this fraction of its coordinates at least, or float64 cannot tell its corners apart. */
const MIN_RELATIVE_CELL = 1e-12;

/** Whether the bytes start like an ESRI ASCII grid header. */
export function looksLikeAsc(b: Uint8Array): boolean {
  let i = 0;
  while (i < b.length && i < 64 && b[i] <= 32) i++;
  const head = String.fromCharCode(...b.subarray(i, i + 5)).toLowerCase();
  return head === 'ncols' || head === 'nrows';
}

interface Header {
  ncols: number;
  nrows: number;
  x: number;
  y: number;
  xCentre: boolean;
  yCentre: boolean;
  dx: number;
  dy: number;
  nodata: number | null;
  dataStart: number;
}

function readHeader(name: string, b: Uint8Array): Header {
  const values = new Map<string, number>();
  let i = 0;
  const n = b.length;
  for (let line = 0; line < 16; line++) {
    while (i < n && b[i] <= 32) i++;
    const c = b[i];
    // The first line that starts with a number is the first row of data.
    if (i >= n || (c >= 48 && c <= 57) || c === 45 || c === 43 || c === 46) break;
    const ks = i;
    while (i < n && b[i] > 32) i++;
    const key = String.fromCharCode(...b.subarray(ks, Math.min(i, ks + 32))).toLowerCase();
    while (i < n && (b[i] === 32 || b[i] === 9)) i++;
    const vs = i;
    while (i < n && b[i] > 32) i++;
    const raw = String.fromCharCode(...b.subarray(vs, Math.min(i, vs + 64)));
    if (!HEADER_KEYS.has(key)) {
      throw new DemError(`${name} is not an ESRI ASCII grid: its header has "${key.slice(0, 20)}" where a key like ncols, xllcorner or cellsize belongs.`);
    }
    const v = Number(raw);
    if (!DECIMAL.test(raw) || !Number.isFinite(v)) throw new DemError(`${name}: the header value of ${key} ("${raw.slice(0, 20)}") is not a number.`);
    const k = key === 'nodata' ? 'nodata_value' : key;
    // A second value would silently win over the first: the header is ambiguous, not just redundant.
    if (values.has(k)) throw new DemError(`${name}: its header gives ${key} twice; which one is meant is unclear.`);
    values.set(k, v);
  }
  const need = (k: string) => {
    const v = values.get(k);
    if (v === undefined) throw new DemError(`${name} is not a complete ESRI ASCII grid: its header lacks ${k}.`);
    return v;
  };
  const ncols = need('ncols'), nrows = need('nrows');
  for (const [k, v, what] of [['ncols', ncols, 'columns'], ['nrows', nrows, 'rows']] as const) {
    // Rounding would shift every row after the first: the values would no longer line up with their cells.
    if (!Number.isInteger(v)) throw new DemError(`${name}: its header gives ${k} ${v}, but the number of ${what} must be a whole number.`);
  }
  checkDimensions(name, ncols, nrows);
  for (const axis of ['x', 'y'] as const) {
    if (values.has(`${axis}llcorner`) && values.has(`${axis}llcenter`)) {
      throw new DemError(`${name}: its header gives both ${axis}llcorner and ${axis}llcenter; which one is meant is unclear.`);
    }
  }
  const xCentre = values.has('xllcenter'), yCentre = values.has('yllcenter');
  const x = values.get('xllcorner') ?? values.get('xllcenter');
  const y = values.get('yllcorner') ?? values.get('yllcenter');
  if (x === undefined) throw new DemError(`${name} is not a complete ESRI ASCII grid: its header lacks xllcorner or xllcenter.`);
  if (y === undefined) throw new DemError(`${name} is not a complete ESRI ASCII grid: its header lacks yllcorner or yllcenter.`);
  const cs = values.get('cellsize');
  const dx = values.get('dx') ?? cs, dy = values.get('dy') ?? cs;
  if (dx === undefined || dy === undefined) throw new DemError(`${name} is not a complete ESRI ASCII grid: its header lacks cellsize (or dx and dy).`);
  if (!(dx > 0) || !(dy > 0)) throw new DemError(`${name} declares a cell size of ${dx} × ${dy}; it must be positive.`);
  if (dx < MIN_CELL_SIZE || dy < MIN_CELL_SIZE) {
    throw new DemError(`${name} declares a cell size of ${dx} × ${dy}, too small to be a DEM (at least ${MIN_CELL_SIZE} in its CRS's unit).`);
  }
  return { ncols, nrows, x, y, xCentre, yCentre, dx, dy, nodata: values.get('nodata_value') ?? null, dataStart: i };
}

export function readAsc(bytes: Uint8Array, opts: AscReadOptions): Dem {
  const { name } = opts;
  const h = readHeader(name, bytes);
  const count = h.ncols * h.nrows;
  const room = bytes.length - h.dataStart;
  // Every value takes at least one character and one separator.
  if (count * 2 - 1 > room) {
    throw new DemError(
      `${name} declares ${fmtCount(h.ncols)} × ${fmtCount(h.nrows)} = ${fmtCount(count)} values, but its ${fmtCount(room)} bytes ` +
        `of data can hold at most ${fmtCount(Math.ceil(room / 2))}: it is truncated or its header is wrong.`,
    );
  }
  // ESRI's default nodata, when the header declares none, is −9999.
  const { elevations, isFloat, extra, nodataHits } = scanValues(name, bytes, h.dataStart, count, h.nodata ?? ESRI_DEFAULT_NODATA, opts.onProgress);
  const notices: string[] = [];
  if (h.nodata === null && nodataHits > 0) {
    notices.push(`${name} declares no NODATA_value; its ${fmtCount(nodataHits)} cells of −9999 (the ESRI default) were taken as voids.`);
  }
  if (extra) notices.push(`${name} has more values than its header declares (${fmtCount(h.ncols)} × ${fmtCount(h.nrows)}); the extra ones were ignored.`);

  const x0 = h.xCentre ? h.x - h.dx / 2 : h.x;
  const yBottom = h.yCentre ? h.y - h.dy / 2 : h.y;
  const transform: Georef['transform'] = [x0, h.dx, 0, yBottom + h.nrows * h.dy, 0, -h.dy];
  checkExtent(name, x0, yBottom, h);
  const georef: Georef = {
    transform,
    ...crsOf(name, opts.prj ?? null, transform, h.ncols, h.nrows, notices),
    rasterType: h.xCentre || h.yCentre ? 'PixelIsPoint' : 'PixelIsArea',
  };
  const dem: Dem = {
    name,
    width: h.ncols,
    height: h.nrows,
    elevations,
    georef,
    nodata: h.nodata,
    dtype: isFloat ? 'ascii-float' : 'ascii-integer',
    notices,
  };
  return decimateDem(requireValid(dem), opts.maxCells ?? MAX_CELLS);
}

/**
 * Refuses a georeference that overflows or collapses, as the GeoTIFF reader does with its transform: corners beyond
 * any CRS's range (an xllcorner of 1e308 gives "east Infinity" downstream) or cells too small for their coordinates.
 * The range is the project format's (MAX_COORDINATE), so every cell can carry a handle.
 */
function checkExtent(name: string, x0: number, y0: number, h: Header): void {
  const x1 = x0 + h.ncols * h.dx, y1 = y0 + h.nrows * h.dy;
  const fmt = (v: number) =>
    Math.abs(v) < 1e9 ? v.toLocaleString('en-US', { maximumSignificantDigits: 9 }) : v.toPrecision(3).replace(/\.?0+e/, 'e');
  if (![x0, x1, y0, y1].every((v) => Math.abs(v) < MAX_COORDINATE)) {
    throw new DemError(
      `${name} declares an extent from ${fmt(x0)}, ${fmt(y0)} to ${fmt(x1)}, ${fmt(y1)}; coordinates beyond ±${MAX_COORDINATE.toLocaleString('en-US')} ` +
        `are not on Earth in any CRS, so its header (xllcorner, yllcorner, cellsize) is corrupt.`,
    );
  }
  const span = Math.max(Math.abs(x0), Math.abs(x1), Math.abs(y0), Math.abs(y1));
  if (Math.min(h.dx, h.dy) < MIN_RELATIVE_CELL * span) {
    throw new DemError(`${name} declares a cell size of ${h.dx} × ${h.dy}, too small to tell its cells apart at coordinates near ${fmt(span)}.`);
  }
}

function crsOf(
  name: string, prj: string | null, t: Georef['transform'], w: number, h: number, notices: string[],
): Pick<Georef, 'epsg' | 'wkt' | 'geographic' | 'unit'> {
  if (prj === null || prj.trim() === '') {
    if (looksLikeDegrees(t, w, h) && Math.abs(t[1]) < 0.1) {
      notices.push(`${name} has no .prj beside it; its coordinates look like degrees, so they were taken as WGS 84 longitude/latitude.`);
      return { epsg: 4326, wkt: null, geographic: true, unit: 'degree' };
    }
    notices.push(`${name} has no .prj beside it; its coordinates were taken as projected metres.`);
    return { epsg: null, wkt: null, geographic: false, unit: 'unknown' };
  }
  const wkt = prj.trim();
  const crs = crsFromWkt(wkt);
  if (crs === null) {
    notices.push(`The .prj of ${name} could not be understood; its coordinates were taken as projected metres.`);
    return { epsg: null, wkt, geographic: false, unit: 'unknown' };
  }
  if (crs.unknownUnit) {
    notices.push(`The .prj of ${name} uses the unit "${crs.unknownUnit.name}" (${crs.unknownUnit.factor} m), which Berann does not know; its coordinates were taken as metres.`);
  } else if (!crs.geographic && crs.unit === 'unknown') {
    notices.push(`The .prj of ${name} does not state a linear unit; its coordinates were taken as metres.`);
  }
  if (crs.geographic && !extentFitsDegrees(t, w, h)) {
    throw new DemError(`The .prj of ${name} declares a geographic CRS but the grid's coordinates are not longitudes and latitudes.`);
  }
  return { epsg: crs.epsg, wkt, geographic: crs.geographic, unit: crs.unit };
}

/** Reads `count` whitespace-separated numbers starting at `start`. */
function scanValues(
  name: string, b: Uint8Array, start: number, count: number, nd: number, onProgress: Progress,
): { elevations: Float32Array; isFloat: boolean; extra: boolean; nodataHits: number } {
  const out = new Float32Array(count);
  const n = b.length;
  let nodataHits = 0;
  let i = start;
  let isFloat = false;
  const step = 1 << 20;
  for (let k = 0; k < count; k++) {
    while (i < n && b[i] <= 32) i++;
    if (i >= n) {
      throw new DemError(
        `${name} is truncated: it has ${fmtCount(k)} values where its header declares ${fmtCount(count)}.`,
      );
    }
    const s = i;
    let c = b[i];
    let neg = false;
    if (c === 45) {
      neg = true;
      c = b[++i];
    } else if (c === 43) {
      c = b[++i];
    }
    let mant = 0, digits = 0, frac = 0;
    while (c >= 48 && c <= 57) {
      mant = mant * 10 + (c - 48);
      digits++;
      c = b[++i];
    }
    if (c === 46) {
      c = b[++i];
      while (c >= 48 && c <= 57) {
        mant = mant * 10 + (c - 48);
        digits++;
        frac++;
        c = b[++i];
      }
      isFloat = true;
    }
    let v: number;
    if (digits > 0 && digits <= 15 && (i >= n || c <= 32)) {
      // mant and 10^frac are exact doubles, so one division rounds correctly, as Number() would.
      v = frac === 0 ? mant : mant / POW10[frac];
      if (neg) v = -v;
    } else {
      while (i < n && b[i] > 32) i++;
      const token = String.fromCharCode(...b.subarray(s, Math.min(i, s + 40)));
      if (DECIMAL.test(token)) {
        v = Number(token);
        if (/[eE.]/.test(token)) isFloat = true;
        // Beyond float32 the elevation would be stored as Infinity; the nodata value itself may lie there.
        if (!Number.isFinite(Math.fround(v)) && v !== nd) {
          throw new DemError(`${name}: the value ${token.slice(0, 20)} on line ${lineOf(b, s)} is too large to be an elevation.`);
        }
      } else if (/^[-+]?nan$/i.test(token)) {
        v = NaN;
      } else {
        throw new DemError(`${name}: "${token.slice(0, 20)}" on line ${lineOf(b, s)} is not a number.`);
      }
    }
    if (v === nd) {
      out[k] = NaN;
      nodataHits++;
    } else {
      out[k] = v;
    }
    if ((k & (step - 1)) === step - 1) reportProgress(onProgress, k / count);
  }
  while (i < n && b[i] <= 32) i++;
  return { elevations: out, isFloat, extra: i < n, nodataHits };
}

function lineOf(b: Uint8Array, at: number): number {
  let line = 1;
  for (let i = 0; i < at; i++) if (b[i] === 10) line++;
  return line;
}
