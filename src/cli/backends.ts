/** The fastest deformation available to the CLI: deformGrid on all cores (worker threads running the bundled
 *  dist/cli/deform-worker.mjs) where the deformation is large enough to repay the workers' start-up, else on this
 *  thread; it falls back to one thread by itself where the worker bundle is missing. */
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import type { Displacement, GridPoints } from '../core/deformation';
import { deformGridParallel } from '../node/parallel-deform';

export function cliDeform(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, threads: number): Promise<Displacement> {
  return deformGridParallel(grid, cps, params, threads);
}

/**
 * Point–handle pairs (grid points × handles, × FOLD_FREE_PASSES with Prevent folds) from which the default `--threads`
 * uses every core. A worker thread is a Node environment of its own, about 0.1 s of CPU to start; below this the
 * deformation is over before a worker could share it, and on two cores its start-up only slows this thread down.
 * Measured (docs/cli.md, *Start-up*): 1024² × 64 MLS handles (6.7·10⁷ pairs) 0.7–0.8 s on one thread against
 * 0.85–0.97 s on two; the Fuji sample × 71 handles (1.7·10⁸) 1.7–2.1 s on two against 2.1–2.2 s on one.
 */
export const PARALLEL_PAIRS = 1e8;
/** What a Prevent folds evaluation costs in plain passes, about (its steps, the search's fold counts). */
const FOLD_FREE_PASSES = 4;

/** The threads the default `--threads` deforms on: all `available` where the work repays them, else 1. */
export function defaultDeformThreads(points: number, cps: readonly ControlPoint[], params: DeformationParams, available: number): number {
  const pairs = points * cps.length * (params.preventFolds ? FOLD_FREE_PASSES : 1);
  return pairs >= PARALLEL_PAIRS ? available : 1;
}
