/**
 * A link's remote DEM is fetched only after the user, told which host and file, chooses Load (issue #10, item 7);
 * addresses with credentials are refused; a big remote DEM (Open URL or a link) is read by range requests only,
 * never downloaded whole to be hashed (item 6); a small one is read whole once and checked against dem.sha256; a
 * malformed % escape in an address is no "URI malformed" (item 14). Playwright plays the remote hosts.
 */
import { test, expect, type BrowserContext, type Page } from '@playwright/test';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { REPO_ROOT, command, waitReady } from './app-helpers';
import { launchProfile, newProfileDir } from './projects-helpers';
import { encodeProjectLink } from '../../src/core/project/link';
import { parseProject } from '../../src/core/project';

const FUJI = readFileSync(path.join(REPO_ROOT, 'public/samples/fuji.tif'));
const FUJI_SHA = createHash('sha256').update(FUJI).digest('hex');
/** The same COG followed by 70 MB of zeros: still a valid TIFF (blocks are found by offset), but over 64 MiB. */
const BIG = Buffer.concat([FUJI, Buffer.alloc(70 * 1024 * 1024)]);

interface Served { method: string; url: string; range?: string; bytes: number }

/** Every request the page makes to a host other than the app's own, whether or not it is answered. */
function watchRemote(ctx: BrowserContext): string[] {
  const seen: string[] = [];
  ctx.on('request', (r) => { if (!r.url().startsWith('http://127.0.0.1')) seen.push(`${r.method()} ${r.url()}`); });
  return seen;
}

/** A COG host at https://dem.example.org/: CORS, HEAD, Range (206); `files` maps paths to contents. */
async function serve(ctx: BrowserContext, files: Record<string, Buffer>): Promise<Served[]> {
  const log: Served[] = [];
  const cors = { 'access-control-allow-origin': '*', 'access-control-allow-headers': '*', 'access-control-expose-headers': 'content-range, content-length, accept-ranges, etag' };
  await ctx.route('https://dem.example.org/**', async (route) => {
    const req = route.request();
    const file = files[new URL(req.url()).pathname];
    if (req.method() === 'OPTIONS') return route.fulfill({ status: 204, headers: { ...cors, 'access-control-allow-methods': 'GET, HEAD' } });
    if (!file) return route.fulfill({ status: 404, headers: cors, body: 'not found' });
    const head = { ...cors, 'accept-ranges': 'bytes', 'content-type': 'image/tiff', etag: '"v1"' };
    if (req.method() === 'HEAD') {
      log.push({ method: 'HEAD', url: req.url(), bytes: 0 });
      return route.fulfill({ status: 200, headers: { ...head, 'content-length': String(file.length) }, body: '' });
    }
    const range = req.headers()['range'];
    const m = range && /bytes=(\d+)-(\d*)/.exec(range);
    if (!m) {
      log.push({ method: 'GET', url: req.url(), bytes: file.length });
      return route.fulfill({ status: 200, body: file, headers: head });
    }
    const start = Number(m[1]), end = Math.min(m[2] ? Number(m[2]) : file.length - 1, file.length - 1);
    log.push({ method: 'GET', url: req.url(), range, bytes: end - start + 1 });
    return route.fulfill({ status: 206, body: file.subarray(start, end + 1), headers: { ...head, 'content-range': `bytes ${start}-${end}/${file.length}` } });
  });
  return log;
}

const linkTo = (source: string, sha256 = FUJI_SHA) => `/#p=${encodeProjectLink(parseProject({
  format: 'berann-project', version: 1, name: 'Fuji from elsewhere',
  dem: { name: decodeURIComponent(new URL(source).pathname.split('/').pop()!), sha256, source },
  deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
  handles: [{ id: 'h1', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.7274, 35.3306, 4200] }],
}))}`;

