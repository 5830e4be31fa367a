/**
 * What `berann export` says about the deformation it made: fold-over (src/core/foldover.ts) for the stderr warning
 * and the `--report FILE` JSON (docs/cli.md, "The export report"), the largest displacement, each handle's residual
 * (and the warning when one misses its target by more than a cell) and the phase timings.
 */
import type { DeformationParams } from '../core/deformation/params';
import type { Displacement, GridPoints } from '../core/deformation';
import { deformationField } from '../core/deformation/field';
import { radialField } from '../core/deformation/reference';
import { detectFoldOver, type FoldOver } from '../core/foldover';
import type { ControlPoint, HandleKind, Vec3 } from '../core/handle';
import { gridToModel, modelToCrs, type GridTransform, type ModelSpace } from '../core/model-space';
import type { VoidFill } from '../core/voids';
import { formatNumber } from '../core/format-number';

export const REPORT_FORMAT = 'berann-export-report';
export const REPORT_VERSION = 1;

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
  /** Metres: how far the terrain at and around the handle's p ends up from where the handle takes it (handleResiduals):
   *  the largest miss over p and a ring of RESIDUAL_RING_M around it; for a vertical handle, its vertical part only. */
  residual: number;
  /** Its horizontal and vertical parts (the largest of each), in metres; 0 horizontally for a vertical handle. */
  horizontal: number;
  vertical: number;
}

export interface DeformationAnalysis {
  folds: FoldOver;
  largest: { horizontal: LargestDisplacement; threeD: LargestDisplacement };
  /** null when not asked for (analyseDeformation's `residuals: false`). */
  residuals: HandleResidual[] | null;
  /** With Prevent folds: whether the fold repair untangled cells that the steps folded (Displacement.repaired). */
  foldRepaired: boolean;
}

/** Radius (m) of the ring of 8 points around a handle's p at which its residual is also measured. */
export const RESIDUAL_RING_M = 1;

/**
 * Each handle's residual: the largest, over v = p and 8 points on a ring of RESIDUAL_RING_M around p (at p's
 * elevation), of |v + d(v) − E(v)|, E(v) being where the handle takes v: q + (v − p), moved by the radial fields as
 * the deformation applies them (plain: each ρⱼ at v, centred at pⱼ; Prevent folds: one after another, centred at
 * qⱼ; docs/deformation.md) — so a radial handle's own enlargement and another disc's push are no miss. p itself is not
 * enough: within 10 µm of a handle the deformation gives its q − p exactly (the coincidence rule), also where the
 * map tears right next to it. For a vertical handle only the vertical miss |v_z + dz(v) − q_z| counts: its sideways
 * drift with the other handles is by design (docs/deformation.md, "Handle kinds"). `steps`: the fold-free step
 * count the grid was evaluated with (Displacement.steps).
 */
export function handleResiduals(
  handles: readonly { id: string; kind: HandleKind }[], cps: readonly ControlPoint[], params: DeformationParams, steps?: number,
): HandleResidual[] {
  const d = deformationField(cps, params, steps);
  const foldFree = params.preventFolds === true;
  const radials = cps.filter((c) => c.kind === 'radial').map((c) => (foldFree ? { ...c, p: [c.q[0], c.q[1], c.p[2]] as Vec3 } : c));
  const expected = (c: ControlPoint, v: Vec3): Vec3 => {
    let x = c.q[0] + (v[0] - c.p[0]), y = c.q[1] + (v[1] - c.p[1]);
    if (c.kind !== 'vertical') {
      for (const r of radials) {
        const [rx, ry] = radialField(foldFree ? [x, y, v[2]] : v, r);
        x += rx; y += ry;
      }
    }
    return [x, y, c.q[2]];
  };
  return cps.map((c, k): HandleResidual => {
    let res = 0, hor = 0, ver = 0;
    for (let j = -1; j < 8; j++) {
      const a = (j * Math.PI) / 4;
      const v: Vec3 = j < 0 ? [c.p[0], c.p[1], c.p[2]] : [c.p[0] + RESIDUAL_RING_M * Math.cos(a), c.p[1] + RESIDUAL_RING_M * Math.sin(a), c.p[2]];
      const w = d(v), e = expected(c, v);
      const ex = v[0] + w[0] - e[0], ey = v[1] + w[1] - e[1], ez = v[2] + w[2] - e[2];
      const h = c.kind === 'vertical' ? 0 : Math.hypot(ex, ey), z = Math.abs(ez);
      hor = Math.max(hor, h); ver = Math.max(ver, z); res = Math.max(res, Math.hypot(h, z));
    }
    return { id: handles[k].id, kind: handles[k].kind, residual: res, horizontal: hor, vertical: ver };
  });
}

/** The larger side of a grid cell, metres of model space. */
export function cellSize(t: GridTransform): number {
  return Math.max(Math.hypot(t[1], t[4]), Math.hypot(t[2], t[5]));
}

/** "5.5 km", "850 m", "3.2 m". */
export function formatDistance(m: number): string {
  if (m >= 1000) return `${Number((m / 1000).toFixed(1))} km`;
  if (m >= 10) return `${Math.round(m)} m`;
  return `${Number(m.toFixed(1))} m`;
}

