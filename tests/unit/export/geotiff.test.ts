import { describe, it, expect } from 'vitest';
// helpers first: it prepares geotiff.js for Vitest's worker threads before the readers load it.
import { readGeoTiff, readTiffDem, syntheticDem, zeroDisplacement, UTM30 } from './helpers';
import { readDem } from '../../../src/core/readers/index';
import { writeGeoTiff } from '../../../src/core/export/geotiff-writer';
import { exportDisplacementTiff } from '../../../src/core/export/displacement-tiff';
import { exportDeformedDem, resampleDeformedDem } from '../../../src/core/export/deformed-dem';
import { EXPORT_NODATA } from '../../../src/core/export/nodata';
import { modelSpaceFor, gridToModelTransform, gridToModel } from '../../../src/core/model-space';
import { deformGridReference } from '../../../src/core/deformation/reference';
import { gridPointsFor } from '../../../src/core/deformation/grid';
import { DEFAULT_PARAMS } from '../../../src/core/deformation/params';
import type { Georef } from '../../../src/core/dem';

async function readBack(bytes: Uint8Array) {
  const tiff = await readGeoTiff(bytes);
  const img = await tiff.getImage();
  const bands = (await img.readRasters({ interleave: false })) as unknown as Float32Array[];
  return { img, bands: Array.from({ length: img.getSamplesPerPixel() }, (_, b) => bands[b]) };
}

