/**
 * Autosave and the projects dialog, in a real persistent Chromium profile: an edit survives a reload and closing the
 * browser; the dialog lists the project and renames, duplicates and deletes (with undo) it; a browser that refuses
 * IndexedDB shows a warning and the work goes on in memory.
 */
import { test, expect, type Page } from '@playwright/test';
import { encode } from 'fast-png';
import { command, testData } from './app-helpers';
import { BASE_URL, centreHandles, expectSameState, flush, launchProfile, moveCamera, newProfileDir, openProjectsApp, shown } from './projects-helpers';

test('an edit survives a reload and a browser restart; the projects dialog manages it', async () => {
  const dir = newProfileDir();
  let ctx = await launchProfile(dir);
  let page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  await page.evaluate(async (hs) => {
    window.berann.store.dispatch({ type: 'setParams', params: { exponent: 2.5 } });
    window.berann.store.dispatch({ type: 'setExaggeration', value: 2 });
    await window.berann.setHandles(hs);
  }, await centreHandles(page, 800));
  await moveCamera(page);
  // A draped image (a PNG, half orange and half blue) is saved with the project.
  const png = new Uint8Array(64 * 32 * 3);
  for (let i = 0; i < 64 * 32; i++) png.set(i % 64 < 32 ? [240, 120, 20] : [20, 60, 230], i * 3);
  await page.locator('#drape-input').setInputFiles({ name: 'stripes.png', mimeType: 'image/png', buffer: Buffer.from(encode({ width: 64, height: 32, data: png, channels: 3 })) });
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().drape?.name)).toBe('stripes.png');
  await page.evaluate(() => window.berann.whenReady());
  const before = await shown(page);
  const drape = () => page.evaluate(() => { const d = window.berann.store.getState().drape; return d && { name: d.name, w: d.image.width, h: d.image.height, bytes: Array.from(d.encoded?.bytes ?? []) }; });
  const drapeBefore = await drape();
  // Autosave writes within a second without being asked.
  await page.waitForTimeout(1500);

  await page.reload();
  await openProjectsApp(page);
  expectSameState(await shown(page), before);
  expect(await drape()).toEqual(drapeBefore);

  await ctx.close();
  ctx = await launchProfile(dir);
  page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  expectSameState(await shown(page), before);
  expect(await drape()).toEqual(drapeBefore);

  // The dialog: one project with a thumbnail, its DEM and the storage used.
  await command(page, 'File', 'Projects');
  const dialog = page.getByRole('dialog', { name: 'Projects' });
  await expect(dialog.getByRole('listitem')).toHaveCount(1);
  await expect(dialog.getByRole('img')).toHaveAttribute('src', /^data:image\/jpeg/);
  await expect(dialog.getByRole('listitem')).toContainText('fuji.tif');
  await expect(dialog).toContainText(/Storage used: [\d.]+ (B|kB|MB)/);

  await dialog.getByRole('button', { name: 'Rename' }).click();
  await dialog.getByRole('textbox', { name: 'Project name' }).fill('Fuji lifted');
  await dialog.getByRole('button', { name: 'Save name' }).click();
  await expect(dialog.getByRole('listitem', { name: 'Fuji lifted' })).toHaveCount(1);
  await dialog.getByRole('button', { name: 'Duplicate' }).click();
  await expect(dialog.getByRole('listitem')).toHaveCount(2);
  await expect(dialog.getByRole('listitem', { name: 'Fuji lifted (copy)' })).toHaveCount(1);

  const copy = dialog.getByRole('listitem', { name: 'Fuji lifted (copy)' });
  await copy.getByRole('button', { name: 'Delete' }).click();
  // Asks first, inside the page.
  await expect(dialog.getByRole('listitem')).toHaveCount(2);
  await copy.getByRole('button', { name: 'Delete project' }).click();
  await expect(dialog.getByRole('listitem')).toHaveCount(1);
  await page.getByRole('button', { name: 'Undo delete' }).click();
  await expect(dialog.getByRole('listitem')).toHaveCount(2);

  // Opening the copy after changing the open project shows the copy's state again.
  await dialog.getByRole('button', { name: 'Close' }).click();
  await page.evaluate(() => window.berann.setHandles([]));
  await flush(page);
  await command(page, 'File', 'Projects');
  await dialog.getByRole('listitem', { name: 'Fuji lifted (copy)' }).getByRole('button', { name: 'Open' }).click();
  await expect(dialog).toBeHidden();
  await expect.poll(() => page.evaluate(() => window.berann.getHandles().length)).toBe(2);
  await page.evaluate(() => window.berann.whenReady());
  expect((await shown(page)).handles).toEqual(before.handles);
  await ctx.close();
});

