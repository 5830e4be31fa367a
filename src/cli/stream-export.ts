/**
 * `berann export --format displacement|dem` of a GeoTIFF too big to hold whole, at full resolution, in bounded
 * memory: the DEM is read by windows of rows (geotiff-window.ts), each window is deformed on all threads (the handles
 * are global, the cells local: stream-deform.ts), and the output is written as a tiled GeoTIFF as it goes
 * (tiled-writer.ts; BigTIFF when it could pass 4 GiB). The deformed DEM is a scatter of triangles onto the grid,
 * windowed with a halo as wide as the largest displacement (deformed-dem-window.ts). Memory is a few windows, whatever
 * the DEM's size; the values written equal those of the in-memory export bit for bit (tests/unit/stream-export.test.ts).
 *
 * What streaming cannot do: fill voids (push–pull needs the whole grid), so every void is left empty and a warning
 * says how many. Everything else (bending of the deformed DEM, Prevent folds, the fold and miss warnings, --report) is
 * as the in-memory export's; Prevent folds takes one extra pass over the DEM for each step count it tries.
 */
import { closeSync, constants, fstatSync, ftruncateSync, openSync, readSync, writeSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { basename } from 'node:path';
import { fromFile } from 'geotiff';
import type { Dem } from '../core/dem';
import { openWindowedGeoTiff, undeclaredNotice, type WindowedGeoTiff } from '../core/readers/geotiff-window';
import { TiledGeoTiffWriter, type TiffSink } from '../core/export/tiled-writer';
import { DeformedDemScatter, HaloExceeded } from '../core/export/deformed-dem-window';
import type { Deflate } from '../core/export/compressor';
import { bendingOf, handlesOf, paramsOf, type Project } from '../core/project';
import { gridToModel, gridToModelTransform, modelSpaceFor, modelToCrs, type ModelSpace } from '../core/model-space';
import { toControlPoints, type ControlPoint } from '../core/handle';
import { applyBendingRowsInto, bendingFrame, compileBending, isFlatBending, type BendingTable } from '../core/bending';
import { FOLD_BLOCK, FoldFreeSearch, addFoldedBlocks, blocksToCheck, foldedCellsInBlocks } from '../core/deformation/step-search';
import { detectFoldOver, type FoldOver } from '../core/foldover';
import { REPAIR_MARGIN, foldRepairs, type FoldRepair } from '../core/deformation/fold-repair';
import type { Displacement, GridPoints } from '../core/deformation';
import type { DeformationParams } from '../core/deformation/params';
import { EXPORT_NODATA } from '../core/export/nodata';
import { levelSize } from '../core/pyramid';
import { VoidRegions } from '../core/stream-voids';
import type { VoidFill } from '../core/voids';
import { CliError } from './files';
import { nodeDeflate, nodeDeflateAsync } from '../node/codecs';
import type { AsyncDeflate } from '../core/export/compressor';
import { BandDeformer } from './stream-deform';
import { handleResiduals, type DeformationAnalysis, type LargestDisplacement } from './report';
import { nonFiniteVertices } from './result-check';
import type { Progress } from './progress';

export type StreamFormat = 'displacement' | 'dem';

export interface StreamExportOptions {
  demPath: string;
  /** The project file's name, for messages. */
  projectFile: string;
  /** The project, with --prevent-folds already applied. */
  project: Project;
  format: StreamFormat;
  /** The voids the in-memory export would fill ('interior': those enclosed by data; 'all'); streaming fills none and
   *  says how many of these it left empty. */
  fillVoids: VoidFill;
  bending: boolean;
  threads: number;
  /** Tile side (a multiple of 16); default 512. */
  tileSize?: number;
  /** Rows read and deformed at a time; default one tile row. Rounded up to whole tiles for the displacement. */
  windowRows?: number;
  bigTiff?: boolean | 'auto';
  deflate?: Deflate;
  /** Compresses tiles off this thread, several at once (default node:zlib's threadpool); ignored when `deflate` is
   *  given. The file is the same: tiles are put in order. */
  deflateAsync?: AsyncDeflate;
  /** The deformed DEM's first halo in rows, instead of the bound from the handles (tests: 0 forces a restart). */
  initialHalo?: number;
  /** Residuals for the report and the miss warning. */
  residuals: boolean;
  /** Called with the DEM's SHA-256 as soon as it is known (before the long work), for the mismatch warning. */
  onHash?: (sha256: string, bytes: number) => void;
  progress: Progress;
  warn: (text: string) => void;
  /** Where the file goes: a path created for us (AtomicOutput's temporary file), written by position. */
  target: { open(): void; readonly tmp: string | null };
}

export interface StreamExportResult {
  sha256: string;
  bytes: number;
  grid: { width: number; height: number };
  /** The grid's model-space transform. */
  transform: GridPoints['transform'];
  params: DeformationParams;
  modelSpace: ModelSpace;
  analysis: DeformationAnalysis;
  /** Void cells in the DEM, all left empty. */
  voids: number;
  /** The void cells in regions enclosed by data (the in-memory export fills these) and in regions reaching the edge. */
  voidRegions: { interior: number; edge: number };
  /** How often the deformed DEM was started again with a wider halo. */
  restarts: number;
  bent: boolean;
  timings: { read: number; deform: number; write: number };
}


/** Tiles compressed at once: enough for libuv's 4 threads and more, few enough to bound the memory (1 MiB each). */
const TILES_IN_FLIGHT = 8;
const yieldToSignals = () => new Promise<void>((resolve) => setImmediate(resolve));
const count = (n: number) => n.toLocaleString('en-US');

/** Opens a GeoTIFF for windowed reading: a regular file, any size (it is never read whole). */
export async function openStreamedDem(demPath: string): Promise<{ source: WindowedGeoTiff; size: number }> {
  const size = regularFileSize(demPath);
  let tiff;
  try {
    tiff = await fromFile(demPath);
  } catch (e) {
    throw new CliError(`${demPath}: not a readable GeoTIFF (${e instanceof Error ? e.message : String(e)})`);
  }
  return { source: await openWindowedGeoTiff(tiff, basename(demPath), size), size };
}

export async function streamExport(o: StreamExportOptions): Promise<StreamExportResult> {
  const { project, progress } = o;
  const name = basename(o.demPath);
  const t0 = performance.now();
  const timings = { read: 0, deform: 0, write: 0 };
  progress.stage(`reading ${name} (hashing)…`);
  const sha256 = await hashFile(o.demPath, (f) => progress.fraction(f));
  const { source, size } = await openStreamedDem(o.demPath);
  o.onHash?.(sha256, size);
  const h = source.header;
  const W = h.width, H = h.height;
  const headDem: Dem = { name: h.name, width: W, height: H, elevations: new Float32Array(0), georef: h.georef, nodata: h.nodata, dtype: h.dtype, notices: h.notices };
  const ms = modelSpaceFor(headDem);
  const transform = gridToModelTransform(headDem, ms);
  const handles = handlesOf(project);
  const cps = toControlPoints(handles, ms);
  const params = paramsOf(project);
  for (const w of handlesOutside(headDem, handles.map((x) => [x.id, x.from[0], x.from[1]] as const))) o.warn(w);
  timings.read += performance.now() - t0;

  const tileSize = o.tileSize ?? 512;
  // By default one tile row, or the DEM's own blocks if taller, so that each of its blocks is decoded once.
  const rows = o.windowRows ?? Math.max(tileSize, h.blockHeight);
  const windowRows = o.format === 'displacement' ? Math.ceil(Math.max(1, rows) / tileSize) * tileSize : Math.max(2, rows);
  const deformer = new BandDeformer({ width: W, height: H, transform }, cps, params, o.threads);
  try {
    // The bending's frame needs the lowest elevation of the DEM as read: one pass first.
    const b = bendingOf(project);
    const bend = o.format === 'dem' && o.bending && !isFlatBending(b);
    let table: BendingTable | null = null;
    if (bend) {
      progress.stage(`scanning ${name} for its lowest elevation (bending)…`);
      let lowest = Infinity;
      for (let r0 = 0; r0 < H; r0 += windowRows) {
        const t = performance.now();
        const z = await source.readRows(r0, Math.min(H, r0 + windowRows));
        for (let i = 0; i < z.length; i++) if (z[i] < lowest) lowest = z[i];
        timings.read += performance.now() - t;
        progress.fraction(Math.min(H, r0 + windowRows) / H);
      }
      const grid: GridPoints = { width: W, height: H, transform, elevations: new Float32Array(0) };
      table = compileBending(bendingFrame(grid, b, { base: lowest === Infinity ? 0 : lowest }), b);
    }

    let repairs: FoldRepair[] = [];
    const pass = (steps: number | undefined, write: boolean, halo: number) =>
      runPass({ o, source, deformer, W, H, transform, ms, cps, params, steps, write, halo, table, tileSize, windowRows, timings, repairs });

    // Prevent folds: the step count is searched as foldFreeGrid does, one pass over the DEM for each count tried;
    // where the best still folds, the fold repair's patches are computed here and written in by the last pass.
    let steps: number | undefined;
    if (params.preventFolds && cps.length > 0) {
      const search = new FoldFreeSearch(cps, params);
      let bestBlocks: number[] = [];
      for (let K = search.first; K > 0;) {
        progress.stage(`trying Prevent folds with ${K} steps on ${count(W * H)} points…`);
        const r = await pass(K, false, 0);
        if (r.folds.foldedCells < search.bestFolds) bestBlocks = [...r.foldedBlocks].sort((x, y) => x - y);
        const proposal = search.record(K, r.folds.foldedCells);
        if (!proposal) break;
        const blocks = blocksToCheck([...r.foldedBlocks], W, H);
        K = search.confirm(proposal, blocks && await foldedInBlocksOf(source, W, H, transform, blocks, cps, params, proposal.next));
      }
      steps = search.best;
      if (bestBlocks.length > 0) {
        progress.stage(`repairing ${count(search.bestFolds)} folded cells…`);
        repairs = await repairsOf(source, W, H, transform, bestBlocks, cps, params, steps);
      }
    }
    let restarts = 0;
    let halo = o.format === 'dem' ? (o.initialHalo ?? haloBound(cps, params, transform)) : 0;
    progress.stage(`deforming and writing ${count(W * H)} points × ${count(cps.length)} handle${cps.length === 1 ? '' : 's'} in windows of ${count(windowRows)} rows…`);
    for (;;) {
      try {
        const r = await pass(steps, true, halo);
        // Voids that reach the edge stay empty in memory too (unless 'all'); only the ones it would fill are news.
        const unfilled = o.fillVoids === 'all' ? r.regions.interior + r.regions.edge : r.regions.interior;
        if (unfilled > 0) {
          o.warn(`${name}: ${count(unfilled)} cells without data${o.fillVoids === 'all' ? '' : ' enclosed by data'} were left empty: ` +
            `an export streamed by windows (a DEM beyond 4096² cells, or --window-rows) does not fill voids; ` +
            `fill them first (gdal_fillnodata.py) or export a coarser level (--level 1), which is read whole and filled`);
        }
        if (source.undeclaredVoids > 0) o.warn(undeclaredNotice(name, h.dtype, source.undeclaredVoids));
        const residuals = o.residuals ? handleResiduals(handles, cps, params, steps) : null;
        return {
          sha256, bytes: r.bytes, grid: { width: W, height: H }, transform, params, modelSpace: ms, voids: r.voids, voidRegions: r.regions, restarts, bent: table !== null, timings,
          analysis: { folds: r.folds, largest: r.largest(transform, ms), residuals, foldRepaired: repairs.length > 0 },
        };
      } catch (e) {
        if (!(e instanceof HaloExceeded)) throw e;
        // The displacement reached farther than the handles suggested (MLS turns the terrain): again, wider.
        halo = Math.max(2 * halo, Math.ceil(e.needed * 1.25) + 2);
        restarts++;
        progress.stage(`the terrain moves farther than expected; again with ${count(halo)} rows of margin…`);
      }
    }
  } finally {
    deformer.close();
  }
}

interface PassInput {
  o: StreamExportOptions;
  source: WindowedGeoTiff;
  deformer: BandDeformer;
  W: number; H: number;
  transform: GridPoints['transform'];
  ms: ModelSpace;
  cps: readonly ControlPoint[];
  params: DeformationParams;
  steps: number | undefined;
  write: boolean;
  halo: number;
  table: BendingTable | null;
  tileSize: number;
  windowRows: number;
  timings: StreamExportResult['timings'];
  /** The fold repair's patches, written into the windows they cross (none: nothing to repair). */
  repairs: readonly FoldRepair[];
}

/** Rows of blocks read around each run of folded block rows for the fold repair: its margin and room to grow. */
const REPAIR_BAND_BLOCKS = Math.ceil((4 * REPAIR_MARGIN) / FOLD_BLOCK);

/**
 * foldRepairs for a DEM read by windows: each run of block rows with folds, with REPAIR_BAND_BLOCKS rows of blocks more
 * on either side, read as a band and repaired as a grid of its own (so a repair that had to grow past the band, the
 * last resort, ends at its rows where the whole grid's would go on).
 */
async function repairsOf(source: WindowedGeoTiff, W: number, H: number, t: GridPoints['transform'], blocks: readonly number[],
  cps: readonly ControlPoint[], params: DeformationParams, steps: number): Promise<FoldRepair[]> {
  const bw = Math.ceil((W - 1) / FOLD_BLOCK), bh = Math.ceil((H - 1) / FOLD_BLOCK);
  const blockRows = [...new Set(blocks.map((b) => Math.floor(b / bw)))].sort((x, y) => x - y);
  const out: FoldRepair[] = [];
  for (let i = 0; i < blockRows.length;) {
    let j = i;
    while (j + 1 < blockRows.length && blockRows[j + 1] - blockRows[j] <= 2 * REPAIR_BAND_BLOCKS) j++;
    const b0 = Math.max(0, blockRows[i] - REPAIR_BAND_BLOCKS), b1 = Math.min(bh, blockRows[j] + 1 + REPAIR_BAND_BLOCKS);
    const r0 = b0 * FOLD_BLOCK, r1 = Math.min(H, b1 * FOLD_BLOCK + 1);
    const band: GridPoints = { width: W, height: r1 - r0, elevations: await source.readRows(r0, r1),
      transform: [t[0] + r0 * t[2], t[1], t[2], t[3] + r0 * t[5], t[4], t[5]] };
    const inBand = blocks.filter((b) => { const br = Math.floor(b / bw); return br >= b0 && br < b1; }).map((b) => b - b0 * bw);
    for (const p of foldRepairs(band, cps, params, steps, inBand)) out.push({ ...p, row0: p.row0 + r0 });
    i = j + 1;
  }
  return out;
}

/** The repair patches' dx, dy written into a window's displacement (rows r0 … r0 + n − 1 of the DEM). */
function applyRepairsToWindow(local: Displacement, repairs: readonly FoldRepair[], W: number, r0: number, n: number): void {
  for (const p of repairs) {
    const a = Math.max(r0, p.row0), b = Math.min(r0 + n, p.row0 + p.height);
    for (let row = a; row < b; row++) {
      const src = (row - p.row0) * p.width, dst = (row - r0) * W + p.col0;
      local.dx.set(p.dx.subarray(src, src + p.width), dst);
      local.dy.set(p.dy.subarray(src, src + p.width), dst);
    }
  }
}

/** foldedCellsInBlocks for a DEM read by windows: each row of blocks (FOLD_BLOCK + 1 rows of vertices) read alone. */
async function foldedInBlocksOf(source: WindowedGeoTiff, W: number, H: number, t: GridPoints['transform'], blocks: readonly number[],
  cps: readonly ControlPoint[], params: DeformationParams, steps: number): Promise<number> {
  const bw = Math.ceil((W - 1) / FOLD_BLOCK), rows = new Map<number, number[]>();
  for (const b of blocks) {
    const br = Math.floor(b / bw), cols = rows.get(br) ?? [];
    cols.push(b % bw);
    rows.set(br, cols);
  }
  let folded = 0;
  for (const [br, cols] of rows) {
    const r0 = br * FOLD_BLOCK, r1 = Math.min(H, r0 + FOLD_BLOCK + 1);
    const band: GridPoints = { width: W, height: r1 - r0, elevations: await source.readRows(r0, r1),
      transform: [t[0] + r0 * t[2], t[1], t[2], t[3] + r0 * t[5], t[4], t[5]] };
    folded += foldedCellsInBlocks(band, cols, cps, params, steps);
  }
  return folded;
}

/** One pass over the DEM: read, deform, analyse, and (when `write`) write. */
async function runPass(p: PassInput) {
  const { o, source, deformer, W, H, transform, tileSize, windowRows, timings } = p;
  const sink = p.write ? fileSink(o) : null;
  const writer = sink ? new TiledGeoTiffWriter({
    width: W, height: H, bands: o.format === 'displacement' ? 3 : 1, georef: source.header.georef, tileSize,
    deflate: o.deflate ?? nodeDeflate, bigTiff: o.bigTiff ?? 'auto', nodata: EXPORT_NODATA,
    ...(o.format === 'displacement' ? displacementTags(p.ms) : { description: ['deformed elevation (metres)'], unit: 'metre' }),
  }, sink) : null;
  // Tiles are compressed in parallel off this thread, a batch at a time, and put in order.
  const deflateAsync = o.deflate ? null : (o.deflateAsync ?? nodeDeflateAsync);
  const writeTiles = async (jobs: Array<[number, number, number, Float32Array, number]>) => {
    if (!writer) return;
    for (let i = 0; i < jobs.length; i += TILES_IN_FLIGHT) {
      const batch = jobs.slice(i, i + TILES_IN_FLIGHT);
      if (!deflateAsync || !writer.compresses) {
        for (const j of batch) writer.writeTile(...j);
      } else {
        const ready = batch.map((j) => writer.prepareTile(...j));
        const zipped = await Promise.all(ready.map((r) => deflateAsync(r.bytes, writer.deflateLevel)));
        ready.forEach((r, k) => writer.putTile(r.index, zipped[k]));
      }
      await yieldToSignals();
    }
  };
  const emitted: Array<[number, number, number, Float32Array, number]> = [];
  const scatter = writer && o.format === 'dem'
    ? new DeformedDemScatter(W, H, transform, p.halo, tileSize, (rows, row0) => {
      for (let tc = 0; tc < writer.tilesAcross; tc++) emitted.push([0, row0 / tileSize, tc, rows, row0]);
    })
    : null;
  const folds = { folded: 0, area: 0, valid: 0 };
  const foldedBlocks = new Set<number>();
  const best = { h2: 0, hi: -1, hv: [0, 0, 0] as [number, number, number], hz: 0, t2: 0, ti: -1, tv: [0, 0, 0] as [number, number, number], tz: 0 };
  let voids = 0, valid = 0, bad = 0;
  const regions = new VoidRegions(W, H);
  let prev: { z: Float32Array; dx: Float32Array; dy: Float32Array } | null = null;
  // The window being deformed on the workers, awaited before anything else uses their buffers (also on failure).
  let inFlight: Promise<Displacement> | null = null;
  try {
    // A pipeline: this thread reads window k + 1 while the workers deform window k, then analyses and writes window
    // k while they deform window k + 1. `timings.deform` is the time spent waiting for the workers.
    const read = async (r0: number) => {
      const t = performance.now();
      const z = await source.readRows(r0, Math.min(H, r0 + windowRows));
      timings.read += performance.now() - t;
      return z;
    };
    let cur: { r0: number; z: Float32Array } | null = { r0: 0, z: await read(0) };
    inFlight = deformer.deform(0, cur.z, p.steps);
    while (cur) {
      const { r0, z } = cur;
      const r1 = Math.min(H, r0 + windowRows), n = r1 - r0;
      const nz = r1 < H ? await read(r1) : null;
      let t = performance.now();
      const local = await inFlight!;
      timings.deform += performance.now() - t;
      if (p.repairs.length > 0) applyRepairsToWindow(local, p.repairs, W, r0, n);
      inFlight = nz ? deformer.deform(r1, nz, p.steps) : null;
      cur = nz ? { r0: r1, z: nz } : null;
      const t2 = transform;
      const band: GridPoints = { width: W, height: n, elevations: z, transform: [t2[0] + r0 * t2[2], t2[1], t2[2], t2[3] + r0 * t2[5], t2[4], t2[5]] };
      // Fold-over of the window's cells and of the cells between it and the previous window.
      const bandFolds = detectFoldOver(band, local);
      addFolds(folds, bandFolds, validCells(band, local));
      if (bandFolds.foldedCells > 0) addFoldedBlocks(foldedBlocks, bandFolds.flags, W, n - 1, r0);
      if (prev) {
        const seam = seamRows(prev, z, local, W);
        const seamGrid: GridPoints = { ...band, height: 2, elevations: seam.z };
        const seamFolds = detectFoldOver(seamGrid, seam);
        addFolds(folds, seamFolds, validCells(seamGrid, seam));
        if (seamFolds.foldedCells > 0) addFoldedBlocks(foldedBlocks, seamFolds.flags, W, 1, r0 - 1);
      }
      const s = (n - 1) * W;
      prev = { z: z.slice(s), dx: local.dx.slice(s), dy: local.dy.slice(s) };
      largestInto(best, local, z, r0 * W);
      let windowVoids = 0;
      for (let i = 0; i < z.length; i++) if (z[i] !== z[i]) windowVoids++;
      voids += windowVoids;
      if (windowVoids > 0 || regions.hasOpenRuns) for (let r = 0; r < n; r++) regions.addRow(z, r * W);
      else regions.skipRows(n);
      if (!writer) { progress(o, r1, H); await yieldToSignals(); continue; }
      // The bent total for the deformed DEM (displacementFor); the displacement GeoTIFF is the local one.
      let d: Displacement = local;
      if (p.table && o.format === 'dem') {
        d = { width: W, height: n, dx: new Float32Array(z.length), dy: new Float32Array(z.length), dz: new Float32Array(z.length) };
        applyBendingRowsInto(band, local, p.table, d, 0, n);
      }
      const nf = nonFiniteVertices(band, d);
      valid += nf.valid; bad += nf.bad;
      if (bad > 0) {
        throw new CliError(`${o.projectFile}: the deformation moves ${count(bad)} of the terrain points in the first ${count(r1)} rows beyond any finite position ` +
          `(past the range of 32-bit numbers); check the handles' coordinates, elevations and radii. Nothing was written.`);
      }
      t = performance.now();
      if (scatter) {
        scatter.addRows(r0, z, d);
        await writeTiles(emitted.splice(0));
      } else {
        // The workers reuse these buffers two windows on: the tiles are compressed before then.
        const bands = [d.dx, d.dy, d.dz];
        const jobs: Array<[number, number, number, Float32Array, number]> = [];
        for (let tr = r0 / tileSize; tr * tileSize < r1; tr++) {
          for (let b = 0; b < 3; b++) for (let tc = 0; tc < writer.tilesAcross; tc++) jobs.push([b, tr, tc, bands[b], r0]);
        }
        await writeTiles(jobs);
      }
      timings.write += performance.now() - t;
      progress(o, r1, H);
      await yieldToSignals();
    }
    if (scatter && valid > 0 && scatter.valueCells === 0) {
      throw new CliError(`${o.projectFile}: the deformed DEM would be empty: the deformation moves all of the terrain off the DEM's grid; ` +
        `check the handles' targets. Nothing was written.`);
    }
    if (valid === 0 && writer) throw new CliError(`${o.demPath}: has no cell with data`);
    writer?.finish();
    sink?.close();
  } catch (e) {
    sink?.close();
    if (inFlight) await inFlight.catch(() => undefined);
    throw e;
  }
  const area = Math.abs(transform[1] * transform[5] - transform[2] * transform[4]);
  const fold: FoldOver = { flags: new Uint8Array(0), foldedCells: folds.folded, area: folds.folded * area, fraction: folds.valid > 0 ? folds.folded / folds.valid : 0 };
  return {
    folds: fold, foldedBlocks, voids, regions: regions.counts(), bytes: writer?.bytesWritten ?? 0,
    largest(a: GridPoints['transform'], ms: ModelSpace): { horizontal: LargestDisplacement; threeD: LargestDisplacement } {
      const where = (i: number, m2: number, v: [number, number, number], z: number): LargestDisplacement => {
        if (i < 0) return { metres: 0, vector: null, at: null };
        const col = i % W, row = (i - col) / W;
        const [mx, my] = gridToModel(a, col, row);
        const [x, y] = modelToCrs(ms, mx, my);
        return { metres: Math.sqrt(m2), vector: v, at: { col, row, x, y, elevation: z } };
      };
      return { horizontal: where(best.hi, best.h2, best.hv, best.hz), threeD: where(best.ti, best.t2, best.tv, best.tz) };
    },
  };
}

function progress(o: StreamExportOptions, done: number, total: number): void {
  o.progress.fraction(done / total);
}

function displacementTags(ms: ModelSpace) {
  return {
    description: ['dx (east, model metres)', 'dy (north, model metres)', 'dz (up, metres)'],
    unit: 'metre',
    metadata: {
      BERANN_MODEL_SPACE: ms.kind,
      BERANN_MODEL_ORIGIN: `${ms.origin[0]} ${ms.origin[1]}`,
      BERANN_MODEL_SCALE: `${ms.scale[0]} ${ms.scale[1]}`,
      BERANN_DISPLACEMENT: 'deformed position = (X + dx / sx, Y + dy / sy, elevation + dz), sx sy = BERANN_MODEL_SCALE',
    },
  };
}

/** As analyseDeformation: the first vertex (in row order) with the largest horizontal and 3D displacement. */
function largestInto(best: { h2: number; hi: number; hv: [number, number, number]; hz: number; t2: number; ti: number; tv: [number, number, number]; tz: number },
  d: Displacement, z: Float32Array, offset: number): void {
  for (let i = 0; i < z.length; i++) {
    const x = d.dx[i], y = d.dy[i], w = d.dz[i];
    const hh = x * x + y * y, tt = hh + w * w;
    if (hh > best.h2) { best.h2 = hh; best.hi = offset + i; best.hv = [x, y, w]; best.hz = z[i]; }
    if (tt > best.t2) { best.t2 = tt; best.ti = offset + i; best.tv = [x, y, w]; best.tz = z[i]; }
  }
}

function addFolds(acc: { folded: number; area: number; valid: number }, f: FoldOver, valid: number): void {
  acc.folded += f.foldedCells;
  acc.valid += valid;
}

/** Cells with four valid corners, as detectFoldOver counts them. */
function validCells(g: GridPoints, d: Displacement): number {
  const W = g.width, z = g.elevations;
  let n = 0;
  for (let r = 0; r + 1 < g.height; r++) {
    for (let c = 0; c + 1 < W; c++) {
      const i00 = r * W + c, i10 = i00 + 1, i01 = i00 + W, i11 = i01 + 1;
      const s = z[i00] + z[i10] + z[i01] + z[i11] + d.dx[i00] + d.dx[i10] + d.dx[i01] + d.dx[i11] + d.dy[i00] + d.dy[i10] + d.dy[i01] + d.dy[i11];
      if (s === s) n++;
    }
  }
  return n;
}

/** The previous window's last row and this window's first, as a two-row grid (the cells between windows). */
function seamRows(prev: { z: Float32Array; dx: Float32Array; dy: Float32Array }, z: Float32Array, d: Displacement, W: number): Displacement & { z: Float32Array } {
  const two = (a: Float32Array, b: Float32Array) => { const o = new Float32Array(2 * W); o.set(a); o.set(b.subarray(0, W), W); return o; };
  const zz = two(prev.z, z), dx = two(prev.dx, d.dx), dy = two(prev.dy, d.dy);
  return { width: W, height: 2, dx, dy, dz: new Float32Array(2 * W), z: zz };
}

/**
 * Rows the deformed DEM's triangles can move, from the handles: IDW is a weighted mean of the handles' moves, so no
 * point moves farther than the farthest handle; a radial handle adds at most its strength × radius. MLS turns the
 * terrain and can move points farther, so it gets twice as much; beyond that streamExport starts again, wider.
 */
export function haloBound(cps: readonly ControlPoint[], params: DeformationParams, a: GridPoints['transform']): number {
  let far = 0;
  for (const c of cps) {
    far = Math.max(far, Math.hypot(c.q[0] - c.p[0], c.q[1] - c.p[1]) + (c.kind === 'radial' ? Math.abs(c.strength) * c.radius : 0));
  }
  const det = a[1] * a[5] - a[2] * a[4];
  const rowsPerMetre = Math.hypot(a[4] / det, a[1] / det);
  const rows = far * rowsPerMetre * (params.method === 'mls' ? 2 : 1);
  return Math.ceil(rows * 1.05) + 2;
}

/** The sink over the temporary file: appended in order, the header patched at its place, emptied for a new pass. */
function fileSink(o: StreamExportOptions): TiffSink & { close(): void } {
  o.target.open();
  const path = o.target.tmp!;
  const fd = openSync(path, constants.O_WRONLY | (constants.O_NOFOLLOW ?? 0));
  ftruncateSync(fd, 0);
  let at = 0;
  let open = true;
  const put = (bytes: Uint8Array, position: number) => {
    try {
      for (let off = 0; off < bytes.length;) off += writeSync(fd, bytes, off, bytes.length - off, position + off);
    } catch (e) {
      throw new CliError(`${path}: ${(e as NodeJS.ErrnoException).code === 'ENOSPC' ? 'no space left on the device' : (e as Error).message}`);
    }
  };
  return {
    write(bytes) { put(bytes, at); at += bytes.length; },
    patch(position, bytes) { put(bytes, position); },
    close() { if (open) { open = false; closeSync(fd); } },
  };
}

/** The file's size, refusing anything but a regular file (a FIFO or a device never ends). */
function regularFileSize(path: string): number {
  let fd: number;
  try {
    fd = openSync(path, constants.O_RDONLY | (constants.O_NONBLOCK ?? 0));
  } catch (e) {
    const code = (e as NodeJS.ErrnoException).code;
    throw new CliError(`${path}: ${code === 'ENOENT' ? 'no such file' : code === 'EACCES' ? 'permission denied' : (e as Error).message}`);
  }
  try {
    const st = fstatSync(fd);
    if (!st.isFile()) throw new CliError(`${path}: is not a regular file; a DEM must be a file`);
    return st.size;
  } finally {
    closeSync(fd);
  }
}

/** SHA-256 of a file read in steps, yielding between them so a signal stops it at once. */
async function hashFile(path: string, onProgress: (f: number) => void): Promise<string> {
  const size = regularFileSize(path);
  const fd = openSync(path, constants.O_RDONLY);
  try {
    const hash = createHash('sha256');
    const buf = new Uint8Array(8 * 1024 * 1024);
    for (let done = 0; ;) {
      const got = readSync(fd, buf, 0, buf.length, null);
      if (got === 0) break;
      hash.update(buf.subarray(0, got));
      done += got;
      onProgress(size > 0 ? Math.min(1, done / size) : 1);
      await yieldToSignals();
    }
    return hash.digest('hex');
  } finally {
    closeSync(fd);
  }
}

/** As pipeline.ts: handles outside the DEM's extent are likely a mistake. */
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

/** A GLB's bytes per grid point, about: position, normal and uv (32 bytes a vertex) and two triangles of 32-bit
 *  indices (24 bytes a cell); 16-bit index tiles are a little smaller but repeat their border vertices. */
const GLB_BYTES_PER_POINT = 56;
/** glTF's limit: a GLB's length (and a buffer's byteLength in it) is a 32-bit number. */
const GLB_MAX_BYTES = 2 ** 32 - 1;

/**
 * Refuses a GLB that glTF cannot hold, before anything is read: the grid of `level` of a `width` × `height` DEM would
 * make a GLB beyond 4 GiB. The message says what to use instead: the finest --level that fits, or the GeoTIFF outputs.
 */
export function checkGlbSize(name: string, width: number, height: number, level: number): void {
  const size = (l: number) => levelSize({ width, height }, l);
  const bytes = (l: number) => { const s = size(l); return s.width * s.height * GLB_BYTES_PER_POINT; };
  if (bytes(level) <= GLB_MAX_BYTES) return;
  let fit = level;
  while (bytes(fit) > GLB_MAX_BYTES) fit++;
  const s = size(level), f = size(fit);
  const gib = (b: number) => (b / 2 ** 30).toFixed(1);
  throw new CliError(`${name}: a GLB of ${count(s.width)} × ${count(s.height)} points would be about ${gib(bytes(level))} GiB, more than glTF allows ` +
    `(4 GiB: a GLB's length is a 32-bit number); export a coarser level (--level ${fit}: ${count(f.width)} × ${count(f.height)} points, ` +
    `about ${gib(bytes(fit))} GiB) or a GeoTIFF (--format dem or --format displacement), which streams at full resolution`);
}

/** Whether the file starts as a TIFF or BigTIFF does (the streamed exports read GeoTIFFs only). */
export function isTiffFile(path: string): boolean {
  let fd: number;
  try { fd = openSync(path, constants.O_RDONLY | (constants.O_NONBLOCK ?? 0)); } catch { return false; }
  try {
    if (!fstatSync(fd).isFile()) return false;
    const b = new Uint8Array(4);
    if (readSync(fd, b, 0, 4, 0) < 4) return false;
    const le = b[0] === 0x49 && b[1] === 0x49 && b[3] === 0 && (b[2] === 42 || b[2] === 43);
    const be = b[0] === 0x4d && b[1] === 0x4d && b[2] === 0 && (b[3] === 42 || b[3] === 43);
    return le || be;
  } finally {
    closeSync(fd);
  }
}
