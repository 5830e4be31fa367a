/**
 * The forward map flat → bent, applied after the local deformation. With s, t, h the along, across and height
 * coordinates of the (locally deformed) point (see BendingFrame):
 *   H = h·e(s) − c(s)·t²/(2R),   e(s) = e_fg + (e_bg − e_fg)·clamp(s/L),   c(s) = clamp(s/L)  (0 without horizon)
 *   along′ = s + U(s) − sin θ(s)·H,   up′ = Z(s) + cos θ(s)·H,   across unchanged,
 * i.e. the point stands at height H on the normal N = (−sin θ, cos θ) of the bent base B(s) = (X(s), Z(s)).
 * Written as a displacement from the input so that the identity is exact and float32 keeps centimetres.
 */
import type { Vec3 } from '../handle';
import type { Displacement, GridPoints } from '../deformation/reference';
import { bendingFrame } from './frame';
import { compileBending, sampleBase, type BaseSample, type BendingTable } from './table';
import type { Bending, BendingFrame } from './types';

const cache = new WeakMap<BendingFrame, BendingTable>();

/** The compiled table for (frame, b): b itself if it is a table, else a cached compile (treat Bending as immutable). */
export function resolveTable(frame: BendingFrame, b: Bending | BendingTable): BendingTable {
  if ('rows' in b) return b;
  const hit = cache.get(frame);
  if (hit !== undefined && hit.bending === b) return hit;
  const tb = compileBending(frame, b);
  cache.set(frame, tb);
  return tb;
}

/** Local coordinates of a model-space point: s along, t across (from the centre line), h above the base. */
export function localCoordinates(f: BendingFrame, v: Vec3): [number, number, number] {
  return [v[0] * f.axis[0] + v[1] * f.axis[1] - f.sMin,
    v[0] * f.across[0] + v[1] * f.across[1] - (f.tMin + f.tMax) / 2,
    v[2] - f.base];
}

/** e(s), c(s) and their slopes; slopes are 0 outside [0, L] where both are clamped. */
export function profiles(tb: BendingTable, s: number): { e: number; de: number; c: number; dc: number } {
  const L = tb.frame.length, { foreground: ef, background: eb } = tb.bending.exaggeration;
  const inside = s > 0 && s < L;
  const u = s <= 0 ? 0 : s >= L ? 1 : s / L;
  const horizon = tb.bending.horizon.radius !== null;
  return { e: ef + (eb - ef) * u, de: inside ? (eb - ef) / L : 0, c: horizon ? u : 0, dc: horizon && inside ? 1 / L : 0 };
}

const scratch = (): BaseSample => ({ U: 0, Z: 0, theta: 0, dU: 0, dZ: 0, dTheta: 0 });

/** Bent position of a flat (locally deformed) model-space point. */
export function bendPoint(frame: BendingFrame, b: Bending | BendingTable, v: Vec3): Vec3 {
  const tb = resolveTable(frame, b);
  if (tb.identity) return [v[0], v[1], v[2]];
  const [s, t, h] = localCoordinates(frame, v);
  const base = sampleBase(tb, s, scratch());
  const p = profiles(tb, s);
  const R = tb.bending.horizon.radius;
  const H = h * p.e - (R === null ? 0 : (p.c * t * t) / (2 * R));
  const sin = Math.sin(base.theta), cos = Math.cos(base.theta);
  const dAlong = base.U - sin * H;
  const dUp = base.Z + cos * H - h;
  return [v[0] + frame.axis[0] * dAlong, v[1] + frame.axis[1] * dAlong, v[2] + dUp];
}

/**
 * Jacobian ∂bent/∂flat (row-major 3×3, rows = bent x, y, z; columns = flat x, y, z) at a flat point. Maps flat
 * tangents to bent ones; its inverse maps bent motions back (unbendDirection), its inverse transpose maps normals.
 */
