/**
 * Bounds of every number in a project file (schema.ts, ../bending/schema.ts). Beyond them a value means nothing on Earth and overflows float32 (the GPU, the GeoTIFF
 * exports) or float64 squares in the deformation, so an export would "succeed" with an empty or non-finite DEM.
 * They are far outside anything real: the widest CRS coordinates (Web Mercator, feet State Plane) are under 10⁸.
 */
/** |X|, |Y| of a handle, exclusive: CRS units (degrees, metres or feet). */
export const MAX_COORDINATE = 1e8;
/** |z| of a handle, inclusive, metres: ±100 km. */
export const MAX_ELEVATION = 1e5;
/** Radii and distances, metres: more than MIN_LENGTH (1 mm), less than MAX_LENGTH (100 000 km). */
export const MIN_LENGTH = 1e-3;
export const MAX_LENGTH = 1e8;
/** The Parameters panel's ranges (src/ui/panels/params.ts), so every project the app writes is valid and no file can
 *  ask for a weight exponent the app could not show. */
export const MIN_EXPONENT = 1;
export const MAX_EXPONENT = 10;
export const MIN_ALPHA = 0.1;
export const MAX_ALPHA = 10;
export const MIN_VIEW_EXAGGERATION = 0.1;
export const MAX_VIEW_EXAGGERATION = 20;
export const MIN_FOV = 5;
export const MAX_FOV = 120;
/** Camera positions are model-space metres; the orbit reaches 6.3 extents from the terrain, and an extent is under
 *  4·10⁷ m, so 10⁹ m holds every camera the app can place. */
export const MAX_CAMERA_COORDINATE = 1e9;
/** More pyramid levels than a 10⁶-cell side can have (2²⁰). */
export const MAX_LEVEL = 32;
/** Saved views (the `views` section): more than anyone names by hand, few enough that the Views panel stays a list. */
export const MAX_VIEWS = 100;
