/**
 * The whole `berann export`, phase by phase, against the deformation kernel alone (issue #11, item 4): a ~1M-cell
 * DEM to `--format displacement` with 64 MLS handles. The DEM is the UTM sample cropped to 1024² and re-saved as
 * float32 Deflate with the floating-point predictor (what GDAL writes for a float DEM), so that reading it costs an
 * inflate as a real input does; it and its project are generated into a temporary folder, never committed.
 *
 * Each run is a fresh CLI process (start-up, module compile and worker start included, as a user sees it); the
 * phases come from its --report, its CPU time from /usr/bin/time where there is one. The kernel alone is deformGrid
 * on one thread, in this process, on the same grid. Node's own start-up (`node -e 0`, in the same environment) is
 * timed beside it, since no change to Berann can go below it.
 *
 * The goal (issue #11): the whole export within 0.6× of what the native Rust crate `moving-least-squares` takes to
 * compute the same deformation alone, on one thread, on the same machine: 0.5–0.9 s, so 0.30–0.54 s.
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { tmpdir } from 'node:os';
import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { readDem } from '../src/core/readers';
import type { Dem } from '../src/core/dem';
import { writeGeoTiff } from '../src/core/export/geotiff-writer';
import { parseProject } from '../src/core/project';
import { prepareDeformation } from '../src/core/pipeline';
import { deformGrid, preloadKernel } from '../src/core/deformation/index';
import { nativeBaseline, type NativeBaseline } from './native-baseline';

const SIDE = 1024, HANDLES = 64;
export const PHASE_RUNS = 7, KERNEL_RUNS = 7;
/** The native crate's compute alone for this case, seconds (measured for issue #11), and the goal's factor. */
export const NATIVE_CRATE_S: readonly [number, number] = [0.5, 0.9];
export const NATIVE_GOAL = 0.6;
const TIME = '/usr/bin/time';

const median = (a: number[]) => { const s = [...a].sort((x, y) => x - y); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };

export interface PhaseResult {
  dem: { file: string; width: number; height: number; cells: number; bytes: number };
  handles: number;
  runs: number;
  /** Wall time of each whole CLI process, ms. */
  wallMs: number[];
  medianWallMs: number;
  /** CPU time (user + system, all threads) of each process, ms; empty without /usr/bin/time. */
  cpuMs: number[];
  medianCpuMs: number | null;
  /** `node -e 0` in the same environment, median wall ms: the floor under any CLI run. */
  nodeStartMs: number;
  /** The median whole over the native crate's compute alone (NATIVE_CRATE_S), for its fast and slow end. */
  overNative: [number, number];
  /** The native crate measured here on the same grid and handles (bench/native-baseline.ts), or why it was not. */
  native: NativeBaseline | { skipped: string };
  /** The median whole over the measured native crate's median; null when it was not measured. */
  overMeasuredNative: number | null;
  /** The kernel's mean horizontal displacement, m (the native crate's should agree: the same case). */
  kernelMeanDisplacement: number;
  /** Median of each phase over the runs (the CLI's --report timingsMs), ms. */
  phasesMs: Record<string, number>;
  /** deformGrid alone, one thread, median of KERNEL_RUNS, ms. */
  kernelMs: number;
  /** The whole export (median wall) over the kernel alone. */
  ratio: number;
  outputBytes: number;
}

function crop(dem: Dem, c0: number, r0: number, w: number, h: number): Dem {
  const el = new Float32Array(w * h);
  for (let r = 0; r < h; r++) el.set(dem.elevations.subarray((r0 + r) * dem.width + c0, (r0 + r) * dem.width + c0 + w), r * w);
  const t = dem.georef.transform;
  return { ...dem, width: w, height: h, elevations: el, georef: { ...dem.georef, transform: [t[0] + c0 * t[1], t[1], t[2], t[3] + r0 * t[5], t[4], t[5]] } };
}