test('a browser that refuses storage shows a warning and keeps the work in memory', async () => {
  const ctx = await launchProfile(newProfileDir());
  await ctx.addInitScript(() => {
    IDBFactory.prototype.open = function () { throw new DOMException('refused for the test', 'SecurityError'); };
  });
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  await expect(page.getByRole('alert').filter({ hasText: 'Your browser refused storage' })).toBeVisible();
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 500));
  await flush(page);
  expect((await shown(page)).handles).toHaveLength(2);
  await command(page, 'File', 'Projects');
  const dialog = page.getByRole('dialog', { name: 'Projects' });
  await expect(dialog.getByRole('listitem')).toHaveCount(1);
  await expect(dialog).toContainText('in memory only');
  await ctx.close();
});

test('a full storage quota gives a warning, and the work stays in memory', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  // A real quota, set through the DevTools protocol: 200 kB for this origin, far less than the 2.9 MB DEM below.
  const cdp = await ctx.newCDPSession(page);
  await cdp.send('Storage.overrideQuotaForOrigin', { origin: new URL(BASE_URL).origin, quotaSize: 200_000 });
  await openProjectsApp(page);
  await page.locator('#open-dem-input').setInputFiles(testData('N46W122.hgt'));
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().fullDem?.name), { timeout: 120_000 }).toBe('N46W122.hgt');
  await page.evaluate(() => window.berann.whenReady());
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 400));
  await flush(page);
  await expect(page.getByRole('alert').filter({ hasText: 'the storage space for this site is full' })).toBeVisible();
  // Nothing is lost: the DEM and the handles are still shown and the project is listed (in memory).
  expect((await shown(page)).handles).toHaveLength(2);
  await command(page, 'File', 'Projects');
  const dialog = page.getByRole('dialog', { name: 'Projects' });
  await expect(dialog.getByRole('listitem').filter({ hasText: 'N46W122' })).toHaveCount(1);
  await ctx.close();
});

test('an ESRI grid opened with its .prj reopens with its CRS after a reload', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  await page.locator('#open-dem-input').setInputFiles([testData('frontrange_srtmgl3.asc'), testData('frontrange_srtmgl3.prj')]);
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().fullDem?.name), { timeout: 120_000 }).toBe('frontrange_srtmgl3.asc');
  await page.evaluate(() => window.berann.whenReady());
  const georef = () => page.evaluate(() => { const g = window.berann.store.getState().fullDem!.georef; return { wkt: g.wkt, epsg: g.epsg, geographic: g.geographic, transform: [...g.transform] }; });
  const before = await georef();
  expect(before.wkt).toBeTruthy();
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 300));
  await flush(page);
  const handles = (await shown(page)).handles;
  await page.reload();
  await openProjectsApp(page);
  expect(await page.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('frontrange_srtmgl3.asc');
  expect(await georef()).toEqual(before);
  expect((await shown(page)).handles).toEqual(handles);
  await ctx.close();
});

test('opening another DEM starts a new project and leaves the previous one as it was, handles included', async ({ page }) => {
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 800));
  await moveCamera(page);
  await flush(page);
  const first = await page.evaluate(() => window.berannProjects!.session.meta!.id!);
  const stored = (id: string) => page.evaluate(async (id) => {
    const p = (await window.berannProjects!.storage.getProject(id))!.project;
    return { dem: p.dem.name, handles: p.handles.map((h) => h.id) };
  }, id);
  expect(await stored(first)).toEqual({ dem: 'fuji.tif', handles: ['h1', 'h2'] });

  // Through the "Open DEM" file input, as a cartographer does; the view, its camera and the undo history all react.
  await page.locator('#open-dem-input').setInputFiles(testData('eudem_subset_N2000000E4000000_epsg3035.tif'));
  await expect(page.locator('#status[role=status]')).toContainText('eudem_subset');
  await page.evaluate(() => window.berann.whenReady());
  await moveCamera(page);
  await flush(page);
  const second = await page.evaluate(() => window.berannProjects!.session.meta!.id!);
  expect(second).not.toBe(first);
  expect(await stored(second)).toEqual({ dem: 'eudem_subset_N2000000E4000000_epsg3035.tif', handles: [] });
  expect(await stored(first)).toEqual({ dem: 'fuji.tif', handles: ['h1', 'h2'] });
});

