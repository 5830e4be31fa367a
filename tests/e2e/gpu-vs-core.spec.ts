/**
 * The GPU deformation (shaders/deformation.frag.glsl, read back from the displacement texture in Chromium/SwiftShader)
 * against the core's reference (src/core/deformation/reference.ts, run here in Node) on the very grid the view shows:
 * max |error| ≤ 1e-3 × max |displacement|, nodata where the reference has nodata.
 */
import { test, expect, type Page } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Dem } from '../../src/core/dem';
import type { ControlPoint, Vec3 } from '../../src/core/handle';
import type { DeformationParams } from '../../src/core/deformation/params';
import { deformGridReference, type GridPoints } from '../../src/core/deformation/reference';
import { gridPointsFor } from '../../src/core/deformation/grid';

const DATA = fileURLToPath(new URL('../../../shared/data/', import.meta.url));

async function ready(page: Page): Promise<void> {
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready', { timeout: 150_000 });
  await page.evaluate(() => window.berann.whenReady());
}

/** The DEM the view shows (the pyramid level the app chose), copied into Node. */
async function shownDem(page: Page): Promise<Dem> {
  const d = await page.evaluate(() => {
    const dem = window.berann.store.getState().dem!;
    return { ...dem, elevations: Array.from(dem.elevations, (z) => (z === z ? z : null)) };
  });
  return { ...d, elevations: Float32Array.from(d.elevations, (z) => (z === null ? NaN : z)) } as Dem;
}

/** Handles of every kind, placed relative to the grid; one sits exactly on a grid vertex (the coincidence case). */
function handlesFor(g: GridPoints): { cps: ControlPoint[]; onVertexIndex: number } {
  const a = g.transform;
  const cell = Math.hypot(a[1], a[4]);
  const extent = cell * Math.max(g.width, g.height);
  // The valid vertex nearest to a fractional grid position.
  const vertex = (fc: number, fr: number): [number, number] => {
    const c0 = Math.round(fc * (g.width - 1)), r0 = Math.round(fr * (g.height - 1));
    for (let rad = 0; rad < Math.max(g.width, g.height); rad++) {
      for (let r = Math.max(0, r0 - rad); r <= Math.min(g.height - 1, r0 + rad); r++) {
        for (let c = Math.max(0, c0 - rad); c <= Math.min(g.width - 1, c0 + rad); c++) {
          if (g.elevations[r * g.width + c] === g.elevations[r * g.width + c]) return [c, r];
        }
      }
    }
    throw new Error('The test DEM has no data.');
  };
  const at = (c: number, r: number, dz = 0): Vec3 =>
    [a[0] + c * a[1] + r * a[2], a[3] + c * a[4] + r * a[5], g.elevations[Math.round(r) * g.width + Math.round(c)] + dz];
  const move = (p: Vec3, dx: number, dy: number, dz: number): Vec3 => [p[0] + dx, p[1] + dy, p[2] + dz];
  const [c1, r1] = vertex(0.5, 0.45);
  const onVertex = at(c1, r1);
  const [c2, r2] = vertex(0.2, 0.3);
  const between = at(c2 + 0.37, r2 + 0.61, 40);
  const [c3, r3] = vertex(0.75, 0.2);
  const [c4, r4] = vertex(0.3, 0.75);
  const [c5, r5] = vertex(0.8, 0.8);
  const [c6, r6] = vertex(0.05, 0.95);
  const cps: ControlPoint[] = [
    { kind: 'point', p: onVertex, q: move(onVertex, 6 * cell, -3 * cell, 250), radius: 0, strength: 0 },
    { kind: 'point', p: between, q: move(between, -4 * cell, 5 * cell, -120), radius: 0, strength: 0 },
    { kind: 'vertical', p: at(c3, r3), q: at(c3, r3, 400), radius: 0, strength: 0 },
    { kind: 'radial', p: at(c4, r4), q: move(at(c4, r4), 2 * cell, 0, 60), radius: 0.18 * extent, strength: 0.6 },
    { kind: 'radial', p: at(c5, r5), q: at(c5, r5), radius: 0.12 * extent, strength: -0.5 },
    { kind: 'point', p: at(c6, r6), q: at(c6, r6), radius: 0, strength: 0 },
  ];
  return { cps, onVertexIndex: r1 * g.width + c1 };
}

function paramSets(g: GridPoints): Array<[string, DeformationParams]> {
  const extent = Math.hypot(g.transform[1], g.transform[4]) * Math.max(g.width, g.height);
  return [
    ['IDW, global', { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }],
    ['IDW t=3, influence radius', { method: 'idw', exponent: 3, alpha: 1, influenceRadius: 0.35 * extent }],
    ['MLS, global', { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null }],
    ['MLS α=1.5, influence radius', { method: 'mls', exponent: 2.5, alpha: 1.5, influenceRadius: 0.4 * extent }],
  ];
}

/**
 * Rigid MLS with an influence radius is discontinuous where a second handle comes into reach: with one handle in reach
 * there is no rotation, with two the angle is that of the pair however small the second weight is. A vertex within
 * float32's reach of the boundary (|d − R| below ~1e-6 of the coordinates) may fall on either side on the GPU, so
 * those vertices (a handful) are left out of the comparison, and counted.
 */
function onReachBoundary(g: GridPoints, i: number, cps: readonly ControlPoint[], p: DeformationParams): boolean {
  if (p.method !== 'mls' || p.influenceRadius === null) return false;
  const a = g.transform, c = i % g.width, r = (i - c) / g.width;
  const x = a[0] + c * a[1] + r * a[2], y = a[3] + c * a[4] + r * a[5];
  const band = 1e-6 * (p.influenceRadius + Math.hypot(x, y)); // ~10 float32 ulps of the coordinates
  return cps.some((h) => h.kind !== 'vertical' && Math.abs(Math.hypot(h.p[0] - x, h.p[1] - y) - p.influenceRadius!) < band);
}

