/** Legible handles: each glyph carries its id on the terrain, and hovering a glyph or its panel row highlights both. */
import { test, expect, type Page } from '@playwright/test';
import { handleOnScreen, shot, useSharedAppPage, viewport, viewportCentre, waitReady, type Pixels } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

/** Pixels in a box (client coordinates) that pass `pick`. */
async function count(img: Pixels, box: { x: number; y: number; w: number; h: number }, pick: (r: number, g: number, b: number) => boolean) {
  const vp = (await viewport(page).boundingBox())!;
  let n = 0;
  for (let y = Math.round(box.y - vp.y); y < box.y - vp.y + box.h; y++) {
    for (let x = Math.round(box.x - vp.x); x < box.x - vp.x + box.w; x++) {
      const i = (y * img.width + x) * img.channels;
      if (pick(img.data[i], img.data[i + 1], img.data[i + 2])) n++;
    }
  }
  return n;
}
const dark = (r: number, g: number, b: number) => r < 70 && g < 70 && b < 80;
const blue = (r: number, g: number, b: number) => b > r + 60 && b > g + 20;

test('a handle shows its id beside its glyph', async () => {
  const [cx, cy] = await viewportCentre(page);
  const before = await shot(viewport(page));
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await page.mouse.click(cx, cy);
  await waitReady(page);
  await page.getByRole('button', { name: 'Navigate' }).click();
  await page.mouse.move(cx - 300, cy + 200); // away from the glyph
  await waitReady(page);
  const [gx, gy] = await handleOnScreen(page, 'h1');
  const labelBox = { x: gx + 4, y: gy - 26, w: 40, h: 24 };
  expect(await count(await shot(viewport(page)), labelBox, dark)).toBeGreaterThan(10);
  expect(await count(before, labelBox, dark)).toBeLessThan(3);
});

test('hovering the panel row enlarges the glyph; hovering the glyph marks the row', async () => {
  await page.evaluate(() => window.berann.store.dispatch({ type: 'select', ids: [] })); // its own colour, not the selection's
  await waitReady(page);
  const [gx, gy] = await handleOnScreen(page, 'h1');
  const around = { x: gx - 14, y: gy - 14, w: 28, h: 28 };
  const plain = await count(await shot(viewport(page)), around, blue);
  await page.locator('li.handle-row[data-handle="h1"]').hover();
  await waitReady(page);
  const hovered = await count(await shot(viewport(page)), around, blue);
  expect(hovered).toBeGreaterThan(plain * 1.5);

  await page.mouse.move(gx - 200, gy + 150);
  await expect(page.locator('li.handle-row[data-handle="h1"]')).not.toHaveClass(/hovered/);
  await page.mouse.move(gx, gy);
  await expect(page.locator('li.handle-row[data-handle="h1"]')).toHaveClass(/hovered/);
  await page.mouse.move(gx - 200, gy + 150);
  await expect(page.locator('li.handle-row[data-handle="h1"]')).not.toHaveClass(/hovered/);
});

test('while a handle is dragged, a readout beside the pointer says how far it has gone', async () => {
  const [gx, gy] = await handleOnScreen(page, 'h1');
  const q0 = await page.evaluate(() => window.berann.getHandles()[0].to);
  await page.mouse.move(gx, gy);
  await page.mouse.down();
  await page.mouse.move(gx + 60, gy - 20, { steps: 4 });
  await waitReady(page);
  const readout = page.locator('.drag-readout');
  await expect(readout).toBeVisible();
  const text = (await readout.textContent())!;
  const shown = Number(/^h1: ([\d,]+) m$/.exec(text)![1].replace(/,/g, ''));
  const moved = await page.evaluate((q0) => {
    const ms = window.berann.modelSpace()!, q = window.berann.getHandles()[0].to;
    return Math.hypot((q[0] - q0[0]) * ms.scale[0], (q[1] - q0[1]) * ms.scale[1]);
  }, q0);
  expect(moved).toBeGreaterThan(50);
  expect(Math.abs(shown - moved)).toBeLessThanOrEqual(1);
  await page.mouse.up();
  await expect(readout).toBeHidden();
});
