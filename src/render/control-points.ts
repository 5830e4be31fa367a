/**
 * The control-point texture: the handles as the deformation shader reads them (RGBA32F, 3 rows):
 *   row 0, column i: p.x, p.y, p.z, kind code   (handle i's original position, model space)
 *   row 1, column i: u.x, u.y, u.z, radius      (u = q − p, computed here in float64 so float32 keeps it to ~1e-7·|u|)
 *   row 2, column j: p.x, p.y, radius, strength (the j-th radial handle with radius > 0 and strength ≠ 0: its field)
 *   row 3, column j: p.x, p.y, u.x, u.y         (the j-th non-vertical handle: the MLS rotation's second loop)
 * Rows 0–1 keep the caller's order: where a grid vertex coincides with several handles the first one wins, as in the
 * reference. Rows 2 and 3 let the shader run the radial fields and the MLS rotation in loops of their own, without a
 * per-handle branch.
 */
import { KIND_CODE, MAX_HANDLES } from '../core/deformation/constants';
import type { ControlPoint } from '../core/handle';

export const CONTROL_POINT_ROWS = 4;

export interface PackedControlPoints {
  /** Texture width: the number of handles, at least 1 (a texture cannot be empty). */
  width: number;
  count: number;
  radialCount: number;
  horizontalCount: number;
  data: Float32Array;
}

export function packControlPoints(cps: readonly ControlPoint[]): PackedControlPoints {
  if (cps.length > MAX_HANDLES) {
    throw new Error(`The view can deform with at most ${MAX_HANDLES} handles at once; there are ${cps.length}.`);
  }
  const width = Math.max(1, cps.length);
  const data = new Float32Array(width * CONTROL_POINT_ROWS * 4);
  let radialCount = 0, horizontalCount = 0;
  cps.forEach((c, i) => {
    const r0 = i * 4, r1 = (width + i) * 4;
    data[r0] = c.p[0]; data[r0 + 1] = c.p[1]; data[r0 + 2] = c.p[2]; data[r0 + 3] = KIND_CODE[c.kind];
    data[r1] = c.q[0] - c.p[0]; data[r1 + 1] = c.q[1] - c.p[1]; data[r1 + 2] = c.q[2] - c.p[2]; data[r1 + 3] = c.radius;
    // reference.ts radialField: no field unless radius > 0 and strength ≠ 0.
    if (c.kind === 'radial' && c.radius > 0 && c.strength !== 0) {
      const r2 = (2 * width + radialCount++) * 4;
      data[r2] = c.p[0]; data[r2 + 1] = c.p[1]; data[r2 + 2] = c.radius; data[r2 + 3] = c.strength;
    }
    // reference.ts displacementAt: vertical handles take no part in the horizontal displacement.
    if (c.kind !== 'vertical') {
      const r3 = (3 * width + horizontalCount++) * 4;
      data[r3] = c.p[0]; data[r3 + 1] = c.p[1]; data[r3 + 2] = data[r1]; data[r3 + 3] = data[r1 + 1];
    }
  });
  return { width, count: cps.length, radialCount, horizontalCount, data };
}
