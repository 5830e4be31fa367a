import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { basename } from 'node:path';
import { DATA } from './export/helpers';
import { readDem } from '../../src/core/readers';
import { borderVoids } from '../../src/core/voids';
import { VoidRegions } from '../../src/core/stream-voids';

/** The whole-grid answer (voids.ts's borderVoids): void cells enclosed by data and reaching the edge. */
function whole(z: Float32Array, w: number, h: number) {
  const b = borderVoids(z, w, h);
  let voids = 0, edge = 0;
  for (let i = 0; i < z.length; i++) { if (z[i] !== z[i]) voids++; edge += b[i]; }
  return { interior: voids - edge, edge };
}

function rowByRow(z: Float32Array, w: number, h: number) {
  const r = new VoidRegions(w, h);
  for (let row = 0; row < h; row++) r.addRow(z, row * w);
  return r.counts();
}

describe('VoidRegions: void regions enclosed by data, row by row, as voids.ts finds them on the whole grid', () => {
  it('8-connected: a diagonal chain reaching the edge is an edge region; a ring of data encloses', () => {
    const w = 7, h = 6, N = NaN;
    const z = Float32Array.from([
      1, 1, 1, 1, 1, 1, 1,
      1, N, 1, 1, 1, 1, 1,
      1, 1, N, 1, 1, N, 1, // (5, 2) is enclosed; the diagonal from (1, 1) reaches (3, 4), (4, 5) at the bottom edge
      1, 1, 1, N, 1, 1, 1,
      1, 1, 1, 1, N, 1, 1,
      1, 1, 1, 1, 1, N, 1,
    ]);
    expect(rowByRow(z, w, h)).toEqual({ interior: 1, edge: 5 });
    expect(rowByRow(z, w, h)).toEqual(whole(z, w, h));
  });

  it('a U-shaped region joins its arms below (union over runs), random grids agree with the whole-grid answer', () => {
    let seed = 11;
    const rnd = () => (seed = (seed * 16807) % 2147483647) / 2147483647;
    for (let k = 0; k < 200; k++) {
      const w = 3 + Math.floor(rnd() * 20), h = 3 + Math.floor(rnd() * 20), p = 0.2 + 0.4 * rnd();
      const z = Float32Array.from({ length: w * h }, () => (rnd() < p ? NaN : 100));
      expect(rowByRow(z, w, h), `grid ${k}`).toEqual(whole(z, w, h));
    }
  });

  it('real DEMs: Everest (voids enclosed by data) and the UTM grid (voids at the edge)', async () => {
    for (const f of ['test/everest_srtm3_lzw.tif', 'test/srtm3_N00E010_utm32n.tif', 'samples/fuji_srtm1_cog.tif']) {
      const d = await readDem(readFileSync(DATA(f)), { name: basename(f) });
      expect(rowByRow(d.elevations, d.width, d.height), f).toEqual(whole(d.elevations, d.width, d.height));
    }
  });
});
