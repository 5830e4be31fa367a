/**
 * What `berann export` says about the deformation it made: fold-over (src/core/foldover.ts) for the stderr warning
 * and the `--report FILE` JSON (docs/cli.md, "The export report"), the largest displacement, each handle's residual
 * and the phase timings.
 */
import { existsSync, statSync } from 'node:fs';
import { resolve } from 'node:path';
import type { DeformationParams } from '../core/deformation/params';
import { displacementAt, type Displacement, type GridPoints } from '../core/deformation';
import { detectFoldOver, type FoldOver } from '../core/foldover';
import type { ControlPoint, HandleKind } from '../core/handle';
import { gridToModel, modelToCrs, type ModelSpace } from '../core/model-space';
import { UsageError } from './args';

export const REPORT_FORMAT = 'berann-export-report';
export const REPORT_VERSION = 1;

/** The same file, by device and inode when both exist (so a hard link or a symlink is caught), else by path. */
function sameFile(a: string, b: string): boolean {
  if (existsSync(a) && existsSync(b)) {
    try {
      const sa = statSync(a), sb = statSync(b);
      return sa.dev === sb.dev && sa.ino === sb.ino;
    } catch { /* fall back to the paths */ }
  }
  return resolve(a) === resolve(b);
}

/**
 * Refuses a report path that would overwrite an input (the DEM, the project, the texture, the .prj read beside an
 * .asc) or the export's own output. Called before any work is done.
 */
export function checkReportPath(report: string, others: readonly { role: string; path: string | undefined }[]): void {
  for (const { role, path } of others) {
    if (path !== undefined && sameFile(report, path)) {
      throw new UsageError(`export: --report ${report} is the ${role}; the report is never written over it`);
    }
  }
  if (existsSync(report) && statSync(report).isDirectory()) throw new UsageError(`export: --report ${report} is a directory, not a file`);
}

/** The largest displacement and where: the grid cell, its CRS X, Y and its (undeformed) elevation. */
export interface LargestDisplacement {
  /** Metres of model space; 0 (and no position) for an undeformed terrain. */
  metres: number;
  /** The displacement there, (dx, dy, dz) in metres of model space; null with `at`. */
  vector: [number, number, number] | null;
  at: { col: number; row: number; x: number; y: number; elevation: number } | null;
}

export interface HandleResidual {
  id: string;
  kind: HandleKind;
  /** |p + d(p) − q| in metres: how far the handle's point ends up from where the handle was dragged. */
  residual: number;
  /** Its horizontal and vertical parts, in metres. */
  horizontal: number;
  vertical: number;
}

export interface DeformationAnalysis {
  folds: FoldOver;
  largest: { horizontal: LargestDisplacement; threeD: LargestDisplacement };
  residuals: HandleResidual[];
}

/** Fold-over, largest displacement and residuals of the local deformation `d` of `grid` (the exported level). */
export function analyseDeformation(
  grid: GridPoints,
  d: Displacement,
  modelSpace: ModelSpace,
  handles: readonly { id: string; kind: HandleKind }[],
  cps: readonly ControlPoint[],
  params: DeformationParams,
): DeformationAnalysis {
  const folds = detectFoldOver(grid, d);
  let h2 = 0, hi = -1, t2 = 0, ti = -1;
  const n = grid.width * grid.height;
  for (let i = 0; i < n; i++) {
    const x = d.dx[i], y = d.dy[i], z = d.dz[i];
    const hh = x * x + y * y, tt = hh + z * z;
    // NaN (a void) fails both comparisons.
    if (hh > h2) { h2 = hh; hi = i; }
    if (tt > t2) { t2 = tt; ti = i; }
  }
  const where = (i: number, m2: number): LargestDisplacement => {
    if (i < 0) return { metres: 0, vector: null, at: null };
    const col = i % grid.width, row = (i - col) / grid.width;
    const [mx, my] = gridToModel(grid.transform, col, row);
    const [x, y] = modelToCrs(modelSpace, mx, my);
    return { metres: Math.sqrt(m2), vector: [d.dx[i], d.dy[i], d.dz[i]], at: { col, row, x, y, elevation: grid.elevations[i] } };
  };
  const residuals = cps.map((c, k): HandleResidual => {
    const v = displacementAt([c.p[0], c.p[1], c.p[2]], cps, params);
    const ex = c.p[0] + v[0] - c.q[0], ey = c.p[1] + v[1] - c.q[1], ez = c.p[2] + v[2] - c.q[2];
    return { id: handles[k].id, kind: handles[k].kind, residual: Math.hypot(ex, ey, ez), horizontal: Math.hypot(ex, ey), vertical: Math.abs(ez) };
  });
  return { folds, largest: { horizontal: where(hi, h2), threeD: where(ti, t2) }, residuals };
}

