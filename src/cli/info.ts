/** `berann info <dem> [--json]`. */
import { countValid, elevationRange, type Dem } from '../core/dem';
import { levelCount } from '../core/pyramid';
import { parseArgs, UsageError } from './args';
import { DEM_OPTIONS, encodingOption, loadDem, tileOption } from './shared';
import { INFO_HELP } from './help';
import { createProgress } from './progress';
import { printable, printableJson } from './terminal';

export interface DemInfo {
  name: string;
  width: number;
  height: number;
  dtype: string;
  /** "EPSG:4326", the WKT's name, or null when the DEM has no CRS. */
  crs: string | null;
  epsg: number | null;
  geographic: boolean;
  unit: string;
  /** GDAL geotransform of the cell corners. */
  transform: number[];
  /** Size of a cell in CRS units (x, y). */
  cellSize: [number, number];
  /** Bounding box of the raster in CRS units. */
  extent: { west: number; south: number; east: number; north: number };
  cells: number;
  validCells: number;
  nodataCells: number;
  nodata: number | null;
  /** Pyramid levels `export --level` accepts: 0 … levels − 1. */
  levels: number;
  /** Range of the valid cells in metres, before any void filling; null if there are none. */
  min: number | null;
  max: number | null;
  notices: string[];
}

export function wktName(wkt: string | null): string | null {
  if (!wkt) return null;
  const m = /^\s*[A-Z_0-9]+\s*\[\s*"([^"]{1,200})"/i.exec(wkt);
  return m ? m[1] : null;
}

export function describeDem(dem: Dem): DemInfo {
  const t = dem.georef.transform;
  const xs = [0, dem.width].flatMap((c) => [0, dem.height].map((r) => t[0] + c * t[1] + r * t[2]));
  const ys = [0, dem.width].flatMap((c) => [0, dem.height].map((r) => t[3] + c * t[4] + r * t[5]));
  const valid = countValid(dem.elevations);
  const { min, max } = elevationRange(dem.elevations);
  const g = dem.georef;
  return {
    name: dem.name,
    width: dem.width,
    height: dem.height,
    dtype: dem.dtype,
    crs: g.epsg !== null ? `EPSG:${g.epsg}` : wktName(g.wkt),
    epsg: g.epsg,
    geographic: g.geographic,
    unit: g.unit,
    transform: [...t],
    cellSize: [Math.hypot(t[1], t[4]), Math.hypot(t[2], t[5])],
    extent: { west: Math.min(...xs), south: Math.min(...ys), east: Math.max(...xs), north: Math.max(...ys) },
    cells: dem.width * dem.height,
    validCells: valid,
    nodataCells: dem.width * dem.height - valid,
    nodata: dem.nodata,
    levels: levelCount(dem, 2),
    min: valid > 0 ? min : null,
    max: valid > 0 ? max : null,
    notices: [...dem.notices],
  };
}

const n = (v: number) => v.toLocaleString('en-US');
// 12 significant digits: centimetres on UTM northings, sub-millimetre in degrees, no float noise.
const c = (v: number) => String(Number(v.toPrecision(12)));

export function formatInfo(i: DemInfo): string {
  const unit = i.geographic ? '°' : i.unit === 'metre' ? ' m' : i.unit === 'unknown' ? '' : ` ${printable(i.unit)}`;
  const lines = [
    // Names and notices come from the file (its name, its .prj): printable, one line each.
    printable(i.name),
    `  size        ${n(i.width)} × ${n(i.height)} cells (${n(i.cells)})`,
    `  data type   ${printable(i.dtype)}${i.nodata !== null ? `, nodata ${i.nodata}` : ''}`,
    `  CRS         ${i.crs === null ? 'none given' : printable(i.crs)}${i.geographic ? ' (geographic)' : ''}`,
    `  cell size   ${c(i.cellSize[0])}${unit} × ${c(i.cellSize[1])}${unit}`,
    `  extent      west ${c(i.extent.west)}, south ${c(i.extent.south)}, east ${c(i.extent.east)}, north ${c(i.extent.north)}`,
    `  elevation   ${i.min === null ? 'no valid cells' : `${c(i.min)} … ${c(i.max!)} m`}`,
    `  voids       ${n(i.nodataCells)} cells${i.cells ? ` (${((100 * i.nodataCells) / i.cells).toFixed(2)}%)` : ''}`,
    `  levels      0 … ${i.levels - 1} (export --level)`,
  ];
  for (const notice of i.notices) lines.push(`  note        ${printable(notice)}`);
  return lines.join('\n') + '\n';
}

export async function infoCommand(argv: readonly string[]): Promise<number> {
  const a = parseArgs(argv, { json: { value: false }, help: { value: false }, ...DEM_OPTIONS }, 'info');
  if (a.flags.has('help')) { process.stdout.write(INFO_HELP); return 0; }
  if (a.positionals.length !== 1) throw new UsageError(`info: expected one DEM file, got ${a.positionals.length} (usage: berann info <dem> [--json])`);
  // info is quick; its progress would only clutter the output.
  const progress = createProgress(true);
  const { dem } = await loadDem(a.positionals[0], { tile: tileOption('info', a.values.get('tile')), encoding: encodingOption('info', a.values.get('encoding')) }, progress);
  const info = describeDem(dem);
  process.stdout.write(a.flags.has('json') ? printableJson(JSON.stringify(info)) + '\n' : formatInfo(info));
  return 0;
}
