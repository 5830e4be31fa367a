/**
 * The inverse map bent → flat, for picking and dragging on the bent view. The across coordinate is unchanged. In
 * the (along, up) plane the bent point W must lie on the normal of the base at the sought s:
 *   f(s) = (W − B(s))·T(s) = 0,  T = (cos θ, sin θ),   f′(s) ≈ −1 + θ′(s)·H,
 * which is strictly decreasing as long as |θ′·H| < 1 (no point sits beyond the base's centre of curvature, i.e. the
 * normals of the base do not cross under it). Beyond the extent the base is straight, so f(s) → ±∞ and a bracket
 * always exists; a bisection-safeguarded Newton iteration finds the root. Then H = (W − B(s))·N(s) and
 * h = (H + c(s)·t²/(2R)) / e(s).
 */
import type { Vec3 } from '../handle';
import { bendJacobian, localCoordinates, profiles, resolveTable } from './bend';
import { sampleBase, type BaseSample, type BendingTable } from './table';
import type { Bending, BendingFrame } from './types';

const MAX_ITERATIONS = 200;

/** Flat (locally deformed) model-space point that bends to the bent point w. */
export function unbendPoint(frame: BendingFrame, b: Bending | BendingTable, w: Vec3): Vec3 {
  const tb = resolveTable(frame, b);
  if (tb.identity) return [w[0], w[1], w[2]];
  const [sw, t, up] = localCoordinates(frame, w);
  const B: BaseSample = { U: 0, Z: 0, theta: 0, dU: 0, dZ: 0, dTheta: 0 };
  const f = (s: number): [number, number, number] => {
    sampleBase(tb, s, B);
    const ea = sw - s - B.U, eu = up - B.Z;
    const cos = Math.cos(B.theta), sin = Math.sin(B.theta);
    const H = -ea * sin + eu * cos;
    return [ea * cos + eu * sin, -(1 + B.dU) * cos - B.dZ * sin + B.dTheta * H, H];
  };
  const L = frame.length;
  const r = Math.hypot(sw, up);
  const endX = L + sampleBase(tb, L, B).U, endZ = B.Z;
  let lo = -r - 1, hi = L + r + Math.hypot(endX, endZ) + 1;
  const tol = 1e-12 * (L + r + 1);
  let s = Math.min(Math.max(sw, lo), hi);
  let H = 0;
  for (let i = 0; i < MAX_ITERATIONS; i++) {
    const [g, dg, h] = f(s);
    H = h;
    if (g === 0) break;
    if (g > 0) lo = s; else hi = s;
    const step = dg < 0 ? -g / dg : NaN;
    // A Newton step this small leaves an error of its square: done (it may not even move s by one ulp).
    if (Math.abs(step) <= tol) { s += step; H = f(s)[2]; break; }
    const next = s + step;
    s = next > lo && next < hi ? next : (lo + hi) / 2;
    if (hi - lo <= tol) { H = f(s)[2]; break; }
  }
  const p = profiles(tb, s);
  const R = tb.bending.horizon.radius;
  const h = (H + (R === null ? 0 : (p.c * t * t) / (2 * R))) / p.e;
  const dAlong = s - sw;
  return [w[0] + frame.axis[0] * dAlong, w[1] + frame.axis[1] * dAlong, frame.base + h];
}

/**
 * The flat-space motion that produces a small bent-space motion dw at the bent point w: J⁻¹·dw with J the
 * Jacobian at unbend(w). For a finite drag use unbendPoint(w + dw) − unbendPoint(w) instead.
 */
export function unbendDirection(frame: BendingFrame, b: Bending | BendingTable, w: Vec3, dw: Vec3): Vec3 {
  const J = bendJacobian(frame, b, unbendPoint(frame, b, w));
  return solve3(J, dw);
}

/** Solve J·x = y (Cramer's rule); a singular J (a fold) gives non-finite components. */
function solve3(m: number[], y: Vec3): Vec3 {
  const [a, b, c, d, e, f, g, h, i] = m;
  const A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const det = a * A + b * B + c * C;
  return [
    (y[0] * A - b * (y[1] * i - f * y[2]) + c * (y[1] * h - e * y[2])) / det,
    (a * (y[1] * i - f * y[2]) - y[0] * (d * i - f * g) + c * (d * y[2] - y[1] * g)) / det,
    (a * (e * y[2] - y[1] * h) - b * (d * y[2] - y[1] * g) + y[0] * C) / det,
  ];
}
