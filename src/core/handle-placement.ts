/**
 * Where handles are on the deformed terrain, and where a new one must go so that adding it leaves the clicked point
 * where it is. Everything goes through the core's deformation (deformationField: the full deformation the GPU draws,
 * whatever it composes: IDW or MLS, radial fields, an influence radius, fold prevention), never through formulas of
 * its own. Where many points are evaluated with one set of handles, the field is built once (with Prevent folds that
 * is the plan of K steps and the step count, O(n²) in the handles).
 *
 * - A handle's glyph belongs at the deformed position of its p: p + d(p) with every handle. That is q for a point
 *   handle alone, but not in general: inside a radial handle's disc the radial field adds its push on top of q − p,
 *   and a vertical handle's p moves sideways with the other handles' horizontal displacement.
 * - A click on the deformed surface at X adds a handle whose p is X's pre-image (p + d(p) = X without the new
 *   handle) and whose q makes p + d′(p) = X with it: the terrain at the clicked point stays at X. Around it the
 *   terrain can still change, since the new handle takes part in the weighting (docs/app.md).
 */
import type { ControlPoint, HandleKind, Vec3 } from './handle';
import { deformationField, type DeformationField } from './deformation/field';
import type { DeformationParams } from './deformation/params';

const image = (v: Vec3, d: DeformationField): Vec3 => {
  const w = d(v);
  return [v[0] + w[0], v[1] + w[1], v[2] + w[2]];
};

/** The deformed position v + d(v) of the undeformed point v, model space (one point; for many points with the same
 *  handles build a deformationField once). */
export function deformedPoint(v: Vec3, cps: readonly ControlPoint[], params: DeformationParams): Vec3 {
  return image(v, deformationField(cps, params));
}

/** Where each control point's p is on the deformed terrain (p + d(p), all control points): where its glyph goes.
 *  `steps`: the fold-free step count to use (Displacement.steps of the grid shown), foldFreeStepCount's when absent. */
export function deformedControlPoints(cps: readonly ControlPoint[], params: DeformationParams, steps?: number): Vec3[] {
  if (cps.length === 0) return [];
  const d = deformationField(cps, params, steps);
  return cps.map((c) => image(c.p, d));
}

/** How far (m) Newton iterates towards the target; model-space coordinates are ≤ ~100 km. */
const TOLERANCE = 1e-7;
/** How far (m) a solution may miss its target and still be used: far below anything visible, far above the
 *  iteration's float64 noise. */
export const PLACEMENT_TOLERANCE = 1e-3;
const MAX_ITERATIONS = 30;
/** Forward-difference step (m): well above float64 noise at tens of km, well below the terrain's features. */
const H = 1e-3;

const norm = (r: readonly number[]) => Math.hypot(...r);
const finite = (v: readonly number[]) => v.every(Number.isFinite);

/** Solves J s = r for n ≤ 3 (Cramer); null when J is (nearly) singular. */
function solve(J: number[][], r: number[]): number[] | null {
  const n = r.length;
  const det = (m: number[][]): number => n === 1 ? m[0][0] : n === 2 ? m[0][0] * m[1][1] - m[0][1] * m[1][0]
    : m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  const D = det(J);
  if (!(Math.abs(D) > 1e-12)) return null;
  return r.map((_, k) => det(J.map((row, i) => row.map((v, j) => (j === k ? r[i] : v)))) / D);
}

/** Newton's answer: the best u found and |F(u)| there (Infinity where F is not finite, e.g. NaN input). */
interface Solution { u: number[]; miss: number }

/**
 * Newton's method for F(u) = 0 (u of 1–3 unknowns, F of as many components), with a forward-difference Jacobian and
 * a backtracking line search on |F|; where the Jacobian is singular it takes the step −F (a fixed-point step, right
 * when F(u) = u + (something slowly varying)). Returns the best u found and how far F(u) still is from 0: the caller
 * decides whether that is good enough (it need not be where the map folds or is not invertible).
 */
function newton(F: (u: number[]) => number[], u0: number[]): Solution {
  let u = u0.slice(), r = F(u), e = norm(r);
  if (!finite(u) || !Number.isFinite(e)) return { u, miss: Infinity };
  for (let it = 0; it < MAX_ITERATIONS && e > TOLERANCE; it++) {
    const J = r.map(() => u.map(() => 0));
    for (let k = 0; k < u.length; k++) {
      const uh = u.slice();
      uh[k] += H;
      const rh = F(uh);
      for (let i = 0; i < r.length; i++) J[i][k] = (rh[i] - r[i]) / H;
    }
    const s = solve(J, r);
    const step = s && finite(s) ? s : r;
    let lambda = 1, improved = false;
    for (let back = 0; back < 12; back++, lambda /= 2) {
      const cand = u.map((v, k) => v - lambda * step[k]);
      const rc = F(cand), ec = norm(rc);
      // NaN fails the comparison: a candidate whose image is not finite is never taken.
      if (ec < e) { u = cand; r = rc; e = ec; improved = true; break; }
    }
    if (!improved) break;
  }
  return { u, miss: e };
}

