/**
 * Reading a DEM shows progress with Cancel, which terminates the reading worker and leaves the terrain and project
 * as they were; a DEM address that fails (refused connection, 404, a web page) says so in words, with no uncaught
 * error in the page.
 */
import { test, expect, type Page, type Worker } from '@playwright/test';
import { command, openApp } from './app-helpers';

test.describe.configure({ mode: 'serial' });

const HOST = 'https://dem.example.org';
const cors = { 'access-control-allow-origin': '*', 'access-control-allow-headers': '*', 'access-control-expose-headers': 'content-range, content-length' };

let page: Page;
const pageErrors: string[] = [];
test.beforeAll(async ({ browser }) => {
  page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.route(`${HOST}/**`, async (route) => {
    const req = route.request();
    if (req.method() === 'OPTIONS') return route.fulfill({ status: 204, headers: { ...cors, 'access-control-allow-methods': 'GET, HEAD' } });
    const file = new URL(req.url()).pathname.split('/').pop();
    // A host that never answers: the read waits until it is cancelled.
    if (file === 'slow.tif') return;
    if (file === 'refused.tif') return route.abort('connectionrefused');
    if (file === 'missing.tif') return route.fulfill({ status: 404, headers: cors, body: 'Not found' });
    if (file === 'page.tif') {
      return route.fulfill({ status: 200, headers: { ...cors, 'content-type': 'text/html' }, body: '<!DOCTYPE html><html><head><title>Download</title></head><body>Get the DEM</body></html>' });
    }
    return route.abort();
  });
  await openApp(page);
});
test.afterAll(async () => { await page.close(); });

async function openUrl(url: string): Promise<void> {
  await command(page, 'File', 'Open URL');
  await page.locator('#url-input').fill(url);
  await page.locator('#url-form').getByRole('button', { name: 'Load URL' }).click();
}

test('Cancel while a DEM is read terminates the worker; the terrain, handles and project stay', async () => {
  await page.evaluate(() => window.berann.setHandles([{ id: 'h1', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.7274, 35.3306, 4200] }]));
  const before = await page.evaluate(() => {
    const s = window.berann.store.getState();
    return { name: s.fullDem?.name, level: s.level, handles: JSON.stringify(s.handles) };
  });
  expect(before.name).toBe('fuji.tif');
  await expect(page.locator('#progress-cancel')).toBeHidden();

  const workerStarted = page.waitForEvent('worker', (w) => /read-dem/.test(w.url()));
  await openUrl(`${HOST}/slow.tif`);
  const worker: Worker = await workerStarted;
  const workerClosed = new Promise<void>((ok) => worker.on('close', () => ok()));

  const progress = page.locator('#progress');
  await expect(progress).toBeVisible();
  await expect(progress).toContainText('Reading slow.tif');
  const cancel = progress.getByRole('button', { name: 'Cancel' });
  await expect(cancel).toBeVisible();
  await cancel.click();

  await workerClosed; // the worker was terminated, not left waiting on the host
  await expect(progress).toBeHidden();
  await expect(page.locator('#status')).toContainText('Reading slow.tif was cancelled. fuji.tif: 1712 × 1425 cells');
  await expect(page.locator('#error')).toHaveText('');
  const after = await page.evaluate(() => {
    const s = window.berann.store.getState();
    return { name: s.fullDem?.name, level: s.level, handles: JSON.stringify(s.handles) };
  });
  expect(after).toEqual(before);
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready');
  expect(pageErrors).toEqual([]);
});

test('a DEM address that fails says why in words, keeps the terrain, and leaves no uncaught error', async () => {
  const cases: Array<[string, RegExp]> = [
    ['refused.tif', /^refused\.tif could not be fetched: dem\.example\.org did not answer\. Check the address and your connection\.$/],
    ['missing.tif', /^missing\.tif could not be fetched: the server at dem\.example\.org answered HTTP 404/],
    ['page.tif', /^page\.tif: this address returned a web page, not a GeoTIFF/],
  ];
  for (const [file, message] of cases) {
    await openUrl(`${HOST}/${file}`);
    await expect(page.locator('#error')).toHaveText(message);
    await expect(page.locator('#progress')).toBeHidden();
    expect(await page.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('fuji.tif');
  }
  await expect(page.locator('#error')).not.toContainText('byte order');
  // Offline: its own sentence, not a guess at the server.
  await page.context().setOffline(true);
  await openUrl(`${HOST}/elsewhere.tif`);
  await expect(page.locator('#error')).toHaveText(/^You are offline: elsewhere\.tif on dem\.example\.org can be read once the connection is back\.$/);
  await page.context().setOffline(false);
  expect(await page.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('fuji.tif');
  expect(pageErrors).toEqual([]);
});
