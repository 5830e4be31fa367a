/**
 * The terrain view's pixels and geometry: a deformation changes the picture, the split view shows both viewports,
 * a fold built on purpose is drawn red with the fold overlay (and counted), the vector overlay draws arrows in the
 * map, and picking hits the DEFORMED surface and returns the pre-image.
 */
import { test, expect, type Page } from '@playwright/test';
import { decode } from 'fast-png';
import type { ControlPoint, Vec3 } from '../../src/core/handle';
import type { DeformationParams } from '../../src/core/deformation/params';

const IDW: DeformationParams = { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null };

interface Img { width: number; height: number; data: ArrayLike<number>; channels: number }

async function ready(page: Page): Promise<void> {
  await page.goto('/');
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready', { timeout: 150_000 });
  await page.evaluate(() => window.berann.whenReady());
}

async function shot(page: Page): Promise<Img> {
  await page.evaluate(() => window.berann.view.renderNow());
  const png = decode(await page.locator('#viewport canvas').screenshot());
  return { width: png.width, height: png.height, data: png.data, channels: png.channels };
}

function changedFraction(a: Img, b: Img, tol = 20): number {
  let n = 0;
  for (let i = 0; i < a.width * a.height; i++) {
    const o = i * a.channels;
    if (Math.abs(a.data[o] - b.data[o]) > tol || Math.abs(a.data[o + 1] - b.data[o + 1]) > tol || Math.abs(a.data[o + 2] - b.data[o + 2]) > tol) n++;
  }
  return n / (a.width * a.height);
}

function count(img: Img, x0: number, x1: number, pred: (r: number, g: number, b: number) => boolean): number {
  let n = 0;
  for (let y = 0; y < img.height; y++) {
    for (let x = Math.floor(x0 * img.width); x < Math.floor(x1 * img.width); x++) {
      const o = (y * img.width + x) * img.channels;
      if (pred(img.data[o], img.data[o + 1], img.data[o + 2])) n++;
    }
  }
  return n;
}

const isRed = (r: number, g: number, b: number) => r > 170 && g < 90 && b < 90;

/** A grid vertex near the DEM centre and the model-space size of a cell. */
async function centreVertex(page: Page): Promise<{ p: Vec3; cell: number }> {
  return page.evaluate(() => {
    const dem = window.berann.store.getState().dem!;
    const ms = window.berann.modelSpace()!;
    const t = dem.georef.transform;
    const c = Math.floor(dem.width / 2), r = Math.floor(dem.height / 2);
    const X = t[0] + (c + 0.5) * t[1] + (r + 0.5) * t[2], Y = t[3] + (c + 0.5) * t[4] + (r + 0.5) * t[5];
    const p: [number, number, number] = [(X - ms.origin[0]) * ms.scale[0], (Y - ms.origin[1]) * ms.scale[1], dem.elevations[r * dem.width + c]];
    return { p, cell: Math.abs(t[1] * ms.scale[0]) };
  });
}

test('a deformation changes the rendered terrain', async ({ page }) => {
  await ready(page);
  const before = await shot(page);
  const { p, cell } = await centreVertex(page);
  const cps: ControlPoint[] = [{ kind: 'point', p, q: [p[0] + 30 * cell, p[1], p[2] + 1500], radius: 0, strength: 0 }];
  await page.evaluate(([c, params]) => window.berann.view.setDeformation(c, params), [cps, IDW] as const);
  const after = await shot(page);
  expect(changedFraction(before, after)).toBeGreaterThan(0.05);
  // Back to no handles: the undeformed picture again.
  await page.evaluate((params) => window.berann.view.setDeformation([], params), IDW);
  expect(changedFraction(before, await shot(page))).toBeLessThan(0.002);
});

test('split view shows the perspective and the map side by side', async ({ page }) => {
  await ready(page);
  await page.evaluate(() => window.berann.view.setViewMode('split'));
  const img = await shot(page);
  const box = (await page.locator('#viewport').boundingBox())!;
  const { p } = await centreVertex(page);
  const [px] = (await page.evaluate((q) => window.berann.view.project(q, 'perspective'), p))!;
  const [mx] = (await page.evaluate((q) => window.berann.view.project(q, 'map'), p))!;
  expect(px - box.x).toBeLessThan(box.width / 2);
  expect(mx - box.x).toBeGreaterThan(box.width / 2);
  // The perspective half shows sky above the horizon; the map half, seen from straight above, shows terrain at its top.
  const sky = (r: number, g: number, b: number) => Math.abs(r - 0xdd) < 6 && Math.abs(g - 0xe6) < 6 && Math.abs(b - 0xee) < 6;
  const topRows: Img = { ...img, height: Math.floor(img.height * 0.05) };
  expect(count(topRows, 0.05, 0.45, sky)).toBeGreaterThan(0.8 * topRows.height * img.width * 0.4);
  const mapCentre = count({ ...img, data: img.data, height: img.height }, 0.6, 0.9, (r, g, b) => !sky(r, g, b));
  expect(mapCentre).toBeGreaterThan(0.5 * img.height * img.width * 0.3);
});

