// What makes a short `berann export` start fast (issue #11, docs/cli.md *Start-up*): the bundled CLI runs through
// V8's code cache, which its first export after a build writes beside the bundle, and it deforms on this thread beside
// threads − 1 workers. Neither may change a byte of the output.
import { beforeAll, describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { TILE_DEM, writeTileProject } from './cli-tile-project';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const cliDir = join(repo, 'dist', 'cli');
const dem = TILE_DEM;

const PRELOAD = `
const wt = require('node:worker_threads');
const fs = require('node:fs');
const Base = wt.Worker;
wt.Worker = class extends Base {
  constructor(path, ...rest) { fs.appendFileSync(process.env.BERANN_WORKER_LOG, 'worker\\n'); super(path, ...rest); }
};
require('node:module').syncBuiltinESMExports();
`;

let dir: string, project: string, preload: string;

beforeAll(() => {
  const b = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  if (b.status !== 0) throw new Error(`CLI build failed: ${b.stderr}`);
  dir = mkdtempSync(join(tmpdir(), 'berann-cli-startup-'));
  preload = join(dir, 'log-workers.cjs');
  writeFileSync(preload, PRELOAD);
  // The tile's extent (EPSG:3857 metres), and two handles dragged across it.
  const e = JSON.parse(run(['info', dem, '--json']).stdout).extent;
  project = join(dir, 'tile.json');
  writeTileProject(project, e);
}, 120_000);

/** Runs the bundle (dist/cli/berann.mjs, as bin/berann.js does, without its rebuild check). */
function run(argv: string[], env: Record<string, string> = {}, node: string[] = []) {
  const runner = join(dir, 'run.mjs');
  if (!existsSync(runner)) writeFileSync(runner, 'const { main } = await import(process.argv[2]);\nprocess.exitCode = await main(process.argv.slice(3));\n');
  const r = spawnSync(process.execPath, [...node, runner, pathToFileURL(join(cliDir, 'berann.mjs')).href, ...argv],
    { encoding: 'utf8', env: { ...process.env, ...env } });
  expect(r.status, r.stderr).toBe(0);
  return r;
}

function exportTo(name: string, extra: string[] = [], env: Record<string, string> = {}, node: string[] = []): Buffer {
  const out = join(dir, name);
  run(['export', dem, '--project', project, '--out', out, '--format', 'displacement', '--quiet', ...extra], env, node);
  return readFileSync(out);
}

/** The code caches of the current build: berann-<id>-<command>.cache, id from the loader. */
function caches(): string[] {
  const id = /berann-([0-9a-f]{16})-/.exec(readFileSync(join(cliDir, 'berann.mjs'), 'utf8'))?.[1];
  expect(id).toBeDefined();
  return readdirSync(cliDir).filter((f) => f.startsWith(`berann-${id}-`) && f.endsWith('.cache')).sort();
}

describe('the bundled CLI starts from a code cache', () => {
  it('writes one on the first export after a build, and gives the same bytes from it', () => {
    for (const f of caches()) rmSync(join(cliDir, f), { force: true });
    const first = exportTo('first.tif');
    const written = caches();
    expect(written.some((f) => f.endsWith('-export.cache'))).toBe(true);
    const cache = join(cliDir, written.find((f) => f.endsWith('-export.cache'))!);
    const bytes = readFileSync(cache);
    expect(bytes.length).toBeGreaterThan(10_000);
    const second = exportTo('second.tif');
    expect(second.equals(first)).toBe(true);
    // Accepted, so not written again.
    expect(readFileSync(cache).equals(bytes)).toBe(true);
  }, 120_000);

  it('ignores a damaged cache, compiles as without one and replaces it', () => {
    const reference = exportTo('reference.tif');
    const cache = join(cliDir, caches().find((f) => f.endsWith('-export.cache'))!);
    writeFileSync(cache, Buffer.alloc(4096, 0x5a));
    expect(exportTo('damaged.tif').equals(reference)).toBe(true);
    expect(readFileSync(cache).equals(Buffer.alloc(4096, 0x5a))).toBe(false);
    expect(exportTo('again.tif').equals(reference)).toBe(true);
  }, 120_000);
});

describe('the whole-grid deformation', () => {
  it('runs on this thread and threads − 1 workers, with the same bytes as on one thread', () => {
    const one = exportTo('one.tif', ['--threads', '1']);
    const log = join(dir, 'workers.log');
    for (const threads of [2, 3]) {
      writeFileSync(log, '');
      const many = exportTo(`threads-${threads}.tif`, ['--threads', String(threads)], { BERANN_WORKER_LOG: log }, ['--require', preload]);
      expect(many.equals(one)).toBe(true);
      expect(readFileSync(log, 'utf8').split('\n').filter((l) => l !== '')).toHaveLength(threads - 1);
    }
  }, 120_000);
});
