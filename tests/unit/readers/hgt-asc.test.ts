import './worker-shim';
import { describe, expect, it } from 'vitest';
import { readDem, detectFormat } from '../../../src/core/readers';
import { bytesOf, nanCount, textOf } from './data';

const enc = (s: string) => new TextEncoder().encode(s);

describe('SRTM .hgt', () => {
  it('reads N46W122.hgt as the same data and place as the Rainier GeoTIFF', async () => {
    const hgt = await readDem(bytesOf('test/N46W122.hgt'), { name: 'N46W122.hgt' });
    const tif = await readDem(bytesOf('test/rainier_srtm3_deflate.tif'), { name: 'rainier.tif' });
    expect([hgt.width, hgt.height]).toEqual([1201, 1201]);
    expect(hgt.dtype).toBe('int16');
    expect(hgt.nodata).toBe(-32768);
    expect(hgt.georef).toMatchObject({ epsg: 4326, geographic: true, unit: 'degree', rasterType: 'PixelIsPoint' });
    // Cell centres on the degree lines: the corner of cell (0, 0) is half a 3″ cell west and north of 47° N 122° W.
    for (let k = 0; k < 6; k++) expect(hgt.georef.transform[k]).toBeCloseTo(tif.georef.transform[k], 12);
    expect(hgt.georef.transform[0]).toBeCloseTo(-122 - 1 / 2400, 12);
    expect(nanCount(hgt.elevations)).toBe(nanCount(tif.elevations));
    expect(nanCount(hgt.elevations)).toBeGreaterThan(0);
    let differ = 0;
    for (let i = 0; i < hgt.elevations.length; i++) {
      const a = hgt.elevations[i], b = tif.elevations[i];
      if (!(a === b || (a !== a && b !== b))) differ++;
    }
    expect(differ).toBe(0);
    expect(hgt.elevations[600 * 1201 + 600]).toBe(tif.elevations[600 * 1201 + 600]);
  });

  it('reads a 1″ tile (3601²) in the southern/eastern hemisphere from its name', async () => {
    const n = 3601;
    const buf = new Uint8Array(n * n * 2);
    const dv = new DataView(buf.buffer);
    dv.setInt16(0, 1234, false); // north-west corner
    dv.setInt16((n * n - 1) * 2, -5, false); // south-east corner
    dv.setInt16(2, -32768, false);
    const dem = await readDem(buf, { name: 'tiles/s01e010.hgt' });
    expect([dem.width, dem.height]).toEqual([n, n]);
    expect(dem.elevations[0]).toBe(1234);
    expect(dem.elevations[n * n - 1]).toBe(-5);
    expect(dem.elevations[1]).toBeNaN();
    const t = dem.georef.transform;
    expect(t[1]).toBeCloseTo(1 / 3600, 15);
    // Centre of the top-left cell at 0° N 10° E, of the bottom-right at 1° S 11° E.
    expect(t[0] + 0.5 * t[1]).toBeCloseTo(10, 12);
    expect(t[3] + 0.5 * t[5]).toBeCloseTo(0, 12);
    expect(t[0] + (n - 0.5) * t[1]).toBeCloseTo(11, 12);
    expect(t[3] + (n - 0.5) * t[5]).toBeCloseTo(-1, 12);
  });

  it('is thinned to maxCells by nearest cell, keeping its extent, with a notice', async () => {
    const full = await readDem(bytesOf('test/N46W122.hgt'), { name: 'N46W122.hgt' });
    const dem = await readDem(bytesOf('test/N46W122.hgt'), { name: 'N46W122.hgt', maxCells: 100_000 });
    expect(dem.width * dem.height).toBeLessThanOrEqual(100_000);
    expect(dem.width * dem.height).toBeGreaterThan(95_000);
    expect(dem.georef.transform[0]).toBe(full.georef.transform[0]);
    expect(dem.georef.transform[1] * dem.width).toBeCloseTo(full.georef.transform[1] * 1201, 12);
    expect(dem.notices.join()).toMatch(/N46W122\.hgt is 1,201 × 1,201 cells, more than the limit of 100,000; read it thinned [\d.]+× \(nearest cell\) to/);
    for (const [r, c] of [[0, 0], [150, 77], [dem.height - 1, dem.width - 1]]) {
      const sr = Math.floor(((r + 0.5) * 1201) / dem.height), sc = Math.floor(((c + 0.5) * 1201) / dem.width);
      const a = dem.elevations[r * dem.width + c], b = full.elevations[sr * 1201 + sc];
      expect(a === b || (a !== a && b !== b)).toBe(true);
    }
  });

  it('is detected by extension, or by name and exact size', () => {
    expect(detectFormat(new Uint8Array(10), 'x.HGT')).toBe('hgt');
    expect(detectFormat(new Uint8Array(1201 * 1201 * 2), 'N46W122.bin')).toBe('hgt');
    expect(detectFormat(new Uint8Array(1201 * 1201 * 2), 'data.bin')).toBeNull();
  });
});

