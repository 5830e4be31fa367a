/**
 * The deformation for export and the CLI: the fast path of docs/deformation.md. Browser-safe (no Node APIs); the
 * multi-threaded Node variant is parallel-node.ts.
 */
import type { ControlPoint } from '../handle';
import { deformGridReference, type Displacement, type GridPoints } from './reference';
import type { DeformationParams } from './params';
import { kernelRows, kernelSupports } from './kernel';
import { FOLD_FREE_MAX_STEPS, fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan, foldFreeStepCount } from './fold-free';
import { detectFoldOver } from '../foldover';

export type { Displacement, GridPoints } from './reference';
export { displacementAt, deformGridReference } from './reference';
export { preloadKernel, kernelAvailable } from './kernel';

export function emptyDisplacement(width: number, height: number, make: (n: number) => Float32Array = (n) => new Float32Array(n)): Displacement {
  const n = width * height;
  return { width, height, dx: make(n), dy: make(n), dz: make(n) };
}

/**
 * Rows [row0, row1) of the displacement into `out`. The kernel (WASM SIMD, float32) where it can run; otherwise —
 * no WASM SIMD, a browser main thread before preloadKernel(), or a rotated grid — the float64 reference.
 */
export function deformRowsInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number, steps?: number): void {
  if (params.preventFolds && cps.length > 0) { foldFreeRowsInto(g, cps, params, out, row0, row1, steps); return; }
  const W = g.width;
  if (cps.length === 0) {
    for (let i = row0 * W; i < row1 * W; i++) {
      const v = g.elevations[i] === g.elevations[i] ? 0 : NaN;
      out.dx[i] = v; out.dy[i] = v; out.dz[i] = v;
    }
    return;
  }
  if (kernelSupports(g)) { kernelRows(g, cps, params, out, row0, row1); return; }
  const t = g.transform;
  const part: GridPoints = {
    width: W, height: row1 - row0, elevations: g.elevations.subarray(row0 * W, row1 * W),
    transform: [t[0] + row0 * t[2], t[1], t[2], t[3] + row0 * t[5], t[4], t[5]],
  };
  const d = deformGridReference(part, cps, params);
  out.dx.set(d.dx, row0 * W); out.dy.set(d.dy, row0 * W); out.dz.set(d.dz, row0 * W);
}

/** Rows [row0, row1) of the fold-free composition (fold-free.ts) with K = steps: dz as usual, then the horizontal
 *  displacement point by point. */
function foldFreeRowsInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number, steps = foldFreeStepCount(cps, params)): void {
  deformRowsInto(g, cps, { ...params, preventFolds: false }, out, row0, row1);
  const plan = fastFoldFreePlan(foldFreePlan(cps, params, steps), params);
  const W = g.width, a = g.transform, d = new Float64Array(2);
  for (let row = row0; row < row1; row++) {
    for (let col = 0; col < W; col++) {
      const i = row * W + col, z = g.elevations[i];
      if (z !== z) continue; // NaN already
      fastFoldFreeHorizontal(a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], z, plan, params, d);
      out.dx[i] = d[0]; out.dy[i] = d[1];
    }
  }
}

/**
 * The fold-free evaluation of a whole grid: foldFreeStepCount's estimate K, doubled (up to FOLD_FREE_MAX_STEPS) while
 * the result still folds cells and doubling still removes most of them (a fold the mesh cannot resolve, where the
 * steps squeeze cells into slivers, stays however many steps are taken; docs/deformation.md §7). Returns the result
 * with the fewest folded cells, with its `steps`. `evaluate(K)` fills the displacement with K steps.
 */
export async function foldFreeGrid(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  evaluate: (steps: number) => Displacement | Promise<Displacement>): Promise<Displacement> {
  const search = stepSearch(grid, cps, params);
  for (let K = search.first; K > 0; K = search.next(K, await evaluate(K)));
  return search.best();
}

function stepSearch(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams) {
  let best: Displacement | null = null, bestFolds = Infinity;
  return {
    first: foldFreeStepCount(cps, params),
    /** Records the result of K steps; the next K to try, or 0 to stop. */
    next(K: number, d: Displacement): number {
      const folds = detectFoldOver(grid, d).foldedCells;
      const improved = folds < 0.8 * bestFolds;
      if (folds < bestFolds) { best = { ...d, steps: K }; bestFolds = folds; }
      return folds === 0 || K >= FOLD_FREE_MAX_STEPS || !improved ? 0 : Math.min(FOLD_FREE_MAX_STEPS, 2 * K);
    },
    best: (): Displacement => best!,
  };
}

/** The displacement of every grid point, single thread. Matches deformGridReference to float32 accuracy. With
 *  params.preventFolds, the fold-free composition with foldFreeGrid's step count (returned as `steps`). */
export function deformGrid(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams): Displacement {
  const once = (steps?: number) => {
    const out = emptyDisplacement(grid.width, grid.height);
    deformRowsInto(grid, cps, params, out, 0, grid.height, steps);
    return out;
  };
  if (!params.preventFolds || cps.length === 0) return once();
  const search = stepSearch(grid, cps, params); // foldFreeGrid, synchronously
  for (let K = search.first; K > 0; K = search.next(K, once(K)));
  return search.best();
}
