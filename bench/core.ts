/**
 * The core benchmark (npm run bench → scripts/bench.mjs bundles and runs this): deformation throughput in
 * grid-point × handle pairs per second on 1025² points of the Fuji DEM × 64 handles, one thread and all threads,
 * the end-to-end `berann export` of the Fuji sample to GLB with the 71 handles of bench/fuji-71.json, and an
 * export's phases against the kernel alone (bench/export-phases.ts).
 * Writes bench/results/core.json and bench/results/core.md (`--phases`: only the phases, to bench/results/phases.*).
 */
import { readFileSync, writeFileSync, mkdirSync, existsSync, rmSync, mkdtempSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir, availableParallelism, loadavg, cpus } from 'node:os';
import { spawnSync } from 'node:child_process';
import { readDem } from '../src/core/readers';
import type { Dem } from '../src/core/dem';
import { modelSpaceFor } from '../src/core/model-space';
import { gridPointsFor } from '../src/core/deformation/grid';
import { deformGrid, kernelAvailable } from '../src/core/deformation/index';
import { deformGridParallel } from '../src/node/parallel-deform';
import { kernelStats } from '../src/core/deformation/kernel';
import { detectFoldOver } from '../src/core/foldover';
import type { DeformationParams } from '../src/core/deformation/params';
import type { ControlPoint } from '../src/core/handle';
import { makeFuji71 } from './fuji-71';
import { exportPhases, phasesMarkdown, type PhaseResult } from './export-phases';
import { codecs, codecsMarkdown } from './codecs';
import { bigExport, bigMarkdown, type BigResult } from './big-export';

const BARS = { idwPairsPerSecond: 1e9, mlsPairsPerSecond: 6e8, fujiExportSeconds: 3 };
const SIZE = 1025, HANDLES = 64, RUNS = 9, EXPORT_RUNS = 3, FOLD_RUNS = 3;

const median = (a: number[]) => { const s = [...a].sort((x, y) => x - y); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };

function crop(dem: Dem, c0: number, r0: number, w: number, h: number): Dem {
  const el = new Float32Array(w * h);
  for (let r = 0; r < h; r++) el.set(dem.elevations.subarray((r0 + r) * dem.width + c0, (r0 + r) * dem.width + c0 + w), r * w);
  const t = dem.georef.transform;
  return { ...dem, width: w, height: h, elevations: el, georef: { ...dem.georef, transform: [t[0] + c0 * t[1], t[1], t[2], t[3] + r0 * t[5], t[4], t[5]] } };
}

interface Timing { wallMs: number[]; cpuMs: number[]; medianWallMs: number; medianCpuMs: number; pairsPerSecond: number; pairsPerCpuSecond: number; fixedUp: number }

/** Times every case RUNS times in interleaved rounds (case 1, case 2, …, then again), so that a slow spell of this
 *  shared machine falls on all cases alike instead of on whichever ran at that moment. */
async function timeInterleaved<K extends string>(cases: Record<K, () => unknown | Promise<unknown>>, pairs: number, runs = RUNS): Promise<Record<K, Timing>> {
  const keys = Object.keys(cases) as K[];
  for (const k of keys) await cases[k](); // warm-up: compiles and tiers up the kernel, starts the worker pool
  const wallMs = {} as Record<K, number[]>, cpuMs = {} as Record<K, number[]>, flagged = {} as Record<K, number>;
  for (const k of keys) { wallMs[k] = []; cpuMs[k] = []; flagged[k] = 0; }
  for (let i = 0; i < runs; i++) {
    for (const k of keys) {
      kernelStats.flagged = 0;
      const c0 = process.cpuUsage(), t0 = performance.now();
      await cases[k]();
      wallMs[k].push(performance.now() - t0);
      const c = process.cpuUsage(c0);
      cpuMs[k].push((c.user + c.system) / 1000);
      flagged[k] += kernelStats.flagged;
    }
  }
  const out = {} as Record<K, Timing>;
  for (const k of keys) {
    const medianWallMs = median(wallMs[k]), medianCpuMs = median(cpuMs[k]);
    out[k] = { wallMs: wallMs[k], cpuMs: cpuMs[k], medianWallMs, medianCpuMs, pairsPerSecond: pairs / (medianWallMs / 1000),
      pairsPerCpuSecond: pairs / (medianCpuMs / 1000), fixedUp: flagged[k] / runs };
  }
  return out;
}

interface ExportResult { available: boolean; error?: string; wallMs?: number[]; medianSeconds?: number; maxRssMiB?: number | null; glbBytes?: number }

