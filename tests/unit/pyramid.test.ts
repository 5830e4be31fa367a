import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import type { Dem, Georef } from '../../src/core/dem';
import { levelCount, levelForBudget, levelSize, pyramidLevel } from '../../src/core/pyramid';
import { modelSpaceFor, extentCentre, gridToModelTransform, modelToGrid, crsToModel } from '../../src/core/model-space';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { deformGridReference, displacementAt } from '../../src/core/deformation/reference';
import type { ControlPoint } from '../../src/core/handle';
import { DEFAULT_PARAMS } from '../../src/core/deformation/params';

const utm: Georef = { transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };
const geo: Georef = { transform: [138.5, 1 / 3600, 0, 35.6, 0, -1 / 3600], epsg: 4326, wkt: null, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' };

function demOf(width: number, height: number, f: (c: number, r: number) => number, georef: Georef = utm): Dem {
  const elevations = new Float32Array(width * height);
  for (let r = 0; r < height; r++) for (let c = 0; c < width; c++) elevations[r * width + c] = f(c, r);
  return { name: 'test.tif', width, height, elevations, georef, nodata: null, dtype: 'float32', notices: [] };
}

describe('pyramid levels', () => {
  it('level 0 is the DEM itself; each level halves (floor) the size', () => {
    const dem = demOf(101, 64, () => 1);
    expect(pyramidLevel(dem, 0)).toBe(dem);
    const l1 = pyramidLevel(dem, 1), l2 = pyramidLevel(dem, 2);
    expect([l1.width, l1.height]).toEqual([50, 32]);
    expect([l2.width, l2.height]).toEqual([25, 16]);
    expect(levelSize(dem, 2)).toEqual({ width: 25, height: 16 });
    expect(() => pyramidLevel(dem, -1)).toThrow(/whole number/);
  });

  it('keeps the extent centre and the model space at every level, for odd and even sizes', () => {
    fc.assert(fc.property(fc.integer({ min: 4, max: 300 }), fc.integer({ min: 4, max: 300 }), fc.constantFrom(utm, geo), (w, h, g) => {
      const dem = demOf(w, h, () => 0, g);
      const ms0 = modelSpaceFor(dem);
      for (let l = 1; l <= 2; l++) {
        const d = pyramidLevel(dem, l);
        const c0 = extentCentre(w, h, dem.georef.transform), c = extentCentre(d.width, d.height, d.georef.transform);
        expect(c[0]).toBeCloseTo(c0[0], 9); expect(c[1]).toBeCloseTo(c0[1], 9);
        const ms = modelSpaceFor(d);
        expect(ms.scale[0]).toBeCloseTo(ms0.scale[0], 9); expect(ms.scale[1]).toBeCloseTo(ms0.scale[1], 9);
        // Cell size doubles per level.
        expect(d.georef.transform[1]).toBeCloseTo(dem.georef.transform[1] * 2 ** l, 12);
        expect(d.georef.transform[5]).toBeCloseTo(dem.georef.transform[5] * 2 ** l, 12);
        // The coarse extent lies within the fine one and loses at most one fine cell per side per odd halving.
        const t = d.georef.transform, t0 = dem.georef.transform;
        expect(t[0]).toBeGreaterThanOrEqual(t0[0] - 1e-9);
        expect(t[0] - t0[0]).toBeLessThanOrEqual((2 ** l - 1) * t0[1] / 2 + 1e-9);
      }
    }), { numRuns: 40 });
  });

  it('averages exactly: a linear surface stays linear (cell value = value at the cell centre)', () => {
    fc.assert(fc.property(fc.integer({ min: 4, max: 80 }), fc.integer({ min: 4, max: 80 }), fc.double({ min: -5, max: 5, noNaN: true }), fc.double({ min: -5, max: 5, noNaN: true }), (w, h, gx, gy) => {
      const fine = demOf(w, h, (c, r) => 1000 + gx * (c + 0.5) + gy * (r + 0.5));
      const ms = modelSpaceFor(fine);
      const coarse = pyramidLevel(fine, 1);
      const ac = gridToModelTransform(coarse, ms), af = gridToModelTransform(fine, ms);
      for (let r = 0; r < coarse.height; r++) for (let c = 0; c < coarse.width; c++) {
        // The coarse vertex in fine (fractional) grid coordinates.
        const x = ac[0] + c * ac[1], y = ac[3] + r * ac[5];
        const [fc_, fr] = modelToGrid(af, x, y);
        expect(coarse.elevations[r * coarse.width + c]).toBeCloseTo(1000 + gx * (fc_ + 0.5) + gy * (fr + 0.5), 3);
      }
    }), { numRuns: 30 });
  });

  it('is NaN-aware: void cells drop out of the average, all-void footprints stay void', () => {
    const dem = demOf(4, 4, (c, r) => 10 * r + c);
    dem.elevations[0] = NaN; // footprint of coarse (0,0): 0, 1, 4, 5 → (1 + 10 + 11) / 3
    for (const i of [2, 3, 6, 7]) dem.elevations[i] = NaN; // footprint of coarse (1,0): all void
    const l1 = pyramidLevel(dem, 1);
    expect(l1.elevations[0]).toBeCloseTo((1 + 10 + 11) / 3, 5);
    expect(Number.isNaN(l1.elevations[1])).toBe(true);
    expect(l1.elevations[2]).toBeCloseTo((20 + 21 + 30 + 31) / 4, 5);
  });

  it('counts levels and picks the finest level within a vertex budget', () => {
    const dem = demOf(1712, 1425, () => 0);
    // 1712×1425 → 856×712 → 428×356 → 214×178 → 107×89 → (53×44 < 64)
    expect(levelCount(dem)).toBe(5);
    expect(levelCount(dem, 100)).toBe(4);
    expect(levelCount(demOf(50, 50, () => 0))).toBe(1);
    expect(levelForBudget(dem, 1712 * 1425)).toBe(0);
    expect(levelForBudget(dem, 1712 * 1425 - 1)).toBe(1);
    expect(levelForBudget(dem, 300_000)).toBe(2);
    expect(levelForBudget(dem, 1)).toBeGreaterThan(5);
  });

  it('handles in model space apply unchanged: level-1 deformation ≈ level-0 deformation at the same points', () => {
    const fine = demOf(129, 128, (c, r) => 1500 + 300 * Math.sin(c / 15) * Math.cos(r / 11), geo);
    const ms = modelSpaceFor(fine);
    const [x0, y0] = crsToModel(ms, 138.5 + 40 / 3600, 35.6 - 50 / 3600);
    const [x1, y1] = crsToModel(ms, 138.5 + 90 / 3600, 35.6 - 80 / 3600);
    const cps: ControlPoint[] = [
      { kind: 'point', p: [x0, y0, 1800], q: [x0 + 300, y0 - 200, 2100], radius: 0, strength: 0 },
      { kind: 'point', p: [x1, y1, 1500], q: [x1, y1, 1500], radius: 0, strength: 0 },
    ];
    const gf = gridPointsFor(fine, ms);
    const df = deformGridReference(gf, cps, DEFAULT_PARAMS);
    const coarse = pyramidLevel(fine, 1);
    expect(modelSpaceFor(coarse)).toEqual(ms);
    const gc = gridPointsFor(coarse);
    let maxErr = 0, maxDisp = 0;
    for (let r = 1; r < coarse.height - 1; r++) for (let c = 1; c < coarse.width - 1; c++) {
      const x = gc.transform[0] + c * gc.transform[1], y = gc.transform[3] + r * gc.transform[5];
      const d = displacementAt([x, y, coarse.elevations[r * coarse.width + c]], cps, DEFAULT_PARAMS);
      // Bilinear sample of the fine displacement at the same model point.
      const [fcol, frow] = modelToGrid(gf.transform, x, y);
      const c0 = Math.floor(fcol), r0 = Math.floor(frow), u = fcol - c0, v = frow - r0;
      const at = (k: 'dx' | 'dy' | 'dz') => {
        const A = df[k], W = gf.width, i = r0 * W + c0;
        return (1 - u) * (1 - v) * A[i] + u * (1 - v) * A[i + 1] + (1 - u) * v * A[i + W] + u * v * A[i + W + 1];
      };
      maxErr = Math.max(maxErr, Math.abs(at('dx') - d[0]), Math.abs(at('dy') - d[1]), Math.abs(at('dz') - d[2]));
      maxDisp = Math.max(maxDisp, Math.hypot(d[0], d[1], d[2]));
    }
    expect(maxDisp).toBeGreaterThan(100);
    expect(maxErr).toBeLessThan(0.05 * maxDisp);
  });
});
