/**
 * The map view's comparison aids: the original terrain's contours over the deformed one, folded cells drawn on top,
 * and "Go to fold", which frames each folded patch in turn.
 */
import { test, expect, type Page } from '@playwright/test';
import { diffFraction, shot, useSharedAppPage, viewport, waitReady, type Pixels } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

/** Handles in the DEM's CRS at fractional grid positions: from (c, r) to (c + dc, r + dr). */
async function setMoves(moves: Array<[number, number, number, number]>) {
  await page.evaluate((mv) => {
    const b = window.berann, dem = b.store.getState().dem!, t = dem.georef.transform;
    const at = (c: number, r: number): [number, number] => [t[0] + c * t[1] + r * t[2], t[3] + c * t[4] + r * t[5]];
    const z = (c: number, r: number) => { const v = dem.elevations[Math.round(r) * dem.width + Math.round(c)]; return v === v ? v : 0; };
    b.store.dispatch({ type: 'setHandles', handles: mv.map(([c, r, dc, dr], i) => {
      const [X, Y] = at(c, r), [X2, Y2] = at(c + dc, r + dr);
      return { id: `m${i + 1}`, kind: 'point' as const, from: [X, Y, z(c, r)], to: [X2, Y2, z(c, r)] };
    }) });
  }, moves);
  await waitReady(page);
}

/** Pixels of the contour colour (dark navy, drawn at 75% over the terrain). */
function contourMask(p: Pixels): Uint8Array {
  const m = new Uint8Array(p.width * p.height);
  for (let i = 0; i < m.length; i++) {
    const r = p.data[i * p.channels], g = p.data[i * p.channels + 1], b = p.data[i * p.channels + 2];
    m[i] = r < 90 && g < 90 && b >= r && b > 40 ? 1 : 0;
  }
  return m;
}
const ones = (m: Uint8Array) => m.reduce((s, v) => s + v, 0);

test('Original contours stay where the landforms were while the terrain moves', async () => {
  await page.getByRole('button', { name: 'Map view' }).click();
  await waitReady(page);
  const { w, h } = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return { w: d.width, h: d.height }; });
  const plain = await shot(viewport(page));
  await page.getByLabel('Original contours').check();
  await waitReady(page);
  const undeformed = await shot(viewport(page));
  const m0 = contourMask(undeformed);
  expect(ones(m0) - ones(contourMask(plain))).toBeGreaterThan(0.01 * m0.length);

  // One handle moves a mountain by a tenth of the DEM: the terrain changes, the contours do not.
  await setMoves([[w * 0.5, h * 0.5, w * 0.1, 0]]);
  const deformed = await shot(viewport(page));
  const m1 = contourMask(deformed);
  let both = 0;
  for (let i = 0; i < m0.length; i++) both += m0[i] & m1[i];
  expect(both / ones(m0)).toBeGreaterThan(0.8);
  await page.getByLabel('Original contours').uncheck();
  await waitReady(page);
  expect(diffFraction(await shot(viewport(page)), plain)).toBeGreaterThan(0.02); // the terrain itself did move
});

test('folded cells show in red over the map, and Go to fold frames each patch', async () => {
  const { w, h } = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return { w: d.width, h: d.height }; });
  const goTo = page.getByRole('button', { name: 'Go to fold' });
  await expect(goTo).toBeDisabled();
  // Two handles that swap places fold the terrain between them.
  await setMoves([[w * 0.3, h * 0.4, w * 0.12, 0], [w * 0.42, h * 0.4, -w * 0.12, 0]]);
  const area = await page.evaluate(() => window.berann.store.getState().foldOver?.area ?? 0);
  expect(area).toBeGreaterThan(0);
  await expect(goTo).toBeEnabled();
  await page.getByLabel('Fold-over').check();
  await waitReady(page);
  const img = await shot(viewport(page));
  let red = 0;
  for (let i = 0; i < img.width * img.height; i++) {
    const r = img.data[i * img.channels], g = img.data[i * img.channels + 1], b = img.data[i * img.channels + 2];
    if (r > 180 && g < 80 && b < 80) red++;
  }
  expect(red).toBeGreaterThan(50);

  const patches = await page.evaluate(() => window.berann.view.foldPatches());
  expect(patches.length).toBeGreaterThan(0);
  await goTo.click();
  await expect(page.locator('#status')).toContainText(`Fold 1 of ${patches.length}`);
  const cam = await page.evaluate(() => window.berann.view.getCamera());
  expect(Math.hypot(cam.mapCentre[0] - patches[0].at[0], cam.mapCentre[1] - patches[0].at[1])).toBeLessThan(1);
  expect(cam.mapHeight).toBeLessThan(Math.max(3 * patches[0].size, 100) * 1.01);
  // The fold is between the handles, in the middle of the view now.
  const box = (await viewport(page).boundingBox())!;
  const xy = await page.evaluate((p) => window.berann.view.project(p, 'map'), patches[0].at);
  expect(Math.abs(xy![0] - (box.x + box.width / 2))).toBeLessThan(3);
  if (patches.length > 1) {
    await page.keyboard.press('f');
    await expect(page.locator('#status')).toContainText(`Fold 2 of ${patches.length}`);
  }
});
