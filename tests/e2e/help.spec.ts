/** Help: it lists the mouse and undo/redo beside the keys, and opening or closing it leaves the camera alone. */
import { test, expect } from '@playwright/test';
import { openApp } from './app-helpers';

test('Help lists the mouse and undo/redo, and opening it (button or ?) leaves the camera where it was', async ({ page }) => {
  await openApp(page);
  const camera = () => page.evaluate(() => window.berann.view.getCamera());
  const before = await camera();
  await page.getByRole('button', { name: 'Help' }).click();
  const dialog = page.getByRole('dialog', { name: 'Keyboard shortcuts' });
  await expect(dialog).toBeVisible();
  for (const text of ['Undo', 'Redo', 'Orbit', 'Pan', 'Zoom', 'Show original', 'Go to fold', 'Rotate selection', 'Move selection']) {
    await expect(dialog).toContainText(text);
  }
  await page.keyboard.press('Escape');
  await expect(dialog).toBeHidden();
  await page.locator('body').press('?');
  await expect(dialog).toBeVisible();
  await page.getByRole('button', { name: 'Close' }).click();
  await expect(dialog).toBeHidden();
  expect(await camera()).toEqual(before);
});
