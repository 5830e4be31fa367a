/** The pure parts of the fields that say no: the ranges in words, the judgement of a field's text (src/ui/panels/
 *  fields.ts) and the distance of a handle beyond the DEM (src/ui/far-handles.ts). */
import { describe, expect, it } from 'vitest';
import { describeRange, judgeNumber } from '../../src/ui/panels/fields';
import { distanceBeyondDem, farHandlesWarning } from '../../src/ui/far-handles';
import { MAX_COORDINATE, MAX_LENGTH, MIN_LENGTH } from '../../src/core/project/bounds';
import { handleSchema } from '../../src/core/project/schema';
import type { Georef } from '../../src/core/dem';
import type { Handle } from '../../src/core/handle';

const RADIUS = { min: MIN_LENGTH, max: MAX_LENGTH, minOpen: true, maxOpen: true, unit: ' m' };
const COORD = { min: -MAX_COORDINATE, max: MAX_COORDINATE, minOpen: true, maxOpen: true };

describe('judgeNumber', () => {
  it('says why a value is refused, in the range of the field', () => {
    expect(describeRange({ min: 0.1, max: 20 })).toBe('from 0.1 to 20');
    expect(describeRange(RADIUS)).toBe('more than 0.001 m and less than 100,000,000 m');
    expect(judgeNumber('50', false, { min: 0.1, max: 20 }, 'Vertical exaggeration')).toEqual({ problem: 'Vertical exaggeration must be from 0.1 to 20.' });
    expect(judgeNumber('', false, { min: 1, max: 10 }, 'Exponent t')).toEqual({ problem: 'Exponent t needs a value from 1 to 10.' });
    expect(judgeNumber('', true, { min: 1, max: 10 }, 'Exponent t')).toMatchObject({ problem: expect.stringMatching(/not a number/) });
    expect(judgeNumber(' 2.5 ', false, { min: 1, max: 10 }, 'Exponent t')).toEqual({ value: 2.5 });
  });

  it('accepts exactly what the project schema accepts at the open and closed ends', () => {
    const base: Handle = { id: 'h1', kind: 'radial', from: [0, 0, 0], to: [0, 0, 0], radius: 1, strength: 0 };
    for (const r of [MIN_LENGTH, MIN_LENGTH * 1.001, 5000, MAX_LENGTH * 0.999, MAX_LENGTH]) {
      expect('value' in judgeNumber(String(r), false, RADIUS, 'r'), `radius ${r}`).toBe(handleSchema.safeParse({ ...base, radius: r }).success);
    }
    for (const x of [-MAX_COORDINATE, -MAX_COORDINATE + 1, MAX_COORDINATE - 1, MAX_COORDINATE]) {
      expect('value' in judgeNumber(String(x), false, COORD, 'x'), `x ${x}`).toBe(handleSchema.safeParse({ ...base, to: [x, 0, 0] }).success);
    }
  });
});

describe('distanceBeyondDem', () => {
  // 100 × 50 cells of 30 m, UTM-like.
  const georef: Georef = { transform: [500_000, 30, 0, 4_000_000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };
  const dem = { width: 100, height: 50, georef };

  it('is 0 inside, and metres beyond the nearest edge outside', () => {
    expect(distanceBeyondDem(dem, 501_500, 3_999_000)).toEqual({ beyond: 0, extent: 3000 });
    expect(distanceBeyondDem(dem, 503_000 + 400, 3_999_000).beyond).toBeCloseTo(400, 6);
    expect(distanceBeyondDem(dem, 500_000 - 300, 4_000_000 + 400).beyond).toBeCloseTo(500, 6);
  });

  it('warns only of a handle whose moved point is more than one extent out', () => {
    const h = (id: string, x: number): Handle => ({ id, kind: 'point', from: [501_500, 3_999_000, 0], to: [x, 3_999_000, 0] });
    expect(farHandlesWarning(dem, [h('h1', 501_500)], [h('h1', 503_000 + 2900)])).toBeNull();
    expect(farHandlesWarning(dem, [h('h1', 501_500)], [h('h1', 503_000 + 3100)])).toBe(
      'Handle h1 is far outside the DEM: 3.1 km beyond its edge, farther than the DEM is wide. Undo (Ctrl+Z) puts it back.');
    // Already far out and not moved again: not repeated.
    expect(farHandlesWarning(dem, [h('h1', 510_000), h('h2', 501_500)], [h('h1', 510_000), h('h2', 501_600)])).toBeNull();
  });
});
