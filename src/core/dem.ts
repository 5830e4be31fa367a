/**
 * The terrain model: a regular grid of elevations with its georeferencing.
 * Pure data, shared by the readers, the deformation, the exporters, the CLI and the app.
 */

/** GDAL-style geotransform, always for the cell's upper-left *corner* (PixelIsArea convention):
 *  X = t[0] + col·t[1] + row·t[2],  Y = t[3] + col·t[4] + row·t[5].
 *  Readers of PixelIsPoint rasters shift by half a cell so that this stays true. */
export type GeoTransform = [number, number, number, number, number, number];

export type RasterType = 'PixelIsArea' | 'PixelIsPoint';

/** The horizontal unit of the CRS coordinates. */
export type LinearUnit = 'metre' | 'foot' | 'us-survey-foot' | 'degree' | 'unknown';

export const METRES_PER_UNIT: Record<Exclude<LinearUnit, 'degree'>, number> = {
  metre: 1,
  foot: 0.3048,
  'us-survey-foot': 1200 / 3937,
  unknown: 1,
};

export interface Georef {
  transform: GeoTransform;
  /** EPSG code of the horizontal CRS, when known. */
  epsg: number | null;
  /** WKT of the CRS, when the source gave one (an .asc's .prj, for instance). */
  wkt: string | null;
  /** Whether the CRS coordinates are longitude/latitude in degrees. */
  geographic: boolean;
  /** Unit of the CRS coordinates ('degree' for a geographic CRS). */
  unit: LinearUnit;
  /** How the source declared its raster; the transform above is already normalised to corners. */
  rasterType: RasterType;
  /** The model-space origin in CRS units when it is not this grid's extent centre. A pyramid level sets it to the
   *  finest level's centre, so that a model-space point means the same place at every level. */
  modelOrigin?: [number, number];
}

export interface Dem {
  /** File name or sample id, for messages. */
  name: string;
  width: number;
  height: number;
  /** Row-major, row 0 at the top (north for a north-up raster), metres; NaN where there is no data. */
  elevations: Float32Array;
  georef: Georef;
  /** The nodata value the source declared, or null. */
  nodata: number | null;
  /** The source's sample type: 'int16', 'uint8', 'float32', …, or e.g. 'terrarium-png'. */
  dtype: string;
  /** Things the user should know about how the DEM was read (an overview was used, voids were filled, …). */
  notices: string[];
}

/** Error for a file or input the user gave us that we refuse. The message is for the user: it names the file and
 *  the problem, and is shown without a stack trace. */
export class DemError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'DemError';
  }
}

/** Largest grid a reader will load whole (cells). Bigger rasters are read from an overview or a decimated window. */
export const MAX_CELLS = 16_777_216; // 4096²
/** Largest declared raster dimension accepted at all; beyond this the header is taken to be corrupt or hostile. */
export const MAX_DIMENSION = 1_000_000;

export function countValid(elevations: Float32Array): number {
  let n = 0;
  for (let i = 0; i < elevations.length; i++) if (elevations[i] === elevations[i]) n++;
  return n;
}

export function elevationRange(elevations: Float32Array): { min: number; max: number } {
  let min = Infinity, max = -Infinity;
  for (let i = 0; i < elevations.length; i++) {
    const z = elevations[i];
    if (z < min) min = z;
    if (z > max) max = z;
  }
  return { min, max };
}
