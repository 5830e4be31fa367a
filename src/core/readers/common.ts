/**
 * Pieces every DEM reader shares: size checks, the raw-samples → metres conversion, decimation and the
 * translation of library exceptions into one plain sentence for the user.
 */
import { type Dem, DemError, MAX_DIMENSION } from '../dem';

export type Progress = ((fraction: number) => void) | undefined;

export function reportProgress(onProgress: Progress, fraction: number): void {
  if (onProgress) {
    try {
      onProgress(Math.min(1, Math.max(0, fraction)));
    } catch {
      // A faulty progress callback must not abort the read.
    }
  }
}

/** Refuses raster dimensions that no real DEM has: they come from a corrupt or hostile header. */
export function checkDimensions(name: string, width: number, height: number): void {
  const ok = (n: number) => Number.isInteger(n) && n >= 1 && n <= MAX_DIMENSION;
  if (!ok(width) || !ok(height)) {
    throw new DemError(
      `${name} declares a raster of ${fmtCount(width)} × ${fmtCount(height)} cells; Berann accepts 1 to ` +
        `${fmtCount(MAX_DIMENSION)} cells per side, so the header is corrupt or this is not a DEM.`,
    );
  }
}

export function fmtCount(n: number): string {
  return Number.isFinite(n) ? Math.round(n).toLocaleString('en-US') : String(n);
}

/** Size of the grid to read when a raster has more than maxCells cells: the same aspect, at most maxCells cells. */
export function decimatedSize(width: number, height: number, maxCells: number): [number, number] {
  const f = Math.sqrt((width * height) / maxCells);
  let w = Math.max(1, Math.floor(width / f));
  let h = Math.max(1, Math.floor(height / f));
  while (w * h > maxCells) {
    if (w >= h) w--;
    else h--;
  }
  return [w, h];
}

/** Source index of each of n target samples spread evenly over a source of length N (nearest neighbour). */
export function nearestIndices(n: number, N: number): Int32Array {
  const idx = new Int32Array(n);
  for (let i = 0; i < n; i++) idx[i] = Math.min(N - 1, Math.floor(((i + 0.5) * N) / n));
  return idx;
}

/** Nearest-neighbour decimation of an in-memory DEM to at most maxCells cells; notes it on the DEM. */
export function decimateDem(dem: Dem, maxCells: number): Dem {
  if (dem.width * dem.height <= maxCells) return dem;
  const [w, h] = decimatedSize(dem.width, dem.height, maxCells);
  const cols = nearestIndices(w, dem.width);
  const rows = nearestIndices(h, dem.height);
  const out = new Float32Array(w * h);
  const src = dem.elevations;
  for (let r = 0; r < h; r++) {
    const base = rows[r] * dem.width;
    const o = r * w;
    for (let c = 0; c < w; c++) out[o + c] = src[base + cols[c]];
  }
  const t = dem.georef.transform;
  const fx = dem.width / w, fy = dem.height / h;
  return {
    ...dem,
    width: w,
    height: h,
    elevations: out,
    georef: { ...dem.georef, transform: [t[0], t[1] * fx, t[2] * fy, t[3], t[4] * fx, t[5] * fy] },
    notices: [...dem.notices, decimationNotice(dem.name, dem.width, dem.height, maxCells, w, h)],
  };
}

export function decimationNotice(
  name: string, W: number, H: number, maxCells: number, w: number, h: number, fromOverview = false,
): string {
  const factor = (W / w).toFixed(2).replace(/\.?0+$/, '');
  return (
    `${name} is ${fmtCount(W)} × ${fmtCount(H)} cells, more than the limit of ${fmtCount(maxCells)}; ` +
    `read it thinned ${factor}× (nearest cell${fromOverview ? ', from an overview' : ''}) to ${fmtCount(w)} × ${fmtCount(h)}.`
  );
}

/** Refuses a DEM without a single valid elevation. Stops at the first it finds (usually the first cell): counting
 *  them all was a pass over the whole DEM on every read. */
export function requireValid(dem: Dem): Dem {
  const z = dem.elevations;
  let i = 0;
  while (i < z.length && z[i] !== z[i]) i++;
  if (i === z.length) {
    const nd = dem.nodata === null ? '' : ` (nodata ${dem.nodata})`;
    throw new DemError(`${dem.name} holds no valid elevation: every cell is nodata${nd}.`);
  }
  return dem;
}

/** One sentence for any exception a decoder library threw on this file. */
export function asDemError(name: string, e: unknown): DemError {
  if (e instanceof DemError) return e;
  const msg = e instanceof Error ? e.message : String(e);
  if (e instanceof RangeError || /out of bounds|offset|beyond|invalid (typed )?array length|end of (data|buffer|stream)|unexpected end/i.test(msg)) {
    return new DemError(`${name} is truncated or corrupt: its data ends before what its header declares.`);
  }
  if (/data check|header check|lengths set|distances? (set|too far)|bit length|buffer error|decompress|zlib|inflate|unexpected EOF|invalid (block|stored|code)/i.test(msg)) {
    return new DemError(`${name} is corrupt: its compressed data cannot be decompressed.`);
  }
  if (/filter|interlace|color type|chunk|crc|signature/i.test(msg)) {
    return new DemError(`${name} is a corrupt PNG (${firstLine(msg)}).`);
  }
  if (/geoKey|MAX_SAFE_INTEGER|planar configuration/i.test(msg)) {
    return new DemError(`${name} is corrupt: its TIFF or GeoKey directory holds impossible values.`);
  }
  if (/compression/i.test(msg)) {
    return new DemError(`${name} uses a compression Berann cannot decode (${firstLine(msg)}).`);
  }
  if (/data format|bitsPerSample|sample format/i.test(msg)) {
    return new DemError(`${name} stores its samples in a format Berann cannot decode (${firstLine(msg)}).`);
  }
  return new DemError(`${name} is corrupt or not a DEM Berann can read (${firstLine(msg)}).`);
}

function firstLine(s: string): string {
  const line = s.split('\n')[0].trim();
  return line.length > 160 ? line.slice(0, 157) + '…' : line || 'unknown error';
}
