/** The fastest deformation available to the CLI. */
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { deformGrid, type Displacement, type GridPoints } from '../core/deformation';

export async function cliDeform(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, _threads: number): Promise<Displacement> {
  return deformGrid(grid, cps, params);
}
