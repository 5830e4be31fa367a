/**
 * The control-point texture: the handles as the deformation shader reads them (RGBA32F, one column per handle):
 *   row 0: p.x, p.y, p.z, kind code      (original position, model space)
 *   row 1: u.x, u.y, u.z, radius         (u = q − p, computed here in float64 so that float32 keeps it exact to ~1e-7·|u|)
 *   row 2: strength, 0, 0, 0             (radial handles)
 * The handle order is the caller's: where a grid vertex coincides with several handles the first one wins, as in the
 * reference.
 */
import { KIND_CODE, MAX_HANDLES } from '../core/deformation/constants';
import type { ControlPoint } from '../core/handle';

export const CONTROL_POINT_ROWS = 3;

export interface PackedControlPoints {
  /** Texture width: the number of handles, at least 1 (a texture cannot be empty). */
  width: number;
  count: number;
  data: Float32Array;
}

export function packControlPoints(cps: readonly ControlPoint[]): PackedControlPoints {
  if (cps.length > MAX_HANDLES) {
    throw new Error(`The view can deform with at most ${MAX_HANDLES} handles at once; there are ${cps.length}.`);
  }
  const width = Math.max(1, cps.length);
  const data = new Float32Array(width * CONTROL_POINT_ROWS * 4);
  cps.forEach((c, i) => {
    const r0 = i * 4, r1 = (width + i) * 4, r2 = (2 * width + i) * 4;
    data[r0] = c.p[0]; data[r0 + 1] = c.p[1]; data[r0 + 2] = c.p[2]; data[r0 + 3] = KIND_CODE[c.kind];
    data[r1] = c.q[0] - c.p[0]; data[r1 + 1] = c.q[1] - c.p[1]; data[r1 + 2] = c.q[2] - c.p[2]; data[r1 + 3] = c.radius;
    data[r2] = c.strength;
  });
  return { width, count: cps.length, data };
}
