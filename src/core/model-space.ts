/**
 * Model space: the metric frame in which all deformation maths happens. See docs/model-space.md.
 *
 * model x = sx · (X − X0),  model y = sy · (Y − Y0),  model z = elevation in metres,
 * where (X0, Y0) is the DEM centre in CRS units (the local origin, so float32 keeps centimetres on UTM-sized
 * coordinates) and sx, sy are metres per CRS unit:
 *  - projected CRS: the unit's length in metres (1, 0.3048, 1200/3937, …); for Web Mercator (EPSG:3857) additionally
 *    cos(φ0), so that distances are true at the centre latitude φ0;
 *  - geographic CRS: a local equirectangular projection about the centre on the WGS84 ellipsoid,
 *    sx = N(φ0)·cos φ0·π/180, sy = M(φ0)·π/180 (N, M: prime-vertical and meridional radii of curvature).
 * The map is affine, so the DEM grid stays a regular grid in model space and the inverse is exact.
 */
import { type Dem, type Georef, METRES_PER_UNIT } from './dem';

export interface ModelSpace {
  kind: 'projected' | 'geographic-local';
  /** Local origin in CRS units: the centre of the DEM's extent. */
  origin: [number, number];
  /** Metres per CRS unit along X and Y. */
  scale: [number, number];
}

const WGS84_A = 6378137;
const WGS84_E2 = 6.69437999014e-3;
const WEB_MERCATOR_EPSG = new Set([3857, 900913, 3785, 102100]);
const DEG = Math.PI / 180;

/** Centre of the raster extent in CRS units. */
export function extentCentre(width: number, height: number, t: Georef['transform']): [number, number] {
  const c = width / 2, r = height / 2;
  return [t[0] + c * t[1] + r * t[2], t[3] + c * t[4] + r * t[5]];
}

export function modelSpaceFor(dem: Pick<Dem, 'width' | 'height' | 'georef'>): ModelSpace {
  const g = dem.georef;
  const origin = g.modelOrigin ?? extentCentre(dem.width, dem.height, g.transform);
  if (g.geographic) {
    const phi = origin[1] * DEG;
    const s = Math.sin(phi);
    const w = Math.sqrt(1 - WGS84_E2 * s * s);
    const N = WGS84_A / w;
    const M = (WGS84_A * (1 - WGS84_E2)) / (w * w * w);
    return { kind: 'geographic-local', origin, scale: [N * Math.cos(phi) * DEG, M * DEG] };
  }
  const unit = g.unit === 'degree' ? 1 : METRES_PER_UNIT[g.unit];
  let k = unit;
  if (g.epsg !== null && WEB_MERCATOR_EPSG.has(g.epsg)) {
    const lat = 2 * Math.atan(Math.exp((origin[1] * unit) / WGS84_A)) - Math.PI / 2;
    k = unit * Math.cos(lat);
  }
  return { kind: 'projected', origin, scale: [k, k] };
}

export function crsToModel(ms: ModelSpace, X: number, Y: number): [number, number] {
  return [(X - ms.origin[0]) * ms.scale[0], (Y - ms.origin[1]) * ms.scale[1]];
}

export function modelToCrs(ms: ModelSpace, x: number, y: number): [number, number] {
  return [x / ms.scale[0] + ms.origin[0], y / ms.scale[1] + ms.origin[1]];
}

/**
 * Affine map from grid (col, row) to model (x, y), for the vertex at the cell centre:
 * x = a[0] + col·a[1] + row·a[2],  y = a[3] + col·a[4] + row·a[5].
 */
export function gridToModelTransform(dem: Pick<Dem, 'georef'>, ms: ModelSpace): GridTransform {
  const t = dem.georef.transform;
  const [sx, sy] = ms.scale;
  const X0 = t[0] + 0.5 * t[1] + 0.5 * t[2] - ms.origin[0];
  const Y0 = t[3] + 0.5 * t[4] + 0.5 * t[5] - ms.origin[1];
  return [X0 * sx, t[1] * sx, t[2] * sx, Y0 * sy, t[4] * sy, t[5] * sy];
}

export type GridTransform = [number, number, number, number, number, number];

export function gridToModel(a: GridTransform, col: number, row: number): [number, number] {
  return [a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5]];
}

/** Inverse of gridToModel: fractional (col, row) of a model-space point. */
export function modelToGrid(a: GridTransform, x: number, y: number): [number, number] {
  const det = a[1] * a[5] - a[2] * a[4];
  const dx = x - a[0], dy = y - a[3];
  return [(a[5] * dx - a[2] * dy) / det, (-a[4] * dx + a[1] * dy) / det];
}