test('a project whose DEM cannot be read is refused, and the project on screen stays open and goes on saving', async ({ page }) => {
  const { hs, id } = await startWithTwoHandles(page);
  const error = await page.evaluate(async () => {
    const p = window.berannProjects!.session.buildProject();
    const missing = { ...p, dem: { name: 'missing.tif', sha256: 'a'.repeat(64), source: 'https://127.0.0.1:9/missing.tif' }, handles: [] };
    try { await window.berannProjects!.openProject(missing); return null; } catch (e) { return (e as Error).message; }
  });
  expect(error).toContain('missing.tif');
  await page.evaluate(() => window.berann.whenReady());
  expect(await page.evaluate(() => window.berannProjects!.session.meta?.id)).toBe(id);
  // An edit after the refusal is saved into the same project.
  await page.evaluate(async (hs) => window.berann.setHandles([...hs, { ...hs[1], id: 'h3' }]), hs);
  await flush(page);
  expect(await storedHandles(page, id)).toEqual(['h1', 'h2', 'h3']);
});

test('a project open in another tab is not saved over: the second tab works on a copy', async ({ page }) => {
  const { hs, id } = await startWithTwoHandles(page);

  // The second tab reopens the last project, as every start does, and finds it open here.
  const other = await page.context().newPage();
  await openProjectsApp(other);
  await expect(other.getByRole('alert')).toContainText('open in another tab');
  await flush(other);
  const copy = await other.evaluate(() => window.berannProjects!.session.meta!.id!);
  expect(copy).not.toBe(id);
  expect(await storedHandles(other, copy)).toEqual(['h1', 'h2']);
  expect(await other.evaluate(async (id) => (await window.berannProjects!.storage.getProject(id))!.project.name, copy)).toContain('(copy)');

  // Edits in either tab land in that tab's own project.
  await other.evaluate(async (hs) => window.berann.setHandles([hs[0]]), hs);
  await flush(other);
  await page.evaluate(async (hs) => window.berann.setHandles([...hs, { ...hs[1], id: 'h3' }]), hs);
  await flush(page);
  expect(await storedHandles(page, id)).toEqual(['h1', 'h2', 'h3']);
  expect(await storedHandles(page, copy)).toEqual(['h1']);

  // Once the first tab is closed its project can be opened here again, itself and not a copy.
  await page.close();
  await other.evaluate(async (id) => {
    const stored = (await window.berannProjects!.storage.getProject(id))!;
    await window.berannProjects!.session.open(stored.project, { id: stored.id });
  }, id);
  expect(await other.evaluate(() => window.berannProjects!.session.meta!.id)).toBe(id);
});

test('undoing the delete of the open project after opening another DEM restores it without taking the new one over', async ({ page }) => {
  const { id: first } = await startWithTwoHandles(page);

  await command(page, 'File', 'Projects');
  const dialog = page.getByRole('dialog', { name: 'Projects' });
  const row = dialog.getByRole('listitem').first();
  await row.getByRole('button', { name: 'Delete' }).click();
  await row.getByRole('button', { name: 'Delete project' }).click();
  await expect(dialog.getByRole('listitem')).toContainText('No saved projects yet');
  await dialog.getByRole('button', { name: 'Close' }).click();

  await page.locator('#open-dem-input').setInputFiles(testData('eudem_subset_N2000000E4000000_epsg3035.tif'));
  await expect(page.locator('#status[role=status]')).toContainText('eudem_subset');
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  const second = await page.evaluate(() => window.berannProjects!.session.meta!.id!);
  expect(second).not.toBe(first);

  await page.getByRole('button', { name: 'Undo delete' }).click();
  await expect.poll(() => storedHandles(page, first)).toEqual(['h1', 'h2']);
  expect(await page.evaluate(() => window.berannProjects!.session.meta!.id)).toBe(second);
  // Work on the new DEM still goes to its own project.
  await moveCamera(page);
  await flush(page);
  expect(await storedHandles(page, first)).toEqual(['h1', 'h2']);
  expect(await page.evaluate(async (id) => (await window.berannProjects!.storage.getProject(id))?.project.dem.name, second)).toBe('eudem_subset_N2000000E4000000_epsg3035.tif');
});

/** The app with two handles (centreHandles), saved: the handles and the project's storage id. */
async function startWithTwoHandles(page: Page): Promise<{ hs: Awaited<ReturnType<typeof centreHandles>>; id: string }> {
  await openProjectsApp(page);
  const hs = await centreHandles(page, 800);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), hs);
  await flush(page);
  return { hs, id: await page.evaluate(() => window.berannProjects!.session.meta!.id!) };
}

/** The handle ids of a stored project (undefined when it is not stored). */
function storedHandles(page: Page, id: string): Promise<string[] | undefined> {
  return page.evaluate(async (id) => (await window.berannProjects!.storage.getProject(id))?.project.handles.map((h) => h.id), id);
}
