/**
 * Comparing the original and the deformed terrain: the "Show original" toggle (button, the O key, and O held down to
 * flip), and the handles' paths from origin to glyph (the paper's Fig. 2).
 */
import { test, expect, type Page } from '@playwright/test';
import { diffFraction, drag, getHandles, handleOnScreen, shot, useSharedAppPage, viewport, viewportCentre, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

const toggle = () => page.getByRole('button', { name: 'Show original' });

test('Show original draws the terrain before the deformation; O and a held O flip between the two', async () => {
  await page.getByRole('button', { name: 'Add point handle' }).click();
  const [cx, cy] = await viewportCentre(page);
  await page.mouse.click(cx, cy);
  await waitReady(page);
  await page.getByRole('button', { name: 'Navigate' }).click();
  await drag(page, await handleOnScreen(page, 'h1'), [cx + 160, cy - 60]);
  await waitReady(page);
  const moved = await getHandles(page);
  const deformed = await shot(viewport(page));

  // The reference: the same handle unmoved (origin = target), i.e. the undeformed terrain with a glyph at p.
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs.map((h) => ({ ...h, to: [...h.from] })) }), moved);
  await waitReady(page);
  const unmoved = await shot(viewport(page));
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs }), moved);
  await waitReady(page);
  expect(diffFraction(deformed, unmoved)).toBeGreaterThan(0.02);

  await expect(toggle()).toHaveAttribute('aria-pressed', 'false');
  await toggle().click();
  await expect(toggle()).toHaveAttribute('aria-pressed', 'true');
  await waitReady(page);
  const original = await shot(viewport(page));
  // Only the path line and the small dot at the target differ from the unmoved picture.
  expect(diffFraction(original, unmoved)).toBeLessThan(0.004);
  expect((await getHandles(page))).toEqual(moved); // looking changes nothing

  // O toggles back.
  await page.keyboard.press('o');
  await expect(toggle()).toHaveAttribute('aria-pressed', 'false');
  await waitReady(page);
  expect(diffFraction(await shot(viewport(page)), deformed)).toBeLessThan(0.004);

  // Held down, O shows the original only while it is held.
  await page.keyboard.down('o');
  await expect(toggle()).toHaveAttribute('aria-pressed', 'true');
  await page.waitForTimeout(600);
  await page.keyboard.up('o');
  await expect(toggle()).toHaveAttribute('aria-pressed', 'false');
});

test('while the original is shown, clicks do not add or move handles, and say why', async () => {
  await toggle().click();
  await expect(toggle()).toHaveAttribute('aria-pressed', 'true');
  await page.getByRole('button', { name: 'Add point handle' }).click();
  const [cx, cy] = await viewportCentre(page);
  await page.mouse.click(cx - 120, cy + 30);
  await waitReady(page);
  expect(await getHandles(page)).toHaveLength(1);
  await expect(page.locator('#status')).toContainText('Show original');
  await page.getByRole('button', { name: 'Navigate' }).click();
  await toggle().click();
  await expect(toggle()).toHaveAttribute('aria-pressed', 'false');
});

test('a moved handle shows its path: a line from its origin to the glyph', async () => {
  await page.evaluate(() => window.berann.store.dispatch({ type: 'select', ids: [] }));
  await waitReady(page);
  const hs = await getHandles(page);
  const from = await page.evaluate((h) => {
    const ms = window.berann.modelSpace()!;
    return window.berann.view.project([(h.from[0] - ms.origin[0]) * ms.scale[0], (h.from[1] - ms.origin[1]) * ms.scale[1], h.from[2]], 'perspective');
  }, hs[0]);
  expect(from).not.toBeNull();
  const to = await handleOnScreen(page, 'h1');
  const box = (await viewport(page).boundingBox())!;
  const mx = Math.round((from![0] + to[0]) / 2 - box.x), my = Math.round((from![1] + to[1]) / 2 - box.y);
  /** Pixels of the point handle's blue around the segment's middle. */
  const blueAtMiddle = async () => {
    const img = await shot(viewport(page));
    let n = 0;
    for (let dy = -2; dy <= 2; dy++) for (let dx = -2; dx <= 2; dx++) {
      const i = ((my + dy) * img.width + mx + dx) * img.channels;
      if (img.data[i + 2] > img.data[i] + 60 && img.data[i + 2] > img.data[i + 1] + 20) n++;
    }
    return n;
  };
  expect(await blueAtMiddle()).toBeGreaterThan(0);
  // Unmoved, the handle has no path there.
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs.map((h) => ({ ...h, to: [...h.from] })) }), hs);
  await waitReady(page);
  expect(await blueAtMiddle()).toBe(0);
});

test('Side by side with the original: the right half is the panorama before the deformation, from the same camera', async () => {
  await page.locator('#second-pane').selectOption('original');
  await expect(page.getByRole('button', { name: 'Side by side' })).toHaveAttribute('aria-pressed', 'true');
  await page.evaluate(() => window.berann.store.dispatch({ type: 'select', ids: [] }));
  const hs = await getHandles(page);
  // Unmoved (no deformation), the two halves show the same picture, but for the glyphs on the left.
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs.map((h) => ({ ...h, to: [...h.from] })) }), hs);
  await waitReady(page);
  const flat = await shot(viewport(page));
  expect(diffFraction(flat, flat, 24, { x0: 0, x1: 0.5, shiftB: 0.5 })).toBeLessThan(0.01);
  // Moved, the left half changes and the right half does not.
  const [cx, cy] = await viewportCentre(page);
  const moved = hs.map((h) => ({ ...h, to: [h.to[0], h.to[1], h.to[2] + 1500] as [number, number, number] }));
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs }), moved);
  await waitReady(page);
  const deformed = await shot(viewport(page));
  expect(diffFraction(deformed, deformed, 24, { x0: 0, x1: 0.5, shiftB: 0.5 })).toBeGreaterThan(0.01);
  expect(diffFraction(flat, deformed, 24, { x0: 0.5, x1: 1 })).toBeLessThan(0.003);
  // Orbiting in the right half turns the one camera: both halves follow.
  const cam0 = await page.evaluate(() => window.berann.view.getCamera().position);
  await page.mouse.move(cx + cx / 2, cy);
  await page.mouse.down();
  await page.mouse.move(cx + cx / 2 + 80, cy, { steps: 5 });
  await page.mouse.up();
  await waitReady(page);
  const cam1 = await page.evaluate(() => window.berann.view.getCamera().position);
  expect(Math.hypot(cam1[0] - cam0[0], cam1[1] - cam0[1])).toBeGreaterThan(10);
  // The right half is for looking: a click there with an add tool places nothing.
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await page.mouse.click(cx + cx / 2, cy);
  await waitReady(page);
  expect(await getHandles(page)).toHaveLength(hs.length);
  await page.getByRole('button', { name: 'Navigate' }).click();
  await page.locator('#second-pane').selectOption('map');
  await page.getByRole('button', { name: 'Perspective' }).click();
});
