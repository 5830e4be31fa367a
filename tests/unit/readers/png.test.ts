import './worker-shim';
import { describe, expect, it } from 'vitest';
import { encode } from 'fast-png';
import { readDem } from '../../../src/core/readers';
import type { Dem } from '../../../src/core/dem';
import { bytesOf, lonLatToMercator, sampleAt } from './data';

const R = 6378137;
function mercatorToLonLat(x: number, y: number): [number, number] {
  return [(x / R) * (180 / Math.PI), (2 * Math.atan(Math.exp(y / R)) - Math.PI / 2) * (180 / Math.PI)];
}

/** Highest cell of a DEM within `radius` cells of a CRS point. */
function peakNear(dem: Dem, X: number, Y: number, radius: number): number {
  const t = dem.georef.transform;
  const c0 = Math.floor((X - t[0]) / t[1]), r0 = Math.floor((Y - t[3]) / t[5]);
  let best = -Infinity;
  for (let r = r0 - radius; r <= r0 + radius; r++) for (let c = c0 - radius; c <= c0 + radius; c++) best = Math.max(best, dem.elevations[r * dem.width + c]);
  return best;
}

/** Median |tile − GeoTIFF| over a grid of tile pixels, the GeoTIFF sampled at the pixel centre's lon/lat. */
function medianDifference(tile: Dem, tif: Dem): number {
  const t = tile.georef.transform;
  const diffs: number[] = [];
  const stride = tile.width / 16;
  for (let r = stride / 2; r < tile.height; r += stride) {
    for (let c = stride / 2; c < tile.width; c += stride) {
      const [lon, lat] = mercatorToLonLat(t[0] + (c + 0.5) * t[1], t[3] + (r + 0.5) * t[5]);
      const z = sampleAt(tif, lon, lat);
      if (z === z) diffs.push(Math.abs(tile.elevations[r * tile.width + c] - z));
    }
  }
  diffs.sort((a, b) => a - b);
  expect(diffs.length).toBeGreaterThan(200);
  return diffs[diffs.length >> 1];
}

describe('Terrarium and Terrain-RGB PNG tiles', () => {
  it('places the Fuji @2x tile z10/906/404 on the Web Mercator grid and decodes both encodings alike', async () => {
    const terrarium = await readDem(bytesOf('test/fuji_srtm1_terrarium_10_906_404.png'), { name: 'fuji_srtm1_terrarium_10_906_404.png' });
    const rgb = await readDem(bytesOf('test/fuji_srtm1_terrainrgb_10_906_404.png'), { name: 'fuji_srtm1_terrainrgb_10_906_404.png' });
    for (const d of [terrarium, rgb]) {
      expect([d.width, d.height]).toEqual([512, 512]);
      expect(d.georef).toMatchObject({ epsg: 3857, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' });
      const size = (2 * 20037508.342789244) / 1024;
      expect(d.georef.transform[0]).toBeCloseTo(-20037508.342789244 + 906 * size, 6);
      expect(d.georef.transform[3]).toBeCloseTo(20037508.342789244 - 404 * size, 6);
      expect(d.georef.transform[1]).toBeCloseTo(size / 512, 9);
    }
    expect(terrarium.dtype).toBe('terrarium-png');
    expect(rgb.dtype).toBe('terrainrgb-png');
    let worst = 0;
    for (let i = 0; i < terrarium.elevations.length; i++) worst = Math.max(worst, Math.abs(terrarium.elevations[i] - rgb.elevations[i]));
    expect(worst).toBeLessThan(0.11); // Terrain-RGB resolves 0.1 m, Terrarium 1/256 m
  });

  it('matches the Fuji COG it was encoded from, summit included', async () => {
    const tile = await readDem(bytesOf('test/fuji_srtm1_terrarium_10_906_404.png'), { name: 'fuji_srtm1_terrarium_10_906_404.png' });
    const tif = await readDem(bytesOf('samples/fuji_srtm1_cog.tif'), { name: 'fuji.tif' });
    const [X, Y] = lonLatToMercator(138.7274, 35.3606); // Fuji summit, 3776 m
    const summit = peakNear(tile, X, Y, 4);
    expect(summit).toBeGreaterThan(3650);
    expect(summit).toBeLessThan(3776);
    expect(Math.abs(summit - peakNear(tif, 138.7274, 35.3606, 10))).toBeLessThan(60);
    expect(medianDifference(tile, tif)).toBeLessThan(5);
  });

  it('matches the Front Range GeoTIFF, Longs Peak (4346 m) included, in both encodings', async () => {
    const tif = await readDem(bytesOf('samples/frontrange_srtmgl3.tif'), { name: 'frontrange.tif' });
    for (const enc of ['terrarium', 'terrainrgb']) {
      const name = `frontrange_srtmgl3_${enc}_11_423_773.png`;
      const tile = await readDem(bytesOf(`test/${name}`), { name });
      expect([tile.width, tile.height]).toEqual([256, 256]);
      const [X, Y] = lonLatToMercator(-105.6151, 40.2549);
      const peak = peakNear(tile, X, Y, 2);
      expect(peak).toBeGreaterThan(4200);
      expect(peak).toBeLessThan(4346);
      expect(medianDifference(tile, tif)).toBeLessThan(10);
    }
  });

  it('takes the encoding and tile position from the options when the name lacks them', async () => {
    const bytes = bytesOf('test/frontrange_srtmgl3_terrarium_11_423_773.png');
    const byName = await readDem(bytes, { name: 'frontrange_srtmgl3_terrarium_11_423_773.png' });
    const byOpts = await readDem(bytes, { name: 'tile.png', encoding: 'terrarium', tile: { z: 11, x: 423, y: 773 } });
    expect(byOpts.georef.transform).toEqual(byName.georef.transform);
    expect(byOpts.elevations).toEqual(byName.elevations);
    // The explicit encoding wins over the name: decoding Terrarium bytes as Terrain-RGB gives other values.
    const wrong = await readDem(bytes, { name: 'frontrange_srtmgl3_terrarium_11_423_773.png', encoding: 'terrainrgb' });
    expect(wrong.dtype).toBe('terrainrgb-png');
    expect(wrong.elevations[0]).not.toBeCloseTo(byName.elevations[0], 0);
  });

  it('takes fully transparent pixels as nodata', async () => {
    const w = 4, h = 4;
    const data = new Uint8Array(w * h * 4);
    for (let i = 0; i < w * h; i++) {
      // Terrarium 1000 m: 1000 + 32768 = 33768 = 131·256 + 232.
      data.set([131, 232, 0, i === 5 ? 0 : 255], i * 4);
    }
    const png = encode({ width: w, height: h, data, channels: 4, depth: 8 });
    const dem = await readDem(png, { name: 'alpha_terrarium_3_1_2.png' });
    expect(dem.elevations[5]).toBeNaN();
    expect(dem.elevations[0]).toBe(1000);
    expect(dem.elevations.filter((v) => v === v).length).toBe(15);
  });
});