/** A fresh page load of a link (a goto that changes only the fragment would not restart the app). */
const openLink = async (page: Page, link: string) => { await page.goto('about:blank'); await page.goto(link); };
const dialog = (page: Page) => page.getByRole('dialog', { name: 'Load the linked DEM from another site?' });
const started = (page: Page) => expect(page.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 150_000 });
const demName = (page: Page) => page.evaluate(() => window.berann.store.getState().fullDem?.name);

test('a link to an https DEM asks first: Cancel contacts nobody, Load fetches it and checks its SHA-256; intranet hosts are flagged, credentials refused', async () => {
  test.setTimeout(400_000);
  const ctx = await launchProfile(newProfileDir());
  const remote = watchRemote(ctx);
  const log = await serve(ctx, { '/cogs/fuji_srtm1_cog.tif': FUJI });
  const page = ctx.pages()[0] ?? await ctx.newPage();

  // Cancel: the dialog names host and file; nothing is requested, the sample stays, a banner says so.
  await openLink(page, linkTo('https://dem.example.org/cogs/fuji_srtm1_cog.tif'));
  await expect(dialog(page)).toBeVisible({ timeout: 150_000 });
  await expect(dialog(page).getByRole('heading')).toHaveText('Load the linked DEM from another site?');
  await expect(dialog(page).locator('strong')).toHaveText('dem.example.org');
  await expect(dialog(page)).toContainText('fuji_srtm1_cog.tif');
  await expect(dialog(page).getByRole('button', { name: 'Cancel' })).toBeFocused();
  await expect(dialog(page).locator('#remote-dem-intranet')).toHaveCount(0);
  await page.waitForTimeout(1000);
  expect(remote).toEqual([]);
  await dialog(page).getByRole('button', { name: 'Cancel' }).click();
  await started(page);
  await waitReady(page);
  await expect(page.locator('#projects-alert')).toContainText('fuji_srtm1_cog.tif was not loaded');
  expect(await demName(page)).toBe('fuji.tif');
  expect(remote).toEqual([]);

  // An intranet host gets a warning line, and still nothing is contacted before Load.
  await openLink(page, linkTo('https://192.168.1.20/dem.tif'));
  await expect(dialog(page)).toBeVisible({ timeout: 150_000 });
  await expect(dialog(page).locator('strong')).toHaveText('192.168.1.20');
  await expect(dialog(page).locator('#remote-dem-intranet')).toContainText('your own computer or local network');
  await dialog(page).getByRole('button', { name: 'Cancel' }).click();
  await started(page);
  expect(remote).toEqual([]);

  // Credentials in the address: refused outright, no dialog, no request.
  await openLink(page, linkTo('https://reader:secret@dem.example.org/cogs/fuji_srtm1_cog.tif'));
  await started(page);
  await expect(page.locator('#projects-alert')).toContainText('user name or password');
  await expect(page.locator('#projects-alert')).not.toContainText('secret');
  await expect(dialog(page)).toHaveCount(0);
  expect(remote).toEqual([]);

  // Load, with a link made on another version of the file: fetched, shown with the handles, and a note says so.
  await openLink(page, linkTo('https://dem.example.org/cogs/fuji_srtm1_cog.tif', 'b'.repeat(64)));
  await expect(dialog(page)).toBeVisible({ timeout: 150_000 });
  await dialog(page).getByRole('button', { name: 'Load' }).click();
  await started(page);
  await waitReady(page);
  expect(await demName(page)).toBe('fuji_srtm1_cog.tif');
  expect((await page.evaluate(() => window.berann.getHandles())).map((h) => h.id)).toEqual(['h1']);
  await expect(page.locator('#projects-alert')).toContainText('fuji_srtm1_cog.tif on dem.example.org differs from the DEM this link was made with');
  // A 2 MB file is read whole, once.
  expect(log.filter((r) => r.method === 'GET' && !r.range)).toHaveLength(1);
  await ctx.close();
});

