/**
 * Constants shared by the TS/WASM reference and the GLSL in shaders/ (the renderer injects them as #defines), so that
 * both implement one definition. See docs/deformation.md.
 */

/** Squared distance (m²) below which a grid point is taken to coincide with a control point and lands exactly on q. */
export const COINCIDENCE_EPS2 = 1e-10;

/** Radial strength k must satisfy −RADIAL_STRENGTH_LIMIT ≤ k ≤ RADIAL_STRENGTH_LIMIT. The radial map is fold-free for
 *  −1 < k < 1.25 (see docs/deformation.md); the limit leaves a margin. */
export const RADIAL_STRENGTH_LIMIT = 0.9;

/** Most handles the GPU pass accepts in one control-point texture. */
export const MAX_HANDLES = 1024;

/** Handle kind codes, as stored in the control-point texture. */
export const KIND_CODE = { point: 0, vertical: 1, radial: 2 } as const;

export const DEFAULT_EXPONENT = 2;
export const DEFAULT_ALPHA = 1;