export interface Preimage {
  /** The best pre-image found. */
  p: Vec3;
  /** |p + d(p) − x| in metres: about 0 where the deformation is invertible near p; more where Newton did not get
   *  there (a fold, a start on another branch); Infinity for input that is not finite. */
  miss: number;
}

/**
 * The undeformed point p whose deformed image p + d(p) is x (model space), by Newton's method from `start` (e.g.
 * the pick's pre-image on the terrain mesh; x itself when there is none), with how far its image still misses x.
 */
export function preimageOf(x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x): Preimage {
  if (cps.length === 0) return { p: [x[0], x[1], x[2]], miss: finite(x) ? 0 : Infinity };
  const d = deformationField(cps, params);
  const { u, miss } = newton((u) => {
    const w = image(u as Vec3, d);
    return [w[0] - x[0], w[1] - x[1], w[2] - x[2]];
  }, [start[0], start[1], start[2]]);
  return { p: [u[0], u[1], u[2]], miss };
}

export interface NewHandle {
  kind: HandleKind;
  /** Radial handles: radius (m) and strength; ignored for the other kinds. */
  radius?: number;
  strength?: number;
}

export interface Placement {
  handle: ControlPoint;
  /** |p + d′(p) − x| in metres with the new handle: how far the clicked point moves when it is added (≈ 0 unless
   *  `fallback`). */
  miss: number;
  /** Newton found no pre-image (or q) within PLACEMENT_TOLERANCE, or the pre-image lay more than `maxShift` from the
   *  start: the handle is the start point with target x instead (p = start, q = x). */
  fallback: boolean;
}

/**
 * The control point of a new handle at the deformed surface point x, added after `cps`: p = x's pre-image without
 * it (preimageOf, from `start`), q such that p's deformed image with it is x again (Newton on q, from q = x). A
 * vertical handle's q keeps p's x, y and only its height is solved for (vertical handles take no part in the
 * horizontal displacement, so p's horizontal image is x's already). With the plain deformation the displacement at
 * a handle is q − p plus the radial pushes at p, so q = x − push; with fold prevention the pushes act where the
 * steps took the point, and Newton finds that q as well.
 *
 * Where Newton does not get there (a folded region, whose points have several pre-images, or a start on the wrong
 * side of one) or its pre-image is more than `maxShift` metres from `start` (the pick's pre-image on the mesh is
 * within a cell of the true one, so about a cell), the handle falls back to p = start, q = x: the picked point of the
 * mesh, dragged to where it was clicked. Null when x or start is not finite (no terrain there: nodata).
 */
export function placeControlPoint(
  h: NewHandle, x: Vec3, cps: readonly ControlPoint[], params: DeformationParams, start: Vec3 = x, maxShift = Infinity,
): Placement | null {
  if (!finite(x) || !finite(start)) return null;
  const radial = h.kind === 'radial';
  const cp = (p: Vec3, q: Vec3): ControlPoint => ({
    kind: h.kind, p, q: h.kind === 'vertical' ? [p[0], p[1], q[2]] : q,
    radius: radial ? (h.radius ?? 0) : 0, strength: radial ? (h.strength ?? 0) : 0,
  });
  const missWith = (c: ControlPoint) => {
    const w = deformedPoint(c.p, [...cps, c], params);
    return Math.hypot(w[0] - x[0], w[1] - x[1], w[2] - x[2]);
  };
  const fallback = (): Placement => {
    const c = cp([start[0], start[1], start[2]], [x[0], x[1], x[2]]);
    const miss = missWith(c);
    return { handle: c, miss: Number.isFinite(miss) ? miss : Infinity, fallback: true };
  };
  const pre = preimageOf(x, cps, params, start);
  const p = pre.p;
  if (!(pre.miss <= PLACEMENT_TOLERANCE) || !finite(p) || !(Math.hypot(p[0] - start[0], p[1] - start[1], p[2] - start[2]) <= maxShift)) return fallback();
  const residual = (q: Vec3) => {
    const w = deformedPoint(p, [...cps, cp(p, q)], params);
    return [w[0] - x[0], w[1] - x[1], w[2] - x[2]];
  };
  const sol = h.kind === 'vertical'
    ? newton(([z]) => [residual([p[0], p[1], z])[2]], [x[2]])
    : newton((u) => residual(u as Vec3), [x[0], x[1], x[2]]);
  const q: Vec3 = h.kind === 'vertical' ? [p[0], p[1], sol.u[0]] : [sol.u[0], sol.u[1], sol.u[2]];
  if (!(sol.miss <= PLACEMENT_TOLERANCE) || !finite(q)) return fallback();
  const c = cp(p, q);
  return { handle: c, miss: missWith(c), fallback: false };
}
