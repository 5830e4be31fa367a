/**
 * A link whose DEM lives at an https address reopens that DEM, once the user chooses Load in the dialog that names
 * the host (links-consent.spec.ts tests the dialog), with the link's handles. A file this small (2 MB, under the
 * 64 MiB limit) is read whole in one request and checked against dem.sha256; a big one by range requests.
 * There is no https server here, so Playwright answers the requests for the address itself, as a COG host would:
 * CORS preflight, Range requests answered with 206 and Content-Range.
 */
import { test, expect, type BrowserContext } from '@playwright/test';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { REPO_ROOT, waitReady } from './app-helpers';
import { launchProfile, newProfileDir } from './projects-helpers';
import { encodeProjectLink } from '../../src/core/project/link';
import { parseProject } from '../../src/core/project';

const URL_OF_DEM = 'https://dem.example.org/cogs/fuji_srtm1_cog.tif';

async function serveCog(ctx: BrowserContext, bytes: Buffer): Promise<{ ranges: string[]; whole: number }> {
  const ranges: string[] = [];
  const served = { ranges, whole: 0 };
  const cors = { 'access-control-allow-origin': '*', 'access-control-allow-headers': '*', 'access-control-expose-headers': 'content-range, content-length, accept-ranges' };
  await ctx.route(URL_OF_DEM, async (route) => {
    const req = route.request();
    if (req.method() === 'OPTIONS') return route.fulfill({ status: 204, headers: { ...cors, 'access-control-allow-methods': 'GET, HEAD' } });
    const range = req.headers()['range'];
    const m = range && /bytes=(\d+)-(\d*)/.exec(range);
    if (req.method() === 'HEAD') return route.fulfill({ status: 200, body: '', headers: { ...cors, 'accept-ranges': 'bytes', 'content-length': String(bytes.length) } });
    if (!m) served.whole++;
    if (!m) return route.fulfill({ status: 200, body: bytes, headers: { ...cors, 'accept-ranges': 'bytes', 'content-type': 'image/tiff' } });
    const start = Number(m[1]), end = Math.min(m[2] ? Number(m[2]) : bytes.length - 1, bytes.length - 1);
    ranges.push(`${start}-${end}`);
    return route.fulfill({
      status: 206, body: bytes.subarray(start, end + 1),
      headers: { ...cors, 'accept-ranges': 'bytes', 'content-type': 'image/tiff', 'content-range': `bytes ${start}-${end}/${bytes.length}` },
    });
  });
  return served;
}

test('a link to an https DEM reopens it in a fresh profile after Load, checked by SHA-256, with the same handles', async () => {
  const bytes = readFileSync(path.join(REPO_ROOT, 'public/samples/fuji.tif'));
  const sha256 = createHash('sha256').update(bytes).digest('hex');
  const project = parseProject({
    format: 'berann-project', version: 1, name: 'Fuji from a COG host',
    dem: { name: 'fuji_srtm1_cog.tif', sha256, source: URL_OF_DEM },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'h1', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.7274, 35.3306, 4200] },
      { id: 'h2', kind: 'point', from: [138.62, 35.22, 121], to: [138.62, 35.22, 121] },
    ],
  });
  const ctx = await launchProfile(newProfileDir());
  const served = await serveCog(ctx, bytes);
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await page.goto(`/#p=${encodeProjectLink(project)}`);
  await page.getByRole('dialog').getByRole('button', { name: 'Load' }).click({ timeout: 150_000 });
  await expect(page.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 150_000 });
  await waitReady(page);
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().fullDem?.name), { timeout: 120_000 }).toBe('fuji_srtm1_cog.tif');
  await page.evaluate(() => window.berann.whenReady());
  const handles = await page.evaluate(() => window.berann.getHandles());
  expect(handles.map((h) => [h.id, h.to])).toEqual([['h1', [138.7274, 35.3306, 4200]], ['h2', [138.62, 35.22, 121]]]);
  // The terrain came from the https address, in one whole read, and matched the link's SHA-256.
  expect(served.whole).toBe(1);
  await expect(page.getByRole('alert').filter({ hasText: /refused|damaged|failed|differs/i })).toHaveCount(0);
  await ctx.close();
});
