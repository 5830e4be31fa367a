/** Grids and handle sets shared by the fold-free tests. */
import type { GridPoints } from '../../src/core/deformation';
import type { ControlPoint, Vec3 } from '../../src/core/handle';

/** A w × h grid of `cell` m, north-up, centred on the origin, on a gentle slope (so 3D distances matter). */
export function grid(w: number, h: number, cell: number): GridPoints {
  const el = new Float32Array(w * h);
  for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) el[r * w + c] = 1000 + 0.1 * c * cell + 50 * Math.sin(r / 7);
  return { width: w, height: h, elevations: el, transform: [-((w - 1) / 2) * cell, cell, 0, ((h - 1) / 2) * cell, 0, -cell] };
}
export const point = (p: Vec3, q: Vec3): ControlPoint => ({ kind: 'point', p, q, radius: 0, strength: 0 });

/** Six handles on a ring of radius r around (cx, cy), turned by `deg`, and six unmoved counterweights outside. */
export function rotation(deg: number, r = 900, cx = 0, cy = 0): ControlPoint[] {
  const t = (deg * Math.PI) / 180, cps: ControlPoint[] = [];
  for (let i = 0; i < 6; i++) {
    const a = (i * Math.PI) / 3 + 0.2;
    const p: Vec3 = [cx + r * Math.cos(a), cy + r * Math.sin(a), 1000];
    cps.push(point(p, [cx + r * Math.cos(a + t), cy + r * Math.sin(a + t), 1000]));
    const o: Vec3 = [cx + 2.2 * r * Math.cos(a + 0.5), cy + 2.2 * r * Math.sin(a + 0.5), 1000];
    cps.push(point(o, o));
  }
  return cps;
}

