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
import { deformGrid } from '../../src/core/deformation/index';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { detectFoldOver } from '../../src/core/foldover';
import { foldFreeStepCount } from '../../src/core/deformation/fold-free';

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

/** The grid's model-space bounding box. */
function extentOf(g: GridPoints): { minX: number; maxX: number; minY: number; maxY: number } {
  const a = g.transform, xs: number[] = [], ys: number[] = [];
  for (const [c, r] of [[0, 0], [g.width - 1, 0], [0, g.height - 1], [g.width - 1, g.height - 1]]) {
    xs.push(a[0] + c * a[1] + r * a[2]); ys.push(a[3] + c * a[4] + r * a[5]);
  }
  return { minX: Math.min(...xs), maxX: Math.max(...xs), minY: Math.min(...ys), maxY: Math.max(...ys) };
}

/** A handle 50 km east of the DEM's eastern edge (50 km from the nearest vertex), dragged 600 m. */
function farHandle(g: GridPoints): ControlPoint {
  const e = extentOf(g);
  const p: Vec3 = [e.maxX + 50_000, (e.minY + e.maxY) / 2, 1500];
  return { kind: 'point', p, q: [p[0] - 500, p[1] + 300, p[2] + 80], radius: 0, strength: 0 };
}

/** The handles of every kind, plus a point handle 1 m from a grid vertex (weights near overflow at high exponents)
 *  and the far handle (weights near underflow). */
function nearAndFarHandles(g: GridPoints): { cps: ControlPoint[]; onVertexIndex: number } {
  const { cps, onVertexIndex } = handlesFor(g);
  const a = g.transform, w = g.width;
  // The valid vertex nearest (0.62, 0.6) of the grid, away from the other handles.
  let c = Math.round(0.62 * (w - 1)), r = Math.round(0.6 * (g.height - 1));
  while (g.elevations[r * w + c] !== g.elevations[r * w + c]) c++;
  const x = a[0] + c * a[1] + r * a[2], y = a[3] + c * a[4] + r * a[5], z = g.elevations[r * w + c];
  const cell = Math.hypot(a[1], a[4]);
  const near: ControlPoint = { kind: 'point', p: [x + 0.6, y - 0.8, z], q: [x + 0.6 - 5 * cell, y - 0.8 + 2 * cell, z + 90], radius: 0, strength: 0 };
  return { cps: [...cps, near, farHandle(g)], onVertexIndex };
}

/** Only the far handle (and a vertical one on the DEM): with global weights the whole terrain follows its drag. */
function farOnly(g: GridPoints): { cps: ControlPoint[]; onVertexIndex: number } {
  const vertical = handlesFor(g).cps.find((c) => c.kind === 'vertical')!;
  return { cps: [farHandle(g), vertical], onVertexIndex: -1 };
}

/** The UI's limits (src/ui/panels/params.ts: 1 ≤ t ≤ 10, 0.1 ≤ α ≤ 10), with and without an influence radius.
 *  (MLS α = 10 next to a handle: the rotation rests on weights below 1e-32 of the nearest handle's; a reference that
 *  sums the nearest handle in with the others loses them to its own rounding, and its angle is then noise.) */
function highExponents(g: GridPoints): Array<[string, DeformationParams]> {
  const extent = Math.hypot(g.transform[1], g.transform[4]) * Math.max(g.width, g.height);
  return [
    ['IDW t=10, global', { method: 'idw', exponent: 10, alpha: 1, influenceRadius: null }],
    ['IDW t=10, influence radius', { method: 'idw', exponent: 10, alpha: 1, influenceRadius: 0.35 * extent }],
    ['IDW t=10, influence radius 1000 km', { method: 'idw', exponent: 10, alpha: 1, influenceRadius: 1e6 }],
    ['MLS α=10 t=10, global', { method: 'mls', exponent: 10, alpha: 10, influenceRadius: null }],
    ['MLS α=10 t=10, influence radius', { method: 'mls', exponent: 10, alpha: 10, influenceRadius: 0.4 * extent }],
    ['MLS α=10 t=2, influence radius 1000 km', { method: 'mls', exponent: 2, alpha: 10, influenceRadius: 1e6 }],
    ['MLS α=0.1 t=1, global', { method: 'mls', exponent: 1, alpha: 0.1, influenceRadius: null }],
  ];
}

