/**
 * Start-up and loading: the built-in sample, every supported format through the "Open DEM" file input, and a bad
 * file, which must show a plain error and keep the terrain.
 */
import { test, expect, type Page } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { command, diffFraction, lumaVariance, openApp, shot, testData, viewport, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
test.beforeAll(async ({ browser }) => {
  page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
});
test.afterAll(async () => { await page.close(); });

test('the page opens on the Fuji sample at an interactive pyramid level', async () => {
  await openApp(page);
  await expect(page).toHaveTitle(/Berann/);
  await expect(page.locator('#status[role=status]')).toContainText('fuji.tif: 1712 × 1425 cells');
  const s = await page.evaluate(() => {
    const st = window.berann.store.getState();
    return { w: st.dem!.width, h: st.dem!.height, level: st.level };
  });
  expect(s.level).toBeGreaterThan(0);
  expect(s.w * s.h).toBeLessThanOrEqual(400_000);
  await expect(page.getByLabel('Pyramid level')).toHaveValue(String(s.level));
  const img = await shot(viewport(page));
  expect(lumaVariance(img)).toBeGreaterThan(50);
});

// Each differs from the one before it (the .hgt holds the same Rainier data as the GeoTIFF, so they are apart).
const FORMATS: Array<{ files: string[]; size: string }> = [
  { files: ['rainier_srtm3_deflate.tif'], size: '1201 × 1201 cells' },
  { files: ['frontrange_srtmgl3.asc', 'frontrange_srtmgl3.prj'], size: '758 × 758 cells' },
  { files: ['N46W122.hgt'], size: '1201 × 1201 cells' },
  { files: ['fuji_srtm1_terrarium_10_906_404.png'], size: '512 × 512 cells' },
  { files: ['frontrange_srtmgl3_terrainrgb_11_423_773.png'], size: '256 × 256 cells' },
];

for (const f of FORMATS) {
  test(`"Open DEM" reads ${f.files.join(' + ')}`, async () => {
    const before = await shot(viewport(page));
    const chooser = page.waitForEvent('filechooser');
    await command(page, 'File', 'Open DEM');
    await (await chooser).setFiles(f.files.map(testData));
    await expect(page.locator('#status[role=status]')).toContainText(`${f.files[0]}: ${f.size}`, { timeout: 120_000 });
    await waitReady(page);
    await expect(page.locator('#error[role=alert]')).toBeEmpty();
    const after = await shot(viewport(page));
    expect(lumaVariance(after)).toBeGreaterThan(20);
    expect(diffFraction(before, after)).toBeGreaterThan(0.05);
    if (f.files[0].endsWith('.asc')) {
      // The .prj chosen with the grid gave it its CRS.
      const wkt = await page.evaluate(() => window.berann.store.getState().fullDem!.georef.wkt);
      expect(wkt).toContain('GEOGCS');
    }
  });
}

test('a file that is no DEM shows a plain error and keeps the terrain', async () => {
  const name = await page.evaluate(() => window.berann.store.getState().fullDem!.name);
  const before = await shot(viewport(page));
  await page.locator('#open-dem-input').setInputFiles({ name: 'holiday.tif', mimeType: 'image/tiff', buffer: Buffer.from('this is not a GeoTIFF at all') });
  const alert = page.locator('#error[role=alert]');
  await expect(alert).toContainText('holiday.tif');
  await expect(alert).not.toContainText(/at .*\.ts:\d+|Error:/);
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().fullDem!.name)).toBe(name);
  await expect(page.locator('#status[role=status]')).toContainText(name);
  expect(diffFraction(before, await shot(viewport(page)))).toBeLessThan(0.01);
  // A click dismisses the error; so does the next good file.
  await alert.click();
  await expect(alert).toBeEmpty();
  await page.locator('#open-dem-input').setInputFiles({ name: 'empty.hgt', mimeType: 'application/octet-stream', buffer: Buffer.alloc(0) });
  await expect(alert).toContainText('empty.hgt is empty');
  await page.locator('#open-dem-input').setInputFiles(testData('landlab_pre_runout_DEM.asc'));
  await expect(page.locator('#status[role=status]')).toContainText('landlab_pre_runout_DEM.asc: 80 × 122 cells');
  await expect(alert).toBeEmpty();
});

