/**
 * The CRS and the grid → CRS transform of a GeoTIFF, from its GeoKeys and model tags.
 * The transform returned is always for cell corners (PixelIsArea); PixelIsPoint rasters are shifted by half a cell.
 */
import { DemError, type GeoTransform, type Georef, type LinearUnit } from '../dem';

export type GeoKeys = Partial<Record<string, unknown>>;

const USER_DEFINED = 32767;

/** EPSG linear unit codes (ProjLinearUnitsGeoKey) Berann knows. */
export const LINEAR_UNIT_CODES: Record<number, Exclude<LinearUnit, 'degree'>> = {
  9001: 'metre',
  9002: 'foot',
  9003: 'us-survey-foot',
};

/** Metres per unit for VerticalUnitsGeoKey. */
const VERTICAL_UNIT_METRES: Record<number, number> = { 9001: 1, 9002: 0.3048, 9003: 1200 / 3937 };

export interface ModelTags {
  transformation?: ArrayLike<number> | null;
  tiepoint?: ArrayLike<number> | null;
  pixelScale?: ArrayLike<number> | null;
}

function num(v: unknown): number | null {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

/** Grid (col, row) → CRS transform as the file states it (for cell corners, or centres if PixelIsPoint). */
export function rawTransform(name: string, tags: ModelTags): GeoTransform | null {
  const m = tags.transformation;
  if (m && m.length >= 16) {
    const t: GeoTransform = [m[3], m[0], m[1], m[7], m[4], m[5]];
    if (t.every(Number.isFinite) && t[1] * t[5] - t[2] * t[4] !== 0) return t;
    throw new DemError(`${name} has a ModelTransformation that does not map cells to distinct places.`);
  }
  const tp = tags.tiepoint, s = tags.pixelScale;
  if (tp && tp.length >= 6 && s && s.length >= 2) {
    // With a pixel scale only the first tie point matters (as in GDAL).
    const [I, J, , X, Y] = [tp[0], tp[1], tp[2], tp[3], tp[4]];
    const sx = s[0], sy = s[1];
    if (![I, J, X, Y, sx, sy].every(Number.isFinite) || sx === 0 || sy === 0) {
      throw new DemError(`${name} has a ModelTiepoint or ModelPixelScale that is not a usable georeference.`);
    }
    return [X - I * sx, sx, 0, Y + J * sy, 0, -sy];
  }
  if (tp && tp.length >= 12) {
    throw new DemError(`${name} is georeferenced only by ground control points; Berann needs a regular grid (warp it first, e.g. with gdalwarp).`);
  }
  return null;
}

export function toCornerTransform(t: GeoTransform, pixelIsPoint: boolean): GeoTransform {
  if (!pixelIsPoint) return t;
  return [t[0] - 0.5 * (t[1] + t[2]), t[1], t[2], t[3] - 0.5 * (t[4] + t[5]), t[4], t[5]];
}

/** The CRS part of the georef from the GeoKeys; notices explain every assumption made. */
export function crsFromGeoKeys(
  name: string,
  keys: GeoKeys | null,
  transform: GeoTransform,
  width: number,
  height: number,
  notices: string[],
): Pick<Georef, 'epsg' | 'geographic' | 'unit'> {
  const k = keys ?? {};
  const model = num(k.GTModelTypeGeoKey);
  const projCS = num(k.ProjectedCSTypeGeoKey);
  const geogCS = num(k.GeographicTypeGeoKey);
  if (model === 3) {
    throw new DemError(`${name} uses a geocentric (earth-centred XYZ) model; Berann needs a geographic or projected CRS.`);
  }
  let projected: boolean;
  if (model === 1) projected = true;
  else if (model === 2) projected = false;
  else if (projCS !== null) projected = true;
  else if (geogCS !== null) projected = false;
  else {
    projected = !looksLikeDegrees(transform, width, height);
    notices.push(
      projected
        ? `${name} does not say which CRS it uses; its coordinates were taken as projected metres.`
        : `${name} does not say which CRS it uses; its coordinates look like degrees and were taken as WGS 84 longitude/latitude.`,
    );
    return projected ? { epsg: null, geographic: false, unit: 'unknown' } : { epsg: 4326, geographic: true, unit: 'degree' };
  }
  if (!projected) {
    const epsg = geogCS !== null && geogCS !== USER_DEFINED ? geogCS : null;
    if (epsg === null) notices.push(`${name} uses a user-defined geographic CRS; it was treated as WGS 84 longitude/latitude.`);
    const ang = num(k.GeogAngularUnitsGeoKey);
    if (ang !== null && ang !== 9102 && ang !== 9122 && ang !== USER_DEFINED) {
      notices.push(`${name} declares angular unit ${ang}; its coordinates were taken as degrees.`);
    }
    return { epsg, geographic: true, unit: 'degree' };
  }
  const epsg = projCS !== null && projCS !== USER_DEFINED ? projCS : null;
  const lu = num(k.ProjLinearUnitsGeoKey);
  let unit: LinearUnit;
  if (lu !== null && LINEAR_UNIT_CODES[lu]) unit = LINEAR_UNIT_CODES[lu];
  else if (lu === null && epsg !== null) unit = 'metre'; // nearly every EPSG projected CRS is metric
  else {
    unit = 'unknown';
    notices.push(
      lu === null
        ? `${name} does not state the unit of its projected coordinates; they were taken as metres.`
        : `${name} uses linear unit ${lu}, which Berann does not know; its coordinates were taken as metres.`,
    );
  }
  return { epsg, geographic: false, unit };
}

/** Metres per stored elevation unit (VerticalUnitsGeoKey), 1 when absent or unknown. */
export function verticalScale(name: string, keys: GeoKeys | null, notices: string[]): number {
  const v = num(keys?.VerticalUnitsGeoKey);
  if (v === null || v === 9001 || v === USER_DEFINED) return 1;
  const m = VERTICAL_UNIT_METRES[v];
  if (m === undefined) {
    notices.push(`${name} declares vertical unit ${v}, which Berann does not know; elevations were taken as metres.`);
    return 1;
  }
  notices.push(`${name} stores elevations in feet; they were converted to metres.`);
  return m;
}

/** Whether the raster's extent lies within longitude/latitude bounds (with room for a half-cell overhang). */
export function extentFitsDegrees(t: GeoTransform, width: number, height: number): boolean {
  const xs = [t[0], t[0] + width * t[1] + height * t[2]];
  const ys = [t[3], t[3] + width * t[4] + height * t[5]];
  const sx = Math.abs(t[1]) + Math.abs(t[2]), sy = Math.abs(t[4]) + Math.abs(t[5]);
  return xs.every((x) => x >= -360 - sx && x <= 360 + sx) && ys.every((y) => y >= -90 - sy && y <= 90 + sy);
}

/** Whether undeclared coordinates are plausibly degrees: inside lon/lat bounds with cells under a degree and a half. */
export function looksLikeDegrees(t: GeoTransform, width: number, height: number): boolean {
  return Math.abs(t[1]) < 1.5 && Math.abs(t[5]) < 1.5 && extentFitsDegrees(t, width, height);
}