test('a remote DEM over 64 MiB is read by ranges only, from a link or Open URL; a malformed % escape is named as written', async () => {
  test.setTimeout(400_000);
  const ctx = await launchProfile(newProfileDir());
  const log = await serve(ctx, { '/big/fuji_padded.tif': BIG, '/odd/%E0%A4%A.tif': FUJI });
  const page = ctx.pages()[0] ?? await ctx.newPage();
  const sent = () => log.reduce((s, r) => s + r.bytes, 0);

  // Open URL on a 72 MB COG: the preview needs a few blocks; nothing downloads the rest to hash it.
  await page.goto('/');
  await started(page);
  await waitReady(page);
  await command(page, 'File', 'Open URL');
  await page.locator('#url-input').fill('https://dem.example.org/big/fuji_padded.tif');
  await page.locator('#url-input').press('Enter');
  await expect.poll(() => demName(page), { timeout: 150_000 }).toBe('fuji_padded.tif');
  await waitReady(page);
  await page.evaluate(() => window.berannProjects!.flush());
  const meta = await page.evaluate(() => window.berannProjects!.session.meta!.dem);
  expect(meta.source).toBe('https://dem.example.org/big/fuji_padded.tif');
  expect(meta.sha256).toMatch(/^[0-9a-f]{64}$/);
  expect(log.filter((r) => r.method === 'GET' && !r.range)).toEqual([]);
  expect(sent()).toBeLessThan(FUJI.length + 1024 * 1024);

  // Its link: Load reads by ranges, and the identity (address, size, ETag) matches, so no note.
  await command(page, 'File', 'Copy link');
  const link = await page.getByRole('textbox', { name: 'Share link' }).inputValue();
  const before = sent();
  await openLink(page, link);
  await expect(dialog(page)).toBeVisible({ timeout: 150_000 });
  await dialog(page).getByRole('button', { name: 'Load' }).click();
  await started(page);
  await waitReady(page);
  expect(await demName(page)).toBe('fuji_padded.tif');
  expect(log.filter((r) => r.method === 'GET' && !r.range)).toEqual([]);
  expect(sent() - before).toBeLessThan(FUJI.length + 1024 * 1024);
  await expect(page.locator('#projects-alert')).not.toContainText('could not be checked');

  // Open URL on an address with a malformed escape: the file opens under the name as written.
  await command(page, 'File', 'Open URL');
  await page.locator('#url-input').fill('https://dem.example.org/odd/%E0%A4%A.tif');
  await page.locator('#url-input').press('Enter');
  await expect.poll(() => demName(page), { timeout: 150_000 }).toBe('%E0%A4%A.tif');
  await expect(page.getByRole('alert').filter({ hasText: /URI malformed/ })).toHaveCount(0);
  await ctx.close();
});

test('a project file with an https DEM asks first too: Cancel contacts nobody and keeps the project shown', async () => {
  test.setTimeout(300_000);
  const ctx = await launchProfile(newProfileDir());
  const remote = watchRemote(ctx);
  await serve(ctx, { '/cogs/fuji_srtm1_cog.tif': FUJI });
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await page.goto('/');
  await started(page);
  await waitReady(page);
  const project = JSON.stringify(parseProject({
    format: 'berann-project', version: 1, name: 'Sent by mail',
    dem: { name: 'fuji_srtm1_cog.tif', sha256: FUJI_SHA, source: 'https://dem.example.org/cogs/fuji_srtm1_cog.tif' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }, handles: [],
  }));
  await page.getByLabel('Project file').setInputFiles({ name: 'sent.json', mimeType: 'application/json', buffer: Buffer.from(project) });
  await expect(dialog(page)).toBeVisible();
  await expect(dialog(page).locator('strong')).toHaveText('dem.example.org');
  await page.waitForTimeout(500);
  expect(remote).toEqual([]);
  await dialog(page).getByRole('button', { name: 'Cancel' }).click();
  await expect(page.locator('#projects-alert')).toContainText('sent.json was not opened');
  expect(remote).toEqual([]);
  expect(await demName(page)).toBe('fuji.tif');
  await ctx.close();
});
