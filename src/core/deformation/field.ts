/**
 * The deformation as a function of one point, for evaluating many points with one set of handles (glyph positions,
 * handle placement, residuals): what has to be built per set of handles — the fold-free plan of K steps — is built
 * once here, not per point as displacementAt does.
 */
import type { ControlPoint, Vec3 } from '../handle';
import type { DeformationParams } from './params';
import { displacementAt, verticalDisplacement } from './reference';
import { fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan } from './fold-free';

export type DeformationField = (v: Vec3) => Vec3;

/** displacementAt(·, cps, params, steps) as a reusable function. `steps`: the fold-free step count the grid was
 *  evaluated with (Displacement.steps); foldFreeStepCount's when absent. */
export function deformationField(cps: readonly ControlPoint[], params: DeformationParams, steps?: number): DeformationField {
  if (!params.preventFolds || cps.length === 0) return (v) => displacementAt(v, cps, params);
  const plan = fastFoldFreePlan(foldFreePlan(cps, params, steps), params);
  const d = new Float64Array(2);
  return (v) => {
    if (v[2] !== v[2]) return [NaN, NaN, NaN];
    fastFoldFreeHorizontal(v[0], v[1], v[2], plan, params, d);
    return [d[0], d[1], verticalDisplacement(v, cps, params)];
  };
}
