import { describe, it, expect } from 'vitest';
import { checkExportResult } from '../../src/cli/result-check';
import { displacementExtremes } from '../../src/cli/report';
import { modelSpaceFor } from '../../src/core/model-space';
import { gridPointsFor } from '../../src/core/deformation/grid';
import type { Dem } from '../../src/core/dem';

const W = 40, H = 30;
const dem: Dem = {
  name: 't.tif', width: W, height: H, elevations: new Float32Array(W * H).fill(500),
  georef: { transform: [500000, 30, 0, 4000000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' },
} as unknown as Dem;
const ms = modelSpaceFor(dem), grid = gridPointsFor(dem, ms);
const shift = (v: number) => ({ width: W, height: H, dx: new Float32Array(W * H).fill(3), dy: new Float32Array(W * H).fill(v), dz: new Float32Array(W * H).fill(1) });

describe('checkExportResult with the displacement extremes the analysis found', () => {
  it('passes a finite deformation without counting, and refuses a non-finite one whether or not it has them', () => {
    // 1e30 m is beyond what the extremes can vouch for: counted, and finite.
    for (const d of [shift(2), shift(-7), shift(1e30)]) {
      expect(() => checkExportResult('p.json', 'displacement', dem, grid, d, ms, displacementExtremes(grid, d, ms))).not.toThrow();
    }
    for (const bad of [Infinity, -Infinity, NaN]) {
      const d = shift(1);
      d.dy[77] = bad;
      const ex = displacementExtremes(grid, d, ms);
      for (const known of [ex, undefined]) {
        expect(() => checkExportResult('p.json', 'displacement', dem, grid, d, ms, known)).toThrow(/moves 1 of the 1,200 terrain points beyond any finite position/);
      }
    }
  });
});
