import type { Dem } from '../dem';
import { gridToModelTransform, modelSpaceFor, type ModelSpace } from '../model-space';
import type { GridPoints } from './reference';

/** The DEM's vertices as the deformation sees them: a regular grid in model space. */
export function gridPointsFor(dem: Dem, ms: ModelSpace = modelSpaceFor(dem)): GridPoints {
  return { width: dem.width, height: dem.height, transform: gridToModelTransform(dem, ms), elevations: dem.elevations };
}
