/**
 * Views, overlays, parameters and the help: side by side shows two different non-blank viewports, the overlays
 * change the picture, a fold shows its area, the parameters reach the deformation, and the shortcuts work.
 */
import { test, expect, type Page } from '@playwright/test';
import type { Handle } from '../../src/core/handle';
import { diffFraction, type Pixels, lumaVariance, shot, useSharedAppPage, viewport, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

function redPixels(p: Pixels): number {
  let n = 0;
  for (let i = 0; i < p.width * p.height; i++) {
    const j = i * p.channels;
    if (p.data[j] > 150 && p.data[j + 1] < 70 && p.data[j + 2] < 70) n++;
  }
  return n;
}

/** Point handles given in model metres (x, y and a move), placed on the undeformed surface. */
async function setModelHandles(specs: Array<{ x: number; y: number; dx?: number; dy?: number; dz?: number }>): Promise<Handle[]> {
  return page.evaluate(async (specs) => {
    const b = window.berann;
    const st = b.store.getState();
    const dem = st.dem!, ms = b.modelSpace()!, t = dem.georef.transform;
    const crs = (x: number, y: number) => [x / ms.scale[0] + ms.origin[0], y / ms.scale[1] + ms.origin[1]];
    const zAt = (X: number, Y: number) => {
      const col = Math.round((X - t[0]) / t[1] - 0.5), row = Math.round((Y - t[3]) / t[5] - 0.5);
      return dem.elevations[Math.max(0, Math.min(dem.height - 1, row)) * dem.width + Math.max(0, Math.min(dem.width - 1, col))];
    };
    const hs = specs.map((s, i) => {
      const [X, Y] = crs(s.x, s.y);
      const [X2, Y2] = crs(s.x + (s.dx ?? 0), s.y + (s.dy ?? 0));
      const z = zAt(X, Y);
      return { id: `h${i + 1}`, kind: 'point' as const, from: [X, Y, z] as [number, number, number], to: [X2, Y2, z + (s.dz ?? 0)] as [number, number, number] };
    });
    await b.setHandles(hs);
    return hs;
  }, specs);
}

test('side by side shows two different, non-blank viewports; map view differs from perspective', async () => {
  const persp = await shot(viewport(page));
  await page.getByRole('button', { name: 'Side by side' }).click();
  await expect(page.getByRole('button', { name: 'Side by side' })).toHaveAttribute('aria-pressed', 'true');
  await waitReady(page);
  const split = await shot(viewport(page));
  expect(lumaVariance(split, 0, 0.5)).toBeGreaterThan(30);
  expect(lumaVariance(split, 0.5, 1)).toBeGreaterThan(30);
  expect(diffFraction(split, split, 24, { x0: 0, x1: 0.5, shiftB: 0.5 })).toBeGreaterThan(0.1);
  expect(diffFraction(persp, split)).toBeGreaterThan(0.1);

  await page.keyboard.press('m');
  await expect(page.getByRole('button', { name: 'Map view' })).toHaveAttribute('aria-pressed', 'true');
  await waitReady(page);
  const map = await shot(viewport(page));
  expect(lumaVariance(map)).toBeGreaterThan(30);
  expect(diffFraction(persp, map)).toBeGreaterThan(0.1);
  await page.getByRole('button', { name: 'Perspective' }).click();
  await waitReady(page);
  expect(diffFraction(persp, await shot(viewport(page)))).toBeLessThan(0.02);
});

test('a fold shows its area; the overlays change the picture', async () => {
  await expect(page.locator('#folded-area')).toBeEmpty();
  // Drag one handle 12 km east past a fixed handle 8 km away: the land between is folded over.
  await setModelHandles([{ x: -6000, y: 0, dx: 12000 }, { x: 2000, y: 0 }, { x: 0, y: -8000 }]);
  await expect(page.getByText(/^Folded area: \d+(\.\d+)? km² \(\d+(\.\d+)? %\)$/)).toBeVisible();
  const f = await page.evaluate(() => window.berann.store.getState().foldOver);
  expect(f!.area).toBeGreaterThan(0);

  // The arrows are drawn in the map view (as in the paper's vector-field figures).
  await page.getByRole('button', { name: 'Map view' }).click();
  await waitReady(page);
  const mapBase = await shot(viewport(page));
  await page.getByLabel('Displacement arrows').check();
  await waitReady(page);
  const arrows = await shot(viewport(page));
  expect(diffFraction(mapBase, arrows)).toBeGreaterThan(0.002);
  await page.getByLabel('Displacement arrows').uncheck();
  await page.getByRole('button', { name: 'Perspective' }).click();
  await waitReady(page);
  const base = await shot(viewport(page));

  await page.getByLabel('Fold-over').check();
  await waitReady(page);
  const fold = await shot(viewport(page));
  // The folded triangles are marked in red; compressed into a narrow band, they are few pixels, but there.
  expect(redPixels(fold) - redPixels(base)).toBeGreaterThan(40);
  expect(diffFraction(base, fold)).toBeGreaterThan(0.00005);
  await page.getByLabel('Fold-over').uncheck();
  await waitReady(page);
  expect(diffFraction(base, await shot(viewport(page)))).toBeLessThan(0.01);

  // A gentle move folds nothing.
  await setModelHandles([{ x: -3000, y: 0, dx: 100 }, { x: 2000, y: 0 }]);
  expect((await page.evaluate(() => window.berann.store.getState().foldOver))!.area).toBe(0);
});

test('the parameters reach the deformation and the view', async () => {
  await setModelHandles([{ x: -4000, y: 0, dx: 3000, dz: 1500 }, { x: 6000, y: 3000 }]);
  const disp = () => page.evaluate(() => Array.from(window.berann.view.readDisplacement()!.data.slice(0, 400_000)));
  const d0 = await disp();
  const s0 = await shot(viewport(page));

  await page.getByLabel('Exponent t').fill('4');
  await page.getByLabel('Exponent t').press('Enter');
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().params.exponent)).toBe(4);
  const d1 = await disp();
  expect(d1.some((v, i) => Math.abs(v - d0[i]) > 1)).toBe(true);

  await page.getByLabel('Method').selectOption('mls');
  await waitReady(page);
  await page.getByLabel('Alpha α').fill('2');
  await page.getByLabel('Alpha α').press('Enter');
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().params)).toMatchObject({ method: 'mls', alpha: 2 });

  await page.getByLabel('Influence radius', { exact: true }).check();
  await page.getByLabel('Influence radius in metres').fill('6000');
  await page.getByLabel('Influence radius in metres').press('Enter');
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().params.influenceRadius)).toBe(6000);
  const d2 = await disp();
  // Far from both handles (the first grid row is ~20 km north) nothing moves any more. Most of that row is the
  // sample's nodata collar, which has no displacement (NaN); the rest has none either.
  const w = await page.evaluate(() => window.berann.store.getState().dem!.width);
  const row0 = d2.slice(0, 4 * w).filter((v) => Number.isFinite(v));
  expect(row0.length).toBeGreaterThan(40);
  expect(Math.max(...row0.map(Math.abs))).toBe(0);

  await page.getByLabel('Vertical exaggeration').fill('3');
  await page.getByLabel('Vertical exaggeration').press('Enter');
  await waitReady(page);
  expect(diffFraction(s0, await shot(viewport(page)))).toBeGreaterThan(0.05);
  await page.getByLabel('Field of view', { exact: true }).fill('70');
  await page.getByLabel('Field of view', { exact: true }).press('Enter');
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.view.getCamera().fov)).toBe(70);
});

