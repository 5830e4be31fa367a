/**
 * SRTM .hgt tiles: a square of big-endian int16 elevations, −32768 for voids, with no header at all.
 * The size comes from the byte length, the position from the file name (N46W122 = SW corner 46° N, 122° W).
 * Cell centres lie on the degree lines (the edge rows and columns are shared with the neighbouring tiles),
 * so this is a PixelIsPoint raster; the transform is shifted by half a cell to cell corners.
 */
import { type Dem, DemError, MAX_CELLS } from '../dem';
import { decimateDem, fmtCount, requireValid } from './common';

const SIZES = [1201, 3601];
const VOID = -32768;

export function hgtSizeFor(byteLength: number): number | null {
  for (const n of SIZES) if (n * n * 2 === byteLength) return n;
  return null;
}

/** SW corner (lat, lon) from a name like N46W122.hgt or s01e010.hgt, or null. */
export function hgtCorner(name: string): { lat: number; lon: number } | null {
  const base = name.split(/[\\/]/).pop() ?? name;
  const m = /([NS])(\d{1,2})([EW])(\d{1,3})/i.exec(base);
  if (!m) return null;
  const lat = Number(m[2]) * (m[1].toUpperCase() === 'S' ? -1 : 1);
  const lon = Number(m[4]) * (m[3].toUpperCase() === 'W' ? -1 : 1);
  if (lat < -90 || lat > 89 || lon < -180 || lon > 179) return null;
  return { lat, lon };
}

export function readHgt(bytes: Uint8Array, opts: { name: string; maxCells?: number }): Dem {
  const { name } = opts;
  const n = hgtSizeFor(bytes.length);
  if (n === null) {
    throw new DemError(
      `${name} has ${fmtCount(bytes.length)} bytes; an SRTM .hgt tile has ${fmtCount(1201 * 1201 * 2)} (3″, 1201 × 1201) ` +
        `or ${fmtCount(3601 * 3601 * 2)} (1″, 3601 × 3601), so it is truncated or not an .hgt file.`,
    );
  }
  const corner = hgtCorner(name);
  if (corner === null) {
    throw new DemError(`${name}: an .hgt file is placed by its name, which must give the south-west corner like N46W122.hgt.`);
  }
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const cells = n * n;
  const elevations = new Float32Array(cells);
  for (let i = 0; i < cells; i++) {
    const v = dv.getInt16(i * 2, false);
    elevations[i] = v === VOID ? NaN : v;
  }
  const step = 1 / (n - 1);
  const dem: Dem = {
    name,
    width: n,
    height: n,
    elevations,
    georef: {
      transform: [corner.lon - step / 2, step, 0, corner.lat + 1 + step / 2, 0, -step],
      epsg: 4326,
      wkt: null,
      geographic: true,
      unit: 'degree',
      rasterType: 'PixelIsPoint',
    },
    nodata: VOID,
    dtype: 'int16',
    notices: [],
  };
  return decimateDem(requireValid(dem), opts.maxCells ?? MAX_CELLS);
}