async function compareAll(page: Page, edit: (d: Dem) => Dem = (d) => d,
  sets: (g: GridPoints) => Array<[string, DeformationParams]> = paramSets,
  drag: (cps: ControlPoint[], step: number) => ControlPoint[] = (cps) => cps, steps = 1): Promise<void> {
  const dem = edit(await shownDem(page));
  const grid = gridPointsFor(dem);
  const { cps: cps0, onVertexIndex: i } = handlesFor(grid);
  for (const [label0, params] of sets(grid)) for (let step = 0; step < steps; step++) {
    const cps = drag(cps0, step);
    const label = steps > 1 ? `${label0}, step ${step}` : label0;
    const gpu = await page.evaluate(async ([c, p]) => {
      const view = window.berann.view;
      await view.setDeformation(c, p);
      const d = view.readDisplacement()!;
      return { width: d.width, height: d.height, data: Array.from(d.data, (x) => (x === x ? x : null)) };
    }, [cps, params] as const);
    expect(gpu.width, label).toBe(grid.width);
    expect(gpu.height, label).toBe(grid.height);
    const ref = deformGridReference(grid, cps, params);
    let maxAbs = 0, maxErr = 0, nodataMismatch = 0, skipped = 0;
    for (let i = 0; i < grid.width * grid.height; i++) {
      if (onReachBoundary(grid, i, cps, params)) { skipped++; continue; }
      const r = [ref.dx[i], ref.dy[i], ref.dz[i]];
      for (let k = 0; k < 3; k++) {
        const v = gpu.data[i * 3 + k];
        if (r[k] !== r[k] || v === null) { if ((r[k] !== r[k]) !== (v === null)) nodataMismatch++; continue; }
        maxAbs = Math.max(maxAbs, Math.abs(r[k]));
        maxErr = Math.max(maxErr, Math.abs(v - r[k]));
      }
    }
    expect(skipped, `${label}: vertices on a reach boundary`).toBeLessThan(1e-3 * grid.width * grid.height);
    expect(nodataMismatch, `${label}: nodata cells`).toBe(0);
    expect(ref.dx.some((x) => x !== x) === dem.elevations.some((z) => z !== z), `${label}: nodata kept`).toBe(true);
    expect(maxAbs, `${label}: the handles deform the terrain`).toBeGreaterThan(50);
    expect(maxErr, `${label}: max |GPU − reference| (max |d| = ${maxAbs.toFixed(1)} m)`).toBeLessThanOrEqual(1e-3 * maxAbs);
    // The handle on a grid vertex moves that vertex exactly to its target.
    for (let k = 0; k < 3; k++) {
      expect(Math.abs(gpu.data[i * 3 + k]! - (cps[0].q[k] - cps[0].p[k])), `${label}: coincident vertex`).toBeLessThanOrEqual(1e-3 * maxAbs);
    }
  }
}

test('GPU displacement equals the reference on the built-in sample (every handle kind, IDW and MLS, ± influence radius)', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  await compareAll(page);
});

test('GPU displacement equals the reference on a DEM with nodata cells', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  const bytes = readFileSync(`${DATA}test/landlab_pre_runout_DEM.asc`);
  await page.evaluate((b) => window.berann.loadDemBytes(new Uint8Array(b), 'landlab_pre_runout_DEM.asc'), [...bytes]);
  await ready(page);
  // The app fills voids when it loads a DEM, so the holes are punched here and the view is given the DEM directly.
  await page.evaluate(() => {
    const dem = window.berann.store.getState().dem!;
    const elevations = dem.elevations.slice();
    for (let r = 0; r < dem.height; r++) {
      for (let c = 0; c < dem.width; c++) {
        if ((c - 20) ** 2 + (r - 30) ** 2 < 36 || (r > 90 && c < 12)) elevations[r * dem.width + c] = NaN;
      }
    }
    window.berann.view.setTerrain({ ...dem, elevations });
  });
  const dem = await page.evaluate(() => window.berann.store.getState().dem!.width);
  expect(dem).toBe(80);
  await compareAll(page, (d) => {
    const e = d.elevations.slice();
    for (let r = 0; r < d.height; r++) {
      for (let c = 0; c < d.width; c++) if ((c - 20) ** 2 + (r - 30) ** 2 < 36 || (r > 90 && c < 12)) e[r * d.width + c] = NaN;
    }
    return { ...d, elevations: e };
  });
});

test('drag steps (targets moved, evaluated as increments) equal the reference', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  const idw = (g: GridPoints) => paramSets(g).filter(([, p]) => p.method === 'idw');
  // Each step moves the targets of the coincident handle, a free one and the vertical one a little further, as a drag.
  const drag = (cps: ControlPoint[], step: number): ControlPoint[] => cps.map((c, k) => {
    if (k > 2) return c;
    const s = 35 * step;
    return { ...c, q: [c.q[0] + (k === 2 ? 0 : s), c.q[1] - (k === 2 ? 0 : s / 2), c.q[2] + (k === 1 ? -s : s)] };
  });
  await compareAll(page, (d) => d, idw, drag, 4);
  // The steps after the first were increments, not fresh evaluations (an internal of the view, read for this check).
  const increments = await page.evaluate(() => (window.berann.view as unknown as { terrain: { gpu: { increments: number } } }).terrain.gpu.increments);
  expect(increments).toBe(3);
});
