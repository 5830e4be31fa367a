/**
 * The search for the fold-free step count K on a grid (docs/deformation.md §7), shared by the core's grid evaluators
 * and the GPU. K starts at foldFreeStepCount's estimate and doubles while cells still fold and doubling still removes
 * more than 20% of them (nextStepCount); the result with the fewest folded cells is kept.
 *
 * Doubling is costly (2K passes over the whole grid) and, where the mesh cannot follow a tight twist, removes nothing.
 * So before it, the 2K steps are evaluated only on the blocks of cells that fold after K steps. The folded cells of
 * those blocks are a lower bound of the whole grid's after 2K steps; when that bound already reaches the count after
 * K, the 2K result could neither be kept nor lead further, and the search stops there: the same outcome as evaluating
 * it, for a few hundred points instead of the grid.
 */
import type { ControlPoint } from '../handle';
import type { DeformationParams } from './params';
import type { Displacement, GridPoints } from './reference';
import { fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan, nextStepCount } from './fold-free';
import { detectFoldOver } from '../foldover';

/** Cells per side of a block of the fold count: the GPU sums its fold flags per block of this size. */
export const FOLD_BLOCK = 16;

/** The blocks (FOLD_BLOCK² cells, row-major over ⌈(W−1)/FOLD_BLOCK⌉ columns) holding a folded cell of `flags`. */
export function foldedBlocks(flags: Uint8Array, width: number, height: number): number[] {
  const cw = Math.max(width - 1, 0), ch = Math.max(height - 1, 0), bw = Math.ceil(cw / FOLD_BLOCK);
  const seen = new Set<number>();
  for (let r = 0; r < ch; r++) {
    for (let c = 0; c < cw; c++) if (flags[r * cw + c]) seen.add(Math.floor(r / FOLD_BLOCK) * bw + Math.floor(c / FOLD_BLOCK));
  }
  return [...seen].sort((x, y) => x - y);
}

/**
 * Folded cells, after `steps` fold-free steps, within the given blocks (indices over ⌈(W−1)/FOLD_BLOCK⌉ block columns),
 * evaluated point by point in float64 (fastFoldFreeHorizontal) on each block's vertices alone.
 */
export function foldedCellsInBlocks(grid: GridPoints, blocks: readonly number[], cps: readonly ControlPoint[],
  params: DeformationParams, steps: number): number {
  const { width: W, height: H, transform: a } = grid;
  const bw = Math.ceil(Math.max(W - 1, 0) / FOLD_BLOCK);
  const plan = fastFoldFreePlan(foldFreePlan(cps, params, steps), params);
  const out = new Float64Array(2);
  let folded = 0;
  for (const b of blocks) {
    const bc = b % bw, br = (b - bc) / bw;
    const c0 = bc * FOLD_BLOCK, r0 = br * FOLD_BLOCK;
    const w = Math.min(W - 1, c0 + FOLD_BLOCK) - c0 + 1, h = Math.min(H - 1, r0 + FOLD_BLOCK) - r0 + 1;
    if (w < 2 || h < 2) continue;
    const n = w * h, z = new Float32Array(n);
    const d: Displacement = { width: w, height: h, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
    for (let r = 0; r < h; r++) {
      for (let c = 0; c < w; c++) {
        const i = r * w + c, col = c0 + c, row = r0 + r, zi = grid.elevations[row * W + col];
        z[i] = zi;
        if (zi !== zi) continue;
        fastFoldFreeHorizontal(a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], zi, plan, params, out);
        d.dx[i] = out[0]; d.dy[i] = out[1];
      }
    }
    const sub: GridPoints = { width: w, height: h, elevations: z,
      transform: [a[0] + c0 * a[1] + r0 * a[2], a[1], a[2], a[3] + c0 * a[4] + r0 * a[5], a[4], a[5]] };
    folded += detectFoldOver(sub, d).foldedCells;
  }
  return folded;
}

/** Above this share of the grid's blocks, the local check would cost about as much as the pass it saves. */
const LOCAL_CHECK_MAX_SHARE = 0.25;

/**
 * After K steps left `folds` folded cells in `blocks` (and the search had `bestFolds` before), the next K to try, or
 * 0 to stop: nextStepCount's rule, with doubling skipped when the local check shows it cannot pay (see the top).
 */
export function nextStepCountChecked(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  K: number, folds: number, bestFolds: number, blocks: () => readonly number[]): number {
  const next = nextStepCount(K, folds, bestFolds);
  if (next === 0) return 0;
  const bw = Math.ceil(Math.max(grid.width - 1, 0) / FOLD_BLOCK), bh = Math.ceil(Math.max(grid.height - 1, 0) / FOLD_BLOCK);
  const b = blocks();
  if (b.length > LOCAL_CHECK_MAX_SHARE * bw * bh) return next;
  return foldedCellsInBlocks(grid, b, cps, params, next) >= Math.min(folds, bestFolds) ? 0 : next;
}

/** The search as the core's grid evaluators run it: `next` records a result and says which K to evaluate next. */
export function stepSearch(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, first: number) {
  let best: Displacement | null = null, bestFolds = Infinity;
  return {
    first,
    /** Records the result of K steps; the next K to try, or 0 to stop. */
    next(K: number, d: Displacement): number {
      const fold = detectFoldOver(grid, d);
      const next = nextStepCountChecked(grid, cps, params, K, fold.foldedCells, bestFolds,
        () => foldedBlocks(fold.flags, grid.width, grid.height));
      if (fold.foldedCells < bestFolds) { best = { ...d, steps: K }; bestFolds = fold.foldedCells; }
      return next;
    },
    best: (): Displacement => best!,
  };
}
