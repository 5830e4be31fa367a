// The CLI's displacement export learns whether any displacement is a void (NaN) from the analysis' one pass over the
// displacement (displacementExtremes, src/cli/report.ts) and hands it to the GeoTIFF (displacementTiffOptions'
// `voids`), instead of searching the three bands once more before the strips can compress (issue #11).
import './readers/worker-shim';
import { describe, expect, it } from 'vitest';
import { displacementExtremes } from '../../src/cli/report';
import { displacementTiffOptions, exportDisplacementTiff } from '../../src/core/export/displacement-tiff';
import { EXPORT_NODATA } from '../../src/core/export/nodata';
import { modelSpaceFor } from '../../src/core/model-space';
import type { Displacement } from '../../src/core/deformation/reference';
import { syntheticDem, zeroDisplacement } from './export/helpers';

const W = 7, H = 5;
const dem = syntheticDem(W, H, (c, r) => 100 + c + r);
const grid = { width: W, height: H, transform: [0, 10, 0, 50, 0, -10] as [number, number, number, number, number, number], elevations: dem.elevations };

function displacement(set: (d: Displacement) => void): Displacement {
  const d = zeroDisplacement(W, H);
  for (let i = 0; i < W * H; i++) { d.dx[i] = 0.5 * (i % 3); d.dy[i] = -0.25 * (i % 5); d.dz[i] = i % 2; }
  set(d);
  return d;
}

describe('displacementExtremes', () => {
  it('finds a void in any one band, wherever it is, and none when there is none', () => {
    const ms = modelSpaceFor(dem);
    expect(displacementExtremes(grid, displacement(() => {}), ms).voids).toBe(false);
    for (const band of ['dx', 'dy', 'dz'] as const) {
      for (const at of [0, 17, W * H - 1]) {
        expect(displacementExtremes(grid, displacement((d) => { d[band][at] = NaN; }), ms).voids, `${band}[${at}]`).toBe(true);
      }
    }
    // A void where the displacement would have been the largest changes neither the largest nor where it is.
    const big = displacementExtremes(grid, displacement((d) => { d.dx[20] = 40; }), ms);
    expect(big.horizontal.at?.col).toBe(20 % W);
    const voided = displacementExtremes(grid, displacement((d) => { d.dx[20] = 40; d.dy[3] = NaN; }), ms);
    expect(voided.horizontal).toEqual(big.horizontal);
    expect(voided.voids).toBe(true);
  });

  it('tells the displacement GeoTIFF what hasNaN would: the same file either way', () => {
    const ms = modelSpaceFor(dem);
    for (const d of [displacement(() => {}), displacement((d) => { d.dz[9] = NaN; })]) {
      const { voids } = displacementExtremes(grid, d, ms);
      expect(displacementTiffOptions(dem, d, { voids }).nodata).toBe(voids ? EXPORT_NODATA : null);
      expect(exportDisplacementTiff(dem, d, { voids })).toEqual(exportDisplacementTiff(dem, d));
    }
  });

  it('is taken at its word by displacementTiffOptions (the bands are not searched again)', () => {
    const clean = displacement(() => {});
    expect(displacementTiffOptions(dem, clean).nodata).toBeNull();
    expect(displacementTiffOptions(dem, clean, { voids: true }).nodata).toBe(EXPORT_NODATA);
  });
});
