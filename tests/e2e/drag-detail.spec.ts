/**
 * Dragging without a GPU (src/ui/drag-detail.ts): on SwiftShader a drag draws and deforms a coarser pyramid level,
 * and the release brings back the level shown, deformed as if the handles had been set there directly.
 */
import { test, expect, type Page } from '@playwright/test';
import { getHandles, handleOnScreen, useSharedAppPage, viewportCentre, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

/** The displacement the view shows: grid size and the values. */
const shown = () => page.evaluate(() => {
  const d = window.berann.view.readDisplacement()!;
  return { width: d.width, height: d.height, data: Array.from(d.data) };
});

test('a drag shows a coarser level while the pointer moves, and the level shown again on release', async () => {
  expect(await page.evaluate(() => window.berann.view.softwareRendering)).toBe(true);
  await page.getByRole('button', { name: 'Add point handle' }).click();
  const [cx, cy] = await viewportCentre(page);
  await page.mouse.click(cx, cy);
  await waitReady(page);
  await page.mouse.click(cx + 150, cy + 40);
  await waitReady(page);
  await page.getByRole('button', { name: 'Navigate' }).click();
  const dem = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return { width: d.width, height: d.height }; });

  // A click on a handle without moving it is no drag: the level shown stays.
  const at = await handleOnScreen(page, 'h1');
  await page.mouse.click(at[0], at[1]);
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().dragging)).toBe(false);
  expect((await shown()).width).toBe(dem.width);

  await page.mouse.move(at[0], at[1]);
  await page.mouse.down();
  for (let i = 1; i <= 4; i++) {
    await page.mouse.move(at[0] + 20 * i, at[1] - 8 * i);
    await waitReady(page);
  }
  expect(await page.evaluate(() => window.berann.store.getState().dragging)).toBe(true);
  const during = await shown();
  expect(during.width).toBeLessThan(dem.width);
  expect(during.height).toBeLessThan(dem.height);
  // The preview is deformed too: the dragged handle moves the terrain there.
  expect(during.data.some((v) => Math.abs(v) > 1)).toBe(true);

  await page.mouse.up();
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().dragging)).toBe(false);
  const after = await shown();
  expect([after.width, after.height]).toEqual([dem.width, dem.height]);

  // The same handles set directly (no drag) give the same terrain at the level shown.
  const handles = await getHandles(page);
  await page.evaluate(() => window.berann.store.dispatch({ type: 'setHandles', handles: [] }));
  await waitReady(page);
  await page.evaluate((hs) => window.berann.store.dispatch({ type: 'setHandles', handles: hs }), handles);
  await waitReady(page);
  const direct = await shown();
  let worst = 0, moved = 0;
  for (let i = 0; i < direct.data.length; i++) {
    const a = after.data[i], b = direct.data[i];
    if (Number.isNaN(a) || Number.isNaN(b)) { expect(Number.isNaN(a)).toBe(Number.isNaN(b)); continue; }
    worst = Math.max(worst, Math.abs(a - b));
    moved = Math.max(moved, Math.abs(b));
  }
  expect(moved).toBeGreaterThan(50);
  expect(worst).toBeLessThan(0.01);
});

test('Esc during a drag puts the handle back and shows the level shown again', async () => {
  const before = (await getHandles(page))[0].to;
  const at = await handleOnScreen(page, 'h1');
  await page.mouse.move(at[0], at[1]);
  await page.mouse.down();
  await page.mouse.move(at[0] - 30, at[1] + 10);
  await waitReady(page);
  expect((await shown()).width).toBeLessThan(await page.evaluate(() => window.berann.store.getState().dem!.width));
  await page.keyboard.press('Escape');
  await page.mouse.up();
  await waitReady(page);
  expect((await getHandles(page))[0].to).toEqual(before);
  expect((await shown()).width).toBe(await page.evaluate(() => window.berann.store.getState().dem!.width));
});
