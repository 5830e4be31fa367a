/**
 * Fold-free deformation (params.preventFolds; docs/deformation.md §7). The horizontal map is composed from K small
 * steps along the handles' paths: step k moves every non-vertical handle from where its path is at k/K to where it is
 * at (k+1)/K (the straight path p + sδ, or where two would meet, a detour round the other: detours), and the terrain by
 * the ordinary IDW/MLS field of those increments, evaluated where the terrain is after the steps
 * before. Each step is close to the identity (its displacement gradient is held below FOLD_FREE_STEP_GRADIENT), so
 * none folds a cell, and a composition of maps that keep every cell's orientation keeps it too; the handles still
 * arrive exactly, because each step interpolates its own increments. The radial fields follow, each applied alone
 * (each is fold-free for |k| ≤ 0.9), and the vertical component is the ordinary one.
 */
import type { ControlPoint, Vec3 } from '../handle';
import type { DeformationParams } from './params';
import { horizontalDisplacement, implicitCounterweight, radialField, rotationShare, verticalDisplacement, weight } from './reference';
import { COINCIDENCE_EPS2 } from './constants';

/** Most steps one evaluation takes (the estimate is clamped to it, and the grid check doubles K up to it). */
export const FOLD_FREE_MAX_STEPS = 64;
/** The largest displacement gradient (m/m) one step may have. A right-angled mesh triangle keeps its orientation
 *  under any map whose gradient is below √2 − 1 ≈ 0.41 (det(I + G) ≥ 1 − 2|G| − |G|² > 0); 0.3 leaves a margin for
 *  the estimate below. */
export const FOLD_FREE_STEP_GRADIENT = 0.3;

const horizontal = (cps: readonly ControlPoint[]) => cps.filter((c) => c.kind !== 'vertical');

/** The closest two handles come, horizontally, while both move along their straight paths (s ∈ [0, 1]), and when. */
function closestApproach(a: ControlPoint, b: ControlPoint): { d: number; s: number; rx: number; ry: number } {
  const rx = a.p[0] - b.p[0], ry = a.p[1] - b.p[1];
  const Dx = (a.q[0] - a.p[0]) - (b.q[0] - b.p[0]), Dy = (a.q[1] - a.p[1]) - (b.q[1] - b.p[1]);
  const D2 = Dx * Dx + Dy * Dy;
  const s = D2 > 0 ? Math.min(1, Math.max(0, -(rx * Dx + ry * Dy) / D2)) : 0;
  return { d: Math.hypot(rx + s * Dx, ry + s * Dy), s, rx: rx + s * Dx, ry: ry + s * Dy };
}

/** Where two straight paths come closer than this share of the handles' relative drag, they bow apart (detours)… */
export const DETOUR_TRIGGER = 0.1;
/** …by up to this share of it, the whole where the straight paths meet. */
export const DETOUR_CLEARANCE = 0.5;

/**
 * The detour of each non-vertical handle, x and y in the order of `hs`: a handle's path is
 * p + s·δ + sin(πs)·n (s ∈ [0, 1]; it starts at p and ends at q whatever n is). Where two straight paths pass closer
 * than DETOUR_TRIGGER·|D| at the same moment (D: the difference of their drags) — at worst they meet, as in an exact
 * swap, where the terrain between them cannot follow both — the two bow apart sideways, in opposite directions, so
 * that at their closest moment they are d + (1 − d/(DETOUR_TRIGGER·|D|))·DETOUR_CLEARANCE·|D| apart. Elsewhere
 * n = 0: the straight path.
 */