test('a fold built on purpose is drawn red with the fold overlay and counted', async ({ page }) => {
  await ready(page);
  const { p, cell } = await centreVertex(page);
  // Two handles 4 cells apart that swap sides: the terrain between them turns over.
  const a: Vec3 = [p[0] - 2 * cell, p[1], p[2]], b: Vec3 = [p[0] + 2 * cell, p[1], p[2]];
  const cps: ControlPoint[] = [
    { kind: 'point', p: a, q: [a[0] + 12 * cell, a[1], a[2]], radius: 0, strength: 0 },
    { kind: 'point', p: b, q: [b[0] - 12 * cell, b[1], b[2]], radius: 0, strength: 0 },
  ];
  await page.evaluate(([c, params]) => {
    const v = window.berann.view;
    v.setViewMode('map');
    v.setCamera({ mapCentre: [c[0].p[0] + 2 * (c[1].p[0] - c[0].p[0]) / 4, c[0].p[1]], mapHeight: 60 * Math.abs(c[1].p[0] - c[0].p[0]) / 4 });
    return v.setDeformation(c, params);
  }, [cps, IDW] as const);
  const fold = await page.evaluate(() => window.berann.view.foldOver());
  expect(fold.area).toBeGreaterThan(0);
  expect(fold.fraction).toBeGreaterThan(0);
  await page.evaluate(() => window.berann.view.setOverlays({ vectors: false, foldOver: false, originalContours: false }));
  const plain = await shot(page);
  await page.evaluate(() => window.berann.view.setOverlays({ vectors: false, foldOver: true, originalContours: false }));
  const overlaid = await shot(page);
  expect(count(plain, 0, 1, isRed)).toBe(0);
  expect(count(overlaid, 0, 1, isRed)).toBeGreaterThan(50);
  // Without the fold, the overlay has nothing to draw.
  await page.evaluate((params) => window.berann.view.setDeformation([], params), IDW);
  expect(count(await shot(page), 0, 1, isRed)).toBe(0);
});

test('the vector overlay draws the displacement arrows in the map view', async ({ page }) => {
  await ready(page);
  const { p, cell } = await centreVertex(page);
  const cps: ControlPoint[] = [{ kind: 'point', p, q: [p[0] + 40 * cell, p[1] + 20 * cell, p[2]], radius: 0, strength: 0 }];
  await page.evaluate(([c, params]) => { window.berann.view.setViewMode('map'); return window.berann.view.setDeformation(c, params); }, [cps, IDW] as const);
  await page.evaluate(() => window.berann.view.setOverlays({ vectors: false, foldOver: false, originalContours: false }));
  const plain = await shot(page);
  await page.evaluate(() => window.berann.view.setOverlays({ vectors: true, foldOver: false, originalContours: false }));
  const arrows = await shot(page);
  const dark = (r: number, g: number, b: number) => r < 60 && g < 60 && b < 80;
  expect(count(arrows, 0, 1, dark)).toBeGreaterThan(count(plain, 0, 1, dark) + 200);
});

test('picking hits the deformed surface and returns the pre-image', async ({ page }) => {
  await ready(page);
  const { p, cell } = await centreVertex(page);
  const q: Vec3 = [p[0] + 25 * cell, p[1] - 10 * cell, p[2] + 800];
  const cps: ControlPoint[] = [{ kind: 'point', p, q, radius: 0, strength: 0 }];
  await page.evaluate(([c, params]) => window.berann.view.setDeformation(c, params), [cps, IDW] as const);
  for (const vp of ['perspective', 'map'] as const) {
    await page.evaluate((m) => { window.berann.view.setViewMode(m); return window.berann.view.renderNow(); }, vp);
    const hit = await page.evaluate(([point, m]) => {
      const [x, y] = window.berann.view.project(point, m)!;
      return window.berann.view.pick(x, y);
    }, [q, vp] as const);
    expect(hit, vp).not.toBeNull();
    expect(hit!.viewport).toBe(vp);
    // The handle's vertex is displaced exactly to q: the pick lands on q (within a cell) and its pre-image on p.
    expect(Math.hypot(hit!.point[0] - q[0], hit!.point[1] - q[1], hit!.point[2] - q[2]), `${vp}: point`).toBeLessThan(3 * cell);
    expect(Math.hypot(hit!.preimage[0] - p[0], hit!.preimage[1] - p[1]), `${vp}: pre-image`).toBeLessThan(1.5 * cell);
  }
});

test('a draped image replaces the tint and follows the deformation', async ({ page }) => {
  await ready(page);
  // Left half magenta, right half cyan: after a deformation that pushes the middle east, magenta covers more.
  await page.evaluate(() => {
    const c = document.createElement('canvas');
    c.width = 64; c.height = 64;
    const g = c.getContext('2d')!;
    g.fillStyle = '#ff00ff'; g.fillRect(0, 0, 32, 64);
    g.fillStyle = '#00ffff'; g.fillRect(32, 0, 32, 64);
    const v = window.berann.view;
    v.setViewMode('map');
    v.setTexture(c);
  });
  const magenta = (r: number, g: number, b: number) => r > 120 && b > 120 && g < 60;
  const cyan = (r: number, g: number, b: number) => g > 120 && b > 120 && r < 60;
  const draped = await shot(page);
  const m0 = count(draped, 0, 1, magenta), c0 = count(draped, 0, 1, cyan);
  expect(m0).toBeGreaterThan(0.1 * draped.width * draped.height);
  expect(c0).toBeGreaterThan(0.1 * draped.width * draped.height);
  const { p, cell } = await centreVertex(page);
  // A local push east (influence radius) at the centre, where magenta meets cyan.
  const cps: ControlPoint[] = [{ kind: 'point', p, q: [p[0] + 60 * cell, p[1], p[2]], radius: 0, strength: 0 }];
  const local: DeformationParams = { ...IDW, influenceRadius: 150 * cell };
  await page.evaluate(([c, params]) => window.berann.view.setDeformation(c, params), [cps, local] as const);
  const moved = await shot(page);
  expect(count(moved, 0, 1, magenta)).toBeGreaterThan(m0 * 1.05);
  // Removing the image brings the hypsometric tint back.
  await page.evaluate(() => window.berann.view.setTexture(null));
  expect(count(await shot(page), 0, 1, magenta)).toBe(0);
});
