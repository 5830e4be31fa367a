/**
 * Fold-over detection: where the deformation turns the terrain over itself (the horizontal map is no longer
 * one-to-one), which shows as self-intersecting geometry in a panorama. See docs/deformation.md.
 */
import type { Displacement, GridPoints } from './deformation/reference';

export interface FoldOver {
  /** Per cell, (w − 1) × (h − 1), row-major: 1 = folded. */
  flags: Uint8Array;
  foldedCells: number;
  /** m²: undeformed (model-space) area of the folded cells. */
  area: number;
  /** Folded cells over the cells with four valid corners (0 when there are none). */
  fraction: number;
}

/**
 * A cell is folded when the Jacobian determinant of the horizontal map v ↦ v + d(v) is ≤ 0 on it, evaluated
 * as the signed area of either of its two triangles, (c,r)(c,r+1)(c+1,r) and (c,r+1)(c+1,r+1)(c+1,r) — the same
 * diagonal as the terrain mesh — after deformation, relative to its sign before (so a south-up grid, whose transform
 * has a positive determinant in model space where a north-up one has a negative one, is not "all folded").
 * Cells with a NaN corner (no elevation or no displacement) are skipped.
 */
export function detectFoldOver(grid: GridPoints, d: Displacement): FoldOver {
  const { width: W, height: H } = grid;
  const cw = Math.max(W - 1, 0), ch = Math.max(H - 1, 0);
  const flags = new Uint8Array(cw * ch);
  const a = grid.transform;
  const z = grid.elevations, dx = d.dx, dy = d.dy;
  // Undeformed edge vectors: along a column step (a2, a5), along a row step (a1, a4); both triangles have
  // undeformed signed area ½·(a2·a4 − a5·a1).
  const orientation = Math.sign(a[2] * a[4] - a[5] * a[1]);
  const cellArea = Math.abs(a[1] * a[5] - a[2] * a[4]);
  let folded = 0, valid = 0;
  for (let r = 0; r < ch; r++) {
    for (let c = 0; c < cw; c++) {
      const i00 = r * W + c, i10 = i00 + 1, i01 = i00 + W, i11 = i01 + 1;
      const s = z[i00] + z[i10] + z[i01] + z[i11] + dx[i00] + dx[i10] + dx[i01] + dx[i11] + dy[i00] + dy[i10] + dy[i01] + dy[i11];
      if (s !== s) continue; // a NaN corner
      valid++;
      // Triangle 1: 00 → 01, 00 → 10.
      const ux = a[2] + dx[i01] - dx[i00], uy = a[5] + dy[i01] - dy[i00];
      const vx = a[1] + dx[i10] - dx[i00], vy = a[4] + dy[i10] - dy[i00];
      // Triangle 2: 01 → 11, 01 → 10.
      const px = a[1] + dx[i11] - dx[i01], py = a[4] + dy[i11] - dy[i01];
      const qx = a[1] - a[2] + dx[i10] - dx[i01], qy = a[4] - a[5] + dy[i10] - dy[i01];
      const t1 = (ux * vy - uy * vx) * orientation, t2 = (px * qy - py * qx) * orientation;
      if (t1 <= 0 || t2 <= 0) { flags[r * cw + c] = 1; folded++; }
    }
  }
  return { flags, foldedCells: folded, area: folded * cellArea, fraction: valid > 0 ? folded / valid : 0 };
}
