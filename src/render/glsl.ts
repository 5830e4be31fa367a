/**
 * The #defines every shader in shaders/ receives: the deformation's constants come from src/core/deformation/constants.ts
 * so the GLSL and the reference share one definition and no number is written twice.
 */
import { COINCIDENCE_EPS2, KIND_CODE } from '../core/deformation/constants';

/** Where the elevation texture has no data it holds this value (float textures keep NaN poorly through drivers). */
export const NODATA_ELEVATION = -1e30;

/** A GLSL float literal (GLSL needs a decimal point or an exponent, and no 'e+'). */
export function glslFloat(x: number): string {
  if (!Number.isFinite(x)) throw new Error(`Cannot write ${x} as a GLSL constant.`);
  if (Number.isInteger(x) && Math.abs(x) < 1e7) return `${x}.0`;
  const [m, e] = x.toExponential().split('e');
  return `${m.includes('.') ? m : `${m}.0`}e${Number(e)}`;
}

export function sharedDefines(): Record<string, string> {
  return {
    COINCIDENCE_EPS2: glslFloat(COINCIDENCE_EPS2),
    KIND_POINT: glslFloat(KIND_CODE.point),
    KIND_VERTICAL: glslFloat(KIND_CODE.vertical),
    KIND_RADIAL: glslFloat(KIND_CODE.radial),
    // Anything below half the sentinel is nodata; real elevations are nowhere near.
    NODATA_LIMIT: glslFloat(NODATA_ELEVATION / 2),
  };
}

export const flag = (b: boolean): string => (b ? '1' : '0');
