// The bundled CLI's loader (dist/cli/berann.mjs) starts compiling the deformation kernel from dist/cli/kernel.wasm
// before it loads the bundle, so that V8's optimizing compile overlaps the bundle's load (issue #11, docs/cli.md
// *Start-up*). The file must be the kernel the bundle embeds (V8 then shares the compilation), and without it, or
// with it damaged, an export compiles the embedded kernel as before: same bytes.
import { beforeAll, describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { TILE_DEM, writeTileProject } from './cli-tile-project';
import { KERNEL_WASM_BASE64 } from '../../src/core/deformation/kernel.wasm';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const dem = TILE_DEM;
let dir: string, cli: string, project: string;

beforeAll(() => {
  const b = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  if (b.status !== 0) throw new Error(`CLI build failed: ${b.stderr}`);
  dir = mkdtempSync(join(tmpdir(), 'berann-cli-kernel-'));
  // A copy of the build, so that removing or damaging its kernel.wasm touches no one else's CLI.
  cli = join(dir, 'cli');
  cpSync(join(repo, 'dist', 'cli'), cli, { recursive: true });
  writeFileSync(join(dir, 'run.mjs'), 'const { main } = await import(process.argv[2]);\nprocess.exitCode = await main(process.argv.slice(3));\n');
  const info = spawnSync(process.execPath, [join(dir, 'run.mjs'), pathToFileURL(join(cli, 'berann.mjs')).href, 'info', dem, '--json'], { encoding: 'utf8' });
  const e = JSON.parse(info.stdout).extent;
  project = join(dir, 'tile.json');
  writeTileProject(project, e);
}, 120_000);

function exportTo(name: string): Buffer {
  const out = join(dir, name);
  const r = spawnSync(process.execPath, [join(dir, 'run.mjs'), pathToFileURL(join(cli, 'berann.mjs')).href,
    'export', dem, '--project', project, '--out', out, '--format', 'displacement', '--threads', '2', '--quiet'], { encoding: 'utf8' });
  expect(r.status, r.stderr).toBe(0);
  expect(r.stderr).toBe('');
  return readFileSync(out);
}

describe('the loader compiles the kernel early', () => {
  it('from dist/cli/kernel.wasm, the very bytes of the kernel the bundle embeds', () => {
    expect(readFileSync(join(cli, 'kernel.wasm')).equals(Buffer.from(KERNEL_WASM_BASE64, 'base64'))).toBe(true);
    expect(readFileSync(join(cli, 'berann.mjs'), 'utf8')).toContain("new URL('./kernel.wasm', import.meta.url)");
  });

  it('gives the same file without kernel.wasm, or with it damaged', () => {
    const withIt = exportTo('with.tif');
    writeFileSync(join(cli, 'kernel.wasm'), Buffer.from('not a WASM module'));
    expect(exportTo('damaged.tif').equals(withIt)).toBe(true);
    rmSync(join(cli, 'kernel.wasm'));
    expect(exportTo('without.tif').equals(withIt)).toBe(true);
  }, 120_000);
});
