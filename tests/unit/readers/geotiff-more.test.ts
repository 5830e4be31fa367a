import './worker-shim';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import http from 'node:http';
import type { AddressInfo } from 'node:net';
import { writeArrayBuffer } from 'geotiff';
import { detectFormat, readDem, readGeoTiffUrl } from '../../../src/core/readers';
import { DemError } from '../../../src/core/dem';
import { bytesOf } from './data';

describe('readGeoTiffUrl: a COG over HTTP with range requests', () => {
  const cog = bytesOf('samples/fuji_srtm1_cog.tif');
  let server: http.Server;
  let base = '';
  let served = 0;
  beforeAll(async () => {
    server = http.createServer((req, res) => {
      if (req.url !== '/fuji.tif') {
        res.writeHead(404).end();
        return;
      }
      const m = /bytes=(\d+)-(\d*)/.exec(req.headers.range ?? '');
      if (!m) {
        served += cog.length;
        res.writeHead(200, { 'content-length': cog.length }).end(Buffer.from(cog));
        return;
      }
      const start = Number(m[1]);
      const end = Math.min(cog.length - 1, m[2] ? Number(m[2]) : cog.length - 1);
      served += end - start + 1;
      res.writeHead(206, { 'content-range': `bytes ${start}-${end}/${cog.length}`, 'content-length': end - start + 1, 'accept-ranges': 'bytes' });
      res.end(Buffer.from(cog.subarray(start, end + 1)));
    });
    await new Promise<void>((ok) => server.listen(0, '127.0.0.1', ok));
    base = `http://127.0.0.1:${(server.address() as AddressInfo).port}`;
  });
  afterAll(() => new Promise<void>((ok) => server.close(() => ok())));

  it('reads the smallest sufficient overview and fetches only part of the file', async () => {
    served = 0;
    const dem = await readGeoTiffUrl(`${base}/fuji.tif`, { maxCells: 200_000 });
    expect(dem.name).toBe('fuji.tif');
    expect([dem.width, dem.height]).toEqual([428, 356]);
    expect(dem.georef).toMatchObject({ epsg: 4326, geographic: true });
    expect(dem.notices.join()).toMatch(/read its overview at 428 × 356/);
    const local = await readDem(cog, { name: 'fuji.tif', maxCells: 200_000 });
    expect(dem.elevations).toEqual(local.elevations);
    expect(served).toBeLessThan(cog.length / 2);
  });

  it('refuses a URL that is not there with one sentence', async () => {
    await expect(readGeoTiffUrl(`${base}/missing.tif`, { name: 'missing.tif' })).rejects.toBeInstanceOf(DemError);
    await expect(readGeoTiffUrl(`${base}/missing.tif`, { name: 'missing.tif' })).rejects.toThrow(/^missing\.tif /);
  });
});