test('a big DEM gets the "Pyramid level" control; changing the level changes the mesh', async () => {
  await page.locator('#open-dem-input').setInputFiles(testData('srtm3_N00E010_utm32n.tif'));
  await expect(page.locator('#status[role=status]')).toContainText('srtm3_N00E010_utm32n.tif: 1205 × 1197 cells');
  await waitReady(page);
  const level = page.getByLabel('Pyramid level');
  await expect(level).toHaveValue('1');
  const camera = await page.evaluate(() => window.berann.view.getCamera());
  await level.selectOption('2');
  await waitReady(page);
  // Another level of the same DEM keeps the view.
  const after = await page.evaluate(() => window.berann.view.getCamera());
  for (let k = 0; k < 3; k++) expect(after.position[k]).toBeCloseTo(camera.position[k], 0);
  const dims = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return [d.width, d.height]; });
  expect(dims[0]).toBeLessThan(400);
  await expect(page.locator('#status[role=status]')).toContainText('pyramid level 2');
});

test('window.berann.loadDemBytes opens a DEM from bytes', async () => {
  const bytes = Array.from(readFileSync(testData('eudem_subset_N2000000E4000000_epsg3035.tif')));
  await page.evaluate((b) => window.berann.loadDemBytes(new Uint8Array(b), 'eudem.tif'), bytes);
  await waitReady(page);
  await expect(page.locator('#status[role=status]')).toContainText('eudem.tif: 42 × 42 cells');
});

test('"Open URL" reads a Cloud-Optimized GeoTIFF by range requests, with a progress bar meanwhile', async () => {
  const url = new URL('samples/fuji.tif', page.url()).href;
  const ranges: string[] = [];
  page.on('request', (r) => { const h = r.headers().range; if (r.url() === url && h) ranges.push(h); });
  // Record whether the progress bar showed up, with its label, while the read was under way.
  await page.evaluate(() => {
    const w = window as unknown as { sawProgress: string | null };
    w.sawProgress = null;
    new MutationObserver(() => {
      const bar = document.querySelector('[role=progressbar]') as HTMLElement;
      if (!document.getElementById('progress')!.hidden) w.sawProgress = bar.getAttribute('aria-labelledby') && document.getElementById(bar.getAttribute('aria-labelledby')!)!.textContent;
    }).observe(document.getElementById('progress')!, { attributes: true, childList: true, subtree: true });
  });
  await command(page, 'File', 'Open URL');
  await page.getByLabel('DEM URL').fill(url);
  await page.getByRole('button', { name: 'Load URL' }).click();
  await expect(page.locator('#status[role=status]')).toContainText('fuji.tif: 1712 × 1425 cells');
  await waitReady(page);
  expect(ranges.length).toBeGreaterThan(0);
  expect(await page.evaluate(() => (window as unknown as { sawProgress: string | null }).sawProgress)).toContain('Reading fuji.tif');
  // A URL that is no web address is refused in words.
  await command(page, 'File', 'Open URL');
  await page.getByLabel('DEM URL').fill('ftp://example.org/dem.tif');
  await page.getByRole('button', { name: 'Load URL' }).click();
  await expect(page.locator('#error[role=alert]')).toContainText('not an http(s) address');
});

test('a DEM dropped onto the page opens', async () => {
  const bytes = Array.from(readFileSync(testData('landlab_pre_runout_DEM.asc')));
  await page.evaluate((b) => {
    const dt = new DataTransfer();
    dt.items.add(new File([new Uint8Array(b)], 'dropped.asc'));
    const target = document.getElementById('viewport')!;
    target.dispatchEvent(new DragEvent('dragenter', { dataTransfer: dt, bubbles: true }));
    target.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
    target.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, bytes);
  await expect(page.locator('#status[role=status]')).toContainText('dropped.asc: 80 × 122 cells');
  await waitReady(page);
  await expect(page.locator('#drop-hint')).toBeHidden();
});
