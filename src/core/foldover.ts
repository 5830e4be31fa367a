/**
 * Fold-over detection: where the deformation turns the terrain over itself (the horizontal map is no longer
 * one-to-one), which shows as self-intersecting geometry in a panorama. See docs/deformation.md.
 */
import type { Displacement, GridPoints } from './deformation/reference';
import { foldFlagsWasm } from './raster-passes';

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
 * Cells with a NaN corner (no elevation or no displacement) are skipped. `byModule` false: the JavaScript loop even
 * where the kernel's module is there (the tests compare the two).
 */
export function detectFoldOver(grid: GridPoints, d: Displacement, byModule = true): FoldOver {
  const { width: W, height: H } = grid;
  const cw = Math.max(W - 1, 0), ch = Math.max(H - 1, 0);
  const flags = new Uint8Array(cw * ch);
  const a = grid.transform;
  const z = grid.elevations, dx = d.dx, dy = d.dy;
  // Undeformed edge vectors: along a column step (a2, a5), along a row step (a1, a4); both triangles have
  // undeformed signed area ½·(a2·a4 − a5·a1).
  const orientation = Math.sign(a[2] * a[4] - a[5] * a[1]);
  const cellArea = Math.abs(a[1] * a[5] - a[2] * a[4]);
  if (byModule && cw > 0 && ch > 0) {
    // The same loop in the kernel's module (src/core/raster-passes.ts), fast from its first call.
    const n = foldFlagsWasm(W, H, a, orientation, z, dx, dy, flags);
    if (n) return { flags, foldedCells: n.folded, area: n.folded * cellArea, fraction: n.valid > 0 ? n.folded / n.valid : 0 };
  }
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

/** A connected patch of folded cells, in grid coordinates of the level it was found on. */
export interface FoldPatch {
  /** The folded cells' centre (fractional col, row; the mean of their blocks' centres, weighted by the count). */
  centre: [number, number];
  /** Bounding box of its blocks: col0, row0, col1, row1 (grid vertices). */
  bounds: [number, number, number, number];
  cells: number;
}

/**
 * The patches of folded cells, largest first, from counts of folded cells per block of `block` × `block` cells
 * (bw × bh blocks, row-major): blocks with folds that touch (8-neighbours) form one patch. For "Go to fold": the GPU
 * sums its fold flags per block, so the page never reads the whole flag texture back.
 */
export function foldPatches(counts: ArrayLike<number>, bw: number, bh: number, block: number): FoldPatch[] {
  const seen = new Uint8Array(bw * bh);
  const out: FoldPatch[] = [];
  for (let start = 0; start < bw * bh; start++) {
    if (seen[start] || !(counts[start] > 0)) continue;
    const stack = [start];
    seen[start] = 1;
    let n = 0, sc = 0, sr = 0, c0 = Infinity, r0 = Infinity, c1 = -Infinity, r1 = -Infinity;
    while (stack.length) {
      const i = stack.pop()!, bc = i % bw, br = (i - bc) / bw, k = counts[i];
      n += k; sc += k * (bc + 0.5) * block; sr += k * (br + 0.5) * block;
      c0 = Math.min(c0, bc * block); r0 = Math.min(r0, br * block); c1 = Math.max(c1, (bc + 1) * block); r1 = Math.max(r1, (br + 1) * block);
      for (let dr = -1; dr <= 1; dr++) {
        for (let dc = -1; dc <= 1; dc++) {
          const c = bc + dc, r = br + dr, j = r * bw + c;
          if (c < 0 || r < 0 || c >= bw || r >= bh || seen[j] || !(counts[j] > 0)) continue;
          seen[j] = 1;
          stack.push(j);
        }
      }
    }
    out.push({ centre: [sc / n, sr / n], bounds: [c0, r0, c1, r1], cells: n });
  }
  return out.sort((a, b) => b.cells - a.cells);
}