export function detours(hs: readonly ControlPoint[]): Float64Array {
  const n = new Float64Array(2 * hs.length);
  for (let i = 0; i < hs.length; i++) {
    for (let j = i + 1; j < hs.length; j++) {
      const a = hs[i], b = hs[j];
      const Dx = (a.q[0] - a.p[0]) - (b.q[0] - b.p[0]), Dy = (a.q[1] - a.p[1]) - (b.q[1] - b.p[1]), D = Math.hypot(Dx, Dy);
      if (D === 0) continue;
      const c = closestApproach(a, b), share = 1 - c.d / (DETOUR_TRIGGER * D);
      if (share <= 0) continue;
      // Apart along their separation then, or, where they meet, across the relative drag; the more, the closer they
      // come (so that the paths change continuously with the handles, up to the meeting itself).
      const ex = c.d > 1e-9 * D ? c.rx / c.d : -Dy / D, ey = c.d > 1e-9 * D ? c.ry / c.d : Dx / D;
      const h = (share * DETOUR_CLEARANCE * D) / (2 * Math.max(Math.sin(Math.PI * c.s), 0.1));
      n[2 * i] += h * ex; n[2 * i + 1] += h * ey;
      n[2 * j] -= h * ex; n[2 * j + 1] -= h * ey;
    }
  }
  return n;
}

/** Where handle i of `hs` is at s along its path (detours `n`), horizontally. */
function along(c: ControlPoint, n: Float64Array, i: number, s: number): [number, number] {
  const b = Math.sin(Math.PI * s);
  return [c.p[0] + s * (c.q[0] - c.p[0]) + b * n[2 * i], c.p[1] + s * (c.q[1] - c.p[1]) + b * n[2 * i + 1]];
}

/** Samples of s along the paths for the closest approach and the fastest relative speed of two detoured paths. */
const PATH_SAMPLES = 64;

/**
 * The closest two handles come along their paths (with their detours) and the fastest their relative position
 * changes (per unit of s), sampled; for straight paths, exactly the closest approach and |D|.
 */
function approach(a: ControlPoint, b: ControlPoint, n: Float64Array, i: number, j: number): { d: number; speed: number } {
  if (n[2 * i] === 0 && n[2 * i + 1] === 0 && n[2 * j] === 0 && n[2 * j + 1] === 0) {
    const D = Math.hypot((a.q[0] - a.p[0]) - (b.q[0] - b.p[0]), (a.q[1] - a.p[1]) - (b.q[1] - b.p[1]));
    return { d: closestApproach(a, b).d, speed: D };
  }
  let d = Infinity, speed = 0, px = 0, py = 0;
  for (let k = 0; k <= PATH_SAMPLES; k++) {
    const s = k / PATH_SAMPLES, [ax, ay] = along(a, n, i, s), [bx, by] = along(b, n, j, s);
    const rx = ax - bx, ry = ay - by;
    d = Math.min(d, Math.hypot(rx, ry));
    if (k > 0) speed = Math.max(speed, Math.hypot(rx - px, ry - py) * PATH_SAMPLES);
    px = rx; py = ry;
  }
  return { d, speed };
}

/**
 * The step count K: the largest displacement gradient the one-step field can have, estimated from the handles alone,
 * divided by FOLD_FREE_STEP_GRADIENT. Between two handles whose drags differ by D, at closest approach d, the IDW field
 * of exponent e turns from one drag to the other with gradient e·|D|/d at the midpoint (exactly, for two handles);
 * the fixed terrain beyond an influence radius R turns a drag δ to 0 with gradient e·|δ|/R. e is t for IDW and 2α
 * for MLS. Along detoured paths (detours), d is their closest approach and |D| their fastest relative speed.
 * Handles whose paths still meet (d = 0) give FOLD_FREE_MAX_STEPS.
 */
export function foldFreeStepCount(cps: readonly ControlPoint[], params: DeformationParams): number {
  const hs = horizontal(cps), n = detours(hs);
  const e = params.method === 'mls' ? 2 * params.alpha : params.exponent;
  const R = params.influenceRadius;
  let g = 0;
  for (let i = 0; i < hs.length; i++) {
    const a = hs[i];
    if (R !== null) g = Math.max(g, Math.hypot(a.q[0] - a.p[0], a.q[1] - a.p[1]) / R);
    for (let j = i + 1; j < hs.length; j++) {
      const b = hs[j];
      const { d, speed } = approach(a, b, n, i, j);
      if (speed === 0) continue;
      g = Math.max(g, d > 0 ? speed / d : Infinity);
    }
  }
  const K = Math.ceil((e * g) / FOLD_FREE_STEP_GRADIENT);
  return Number.isFinite(K) ? Math.min(FOLD_FREE_MAX_STEPS, Math.max(1, K)) : FOLD_FREE_MAX_STEPS;
}