/** The benchmark's DEM and project in `dir`; deterministic (seeded), so every run and machine measures the same. */
export async function makePhaseInputs(repo: string, dir: string): Promise<{ tif: string; project: string; dem: Dem }> {
  const src = join(repo, '..', 'shared', 'data', 'test', 'srtm3_N00E010_utm32n.tif');
  const full = await readDem(new Uint8Array(readFileSync(src)), { name: 'srtm3_N00E010_utm32n.tif' });
  const dem = crop(full, 90, 86, SIDE, SIDE);
  const bytes = writeGeoTiff({ width: SIDE, height: SIDE, bands: [dem.elevations], georef: dem.georef, nodata: -32768, level: 6 });
  const tif = join(dir, 'utm32n-1024.tif');
  writeFileSync(tif, bytes);
  const t = dem.georef.transform;
  let s = 64;
  const rnd = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
  const handles: unknown[] = [];
  for (let i = 0; i < HANDLES; i++) {
    const col = 40 + rnd() * (SIDE - 80), row = 40 + rnd() * (SIDE - 80);
    const X = Math.round((t[0] + col * t[1]) * 10) / 10, Y = Math.round((t[3] + row * t[5]) * 10) / 10;
    const z0 = dem.elevations[Math.floor(row) * SIDE + Math.floor(col)];
    const z = z0 === z0 ? Math.round(z0) : 0;
    // Three in four moved by up to ±2 km and ±250 m, the rest counterweights, as in the core benchmark.
    const to = i % 4 === 0 ? [X, Y, z] : [Math.round(X + (rnd() - 0.5) * 4000), Math.round(Y + (rnd() - 0.5) * 4000), Math.round(z + (rnd() - 0.5) * 500)];
    handles.push({ id: `h${i + 1}`, kind: 'point', from: [X, Y, z], to });
  }
  const project = join(dir, 'utm32n-64-mls.json');
  writeFileSync(project, JSON.stringify({
    format: 'berann-project', version: 1, name: `UTM 32N, ${HANDLES} MLS handles (export phases benchmark)`,
    dem: { name: 'utm32n-1024.tif', sha256: createHash('sha256').update(bytes).digest('hex'), source: 'file' },
    deformation: { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null },
    handles,
  }, null, 2));
  return { tif, project, dem: await readDem(bytes, { name: 'utm32n-1024.tif' }) };
}

/** Node arguments that run the CLI bundle beside `bin` (bin/berann.js → dist/cli/berann.mjs) with `argv`, through a
 *  small runner written to `dir` (not `node -e`: the deformation's worker threads inherit the execArgv). */
export function cliArgs(bin: string, argv: string[], dir: string): string[] {
  const runner = join(dir, 'run-cli.mjs');
  if (!existsSync(runner)) writeFileSync(runner, 'const { main } = await import(process.argv[2]);\nprocess.exitCode = await main(process.argv.slice(3));\n');
  return [runner, pathToFileURL(join(dirname(bin), '..', 'dist', 'cli', 'berann.mjs')).href, ...argv];
}

