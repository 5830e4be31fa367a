/**
 * The reference definition of the deformation, written for clarity in float64. Every other implementation (the fast
 * WASM/JS path for export, the GLSL pass in shaders/) is tested against this one. docs/deformation.md states the
 * same formulas with the paper's equation numbers.
 */
import type { ControlPoint, Vec3 } from '../handle';
import { COINCIDENCE_EPS2 } from './constants';
import type { DeformationParams } from './params';
import type { GridTransform } from '../model-space';
import { foldFreeDisplacementAt } from './fold-free';

/** Inverse-distance weight for squared distance d2, exponent e (weight ∝ 1/dᵉ), optional influence radius R:
 *  global: 1/dᵉ;  localised (Franke & Nielson): ((R − d)₊ / (R·d))ᵉ. */
export function weight(d2: number, e: number, R: number | null): number {
  if (R === null) return Math.pow(d2, -e / 2);
  const d = Math.sqrt(d2);
  if (d >= R) return 0;
  return Math.pow((R - d) / (R * d), e);
}

/** With an influence radius, the fixed terrain beyond reach acts as one implicit counterweight of weight R^−e. */
export function implicitCounterweight(e: number, R: number | null): number {
  return R === null ? 0 : Math.pow(R, -e);
}

/** IDW (paper eq. 1) of the displacement (q − p) over the given control points, with 3D distances. */
function idw(v: Vec3, cps: readonly ControlPoint[], p: DeformationParams): Vec3 {
  const R = p.influenceRadius;
  let sw = implicitCounterweight(p.exponent, R), sx = 0, sy = 0, sz = 0;
  for (const c of cps) {
    const ex = v[0] - c.p[0], ey = v[1] - c.p[1], ez = v[2] - c.p[2];
    const d2 = ex * ex + ey * ey + ez * ez;
    if (d2 < COINCIDENCE_EPS2) return [c.q[0] - c.p[0], c.q[1] - c.p[1], c.q[2] - c.p[2]];
    const w = weight(d2, p.exponent, R);
    sw += w;
    sx += w * (c.q[0] - c.p[0]);
    sy += w * (c.q[1] - c.p[1]);
    sz += w * (c.q[2] - c.p[2]);
  }
  return sw > 0 ? [sx / sw, sy / sw, sz / sw] : [0, 0, 0];
}

/** Rigid MLS (Schaefer et al. 2006; paper eqs. 2–6) in the plane: the horizontal displacement of v.
 *  f(v) = R(θ)(v − p*) + q*, where θ is the weighted Procrustes angle between the centred p̂ᵢ and q̂ᵢ.
 *  With an influence radius the rotation fades in with the weights (docs/deformation.md, "Rigid MLS with an influence
 *  radius"), so the field stays continuous where a handle leaves reach. */
function mlsRigid(v: Vec3, cps: readonly ControlPoint[], p: DeformationParams): [number, number] {
  const R = p.influenceRadius;
  const e = 2 * p.alpha;
  // The strongest handle k first: the sums are taken relative to it (c = p − p_k, s = q − q_k) and leave its own
  // terms out, which are 0 there. Otherwise, at high α, k's weight is so much larger than the others' (1e11 at
  // α = 10) that the rounding of its own terms in a, b swamps the other handles' real terms.
  let k = -1, mMax = 0;
  const m: number[] = [];
  for (let i = 0; i < cps.length; i++) {
    const c = cps[i];
    const ex = c.p[0] - v[0], ey = c.p[1] - v[1];
    const d2 = ex * ex + ey * ey;
    if (d2 < COINCIDENCE_EPS2) return [c.q[0] - c.p[0], c.q[1] - c.p[1]];
    m.push(weight(d2, e, R)); // eq. 3
    if (m[i] > mMax) { mMax = m[i]; k = i; }
  }
  if (k < 0) return [0, 0];
  const pk = cps[k].p, qk = cps[k].q;
  // rest = W − m_k, summed without the cancellation of W − m_max; C, S: Σ m c, Σ m s over the others.
  let rest = 0, Cx = 0, Cy = 0, Sx = 0, Sy = 0, cs = 0, cxs = 0;
  for (let i = 0; i < cps.length; i++) {
    if (i === k || m[i] === 0) continue;
    const cx = cps[i].p[0] - pk[0], cy = cps[i].p[1] - pk[1], sx = cps[i].q[0] - qk[0], sy = cps[i].q[1] - qk[1];
    rest += m[i]; Cx += m[i] * cx; Cy += m[i] * cy; Sx += m[i] * sx; Sy += m[i] * sy;
    cs += m[i] * (cx * sx + cy * sy); cxs += m[i] * (cx * sy - cy * sx);
  }
  const W = mMax + rest;
  // eq. 4: p* = p_k + C/W, q* = q_k + S/W; a = Σ m p̂·q̂ = Σ m c·s − C·S/W, b = Σ m p̂×q̂ = Σ m c×s − C×S/W.
  const px = pk[0] + Cx / W, py = pk[1] + Cy / W, qx = qk[0] + Sx / W, qy = qk[1] + Sy / W;
  const a = cs - (Cx * Sx + Cy * Sy) / W, b = cxs - (Cx * Sy - Cy * Sx) / W;
  const w0 = implicitCounterweight(e, R);
  const turn = rotationShare(rest, w0);
  const n = turn > 0 ? Math.hypot(a, b) : 0;
  const cos = n > 0 ? a / n : 1, sin = n > 0 ? b / n : 0;
  // f(v) − v = (R(θ) − I)(v − p*) + (q* − p*): the rotational part scaled by its share, then both blended with the
  // implicit counterweight.
  const rx = v[0] - px, ry = v[1] - py;
  const fx = turn * ((cos - 1) * rx - sin * ry) + (qx - px), fy = turn * (sin * rx + (cos - 1) * ry) + (qy - py);
  const blend = W / (W + w0);
  return [fx * blend, fy * blend];
}

