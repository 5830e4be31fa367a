/** `berann export <dem> --project <file.json> --out <file> …`. */
import { basename, extname } from 'node:path';
import { availableParallelism } from 'node:os';
import { fillVoidsOf, parseProject } from '../core/project';
import { demHashWarning, type DeformedProject, displacementFor, exportBytesAsync, EXPORT_FORMATS, type ExportFormat, prepareDeformation, projectExtras } from '../core/pipeline';
import { displacementTiffOptions } from '../core/export/displacement-tiff';
import { writeGeoTiffAsync } from '../core/export/geotiff-writer';
import { intOption, parseArgs, UsageError } from './args';
import { AtomicOutput, checkOutputPath, checkReportPath, CliError, readInput, readProjectText, sha256Hex, siblingPrjNames } from './files';
import { checkExportResult } from './result-check';
import { printable } from './terminal';
import { EXPORT_HELP } from './help';
import { createProgress, type Progress } from './progress';
import { DEM_OPTIONS, encodingOption, loadDem, tileOption } from './shared';
import { cliDeform, defaultDeformThreads } from './backends';
import { startDeformWorkers } from '../node/parallel-deform';
import { analyseDeformation, cellSize, displacementExtremes, foldWarning, missWarning, PhaseTimer, reportText } from './report';
import { version } from './version';
import { MAX_TILE_VERTICES } from '../core/export/glb';
import { isPngSignature } from '../core/readers/png';
import { inflateBlocksHere, nodeDeflateAsync } from '../node/codecs';
import { MAX_CELLS } from '../core/dem';
import { formatNumber } from '../core/format-number';
import { checkGlbSize, isTiffFile, openStreamedDem, streamExport } from './stream-export';

const SPEC = {
  project: { value: true }, out: { value: true }, format: { value: true }, level: { value: true },
  texture: { value: true }, 'fill-voids': { value: false }, 'tile-vertices': { value: true },
  threads: { value: true }, 'window-rows': { value: true }, 'no-bending': { value: false }, 'prevent-folds': { value: false }, report: { value: true }, quiet: { value: false }, help: { value: false }, ...DEM_OPTIONS,
} as const;

/** The format an output name implies when --format is not given. */
export function defaultFormat(out: string): ExportFormat {
  const ext = extname(out).toLowerCase();
  return ext === '.tif' || ext === '.tiff' ? 'dem' : 'glb';
}

/** PNG or JPEG, by magic bytes (the extension may lie). */
export function textureMime(path: string, b: Uint8Array): 'image/png' | 'image/jpeg' {
  if (isPngSignature(b)) return 'image/png';
  if (b.length >= 3 && b[0] === 0xff && b[1] === 0xd8 && b[2] === 0xff) return 'image/jpeg';
  throw new CliError(`${path}: not a PNG or JPEG image (a texture must be one of these)`);
}

const count = (n: number) => formatNumber(n);

/** Strips of the displacement GeoTIFF handed to the compressor at once (each about 256 KiB, so at most ~64 MiB in
 *  flight): all of a 1M-cell grid's, so that they compress while this thread analyses the deformation. */
const STRIPS_IN_FLIGHT = 256;

function warn(text: string): void {
  process.stderr.write(`berann: warning: ${printable(text)}\n`);
}

