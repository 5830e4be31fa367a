/**
 * From a DEM and a project to export bytes. The CLI and the browser's export worker both call these functions, so the
 * same project gives byte-identical output in both; only the deformation routine (parallel in Node) is injected.
 * Pure core: no Node APIs, no DOM.
 *
 * Order (docs/bending.md): the local deformation first, on the flat model; then the project's bending (progressive
 * bending, fg/bg exaggeration, horizon curvature) on the deformed points. The GLB and the deformed DEM show the bent
 * model; the displacement GeoTIFF stays the LOCAL deformation only, because it is defined as the handles'
 * displacement of the flat model in model space (docs/geotiff-exports.md) and bending is a separate, global map
 * that the project's `bending` section reproduces exactly.
 */
import type { Dem } from './dem';
import { DemError } from './dem';
import { modelSpaceFor, type ModelSpace } from './model-space';
import { toControlPoints, type ControlPoint } from './handle';
import { gridPointsFor } from './deformation/grid';
import type { Displacement, GridPoints } from './deformation/reference';
import { deformGrid, preloadKernel } from './deformation';
import type { DeformationParams } from './deformation/params';
import { bendingOf, handlesOf, orderedBending, paramsOf, type Project } from './project';
import { applyBendingRowsInto, bendingFrame, compileBending, isFlatBending, type Bending, type BendingTable } from './bending';
import { DEFAULT_VOID_FILL, filledLevel, type VoidFill } from './voids';
import { levelCount } from './pyramid';
import { exportGlb, type GlbInput } from './export/glb';
import { displacementTiffOptions, exportDisplacementTiff } from './export/displacement-tiff';
import { deformedDemTiffOptions, exportDeformedDem } from './export/deformed-dem';
import { writeGeoTiffAsync } from './export/geotiff-writer';
import type { AsyncDeflate, Deflate } from './export/compressor';

/** A deformation routine: deformGrid (the default), deformGridReference or the parallel Node one (a promise). All
 *  implement the one definition in deformation/reference.ts, to float32 accuracy. */
export type DeformFn = (grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams) => Displacement | Promise<Displacement>;

export interface PrepareOptions {
  /** Pyramid level: 0 is the full-resolution DEM, each level halves it. */
  level?: number;
  /** Which nodata cells to fill (on a copy) before deforming: 'interior' (the default) the void regions enclosed by
   *  data, 'all' every one (`--fill-voids`). Voids left unfilled are holes in the GLB and nodata in the GeoTIFFs.
   *  See fillVoidsOf for a project's own choice. */
  fillVoids?: VoidFill;
  /** Apply the project's bending section (default true); false exports the unbent model (`--no-bending`). */
  bending?: boolean;
}

export interface PreparedDeformation {
  /** The DEM at the requested level, voids filled as asked (a copy: the input DEM is never changed). */
  dem: Dem;
  modelSpace: ModelSpace;
  controlPoints: ControlPoint[];
  params: DeformationParams;
  grid: GridPoints;
  /** Void cells filled. */
  filledVoids: number;
  /** Void cells left empty (NaN): those reaching the DEM's edge, unless fillVoids is 'all'. */
  emptyVoids: number;
  /** Things the user should know (handles outside the DEM, …); one sentence each. */
  warnings: string[];
  /** The bending the GLB and deformed-DEM exports apply, compiled from the finest level's frame; null when the
   *  project has no bending section, its bending is flat, or `bending: false` was asked for. */
  bending: BendingTable | null;
}

export interface DeformedProject extends PreparedDeformation {
  /** The local deformation alone (what the displacement GeoTIFF writes); see displacementFor for the bent one. */
  displacement: Displacement;
}

