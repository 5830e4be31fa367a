/** Writes docs/screenshot.png (1280×800): the app on the Fuji sample with a visible deformation and a few handles. */
import { test, expect } from '@playwright/test';
import path from 'node:path';
import { REPO_ROOT, lumaVariance, openApp, shot, waitReady } from './app-helpers';

test('docs/screenshot.png shows the app with a deformation and handles', async ({ page }) => {
  await page.setViewportSize({ width: 1280, height: 800 });
  await openApp(page);
  await page.evaluate(async () => {
    const b = window.berann;
    const dem = b.store.getState().dem!, t = dem.georef.transform;
    // Handles on the surface: longitude, latitude and the DEM's elevation there.
    const at = (lon: number, lat: number): [number, number, number] => {
      const col = Math.round((lon - t[0]) / t[1] - 0.5), row = Math.round((lat - t[3]) / t[5] - 0.5);
      return [lon, lat, dem.elevations[row * dem.width + col]];
    };
    const moved = (v: [number, number, number], dLat: number, dz: number): [number, number, number] => [v[0], v[1] + dLat, v[2] + dz];
    const summit = at(138.7274, 35.3606);
    const nw = at(138.6, 35.45);
    const sw = at(138.62, 35.22), se = at(138.83, 35.22), ne = at(138.85, 35.42);
    // As a panorama painter would: Fuji raised and brought forward, the foreground held, a range to the north-west
    // lifted, the hills to the north-east pushed apart.
    await b.setHandles([
      { id: 'h1', kind: 'point', from: summit, to: moved(summit, -0.03, 1200) },
      { id: 'h2', kind: 'point', from: sw, to: sw },
      { id: 'h3', kind: 'point', from: se, to: se },
      { id: 'h4', kind: 'vertical', from: nw, to: moved(nw, 0, 900) },
      { id: 'h5', kind: 'radial', from: ne, to: ne, radius: 7000, strength: 0.5 },
    ]);
    b.store.dispatch({ type: 'select', ids: ['h1'] });
  });
  await page.getByRole('button', { name: 'Side by side' }).click();
  await page.getByLabel('Displacement arrows').check();
  await waitReady(page);
  const img = await shot(page);
  expect(img.width).toBe(1280);
  expect(img.height).toBe(800);
  expect(lumaVariance(img)).toBeGreaterThan(100);
  await page.screenshot({ path: path.join(REPO_ROOT, 'docs', 'screenshot.png') });
});