/** For the far handle alone: global weights (the terrain follows it), and a reach of 100 km (it reaches the DEM). */
function farParams(): Array<[string, DeformationParams]> {
  return [
    ['far handle, IDW t=10, global', { method: 'idw', exponent: 10, alpha: 1, influenceRadius: null }],
    ['far handle, IDW t=10, radius 100 km', { method: 'idw', exponent: 10, alpha: 1, influenceRadius: 100_000 }],
    ['far handle, MLS α=10 t=10, global', { method: 'mls', exponent: 10, alpha: 10, influenceRadius: null }],
    ['far handle, MLS α=10 t=10, radius 100 km', { method: 'mls', exponent: 10, alpha: 10, influenceRadius: 100_000 }],
  ];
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

async function compareAll(page: Page, edit: (d: Dem) => Dem = (d) => d,
  sets: (g: GridPoints) => Array<[string, DeformationParams]> = paramSets,
  drag: (cps: ControlPoint[], step: number) => ControlPoint[] = (cps) => cps, steps = 1,
  handles: (g: GridPoints) => { cps: ControlPoint[]; onVertexIndex: number } = handlesFor, kernelToo = false): Promise<void> {
  const dem = edit(await shownDem(page));
  const grid = gridPointsFor(dem);
  const { cps: cps0, onVertexIndex: i } = handles(grid);
  for (const [label0, params] of sets(grid)) for (let step = 0; step < steps; step++) {
    const cps = drag(cps0, step);
    const label = steps > 1 ? `${label0}, step ${step}` : label0;
    const gpu = await gpuDisplacement(page, cps, params);
    const ref = deformGridReference(grid, cps, params);
    const maxAbs = expectMatches(label, dem, grid, gpu, ref);
    // The export's fast path (the WASM kernel), which the preview should equal as well.
    if (kernelToo) expectMatches(`${label} (kernel)`, dem, grid, gpu, deformGrid(grid, cps, params));
    // The handle on a grid vertex moves that vertex exactly to its target.
    for (let k = 0; k < 3 && i >= 0; k++) {
      expect.soft(Math.abs(gpu.data[i * 3 + k]! - (cps[0].q[k] - cps[0].p[k])), `${label}: coincident vertex`).toBeLessThanOrEqual(1e-3 * maxAbs);
    }
  }
}

type GpuDisplacement = { width: number; height: number; data: Array<number | null> };

/** The view's displacement, after setDeformation, as plain numbers (null for NaN). */
async function gpuDisplacement(page: Page, cps: readonly ControlPoint[], params: DeformationParams, moving = false): Promise<GpuDisplacement> {
  return page.evaluate(async ([c, p, m]) => {
    const view = window.berann.view;
    await view.setDeformation(c, p, { moving: m });
    const d = view.readDisplacement()!;
    return { width: d.width, height: d.height, data: Array.from(d.data, (x) => (x === x ? x : null)) };
  }, [cps, params, moving] as const);
}

/** max |GPU − reference| ≤ 1e-3 × max |displacement|, nodata where the reference has nodata; returns max |d|. */
function expectMatches(label: string, dem: Dem, grid: GridPoints, gpu: GpuDisplacement, ref: ReturnType<typeof deformGridReference>): number {
    expect(gpu.width, label).toBe(grid.width);
    expect(gpu.height, label).toBe(grid.height);
    let maxAbs = 0, maxErr = 0, nodataMismatch = 0;
    for (let i = 0; i < grid.width * grid.height; i++) {
      const r = [ref.dx[i], ref.dy[i], ref.dz[i]];
      for (let k = 0; k < 3; k++) {
        const v = gpu.data[i * 3 + k];
        if (r[k] !== r[k] || v === null) { if ((r[k] !== r[k]) !== (v === null)) nodataMismatch++; continue; }
        maxAbs = Math.max(maxAbs, Math.abs(r[k]));
        maxErr = Math.max(maxErr, Math.abs(v - r[k]));
      }
    }
    expect.soft(nodataMismatch, `${label}: nodata cells`).toBe(0);
    expect(ref.dx.some((x) => x !== x) === dem.elevations.some((z) => z !== z), `${label}: nodata kept`).toBe(true);
    expect(maxAbs, `${label}: the handles deform the terrain`).toBeGreaterThan(50);
    expect.soft(maxErr, `${label}: max |GPU − core| (max |d| = ${maxAbs.toFixed(1)} m)`).toBeLessThanOrEqual(1e-3 * maxAbs);
    return maxAbs;
}

test('GPU displacement equals the reference on the built-in sample (every handle kind, IDW and MLS, ± influence radius)', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  await compareAll(page);
});

test('GPU displacement equals the reference at the UI\'s highest exponents, with handles 1 m and 50 km from vertices', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  await compareAll(page, (d) => d, highExponents, (c) => c, 1, nearAndFarHandles, true);
  await compareAll(page, (d) => d, farParams, (c) => c, 1, farOnly, true);
});

