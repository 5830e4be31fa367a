/**
 * Output-grade PNG (src/ui/downloads/png-options.ts, png.ts, png-file.ts; TerrainView.renderTile's options):
 * - Download PNG is clean by default: the same pixels as the view drawn with no handles and no overlays; "Include
 *   handles" draws them;
 * - the width × height typed are the PNG's exact size; other proportions than the screen's widen the view (the
 *   screen's picture is the middle of a wider or taller one), never stretch it; beyond 4× the screen in tiles;
 * - the DPI is in the file (pHYs, pixels per metre); fields that cannot be used are marked and nothing is made.
 */
import { test, expect, type Page } from '@playwright/test';
import { decode, type DecodedPng } from 'fast-png';
import { openMenu } from './app-helpers';
import { centreHandles, download, flush, openProjectsApp } from './projects-helpers';

type Rgba = { width: number; height: number; data: ArrayLike<number> };

const canvasSize = (page: Page) => page.locator('#viewport canvas').evaluate((c: HTMLCanvasElement) => ({ width: c.width, height: c.height }));

/** Fills the PNG's options (in the Export menu) and downloads it. */
async function png(page: Page, o: { width?: number; height?: number; dpi?: number; handles?: boolean; tileSide?: number } = {}): Promise<DecodedPng> {
  await page.evaluate((t) => { window.berannPng!.tileSide = t; }, o.tileSide);
  await openMenu(page, 'Export');
  if (o.width !== undefined) await page.getByLabel('PNG width').fill(String(o.width));
  if (o.height !== undefined) await page.getByLabel('PNG height').fill(String(o.height));
  if (o.dpi !== undefined) await page.getByLabel('PNG DPI').fill(String(o.dpi));
  if (o.handles !== undefined) await page.getByLabel('Include handles').setChecked(o.handles);
  const img = decode((await download(page, 'Download PNG')).bytes, { checkCrc: true });
  expect(img.channels).toBe(4);
  return img;
}

/** The share of pixels of `a` (or of its window at `at`, `b`'s size) whose channels differ from `b`'s by more than `tol`. */
function differing(a: Rgba, b: Rgba, tol = 8, at: [number, number] = [0, 0]): number {
  let n = 0;
  for (let y = 0; y < b.height; y++) for (let x = 0; x < b.width; x++) {
    const i = ((y + at[1]) * a.width + x + at[0]) * 4, j = (y * b.width + x) * 4;
    let d = 0;
    for (let c = 0; c < 3; c++) d = Math.max(d, Math.abs(a.data[i + c] - b.data[j + c]));
    if (d > tol) n++;
  }
  return n / (b.width * b.height);
}

function spread(img: Rgba): number {
  let min = 255, max = 0;
  for (let i = 1; i < img.data.length; i += 4 * 31) { min = Math.min(min, img.data[i]); max = Math.max(max, img.data[i]); }
  return max - min;
}

test.beforeEach(async ({ page }) => {
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 800));
  await flush(page);
});

test('Download PNG is clean by default, Include handles draws the handles and overlays, and the DPI is in the file', async ({ page }) => {
  test.setTimeout(300_000);
  // The fields start at the view's size in device pixels, 300 DPI, without handles.
  const screen = await canvasSize(page);
  await openMenu(page, 'Export');
  await expect(page.getByLabel('PNG width')).toHaveValue(String(screen.width));
  await expect(page.getByLabel('PNG height')).toHaveValue(String(screen.height));
  await expect(page.getByLabel('PNG DPI')).toHaveValue('300');
  await expect(page.getByLabel('Include handles')).not.toBeChecked();
  // In the map view, an overlay on: the displacement arrows, drawn over the terrain where a handle moves it sideways.
  const hs = await centreHandles(page, 800);
  const tenth = await page.evaluate(() => { const d = window.berann.store.getState().fullDem!; return d.georef.transform[1] * d.width * 0.1; });
  hs[1].to = [hs[1].to[0] + tenth, hs[1].to[1], hs[1].to[2]]; // a tenth of the DEM east, in its CRS's units
  await page.evaluate(async (x) => window.berann.setHandles(x), hs);
  await page.getByLabel('Displacement arrows').check();
  await page.getByRole('button', { name: 'Map view', exact: true }).click();
  await page.evaluate(() => window.berann.whenReady());

  const size = { width: 480, height: 300 };
  const clean = await png(page, size);
  expect([clean.width, clean.height]).toEqual([480, 300]);
  expect(clean.resolution).toEqual({ x: 11811, y: 11811, unit: 1 }); // 300 DPI = 11811 pixels per metre
  expect(spread(clean), 'a picture of terrain').toBeGreaterThan(30);
  const withHandles = await png(page, { handles: true, dpi: 600 });
  expect([withHandles.width, withHandles.height]).toEqual([480, 300]);
  expect(withHandles.resolution).toEqual({ x: 23622, y: 23622, unit: 1 });

  // The reference: the same view with its glyphs and overlays taken away (the handles still deform the terrain).
  const bare = await page.evaluate(async (s) => {
    const view = window.berann.view;
    view.setHandles([]);
    view.setOverlays({ vectors: false, foldOver: false, originalContours: false });
    const px = await view.renderTile(s, { x: 0, y: 0, ...s });
    // And with the arrows alone, to show that the view does draw them at this size.
    view.setOverlays({ vectors: true, foldOver: false, originalContours: false });
    const arrows = await view.renderTile(s, { x: 0, y: 0, ...s });
    return { ...s, data: Array.from(px), arrows: Array.from(arrows) };
  }, size);
  const arrowsDiff = differing({ ...size, data: bare.arrows }, bare);
  const cleanDiff = differing(clean, bare);
  const handlesDiff = differing(withHandles, bare);
  console.log(`clean vs bare: ${(cleanDiff * 100).toFixed(3)}% differ; with handles vs bare: ${(handlesDiff * 100).toFixed(3)}%; arrows alone vs bare: ${(arrowsDiff * 100).toFixed(3)}%`);
  expect(arrowsDiff, 'the arrows are in the view').toBeGreaterThan(0.0005);
  // The glyphs are small at this size (their share of the picture is as on screen): some 150 pixels.
  expect(cleanDiff, 'the clean PNG has no glyphs or arrows').toBeLessThan(0.0002);
  expect(handlesDiff, 'Include handles draws the glyphs and the arrows').toBeGreaterThan(0.0005);
});