export function bendJacobian(frame: BendingFrame, b: Bending | BendingTable, v: Vec3): number[] {
  const tb = resolveTable(frame, b);
  if (tb.identity) return [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const [s, t, h] = localCoordinates(frame, v);
  const B = sampleBase(tb, s, scratch());
  const p = profiles(tb, s);
  const R = tb.bending.horizon.radius;
  const k = R === null ? 0 : 1 / (2 * R);
  const H = h * p.e - p.c * t * t * k;
  const Hs = h * p.de - p.dc * t * t * k, Ht = -2 * p.c * t * k, Hz = p.e;
  const sin = Math.sin(B.theta), cos = Math.cos(B.theta);
  // along′(s, t, h) and up′(s, t, h); across′ = t.
  const As = 1 + B.dU - cos * B.dTheta * H - sin * Hs, At = -sin * Ht, Az = -sin * Hz;
  const Us = B.dZ - sin * B.dTheta * H + cos * Hs, Ut = cos * Ht, Uz = cos * Hz;
  const [ax, ay] = frame.axis, [cx, cy] = frame.across;
  // ∇along in flat model coordinates, likewise ∇up; ∇t = (cx, cy, 0).
  const gA = [As * ax + At * cx, As * ay + At * cy, Az];
  const gU = [Us * ax + Ut * cx, Us * ay + Ut * cy, Uz];
  return [
    ax * gA[0] + cx * cx, ax * gA[1] + cx * cy, ax * gA[2],
    ay * gA[0] + cy * cx, ay * gA[1] + cy * cy, ay * gA[2],
    gU[0], gU[1], gU[2],
  ];
}

/**
 * The TOTAL displacement bent(v + d) − v of every grid point, so exporters that add a displacement to the flat model
 * positions need no change. `d` is the local deformation (null: none). Pass `table` compiled from the finest level's
 * frame when bending a pyramid level or a part of the grid; otherwise the frame is taken from this grid.
 */
export function applyBending(grid: GridPoints, d: Displacement | null, b: Bending, table?: BendingTable): Displacement {
  const tb = table ?? compileBending(bendingFrame(grid, b), b);
  const n = grid.width * grid.height;
  const out: Displacement = { width: grid.width, height: grid.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
  applyBendingRowsInto(grid, d, tb, out, 0, grid.height);
  return out;
}

/**
 * Rows [row0, row1) of applyBending into `out` (same layout as the grid), for workers and progress reporting.
 * `out` may be `d` itself: each point is read before it is written.
 */
export function applyBendingRowsInto(grid: GridPoints, d: Displacement | null, tb: BendingTable, out: Displacement,
  row0: number, row1: number): void {
  const a = grid.transform, f = tb.frame;
  const [ax, ay] = f.axis;
  const B = scratch();
  const R = tb.bending.horizon.radius;
  const k = R === null ? 0 : 1 / (2 * R);
  const tMid = (f.tMin + f.tMax) / 2;
  const L = f.length, { foreground: ef, background: eb } = tb.bending.exaggeration;
  for (let row = row0; row < row1; row++) {
    for (let col = 0, i = row * grid.width; col < grid.width; col++, i++) {
      const z = grid.elevations[i];
      const dx = d === null ? 0 : d.dx[i], dy = d === null ? 0 : d.dy[i], dz = d === null ? 0 : d.dz[i];
      if (z !== z || dx !== dx || dy !== dy || dz !== dz) { out.dx[i] = NaN; out.dy[i] = NaN; out.dz[i] = NaN; continue; }
      if (tb.identity) { out.dx[i] = dx; out.dy[i] = dy; out.dz[i] = dz; continue; }
      const x = a[0] + col * a[1] + row * a[2] + dx, y = a[3] + col * a[4] + row * a[5] + dy;
      const s = x * ax + y * ay - f.sMin, t = x * f.across[0] + y * f.across[1] - tMid, h = z + dz - f.base;
      sampleBase(tb, s, B);
      const u = s <= 0 ? 0 : s >= L ? 1 : s / L;
      const H = h * (ef + (eb - ef) * u) - u * t * t * k;
      const dAlong = B.U - Math.sin(B.theta) * H;
      out.dx[i] = dx + ax * dAlong;
      out.dy[i] = dy + ay * dAlong;
      out.dz[i] = dz + B.Z + Math.cos(B.theta) * H - h;
    }
  }
}
