/**
 * The deformed terrain as an ordinary DEM: the deformed surface resampled onto the ORIGINAL regular grid, which is
 * what other terrain software imports. See docs/geotiff-exports.md.
 *
 * Each grid cell is split into the same two triangles as in the GLB export (along the diagonal from (col+1, row) to
 * (col, row+1)); a triangle with a nodata corner is dropped. Every deformed triangle is rasterised in grid space onto
 * the cell centres it covers, and its deformed elevation is interpolated barycentrically. Where the deformation folds
 * the surface over itself several triangles cover a centre; the highest elevation wins (the surface seen from above).
 * Centres nothing lands on are nodata. A valid vertex that belongs to no complete triangle (an island between voids)
 * is deposited at the nearest cell centre, so that an identity deformation returns every valid input elevation.
 */
import { type Dem, DemError } from '../dem';
import type { Displacement } from '../deformation/reference';
import { gridToModelTransform, type ModelSpace } from '../model-space';
import { type GeoTiffOptions, writeGeoTiff } from './geotiff-writer';
import { EXPORT_NODATA } from './nodata';
import type { TiffExportOptions } from './displacement-tiff';

/** A grid centre this close outside a triangle (in barycentric units, about cells) still counts as covered, so
 *  float32 rounding of the displacement cannot open pin-holes along shared edges or at the mesh border. */
const COVER_EPS = 1e-6;

/** The deformed surface on the original grid, row-major; NaN where nothing lands. */
export function resampleDeformedDem(dem: Dem, d: Displacement, ms: ModelSpace): Float32Array {
  const { width: w, height: h } = dem;
  if (d.width !== w || d.height !== h) {
    throw new DemError(`The displacement (${d.width}×${d.height}) does not match ${dem.name} (${w}×${h}).`);
  }
  const a = gridToModelTransform(dem, ms);
  const det = a[1] * a[5] - a[2] * a[4];
  if (!(Math.abs(det) > 0)) throw new DemError(`${dem.name} has a degenerate geotransform.`);
  // The grid transform is affine, so a vertex's deformed grid position is its own (col, row) plus the inverse linear
  // part applied to its horizontal displacement: exact for zero displacement.
  const m00 = a[5] / det, m01 = -a[2] / det, m10 = -a[4] / det, m11 = a[1] / det;

  const n = w * h;
  const gc = new Float64Array(n), gr = new Float64Array(n), gz = new Float64Array(n);
  const valid = new Uint8Array(n);
  const z0 = dem.elevations;
  for (let row = 0, i = 0; row < h; row++) {
    for (let col = 0; col < w; col++, i++) {
      const dx = d.dx[i], dy = d.dy[i], z = z0[i] + d.dz[i];
      // A non-finite corner would give a triangle whose bounding box spans the whole grid.
      if (!(Number.isFinite(z) && Number.isFinite(dx) && Number.isFinite(dy))) continue;
      valid[i] = 1;
      gc[i] = col + m00 * dx + m01 * dy;
      gr[i] = row + m10 * dx + m11 * dy;
      gz[i] = z;
    }
  }

  const out = new Float32Array(n).fill(-Infinity);
  const used = new Uint8Array(n);
  for (let row = 0; row + 1 < h; row++) {
    for (let col = 0; col + 1 < w; col++) {
      const i00 = row * w + col, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
      if (valid[i10] & valid[i01]) {
        if (valid[i00]) {
          rasterTriangle(gc, gr, gz, i00, i01, i10, out, w, h);
          used[i00] = used[i01] = used[i10] = 1;
        }
        if (valid[i11]) {
          rasterTriangle(gc, gr, gz, i10, i01, i11, out, w, h);
          used[i10] = used[i01] = used[i11] = 1;
        }
      }
    }
  }
  for (let i = 0; i < n; i++) {
    if (!valid[i] || used[i]) continue;
    const x = Math.round(gc[i]), y = Math.round(gr[i]);
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const k = y * w + x;
    if (gz[i] > out[k]) out[k] = gz[i];
  }
  for (let k = 0; k < n; k++) if (out[k] === -Infinity) out[k] = NaN;
  return out;
}

/** Interpolates the triangle (p, q, s) of grid-space corners onto the cell centres it covers, keeping the maximum. */
function rasterTriangle(gc: Float64Array, gr: Float64Array, gz: Float64Array, p: number, q: number, s: number,
  out: Float32Array, w: number, h: number): void {
  const c0 = gc[p], r0 = gr[p], c1 = gc[q], r1 = gr[q], c2 = gc[s], r2 = gr[s];
  const colMin = Math.max(0, Math.ceil((c0 < c1 ? (c0 < c2 ? c0 : c2) : (c1 < c2 ? c1 : c2)) - COVER_EPS));
  const colMax = Math.min(w - 1, Math.floor((c0 > c1 ? (c0 > c2 ? c0 : c2) : (c1 > c2 ? c1 : c2)) + COVER_EPS));
  if (colMin > colMax) return;
  const rowMin = Math.max(0, Math.ceil((r0 < r1 ? (r0 < r2 ? r0 : r2) : (r1 < r2 ? r1 : r2)) - COVER_EPS));
  const rowMax = Math.min(h - 1, Math.floor((r0 > r1 ? (r0 > r2 ? r0 : r2) : (r1 > r2 ? r1 : r2)) + COVER_EPS));
  if (rowMin > rowMax) return;
  const e1c = c1 - c0, e1r = r1 - r0, e2c = c2 - c0, e2r = r2 - r0;
  const area = e1c * e2r - e2c * e1r;
  if (!(Math.abs(area) > 1e-12)) return; // collapsed to a line: covers no area
  const inv = 1 / area;
  const za = gz[p], zb = gz[q] - za, zc = gz[s] - za;
  for (let y = rowMin; y <= rowMax; y++) {
    const ey = y - r0;
    for (let x = colMin; x <= colMax; x++) {
      const ex = x - c0;
      const l1 = (ex * e2r - e2c * ey) * inv;
      const l2 = (e1c * ey - ex * e1r) * inv;
      if (l1 < -COVER_EPS || l2 < -COVER_EPS || 1 - l1 - l2 < -COVER_EPS) continue;
      const z = za + l1 * zb + l2 * zc;
      const k = y * w + x;
      if (z > out[k]) out[k] = z;
    }
  }
}

/** The resampled deformed DEM as a single-band float32 GeoTIFF with the input's georeferencing. */
export function exportDeformedDem(dem: Dem, d: Displacement, ms: ModelSpace, options: TiffExportOptions = {}): Uint8Array {
  return writeGeoTiff(deformedDemTiffOptions(dem, d, ms, options));
}

/** What exportDeformedDem writes (the resampling done), for a caller that writes it another way. */
export function deformedDemTiffOptions(dem: Dem, d: Displacement, ms: ModelSpace, options: TiffExportOptions = {}): GeoTiffOptions {
  const z = resampleDeformedDem(dem, d, ms);
  let empty = false;
  for (let k = 0; k < z.length; k++) if (z[k] !== z[k]) { empty = true; break; }
  return {
    width: dem.width,
    height: dem.height,
    bands: [z],
    georef: dem.georef,
    nodata: empty ? EXPORT_NODATA : null,
    description: ['deformed elevation (metres)'],
    unit: 'metre',
    compression: options.compression,
    ...(options.deflate ? { deflate: options.deflate } : {}),
  };
}
