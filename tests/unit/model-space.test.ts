import { describe, it, expect } from 'vitest';
import { modelSpaceFor, crsToModel, modelToCrs, gridToModelTransform, gridToModel, modelToGrid } from '../../src/core/model-space';
import type { Georef } from '../../src/core/dem';

const utm: Georef = { transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };

describe('model space', () => {
  it('puts the local origin at the extent centre of a projected DEM', () => {
    const ms = modelSpaceFor({ width: 100, height: 200, georef: utm });
    expect(ms.origin).toEqual([501500, 4097000]);
    expect(crsToModel(ms, 501500, 4097000)).toEqual([0, 0]);
    expect(crsToModel(ms, 501530, 4097000)).toEqual([30, 0]);
  });

  it('converts US survey feet to metres', () => {
    const ms = modelSpaceFor({ width: 10, height: 10, georef: { ...utm, unit: 'us-survey-foot' } });
    const [x] = crsToModel(ms, ms.origin[0] + 3937, ms.origin[1]);
    expect(x).toBeCloseTo(1200, 9);
  });

  it('uses a local equirectangular projection for a geographic DEM', () => {
    const g: Georef = { transform: [138, 1 / 3600, 0, 36, 0, -1 / 3600], epsg: 4326, wkt: null, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' };
    const ms = modelSpaceFor({ width: 3600, height: 3600, georef: g });
    // One arc-second of latitude at 35.5° N is about 30.82 m; of longitude about 25.17 m.
    const [x, y] = crsToModel(ms, ms.origin[0] + 1 / 3600, ms.origin[1] + 1 / 3600);
    expect(y).toBeCloseTo(30.82, 1);
    expect(x).toBeCloseTo(25.17, 1);
    const back = modelToCrs(ms, x, y);
    expect(back[0]).toBeCloseTo(ms.origin[0] + 1 / 3600, 12);
  });

  it('places grid vertices at cell centres and inverts exactly', () => {
    const ms = modelSpaceFor({ width: 100, height: 200, georef: utm });
    const a = gridToModelTransform({ georef: utm }, ms);
    expect(gridToModel(a, 0, 0)).toEqual([500015 - 501500, 4099985 - 4097000]);
    const [c, r] = modelToGrid(a, ...gridToModel(a, 17.25, 33.5));
    expect(c).toBeCloseTo(17.25, 12);
    expect(r).toBeCloseTo(33.5, 12);
  });
});