/** Everything up to the deformation itself: the level, voids, model space and control points. */
export function prepareDeformation(dem: Dem, project: Project, opts: PrepareOptions = {}): PreparedDeformation {
  const level = opts.level ?? 0;
  if (!Number.isInteger(level) || level < 0) throw new DemError(`Pyramid level ${level} is not a whole number ≥ 0.`);
  // Down to 2 × 2 cells, the smallest grid every export accepts.
  const count = levelCount(dem, 2);
  if (level >= count) throw new DemError(`${dem.name} has pyramid levels 0 to ${count - 1}; level ${level} does not exist.`);
  // The app's preview prepares its grid with the same call (src/ui/loading.ts), so preview and export agree.
  const { dem: d, filled: filledVoids } = filledLevel(dem, level, opts.fillVoids ?? DEFAULT_VOID_FILL);
  let emptyVoids = 0;
  for (let i = 0; i < d.elevations.length; i++) if (d.elevations[i] !== d.elevations[i]) emptyVoids++;
  const modelSpace = modelSpaceFor(d);
  const handles = handlesOf(project);
  const controlPoints = toControlPoints(handles, modelSpace);
  const warnings = handlesOutside(d, handles.map((h) => [h.id, h.from[0], h.from[1]] as const));
  const bending = opts.bending === false ? null : exportBending(dem, bendingOf(project), modelSpace);
  return { dem: d, modelSpace, controlPoints, params: paramsOf(project), grid: gridPointsFor(d, modelSpace), filledVoids, emptyVoids, warnings, bending };
}

/**
 * The compiled bending for exports of `finest` (the full-resolution DEM, level 0, as read: voids not filled) and
 * any of its pyramid levels, or null when `b` is flat. The frame (extent along the axis, base elevation) comes from
 * the finest level so that every level and tile bends alike; the app's export must call this with the same DEM.
 */
export function exportBending(finest: Dem, b: Bending, modelSpace: ModelSpace = modelSpaceFor(finest)): BendingTable | null {
  if (isFlatBending(b)) return null;
  return compileBending(bendingFrame(gridPointsFor(finest, modelSpace), b), b);
}

/** Rows bent per progress report: a few per cent of a large grid, a few milliseconds each. */
const BEND_ROWS_PER_STEP = 64;

/**
 * The TOTAL displacement bend(v + d) − v of every grid point (NaN stays NaN), a new Displacement; `local` itself
 * when `table` is null, so an unbent export is exactly the local one.
 */
