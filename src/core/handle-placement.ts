/**
 * Where handles are on the deformed terrain, and where a new one must go so that adding it leaves the clicked point
 * where it is. Everything goes through the core's displacementAt (the full deformation the GPU draws, whatever it
 * composes: IDW or MLS, radial fields, an influence radius, fold prevention), never through formulas of its own.
 *
 * - A handle's glyph belongs at the deformed position of its p: p + d(p) with every handle. That is q for a point
 *   handle alone, but not in general: inside a radial handle's disc the radial field adds its push on top of q − p,
 *   and a vertical handle's p moves sideways with the other handles' horizontal displacement.
 * - A click on the deformed surface at X adds a handle whose p is X's pre-image (p + d(p) = X without the new
 *   handle) and whose q makes p + d′(p) = X with it: the terrain at the clicked point stays at X. Around it the
 *   terrain can still change, since the new handle takes part in the weighting (docs/app.md).
 */
import type { ControlPoint, HandleKind, Vec3 } from './handle';
import { displacementAt } from './deformation/reference';
import type { DeformationParams } from './deformation/params';

/** The deformed position v + d(v) of the undeformed point v, model space. */
export function deformedPoint(v: Vec3, cps: readonly ControlPoint[], params: DeformationParams): Vec3 {
  const d = displacementAt(v, cps, params);
  return [v[0] + d[0], v[1] + d[1], v[2] + d[2]];
}

/** Where each control point's p is on the deformed terrain (p + d(p), all control points): where its glyph goes. */
export function deformedControlPoints(cps: readonly ControlPoint[], params: DeformationParams): Vec3[] {
  return cps.map((c) => deformedPoint(c.p, cps, params));
}

/** How far (m) a solution may be from its target and still count as exact; model-space coordinates are ≤ ~100 km. */
const TOLERANCE = 1e-7;
const MAX_ITERATIONS = 30;

function residual(v: Vec3, x: Vec3, cps: readonly ControlPoint[], params: DeformationParams): Vec3 {
  const w = deformedPoint(v, cps, params);
  return [w[0] - x[0], w[1] - x[1], w[2] - x[2]];
}

const norm = (r: Vec3) => Math.hypot(r[0], r[1], r[2]);

/** Solves the 3×3 system J s = r (Cramer); null when J is (nearly) singular. */
function solve3(J: number[][], r: Vec3): Vec3 | null {
  const det = (m: number[][]) =>
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  const D = det(J);
  if (!(Math.abs(D) > 1e-12)) return null;
  const out: Vec3 = [0, 0, 0];
  for (let k = 0; k < 3; k++) {
    const M = J.map((row, i) => row.map((v, j) => (j === k ? r[i] : v)));
    out[k] = det(M) / D;
  }
  return out;
}

/**
 * The undeformed point p whose deformed image p + d(p) is x (model space), by Newton's method with a
 * finite-difference Jacobian and a backtracking line search, from `start` (e.g. the pick's pre-image on the
 * terrain mesh; x itself when there is none). Where the Jacobian is singular it falls back to the fixed-point step
 * p ← x − d(p). Returns the best point found (the exact one wherever the deformation is locally invertible, i.e.
 * not folded there).
 */
export function preimageOf(x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x): Vec3 {
  if (cps.length === 0) return [x[0], x[1], x[2]];
  let p: Vec3 = [start[0], start[1], start[2]];
  let r = residual(p, x, cps, params);
  let e = norm(r);
  for (let it = 0; it < MAX_ITERATIONS && e > TOLERANCE; it++) {
    // Forward differences with a step well above float64 noise at tens of km, well below the terrain's features.
    const h = 1e-3;
    const J: number[][] = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (let k = 0; k < 3; k++) {
      const ph: Vec3 = [p[0], p[1], p[2]];
      ph[k] += h;
      const rh = residual(ph, x, cps, params);
      for (let i = 0; i < 3; i++) J[i][k] = (rh[i] - r[i]) / h;
    }
    const s = solve3(J, r) ?? r; // singular (a fold): the fixed-point step p ← x − d(p)
    let lambda = 1, improved = false;
    for (let back = 0; back < 12; back++, lambda /= 2) {
      const cand: Vec3 = [p[0] - lambda * s[0], p[1] - lambda * s[1], p[2] - lambda * s[2]];
      const rc = residual(cand, x, cps, params);
      const ec = norm(rc);
      if (ec < e) { p = cand; r = rc; e = ec; improved = true; break; }
    }
    if (!improved) break;
  }
  return p;
}

export interface NewHandle {
  kind: HandleKind;
  /** Radial handles: radius (m) and strength; ignored for the other kinds. */
  radius?: number;
  strength?: number;
}

/**
 * The control point of a new handle at the deformed surface point x, added after `cps`: p = x's pre-image without
 * it (preimageOf, from `start`), q such that p's deformed image with it is x again. A vertical handle's q keeps
 * p's x, y (it moves only in z; vertical handles take no part in the horizontal displacement, so p's horizontal
 * image is x's already). q is found by the iteration q ← q + (x − image of p), which reaches it in one step when
 * the displacement at a handle is q − p plus fields that do not depend on q (the radial push), and converges
 * wherever p's image follows q one-to-one.
 */
export function placeControlPoint(
  h: NewHandle, x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x,
): ControlPoint {
  const p = preimageOf(x, cps, params, start);
  const vertical = h.kind === 'vertical';
  const radial = h.kind === 'radial';
  const cp: ControlPoint = {
    kind: h.kind, p, q: vertical ? [p[0], p[1], x[2]] : [x[0], x[1], x[2]],
    radius: radial ? (h.radius ?? 0) : 0, strength: radial ? (h.strength ?? 0) : 0,
  };
  const all = [...cps, cp];
  let best: Vec3 = [...cp.q], bestE = Infinity;
  for (let it = 0; it < MAX_ITERATIONS; it++) {
    const r = residual(p, x, all, params);
    const e = vertical ? Math.abs(r[2]) : norm(r);
    if (e < bestE) { bestE = e; best = [...cp.q]; }
    if (e <= TOLERANCE) break;
    if (vertical) cp.q = [p[0], p[1], cp.q[2] - r[2]];
    else cp.q = [cp.q[0] - r[0], cp.q[1] - r[1], cp.q[2] - r[2]];
  }
  cp.q = best;
  return cp;
}
