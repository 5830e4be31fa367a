/**
 * Fold-free deformation (params.preventFolds; docs/deformation.md §7). The horizontal map is composed from K small
 * steps along the handles' straight paths: step k moves every non-vertical handle from p + (k/K)δ to p + ((k+1)/K)δ,
 * and the terrain by the ordinary IDW/MLS field of those increments, evaluated where the terrain is after the steps
 * before. Each step is close to the identity (its displacement gradient is held below FOLD_FREE_STEP_GRADIENT), so
 * none folds a cell, and a composition of maps that keep every cell's orientation keeps it too; the handles still
 * arrive exactly, because each step interpolates its own increments. The radial fields follow, each applied alone
 * (each is fold-free for |k| ≤ 0.9), and the vertical component is the ordinary one.
 */
import type { ControlPoint, Vec3 } from '../handle';
import type { DeformationParams } from './params';
import { horizontalDisplacement, radialField, verticalDisplacement } from './reference';

/** Most steps one evaluation takes (the estimate is clamped to it, and the grid check doubles K up to it). */
export const FOLD_FREE_MAX_STEPS = 64;
/** The largest displacement gradient (m/m) one step may have. A right-angled mesh triangle keeps its orientation
 *  under any map whose gradient is below √2 − 1 ≈ 0.41 (det(I + G) ≥ 1 − 2|G| − |G|² > 0); 0.3 leaves a margin for
 *  the estimate below. */
export const FOLD_FREE_STEP_GRADIENT = 0.3;

const horizontal = (cps: readonly ControlPoint[]) => cps.filter((c) => c.kind !== 'vertical');

/** The closest two handles come, horizontally, while both move along their straight paths (s ∈ [0, 1]). */
function closestApproach(a: ControlPoint, b: ControlPoint): number {
  const rx = a.p[0] - b.p[0], ry = a.p[1] - b.p[1];
  const Dx = (a.q[0] - a.p[0]) - (b.q[0] - b.p[0]), Dy = (a.q[1] - a.p[1]) - (b.q[1] - b.p[1]);
  const D2 = Dx * Dx + Dy * Dy;
  const s = D2 > 0 ? Math.min(1, Math.max(0, -(rx * Dx + ry * Dy) / D2)) : 0;
  return Math.hypot(rx + s * Dx, ry + s * Dy);
}

/**
 * The step count K: the largest displacement gradient the one-step field can have, estimated from the handles alone,
 * divided by FOLD_FREE_STEP_GRADIENT. Between two handles whose drags differ by D, at closest approach d, the IDW field
 * of exponent e turns from one drag to the other with gradient e·|D|/d at the midpoint (exactly, for two handles);
 * the fixed terrain beyond an influence radius R turns a drag δ to 0 with gradient e·|δ|/R. e is t for IDW and 2α
 * for MLS. Handles whose paths meet (d = 0) give FOLD_FREE_MAX_STEPS.
 */
export function foldFreeStepCount(cps: readonly ControlPoint[], params: DeformationParams): number {
  const hs = horizontal(cps);
  const e = params.method === 'mls' ? 2 * params.alpha : params.exponent;
  const R = params.influenceRadius;
  let g = 0;
  for (let i = 0; i < hs.length; i++) {
    const a = hs[i];
    if (R !== null) g = Math.max(g, Math.hypot(a.q[0] - a.p[0], a.q[1] - a.p[1]) / R);
    for (let j = i + 1; j < hs.length; j++) {
      const b = hs[j];
      const D = Math.hypot((a.q[0] - a.p[0]) - (b.q[0] - b.p[0]), (a.q[1] - a.p[1]) - (b.q[1] - b.p[1]));
      if (D === 0) continue;
      const d = closestApproach(a, b);
      g = Math.max(g, d > 0 ? D / d : Infinity);
    }
  }
  const K = Math.ceil((e * g) / FOLD_FREE_STEP_GRADIENT);
  return Number.isFinite(K) ? Math.min(FOLD_FREE_MAX_STEPS, Math.max(1, K)) : FOLD_FREE_MAX_STEPS;
}

/** The control points of step k of K: the non-vertical handles as point handles at p + (k/K)δ, moving by δ/K
 *  horizontally (z unchanged: the steps are horizontal only). */
export function foldFreeStep(cps: readonly ControlPoint[], k: number, K: number): ControlPoint[] {
  return horizontal(cps).map((c) => {
    const dx = c.q[0] - c.p[0], dy = c.q[1] - c.p[1];
    const p: Vec3 = [c.p[0] + (k / K) * dx, c.p[1] + (k / K) * dy, c.p[2]];
    const q: Vec3 = k + 1 === K ? [c.q[0], c.q[1], c.p[2]] : [c.p[0] + ((k + 1) / K) * dx, c.p[1] + ((k + 1) / K) * dy, c.p[2]];
    return { kind: 'point', p, q, radius: 0, strength: 0 };
  });
}

/** A radial handle's field, centred where the steps took it (its target q). */
function radialAtTarget(c: ControlPoint): ControlPoint {
  return { ...c, p: [c.q[0], c.q[1], c.p[2]] };
}

/** Everything the composition needs, built once per evaluation of many points. */
export interface FoldFreePlan {
  steps: ControlPoint[][];
  radials: ControlPoint[];
}

export function foldFreePlan(cps: readonly ControlPoint[], params: DeformationParams, K = foldFreeStepCount(cps, params)): FoldFreePlan {
  const steps: ControlPoint[][] = [];
  for (let k = 0; k < K; k++) steps.push(foldFreeStep(cps, k, K));
  return { steps, radials: cps.filter((c) => c.kind === 'radial').map(radialAtTarget) };
}

/** The horizontal displacement of the composition at v: the K steps, then the radial fields one after another. */
export function foldFreeHorizontal(v: Vec3, plan: FoldFreePlan, params: DeformationParams): [number, number] {
  let x = v[0], y = v[1];
  for (const step of plan.steps) {
    // The step's field at the current position; the elevation stays the original one (steps are horizontal).
    const [dx, dy] = horizontalDisplacement([x, y, v[2]], step, params);
    x += dx; y += dy;
  }
  for (const c of plan.radials) {
    const [rx, ry] = radialField([x, y, v[2]], c);
    x += rx; y += ry;
  }
  return [x - v[0], y - v[1]];
}

/** The fold-free displacement of one point (the reference: float64, built for clarity, not speed). */
export function foldFreeDisplacementAt(v: Vec3, cps: readonly ControlPoint[], params: DeformationParams, K?: number): Vec3 {
  const [dx, dy] = foldFreeHorizontal(v, foldFreePlan(cps, params, K), params);
  return [dx, dy, verticalDisplacement(v, cps, params)];
}
