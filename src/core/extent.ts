/**
 * A DEM's extent in model space (metres): the size of its cells and sides and its centre, measured from the
 * geotransform. The app sizes its defaults by it (a radial handle's radius, the influence radius shown, the camera's
 * distance and clip planes, "far outside the DEM"), so they all agree on what "the DEM's size" is.
 */
import type { Dem } from './dem';
import { gridToModel, gridToModelTransform, modelSpaceFor, type GridTransform, type ModelSpace } from './model-space';

export interface ModelExtent {
  /** Metres from one column to the next, and from one row to the next: a rotated or sheared grid is measured along
   *  its own sides, not along x and y. */
  cell: [number, number];
  /** The sides' lengths in metres: columns × cell[0], rows × cell[1] (cells, not vertex spacing: the whole raster). */
  size: [number, number];
  /** The longer side, metres. */
  longer: number;
  /** The extent's centre in model space (0, 0 for a DEM at its own origin; near it for a pyramid level). */
  centre: [number, number];
}

/** The extent of a grid of `width` × `height` cells whose vertex (col, row) lies at gridToModel(a, col, row). */
export function gridExtent(a: GridTransform, width: number, height: number): ModelExtent {
  const cell: [number, number] = [Math.hypot(a[1], a[4]), Math.hypot(a[2], a[5])];
  const size: [number, number] = [cell[0] * width, cell[1] * height];
  return { cell, size, longer: Math.max(size[0], size[1]), centre: gridToModel(a, (width - 1) / 2, (height - 1) / 2) };
}

/** The extent of a DEM in its model space (or the one given, e.g. a finer level's). */
export function modelExtent(dem: Pick<Dem, 'width' | 'height' | 'georef'>, ms: ModelSpace = modelSpaceFor(dem)): ModelExtent {
  return gridExtent(gridToModelTransform(dem, ms), dem.width, dem.height);
}
