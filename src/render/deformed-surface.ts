/**
 * A CPU copy of the deformed surface for picking: the grid positions plus the displacement read back from the GPU
 * (exactly what the vertex shader draws), with per-block bounding boxes so a ray visits only the few blocks it crosses
 * (a 1M-vertex brute-force ray cast would take a second). No three.js: plain arrays, testable in Node.
 */
import type { Vec3 } from '../core/handle';
import type { GridTransform } from '../core/model-space';

/** Cells per block side. */
const BLOCK = 16;

export interface SurfaceHit {
  t: number;
  /** The hit on the deformed surface, model space. */
  point: Vec3;
  /** The same barycentric combination of the triangle's original (undeformed) vertices. */
  preimage: Vec3;
  /** Fractional grid (col, row) of the pre-image. */
  grid: [number, number];
}

export interface SurfaceGrid {
  width: number;
  height: number;
  transform: GridTransform;
  elevations: Float32Array;
}

export class DeformedSurface {
  /** Deformed positions, model space, xyz per vertex; NaN where the DEM has no data. */
  readonly positions: Float32Array;
  private readonly bx: number;
  private readonly by: number;
  /** Per block: min xyz, max xyz (empty blocks have min > max). */
  private readonly boxes: Float32Array;

  /** displacement: RGBA per vertex (as read back from the GPU), or null for the undeformed surface. */
  constructor(readonly grid: SurfaceGrid, displacement: Float32Array | null) {
    const { width, height, transform: a, elevations } = grid;
    const n = width * height;
    const pos = new Float32Array(n * 3);
    for (let r = 0; r < height; r++) {
      for (let c = 0; c < width; c++) {
        const i = r * width + c;
        const z = elevations[i];
        let x = a[0] + c * a[1] + r * a[2], y = a[3] + c * a[4] + r * a[5], zz = z;
        if (z !== z) { x = y = zz = NaN; } else if (displacement) {
          x += displacement[i * 4]; y += displacement[i * 4 + 1]; zz += displacement[i * 4 + 2];
        }
        pos[i * 3] = x; pos[i * 3 + 1] = y; pos[i * 3 + 2] = zz;
      }
    }
    this.positions = pos;
    this.bx = Math.ceil((width - 1) / BLOCK);
    this.by = Math.ceil((height - 1) / BLOCK);
    this.boxes = new Float32Array(this.bx * this.by * 6);
    for (let j = 0; j < this.by; j++) {
      for (let i = 0; i < this.bx; i++) {
        let x0 = Infinity, y0 = Infinity, z0 = Infinity, x1 = -Infinity, y1 = -Infinity, z1 = -Infinity;
        for (let r = j * BLOCK; r <= Math.min((j + 1) * BLOCK, height - 1); r++) {
          for (let c = i * BLOCK; c <= Math.min((i + 1) * BLOCK, width - 1); c++) {
            const k = (r * width + c) * 3;
            const x = pos[k];
            if (x !== x) continue;
            const y = pos[k + 1], z = pos[k + 2];
            if (x < x0) x0 = x; if (x > x1) x1 = x;
            if (y < y0) y0 = y; if (y > y1) y1 = y;
            if (z < z0) z0 = z; if (z > z1) z1 = z;
          }
        }
        this.boxes.set([x0, y0, z0, x1, y1, z1], (j * this.bx + i) * 6);
      }
    }
  }

