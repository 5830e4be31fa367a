// The bundled CLI deforms on worker threads running the bundled worker (dist/cli/deform-worker.mjs, from
// src/node/deform-worker.ts). Where the worker bundle is missing the CLI still runs, on one thread, with the same
// result: so only watching the threads it starts shows that the bundle finds its worker. A preload script wraps
// node:worker_threads' Worker and writes every worker's path to a file.
import { beforeAll, describe, expect, it } from 'vitest';
import { spawn, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const data = join(repo, '..', 'shared', 'data');
const bin = join(repo, 'bin', 'berann.js');
const workerBundle = join(repo, 'dist', 'cli', 'deform-worker.mjs');

const PRELOAD = `
const wt = require('node:worker_threads');
const fs = require('node:fs');
const { fileURLToPath } = require('node:url');
const Base = wt.Worker;
wt.Worker = class extends Base {
  constructor(path, ...rest) {
    fs.appendFileSync(process.env.BERANN_WORKER_LOG, String(path instanceof URL ? fileURLToPath(path) : path) + '\\n');
    super(path, ...rest);
  }
};
require('node:module').syncBuiltinESMExports();
`;

let dir: string, preload: string;

beforeAll(() => {
  const r = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`CLI build failed: ${r.stderr}`);
  dir = mkdtempSync(join(tmpdir(), 'berann-cli-worker-'));
  preload = join(dir, 'log-workers.cjs');
  writeFileSync(preload, PRELOAD);
}, 120_000);

/** Exports `dem` with one moved handle at its centre on 3 threads (this one and two workers for a whole grid); the
 *  paths of the workers the CLI started. */
async function workersOfExport(dem: string, extent: [number, number, number, number], extra: string[]): Promise<string[]> {
  const [west, south, east, north] = extent, x = (west + east) / 2, y = (south + north) / 2;
  const sha = createHash('sha256').update(readFileSync(dem)).digest('hex');
  const project = join(dir, `${basename(dem)}.json`);
  writeFileSync(project, JSON.stringify({
    format: 'berann-project', version: 1, dem: { name: basename(dem), sha256: sha, source: 'file' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [{ id: 'a', kind: 'point', from: [x, y, 1000], to: [x + 0.1 * (east - west), y, 1500] }],
  }));
  const log = join(dir, `${basename(dem)}.workers`);
  writeFileSync(log, '');
  const r = await new Promise<{ code: number | null; stderr: string }>((resolve, reject) => {
    const p = spawn(process.execPath, ['--require', preload, bin, 'export', dem, '--project', project,
      '--out', join(dir, `${basename(dem)}.out.tif`), '--format', 'displacement', '--threads', '3', '--quiet', ...extra],
    { cwd: repo, env: { ...process.env, BERANN_WORKER_LOG: log } });
    let stderr = '';
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stderr }));
  });
  expect(r.code, r.stderr).toBe(0);
  return readFileSync(log, 'utf8').split('\n').filter((l) => l !== '');
}

describe('the bundled CLI and its deformation worker', () => {
  it('is built beside the CLI bundle', () => {
    expect(existsSync(workerBundle)).toBe(true);
  });

  it('deforms a whole grid on worker threads running dist/cli/deform-worker.mjs', async () => {
    // The Terrarium tile's extent (EPSG:3857 metres) from `berann info`.
    const tile = join(data, 'test', 'fuji_srtm1_terrarium_10_906_404.png');
    const info = spawnSync(process.execPath, [bin, 'info', tile, '--json'], { cwd: repo, encoding: 'utf8' });
    const e = JSON.parse(info.stdout).extent;
    const workers = await workersOfExport(tile, [e.west, e.south, e.east, e.north], []);
    expect(workers.length).toBeGreaterThanOrEqual(2);
    for (const w of workers) expect(w).toBe(workerBundle);
  }, 120_000);

  it('deforms a streamed export (windows of rows) on the same worker', async () => {
    const dem = join(data, 'test', 'everest_srtm3_lzw.tif');
    const info = spawnSync(process.execPath, [bin, 'info', dem, '--json'], { cwd: repo, encoding: 'utf8' });
    const e = JSON.parse(info.stdout).extent;
    const workers = await workersOfExport(dem, [e.west, e.south, e.east, e.north], ['--window-rows', '256']);
    expect(workers.length).toBeGreaterThanOrEqual(2);
    for (const w of workers) expect(w).toBe(workerBundle);
  }, 120_000);
});
