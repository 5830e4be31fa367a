// The CLI start-up tests' case: the Fuji terrarium tile of ../shared/data/test and a project of two MLS handles
// dragged across it (one moved, one a counterweight), placed from the tile's extent as `berann info --json` gives it.
import { createHash } from 'node:crypto';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
export const TILE_DEM = join(repo, '..', 'shared', 'data', 'test', 'fuji_srtm1_terrarium_10_906_404.png');

/** Writes the project to `file`; `extent` is `info --json`'s (EPSG:3857 metres). */
export function writeTileProject(file: string, extent: { west: number; east: number; south: number; north: number }): void {
  const x = (extent.west + extent.east) / 2, y = (extent.south + extent.north) / 2, w = extent.east - extent.west;
  writeFileSync(file, JSON.stringify({
    format: 'berann-project', version: 1,
    dem: { name: 'tile.png', sha256: createHash('sha256').update(readFileSync(TILE_DEM)).digest('hex'), source: 'file' },
    deformation: { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'a', kind: 'point', from: [x, y, 1000], to: [x + 0.1 * w, y, 1500] },
      { id: 'b', kind: 'point', from: [x - 0.3 * w, y + 0.2 * w, 500], to: [x - 0.3 * w, y + 0.2 * w, 500] },
    ],
  }));
}
