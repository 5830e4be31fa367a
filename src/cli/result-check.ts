/**
 * The last check before an export is encoded: a result that is non-finite or empty is a failure, not a file.
 * Numbers beyond float32 in a project (a target 1e39 m up, a radius of 1e-300) used to give an all-nodata DEM with
 * exit 0, or a GLB error that blamed the DEM; the project is what has to change, so the message names it.
 */
import type { Displacement, GridPoints } from '../core/deformation';
import type { Dem } from '../core/dem';
import type { ModelSpace } from '../core/model-space';
import { resampleDeformedDem } from '../core/export/deformed-dem';
import type { ExportFormat } from '../core/pipeline';
import { CliError } from './files';

const count = (n: number) => n.toLocaleString('en-US');

/** Whether v is finite once stored as float32, as every format stores positions and elevations. */
const finite32 = (v: number) => Number.isFinite(Math.fround(v));

/** How many data vertices (a valid elevation) end at a non-finite position, and how many there are. */
export function nonFiniteVertices(grid: GridPoints, d: Displacement): { bad: number; valid: number } {
  const [a0, a1, a2, a3, a4, a5] = grid.transform;
  const z0 = grid.elevations;
  let bad = 0, valid = 0;
  for (let row = 0, i = 0; row < grid.height; row++) {
    for (let col = 0; col < grid.width; col++, i++) {
      const z = z0[i];
      if (z !== z) continue;
      valid++;
      const x = a0 + col * a1 + row * a2 + d.dx[i];
      const y = a3 + col * a4 + row * a5 + d.dy[i];
      if (!(finite32(x) && finite32(y) && finite32(z + d.dz[i]))) bad++;
    }
  }
  return { bad, valid };
}

/**
 * Throws a CliError naming `projectFile` when the terrain to be written has a non-finite position anywhere, or, for
 * the deformed DEM, no cell with a value although the DEM has data. `d` is the displacement the format writes
 * (displacementFor).
 */
export function checkExportResult(projectFile: string, format: ExportFormat, dem: Dem, grid: GridPoints, d: Displacement, ms: ModelSpace): void {
  const { bad, valid } = nonFiniteVertices(grid, d);
  if (bad > 0) {
    throw new CliError(`${projectFile}: the deformation moves ${count(bad)} of the ${count(valid)} terrain points beyond any finite position ` +
      `(past the range of 32-bit numbers); check the handles' coordinates, elevations and radii. Nothing was written.`);
  }
  if (format !== 'dem' || valid === 0) return;
  const z = resampleDeformedDem(dem, d, ms);
  for (let k = 0; k < z.length; k++) if (z[k] === z[k]) return;
  throw new CliError(`${projectFile}: the deformed DEM would be empty: the deformation moves all of the terrain off the DEM's grid; ` +
    `check the handles' targets. Nothing was written.`);
}
