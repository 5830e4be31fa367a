/**
 * Download PNG in tiles (src/ui/downloads/png.ts, TerrainView.renderTile): a 2× PNG stitched from 512-pixel tiles
 * equals the same size rendered in one piece, in the perspective and in the side-by-side view; 1× equals the canvas
 * on screen. A 4× PNG is encoded in a worker: the page stays responsive meanwhile, and Cancel stops it.
 */
import { test, expect, type Page } from '@playwright/test';
import { decode } from 'fast-png';
import { readFileSync } from 'node:fs';
import { centreHandles, flush, openProjectsApp } from './projects-helpers';
import { openMenu } from './app-helpers';

type Img = { width: number; height: number; data: Uint8Array | Uint8ClampedArray | Uint16Array };

async function downloadPng(page: Page, tileSide: number | undefined): Promise<Img> {
  await page.evaluate((t) => { window.berannPng!.tileSide = t; }, tileSide);
  await openMenu(page, 'Export');
  const [d] = await Promise.all([page.waitForEvent('download', { timeout: 120_000 }), page.getByRole('button', { name: 'Download PNG', exact: true }).click()]);
  const img = decode(readFileSync((await d.path())!));
  expect(img.channels).toBe(4);
  return img;
}

/** Pixels whose channels differ by more than `tol`, and how many of them lie next to a tile seam. */
function compare(a: Img, b: Img, tol: number, seam: number): { differing: number; nearSeam: number; spread: number } {
  let differing = 0, nearSeam = 0, min = 255, max = 0;
  for (let y = 0; y < a.height; y++) for (let x = 0; x < a.width; x++) {
    const i = (y * a.width + x) * 4;
    min = Math.min(min, a.data[i + 1]); max = Math.max(max, a.data[i + 1]);
    let d = 0;
    for (let c = 0; c < 4; c++) d = Math.max(d, Math.abs(a.data[i + c] - b.data[i + c]));
    if (d > tol) {
      differing++;
      if (x % seam <= 1 || x % seam >= seam - 2 || y % seam <= 1 || y % seam >= seam - 2) nearSeam++;
    }
  }
  return { differing, nearSeam, spread: max - min };
}

test('a 2× PNG stitched from 512-pixel tiles equals the one-piece render; 1× equals the screen', async ({ page }) => {
  test.setTimeout(300_000);
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 800));
  await flush(page);
  const canvas = await page.locator('#viewport canvas').evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
  await openMenu(page, 'Export');
  await page.getByLabel('PNG size').selectOption('2');

  for (const mode of ['perspective', 'split'] as const) {
    await page.locator(`button[data-mode="${mode}"]`).click();
    await page.evaluate(() => window.berann.whenReady());
    const tiled = await downloadPng(page, 512);
    const whole = await downloadPng(page, undefined);
    expect([tiled.width, tiled.height], mode).toEqual([canvas[0] * 2, canvas[1] * 2]);
    expect([whole.width, whole.height], mode).toEqual([canvas[0] * 2, canvas[1] * 2]);
    const c = compare(tiled, whole, 8, 512);
    console.log(`${mode}: ${c.differing} of ${tiled.width * tiled.height} pixels differ by more than 8 (${c.nearSeam} at a seam), green spread ${c.spread}`);
    expect(c.spread, `${mode}: a picture of terrain, not a blank buffer`).toBeGreaterThan(30);
    expect(c.differing / (tiled.width * tiled.height), mode).toBeLessThan(0.001);
  }

  // 1×: one tile of the canvas's own size is the picture on screen (read back in the task that drew it).
  await page.locator('button[data-mode="perspective"]').click();
  await page.evaluate(() => window.berann.whenReady());
  const screen = await page.evaluate(async () => {
    const view = window.berann.view;
    const c = document.querySelector('#viewport canvas') as HTMLCanvasElement;
    const { width: w, height: h } = c;
    const tile = await view.renderTile({ width: w, height: h }, { x: 0, y: 0, width: w, height: h });
    await view.renderNow();
    const gl = c.getContext('webgl2')!;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let differing = 0;
    for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) {
      const a = (y * w + x) * 4, b = ((h - 1 - y) * w + x) * 4;
      let d = 0;
      for (let k = 0; k < 3; k++) d = Math.max(d, Math.abs(tile[a + k] - px[b + k]));
      if (d > 8) differing++;
    }
    return { differing, n: w * h, size: [c.width, c.height] };
  });
  expect(screen.size).toEqual(canvas); // the canvas is back at its own size
  expect(screen.differing / screen.n).toBeLessThan(0.001);
});

test.describe('a large window', () => {
  test.use({ viewport: { width: 1600, height: 1000 } });

  test('a 4× PNG is encoded in a worker: the page stays responsive, and Cancel stops it', async ({ page }) => {
    test.setTimeout(300_000);
    await openProjectsApp(page);
    let downloaded = false;
    page.on('download', () => { downloaded = true; });
    const canvasSize = () => page.locator('#viewport canvas').evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
    const before = await canvasSize();
    await openMenu(page, 'Export');
    await page.getByLabel('PNG size').selectOption('4');
    await page.getByRole('button', { name: 'Download PNG', exact: true }).click(); // the Export menu is open
    // One download at a time: while the tiles render, the other downloads wait.
    await expect(page.getByRole('progressbar', { name: /^Rendering fuji\.png/ })).toBeVisible();
    await expect(page.getByRole('button', { name: 'Download deformed DEM', includeHidden: true })).toBeDisabled();
    await expect(page.getByRole('button', { name: 'Download PNG', exact: true, includeHidden: true })).toBeDisabled();
    const encoding = page.getByRole('progressbar', { name: /Rendering fuji\.png: encoding/ });
    await expect(encoding).toBeVisible({ timeout: 240_000 });
    // The progress bar and its Cancel button take no room from the terrain view.
    expect(await canvasSize()).toEqual(before);
    // The page's thread stays free: timers fire every few milliseconds. Encoding on that thread would hold this
    // evaluation until it ended (and the bar with it), and then the timers would fire late, a few times at most.
    const ticks = await page.evaluate(async () => {
      let n = 0;
      const end = performance.now() + 300;
      await new Promise<void>((resolve) => {
        const tick = () => { n++; if (performance.now() < end) setTimeout(tick, 10); else resolve(); };
        setTimeout(tick, 10);
      });
      return n;
    });
    expect(ticks).toBeGreaterThanOrEqual(5);
    await expect(encoding).toBeVisible(); // still encoding
    await page.getByRole('button', { name: 'Cancel', exact: true }).click();
    await expect(encoding).toBeHidden();
    await expect(page.getByRole('status')).toContainText('Cancelled the PNG');
    await page.waitForTimeout(1000);
    expect(downloaded).toBe(false);
    // The next PNG is made as before.
    await openMenu(page, 'Export');
    await page.getByLabel('PNG size').selectOption('1');
    const [d] = await Promise.all([page.waitForEvent('download', { timeout: 120_000 }), page.getByRole('button', { name: 'Download PNG', exact: true }).click()]);
    const img = decode(readFileSync((await d.path())!));
    expect([img.width, img.height]).toEqual(before);
    expect(await canvasSize()).toEqual(before);
  });
});
