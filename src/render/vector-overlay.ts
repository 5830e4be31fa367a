/**
 * The displacement vector field as arrows on a coarse lattice, from each lattice vertex's original position to its
 * displaced one (as in the paper's Figure 8). Drawn in the map view only (layer MAP_LAYER), above the terrain.
 */
import * as THREE from 'three';
import type { SurfaceGrid } from './deformed-surface';

export const MAP_LAYER = 1;
/** Arrows along the longer side of the grid. */
const LATTICE = 28;

export class VectorOverlay {
  readonly lines: THREE.LineSegments;

  constructor() {
    this.lines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x101830, depthTest: false, transparent: true }));
    this.lines.layers.set(MAP_LAYER);
    this.lines.renderOrder = 5;
    this.lines.frustumCulled = false;
    this.lines.visible = false;
  }

  /** displacement: RGBA per vertex as read back, or null (no deformation: no arrows). height: three.js y to draw at. */
  update(grid: SurfaceGrid, displacement: Float32Array | null, height: number): void {
    const { width, height: rows, transform: a, elevations } = grid;
    const step = Math.max(1, Math.round(Math.max(width, rows) / LATTICE));
    const cell = Math.hypot(a[1], a[4]) * step;
    const v: number[] = [];
    if (displacement) {
      for (let r = Math.floor(step / 2); r < rows; r += step) {
        for (let c = Math.floor(step / 2); c < width; c += step) {
          const i = r * width + c;
          if (elevations[i] !== elevations[i]) continue;
          const dx = displacement[i * 4], dy = displacement[i * 4 + 1];
          const len = Math.hypot(dx, dy);
          if (!(len > cell * 1e-3)) continue;
          const x0 = a[0] + c * a[1] + r * a[2], y0 = a[3] + c * a[4] + r * a[5];
          const x1 = x0 + dx, y1 = y0 + dy;
          v.push(x0, height, -y0, x1, height, -y1);
          // Arrowhead: two barbs at ±25°, a third of the arrow but no longer than half a lattice cell.
          const head = Math.min(len / 3, cell / 2);
          for (const s of [1, -1]) {
            const ang = Math.atan2(dy, dx) + Math.PI - s * 0.44;
            v.push(x1, height, -y1, x1 + head * Math.cos(ang), height, -(y1 + head * Math.sin(ang)));
          }
        }
      }
    }
    const g = this.lines.geometry;
    g.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
    g.computeBoundingSphere();
  }

  dispose(): void {
    this.lines.geometry.dispose();
    (this.lines.material as THREE.Material).dispose();
  }
}
