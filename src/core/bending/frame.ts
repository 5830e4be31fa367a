import type { GridPoints } from '../deformation/reference';
import { DEG } from './curve';
import type { Bending, BendingFrame } from './types';

/** A frame never has zero length, so that s/length stays finite on a one-row grid seen along its rows. */
export const MIN_LENGTH = 1e-6;

/** Unit fg→bg vector for an azimuth in degrees (0 = north = model +y, clockwise). */
export function axisVector(direction: number): [number, number] {
  return [Math.sin(direction * DEG), Math.cos(direction * DEG)];
}

/**
 * The axis azimuth for a viewing direction (model x, y, z), projected onto the ground: degrees in [0, 360), or null
 * when the view is (nearly) straight down and has no ground direction.
 */
export function directionFromView(view: readonly [number, number, number]): number | null {
  const len = Math.hypot(view[0], view[1], view[2]);
  if (!(len > 0) || Math.hypot(view[0], view[1]) < 1e-6 * len) return null;
  const deg = (Math.atan2(view[0], view[1]) * 180) / Math.PI;
  const d = deg < 0 ? deg + 360 : deg;
  return d >= 360 ? 0 : d;
}

/** The frame of a grid for the bending's axis. Compute it once from the finest pyramid level and reuse it. */
export function bendingFrame(grid: GridPoints, b: Pick<Bending, 'axis'>, opts: { base?: number } = {}): BendingFrame {
  const direction = b.axis.direction;
  const axis = axisVector(direction);
  const across: [number, number] = [axis[1], -axis[0]];
  const t = grid.transform;
  let sMin = Infinity, sMax = -Infinity, tMin = Infinity, tMax = -Infinity;
  for (const col of [0, grid.width - 1]) {
    for (const row of [0, grid.height - 1]) {
      const x = t[0] + col * t[1] + row * t[2], y = t[3] + col * t[4] + row * t[5];
      const s = x * axis[0] + y * axis[1], u = x * across[0] + y * across[1];
      sMin = Math.min(sMin, s); sMax = Math.max(sMax, s); tMin = Math.min(tMin, u); tMax = Math.max(tMax, u);
    }
  }
  return { direction, axis, across, sMin, sMax, tMin, tMax, length: Math.max(sMax - sMin, MIN_LENGTH), base: opts.base ?? lowestElevation(grid.elevations) };
}

/** Length of the grid's extent along an axis azimuth, for sizing presets before a Bending exists. */
export function extentLength(grid: GridPoints, direction: number): number {
  const f = bendingFrame(grid, { axis: { direction } }, { base: 0 });
  return f.length;
}

function lowestElevation(z: Float32Array): number {
  let m = Infinity;
  for (let i = 0; i < z.length; i++) if (z[i] < m) m = z[i]; // NaN compares false
  return m === Infinity ? 0 : m;
}