test('every parameter explains itself; the help lists the shortcuts', async () => {
  for (const name of ['Method', 'Exponent t', 'Alpha α', 'Influence radius', 'Vertical exaggeration', 'Pyramid level', 'Field of view', 'Displacement arrows', 'Fold-over', 'Fill voids at the edges too']) {
    const control = page.getByLabel(name, { exact: true });
    expect((await control.getAttribute('title'))?.length, name).toBeGreaterThan(40);
  }
  await expect(page.locator('.panel .hint')).toHaveCount(await page.locator('.panel .field, .panel .check').count());

  // Shortcuts are ignored while typing in a field; leave the last one first.
  await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
  await page.keyboard.press('?');
  const dialog = page.getByRole('dialog', { name: 'Keyboard shortcuts' });
  await expect(dialog).toBeVisible();
  for (const label of ['Add point handle', 'Add vertical handle', 'Add radial handle', 'Map view', 'Side by side']) await expect(dialog).toContainText(label);
  await page.keyboard.press('Escape');
  await expect(dialog).toBeHidden();
  await page.getByRole('button', { name: 'Help' }).click();
  await expect(dialog).toBeVisible();
  await page.getByRole('button', { name: 'Close' }).click();
  await expect(dialog).toBeHidden();

  for (const [key, name] of [['a', 'Add point handle'], ['v', 'Add vertical handle'], ['r', 'Add radial handle'], ['s', 'Select and move']]) {
    await page.keyboard.press(key);
    await expect(page.getByRole('button', { name })).toHaveAttribute('aria-pressed', 'true');
  }
  await page.keyboard.press('Escape');
  await expect(page.getByRole('button', { name: 'Navigate' })).toHaveAttribute('aria-pressed', 'true');
  await page.keyboard.press('b');
  await expect(page.getByRole('button', { name: 'Side by side' })).toHaveAttribute('aria-pressed', 'true');
  await page.keyboard.press('p');
  await expect(page.getByRole('button', { name: 'Perspective' })).toHaveAttribute('aria-pressed', 'true');
});
