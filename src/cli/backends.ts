/** The implementations the CLI plugs into the pipeline: the fastest deformation available in Node and the pyramid. */
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { deformGridReference, type Displacement, type GridPoints } from '../core/deformation/reference';
import type { PipelineStages } from '../core/pipeline';

export const cliStages: PipelineStages = {};

export async function cliDeform(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, _threads: number): Promise<Displacement> {
  return deformGridReference(grid, cps, params);
}
