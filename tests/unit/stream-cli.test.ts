/** The CLI's choices for a DEM beyond the app's 4096²: a GLB glTF cannot hold is refused before anything is read. */
import { describe, it, expect, beforeAll, afterAll } from 'vitest';
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const bin = join(repo, 'bin', 'berann.js');

function berann(args: string[], cwd: string): Promise<{ code: number | null; stderr: string; ms: number }> {
  return new Promise((resolve, reject) => {
    const t0 = Date.now();
    const p = spawn(process.execPath, [bin, ...args], { cwd, env: { ...process.env, BERANN_DEBUG: '' } });
    let stderr = '';
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stderr, ms: Date.now() - t0 }));
  });
}

/** A sparse float32 GeoTIFF of w × h cells in 512² tiles without data (byte count 0: GDAL's empty blocks): a header
 *  that declares a huge grid in a few kilobytes. */
function sparseTiff(w: number, h: number): Uint8Array {
  const tiles = Math.ceil(w / 512) * Math.ceil(h / 512);
  const entries: Array<[number, number, number[]]> = [ // tag, type (3 SHORT, 4 LONG), values
    [256, 4, [w]], [257, 4, [h]], [258, 3, [32]], [259, 3, [1]], [262, 3, [1]], [277, 3, [1]],
    [322, 4, [512]], [323, 4, [512]], [324, 4, new Array(tiles).fill(0)], [325, 4, new Array(tiles).fill(0)], [339, 3, [3]],
  ];
  const ifdSize = 2 + entries.length * 12 + 4;
  const extra = entries.reduce((n, [, type, v]) => n + (v.length * (type === 3 ? 2 : 4) > 4 ? v.length * 4 : 0), 0);
  const out = new Uint8Array(8 + ifdSize + extra);
  const view = new DataView(out.buffer);
  out.set([0x49, 0x49, 42, 0]);
  view.setUint32(4, 8, true);
  view.setUint16(8, entries.length, true);
  let at = 8 + ifdSize;
  entries.forEach(([tag, type, v], k) => {
    const p = 10 + 12 * k, size = type === 3 ? 2 : 4;
    view.setUint16(p, tag, true); view.setUint16(p + 2, type, true); view.setUint32(p + 4, v.length, true);
    const put = (o: number) => v.forEach((x, i) => (size === 2 ? view.setUint16(o + 2 * i, x, true) : view.setUint32(o + 4 * i, x, true)));
    if (v.length * size <= 4) put(p + 8);
    else { view.setUint32(p + 8, at, true); put(at); at += v.length * size; }
  });
  return out;
}

let dir: string;
beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'berann-stream-cli-'));
  writeFileSync(join(dir, 'big.tif'), sparseTiff(16_528, 17_408));
  writeFileSync(join(dir, 'p.json'), JSON.stringify({
    format: 'berann-project', version: 1, dem: { name: 'big.tif', sha256: '0'.repeat(64), source: 'file' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [{ id: 'a', kind: 'point', from: [100, 100, 0], to: [110, 100, 0] }],
  }));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('berann export of a DEM too big for a GLB', () => {
  it('refuses the GLB at once, before reading the DEM, naming the --level that fits and the GeoTIFF outputs', async () => {
    const r = await berann(['export', 'big.tif', '--project', 'p.json', '--out', 'big.glb'], dir);
    expect(r.code).toBe(1);
    expect(r.stderr).toBe(
      'berann: big.tif: a GLB of 16,528 × 17,408 points would be about 15.0 GiB, more than glTF allows (4 GiB: a GLB\'s length is a 32-bit number); ' +
      'export a coarser level (--level 1: 8,264 × 8,704 points, about 3.8 GiB) or a GeoTIFF (--format dem or --format displacement), which streams at full resolution\n',
    );
    expect(existsSync(join(dir, 'big.glb'))).toBe(false);
    // Before anything is read: a sparse header of a few kB, refused in the time the CLI takes to start.
    expect(r.ms).toBeLessThan(10_000);
  }, 120_000);

  it('--window-rows is for the GeoTIFF outputs at level 0 only (exit 2)', async () => {
    for (const extra of [['--format', 'glb'], ['--format', 'dem', '--level', '1']]) {
      const r = await berann(['export', 'big.tif', '--project', 'p.json', '--out', 'x.tif', '--window-rows', '64', ...extra], dir);
      expect(r.code).toBe(2);
      expect(r.stderr).toBe('berann: export: --window-rows applies to --format displacement or dem at full resolution (level 0) only\n');
    }
  }, 60_000);
});
