/**
 * The bent base curve, tabulated. Row k (s_k = k·step, step = length/(samples − 1)) holds
 *   U_k = X(s_k) − s_k  (along-axis shortening, ≤ 0),  Z_k = Z(s_k),  θ_k,  θ′_k
 * with X(s) = ∫₀ˢ cos θ, Z(s) = ∫₀ˢ sin θ. Between rows all four are cubic Hermite interpolants whose end
 * derivatives are (cos θ_k − 1, sin θ_k, θ′_k, and for θ itself θ′_k), so the CPU and the GLSL version evaluate the
 * same C¹ function from the same four floats per row (an RGBA32F 1D texture).
 */
import { angleCurve, evalAngle, hermite, type AngleCurve } from './curve';
import type { Bending, BendingFrame } from './types';

export const DEFAULT_TABLE_SAMPLES = 1024;
export const TABLE_COLUMNS = 4;

export interface BendingTable {
  frame: BendingFrame;
  bending: Bending;
  samples: number;
  step: number;
  /** samples × TABLE_COLUMNS, row-major (U, Z, θ, θ′). */
  rows: Float64Array;
  /** True when the bending leaves every point where it is. */
  identity: boolean;
}

// Gauss–Legendre, 5 points on [−1, 1]: exact for polynomials of degree 9.
const GL_X = [0, -0.5384693101056831, 0.5384693101056831, -0.906179845938664, 0.906179845938664];
const GL_W = [0.5688888888888889, 0.47862867049936647, 0.47862867049936647, 0.23692688505618908, 0.23692688505618908];

/** True when the bending changes nothing: no angle, both factors 1, no horizon. */
export function isFlatBending(b: Bending): boolean {
  return b.curve.every((p) => p.angle === 0) && b.exaggeration.foreground === 1 && b.exaggeration.background === 1 && b.horizon.radius === null;
}

export function compileBending(frame: BendingFrame, b: Bending, samples = DEFAULT_TABLE_SAMPLES): BendingTable {
  if (!Number.isInteger(samples) || samples < 2) throw new Error(`A bending table needs at least 2 samples, not ${samples}.`);
  const curve = angleCurve(b.curve);
  const step = frame.length / (samples - 1);
  const rows = new Float64Array(samples * TABLE_COLUMNS);
  const th: [number, number] = [0, 0];
  let U = 0, Z = 0;
  for (let k = 0; k < samples; k++) {
    const s = k * step;
    if (k > 0) {
      const [du, dz] = integrate(curve, (k - 1) * step, s);
      U += du; Z += dz;
    }
    evalAngle(curve, s, th);
    const r = k * TABLE_COLUMNS;
    rows[r] = U; rows[r + 1] = Z; rows[r + 2] = th[0]; rows[r + 3] = th[1];
  }
  return { frame, bending: b, samples, step, rows, identity: isFlatBending(b) };
}

/** The table for the GPU as float32 rows (U, Z, θ, θ′); see docs/bending.md for the sampling. */
export function bendingTable(frame: BendingFrame, b: Bending, samples = DEFAULT_TABLE_SAMPLES): Float32Array {
  return Float32Array.from(compileBending(frame, b, samples).rows);
}

/** ∫ (cos θ − 1, sin θ) over [a, b], split at the curve's control points so each piece is one smooth cubic. */
function integrate(c: AngleCurve, a: number, b: number): [number, number] {
  let du = 0, dz = 0, lo = a;
  const th: [number, number] = [0, 0];
  const cuts: number[] = [];
  for (let i = 0; i < c.d.length; i++) if (c.d[i] > a && c.d[i] < b) cuts.push(c.d[i]);
  cuts.push(b);
  for (const hi of cuts) {
    const m = (lo + hi) / 2, r = (hi - lo) / 2;
    for (let j = 0; j < 5; j++) {
      const t = evalAngle(c, m + r * GL_X[j], th)[0];
      const sh = Math.sin(t / 2);
      du += GL_W[j] * r * (-2 * sh * sh); // cos θ − 1 without cancellation
      dz += GL_W[j] * r * Math.sin(t);
    }
    lo = hi;
  }
  return [du, dz];
}

/** The base curve at s: U = X − s, Z, θ, and the derivatives U′, Z′, θ′ (per metre). */
export interface BaseSample { U: number; Z: number; theta: number; dU: number; dZ: number; dTheta: number }

export function sampleBase(tb: BendingTable, s: number, out: BaseSample): BaseSample {
  const n = tb.samples, R = tb.rows, C = TABLE_COLUMNS;
  if (s <= 0 || s >= tb.frame.length) {
    // Beyond the extent the base goes on straight at the end angle.
    const r = s <= 0 ? 0 : (n - 1) * C;
    const ds = s <= 0 ? s : s - tb.frame.length;
    const t = R[r + 2], sh = Math.sin(t / 2);
    out.theta = t; out.dTheta = 0;
    out.dU = -2 * sh * sh; out.dZ = Math.sin(t);
    out.U = R[r] + out.dU * ds; out.Z = R[r + 1] + out.dZ * ds;
    return out;
  }
  const x = s / tb.step;
  const k = Math.min(Math.floor(x), n - 2), u = x - k, h = tb.step;
  const r0 = k * C, r1 = r0 + C;
  const t0 = R[r0 + 2], t1 = R[r1 + 2];
  const a0 = Math.sin(t0 / 2), a1 = Math.sin(t1 / 2);
  const v: [number, number] = [0, 0];
  hermite(R[r0], -2 * a0 * a0 * h, R[r1], -2 * a1 * a1 * h, u, v); out.U = v[0]; out.dU = v[1] / h;
  hermite(R[r0 + 1], Math.sin(t0) * h, R[r1 + 1], Math.sin(t1) * h, u, v); out.Z = v[0]; out.dZ = v[1] / h;
  hermite(t0, R[r0 + 3] * h, t1, R[r1 + 3] * h, u, v); out.theta = v[0]; out.dTheta = v[1] / h;
  return out;
}
