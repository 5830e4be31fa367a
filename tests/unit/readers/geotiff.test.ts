import './worker-shim';
import { describe, expect, it } from 'vitest';
import { fromArrayBuffer, writeArrayBuffer } from 'geotiff';
import { readDem } from '../../../src/core/readers';
import { elevationRange } from '../../../src/core/dem';
import { bytesOf, nanCount, sampleAt } from './data';

/** The first band exactly as geotiff.js decodes it, for comparison with the reader. */
async function rawBand(bytes: Uint8Array, image = 0) {
  const tiff = await fromArrayBuffer(bytes.slice().buffer);
  const im = await tiff.getImage(image);
  return { data: (await im.readRasters({ samples: [0] }))[0], width: im.getWidth(), height: im.getHeight() };
}

function validRange(a: Float32Array) {
  return elevationRange(a.filter((v) => v === v));
}

describe('GeoTIFF reader on the real files', () => {
  it('reads the Fuji COG whole: int16, geographic, its border-wedge nodata as NaN', async () => {
    const bytes = bytesOf('samples/fuji_srtm1_cog.tif');
    const dem = await readDem(bytes, { name: 'fuji.tif' });
    expect([dem.width, dem.height]).toEqual([1712, 1425]);
    expect(dem.dtype).toBe('int16');
    expect(dem.nodata).toBe(-32767);
    expect(dem.georef).toMatchObject({ epsg: 4326, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' });
    expect(dem.georef.transform[1]).toBeCloseTo(1 / 3600, 12);
    expect(validRange(dem.elevations)).toEqual({ min: -12, max: 3759 });
    const raw = await rawBand(bytes);
    let wedge = 0;
    for (let i = 0; i < raw.data.length; i++) if (raw.data[i] === -32767) wedge++;
    expect(wedge).toBeGreaterThan(0);
    expect(nanCount(dem.elevations)).toBe(wedge);
    expect(dem.notices).toEqual([]);
  });

  it('reads the tiled Front Range GeoTIFF with Longs Peak near 4346 m', async () => {
    const dem = await readDem(bytesOf('samples/frontrange_srtmgl3.tif'), { name: 'frontrange.tif' });
    expect([dem.width, dem.height]).toEqual([758, 758]);
    expect(nanCount(dem.elevations)).toBe(0);
    expect(validRange(dem.elevations)).toEqual({ min: 1547, max: 4320 });
    // Longs Peak, 40.2549° N 105.6151° W: the highest 3″ cell within 200 m of it.
    let best = -Infinity;
    for (let dy = -2; dy <= 2; dy++) for (let dx = -2; dx <= 2; dx++) best = Math.max(best, sampleAt(dem, -105.6151 + dx / 1200, 40.2549 + dy / 1200));
    expect(best).toBeGreaterThan(4250);
    expect(best).toBeLessThanOrEqual(4346);
  });

  it('reads the LZW Everest tile with its 9% voids as NaN', async () => {
    const bytes = bytesOf('test/everest_srtm3_lzw.tif');
    const dem = await readDem(bytes, { name: 'everest.tif' });
    const raw = await rawBand(bytes);
    let voids = 0;
    for (let i = 0; i < raw.data.length; i++) if (raw.data[i] === -32768) voids++;
    expect(nanCount(dem.elevations)).toBe(voids);
    expect(voids / dem.elevations.length).toBeGreaterThan(0.08);
    expect(voids / dem.elevations.length).toBeLessThan(0.1);
    expect(validRange(dem.elevations).max).toBeGreaterThan(8000);
  });

  it('reads the Rainier DEFLATE tile with its summit voids', async () => {
    const dem = await readDem(bytesOf('test/rainier_srtm3_deflate.tif'), { name: 'rainier.tif' });
    expect(nanCount(dem.elevations)).toBeGreaterThan(1000);
    expect(dem.georef.transform[0]).toBeCloseTo(-122 - 1 / 2400, 10);
    expect(dem.georef.transform[3]).toBeCloseTo(47 + 1 / 2400, 10);
  });

  it('reads float32 nodata −3.4028235e38 (EU-DEM, LAEA Europe, EPSG:3035)', async () => {
    const bytes = bytesOf('test/eudem_subset_N2000000E4000000_epsg3035.tif');
    const dem = await readDem(bytes, { name: 'eudem.tif' });
    expect(dem.dtype).toBe('float32');
    expect(dem.nodata).toBeCloseTo(-3.4028235e38, -31);
    const raw = await rawBand(bytes);
    let nd = 0;
    for (let i = 0; i < raw.data.length; i++) if (raw.data[i] < -1e38) nd++;
    expect(nd).toBeGreaterThan(0);
    expect(nanCount(dem.elevations)).toBe(nd);
    expect(validRange(dem.elevations).min).toBeGreaterThan(-100);
    expect(dem.georef).toMatchObject({ epsg: 3035, geographic: false, unit: 'metre' });
    expect(dem.georef.transform).toEqual([3975000, 25000, 0, 3025000, 0, -25000]);
  });

  it('reads a UTM 32N strip GeoTIFF declared PixelIsPoint, shifting to cell corners', async () => {
    const dem = await readDem(bytesOf('test/srtm3_N00E010_utm32n.tif'), { name: 'utm.tif' });
    expect([dem.width, dem.height]).toEqual([1205, 1197]);
    expect(dem.georef).toMatchObject({ epsg: 32632, geographic: false, unit: 'metre', rasterType: 'PixelIsPoint' });
    expect(nanCount(dem.elevations)).toBe(112);
    const s = 92.4500510363785;
    expect(dem.georef.transform[1]).toBeCloseTo(s, 9);
    // The tie point (611263.66, 110597.86) is the centre of cell (0, 0).
    expect(dem.georef.transform[0]).toBeCloseTo(611263.658620015 - s / 2, 6);
    expect(dem.georef.transform[3]).toBeCloseTo(110597.85835433712 + s / 2, 6);
  });

  it('reads ETOPO1 with negative elevations: ocean below, Tibet above', async () => {
    const dem = await readDem(bytesOf('test/etopo1_ice_1deg.tif'), { name: 'etopo1.tif' });
    expect(dem.nodata).toBeNull();
    expect(nanCount(dem.elevations)).toBe(0);
    const { min, max } = validRange(dem.elevations);
    expect(min).toBeLessThan(-8000);
    expect(max).toBeGreaterThan(5000);
    expect(sampleAt(dem, -150, 0)).toBeLessThan(-3000); // central Pacific
    expect(sampleAt(dem, 88, 32)).toBeGreaterThan(4000); // Tibetan plateau
  });
});

describe('GeoTIFF overviews and decimation beyond maxCells', () => {
  it('reads the largest COG overview that fits, with a notice and a coarser transform', async () => {
    const bytes = bytesOf('samples/fuji_srtm1_cog.tif');
    const ov = await rawBand(bytes, 1);
    const dem = await readDem(bytes, { name: 'fuji.tif', maxCells: ov.width * ov.height });
    expect([dem.width, dem.height]).toEqual([ov.width, ov.height]);
    expect(dem.notices.join()).toContain(`fuji.tif is 1,712 × 1,425 cells, more than the limit of ${(ov.width * ov.height).toLocaleString('en-US')}; read its overview at ${ov.width} × ${ov.height}`);
    expect(dem.georef.transform[1]).toBeCloseTo((1 / 3600) * (1712 / ov.width), 12);
    expect(dem.georef.transform[0]).toBeCloseTo(138.48513888888888, 10);
    for (const i of [0, 1000, 123456, ov.data.length - 1]) {
      const v = ov.data[i];
      if (v === -32767) expect(dem.elevations[i]).toBeNaN();
      else expect(dem.elevations[i]).toBe(v);
    }
  });

  it('takes the smaller overview when only that one fits', async () => {
    const dem = await readDem(bytesOf('samples/fuji_srtm1_cog.tif'), { name: 'fuji.tif', maxCells: 200_000 });
    expect([dem.width, dem.height]).toEqual([428, 356]);
  });

  it('decimates from the smallest overview when no overview fits', async () => {
    const bytes = bytesOf('samples/fuji_srtm1_cog.tif');
    const dem = await readDem(bytes, { name: 'fuji.tif', maxCells: 50_000 });
    expect(dem.width * dem.height).toBeLessThanOrEqual(50_000);
    expect(dem.width * dem.height).toBeGreaterThan(45_000);
    expect(dem.notices.join()).toMatch(/more than the limit of 50,000; read it thinned [\d.]+× \(nearest cell, from an overview\) to \d+ × \d+\./);
    const ov = await rawBand(bytes, 2);
    // Nearest-neighbour: cell (r, c) comes from overview cell floor((r + ½)·H/h), floor((c + ½)·W/w).
    for (const [r, c] of [[0, 0], [dem.height >> 1, dem.width >> 1], [dem.height - 1, dem.width - 1], [17, 101]]) {
      const sr = Math.floor(((r + 0.5) * ov.height) / dem.height), sc = Math.floor(((c + 0.5) * ov.width) / dem.width);
      const v = ov.data[sr * ov.width + sc];
      if (v === -32767) expect(dem.elevations[r * dem.width + c]).toBeNaN();
      else expect(dem.elevations[r * dem.width + c]).toBe(v);
    }
    // The extent is unchanged.
    expect(dem.georef.transform[1] * dem.width).toBeCloseTo(1712 / 3600, 9);
  });

  it('decimates a raster without overviews, block row by block row, matching the full read', async () => {
    const bytes = bytesOf('test/everest_srtm3_lzw.tif');
    const full = await readDem(bytes, { name: 'everest.tif' });
    const dem = await readDem(bytes, { name: 'everest.tif', maxCells: 300_000 });
    expect(dem.width * dem.height).toBeLessThanOrEqual(300_000);
    let mismatches = 0;
    for (let r = 0; r < dem.height; r += 7) {
      for (let c = 0; c < dem.width; c += 5) {
        const sr = Math.floor(((r + 0.5) * 1201) / dem.height), sc = Math.floor(((c + 0.5) * 1201) / dem.width);
        const a = dem.elevations[r * dem.width + c], b = full.elevations[sr * 1201 + sc];
        if (!(a === b || (a !== a && b !== b))) mismatches++;
      }
    }
    expect(mismatches).toBe(0);
  });
});

describe('GeoTIFF sample types and GeoKeys (crafted with geotiff.js writeArrayBuffer)', () => {
  const W = 5, H = 4;
  const base = { width: W, height: H, ModelPixelScale: [30, 30, 0], ModelTiepoint: [0, 0, 0, 500000, 4100000, 0], GTModelTypeGeoKey: 1, ProjectedCSTypeGeoKey: 32632, GTRasterTypeGeoKey: 1 };
  const cases: [string, new (n: number) => ArrayLike<number> & { [i: number]: number }, number][] = [
    ['int8', Int8Array, -100], ['uint8', Uint8Array, 200], ['int16', Int16Array, -20000], ['uint16', Uint16Array, 60000],
    ['int32', Int32Array, -2_000_000], ['uint32', Uint32Array, 4_000_000_000], ['float32', Float32Array, 1234.5], ['float64', Float64Array, -8848.125],
  ];
  for (const [dtype, Ctor, sample] of cases) {
    it(`reads ${dtype} samples`, async () => {
      const values = new Ctor(W * H);
      for (let i = 0; i < W * H; i++) values[i] = i === 7 ? sample : i;
      // The writer mangles signed 16/32-bit arrays; their bit patterns as unsigned plus SampleFormat 2 write them right.
      const signedWide = values instanceof Int16Array || values instanceof Int32Array;
      const bits = values instanceof Int16Array ? new Uint16Array(values.buffer) : values instanceof Int32Array ? new Uint32Array(values.buffer) : values;
      const tif = writeArrayBuffer(bits as never, signedWide ? { ...base, SampleFormat: [2] } : { ...base });
      const dem = await readDem(tif, { name: `${dtype}.tif` });
      expect(dem.dtype).toBe(dtype);
      expect(dem.elevations[7]).toBe(Math.fround(sample));
      expect(dem.elevations[3]).toBe(3);
      expect(dem.georef).toMatchObject({ epsg: 32632, unit: 'metre', geographic: false });
      expect(dem.georef.transform).toEqual([500000, 30, 0, 4100000, 0, -30]);
    });
  }

  it('reads ProjLinearUnitsGeoKey 9003 as US survey feet and 9002 as feet', async () => {
    const values = new Int16Array(W * H).fill(100);
    const usft = await readDem(writeArrayBuffer(values, { ...base, ProjectedCSTypeGeoKey: 2231, ProjLinearUnitsGeoKey: 9003 } as never), { name: 'usft.tif' });
    expect(usft.georef.unit).toBe('us-survey-foot');
    expect(usft.georef.epsg).toBe(2231);
    const ft = await readDem(writeArrayBuffer(values, { ...base, ProjectedCSTypeGeoKey: 32767, ProjLinearUnitsGeoKey: 9002 } as never), { name: 'ft.tif' });
    expect(ft.georef.unit).toBe('foot');
    expect(ft.georef.epsg).toBeNull();
  });

  it('uses ModelTransformation when there is no tie point and pixel scale', async () => {
    const values = new Float32Array(W * H).fill(1);
    const m = [10, 0, 0, 1000, 0, -20, 0, 5000, 0, 0, 0, 0, 0, 0, 0, 1];
    const { ModelPixelScale: _s, ModelTiepoint: _t, ...rest } = base;
    const dem = await readDem(writeArrayBuffer(values, { ...rest, ModelTransformation: m }), { name: 'mt.tif' });
    expect(dem.georef.transform).toEqual([1000, 10, 0, 5000, 0, -20]);
  });

  it('reads the GDAL_NODATA of a float32 file through Math.fround', async () => {
    const values = new Float32Array(W * H).fill(5);
    values[2] = -3.4028234663852886e38;
    const dem = await readDem(writeArrayBuffer(values, { ...base, GDAL_NODATA: '-3.40282346638528898e+38' } as never), { name: 'nd.tif' });
    expect(dem.elevations[2]).toBeNaN();
    expect(nanCount(dem.elevations)).toBe(1);
  });
});
