/**
 * The bending angle θ(s): a monotone piecewise cubic Hermite interpolant through the control points, constant
 * beyond the first and last point. Interior tangents are the Fritsch–Butland weighted harmonic mean of the adjacent
 * secants (the Fritsch–Carlson monotone family, as in scipy's PCHIP), zero at local extrema; the end tangents are
 * zero so that θ′ is continuous where the constant extension starts. θ is C¹ everywhere, so the bent base has a
 * continuously turning normal.
 */
import type { BendingCurvePoint } from './types';

export const DEG = Math.PI / 180;

/** The curve in radians with its Hermite tangents. */
export interface AngleCurve {
  d: Float64Array;
  theta: Float64Array;
  /** dθ/ds at each control point, radians per metre. */
  slope: Float64Array;
}

export function angleCurve(points: readonly BendingCurvePoint[]): AngleCurve {
  const n = points.length;
  const d = new Float64Array(n), theta = new Float64Array(n), slope = new Float64Array(n);
  for (let i = 0; i < n; i++) { d[i] = points[i].distance; theta[i] = points[i].angle * DEG; }
  for (let i = 1; i < n - 1; i++) {
    const h0 = d[i] - d[i - 1], h1 = d[i + 1] - d[i];
    const s0 = (theta[i] - theta[i - 1]) / h0, s1 = (theta[i + 1] - theta[i]) / h1;
    if (s0 * s1 <= 0) continue; // a local extremum or a flat piece: a zero tangent keeps it from overshooting
    const w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
    slope[i] = (w1 + w2) / (w1 / s0 + w2 / s1);
  }
  return { d, theta, slope };
}

/** θ(s) and θ′(s) in radians and radians per metre. */
export function evalAngle(c: AngleCurve, s: number, out: [number, number] = [0, 0]): [number, number] {
  const n = c.d.length;
  if (n === 0) { out[0] = 0; out[1] = 0; return out; }
  if (s <= c.d[0]) { out[0] = c.theta[0]; out[1] = 0; return out; }
  if (s >= c.d[n - 1]) { out[0] = c.theta[n - 1]; out[1] = 0; return out; }
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (c.d[m] <= s) lo = m; else hi = m; }
  const h = c.d[hi] - c.d[lo];
  hermite(c.theta[lo], c.slope[lo] * h, c.theta[hi], c.slope[hi] * h, (s - c.d[lo]) / h, out);
  out[1] /= h;
  return out;
}

/** The bending angle in degrees at a distance along the axis (for drawing the curve editor's graph). */
export function bendingAngle(points: readonly BendingCurvePoint[], distance: number): number {
  return evalAngle(angleCurve(points), distance)[0] / DEG;
}

/**
 * Cubic Hermite on the unit interval: value and derivative (per unit u) at u ∈ [0, 1] from end values p0, p1 and
 * end derivatives m0, m1 (already multiplied by the interval length).
 */
export function hermite(p0: number, m0: number, p1: number, m1: number, u: number, out: [number, number]): void {
  const u2 = u * u, u3 = u2 * u;
  out[0] = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
  out[1] = (6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 + (3 * u2 - 2 * u) * m1;
}