/** The control points of step k of K: the non-vertical handles as point handles where their paths (detours) are at
 *  s = k/K, moving to where they are at (k+1)/K, horizontally (z unchanged: the steps are horizontal only); the last
 *  step ends exactly at q. `n`: detours(the non-vertical handles), when the caller has it. */
export function foldFreeStep(cps: readonly ControlPoint[], k: number, K: number, n?: Float64Array): ControlPoint[] {
  const hs = horizontal(cps), bow = n ?? detours(hs);
  return hs.map((c, i) => {
    const [px, py] = along(c, bow, i, k / K);
    const p: Vec3 = [px, py, c.p[2]];
    const q: Vec3 = k + 1 === K ? [c.q[0], c.q[1], c.p[2]] : [...along(c, bow, i, (k + 1) / K), c.p[2]];
    return { kind: 'point', p, q, radius: 0, strength: 0 };
  });
}

/** The radial handles' fields as the composition applies them after the steps: centred where the steps took each
 *  handle (its target q). */
export function foldFreeRadials(cps: readonly ControlPoint[]): ControlPoint[] {
  return cps.filter((c) => c.kind === 'radial').map((c) => ({ ...c, p: [c.q[0], c.q[1], c.p[2]] }));
}

/**
 * The rule of the step search (step-search.ts) from foldFreeStepCount's bound on: after K steps left `folds` folded
 * cells, where the fewest so far were `bestFolds` (before this result), the next K to try, or 0 to stop. K doubles, up
 * to FOLD_FREE_MAX_STEPS, while cells still fold and doubling still removes more than 20% of them.
 */
export function nextStepCount(K: number, folds: number, bestFolds: number): number {
  const improved = folds < 0.8 * bestFolds;
  return folds === 0 || K >= FOLD_FREE_MAX_STEPS || !improved ? 0 : Math.min(FOLD_FREE_MAX_STEPS, 2 * K);
}

/** Everything the composition needs, built once per evaluation of many points. */
export interface FoldFreePlan {
  steps: ControlPoint[][];
  radials: ControlPoint[];
}

