/**
 * The displacement field as a GeoTIFF: three float32 bands dx, dy, dz in metres of model space, on the DEM's own
 * grid and georeferencing, so other software can re-apply or analyse the deformation. See docs/geotiff-exports.md.
 */
import { type Dem, DemError } from '../dem';
import type { Displacement } from '../deformation/reference';
import { modelSpaceFor, type ModelSpace } from '../model-space';
import { type GeoTiffOptions, writeGeoTiff } from './geotiff-writer';
import type { Deflate } from './compressor';
import { EXPORT_NODATA, hasNaN } from './nodata';

export interface TiffExportOptions {
  compression?: 'none' | 'deflate';
  /** The zlib compressor (compressor.ts); default fflate. */
  deflate?: Deflate;
}

export interface DisplacementTiffOptions extends TiffExportOptions {
  /** The model space the displacement was computed in; default modelSpaceFor(dem). Its scale is recorded so that
   *  readers can turn model metres into CRS units. */
  modelSpace?: ModelSpace;
  /** Whether any dx, dy or dz is NaN, when the caller knows already (the CLI's analysis finds it in the pass it makes
   *  anyway); otherwise the three bands are searched for one. */
  voids?: boolean;
}

export function exportDisplacementTiff(dem: Dem, d: Displacement, options: DisplacementTiffOptions = {}): Uint8Array {
  return writeGeoTiff(displacementTiffOptions(dem, d, options));
}

/** What exportDisplacementTiff writes, for a caller that writes it another way (writeGeoTiffAsync in the CLI). */
export function displacementTiffOptions(dem: Dem, d: Displacement, options: DisplacementTiffOptions = {}): GeoTiffOptions {
  if (d.width !== dem.width || d.height !== dem.height) {
    throw new DemError(`The displacement (${d.width}×${d.height}) does not match ${dem.name} (${dem.width}×${dem.height}).`);
  }
  const ms = options.modelSpace ?? modelSpaceFor(dem);
  return {
    width: dem.width,
    height: dem.height,
    bands: [d.dx, d.dy, d.dz],
    georef: dem.georef,
    nodata: (options.voids ?? hasNaN(d.dx, d.dy, d.dz)) ? EXPORT_NODATA : null,
    description: ['dx (east, model metres)', 'dy (north, model metres)', 'dz (up, metres)'],
    unit: 'metre',
    metadata: {
      // Plain numbers, no quotes: geotiff.js returns the XML text without unescaping it.
      BERANN_MODEL_SPACE: ms.kind,
      BERANN_MODEL_ORIGIN: `${ms.origin[0]} ${ms.origin[1]}`,
      BERANN_MODEL_SCALE: `${ms.scale[0]} ${ms.scale[1]}`,
      BERANN_DISPLACEMENT: 'deformed position = (X + dx / sx, Y + dy / sy, elevation + dz), sx sy = BERANN_MODEL_SCALE',
    },
    compression: options.compression,
    ...(options.deflate ? { deflate: options.deflate } : {}),
  };
}