/**
 * The one-line warning (after "berann: warning: ") when handles miss their targets by more than `cell` metres (a
 * grid cell of the exported level), or null. With Prevent folds that happened where a handle's straight path met
 * another's; detours now keep such paths apart (docs/deformation.md §7), and the line stays for what they do not
 * foresee. Without it, where another handle starts right next to it and goes elsewhere.
 */
export function missWarning(residuals: readonly HandleResidual[], cell: number, preventFolds: boolean): string | null {
  const missed = residuals.filter((r) => r.residual > cell);
  if (missed.length === 0) return null;
  const worst = formatDistance(Math.max(...missed.map((r) => r.residual)));
  const one = missed.length === 1;
  const names = missed.length <= 8 ? missed.map((r) => r.id).join(', ') : `${missed.slice(0, 8).map((r) => r.id).join(', ')} and ${missed.length - 8} more`;
  const head = one ? `handle ${names} ends ${worst} from its target` : `handles ${names} end up to ${worst} from their targets`;
  const why = preventFolds
    ? (one ? "its path meets another handle's" : "their paths meet other handles'") + ' (Prevent folds cannot keep them apart)'
    : (one ? 'another handle starts right next to it and is dragged elsewhere' : 'other handles start right next to them and are dragged elsewhere');
  return `${head}: ${why}`;
}

/** The largest horizontal and 3D displacement of a grid, and whether any cell's displacement is NaN (a void). */
export interface DisplacementExtremes {
  horizontal: LargestDisplacement;
  threeD: LargestDisplacement;
  /** Some dx, dy or dz is NaN: the displacement GeoTIFF then declares a nodata value. */
  voids: boolean;
}

/** One pass over the displacement: its extremes for the report, and its voids for the displacement GeoTIFF, which
 *  needs them before its strips can be compressed (so the CLI runs this first, and the rest of the analysis while the
 *  strips compress). */
export function displacementExtremes(grid: GridPoints, d: Displacement, modelSpace: ModelSpace): DisplacementExtremes {
  let h2 = 0, hi = -1, t2 = 0, ti = -1, voids = false;
  const n = grid.width * grid.height;
  const { dx, dy, dz } = d;
  for (let i = 0; i < n; i++) {
    const x = dx[i], y = dy[i], z = dz[i];
    const hh = x * x + y * y, tt = hh + z * z;
    // NaN (a void) fails both comparisons; squares never add up to NaN otherwise.
    if (hh > h2) { h2 = hh; hi = i; }
    if (tt > t2) { t2 = tt; ti = i; }
    else if (tt !== tt) voids = true;
  }
  const where = (i: number, m2: number): LargestDisplacement => {
    if (i < 0) return { metres: 0, vector: null, at: null };
    const col = i % grid.width, row = (i - col) / grid.width;
    const [mx, my] = gridToModel(grid.transform, col, row);
    const [x, y] = modelToCrs(modelSpace, mx, my);
    return { metres: Math.sqrt(m2), vector: [d.dx[i], d.dy[i], d.dz[i]], at: { col, row, x, y, elevation: grid.elevations[i] } };
  };
  return { horizontal: where(hi, h2), threeD: where(ti, t2), voids };
}

/**
 * Fold-over, largest displacement and (unless `residuals` is false) the handles' residuals of the local deformation
 * `d` of `grid` (the exported level), the residuals with d.steps, the step count the grid was evaluated with.
 * `extremes`: displacementExtremes of the same `d`, when the caller has them already.
 */
export function analyseDeformation(
  grid: GridPoints,
  d: Displacement,
  modelSpace: ModelSpace,
  handles: readonly { id: string; kind: HandleKind }[],
  cps: readonly ControlPoint[],
  params: DeformationParams,
  options: { residuals?: boolean; extremes?: DisplacementExtremes } = {},
): DeformationAnalysis {
  const folds = detectFoldOver(grid, d);
  const { horizontal, threeD } = options.extremes ?? displacementExtremes(grid, d, modelSpace);
  const residuals = options.residuals === false ? null : handleResiduals(handles, cps, params, d.steps);
  return { folds, largest: { horizontal, threeD }, residuals, foldRepaired: d.repaired === true };
}

/** "1.2 km²", "0.034 km²", "850 m²". */
export function formatArea(m2: number): string {
  if (m2 >= 10e6) return `${(m2 / 1e6).toFixed(1)} km²`;
  if (m2 >= 0.01e6) return `${Number((m2 / 1e6).toPrecision(2))} km²`;
  return `${formatNumber(Math.round(m2))} m²`;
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
    : `${what}; turn on Prevent folds (--prevent-folds or deformation.preventFolds) to reduce it`;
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
  /** Which voids were filled: 'interior' (those enclosed by data, always) or 'all' (--fill-voids, dem.fillVoids). */
  fillVoids: VoidFill;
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
    foldRepaired: r.analysis.foldRepaired,
    largestDisplacement: r.analysis.largest,
    handles: r.analysis.residuals ?? [],
    timingsMs: r.timings.toJSON(),
  };
  return JSON.stringify(report, null, 2) + '\n';
}
