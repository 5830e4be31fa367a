/**
 * The bent base curve, tabulated. Row k (s_k = k·step, step = length/(samples − 1)) holds
 *   U_k = X(s_k) − s_k  (along-axis shortening, ≤ 0),  Z_k = Z(s_k),  θ_k,  θ′_k
 * with X(s) = ∫₀ˢ cos θ, Z(s) = ∫₀ˢ sin θ. Between rows all four are cubic Hermite interpolants whose end
 * derivatives are (cos θ_k − 1, sin θ_k, θ′_k, and for θ itself θ′_k), so the CPU and the GLSL version evaluate the
 * same C¹ function from the same four floats per row (an RGBA32F 1D texture).
 */
import { angleCurve, evalAngle, type AngleCurve } from './curve';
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
  /** Per row (U′, Z′) = (cos θ − 1, sin θ): derived from θ, kept so evaluation needs no trigonometry per row. */
  slopes: Float64Array;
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
  if (frame.direction !== b.axis.direction && !isFlatBending(b)) {
    // The frame's extent depends on the axis; a stale frame would bend about the wrong foreground edge. (The
    // identity needs no frame, so a flat bending of any direction is fine.)
    throw new Error(`The bending frame was computed for an axis of ${frame.direction}°, not ${b.axis.direction}°; recompute it with bendingFrame.`);
  }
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
  return { frame, bending: b, samples, step, rows, slopes: slopesOf(rows, samples), identity: isFlatBending(b) };
}

/** (cos θ_k − 1, sin θ_k) of each row; cos θ − 1 as −2 sin²(θ/2), free of cancellation. */
export function slopesOf(rows: ArrayLike<number>, samples: number): Float64Array {
  const out = new Float64Array(samples * 2);
  for (let k = 0; k < samples; k++) {
    const t = rows[k * TABLE_COLUMNS + 2], h = Math.sin(t / 2);
    out[2 * k] = -2 * h * h; out[2 * k + 1] = Math.sin(t);
  }
  return out;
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
  const n = tb.samples, R = tb.rows, S = tb.slopes, C = TABLE_COLUMNS;
  if (s <= 0 || s >= tb.frame.length) {
    // Beyond the extent the base goes on straight at the end angle.
    const k = s <= 0 ? 0 : n - 1;
    const ds = s <= 0 ? s : s - tb.frame.length;
    out.theta = R[k * C + 2]; out.dTheta = 0;
    out.dU = S[2 * k]; out.dZ = S[2 * k + 1];
    out.U = R[k * C] + out.dU * ds; out.Z = R[k * C + 1] + out.dZ * ds;
    return out;
  }
  const x = s / tb.step;
  const k = Math.min(Math.floor(x), n - 2), u = x - k, h = tb.step;
  const r0 = k * C, r1 = r0 + C, q0 = 2 * k, q1 = q0 + 2;
  // Hermite basis and its derivative, shared by the three interpolants.
  const u2 = u * u, u3 = u2 * u;
  const h00 = 2 * u3 - 3 * u2 + 1, h10 = (u3 - 2 * u2 + u) * h, h01 = -2 * u3 + 3 * u2, h11 = (u3 - u2) * h;
  const g00 = (6 * u2 - 6 * u) / h, g10 = 3 * u2 - 4 * u + 1, g01 = -g00, g11 = 3 * u2 - 2 * u;
  out.U = h00 * R[r0] + h10 * S[q0] + h01 * R[r1] + h11 * S[q1];
  out.dU = g00 * R[r0] + g10 * S[q0] + g01 * R[r1] + g11 * S[q1];
  out.Z = h00 * R[r0 + 1] + h10 * S[q0 + 1] + h01 * R[r1 + 1] + h11 * S[q1 + 1];
  out.dZ = g00 * R[r0 + 1] + g10 * S[q0 + 1] + g01 * R[r1 + 1] + g11 * S[q1 + 1];
  out.theta = h00 * R[r0 + 2] + h10 * R[r0 + 3] + h01 * R[r1 + 2] + h11 * R[r1 + 3];
  out.dTheta = g00 * R[r0 + 2] + g10 * R[r0 + 3] + g01 * R[r1 + 2] + g11 * R[r1 + 3];
  return out;
}
