// The app's state transitions (src/ui/store.ts) that decide what a new terrain keeps of the old piece of work.
import { describe, expect, it } from 'vitest';
import { INITIAL_STATE, reduce } from '../../src/ui/store';
import { BENDING_PRESETS, DEFAULT_BENDING } from '../../src/core/bending';
import type { Dem } from '../../src/core/dem';

const dem = (name: string, size: number): Dem => ({
  name, width: size, height: size, elevations: new Float32Array(size * size).fill(100), dtype: 'float32', nodata: null,
  georef: { transform: [0, 30, 0, size * 30, 0, -30], epsg: 32654, wkt: null, unit: 'metre', rasterType: 'PixelIsArea' },
} as unknown as Dem);

describe('loading another DEM', () => {
  it('starts a new piece of work: no handles, no selection, no drape, and no bending', () => {
    const bent = BENDING_PRESETS.berann({ direction: 0, length: 30_000 });
    expect(bent).not.toEqual(DEFAULT_BENDING);
    const a = dem('a.tif', 8);
    let s = reduce(INITIAL_STATE, { type: 'demLoaded', fullDem: a, dem: a, level: 0, levelCount: 1 });
    s = reduce(s, { type: 'addHandle', handle: { id: 'h1', kind: 'point', from: [10, 10, 100], to: [20, 10, 100] } });
    s = reduce(s, { type: 'setBending', bending: bent });
    expect(s.handles).toHaveLength(1);
    expect(s.bending).toEqual(bent);
    const b = dem('b.tif', 16);
    s = reduce(s, { type: 'demLoaded', fullDem: b, dem: b, level: 0, levelCount: 1 });
    expect(s.fullDem).toBe(b);
    expect(s.handles).toEqual([]);
    expect(s.selection).toEqual([]);
    expect(s.drape).toBeNull();
    expect(s.bending).toEqual(DEFAULT_BENDING);
  });

  it("keeps the view settings (exaggeration): they are the cartographer's, not the terrain's", () => {
    const a = dem('a.tif', 8);
    let s = reduce(INITIAL_STATE, { type: 'demLoaded', fullDem: a, dem: a, level: 0, levelCount: 1 });
    s = reduce(s, { type: 'setExaggeration', value: 2.5 });
    s = reduce(s, { type: 'demLoaded', fullDem: a, dem: a, level: 0, levelCount: 1 });
    expect(s.exaggeration).toBe(2.5);
  });
});