const GEO: Georef = { transform: [138.5, 1 / 1200, 0, 35.5, 0, -1 / 1200], epsg: 4326, wkt: null, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' };

describe('writeGeoTiff', () => {
  const w = 37, h = 23;
  const band = (k: number) => Float32Array.from({ length: w * h }, (_, i) => Math.sin(i * 0.37 + k) * 1000 + k);

  for (const compression of ['none', 'deflate'] as const) {
    it(`writes float32 bands geotiff.js reads back exactly (${compression})`, async () => {
      const bands = [band(0), band(1), band(2)];
      const bytes = writeGeoTiff({ width: w, height: h, bands, georef: UTM30, compression, description: ['a', 'b', 'c'], unit: 'metre' });
      const { img, bands: back } = await readBack(bytes);
      expect([img.getWidth(), img.getHeight(), img.getSamplesPerPixel()]).toEqual([w, h, 3]);
      expect(img.getSampleFormat()).toBe(3);
      expect(img.getBitsPerSample()).toBe(32);
      for (let b = 0; b < 3; b++) expect(back[b]).toEqual(bands[b]);
      expect(img.getBoundingBox()).toEqual([500000, 4100000 - 30 * h, 500000 + 30 * w, 4100000]);
      const keys = img.getGeoKeys()!;
      expect(keys.GTModelTypeGeoKey).toBe(1);
      expect(keys.GTRasterTypeGeoKey).toBe(1);
      expect(keys.ProjectedCSTypeGeoKey).toBe(32632);
      expect(keys.ProjLinearUnitsGeoKey).toBe(9001);
      expect(img.getGDALNoData()).toBeNull();
      const meta = await img.getGDALMetadata(1);
      expect(meta).toMatchObject({ DESCRIPTION: 'b' });
    });
  }

  it('compresses a smooth surface well with deflate and the float predictor', () => {
    const smooth = Float32Array.from({ length: 200 * 200 }, (_, i) => 1000 + (i % 200) * 0.5 + Math.floor(i / 200) * 0.25);
    const plain = writeGeoTiff({ width: 200, height: 200, bands: [smooth], georef: UTM30, compression: 'none' });
    const packed = writeGeoTiff({ width: 200, height: 200, bands: [smooth], georef: UTM30, compression: 'deflate' });
    expect(packed.length).toBeLessThan(plain.length / 4);
  });

  it('writes geographic keys and replaces NaN by the declared nodata', async () => {
    const v = new Float32Array([1, NaN, 3, 4, 5, NaN]);
    const bytes = writeGeoTiff({ width: 3, height: 2, bands: [v], georef: GEO, nodata: EXPORT_NODATA });
    const { img, bands } = await readBack(bytes);
    const keys = img.getGeoKeys()!;
    expect(keys.GTModelTypeGeoKey).toBe(2);
    expect(keys.GeographicTypeGeoKey).toBe(4326);
    expect(keys.GeogAngularUnitsGeoKey).toBe(9102);
    expect(img.getGDALNoData()).toBe(EXPORT_NODATA);
    expect(Array.from(bands[0])).toEqual([1, EXPORT_NODATA, 3, 4, 5, EXPORT_NODATA].map(Math.fround));
    const [x0, y0, x1, y1] = img.getBoundingBox();
    expect(x0).toBeCloseTo(138.5, 12);
    expect(y1).toBeCloseTo(35.5, 12);
    expect(x1).toBeCloseTo(138.5 + 3 / 1200, 12);
    expect(y0).toBeCloseTo(35.5 - 2 / 1200, 12);
  });

  it('uses ModelTransformation for a rotated grid', async () => {
    const rotated: Georef = { ...UTM30, transform: [500000, 30, 5, 4100000, 5, -30] };
    const bytes = writeGeoTiff({ width: 4, height: 4, bands: [new Float32Array(16)], georef: rotated });
    const { img } = await readBack(bytes);
    const m = img.fileDirectory.getValue('ModelTransformation') as number[];
    expect(Array.from(m).slice(0, 8)).toEqual([30, 5, 0, 500000, 5, -30, 0, 4100000]);
    expect(img.fileDirectory.hasTag('ModelTiepoint')).toBe(false);
  });

  it('writes the linear unit, and a WKT without EPSG code as an ESRI PE citation', async () => {
    const wkt = 'PROJCS["Local grid",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]]],UNIT["US survey foot",0.3048006096012192]]';
    const feet: Georef = { ...UTM30, epsg: null, wkt, unit: 'us-survey-foot' };
    const { img } = await readBack(writeGeoTiff({ width: 2, height: 2, bands: [new Float32Array(4)], georef: feet }));
    const keys = img.getGeoKeys()!;
    expect(keys.ProjectedCSTypeGeoKey).toBe(32767);
    expect(keys.ProjLinearUnitsGeoKey).toBe(9003);
    expect(keys.GTCitationGeoKey).toBe(`ESRI PE String = ${wkt}`);
  });

  it('refuses bands of the wrong length', () => {
    expect(() => writeGeoTiff({ width: 3, height: 3, bands: [new Float32Array(8)], georef: UTM30 })).toThrow(/8 values for a 3×3/);
  });
});

describe('exportDisplacementTiff', () => {
  it('writes dx, dy, dz with the DEM georef, nodata where the DEM has none, readable by geotiff.js', async () => {
    const dem = await readTiffDem('test/eudem_subset_N2000000E4000000_epsg3035.tif');
    const ms = modelSpaceFor(dem);
    const a = gridToModelTransform(dem, ms);
    const [px, py] = gridToModel(a, 20, 20);
    const d = deformGridReference(gridPointsFor(dem, ms), [
      { kind: 'point', p: [px, py, 500], q: [px + 30000, py - 10000, 900], radius: 0, strength: 0 },
    ], DEFAULT_PARAMS);
    const bytes = exportDisplacementTiff(dem, d);
    const { img, bands } = await readBack(bytes);
    expect([img.getWidth(), img.getHeight(), bands.length]).toEqual([42, 42, 3]);
    expect(img.getBoundingBox()).toEqual([3975000, 3025000 - 42 * 25000, 3975000 + 42 * 25000, 3025000]);
    expect(img.getGeoKeys()!.ProjectedCSTypeGeoKey).toBe(3035);
    expect(img.getGDALNoData()).toBe(EXPORT_NODATA);
    let holes = 0;
    for (let i = 0; i < 42 * 42; i++) {
      if (dem.elevations[i] !== dem.elevations[i]) {
        holes++;
        for (let b = 0; b < 3; b++) expect(bands[b][i]).toBe(Math.fround(EXPORT_NODATA));
      } else {
        expect(bands[0][i]).toBe(d.dx[i]);
        expect(bands[1][i]).toBe(d.dy[i]);
        expect(bands[2][i]).toBe(d.dz[i]);
      }
    }
    expect(holes).toBeGreaterThan(0);
    const meta = (await img.getGDALMetadata()) as Record<string, string>;
    expect(meta.BERANN_MODEL_SPACE).toBe('projected');
    expect(meta.BERANN_MODEL_ORIGIN.split(' ').map(Number)).toEqual(ms.origin);
    expect(meta.BERANN_MODEL_SCALE.split(' ').map(Number)).toEqual(ms.scale);
    const k = 20 * 42 + 20;
    expect(bands[0][k]).toBeCloseTo(30000, 0); // the handle's own vertex moves by the handle's offset
  });

  it('declares no nodata when every cell has a displacement', async () => {
    const dem = syntheticDem(4, 4, () => 1);
    const { img } = await readBack(exportDisplacementTiff(dem, zeroDisplacement(4, 4)));
    expect(img.getGDALNoData()).toBeNull();
  });
});

describe('deformed DEM', () => {
  const w = 9, h = 7;
  const dem = syntheticDem(w, h, (c, r) => 1000 + 7 * c - 3 * r + ((c * r) % 5));
  const ms = modelSpaceFor(dem);

  it('gives back the input elevations for the identity deformation, voids included', () => {
    const holed = syntheticDem(w, h, (c, r) => dem.elevations[r * w + c]);
    holed.elevations[3 * w + 4] = NaN;
    // (0, 6) keeps its data but loses every triangle: it must still come back (deposited at its own centre).
    holed.elevations[5 * w + 0] = NaN; holed.elevations[5 * w + 1] = NaN; holed.elevations[6 * w + 1] = NaN;
    const z = resampleDeformedDem(holed, zeroDisplacement(w, h), ms);
    for (let i = 0; i < w * h; i++) {
      if (holed.elevations[i] !== holed.elevations[i]) expect(z[i]).toBeNaN();
      else expect(z[i]).toBe(holed.elevations[i]);
    }
  });

  it('shifts the grid by one cell for a translation of exactly one cell, leaving the vacated edge empty', () => {
    const d = zeroDisplacement(w, h);
    d.dx.fill(30); // one cell east
    const z = resampleDeformedDem(dem, d, ms);
    for (let r = 0; r < h; r++) {
      expect(z[r * w]).toBeNaN();
      for (let c = 1; c < w; c++) expect(z[r * w + c]).toBe(dem.elevations[r * w + c - 1]);
    }
    const n = zeroDisplacement(w, h);
    n.dy.fill(-30); // one cell south: row r lands on row r + 1
    const s = resampleDeformedDem(dem, n, ms);
    for (let c = 0; c < w; c++) expect(s[c]).toBeNaN();
    for (let r = 1; r < h; r++) for (let c = 0; c < w; c++) expect(s[r * w + c]).toBe(dem.elevations[(r - 1) * w + c]);
  });

  it('follows the grid axes of a rotated geotransform', () => {
    const rotated = syntheticDem(w, h, (c, r) => dem.elevations[r * w + c], { ...UTM30, transform: [500000, 24, 18, 4100000, 18, -24] });
    const rms = modelSpaceFor(rotated);
    const a = gridToModelTransform(rotated, rms);
    const d = zeroDisplacement(w, h);
    d.dx.fill(a[1]); d.dy.fill(a[4]); // the model-space step of one column
    const z = resampleDeformedDem(rotated, d, rms);
    for (let r = 0; r < h; r++) {
      expect(z[r * w]).toBeNaN();
      for (let c = 1; c < w; c++) expect(z[r * w + c]).toBeCloseTo(dem.elevations[r * w + c - 1], 3);
    }
  });

  it('adds dz to the elevation for a vertical-only deformation', () => {
    const d = zeroDisplacement(w, h);
    for (let i = 0; i < w * h; i++) d.dz[i] = 0.5 * i - 3;
    const z = resampleDeformedDem(dem, d, ms);
    for (let i = 0; i < w * h; i++) expect(z[i]).toBe(Math.fround(dem.elevations[i] + d.dz[i]));
  });

  it('interpolates within a triangle and keeps the highest surface where the terrain folds over', () => {
    const flat = syntheticDem(5, 5, () => 100);
    const d = zeroDisplacement(5, 5);
    // Half a cell east for every vertex: centres now sit halfway along the horizontal edges, between two vertices.
    const e = zeroDisplacement(5, 5);
    e.dx.fill(15);
    for (let c = 0; c < 5; c++) e.dz[2 * 5 + c] = 10 * c; // row 2 gets a ramp
    const zi = resampleDeformedDem(flat, e, modelSpaceFor(flat));
    expect(zi[2 * 5 + 2]).toBeCloseTo(100 + 15, 4); // between vertices 1 (110) and 2 (120)
    // Fold: push the vertex (2, 2) two cells west, raised, so it overlaps cells (0..1, 2) that are also covered
    // by the undisturbed surface at 100 m.
    d.dx[2 * 5 + 2] = -60;
    d.dz[2 * 5 + 2] = 50;
    const z = resampleDeformedDem(flat, d, modelSpaceFor(flat));
    expect(z[2 * 5 + 0]).toBe(150); // the moved vertex itself lands on (0, 2), above the 100 m of the fixed surface
    expect(z[2 * 5 + 1]).toBeGreaterThan(100);
  });

  it('ignores vertices with a non-finite displacement instead of scanning the whole grid for them', () => {
    const d = zeroDisplacement(w, h);
    d.dx[3 * w + 4] = Infinity;
    const z = resampleDeformedDem(dem, d, ms);
    expect(z[3 * w + 4]).toBeNaN(); // its triangles are gone, and nothing else lands on its centre
    expect(z[0]).toBe(dem.elevations[0]);
  });

  it('exports a single float32 band with the input georef and the nodata value, readable by geotiff.js', async () => {
    const d = zeroDisplacement(w, h);
    d.dx.fill(30);
    const bytes = exportDeformedDem(dem, d, ms);
    const { img, bands } = await readBack(bytes);
    expect([img.getWidth(), img.getHeight(), bands.length]).toEqual([w, h, 1]);
    expect(img.getBoundingBox()).toEqual([500000, 4100000 - 30 * h, 500000 + 30 * w, 4100000]);
    expect(img.getGeoKeys()!.ProjectedCSTypeGeoKey).toBe(32632);
    expect(img.getGDALNoData()).toBe(EXPORT_NODATA);
    expect(bands[0][0]).toBe(Math.fround(EXPORT_NODATA));
    expect(bands[0][1]).toBe(dem.elevations[0]);
  });

  it('resamples a deformed real DEM with voids and agrees with the vertices that land on centres', async () => {
    const real = await readTiffDem('test/everest_srtm3_lzw.tif', [500, 500, 580, 560]);
    const rms = modelSpaceFor(real);
    const a = gridToModelTransform(real, rms);
    const [px, py] = gridToModel(a, 40, 30);
    const d = deformGridReference(gridPointsFor(real, rms), [
      { kind: 'vertical', p: [px, py, 6000], q: [px, py, 6500], radius: 0, strength: 0 },
    ], DEFAULT_PARAMS);
    const z = resampleDeformedDem(real, d, rms);
    // Vertical handles move nothing sideways, so this is elevation + dz wherever the input has data.
    for (let i = 0; i < z.length; i++) {
      if (real.elevations[i] === real.elevations[i]) expect(z[i]).toBe(Math.fround(real.elevations[i] + d.dz[i]));
    }
    const bytes = exportDeformedDem(real, d, rms);
    const { img } = await readBack(bytes);
    expect(img.getGeoKeys()!.GeographicTypeGeoKey).toBe(4326);
    const [x0, , , y1] = img.getBoundingBox();
    expect(x0).toBeCloseTo(real.georef.transform[0], 10);
    expect(y1).toBeCloseTo(real.georef.transform[3], 10);
  });

  it('round-trips through the project\'s own DEM reader: same grid, georef, values and voids', async () => {
    const real = await readTiffDem('test/eudem_subset_N2000000E4000000_epsg3035.tif');
    const rms = modelSpaceFor(real);
    const d = zeroDisplacement(42, 42);
    for (let i = 0; i < d.dz.length; i++) d.dz[i] = 100;
    for (const compression of ['deflate', 'none'] as const) {
      const back = await readDem(exportDeformedDem(real, d, rms, { compression }), { name: 'deformed.tif' });
      expect([back.width, back.height]).toEqual([42, 42]);
      expect(back.georef.epsg).toBe(3035);
      expect(back.georef.transform).toEqual(real.georef.transform);
      for (let i = 0; i < 42 * 42; i++) {
        if (real.elevations[i] !== real.elevations[i]) expect(back.elevations[i]).toBeNaN();
        else expect(back.elevations[i]).toBe(Math.fround(real.elevations[i] + 100));
      }
    }
  });
});
