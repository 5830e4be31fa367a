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
/** Forward-difference step (m): well above float64 noise at tens of km, well below the terrain's features. */
const H = 1e-3;

const norm = (r: readonly number[]) => Math.hypot(...r);

/** Solves J s = r for n ≤ 3 (Cramer); null when J is (nearly) singular. */
function solve(J: number[][], r: number[]): number[] | null {
  const n = r.length;
  const det = (m: number[][]): number => n === 1 ? m[0][0] : n === 2 ? m[0][0] * m[1][1] - m[0][1] * m[1][0]
    : m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  const D = det(J);
  if (!(Math.abs(D) > 1e-12)) return null;
  return r.map((_, k) => det(J.map((row, i) => row.map((v, j) => (j === k ? r[i] : v)))) / D);
}

/**
 * Newton's method for F(u) = 0 (u of 1–3 unknowns, F of as many components), with a forward-difference Jacobian and
 * a backtracking line search on |F|; where the Jacobian is singular it takes the step −F (a fixed-point step, right
 * when F(u) = u + (something slowly varying)). Returns the best u found.
 */
function newton(F: (u: number[]) => number[], u0: number[]): number[] {
  let u = u0.slice(), r = F(u), e = norm(r);
  for (let it = 0; it < MAX_ITERATIONS && e > TOLERANCE; it++) {
    const J = r.map(() => u.map(() => 0));
    for (let k = 0; k < u.length; k++) {
      const uh = u.slice();
      uh[k] += H;
      const rh = F(uh);
      for (let i = 0; i < r.length; i++) J[i][k] = (rh[i] - r[i]) / H;
    }
    const step = solve(J, r) ?? r;
    let lambda = 1, improved = false;
    for (let back = 0; back < 12; back++, lambda /= 2) {
      const cand = u.map((v, k) => v - lambda * step[k]);
      const rc = F(cand), ec = norm(rc);
      if (ec < e) { u = cand; r = rc; e = ec; improved = true; break; }
    }
    if (!improved) break;
  }
  return u;
}

function residual(v: Vec3, x: Vec3, cps: readonly ControlPoint[], params: DeformationParams): Vec3 {
  const w = deformedPoint(v, cps, params);
  return [w[0] - x[0], w[1] - x[1], w[2] - x[2]];
}

/**
 * The undeformed point p whose deformed image p + d(p) is x (model space), by Newton's method from `start` (e.g.
 * the pick's pre-image on the terrain mesh; x itself when there is none). Returns the best point found: the exact
 * one wherever the deformation is locally invertible (not folded there).
 */
export function preimageOf(x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x): Vec3 {
  if (cps.length === 0) return [x[0], x[1], x[2]];
  const p = newton((u) => residual(u as Vec3, x, cps, params), [start[0], start[1], start[2]]);
  return [p[0], p[1], p[2]];
}

export interface NewHandle {
  kind: HandleKind;
  /** Radial handles: radius (m) and strength; ignored for the other kinds. */
  radius?: number;
  strength?: number;
}

/**
 * The control point of a new handle at the deformed surface point x, added after `cps`: p = x's pre-image without
 * it (preimageOf, from `start`), q such that p's deformed image with it is x again (Newton on q, from q = x). A
 * vertical handle's q keeps p's x, y and only its height is solved for (vertical handles take no part in the
 * horizontal displacement, so p's horizontal image is x's already). With the plain deformation the displacement at
 * a handle is q − p plus the radial pushes at p, so q = x − push; with fold prevention the pushes act where the
 * steps took the point, and Newton finds that q as well.
 */
export function placeControlPoint(
  h: NewHandle, x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x,
): ControlPoint {
  const p = preimageOf(x, cps, params, start);
  const radial = h.kind === 'radial';
  const cp = (q: Vec3): ControlPoint => ({
    kind: h.kind, p, q, radius: radial ? (h.radius ?? 0) : 0, strength: radial ? (h.strength ?? 0) : 0,
  });
  if (h.kind === 'vertical') {
    const [z] = newton(([z]) => [residual(p, x, [...cps, cp([p[0], p[1], z])], params)[2]], [x[2]]);
    return cp([p[0], p[1], z]);
  }
  const q = newton((u) => residual(p, x, [...cps, cp(u as Vec3)], params), [x[0], x[1], x[2]]);
  return cp([q[0], q[1], q[2]]);
}