export function foldFreePlan(cps: readonly ControlPoint[], params: DeformationParams, K = foldFreeStepCount(cps, params)): FoldFreePlan {
  const steps: ControlPoint[][] = [], n = detours(horizontal(cps));
  for (let k = 0; k < K; k++) steps.push(foldFreeStep(cps, k, K, n));
  return { steps, radials: foldFreeRadials(cps) };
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

/** One step's handles packed for fastFoldFreeHorizontal: positions and increments, float64. */
interface PackedStep {
  n: number; px: Float64Array; py: Float64Array; pz: Float64Array; ux: Float64Array; uy: Float64Array;
  /** Scratch: the MLS weights of the point being evaluated. */
  m: Float64Array;
}

export interface FastFoldFreePlan { steps: PackedStep[]; radials: ControlPoint[]; e: number; w0: number; R: number | null }

/** foldFreePlan, packed for the grid evaluators. */
export function fastFoldFreePlan(plan: FoldFreePlan, params: DeformationParams): FastFoldFreePlan {
  const steps = plan.steps.map((cps): PackedStep => {
    const n = cps.length, f = () => new Float64Array(n);
    const s = { n, px: f(), py: f(), pz: f(), ux: f(), uy: f(), m: f() };
    cps.forEach((c, i) => {
      s.px[i] = c.p[0]; s.py[i] = c.p[1]; s.pz[i] = c.p[2]; s.ux[i] = c.q[0] - c.p[0]; s.uy[i] = c.q[1] - c.p[1];
    });
    return s;
  });
  const e = params.method === 'mls' ? 2 * params.alpha : params.exponent;
  return { steps, radials: plan.radials, e, w0: implicitCounterweight(e, params.influenceRadius), R: params.influenceRadius };
}

/** w(d²) of reference.ts weight(); integer exponents (the UI's steps of 0.5 include them) by multiplication, since
 *  Math.pow costs more than the rest of the loop. */
function w(d2: number, e: number, R: number | null): number {
  if (e !== (e | 0) || e > 16) return weight(d2, e, R);
  let base: number, r: number;
  if (R === null) {
    base = 1 / d2; // (1/d²)^(e/2)
    r = e & 1 ? Math.sqrt(base) : 1;
    for (let k = e >> 1; k > 0; k--) r *= base;
    return r;
  }
  const d = Math.sqrt(d2);
  if (d >= R) return 0;
  base = (R - d) / (R * d);
  r = 1;
  for (let k = e; k > 0; k--) r *= base;
  return r;
}

/**
 * foldFreeHorizontal without allocations, for grids: the same formulas as reference.ts idw / mlsRigid (the horizontal
 * part; IDW's 3D distances at the point's original elevation z), float64, written into out[0], out[1]. Tested against
 * the reference (tests/unit/fold-free.test.ts).
 */
export function fastFoldFreeHorizontal(vx: number, vy: number, z: number, plan: FastFoldFreePlan, params: DeformationParams,
  out: Float64Array): void {
  const { e, w0, R } = plan, mls = params.method === 'mls';
  let x = vx, y = vy;
  for (const s of plan.steps) {
    let dx = 0, dy = 0, hit = -1;
    if (!mls) {
      let sw = w0, sx = 0, sy = 0;
      for (let i = 0; i < s.n; i++) {
        const ex = x - s.px[i], ey = y - s.py[i], ez = z - s.pz[i];
        const d2 = ex * ex + ey * ey + ez * ez;
        if (d2 < COINCIDENCE_EPS2) { hit = i; break; }
        const m = w(d2, e, R);
        sw += m; sx += m * s.ux[i]; sy += m * s.uy[i];
      }
      if (hit < 0 && sw > 0) { dx = sx / sw; dy = sy / sw; }
    } else {
      // reference.ts mlsRigid: sums relative to the strongest handle k, leaving its own (zero) terms out.
      let k = -1, mMax = 0;
      for (let i = 0; i < s.n; i++) {
        const ex = s.px[i] - x, ey = s.py[i] - y;
        const d2 = ex * ex + ey * ey;
        if (d2 < COINCIDENCE_EPS2) { hit = i; break; }
        const m = w(d2, e, R);
        s.m[i] = m;
        if (m > mMax) { mMax = m; k = i; }
      }
      if (hit < 0 && k >= 0) {
        const pkx = s.px[k], pky = s.py[k], ukx = s.ux[k], uky = s.uy[k];
        let rest = 0, Cx = 0, Cy = 0, Sx = 0, Sy = 0, cs = 0, cxs = 0;
        for (let i = 0; i < s.n; i++) {
          const m = s.m[i];
          if (i === k || m === 0) continue;
          const cx = s.px[i] - pkx, cy = s.py[i] - pky, sx = cx + s.ux[i] - ukx, sy = cy + s.uy[i] - uky;
          rest += m; Cx += m * cx; Cy += m * cy; Sx += m * sx; Sy += m * sy;
          cs += m * (cx * sx + cy * sy); cxs += m * (cx * sy - cy * sx);
        }
        const W = mMax + rest;
        const pcx = pkx + Cx / W, pcy = pky + Cy / W; // p*; q* − p* = u_k + (S − C)/W
        const a = cs - (Cx * Sx + Cy * Sy) / W, b = cxs - (Cx * Sy - Cy * Sx) / W;
        const turn = rotationShare(rest, w0);
        const n = turn > 0 ? Math.hypot(a, b) : 0;
        const cos = n > 0 ? a / n : 1, sin = n > 0 ? b / n : 0;
        const rx = x - pcx, ry = y - pcy, blend = W / (W + w0);
        dx = (turn * ((cos - 1) * rx - sin * ry) + ukx + (Sx - Cx) / W) * blend;
        dy = (turn * (sin * rx + (cos - 1) * ry) + uky + (Sy - Cy) / W) * blend;
      }
    }
    if (hit >= 0) { dx = s.ux[hit]; dy = s.uy[hit]; }
    x += dx; y += dy;
  }
  for (const c of plan.radials) {
    const [rx, ry] = radialField([x, y, z], c);
    x += rx; y += ry;
  }
  out[0] = x - vx; out[1] = y - vy;
}