function exportFuji(repo: string, tif: string, project: string): ExportResult {
  const dir = mkdtempSync(join(tmpdir(), 'berann-bench-'));
  const out = join(dir, 'fuji.glb');
  const timeBin = existsSync('/usr/bin/time') ? '/usr/bin/time' : null;
  const args = [join(repo, 'bin/berann.js'), 'export', tif, '--project', project, '--out', out, '--quiet'];
  const wallMs: number[] = [], rss: number[] = [];
  try {
    // Build the CLI bundle first (bin/berann.js does it when sources changed), so that no run pays for it.
    spawnSync(process.execPath, [join(repo, 'bin/berann.js'), '--version'], { cwd: repo, encoding: 'utf8' });
    for (let i = 0; i < EXPORT_RUNS; i++) {
      rmSync(out, { force: true });
      const t0 = performance.now();
      const r = timeBin
        ? spawnSync(timeBin, ['-f', 'BERANN_MAXRSS_KB=%M', process.execPath, ...args], { cwd: repo, encoding: 'utf8', env: { ...process.env, BERANN_REPORT_RSS: '1' } })
        : spawnSync(process.execPath, args, { cwd: repo, encoding: 'utf8', env: { ...process.env, BERANN_REPORT_RSS: '1' } });
      const ms = performance.now() - t0;
      if (r.status !== 0 || !existsSync(out)) {
        const msg = (r.stderr || r.stdout || String(r.error ?? '')).replace(/BERANN_MAXRSS_KB=\d+/, '').trim().split('\n').slice(-6).join('\n');
        return { available: false, error: `berann export exited with ${r.status}: ${msg || 'no output file'}` };
      }
      wallMs.push(ms);
      const m = /BERANN_MAXRSS_KB=(\d+)/.exec(r.stderr) ?? /maxRSS[^\d]*(\d+)/i.exec(r.stderr);
      if (m) rss.push(Number(m[1]));
    }
    return { available: true, wallMs, medianSeconds: median(wallMs) / 1000, maxRssMiB: rss.length ? Math.max(...rss) / 1024 : null, glbBytes: readFileSync(out).length };
  } catch (e) {
    return { available: false, error: e instanceof Error ? e.message : String(e) };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

function runPhases(repo: string, cliBin?: string): Promise<PhaseResult> {
  console.log('export phases: berann export utm32n-1024.tif (1024², float32 Deflate) --format displacement, 64 MLS handles');
  return exportPhases(repo, cliBin !== undefined ? { cliBin } : {}).then((p) => {
    console.log(`  median ${p.medianWallMs.toFixed(0)} ms whole (CPU ${p.medianCpuMs?.toFixed(0) ?? '?'} ms; node -e 0 ${p.nodeStartMs.toFixed(0)} ms), phases ${JSON.stringify(p.phasesMs)}, kernel alone ${p.kernelMs.toFixed(0)} ms, whole / kernel ${p.ratio.toFixed(2)}×, whole / native crate ${p.overNative[1].toFixed(2)}–${p.overNative[0].toFixed(2)}× (goal ≤ 0.6×)`);
    console.log('medianMs' in p.native
      ? `  native crate measured here ${p.native.medianMs.toFixed(0)} ms (mean displacement ${p.native.meanDisplacement.toFixed(2)} m, kernel ${p.kernelMeanDisplacement.toFixed(2)} m): whole / native ${p.overMeasuredNative!.toFixed(2)}×`
      : `  native crate not measured: ${p.native.skipped}`);
    return p;
  });
}

async function runBig(repo: string): Promise<BigResult> {
  console.log('big export: the UTM sample upsampled 14× (282,707,460 cells) --format displacement, 64 MLS handles (minutes)…');
  const b = await bigExport(repo);
  console.log(`  ${(b.wallMs / 1000).toFixed(1)} s whole, phases ${JSON.stringify(b.phasesMs)}, max RSS ${b.maxRssMiB?.toFixed(0) ?? '?'} MiB, ${b.nsPerCell.toFixed(0)} ns/cell`);
  return b;
}

const nsPerCell = (p: PhaseResult) => (p.medianWallMs * 1e6) / p.dem.cells;

export async function main(repo: string, opts: { makeFuji?: boolean; phasesOnly?: boolean; big?: boolean; cliBin?: string } = {}): Promise<number> {
  if (opts.phasesOnly) {
    const p = await runPhases(repo, opts.cliBin);
    const c = await codecs(repo);
    console.log(codecsMarkdown(c));
    const big = opts.big ? await runBig(repo) : null;
    mkdirSync(join(repo, 'bench', 'results'), { recursive: true });
    const head = `${new Date().toISOString()} · Node ${process.version} · ${cpus()[0]?.model ?? 'unknown'} · ${availableParallelism()} threads · load average ${loadavg()[0].toFixed(1)} at the end`;
    writeFileSync(join(repo, 'bench', 'results', 'phases.json'), JSON.stringify({ date: new Date().toISOString(), cpu: cpus()[0]?.model, cores: availableParallelism(), phases: p, codecs: c, big }, null, 2) + '\n');
    writeFileSync(join(repo, 'bench', 'results', 'phases.md'), `# Export phases\n\n${head}\n\n${phasesMarkdown(p)}\n${codecsMarkdown(c)}${big ? `\n${bigMarkdown(big, nsPerCell(p))}` : ''}`);
    console.log('wrote bench/results/phases.json and phases.md');
    return 0;
  }
  const tif = join(repo, '..', 'shared', 'data', 'samples', 'fuji_srtm1_cog.tif');
  const project = join(repo, 'bench', 'fuji-71.json');
  if (opts.makeFuji || !existsSync(project)) { await makeFuji71(tif, project); console.log(`wrote ${project}`); }

  const full = await readDem(new Uint8Array(readFileSync(tif)), { name: 'fuji_srtm1_cog.tif' });
  const dem = crop(full, 300, 200, SIZE, SIZE);
  const grid = gridPointsFor(dem, modelSpaceFor(dem));
  let s = 64;
  const rnd = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
  const a = grid.transform;
  const cps: ControlPoint[] = [];
  for (let i = 0; i < HANDLES; i++) {
    const col = rnd() * (SIZE - 1), row = rnd() * (SIZE - 1);
    const z = grid.elevations[Math.round(row) * SIZE + Math.round(col)];
    const p: [number, number, number] = [a[0] + col * a[1], a[3] + row * a[5], z === z ? z : 0];
    const moved = i % 4 !== 0;
    const q: [number, number, number] = moved ? [p[0] + (rnd() - 0.5) * 2000, p[1] + (rnd() - 0.5) * 2000, p[2] + (rnd() - 0.5) * 500] : [...p];
    cps.push({ kind: 'point', p, q, radius: 0, strength: 0 });
  }
  const pairs = SIZE * SIZE * HANDLES;
  const threads = availableParallelism();
  const idw: DeformationParams = { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null };
  const mls: DeformationParams = { ...idw, method: 'mls' };
  const load0 = loadavg()[0];
  console.log(`throughput: ${SIZE}² points × ${HANDLES} handles, ${RUNS} runs each (kernel: ${kernelAvailable() ? 'WASM SIMD' : 'reference'})`);
  // One thread and all threads in separate groups: the parallel runs' shared buffers would otherwise put their
  // garbage collection into the single-thread timings.
  const r = {
    ...await timeInterleaved({ idw1: () => deformGrid(grid, cps, idw), mls1: () => deformGrid(grid, cps, mls) }, pairs),
    ...await timeInterleaved({
      idwN: () => deformGridParallel(grid, cps, idw, threads), mlsN: () => deformGridParallel(grid, cps, mls, threads),
    }, pairs),
  };
  // Prevent folds: the paper's test, a range turned by 55° with six handles (and six unmoved counterweights around
  // it), on a 513² crop; plain against fold-free, IDW t = 3 and MLS. Fewer runs: the fold-free case takes seconds.
  const small = gridPointsFor(crop(full, 500, 400, 513, 513), modelSpaceFor(crop(full, 500, 400, 513, 513)));
  const turn: ControlPoint[] = [];
  for (let i = 0; i < 6; i++) {
    const t = (i * Math.PI) / 3 + 0.2, u = t + (55 * Math.PI) / 180, o = t + 0.5, R = 3000;
    const at = (ang: number, r: number): [number, number, number] => [r * Math.cos(ang), r * Math.sin(ang), 1500];
    turn.push({ kind: 'point', p: at(t, R), q: at(u, R), radius: 0, strength: 0 });
    turn.push({ kind: 'point', p: at(o, 2.2 * R), q: at(o, 2.2 * R), radius: 0, strength: 0 });
  }
  const idw3: DeformationParams = { ...idw, exponent: 3 };
  const foldPairs = small.width * small.height * turn.length;
  const fold = await timeInterleaved({
    plainIdw: () => deformGrid(small, turn, idw3), freeIdw: () => deformGrid(small, turn, { ...idw3, preventFolds: true }),
    plainMls: () => deformGrid(small, turn, mls), freeMls: () => deformGrid(small, turn, { ...mls, preventFolds: true }),
  }, foldPairs, FOLD_RUNS);
  const foldInfo = {
    grid: { width: small.width, height: small.height, handles: turn.length },
    idw: { steps: deformGrid(small, turn, { ...idw3, preventFolds: true }).steps, costRatio: fold.freeIdw.medianWallMs / fold.plainIdw.medianWallMs,
      foldedPlain: detectFoldOver(small, deformGrid(small, turn, idw3)).foldedCells,
      foldedFree: detectFoldOver(small, deformGrid(small, turn, { ...idw3, preventFolds: true })).foldedCells },
    mls: { steps: deformGrid(small, turn, { ...mls, preventFolds: true }).steps, costRatio: fold.freeMls.medianWallMs / fold.plainMls.medianWallMs,
      foldedPlain: detectFoldOver(small, deformGrid(small, turn, mls)).foldedCells,
      foldedFree: detectFoldOver(small, deformGrid(small, turn, { ...mls, preventFolds: true })).foldedCells },
  };
  console.log(`prevent folds (55° turn, ${small.width}², ${turn.length} handles): IDW t=3 ${foldInfo.idw.costRatio.toFixed(1)}× plain (K = ${foldInfo.idw.steps}, folded ${foldInfo.idw.foldedPlain} → ${foldInfo.idw.foldedFree}), MLS ${foldInfo.mls.costRatio.toFixed(1)}× (K = ${foldInfo.mls.steps}, folded ${foldInfo.mls.foldedPlain} → ${foldInfo.mls.foldedFree})`);
  for (const [k, v] of Object.entries(r)) console.log(`  ${k}: median ${v.medianWallMs.toFixed(1)} ms wall (${(v.pairsPerSecond / 1e9).toFixed(3)} G pairs/s), ${v.medianCpuMs.toFixed(1)} ms CPU`);
  console.log('export: berann export fuji_srtm1_cog.tif --project bench/fuji-71.json → GLB');
  const exp = exportFuji(repo, tif, project);
  console.log(exp.available ? `  median ${exp.medianSeconds!.toFixed(2)} s, max RSS ${exp.maxRssMiB?.toFixed(0) ?? '?'} MiB` : `  not available: ${exp.error}`);
  const phases = await runPhases(repo, opts.cliBin);
  const codec = await codecs(repo);
  console.log(codecsMarkdown(codec));
  const big = opts.big === false ? null : await runBig(repo);
  const load1 = loadavg()[0];

  // The bars are judged on wall time; on a shared machine the CPU-time figure (this thread's own time) is given too.
  const bars = [
    { bar: 'IDW ≥ 1e9 pairs/s, one thread', value: r.idw1.pairsPerSecond, pass: r.idw1.pairsPerSecond >= BARS.idwPairsPerSecond,
      cpuValue: r.idw1.pairsPerCpuSecond, cpuPass: r.idw1.pairsPerCpuSecond >= BARS.idwPairsPerSecond },
    { bar: 'rigid MLS ≥ 6e8 pairs/s, one thread', value: r.mls1.pairsPerSecond, pass: r.mls1.pairsPerSecond >= BARS.mlsPairsPerSecond,
      cpuValue: r.mls1.pairsPerCpuSecond, cpuPass: r.mls1.pairsPerCpuSecond >= BARS.mlsPairsPerSecond },
    { bar: 'Fuji export to GLB < 3 s', value: exp.medianSeconds ?? null, pass: exp.available ? exp.medianSeconds! < BARS.fujiExportSeconds : null,
      cpuValue: null, cpuPass: null },
  ];
  const result = {
    date: new Date().toISOString(), node: process.version, cpu: cpus()[0]?.model ?? 'unknown', cores: threads,
    loadAverage: { before: load0, after: load1 },
    grid: { width: SIZE, height: SIZE, handles: HANDLES, pairs }, kernel: kernelAvailable() ? 'wasm-simd' : 'reference',
    throughput: r, fujiExport: exp, bars, preventFolds: { ...foldInfo, timings: fold }, exportPhases: phases, codecs: codec, bigExport: big,
  };
  mkdirSync(join(repo, 'bench', 'results'), { recursive: true });
  writeFileSync(join(repo, 'bench', 'results', 'core.json'), JSON.stringify(result, null, 2) + '\n');
  const g = (x: number) => (x / 1e9).toFixed(3);
  const md = `# Core benchmark

${result.date} · Node ${result.node} · ${result.cpu} · ${threads} threads · load average ${load0.toFixed(1)} → ${load1.toFixed(1)}

Deformation of ${SIZE}² = ${(SIZE * SIZE).toLocaleString('en')} grid points of the Fuji DEM × ${HANDLES} point handles
(48 moved, 16 counterweights), exponent 2 / α = 1, no influence radius; median of ${RUNS} runs after a warm-up,
the cases interleaved run by run.
Pairs/s = grid points × handles / median wall time. CPU time is given because this machine is shared.

| case | median wall | G pairs/s | median CPU | G pairs/CPU-s |
|---|---|---|---|---|
| IDW, 1 thread | ${r.idw1.medianWallMs.toFixed(1)} ms | ${g(r.idw1.pairsPerSecond)} | ${r.idw1.medianCpuMs.toFixed(1)} ms | ${g(r.idw1.pairsPerCpuSecond)} |
| rigid MLS, 1 thread | ${r.mls1.medianWallMs.toFixed(1)} ms | ${g(r.mls1.pairsPerSecond)} | ${r.mls1.medianCpuMs.toFixed(1)} ms | ${g(r.mls1.pairsPerCpuSecond)} |
| IDW, ${threads} threads | ${r.idwN.medianWallMs.toFixed(1)} ms | ${g(r.idwN.pairsPerSecond)} | — | — |
| rigid MLS, ${threads} threads | ${r.mlsN.medianWallMs.toFixed(1)} ms | ${g(r.mlsN.pairsPerSecond)} | — | — |

Prevent folds (\`deformation.preventFolds\`), the paper's test: six handles turning a range by 55° (six unmoved
counterweights around it) on a ${small.width}² crop, median of ${FOLD_RUNS} runs, single thread:

| method | plain | fold-free | cost | steps K | folded cells plain → fold-free |
|---|---|---|---|---|---|
| IDW t = 3 | ${fold.plainIdw.medianWallMs.toFixed(1)} ms | ${fold.freeIdw.medianWallMs.toFixed(0)} ms | ${foldInfo.idw.costRatio.toFixed(1)}× | ${foldInfo.idw.steps} | ${foldInfo.idw.foldedPlain} → ${foldInfo.idw.foldedFree} |
| rigid MLS | ${fold.plainMls.medianWallMs.toFixed(1)} ms | ${fold.freeMls.medianWallMs.toFixed(0)} ms | ${foldInfo.mls.costRatio.toFixed(1)}× | ${foldInfo.mls.steps} | ${foldInfo.mls.foldedPlain} → ${foldInfo.mls.foldedFree} |

Fuji export (\`berann export fuji_srtm1_cog.tif --project bench/fuji-71.json --out x.glb\`, 1712 × 1425, 71 handles):
${exp.available ? `median ${exp.medianSeconds!.toFixed(2)} s of ${EXPORT_RUNS} runs (${exp.wallMs!.map((m) => (m / 1000).toFixed(2)).join(', ')} s), peak memory ${exp.maxRssMiB != null ? `${exp.maxRssMiB.toFixed(0)} MiB (maxRSS)` : 'not reported'}, GLB ${(exp.glbBytes! / 2 ** 20).toFixed(1)} MiB.` : `not available — ${exp.error}`}

${phasesMarkdown(phases)}
${codecsMarkdown(codec)}
${big ? `${bigMarkdown(big, nsPerCell(phases))}\n` : ''}| bar | measured (wall) | result | per CPU-second of this thread | result |
|---|---|---|---|---|
${bars.map((b) => `| ${b.bar} | ${b.value === null ? 'n/a' : b.bar.startsWith('Fuji') ? `${b.value.toFixed(2)} s` : b.value.toExponential(2)} | ${b.pass === null ? 'not available' : b.pass ? 'pass' : 'FAIL'} | ${b.cpuValue === null ? '—' : b.cpuValue.toExponential(2)} | ${b.cpuPass === null ? '—' : b.cpuPass ? 'pass' : 'FAIL'} |`).join('\n')}

${load0 > threads ? `The load average (${load0.toFixed(1)}) exceeded the ${threads} cores: other processes shared them, so wall times are inflated; the CPU-time column is the better guide to the kernel's speed.\n` : ''}`;
  writeFileSync(join(repo, 'bench', 'results', 'core.md'), md);
  console.log(`wrote bench/results/core.json and core.md`);
  return 0;
}
