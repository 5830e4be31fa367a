/**
 * The projects warning (#projects-alert: storage failures, refused links) shows over the top of the 3D view, with a
 * close button, and never moves or resizes the view.
 */
import { test, expect, type Page } from '@playwright/test';
import { openApp, viewport } from './app-helpers';

let page: Page;
test.beforeAll(async ({ browser }) => {
  page = await browser.newPage({ viewport: { width: 1024, height: 700 } });
  await openApp(page);
  await page.evaluate(() => window.berannProjects?.started);
});
test.afterAll(async () => { await page?.close(); });

test('the warning is an overlay over the top of the view, which keeps its box, and Dismiss closes it', async () => {
  const alert = page.locator('#projects-alert');
  await expect(alert).toBeHidden();
  const before = await viewport(page).boundingBox();
  await page.evaluate(() => window.berannProjects!.alert('Saved projects are kept in memory only: storage is not allowed here, as in private browsing.'));
  await expect(alert).toBeVisible();
  await expect(alert).toHaveRole('alert');
  await expect(alert).toContainText('kept in memory only');
  // The view keeps its place and size while the warning shows.
  expect(await viewport(page).boundingBox()).toEqual(before);
  // The warning lies over the top of the view, inside it.
  const box = (await alert.boundingBox())!;
  expect(box.y).toBeGreaterThanOrEqual(before!.y);
  expect(box.y + box.height).toBeLessThan(before!.y + before!.height / 3);
  expect(box.x).toBeGreaterThanOrEqual(before!.x);
  expect(box.x + box.width).toBeLessThanOrEqual(before!.x + before!.width + 0.5);
  await page.getByRole('button', { name: 'Dismiss' }).click();
  await expect(alert).toBeHidden();
  expect(await viewport(page).boundingBox()).toEqual(before);
});
