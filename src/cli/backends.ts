/** The fastest deformation available to the CLI: deformGrid on all cores (worker threads running the bundled
 *  dist/cli/deform-worker.mjs); it falls back to one thread by itself where the worker bundle is missing. */
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import type { Displacement, GridPoints } from '../core/deformation';
import { deformGridParallel } from '../node/parallel-deform';

export function cliDeform(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, threads: number): Promise<Displacement> {
  return deformGridParallel(grid, cps, params, threads);
}
