/** The colour ramp knows sea level: a topo-bathymetric DEM shows its sea floor in blues, its land in the atlas ramp. */
import { test, expect } from '@playwright/test';
import { openApp, shot, testData, viewport, waitReady } from './app-helpers';

/** Fractions of the view's pixels that are blue (sea) and green-to-brown (land). */
async function colours(page: import('@playwright/test').Page) {
  const img = await shot(viewport(page));
  let blue = 0, land = 0, n = 0;
  for (let i = 0; i < img.width * img.height; i += 7) {
    const r = img.data[i * img.channels], g = img.data[i * img.channels + 1], b = img.data[i * img.channels + 2];
    n++;
    if (b > r + 40 && b > g + 5) blue++;
    else if (g >= b + 10 || r >= b + 30) land++;
  }
  return { blue: blue / n, land: land / n };
}

test('ETOPO1 (sea floor to summits): oceans in blue, continents in the land ramp; a land-only DEM has no blue', async ({ page }) => {
  await openApp(page);
  const fuji = await colours(page);
  expect(fuji.blue).toBeLessThan(0.01); // the sample is all above sea level (the sky is grey-blue, not this blue)
  await page.locator('#open-dem-input').setInputFiles(testData('etopo1_ice_1deg.tif'));
  await expect(page.locator('#status')).toContainText('etopo1_ice_1deg.tif', { timeout: 120_000 });
  await waitReady(page);
  await page.getByRole('button', { name: 'Map view' }).click();
  await waitReady(page);
  const world = await colours(page);
  expect(world.blue).toBeGreaterThan(0.3);
  expect(world.land).toBeGreaterThan(0.08);
});
