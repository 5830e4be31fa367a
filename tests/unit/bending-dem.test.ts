import './readers/worker-shim';
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { readDem } from '../../src/core/readers';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { deformGridReference } from '../../src/core/deformation/reference';
import { modelSpaceFor, crsToModel } from '../../src/core/model-space';
import { applyBending, bendingFrame, bendPoint, BENDING_PRESETS, compileBending, unbendPoint } from '../../src/core/bending';
import type { ControlPoint, Vec3 } from '../../src/core/handle';

const FILE = fileURLToPath(new URL('../../../shared/data/samples/frontrange_srtmgl3.tif', import.meta.url));

describe('bending a real DEM (Front Range, SRTMGL3, 758²)', () => {
  it('applyBending after a local deformation gives finite positions that match bendPoint', async () => {
    const dem = await readDem(new Uint8Array(readFileSync(FILE)), { name: 'frontrange_srtmgl3.tif' });
    const ms = modelSpaceFor(dem);
    const grid = gridPointsFor(dem, ms);
    // Longs Peak (−105.615°, 40.255°) lifted 800 m and pushed 2 km east; one counterweight far away.
    const [px, py] = crsToModel(ms, -105.615, 40.255);
    const [cx, cy] = crsToModel(ms, -105.3, 40.0);
    const cps: ControlPoint[] = [
      { kind: 'point', p: [px, py, 4300], q: [px + 2000, py, 5100], radius: 0, strength: 0 },
      { kind: 'point', p: [cx, cy, 1700], q: [cx, cy, 1700], radius: 0, strength: 0 },
    ];
    const d = deformGridReference(grid, cps, { method: 'idw', exponent: 2, alpha: 1, influenceRadius: 15000 });
    const direction = 20;
    const frame = bendingFrame(grid, { axis: { direction } });
    expect(frame.base).toBeGreaterThan(1500); expect(frame.base).toBeLessThan(1600);
    expect(frame.length).toBeGreaterThan(50_000); expect(frame.length).toBeLessThan(120_000);
    const b = BENDING_PRESETS.berann(frame);
    const tb = compileBending(frame, b);
    const out = applyBending(grid, d, b, tb);

    const n = grid.width * grid.height;
    let finite = 0, maxShift = 0;
    for (let i = 0; i < n; i++) {
      if (Number.isFinite(out.dx[i]) && Number.isFinite(out.dy[i]) && Number.isFinite(out.dz[i])) finite++;
      maxShift = Math.max(maxShift, Math.abs(out.dz[i]));
    }
    expect(finite).toBe(n);
    expect(maxShift).toBeGreaterThan(1000); // the background really is bent down

    const a = grid.transform;
    for (let i = 0; i < n; i += 9973) {
      const col = i % grid.width, row = Math.floor(i / grid.width);
      const v: Vec3 = [a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], grid.elevations[i]];
      const moved: Vec3 = [v[0] + d.dx[i], v[1] + d.dy[i], v[2] + d.dz[i]];
      const w = bendPoint(frame, tb, moved);
      // float32 displacements of up to some km: a few mm.
      expect(Math.abs(v[0] + out.dx[i] - w[0])).toBeLessThan(0.01);
      expect(Math.abs(v[1] + out.dy[i] - w[1])).toBeLessThan(0.01);
      expect(Math.abs(v[2] + out.dz[i] - w[2])).toBeLessThan(0.01);
      const back = unbendPoint(frame, tb, w);
      for (let k = 0; k < 3; k++) expect(back[k]).toBeCloseTo(moved[k], 5);
    }
  });
});