describe('GeoTIFF details', () => {
  it('decodes PackBits', async () => {
    // A 5 × 4 uint16 strip as one PackBits literal run (header byte 39 = 40 literal bytes follow).
    const values = new Uint16Array(20).map((_, i) => 1000 + 7 * i);
    const plain = new Uint8Array(writeArrayBuffer(values, { width: 5, height: 4, ModelPixelScale: [1, 1, 0], ModelTiepoint: [0, 0, 0, 10, 50, 0] } as never));
    const dv = new DataView(plain.buffer);
    const le = plain[0] === 0x49;
    const ifd = dv.getUint32(4, le);
    let stripAt = -1;
    const raw = new Uint8Array(40);
    const rdv = new DataView(raw.buffer);
    for (let i = 0; i < 20; i++) rdv.setUint16(i * 2, values[i], le);
    const out = new Uint8Array(plain.length + 41);
    out.set(plain);
    out[plain.length] = 39;
    out.set(raw, plain.length + 1);
    const odv = new DataView(out.buffer);
    for (let e = 0; e < dv.getUint16(ifd, le); e++) {
      const p = ifd + 2 + e * 12;
      const tag = dv.getUint16(p, le);
      const set = (v: number) => { odv.setUint16(p + 2, 4, le); odv.setUint32(p + 4, 1, le); odv.setUint32(p + 8, v, le); };
      if (tag === 259) set(32773);
      if (tag === 273) { stripAt = plain.length; set(stripAt); }
      if (tag === 279) set(41);
    }
    expect(stripAt).toBeGreaterThan(0);
    const dem = await readDem(out, { name: 'packbits.tif' });
    expect(Array.from(dem.elevations)).toEqual(Array.from(values));
  });

  it('reads only the first band of a multi-band raster as elevation', async () => {
    const bands = [[[10, 20], [30, 40]], [[1, 2], [3, 4]]];
    const dem = await readDem(writeArrayBuffer(bands, { width: 2, height: 2 } as never), { name: 'two-band.tif' });
    expect(Array.from(dem.elevations)).toEqual([10, 20, 30, 40]);
  });

  it('decimates a strip GeoTIFF (UTM) and keeps its extent', async () => {
    const bytes = bytesOf('test/srtm3_N00E010_utm32n.tif');
    const full = await readDem(bytes, { name: 'utm.tif' });
    const dem = await readDem(bytes, { name: 'utm.tif', maxCells: 100_000 });
    expect(dem.width * dem.height).toBeLessThanOrEqual(100_000);
    expect(dem.georef.transform[0]).toBe(full.georef.transform[0]);
    expect(dem.georef.transform[1] * dem.width).toBeCloseTo(full.georef.transform[1] * full.width, 6);
    const r = 100, c = 200;
    const sr = Math.floor(((r + 0.5) * full.height) / dem.height), sc = Math.floor(((c + 0.5) * full.width) / dem.width);
    expect(dem.elevations[r * dem.width + c]).toBe(full.elevations[sr * full.width + sc]);
  });

  it('reports progress from 0 to 1, never backwards', async () => {
    const seen: number[] = [];
    await readDem(bytesOf('test/everest_srtm3_lzw.tif'), { name: 'everest.tif', maxCells: 400_000, onProgress: (f) => seen.push(f) });
    expect(seen[0]).toBe(0);
    expect(seen[seen.length - 1]).toBe(1);
    expect(seen.length).toBeGreaterThan(3);
    for (let i = 1; i < seen.length; i++) expect(seen[i]).toBeGreaterThanOrEqual(seen[i - 1]);
  });

  it('detects every shared file by its content or name', () => {
    const cases: [string, string][] = [
      ['samples/fuji_srtm1_cog.tif', 'geotiff'], ['test/etopo1_ice_1deg.tif', 'geotiff'], ['test/N46W122.hgt', 'hgt'],
      ['test/frontrange_srtmgl3.asc', 'asc'], ['test/landlab_pre_runout_DEM.asc', 'asc'], ['test/fuji_srtm1_terrainrgb_10_906_404.png', 'png'],
    ];
    for (const [rel, fmt] of cases) expect(detectFormat(bytesOf(rel), 'renamed.dat')).toBe(fmt === 'hgt' ? null : fmt);
    expect(detectFormat(bytesOf('test/N46W122.hgt'), 'N46W122.hgt')).toBe('hgt');
    expect(detectFormat(new TextEncoder().encode('hello'), 'x.asc')).toBeNull();
  });
});

describe('GeoTIFF orientation and undeclared voids', () => {
  it('flips a south-up raster so that row 0 is north, keeping every cell in place', async () => {
    // Row 0 stored at Y = 1000 (south), rows going north by 20.
    const m = [10, 0, 0, 500, 0, 20, 0, 1000, 0, 0, 0, 0, 0, 0, 0, 1];
    const values = new Float32Array([1, 2, 3, 4, 5, 6]); // 3 × 2
    const dem = await readDem(writeArrayBuffer(values, { width: 3, height: 2, ModelTransformation: m, ProjectedCSTypeGeoKey: 32632, GTModelTypeGeoKey: 1 } as never), { name: 'southup.tif' });
    expect(dem.georef.transform).toEqual([500, 10, 0, 1040, 0, -20]);
    expect(Array.from(dem.elevations)).toEqual([4, 5, 6, 1, 2, 3]);
  });

  it('takes int16 −32768 and float −3.4e38 as voids when no nodata is declared, with a notice', async () => {
    const i16 = new Uint16Array([0x8000, 5, 6, 7]); // −32768 as its bit pattern
    const a = await readDem(writeArrayBuffer(i16, { width: 2, height: 2, SampleFormat: [2] } as never), { name: 'srtm.tif' });
    expect(a.elevations[0]).toBeNaN();
    expect(a.elevations[1]).toBe(5);
    expect(a.notices.join()).toMatch(/declares no nodata value; its 1 cells of −32768 were taken as voids/);
    const f = new Float32Array([-3.4028234663852886e38, 1.5, 2, 3]);
    const b = await readDem(writeArrayBuffer(f, { width: 2, height: 2 } as never), { name: 'f.tif' });
    expect(b.elevations[0]).toBeNaN();
    expect(b.elevations[1]).toBe(1.5);
  });
});
