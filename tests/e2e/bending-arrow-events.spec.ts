/**
 * The Bending panel's axis arrow follows the view's camerachange events (issue #12): it reads no camera while nothing
 * moves, and is redrawn when the map camera moves or the viewport changes size.
 */
import { test, expect } from '@playwright/test';
import { openApp, waitReady } from './app-helpers';

test('the axis arrow reads no camera while the view is still, and follows a camera move and a resize', async ({ page }) => {
  await page.setViewportSize({ width: 1280, height: 800 });
  await openApp(page);
  await page.getByRole('button', { name: 'Map view' }).click();
  await waitReady(page);
  const head = page.getByTestId('bending-axis-head');
  await expect(head).toBeVisible();
  const start = () => page.evaluate(() => Number(document.querySelector('.bending-axis-line')!.getAttribute('x1')));
  const x0 = await start();

  // Count the camera reads from here on: a still view is read by nobody.
  await page.evaluate(() => {
    const w = window as unknown as { cameraReads: number };
    const view = window.berann.view;
    const read = view.getCamera.bind(view);
    w.cameraReads = 0;
    view.getCamera = () => { w.cameraReads++; return read(); };
  });
  await page.waitForTimeout(1500);
  expect(await page.evaluate(() => (window as unknown as { cameraReads: number }).cameraReads)).toBe(0);

  // The map camera moves east by a fifth of its height: the arrow moves west on screen.
  await page.evaluate(() => {
    const c = window.berann.view.getCamera();
    window.berann.view.setCamera({ mapCentre: [c.mapCentre[0] + c.mapHeight / 5, c.mapCentre[1]] });
  });
  await expect.poll(start).toBeLessThan(x0 - 20);

  // A narrower window: the map (and the arrow on it) moves too.
  const x1 = await start();
  await page.setViewportSize({ width: 1024, height: 700 });
  await expect.poll(async () => Math.abs((await start()) - x1)).toBeGreaterThan(5);
});