test('an exact size of other proportions shows more of the view, never stretched; beyond 4× the screen in tiles', async ({ page }) => {
  test.setTimeout(420_000);
  const { width: w, height: h } = await canvasSize(page);
  const screen = await png(page); // the preset: the screen's size
  expect([screen.width, screen.height]).toEqual([w, h]);
  // Wider: the screen's height of view, more at the sides; the middle is the screen's picture.
  const wider = await png(page, { width: w + 160, height: h });
  expect([wider.width, wider.height]).toEqual([w + 160, h]);
  const widerDiff = differing(wider, screen, 8, [80, 0]);
  // Taller: the screen's width of view, more above and below.
  const taller = await png(page, { width: w, height: h + 120 });
  expect([taller.width, taller.height]).toEqual([w, h + 120]);
  const tallerDiff = differing(taller, screen, 8, [0, 60]);
  console.log(`middle of the wider picture vs the screen: ${(widerDiff * 100).toFixed(3)}% differ; of the taller: ${(tallerDiff * 100).toFixed(3)}%`);
  expect(widerDiff).toBeLessThan(0.002);
  expect(tallerDiff).toBeLessThan(0.002);

  // 5× the screen's width, in 1024-pixel tiles: the same picture, larger.
  const big = { width: 5 * w, height: 5 * h };
  const large = await png(page, { ...big, tileSide: 1024 });
  expect([large.width, large.height]).toEqual([big.width, big.height]);
  let diff = 0, n = 0;
  for (let y = 8; y < h - 8; y += 16) for (let x = 8; x < w - 8; x += 16) {
    diff += Math.abs(screen.data[(y * w + x) * 4 + 1] - large.data[((5 * y + 2) * big.width + 5 * x + 2) * 4 + 1]); n++;
  }
  expect(diff / n, 'the 5× picture is the screen\'s, larger').toBeLessThan(25);
  expect(await canvasSize(page)).toEqual({ width: w, height: h }); // the view is back at its own size
});

test('fields that cannot be used are marked, say why, and Download PNG makes nothing', async ({ page }) => {
  let downloaded = false;
  page.on('download', () => { downloaded = true; });
  await openMenu(page, 'Export');
  const width = page.getByLabel('PNG width'), height = page.getByLabel('PNG height'), dpi = page.getByLabel('PNG DPI');
  await width.fill('40000');
  await expect(width).toHaveAttribute('aria-invalid', 'true');
  await expect(height).not.toHaveAttribute('aria-invalid', 'true');
  await expect(page.getByLabel('PNG size')).toHaveValue('custom'); // typing a size leaves the presets
  await page.getByRole('button', { name: 'Download PNG', exact: true }).click();
  await expect(page.getByRole('alert').filter({ hasText: 'at most 32768 pixels a side' })).toBeVisible();

  // Each side possible, too many pixels in all: both are marked.
  await openMenu(page, 'Export');
  await width.fill('20000');
  await height.fill('20000');
  await expect(width).toHaveAttribute('aria-invalid', 'true');
  await expect(height).toHaveAttribute('aria-invalid', 'true');
  await expect(page.locator('#png-problem')).toContainText('million pixels');

  await width.fill('');
  await height.fill('300');
  await expect(width).toHaveAttribute('aria-invalid', 'true');
  await expect(page.locator('#png-problem')).toContainText('whole numbers of pixels');
  await width.fill('400');
  await expect(width).not.toHaveAttribute('aria-invalid', 'true');
  await expect(page.locator('#png-problem')).toBeEmpty();
  await expect(page.getByText('Prints at 3.4 × 2.5 cm')).toBeVisible(); // 400 × 300 pixels at 300 DPI

  await dpi.fill('0');
  await expect(dpi).toHaveAttribute('aria-invalid', 'true');
  await page.getByRole('button', { name: 'Download PNG', exact: true }).click();
  await expect(page.getByRole('alert').filter({ hasText: 'The DPI is a number from 1' })).toBeVisible();
  await page.waitForTimeout(500);
  expect(downloaded).toBe(false);

  // A preset fills the fields from the screen again.
  await openMenu(page, 'Export');
  await dpi.fill('300');
  await page.getByLabel('PNG size').selectOption('2');
  const screen = await canvasSize(page);
  await expect(width).toHaveValue(String(screen.width * 2));
  await expect(height).toHaveValue(String(screen.height * 2));
});
