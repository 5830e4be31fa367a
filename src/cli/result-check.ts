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
import type { DisplacementExtremes } from './report';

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
 * Whether every vertex of `grid` ends at a finite float32 position, from the displacement's extremes alone (the
 * pass over every cell that the analysis makes anyway): no void and no NaN in the displacement, its largest length
 * far below float32's range, and the grid's corners too. Where this cannot tell, nonFiniteVertices counts.
 */
function withinFloat32(grid: GridPoints, ex: DisplacementExtremes): boolean {
  if (ex.voids || !(ex.threeD.metres < 1e29)) return false;
  const a = grid.transform, W = grid.width - 1, H = grid.height - 1;
  for (const [c, r] of [[0, 0], [W, 0], [0, H], [W, H]]) {
    if (!(Math.abs(a[0] + c * a[1] + r * a[2]) < 1e37 && Math.abs(a[3] + c * a[4] + r * a[5]) < 1e37)) return false;
  }
  // Elevations are float32 already, and a displacement below 1e29 m is below half a unit in the last place of the
  // largest float32, so no sum can reach infinity.
  return true;
}

/**
 * Throws a CliError naming `projectFile` when the terrain to be written has a non-finite position anywhere, or, for
 * the deformed DEM, no cell with a value although the DEM has data. `d` is the displacement the format writes
 * (displacementFor); `extremes`, displacementExtremes of that same `d`, when the caller has them.
 */
export function checkExportResult(projectFile: string, format: ExportFormat, dem: Dem, grid: GridPoints, d: Displacement, ms: ModelSpace,
  extremes?: DisplacementExtremes): void {
  // The deformed DEM's check below needs the count of valid vertices, so only the other formats skip counting.
  if (format !== 'dem' && extremes && withinFloat32(grid, extremes)) return;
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