test('GPU displacement equals the reference on a DEM with nodata cells', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  const bytes = readFileSync(`${DATA}test/landlab_pre_runout_DEM.asc`);
  await page.evaluate((b) => window.berann.loadDemBytes(new Uint8Array(b), 'landlab_pre_runout_DEM.asc'), [...bytes]);
  await ready(page);
  // The app fills the interior voids of the level it shows, so the holes are punched here and the view is given the DEM
  // directly.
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
  expect(await increments(page)).toBe(3);
});

/** How many increments in a row the view's textures have had since their last fresh evaluation (an internal of the
 *  view, read for these checks). */
const increments = (page: Page) => page.evaluate(() =>
  (window.berann.view as unknown as { terrain: { gpu: { increments: number } } }).terrain.gpu.increments);

test('MLS drag steps (the rigid sums incremented) equal the reference', async ({ page }) => {
  test.setTimeout(400_000);
  await page.goto('/');
  await ready(page);
  // MLS (the sums U, A, C updated per step, shaders/mls-increment.frag.glsl), plain and with a radius and high
  // exponents (normalised weights). The coincident handle, a free one and the vertical one are dragged at every step,
  // then also a radial handle, an unmoved point handle and the one 1 m from a vertex; each is the strongest handle k
  // of the vertices around it (only u_k changes there) and an ordinary term of the sums elsewhere.
  const mls = (g: GridPoints): Array<[string, DeformationParams]> => [
    ...paramSets(g).filter(([, p]) => p.method === 'mls'),
    ...highExponents(g).filter(([, p]) => p.method === 'mls'),
  ];
  const mlsDrag = (cps: ControlPoint[], step: number): ControlPoint[] => cps.map((c, k) => {
    const s = 35 * step;
    if (k <= 2) return { ...c, q: [c.q[0] + (k === 2 ? 0 : s), c.q[1] - (k === 2 ? 0 : s / 2), c.q[2] + (k === 1 ? -s : s)] };
    // The radial handle with a target and the unmoved point handle move from step 3 on, one at a time.
    if ((k === 3 && step >= 3) || (k === 5 && step >= 4)) return { ...c, q: [c.q[0] - 2 * s, c.q[1] + s, c.q[2]] };
    if (k === 6 && step >= 5) return { ...c, q: [c.q[0] + s, c.q[1] + 3 * s, c.q[2] + s] };
    return c;
  });
  await compareAll(page, (d) => d, mls, mlsDrag, 6, nearAndFarHandles);
  expect(await increments(page)).toBe(5);
});

test('a press on a handle builds the MLS sums: the first move is then an increment, and equals the reference', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  const dem = await shownDem(page);
  const grid = gridPointsFor(dem);
  const { cps } = handlesFor(grid);
  const params: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null };
  const sums = () => page.evaluate(() => (window.berann.view as unknown as { terrain: { gpu: { sums: unknown } } }).terrain.gpu.sums !== null);
  await gpuDisplacement(page, cps, params);
  expect(await sums(), 'a full evaluation leaves the sums to the drag').toBe(false);
  await page.evaluate(() => window.berann.view.prepareDrag());
  expect(await sums(), 'the press built them').toBe(true);
  const moved = cps.map((c, k) => (k === 1 ? { ...c, q: [c.q[0] + 40, c.q[1] - 25, c.q[2] + 10] as typeof c.q } : c));
  const gpu = await gpuDisplacement(page, moved, params);
  expect(await increments(page), 'the first move was an increment').toBe(1);
  expectMatches('MLS, first move after the press', dem, grid, gpu, deformGridReference(grid, moved, params));
});

/** The paper's 55° turn (as tests/unit/fold-free.test.ts): six handles on a ring around the middle of the grid, 22
 *  cells in radius, turned by `deg`, and six unmoved counterweights outside it, at the grid's elevations. */
function turnedRing(g: GridPoints, deg = 55): ControlPoint[] {
  const a = g.transform, cell = Math.hypot(a[1], a[4]), e = extentOf(g);
  const cx = (e.minX + e.maxX) / 2, cy = (e.minY + e.maxY) / 2, r = 22 * cell, t = (deg * Math.PI) / 180;
  const det = a[1] * a[5] - a[2] * a[4];
  const z = (x: number, y: number): number => {
    const c = Math.round(((x - a[0]) * a[5] - (y - a[3]) * a[2]) / det), rw = Math.round(((y - a[3]) * a[1] - (x - a[0]) * a[4]) / det);
    const h = g.elevations[rw * g.width + c];
    return h === h ? h : 1000;
  };
  const point = (x: number, y: number, qx: number, qy: number): ControlPoint =>
    ({ kind: 'point', p: [x, y, z(x, y)], q: [qx, qy, z(x, y)], radius: 0, strength: 0 });
  const cps: ControlPoint[] = [];
  for (let i = 0; i < 6; i++) {
    const b = (i * Math.PI) / 3 + 0.2;
    cps.push(point(cx + r * Math.cos(b), cy + r * Math.sin(b), cx + r * Math.cos(b + t), cy + r * Math.sin(b + t)));
    const ox = cx + 2.2 * r * Math.cos(b + 0.5), oy = cy + 2.2 * r * Math.sin(b + 0.5);
    cps.push(point(ox, oy, ox, oy));
  }
  return cps;
}