  /** First hit of the ray o + t·d (t > 0, model space) with the deformed surface. */
  raycast(o: Vec3, d: Vec3): SurfaceHit | null {
    const candidates: Array<[number, number]> = [];
    for (let b = 0; b < this.bx * this.by; b++) {
      const t = this.boxEntry(b, o, d);
      if (t !== null) candidates.push([t, b]);
    }
    candidates.sort((p, q) => p[0] - q[0]);
    let best: { t: number; c: number; r: number; tri: number; u: number; v: number } | null = null;
    for (const [tEntry, b] of candidates) {
      if (best && best.t < tEntry) break;
      const i = b % this.bx, j = (b - i) / this.bx;
      const { width, height } = this.grid;
      for (let r = j * BLOCK; r < Math.min((j + 1) * BLOCK, height - 1); r++) {
        for (let c = i * BLOCK; c < Math.min((i + 1) * BLOCK, width - 1); c++) {
          const A = r * width + c, B = A + 1, C = A + width, D = C + 1;
          const h1 = this.triangle(A, B, C, o, d);
          if (h1 && (!best || h1[0] < best.t)) best = { t: h1[0], c, r, tri: 0, u: h1[1], v: h1[2] };
          const h2 = this.triangle(B, D, C, o, d);
          if (h2 && (!best || h2[0] < best.t)) best = { t: h2[0], c, r, tri: 1, u: h2[1], v: h2[2] };
        }
      }
    }
    if (!best) return null;
    // Barycentric weights of the triangle's corners, in grid (col, row) offsets from A.
    const { c, r, u, v } = best;
    const corners: Array<[number, number]> = best.tri === 0 ? [[0, 0], [1, 0], [0, 1]] : [[1, 0], [1, 1], [0, 1]];
    const w = [1 - u - v, u, v];
    let gc = c, gr = r, z = 0;
    const { width, transform: a, elevations } = this.grid;
    const point: Vec3 = [0, 0, 0];
    for (let k = 0; k < 3; k++) {
      const [dc, dr] = corners[k];
      gc += w[k] * dc; gr += w[k] * dr;
      const idx = (r + dr) * width + (c + dc);
      z += w[k] * elevations[idx];
      for (let m = 0; m < 3; m++) point[m] += w[k] * this.positions[idx * 3 + m];
    }
    return {
      t: best.t, point, grid: [gc, gr],
      preimage: [a[0] + gc * a[1] + gr * a[2], a[3] + gc * a[4] + gr * a[5], z],
    };
  }

  private boxEntry(b: number, o: Vec3, d: Vec3): number | null {
    const k = b * 6, box = this.boxes;
    if (!(box[k] <= box[k + 3])) return null;
    let t0 = 0, t1 = Infinity;
    for (let ax = 0; ax < 3; ax++) {
      const lo = box[k + ax], hi = box[k + 3 + ax];
      if (d[ax] === 0) { if (o[ax] < lo || o[ax] > hi) return null; continue; }
      let ta = (lo - o[ax]) / d[ax], tb = (hi - o[ax]) / d[ax];
      if (ta > tb) { const s = ta; ta = tb; tb = s; }
      if (ta > t0) t0 = ta;
      if (tb < t1) t1 = tb;
      if (t0 > t1) return null;
    }
    return t0;
  }

  /** Möller–Trumbore, both faces; returns [t, u, v] with the hit = (1−u−v)·P0 + u·P1 + v·P2. */
  private triangle(i0: number, i1: number, i2: number, o: Vec3, d: Vec3): [number, number, number] | null {
    const p = this.positions;
    const ax = p[i0 * 3], ay = p[i0 * 3 + 1], az = p[i0 * 3 + 2];
    if (ax !== ax) return null;
    const e1x = p[i1 * 3] - ax, e1y = p[i1 * 3 + 1] - ay, e1z = p[i1 * 3 + 2] - az;
    const e2x = p[i2 * 3] - ax, e2y = p[i2 * 3 + 1] - ay, e2z = p[i2 * 3 + 2] - az;
    if (e1x !== e1x || e2x !== e2x) return null;
    const px = d[1] * e2z - d[2] * e2y, py = d[2] * e2x - d[0] * e2z, pz = d[0] * e2y - d[1] * e2x;
    const det = e1x * px + e1y * py + e1z * pz;
    if (det === 0) return null;
    const inv = 1 / det;
    const sx = o[0] - ax, sy = o[1] - ay, sz = o[2] - az;
    const u = (sx * px + sy * py + sz * pz) * inv;
    if (u < 0 || u > 1) return null;
    const qx = sy * e1z - sz * e1y, qy = sz * e1x - sx * e1z, qz = sx * e1y - sy * e1x;
    const v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv;
    if (v < 0 || u + v > 1) return null;
    const t = (e2x * qx + e2y * qy + e2z * qz) * inv;
    return t > 0 ? [t, u, v] : null;
  }
}