/** `cliBin` is the script to run (default the repository's bin/berann.js; another checkout's to compare). */
export async function exportPhases(repo: string, opts: { cliBin?: string; runs?: number } = {}): Promise<PhaseResult> {
  const runs = opts.runs ?? PHASE_RUNS;
  const bin = opts.cliBin ?? join(repo, 'bin', 'berann.js');
  const dir = mkdtempSync(join(tmpdir(), 'berann-phases-'));
  try {
    const { tif, project, dem } = await makePhaseInputs(repo, dir);
    const out = join(dir, 'displacement.tif'), report = join(dir, 'report.json');
    // Builds the CLI bundle when sources changed, then runs the bundle itself: bin/berann.js would rebuild it in a
    // timed run whenever anything under src/ changed meanwhile.
    spawnSync(process.execPath, [bin, '--version'], { encoding: 'utf8' });
    const args = cliArgs(bin, ['export', tif, '--project', project, '--out', out, '--format', 'displacement', '--report', report, '--quiet'], dir);
    const timed = existsSync(TIME);
    const spawnCli = (argv: string[]) => (timed
      ? spawnSync(TIME, ['-f', 'cpu %U %S', process.execPath, ...argv], { encoding: 'utf8' })
      : spawnSync(process.execPath, argv, { encoding: 'utf8' }));
    // One untimed run first: the CLI writes its code cache on the first export after a build (scripts/build-cli.mjs).
    spawnCli(args);
    const wallMs: number[] = [], cpuMs: number[] = [], nodeMs: number[] = [], phases: Record<string, number[]> = {};
    for (let i = 0; i < runs; i++) {
      rmSync(out, { force: true });
      const t0 = performance.now();
      const r = spawnCli(args);
      const ms = performance.now() - t0;
      if (r.status !== 0 || !existsSync(out)) throw new Error(`berann export exited with ${r.status}: ${(r.stderr || '').trim().split('\n').slice(-4).join(' ')}`);
      wallMs.push(ms);
      const cpu = /cpu ([\d.]+) ([\d.]+)\s*$/.exec(r.stderr || '');
      if (cpu) cpuMs.push((Number(cpu[1]) + Number(cpu[2])) * 1000);
      const t = JSON.parse(readFileSync(report, 'utf8')).timingsMs as Record<string, number>;
      for (const [k, v] of Object.entries(t)) (phases[k] ??= []).push(v);
      const t1 = performance.now();
      spawnSync(process.execPath, ['-e', '0']);
      nodeMs.push(performance.now() - t1);
    }
    const phasesMs: Record<string, number> = {};
    for (const [k, v] of Object.entries(phases)) phasesMs[k] = median(v);

    const p = prepareDeformation(dem, parseProject(readFileSync(project, 'utf8'), 'utm32n-64-mls.json'));
    await preloadKernel();
    deformGrid(p.grid, p.controlPoints, p.params); // warm-up
    const k: number[] = [];
    for (let i = 0; i < KERNEL_RUNS; i++) {
      const t0 = performance.now();
      deformGrid(p.grid, p.controlPoints, p.params);
      k.push(performance.now() - t0);
    }
    const kernelMs = median(k), medianWallMs = median(wallMs);
    const d = deformGrid(p.grid, p.controlPoints, p.params);
    let sum = 0, n = 0;
    for (let i = 0; i < d.dx.length; i++) if (d.dx[i] === d.dx[i]) { sum += Math.hypot(d.dx[i], d.dy[i]); n++; }
    const measured = nativeBaseline(repo, p.grid, p.controlPoints, KERNEL_RUNS);
    const native = typeof measured === 'string' ? { skipped: measured } : measured;
    return {
      dem: { file: 'srtm3_N00E010_utm32n.tif cropped to 1024², float32 Deflate + predictor 3', width: SIDE, height: SIDE, cells: SIDE * SIDE, bytes: readFileSync(tif).length },
      handles: HANDLES, runs, wallMs, medianWallMs, cpuMs, medianCpuMs: cpuMs.length ? median(cpuMs) : null, nodeStartMs: median(nodeMs),
      overNative: [medianWallMs / (1000 * NATIVE_CRATE_S[0]), medianWallMs / (1000 * NATIVE_CRATE_S[1])],
      native, overMeasuredNative: 'medianMs' in native ? medianWallMs / native.medianMs : null, kernelMeanDisplacement: sum / n,
      phasesMs, kernelMs, ratio: medianWallMs / kernelMs, outputBytes: readFileSync(out).length,
    };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

export function phasesMarkdown(r: PhaseResult): string {
  const ms = (v: number | undefined | null) => (v === undefined || v === null ? '—' : `${v.toFixed(0)} ms`);
  const p = r.phasesMs;
  const inside = p.total ?? 0;
  const [lo, hi] = NATIVE_CRATE_S;
  return `Export phases (\`berann export … --format displacement\`, ${r.dem.width} × ${r.dem.height} = ${r.dem.cells.toLocaleString('en')} cells of
${r.dem.file} (${(r.dem.bytes / 2 ** 20).toFixed(1)} MiB), ${r.handles} MLS point handles; median of ${r.runs} fresh CLI processes):

| whole process (CPU) | read | prepare | deform | analyse | write | start-up and exit (whole − phases) | of which \`node -e 0\` | kernel alone, 1 thread | whole / kernel | whole / native crate (${lo}–${hi} s) |
|---|---|---|---|---|---|---|---|---|---|---|
| ${ms(r.medianWallMs)} (${ms(r.medianCpuMs)}) | ${ms(p.read)} | ${ms(p.prepare)} | ${ms(p.deform)} | ${ms(p.analyse)} | ${ms(p.write)} | ${ms(r.medianWallMs - inside)} | ${ms(r.nodeStartMs)} | ${ms(r.kernelMs)} | ${r.ratio.toFixed(2)}× | ${r.overNative[1].toFixed(2)}–${r.overNative[0].toFixed(2)}× (goal ≤ ${NATIVE_GOAL}×) |

"read" includes inflating the input, "write" the Deflate of the ${(r.outputBytes / 2 ** 20).toFixed(1)} MiB output and writing
it (its strips start compressing during "analyse"); "deform" runs on this thread and the workers, so it can be below the
one-thread kernel.

${'medianMs' in r.native
    ? `The native crate measured here (bench/native, \`moving_least_squares::deform_rigid\`, one thread, median of ${r.native.ms.length}): **${r.native.medianMs.toFixed(0)} ms**, so the whole export is **${r.overMeasuredNative!.toFixed(2)}×** it (goal ≤ ${NATIVE_GOAL}×); mean displacement ${r.native.meanDisplacement.toFixed(2)} m against the kernel's ${r.kernelMeanDisplacement.toFixed(2)} m.`
    : `The native crate was not measured (${r.native.skipped}); the ratio above uses the issue's ${lo}–${hi} s.`}
`;
}
