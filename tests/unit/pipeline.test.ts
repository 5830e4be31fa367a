import { describe, expect, it } from 'vitest';
import { DemError, type Dem } from '../../src/core/dem';
import { demHashWarning, deformForProject, exportBytes, prepareDeformation } from '../../src/core/pipeline';
import { newProject, parseProject, type Project } from '../../src/core/project';
import type { GridPoints } from '../../src/core/deformation/reference';
import { modelSpaceFor } from '../../src/core/model-space';

const W = 24, H = 18;
const T: [number, number, number, number, number, number] = [138.0, 0.001, 0, 35.5, 0, -0.001];

function terrain(voids: number[] = []): Dem {
  const z = new Float32Array(W * H);
  for (let r = 0; r < H; r++) for (let c = 0; c < W; c++) z[r * W + c] = 1000 + 10 * c + 5 * r;
  for (const i of voids) z[i] = NaN;
  return {
    name: 'synthetic.tif', width: W, height: H, elevations: z, nodata: -32768, dtype: 'int16', notices: [],
    georef: { transform: T, epsg: 4326, wkt: null, geographic: true, unit: 'degree', rasterType: 'PixelIsArea' },
  };
}

/** CRS coordinates of the centre of cell (col, row): where that grid vertex sits. */
const cell = (col: number, row: number): [number, number] => [T[0] + (col + 0.5) * T[1], T[3] + (row + 0.5) * T[5]];
const zAt = (col: number, row: number) => 1000 + 10 * col + 5 * row;

function project(handles: unknown[], extra: Record<string, unknown> = {}): Project {
  return parseProject({ ...newProject({ name: 'synthetic.tif', sha256: 'c'.repeat(64), source: 'file' }), handles, ...extra });
}

