/**
 * The displacement field as a GeoTIFF: three float32 bands dx, dy, dz in metres of model space, on the DEM's own
 * grid and georeferencing, so other software can re-apply or analyse the deformation. See docs/geotiff-exports.md.
 */
import { type Dem, DemError } from '../dem';
import type { Displacement } from '../deformation/reference';
import { writeGeoTiff } from './geotiff-writer';
import { EXPORT_NODATA, hasNaN } from './nodata';

export interface TiffExportOptions {
  compression?: 'none' | 'deflate';
}

export function exportDisplacementTiff(dem: Dem, d: Displacement, options: TiffExportOptions = {}): Uint8Array {
  if (d.width !== dem.width || d.height !== dem.height) {
    throw new DemError(`The displacement (${d.width}×${d.height}) does not match ${dem.name} (${dem.width}×${dem.height}).`);
  }
  return writeGeoTiff({
    width: dem.width,
    height: dem.height,
    bands: [d.dx, d.dy, d.dz],
    georef: dem.georef,
    nodata: hasNaN(d.dx, d.dy, d.dz) ? EXPORT_NODATA : null,
    description: ['dx (east, model metres)', 'dy (north, model metres)', 'dz (up, metres)'],
    unit: 'metre',
    compression: options.compression,
  });
}
