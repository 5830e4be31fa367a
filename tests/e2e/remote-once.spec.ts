/**
 * "Open URL" on a DEM of at most 64 MiB downloads it once (issue #12): the reading worker fetches it whole and returns
 * its bytes with the DEM, and the project made on it is hashed (and, for plain http, stored) from those bytes, not
 * from a second download. Playwright plays the hosts, counting every byte each request for the address was sent.
 */
import { test, expect, type Page, type Route } from '@playwright/test';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { REPO_ROOT, command, openApp, waitReady } from './app-helpers';

const FUJI = readFileSync(path.join(REPO_ROOT, 'public/samples/fuji.tif'));
const FUJI_SHA = createHash('sha256').update(FUJI).digest('hex');
const cors = { 'access-control-allow-origin': '*', 'access-control-allow-headers': '*', 'access-control-expose-headers': 'content-range, content-length, accept-ranges, etag' };

interface Sent { method: string; start: number; end: number }

/** Answers requests for `url` as a COG host does (CORS, HEAD, Range with 206), logging the bytes of each answer. */
async function serveFile(page: Page, url: string, bytes: Buffer): Promise<Sent[]> {
  const log: Sent[] = [];
  await page.route(url, async (route: Route) => {
    const req = route.request();
    if (req.method() === 'OPTIONS') return route.fulfill({ status: 204, headers: { ...cors, 'access-control-allow-methods': 'GET, HEAD' } });
    const head = { ...cors, 'accept-ranges': 'bytes', 'content-type': 'image/tiff', etag: '"v1"' };
    if (req.method() === 'HEAD') {
      log.push({ method: 'HEAD', start: 0, end: -1 });
      return route.fulfill({ status: 200, headers: { ...head, 'content-length': String(bytes.length) }, body: '' });
    }
    const m = /bytes=(\d+)-(\d*)/.exec(req.headers()['range'] ?? '');
    if (!m) {
      log.push({ method: 'GET', start: 0, end: bytes.length - 1 });
      return route.fulfill({ status: 200, headers: head, body: bytes });
    }
    const start = Number(m[1]), end = Math.min(m[2] ? Number(m[2]) : bytes.length - 1, bytes.length - 1);
    log.push({ method: 'GET', start, end });
    return route.fulfill({ status: 206, body: bytes.subarray(start, end + 1), headers: { ...head, 'content-range': `bytes ${start}-${end}/${bytes.length}` } });
  });
  return log;
}

/** The bytes sent in all, and whether any byte was sent twice. */
function transferred(log: Sent[]): { bytes: number; twice: boolean } {
  const gets = log.filter((s) => s.method === 'GET').sort((a, b) => a.start - b.start);
  let bytes = 0, twice = false;
  gets.forEach((s, i) => { bytes += s.end - s.start + 1; if (i > 0 && s.start <= gets[i - 1].end) twice = true; });
  return { bytes, twice };
}

async function openUrl(page: Page, url: string, name: string): Promise<void> {
  await command(page, 'File', 'Open URL');
  await page.getByLabel('DEM URL').fill(url);
  await page.getByRole('button', { name: 'Load URL' }).click();
  await expect(page.locator('#status[role=status]')).toContainText(`${name}: 1712 × 1425 cells`, { timeout: 150_000 });
  await waitReady(page);
  // The project on it is made and saved: nothing is fetched for it after this.
  await page.evaluate(() => window.berannProjects!.flush());
}

test('Open URL downloads a DEM of at most 64 MiB once: shown, hashed and stored from the same bytes', async ({ page }) => {
  test.setTimeout(300_000);
  const pageErrors: string[] = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await openApp(page);

  // An https address: the project refers to it, with the SHA-256 of its bytes.
  const https = 'https://dem.example.org/cogs/fuji_cog.tif';
  const remote = await serveFile(page, https, FUJI);
  await openUrl(page, https, 'fuji_cog.tif');
  expect(transferred(remote)).toEqual({ bytes: FUJI.length, twice: false });
  expect(remote.filter((s) => s.method === 'GET').length).toBeLessThanOrEqual(2);
  const meta = await page.evaluate(() => window.berannProjects!.session.meta!.dem);
  expect(meta).toEqual({ name: 'fuji_cog.tif', sha256: FUJI_SHA, source: https });

  // A plain-http address (the app's own server): stored in the browser like a local file, from the same download.
  const plain = new URL('/remote-once/fuji_plain.tif', page.url()).href;
  const local = await serveFile(page, plain, FUJI);
  await openUrl(page, plain, 'fuji_plain.tif');
  expect(transferred(local)).toEqual({ bytes: FUJI.length, twice: false });
  const plainMeta = await page.evaluate(() => window.berannProjects!.session.meta!.dem);
  expect(plainMeta).toEqual({ name: 'fuji_plain.tif', sha256: FUJI_SHA, source: 'file' });
  const stored = await page.evaluate(async (sha) => {
    const s = await window.berannProjects!.storage.getDem(sha);
    return s ? s.name : null;
  }, FUJI_SHA);
  expect(stored).not.toBeNull();
  expect(pageErrors).toEqual([]);
});