describe('deformForProject', () => {
  const [px, py] = cell(5, 6);
  const [qx, qy] = cell(7, 6);
  const [vx, vy] = cell(18, 12);
  const p = project([
    { id: 'move', kind: 'point', from: [px, py, zAt(5, 6)], to: [qx, qy, zAt(5, 6) + 300] },
    { id: 'sink', kind: 'vertical', from: [vx, vy, zAt(18, 12)], to: [vx + 1, vy, zAt(18, 12) - 200] },
  ]);

  it('moves the vertex under a point handle exactly to its target, in model metres', async () => {
    const dem = terrain();
    const r = await deformForProject(dem, p);
    const ms = modelSpaceFor(dem);
    const i = 6 * W + 5;
    expect(r.displacement.dx[i]).toBeCloseTo((qx - px) * ms.scale[0], 2);
    expect(r.displacement.dy[i]).toBeCloseTo(0, 3);
    expect(r.displacement.dz[i]).toBeCloseTo(300, 3);
    // The vertical handle's vertex goes straight down, whatever its stored `to` says horizontally.
    const k = 12 * W + 18;
    expect(r.displacement.dz[k]).toBeCloseTo(-200, 3);
    expect(r.controlPoints).toHaveLength(2);
    expect(r.warnings).toEqual([]);
    expect(r.dem).toBe(dem);
  });

  it('uses the deform function it is given, with the grid and control points', async () => {
    const calls: [number, number, number][] = [];
    const r = await deformForProject(terrain(), p, {
      deform: async (g: GridPoints, cps) => {
        calls.push([g.width, g.height, cps.length]);
        const n = g.width * g.height;
        return { width: g.width, height: g.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n).fill(7) };
      },
    });
    expect(calls).toEqual([[W, H, 2]]);
    expect(r.displacement.dz[0]).toBe(7);
  });

  it('fills the interior voids on a copy by default, and the ones at the border too with fillVoids: \'all\'', async () => {
    const border = [3, 4], interior = [5 * W + 9, 5 * W + 10];
    const dem = terrain([...border, ...interior]);
    const plain = await deformForProject(dem, p);
    expect(plain.filledVoids).toBe(interior.length);
    expect(plain.emptyVoids).toBe(border.length);
    for (const i of border) expect(Number.isNaN(plain.displacement.dz[i])).toBe(true);
    for (const i of interior) expect(Number.isNaN(plain.displacement.dz[i])).toBe(false);
    expect(plain.dem.notices.length).toBe(2); // the cells filled, the cells left empty
    const filled = await deformForProject(dem, p, { fillVoids: 'all' });
    expect(filled.filledVoids).toBe(border.length + interior.length);
    expect(filled.emptyVoids).toBe(0);
    expect(filled.dem.elevations.some((z) => Number.isNaN(z))).toBe(false);
    expect(filled.displacement.dz.some((z) => Number.isNaN(z))).toBe(false);
    // The caller's DEM is untouched.
    expect(Number.isNaN(dem.elevations[3])).toBe(true);
    expect(Number.isNaN(dem.elevations[interior[0]])).toBe(true);
    expect(dem.notices).toEqual([]);
    expect(filled.dem.notices.length).toBe(1);
  });

  it('warns about handles outside the DEM, naming them', () => {
    const far = project([{ id: 'lost', kind: 'point', from: [35.3, 138.7, 1000], to: [35.3, 138.7, 1100] }]);
    const r = prepareDeformation(terrain(), far);
    expect(r.warnings).toEqual([expect.stringMatching(/^synthetic\.tif: handle "lost" lies outside the DEM's extent/)]);
  });

  it('deforms a pyramid level with the handles in the same place', async () => {
    const dem = terrain();
    const r = await deformForProject(dem, p, { level: 1 });
    expect([r.dem.width, r.dem.height]).toEqual([W / 2, H / 2]);
    expect(r.displacement.dz.length).toBe((W / 2) * (H / 2));
    expect(r.modelSpace).toEqual(modelSpaceFor(dem));
    // Level-1 vertex (2, 3) covers level-0 cells 4–5 × 6–7, where the raised handle sits (cell 5, 6).
    expect(r.displacement.dz[3 * (W / 2) + 2]).toBeGreaterThan(150);
  });

  it('refuses a level the DEM does not have', () => {
    // 24 × 18 → 12 × 9 → 6 × 4 → 3 × 2: levels 0 to 3.
    expect(() => prepareDeformation(terrain(), p, { level: 4 })).toThrow(DemError);
    expect(() => prepareDeformation(terrain(), p, { level: 4 })).toThrow(/synthetic\.tif has pyramid levels 0 to 3; level 4 does not exist/);
    expect(() => prepareDeformation(terrain(), p, { level: 3 })).not.toThrow();
  });
});

describe('demHashWarning', () => {
  const p = project([]);
  it('is null for the project\'s DEM, a sentence otherwise', () => {
    expect(demHashWarning(p, 'c'.repeat(64), 'a.tif')).toBeNull();
    expect(demHashWarning(p, 'C'.repeat(64), 'a.tif')).toBeNull();
    expect(demHashWarning(p, 'd'.repeat(64), 'a.tif')).toMatch(/^a\.tif does not match the project's DEM \(synthetic\.tif, sha256 cccccccccccc…, this file dddddddddddd…\); handles may be misplaced\.$/);
  });
});

describe('demHashWarning for an https DEM recorded by its identity (dem.remote)', () => {
  const big = (remote: { size?: number; version?: string }) =>
    parseProject({ ...JSON.parse(JSON.stringify(newProject({ name: 'big.tif', sha256: 'e'.repeat(64), source: 'https://h.example/big.tif' }))),
      dem: { name: 'big.tif', sha256: 'e'.repeat(64), source: 'https://h.example/big.tif', remote } });
  it('checks the size, not the SHA-256 (which is that of the identity, not of the bytes)', () => {
    expect(demHashWarning(big({ size: 5_000_000_000, version: '"v1"' }), 'd'.repeat(64), 'big.tif', 5_000_000_000)).toBeNull();
    expect(demHashWarning(big({ size: 5_000_000_000 }), 'd'.repeat(64), 'big.tif', 4_000)).toMatch(/^big\.tif is not the size of the project's DEM \(big\.tif, 5000000000 bytes at https:\/\/h\.example\/big\.tif; this file 4000 bytes\)/);
    expect(demHashWarning(big({}), 'd'.repeat(64), 'big.tif', 4_000)).toBeNull();
  });
  it('the schema takes dem.remote with a whole size and a printable version only', () => {
    expect(() => big({ size: 1.5 })).toThrow(/remote/);
    expect(() => big({ version: 'a\u001b[2Kb' })).toThrow(/control characters/);
    expect(() => big({ version: 'x'.repeat(257) })).toThrow(/remote/);
  });
});