test('Prevent folds: the GPU fold-free steps equal the reference with the core K, and the 55° turn folds no cell', async ({ page }) => {
  await page.goto('/');
  await ready(page);
  const dem = await shownDem(page);
  const grid = gridPointsFor(dem);
  const cps = turnedRing(grid);
  const extent = Math.hypot(grid.transform[1], grid.transform[4]) * Math.max(grid.width, grid.height);
  const sets: Array<[string, DeformationParams]> = [
    ['IDW t=3', { method: 'idw', exponent: 3, alpha: 1, influenceRadius: null }],
    ['MLS', { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null }],
    ['IDW t=3, influence radius', { method: 'idw', exponent: 3, alpha: 1, influenceRadius: 0.3 * extent }],
  ];
  const gpuSteps = () => page.evaluate(() => (window.berann.view as unknown as { terrain: { gpu: { steps: number | null } } }).terrain.gpu.steps);
  for (const [label, plain] of sets) {
    // Plain, the turn folds cells (on the GPU as in the core).
    await gpuDisplacement(page, cps, plain);
    const plainFolds = await page.evaluate(() => window.berann.view.foldOver().fraction);
    expect(plainFolds, `${label}: plain folds`).toBeGreaterThan(0);
    expect(detectFoldOver(grid, deformGrid(grid, cps, plain)).foldedCells, `${label}: plain folds in the core`).toBeGreaterThan(0);
    const params = { ...plain, preventFolds: true };
    const gpu = await gpuDisplacement(page, cps, params);
    const K = await gpuSteps();
    const core = deformGrid(grid, cps, params);
    expect(K, `${label}: the GPU's K is the core's`).toBe(core.steps);
    expect(K!, `${label}: more than one step`).toBeGreaterThan(1);
    const ref = deformGridReference(grid, cps, params, K!);
    expectMatches(`${label}, prevent folds (K = ${K})`, dem, grid, gpu, ref);
    expect(await page.evaluate(() => window.berann.view.foldOver().fraction), `${label}: folds on the GPU`).toBe(0);
    expect(detectFoldOver(grid, ref).foldedCells, `${label}: folds in the reference`).toBe(0);
  }
  // 120°: folds the steps cannot remove on this mesh, so K is doubled while that still removes most of them (the
  // core's search, mirrored on the GPU with its fold count pass), and the cells that still fold are repaired
  // (fold-repair.ts: the patches come from the core on both sides); compared with the core's kernel (the reference's
  // float64 steps would take minutes here).
  {
    const label = 'IDW t=3, 120°';
    const turned = turnedRing(grid, 120);
    const params: DeformationParams = { ...sets[0][1], preventFolds: true };
    const gpuRepaired = () => page.evaluate(() => (window.berann.view as unknown as { terrain: { gpu: { repaired: boolean } } }).terrain.gpu.repaired);
    // A drag step (`moving`) shows the steps' result and leaves the repair to the release: folds remain...
    await gpuDisplacement(page, turned, params, true);
    expect(await gpuRepaired(), `${label}: no repair while moving`).toBe(false);
    expect(await page.evaluate(() => window.berann.view.foldOver().fraction), `${label}: the steps' folds while moving`).toBeGreaterThan(0);
    // ...and the same handles without `moving` are evaluated again, repaired.
    const gpu = await gpuDisplacement(page, turned, params);
    const K = await gpuSteps();
    const core = deformGrid(grid, turned, params);
    expect(K, `${label}: the GPU's K is the core's`).toBe(core.steps);
    expect(K!, `${label}: K was doubled`).toBeGreaterThan(foldFreeStepCount(turned, params));
    expect(core.repaired, `${label}: the core repaired folds`).toBe(true);
    expect(await gpuRepaired(), `${label}: the GPU repaired folds`).toBe(true);
    expectMatches(`${label}, prevent folds (K = ${K}), repaired`, dem, grid, gpu, core);
    expect(detectFoldOver(grid, core).foldedCells, `${label}: folded cells in the core`).toBe(0);
    expect(await page.evaluate(() => window.berann.view.foldOver().fraction), `${label}: folded cells on the GPU`).toBe(0);
  }
  // Back to plain: the textures follow the switch.
  await gpuDisplacement(page, cps, sets[0][1]);
  expect(await gpuSteps()).toBeNull();
});