export async function exportCommand(argv: readonly string[]): Promise<number> {
  const a = parseArgs(argv, SPEC, 'export');
  if (a.flags.has('help')) { process.stdout.write(EXPORT_HELP); return 0; }
  if (a.positionals.length !== 1) throw new UsageError(`export: expected one DEM file, got ${a.positionals.length} (usage: berann export <dem> --project <file.json> --out <file>)`);
  const projectPath = a.values.get('project');
  const out = a.values.get('out');
  if (!projectPath) throw new UsageError('export: --project <file.json> is required');
  if (!out) throw new UsageError('export: --out <file> is required');
  const f = a.values.get('format');
  if (f !== undefined && !(EXPORT_FORMATS as readonly string[]).includes(f)) throw new UsageError(`export: --format must be glb, displacement or dem, not "${f.slice(0, 40)}"`);
  const format = (f as ExportFormat | undefined) ?? defaultFormat(out);
  const level = intOption('export', 'level', a.values.get('level'), 0, 30) ?? 0;
  const tileVertices = intOption('export', 'tile-vertices', a.values.get('tile-vertices'), 4, MAX_TILE_VERTICES);
  // Without --threads: a streamed export uses every core, an in-memory one as many as its size repays
  // (defaultDeformThreads, known once the DEM is read).
  const threadsAsked = intOption('export', 'threads', a.values.get('threads'), 1, 256);
  const threads = threadsAsked ?? availableParallelism();
  const texturePath = a.values.get('texture');
  if (format !== 'glb' && (texturePath !== undefined || tileVertices !== undefined)) {
    throw new UsageError(`export: --texture and --tile-vertices apply to --format glb only`);
  }
  const demPath = a.positionals[0];
  // Rows per window of a streamed export; given, it streams whatever the DEM's size (docs/cli.md).
  const windowRows = intOption('export', 'window-rows', a.values.get('window-rows'), 2, 1_000_000);
  if (windowRows !== undefined && (format === 'glb' || level > 0)) {
    throw new UsageError('export: --window-rows applies to --format displacement or dem at full resolution (level 0) only');
  }
  const tile = tileOption('export', a.values.get('tile'));
  const encoding = encodingOption('export', a.values.get('encoding'));
  const progress: Progress = createProgress(a.flags.has('quiet'));
  const timer = new PhaseTimer();
  const reportPath = a.values.get('report');
  // No output is ever written over an input (docs/cli.md); checked before anything is read.
  const inputs = [
    { role: 'DEM', path: demPath }, { role: 'project file', path: projectPath }, { role: 'texture', path: texturePath },
    ...siblingPrjNames(demPath).map((path) => ({ role: '.prj beside the DEM', path })),
  ];
  checkOutputPath(out, inputs);
  if (reportPath !== undefined) checkReportPath(reportPath, [...inputs, { role: 'output (--out)', path: out }]);

  // Everything cheap is checked before the DEM is read, so mistakes fail fast.
  const parsed = parseProject(readProjectText(projectPath), basename(projectPath));
  // --prevent-folds turns the project's deformation.preventFolds on for this export only.
  const preventFoldsFlag = a.flags.has('prevent-folds');
  const project = preventFoldsFlag ? { ...parsed, deformation: { ...parsed.deformation, preventFolds: true } } : parsed;
  const texture = texturePath !== undefined ? (() => {
    const bytes = readInput(texturePath, 'texture');
    return { bytes, mimeType: textureMime(texturePath, bytes) };
  })() : undefined;
  const output = new AtomicOutput(out);
  const reportOutput = reportPath !== undefined ? new AtomicOutput(reportPath) : null;
  try {
    // A GeoTIFF is sized from its header first: a GLB glTF cannot hold is refused before anything is read, and the
    // GeoTIFF outputs of a DEM beyond the app's 4096² (or with --window-rows) stream by windows at full resolution.
    // A header that does not open is left to the whole-file reader, whose messages say what is wrong with the file.
    const header = isTiffFile(demPath)
      ? await openStreamedDem(demPath).then((d) => d.source.header, (e: unknown) => { if (windowRows !== undefined) throw e; return null; })
      : null;
    if (format === 'glb' && header) checkGlbSize(basename(demPath), header.width, header.height, level);
    if (windowRows !== undefined && header === null) throw new UsageError(`export: --window-rows streams GeoTIFFs only; ${demPath} is not one`);
    if (format !== 'glb' && level === 0 && header && (windowRows !== undefined || header.width * header.height > MAX_CELLS)) {
      const preventFolds = project.deformation.preventFolds === true;
      const r = await streamExport({
        demPath, projectFile: basename(projectPath), project, format, bending: !a.flags.has('no-bending'), threads,
        fillVoids: a.flags.has('fill-voids') ? 'all' : fillVoidsOf(project),
        ...(windowRows !== undefined ? { windowRows } : {}),
        residuals: reportPath !== undefined || preventFolds, progress, target: output,
        warn: (text) => { progress.done(); warn(text); },
        onHash: (sha, size) => { const m = demHashWarning(project, sha, basename(demPath), size); if (m) { progress.done(); warn(m); } },
      });
      timer.lap('stream');
      delete timer.phases.stream;
      Object.assign(timer.phases, { read: r.timings.read, deform: r.timings.deform, write: r.timings.write });
      const folded = foldWarning(r.analysis.folds, preventFolds);
      if (folded) { progress.done(); warn(folded); }
      const missed = r.analysis.residuals && missWarning(r.analysis.residuals, cellSize(r.transform), preventFolds);
      if (missed) { progress.done(); warn(missed); }
      output.finish();
      if (reportOutput) {
        await reportOutput.write(new TextEncoder().encode(reportText({
          generator: `berann ${version}`,
          dem: { file: demPath, name: basename(demPath), sha256: r.sha256 },
          project: { file: projectPath, name: project.name ?? null, demSha256: project.dem.sha256, handles: project.handles.length },
          output: { file: out, format, bytes: r.bytes },
          level, grid: r.grid, params: r.params, preventFoldsFlag,
          fillVoids: a.flags.has('fill-voids') ? 'all' : fillVoidsOf(project), filledVoids: 0, bending: r.bent,
          analysis: r.analysis, timings: timer,
        })));
      }
      output.commit();
      reportOutput?.commit();
      progress.done();
      if (!a.flags.has('quiet')) process.stderr.write(`wrote ${printable(out)} (${count(r.bytes)} bytes)\n`);
      if (!a.flags.has('quiet') && reportPath !== undefined) process.stderr.write(`wrote ${printable(reportPath)} (report)\n`);
      return 0;
    }
    // The deformation's kernel compiles (on V8's background threads: dist/cli/berann.mjs) and, with --threads, its
    // worker threads start now, and get ready while this thread reads the DEM. Without it they start once the DEM's
    // size says they repay their start-up (below).
    if (project.handles.length > 0) startDeformWorkers(threadsAsked ?? 1);
    // The kernel's compilation (and with --threads the workers' start-up) takes the other cores while the DEM is read,
    // so its blocks inflate on this one (src/node/codecs.ts).
    inflateBlocksHere(true);
    const { dem, bytes } = await loadDem(demPath, { tile, encoding, fullResolution: true }, progress).finally(() => inflateBlocksHere(false));
    if (format === 'glb') checkGlbSize(basename(demPath), dem.width, dem.height, level);
    const demSha256 = sha256Hex(bytes);
    const mismatch = demHashWarning(project, demSha256, basename(demPath), bytes.length);
    if (mismatch) { progress.done(); warn(mismatch); }
    timer.lap('read');

    const bending = !a.flags.has('no-bending');
    // Interior voids are always filled; --fill-voids (or the project's dem.fillVoids) fills those at the edge too.
    const opts = { level, fillVoids: a.flags.has('fill-voids') ? 'all' as const : fillVoidsOf(project), bending };
    const prepared = prepareDeformation(dem, project, opts);
    timer.lap('prepare');
    progress.done();
    for (const w of prepared.warnings) warn(w);
    const points = prepared.dem.width * prepared.dem.height;
    progress.stage(
      `deforming ${count(points)} points × ${count(prepared.controlPoints.length)} handle${prepared.controlPoints.length === 1 ? '' : 's'}` +
        `${level > 0 ? ` (level ${level})` : ''}${prepared.filledVoids ? `, ${count(prepared.filledVoids)} voids filled` : ''}` +
        `${prepared.emptyVoids ? `, ${count(prepared.emptyVoids)} voids at the edge left empty` : ''}…`,
    );
    const deformThreads = threadsAsked ?? defaultDeformThreads(points, prepared.controlPoints, prepared.params, threads);
    if (threadsAsked === undefined && deformThreads > 1) startDeformWorkers(deformThreads);
    // deformForProject would prepare the same grid a second time.
    const deformed: DeformedProject = { ...prepared, displacement: await cliDeform(prepared.grid, prepared.controlPoints, prepared.params, deformThreads) };
    timer.lap('deform');
    // The displacement GeoTIFF holds the deformation as it is, so its strips start compressing on node:zlib's
    // threadpool now, while this thread analyses below; the file is written only once the checks pass. Whether it
    // declares a nodata value (some displacement is NaN) comes from the analysis' pass over the displacement.
    const extremes = displacementExtremes(deformed.grid, deformed.displacement, deformed.modelSpace);
    const compressing = format === 'displacement'
      ? writeGeoTiffAsync(displacementTiffOptions(deformed.dem, deformed.displacement, { voids: extremes.voids }), nodeDeflateAsync, STRIPS_IN_FLIGHT)
      : null;
    // Awaited below unless a check fails first; then only its result is dropped.
    compressing?.catch(() => {});
    // Fold-over of the exported level's local deformation: a warning whenever it folds, and the --report numbers.
    // The residuals (a few evaluations per handle) for the report, and with Prevent folds, where a handle can miss its
    // target, for the warning too.
    const preventFolds = deformed.params.preventFolds === true;
    const analysis = analyseDeformation(deformed.grid, deformed.displacement, deformed.modelSpace, project.handles, deformed.controlPoints, deformed.params,
      { residuals: reportPath !== undefined || preventFolds, extremes });
    const folded = foldWarning(analysis.folds, preventFolds);
    if (folded) { progress.done(); warn(folded); }
    const missed = analysis.residuals && missWarning(analysis.residuals, cellSize(deformed.grid.transform), preventFolds);
    if (missed) { progress.done(); warn(missed); }
    timer.lap('analyse');

    // The displacement GeoTIFF is the local deformation alone (docs/cli.md), so only the other formats bend.
    if (deformed.bending !== null && format !== 'displacement') progress.stage(`bending ${count(points)} points…`);
    const displacement = displacementFor(format, deformed, (x) => progress.fraction(x));
    timer.lap('bend');
    // Beyond float32 (a project's numbers out of range) the result is non-finite or empty: an error, not a file.
    checkExportResult(basename(projectPath), format, deformed.dem, deformed.grid, displacement, deformed.modelSpace,
      displacement === deformed.displacement ? extremes : undefined);
    progress.stage(`writing ${basename(out)} (${format})…`);
    // GeoTIFF strips compress on node:zlib's threadpool, several at once (src/node/codecs.ts).
    const result = compressing ? await compressing : await exportBytesAsync(format, {
      dem: deformed.dem,
      displacement,
      modelSpace: deformed.modelSpace,
      ...(texture ? { texture } : {}),
      ...(tileVertices !== undefined ? { tileVertices } : {}),
      extras: projectExtras(project, { level, generator: `berann ${version}`, bending }),
      onProgress: (x) => progress.fraction(x),
    }, nodeDeflateAsync);
    // Both files are written in full before either replaces anything: a report that cannot be written leaves the
    // output as it was (the catch below removes both temporary files).
    await output.write(result);
    timer.lap('write');
    if (reportOutput) {
      await reportOutput.write(new TextEncoder().encode(reportText({
        generator: `berann ${version}`,
        dem: { file: demPath, name: basename(demPath), sha256: demSha256 },
        project: { file: projectPath, name: project.name ?? null, demSha256: project.dem.sha256, handles: project.handles.length },
        output: { file: out, format, bytes: result.byteLength },
        level, grid: deformed.grid, params: deformed.params, preventFoldsFlag,
        fillVoids: opts.fillVoids, filledVoids: deformed.filledVoids, bending: deformed.bending !== null && format !== 'displacement',
        analysis, timings: timer,
      })));
    }
    output.commit();
    reportOutput?.commit();
    progress.done();
    if (!a.flags.has('quiet')) process.stderr.write(`wrote ${printable(out)} (${count(result.byteLength)} bytes)\n`);
    if (!a.flags.has('quiet') && reportPath !== undefined) process.stderr.write(`wrote ${printable(reportPath)} (report)\n`);
    return 0;
  } catch (e) {
    output.discard();
    reportOutput?.discard();
    progress.done();
    throw e;
  }
}