/** The share σ ∈ [0, 1] of the MLS rotation: σ = (W − m_max) / (W − m_max + w₀). A rotation needs a second handle;
 *  the weight beyond the strongest handle's, W − m_max (passed as `rest`, summed over the other handles), competes
 *  with the implicit counterweight w₀ as W does in the translation's blend. Without a radius (w₀ = 0) it is 1 with two or more handles in reach and 0 with one (where
 *  p̂ = q̂ = 0 and rounding would leave an arbitrary angle); with a radius it goes to 0 continuously as the
 *  second-strongest handle leaves reach, instead of the pair's full angle switching off at once. */
export function rotationShare(rest: number, w0: number): number {
  return rest > 0 ? rest / (rest + w0) : 0;
}

/** Radial attract/repel field of one radial handle: (v − c)·k·(1 − u²)² for u = |v − c|/radius < 1, else 0. */
export function radialField(v: Vec3, c: ControlPoint): [number, number] {
  if (c.radius <= 0 || c.strength === 0) return [0, 0];
  const ex = v[0] - c.p[0], ey = v[1] - c.p[1];
  const u2 = (ex * ex + ey * ey) / (c.radius * c.radius);
  if (u2 >= 1) return [0, 0];
  const f = c.strength * (1 - u2) * (1 - u2);
  return [ex * f, ey * f];
}

/** The horizontal IDW (3D distances) or rigid-MLS displacement of v over non-vertical control points, without the
 *  radial fields. */
export function horizontalDisplacement(v: Vec3, horizontal: readonly ControlPoint[], params: DeformationParams): [number, number] {
  if (horizontal.length === 0) return [0, 0];
  if (params.method === 'mls') return mlsRigid(v, horizontal, params);
  const d = idw(v, horizontal, params);
  return [d[0], d[1]];
}

/** The vertical displacement dz of v: IDW over all control points, 3D distances. */
export function verticalDisplacement(v: Vec3, cps: readonly ControlPoint[], params: DeformationParams): number {
  return idw(v, cps, params)[2];
}

/** Displacement (dx, dy, dz) in metres of model space of the grid point v (model x, y, elevation). With
 *  params.preventFolds, the fold-free composition of fold-free.ts (`steps` steps; foldFreeStepCount's when absent). */
export function displacementAt(v: Vec3, cps: readonly ControlPoint[], params: DeformationParams, steps?: number): Vec3 {
  if (cps.length === 0) return [0, 0, 0];
  if (params.preventFolds) return foldFreeDisplacementAt(v, cps, params, steps);
  // Vertical handles are no horizontal counterweights: they take no part in the horizontal displacement.
  let [dx, dy] = horizontalDisplacement(v, cps.filter((c) => c.kind !== 'vertical'), params);
  const dz = verticalDisplacement(v, cps, params);
  for (const c of cps) {
    if (c.kind !== 'radial') continue;
    const [rx, ry] = radialField(v, c);
    dx += rx; dy += ry;
  }
  return [dx, dy, dz];
}

export interface GridPoints {
  width: number;
  height: number;
  /** Grid (col, row) → model (x, y) of the vertex. */
  transform: GridTransform;
  /** Elevation of each vertex, row-major; NaN for nodata. */
  elevations: Float32Array;
}

export interface Displacement {
  width: number;
  height: number;
  dx: Float32Array;
  dy: Float32Array;
  dz: Float32Array;
  /** With params.preventFolds: the step count K the grid was evaluated with (docs/deformation.md §7). */
  steps?: number;
  /** With params.preventFolds: whether the fold repair changed the K steps' result (where it folds; fold-repair.ts). */
  repaired?: boolean;
}

/** The reference displacement of every grid point. Slow; for tests and small grids. */
export function deformGridReference(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, steps?: number): Displacement {
  const n = g.width * g.height;
  const out: Displacement = { width: g.width, height: g.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
  const a = g.transform;
  for (let row = 0; row < g.height; row++) {
    for (let col = 0; col < g.width; col++) {
      const i = row * g.width + col;
      const z = g.elevations[i];
      if (z !== z) { out.dx[i] = NaN; out.dy[i] = NaN; out.dz[i] = NaN; continue; }
      const d = displacementAt([a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], z], cps, params, steps);
      out.dx[i] = d[0]; out.dy[i] = d[1]; out.dz[i] = d[2];
    }
  }
  return out;
}