/** "1.2 km²", "0.034 km²", "850 m²". */
export function formatArea(m2: number): string {
  if (m2 >= 10e6) return `${(m2 / 1e6).toFixed(1)} km²`;
  if (m2 >= 0.01e6) return `${Number((m2 / 1e6).toPrecision(2))} km²`;
  return `${Math.round(m2).toLocaleString('en-US')} m²`;
}

/** "0.4%", "12%", "0.003%". */
export function formatPercent(fraction: number): string {
  const p = fraction * 100;
  if (p >= 10) return `${Math.round(p)}%`;
  if (p >= 0.1) return `${Number(p.toFixed(1))}%`;
  return `${Number(p.toPrecision(1))}%`;
}

/** The one-line warning for a folded result (after "berann: warning: "), or null when nothing folds. */
export function foldWarning(f: FoldOver, preventFolds: boolean): string | null {
  if (f.foldedCells === 0) return null;
  const what = `the deformation folds ${formatArea(f.area)} (${formatPercent(f.fraction)} of the terrain) over itself`;
  return preventFolds
    ? `${what} even with Prevent folds on`
    : `${what}; turn on Prevent folds (--prevent-folds or deformation.preventFolds) to avoid it`;
}

/** Wall-clock milliseconds of the named phases, in the order they ran. */
export class PhaseTimer {
  private readonly start = performance.now();
  private last = this.start;
  readonly phases: Record<string, number> = {};

  /** Ends the phase `name` now (its time is added to any earlier time under the same name). */
  lap(name: string): void {
    const now = performance.now();
    this.phases[name] = (this.phases[name] ?? 0) + (now - this.last);
    this.last = now;
  }

  /** The phases and their total, rounded to 0.1 ms. */
  toJSON(): Record<string, number> {
    const out: Record<string, number> = {};
    for (const [k, v] of Object.entries(this.phases)) out[k] = Math.round(v * 10) / 10;
    out.total = Math.round((this.last - this.start) * 10) / 10;
    return out;
  }
}

export interface ReportInput {
  generator: string;
  dem: { file: string; name: string; sha256: string };
  project: { file: string; name: string | null; demSha256: string; handles: number };
  output: { file: string; format: string; bytes: number };
  level: number;
  grid: { width: number; height: number };
  params: DeformationParams;
  /** --prevent-folds was given (params.preventFolds is then true whatever the project says). */
  preventFoldsFlag: boolean;
  /** What was asked for: a boolean, or which voids were filled ('all', 'interior'). */
  fillVoids: boolean | string;
  filledVoids: number;
  bending: boolean;
  analysis: DeformationAnalysis;
  timings: PhaseTimer;
}

/** The report's JSON text (2-space, final newline); docs/cli.md lists every field. */
export function reportText(r: ReportInput): string {
  const f = r.analysis.folds;
  const p = r.params;
  const report = {
    format: REPORT_FORMAT,
    version: REPORT_VERSION,
    generator: r.generator,
    dem: r.dem,
    project: r.project,
    output: r.output,
    level: r.level,
    grid: { width: r.grid.width, height: r.grid.height, cells: Math.max(r.grid.width - 1, 0) * Math.max(r.grid.height - 1, 0) },
    params: {
      method: p.method,
      exponent: p.exponent,
      alpha: p.alpha,
      influenceRadius: p.influenceRadius,
      preventFolds: p.preventFolds === true,
      preventFoldsFromCommandLine: r.preventFoldsFlag,
    },
    fillVoids: r.fillVoids,
    filledVoids: r.filledVoids,
    bending: r.bending,
    foldedCells: f.foldedCells,
    foldedArea: f.area,
    foldedFraction: f.fraction,
    largestDisplacement: r.analysis.largest,
    handles: r.analysis.residuals,
    timingsMs: r.timings.toJSON(),
  };
  return JSON.stringify(report, null, 2) + '\n';
}