describe('ESRI ASCII grid', () => {
  it('reads the Front Range .asc + .prj as the same grid as the Front Range GeoTIFF', async () => {
    const bytes = bytesOf('test/frontrange_srtmgl3.asc');
    const prj = textOf('test/frontrange_srtmgl3.prj');
    const asc = await readDem(bytes, { name: 'frontrange.asc', prj });
    const tif = await readDem(bytesOf('samples/frontrange_srtmgl3.tif'), { name: 'frontrange.tif' });
    expect([asc.width, asc.height]).toEqual([758, 758]);
    expect(asc.dtype).toBe('ascii-integer');
    expect(asc.nodata).toBe(0);
    expect(asc.georef).toMatchObject({ epsg: 4326, geographic: true, unit: 'degree', rasterType: 'PixelIsArea', wkt: prj.trim() });
    for (let k = 0; k < 6; k++) expect(asc.georef.transform[k]).toBeCloseTo(tif.georef.transform[k], 9);
    let differ = 0;
    for (let i = 0; i < asc.elevations.length; i++) if (asc.elevations[i] !== tif.elevations[i]) differ++;
    expect(differ).toBe(0);
    expect(asc.notices).toEqual([]);
  });

  it('reads float values and −9999 nodata exactly as Number() parses them (landlab, no .prj)', async () => {
    const bytes = bytesOf('test/landlab_pre_runout_DEM.asc');
    const dem = await readDem(bytes, { name: 'landlab.asc' });
    expect([dem.width, dem.height]).toEqual([80, 122]);
    expect(dem.dtype).toBe('ascii-float');
    expect(dem.nodata).toBe(-9999);
    const tokens = textOf('test/landlab_pre_runout_DEM.asc').trim().split(/\s+/).slice(12);
    expect(tokens.length).toBe(80 * 122);
    let differ = 0, nodata = 0;
    tokens.forEach((tok, i) => {
      const v = Number(tok);
      if (v === -9999) {
        nodata++;
        if (!Number.isNaN(dem.elevations[i])) differ++;
      } else if (dem.elevations[i] !== Math.fround(v)) differ++;
    });
    expect(differ).toBe(0);
    expect(nodata).toBeGreaterThan(0);
    expect(nanCount(dem.elevations)).toBe(nodata);
    expect(dem.georef).toMatchObject({ epsg: null, wkt: null, geographic: false, unit: 'unknown' });
    expect(dem.georef.transform).toEqual([361015.59563119, 10, 0, 70223.434086869 + 122 * 10, 0, -10]);
    expect(dem.notices.join()).toMatch(/no \.prj.*projected metres/);
  });

  it('reads US survey feet from the .prj, xllcenter/yllcenter, dx/dy, exponents and CRLF', async () => {
    const asc = [
      'NCOLS 3', 'NROWS 2', 'XLLCENTER 1000', 'YLLCENTER 2000', 'DX 10', 'DY 20', 'NODATA_VALUE -1',
      '1 2.5 -1', '1e2 -3.25E-1 +7',
    ].join('\r\n');
    const prj =
      'PROJCS["NAD83 / Colorado North (ftUS)",GEOGCS["NAD83",DATUM["North_American_Datum_1983",SPHEROID["GRS 1980",6378137,298.257222101]],' +
      'PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Lambert_Conformal_Conic_2SP"],' +
      'PARAMETER["false_easting",3000000.000316083],UNIT["Foot_US",0.3048006096012192],AUTHORITY["EPSG","2231"]]';
    const dem = await readDem(enc(asc), { name: 'feet.asc', prj });
    expect(Array.from(dem.elevations)).toEqual([1, 2.5, NaN, 100, Math.fround(-0.325), 7]);
    expect(dem.dtype).toBe('ascii-float');
    expect(dem.georef).toMatchObject({ unit: 'us-survey-foot', epsg: 2231, geographic: false, rasterType: 'PixelIsPoint' });
    // Centre of the lower-left cell at (1000, 2000): its corner is half a cell west and south of it.
    expect(dem.georef.transform).toEqual([995, 10, 0, 2000 - 10 + 2 * 20, 0, -20]);
  });

  it('understands international feet, WKT2 with an ID and ESRI UTM names without one', async () => {
    const grid = 'ncols 2\nnrows 1\nxllcorner 500000\nyllcorner 4000000\ncellsize 30\n5 6\n';
    const ft = await readDem(enc(grid), { name: 'a.asc', prj: 'PROJCS["x",GEOGCS["g",DATUM["d",SPHEROID["s",1,1]]],UNIT["foot",0.3048]]' });
    expect(ft.georef.unit).toBe('foot');
    const wkt2 =
      'PROJCRS["WGS 84 / UTM zone 32N",BASEGEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,' +
      'LENGTHUNIT["metre",1]]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",0.0174532925199433]]],CONVERSION["UTM zone 32N",METHOD["Transverse Mercator"],' +
      'PARAMETER["False easting",500000,LENGTHUNIT["foot",0.3048]]],CS[Cartesian,2],AXIS["easting",east,ORDER[1],LENGTHUNIT["metre",1]],' +
      'AXIS["northing",north,ORDER[2],LENGTHUNIT["metre",1]],ID["EPSG",32632]]';
    const w2 = await readDem(enc(grid), { name: 'b.asc', prj: wkt2 });
    expect(w2.georef).toMatchObject({ epsg: 32632, unit: 'metre', geographic: false });
    const esri = 'PROJCS["WGS_1984_UTM_Zone_33S",GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["Meter",1.0]]';
    const e = await readDem(enc(grid), { name: 'c.asc', prj: esri });
    expect(e.georef).toMatchObject({ epsg: 32733, unit: 'metre', geographic: false });
    const geog = await readDem(enc(grid.replace('500000', '10').replace('4000000', '45').replace('30', '0.001')), { name: 'd.asc', prj: 'GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]' });
    expect(geog.georef).toMatchObject({ epsg: 4326, geographic: true, unit: 'degree' });
  });

  it('assumes WGS 84 degrees, with a notice, for a .prj-less grid whose coordinates are plainly degrees', async () => {
    const grid = 'ncols 2\nnrows 2\nxllcorner -105.8\nyllcorner 39.8\ncellsize 0.000833333333\n1 2\n3 4\n';
    const dem = await readDem(enc(grid), { name: 'deg.asc' });
    expect(dem.georef).toMatchObject({ epsg: 4326, geographic: true, unit: 'degree' });
    expect(dem.notices.join()).toMatch(/no \.prj.*look like degrees/);
  });

  it('takes −9999 as nodata, with a notice, when the header declares none', async () => {
    const dem = await readDem(enc('ncols 3\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n-9999 12 -9998\n'), { name: 'nond.asc' });
    expect(dem.nodata).toBeNull();
    expect(dem.elevations[0]).toBeNaN();
    expect(Array.from(dem.elevations.subarray(1))).toEqual([12, -9998]);
    expect(dem.notices.join()).toMatch(/declares no NODATA_value; its 1 cells of −9999/);
  });

  it('keeps the WKT and warns when the .prj cannot be understood', async () => {
    const grid = 'ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n5\n';
    const dem = await readDem(enc(grid), { name: 'odd.asc', prj: 'this is not WKT' });
    expect(dem.georef).toMatchObject({ wkt: 'this is not WKT', geographic: false, unit: 'unknown', epsg: null });
    expect(dem.notices.join()).toMatch(/could not be understood/);
  });
});
