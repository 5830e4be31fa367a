/** Synthetic grids and small vector helpers for the bending tests. */
import type { GridPoints } from '../../src/core/deformation/reference';
import type { Vec3 } from '../../src/core/handle';
import type { BendingFrame } from '../../src/core/bending';

/** A smooth terrain on a regular (optionally rotated) grid: 1500 m plus hills up to ±300 m. */
export function syntheticGrid(width = 61, height = 81, spacing = 250, rotation = 0): GridPoints {
  const c = Math.cos(rotation), s = Math.sin(rotation);
  const x0 = (-(width - 1) / 2) * spacing, y0 = ((height - 1) / 2) * spacing;
  const transform: GridPoints['transform'] = [x0 * c + y0 * s, spacing * c, spacing * s, -x0 * s + y0 * c, -spacing * s, -spacing * c];
  const elevations = new Float32Array(width * height);
  for (let row = 0; row < height; row++) {
    for (let col = 0; col < width; col++) {
      const x = transform[0] + col * transform[1] + row * transform[2], y = transform[3] + col * transform[4] + row * transform[5];
      elevations[row * width + col] = terrain(x, y);
    }
  }
  return { width, height, transform, elevations };
}

export function terrain(x: number, y: number): number {
  return 1500 + 300 * Math.sin(x / 700) * Math.cos(y / 900);
}

/** Model-space point at along s, across t (from the centre line), height h above the base. */
export function pointAt(f: BendingFrame, s: number, t: number, h: number): Vec3 {
  const tm = (f.tMin + f.tMax) / 2;
  return [f.axis[0] * (s + f.sMin) + f.across[0] * (t + tm), f.axis[1] * (s + f.sMin) + f.across[1] * (t + tm), f.base + h];
}

export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const norm = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
export const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const angleBetween = (a: Vec3, b: Vec3): number => Math.atan2(norm(cross(a, b)), dot(a, b));