export function bendDisplacement(grid: GridPoints, local: Displacement, table: BendingTable | null, onProgress?: (fraction: number) => void): Displacement {
  if (table === null) return local;
  const n = grid.width * grid.height;
  const out: Displacement = { width: grid.width, height: grid.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
  for (let row = 0; row < grid.height; row += BEND_ROWS_PER_STEP) {
    const end = Math.min(row + BEND_ROWS_PER_STEP, grid.height);
    applyBendingRowsInto(grid, local, table, out, row, end);
    onProgress?.(end / grid.height);
  }
  return out;
}

/**
 * The displacement a format writes: for `glb` and `dem` the bent total (bendDisplacement), for `displacement` the
 * local deformation alone (see the module comment). Both the CLI and the app's export call this before exportBytes.
 */
export function displacementFor(format: ExportFormat, deformed: DeformedProject, onProgress?: (fraction: number) => void): Displacement {
  if (format === 'displacement') return deformed.displacement;
  return bendDisplacement(deformed.grid, deformed.displacement, deformed.bending, onProgress);
}

/** The DEM at the project's level with the project's deformation applied. */
export async function deformForProject(
  dem: Dem,
  project: Project,
  opts: PrepareOptions & { deform?: DeformFn } = {},
): Promise<DeformedProject> {
  const prepared = prepareDeformation(dem, project, opts);
  // Without the compiled kernel (a browser compiles it asynchronously only) deformGrid would take the float64
  // reference, and the app's export would differ from the CLI's in the last bits.
  if (!opts.deform) await preloadKernel();
  const deform = opts.deform ?? deformGrid;
  const displacement = await deform(prepared.grid, prepared.controlPoints, prepared.params);
  return { ...prepared, displacement };
}

/** Handles whose position lies outside the DEM's extent: they still deform the terrain, but are likely a mistake
 *  (a project for another DEM, or longitude and latitude swapped). */
function handlesOutside(dem: Dem, pts: readonly (readonly [string, number, number])[]): string[] {
  const t = dem.georef.transform;
  const det = t[1] * t[5] - t[2] * t[4];
  const outside: string[] = [];
  for (const [id, X, Y] of pts) {
    const dx = X - t[0], dy = Y - t[3];
    const col = (t[5] * dx - t[2] * dy) / det, row = (-t[4] * dx + t[1] * dy) / det;
    if (!(col >= 0 && col <= dem.width && row >= 0 && row <= dem.height)) outside.push(id);
  }
  if (outside.length === 0) return [];
  const list = outside.slice(0, 5).map((s) => `"${s}"`).join(', ') + (outside.length > 5 ? `, … (${outside.length} in all)` : '');
  return [`${dem.name}: handle${outside.length > 1 ? 's' : ''} ${list} lie${outside.length > 1 ? '' : 's'} outside the DEM's extent; is this the project's DEM?`];
}

/** The warning for a DEM whose SHA-256 differs from the project's, or null when they match. */
export function demHashWarning(project: Project, actualSha256: string, fileName: string, fileSize?: number): string | null {
  const remote = project.dem.remote;
  if (remote) {
    // An https DEM too large to hash is recorded by its address, size and version (docs/links.md): only the size can
    // be checked against a local copy.
    if (remote.size === undefined || fileSize === undefined || remote.size === fileSize) return null;
    return `${fileName} is not the size of the project's DEM (${project.dem.name}, ${remote.size} bytes at ${project.dem.source}; this file ${fileSize} bytes); handles may be misplaced.`;
  }
  if (actualSha256.toLowerCase() === project.dem.sha256) return null;
  return `${fileName} does not match the project's DEM (${project.dem.name}, sha256 ${project.dem.sha256.slice(0, 12)}…, this file ${actualSha256.slice(0, 12)}…); handles may be misplaced.`;
}

/** What a GLB records about where it came from (asset.extras), the same from the app and the CLI. `bending` is the
 *  project's bending section, present only when the model is bent (not flat, not switched off with
 *  `bending: false`), so an unbent export's bytes do not depend on whether the project has a flat section. */
export function projectExtras(project: Project, opts: { level: number; generator: string; bending?: boolean }): Record<string, unknown> {
  const extras: Record<string, unknown> = {
    generator: opts.generator,
    project: project.name ?? null,
    dem: project.dem.name,
    demSha256: project.dem.sha256,
    level: opts.level,
    handles: project.handles.length,
  };
  const b = bendingOf(project);
  if (opts.bending !== false && !isFlatBending(b)) extras.bending = orderedBending(b);
  return extras;
}

export type ExportFormat = 'glb' | 'displacement' | 'dem';
export const EXPORT_FORMATS: readonly ExportFormat[] = ['glb', 'displacement', 'dem'];

/** What every format is made from; texture, tileVertices and extras apply to GLB only (src/core/export/glb.ts). */
export type ExportInput = GlbInput;

/** `deflate` compresses the GeoTIFF formats (default fflate); the files decode to the same values whichever is used. */
export function exportBytes(format: ExportFormat, input: ExportInput, deflate?: Deflate): Uint8Array {
  const tiff = deflate ? { deflate } : {};
  switch (format) {
    case 'glb':
      return exportGlb(input);
    case 'displacement':
      return exportDisplacementTiff(input.dem, input.displacement, tiff);
    case 'dem':
      return exportDeformedDem(input.dem, input.displacement, input.modelSpace, tiff);
  }
}

/** exportBytes with the GeoTIFF strips compressed by an off-thread compressor, several at once (the CLI passes
 *  node:zlib's, which runs on libuv's threadpool). */
export async function exportBytesAsync(format: ExportFormat, input: ExportInput, deflate: AsyncDeflate): Promise<Uint8Array> {
  switch (format) {
    case 'glb':
      return exportGlb(input);
    case 'displacement':
      return writeGeoTiffAsync(displacementTiffOptions(input.dem, input.displacement), deflate);
    case 'dem':
      return writeGeoTiffAsync(deformedDemTiffOptions(input.dem, input.displacement, input.modelSpace), deflate);
  }
}
