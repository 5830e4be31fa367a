import { describe, expect, it } from 'vitest';
import type { Georef } from '../../src/core/dem';
import { gridExtent, modelExtent } from '../../src/core/extent';
import { gridToModelTransform, modelSpaceFor } from '../../src/core/model-space';

const utm: Georef = { transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };

describe('modelExtent', () => {
  it('measures a projected DEM in metres, centred on its own origin', () => {
    const e = modelExtent({ width: 100, height: 200, georef: utm });
    expect(e.cell).toEqual([30, 30]);
    expect(e.size).toEqual([3000, 6000]);
    expect(e.longer).toBe(6000);
    expect(e.centre[0]).toBeCloseTo(0, 9);
    expect(e.centre[1]).toBeCloseTo(0, 9);
  });

  it('converts feet, and degrees with the local projection', () => {
    expect(modelExtent({ width: 10, height: 10, georef: { ...utm, transform: [0, 3937, 0, 0, 0, -3937], unit: 'us-survey-foot' } }).size[0]).toBeCloseTo(12000, 6);
    const g: Georef = { transform: [138, 1 / 3600, 0, 36, 0, -1 / 3600], epsg: 4326, wkt: null, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' };
    const e = modelExtent({ width: 3600, height: 3600, georef: g });
    // An arc-second at 35.5° N: about 25.17 m of longitude and 30.82 m of latitude; the tile is taller than wide.
    expect(e.cell[0]).toBeCloseTo(25.17, 1);
    expect(e.cell[1]).toBeCloseTo(30.82, 1);
    expect(e.longer).toBeCloseTo(3600 * e.cell[1], 6);
  });

  it('measures a rotated grid along its own sides', () => {
    const c = Math.cos(Math.PI / 6) * 10, s = Math.sin(Math.PI / 6) * 10;
    const e = modelExtent({ width: 40, height: 20, georef: { ...utm, transform: [0, c, s, 0, s, -c] } });
    expect(e.cell[0]).toBeCloseTo(10, 9);
    expect(e.cell[1]).toBeCloseTo(10, 9);
    expect(e.longer).toBeCloseTo(400, 9);
  });

  it("measures a level in a finer level's model space, off its origin", () => {
    const fine = { width: 100, height: 200, georef: utm };
    const ms = modelSpaceFor(fine);
    const part = { width: 10, height: 10, georef: { ...utm, transform: [500000, 30, 0, 4100000, 0, -30] as Georef['transform'] } };
    const e = modelExtent(part, ms);
    // The top-left 300 m square, whose centre is 1350 m west and 2850 m north of the fine DEM's centre.
    expect(e.centre[0]).toBeCloseTo(-1350, 9);
    expect(e.centre[1]).toBeCloseTo(2850, 9);
    expect(gridExtent(gridToModelTransform(part, ms), 10, 10)).toEqual(e);
  });
});
