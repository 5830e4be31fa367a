/**
 * "Copy link": the link opens the same terrain, handles and camera in a fresh profile; a link to a local-file DEM
 * asks for the file and checks it; damaged, oversized and foreign links are refused with a message and leave the
 * saved projects as they were.
 */
import { test, expect, type Page } from '@playwright/test';
import { command, testData } from './app-helpers';
import { centreHandles, expectSameState, flush, launchProfile, moveCamera, newProfileDir, openProjectsApp, shown } from './projects-helpers';

const savedProjects = (page: Page) => page.evaluate(async () => {
  const s = window.berannProjects!.storage;
  const list = await s.listProjects();
  return Promise.all(list.map(async (p) => ({ id: p.id, updated: p.updated, project: (await s.getProject(p.id))!.project })));
});

test('a copied link reproduces the project in a fresh profile; bad links are refused and change nothing', async () => {
  const ctxA = await launchProfile(newProfileDir());
  await ctxA.grantPermissions(['clipboard-read', 'clipboard-write']);
  const page = ctxA.pages()[0] ?? await ctxA.newPage();
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 700));
  await moveCamera(page);
  const before = await shown(page);

  await command(page, 'File', 'Copy link');
  const field = page.getByRole('textbox', { name: 'Share link' });
  await expect(field).toHaveValue(/#p=b1\./);
  const link = await field.inputValue();
  expect(await page.evaluate(() => navigator.clipboard.readText())).toBe(link);

  const ctxB = await launchProfile(newProfileDir());
  const pageB = ctxB.pages()[0] ?? await ctxB.newPage();
  await openProjectsApp(pageB, link);
  expectSameState(await shown(pageB), before);
  // Saved as a project of its own, and the fragment is gone so a reload does not import it again.
  expect(new URL(pageB.url()).hash).toBe('');
  await flush(pageB);
  expect(await savedProjects(pageB)).toHaveLength(1);
  await ctxB.close();

  // Refused links: a message, and the saved project reopens unchanged.
  await flush(page);
  const saved = await savedProjects(page);
  expect(saved).toHaveLength(1);
  const payload = link.slice(link.indexOf('#p=') + 3);
  const mid = Math.floor(payload.length / 2);
  const tampered = payload.slice(0, mid) + (payload[mid] === 'A' ? 'B' : 'A') + payload.slice(mid + 1);
  const cases: Array<[string, RegExp]> = [
    [`#p=${tampered}`, /damaged/i],
    [`#p=b1.${'A'.repeat(120_000)}`, /too large/i],
    ['#p=x9.garbage!!', /not a Berann project link|damaged/i],
  ];
  for (const [hash, message] of cases) {
    await page.goto('about:blank');
    await openProjectsApp(page, `/${hash}`);
    await expect(page.getByRole('alert').filter({ hasText: message })).toBeVisible();
    await expect(page.getByRole('alert').filter({ hasText: message })).toContainText('Your saved projects are unchanged');
    expect((await shown(page)).handles).toEqual(before.handles);
    await flush(page);
    const after = await savedProjects(page);
    expect(after.map((p) => [p.id, p.project.handles])).toEqual(saved.map((p) => [p.id, p.project.handles]));
  }
  await ctxA.close();
});

test('a link to a local-file DEM asks for the file and checks it', async () => {
  const ctxA = await launchProfile(newProfileDir());
  const page = ctxA.pages()[0] ?? await ctxA.newPage();
  await openProjectsApp(page);
  await page.locator('#open-dem-input').setInputFiles(testData('eudem_subset_N2000000E4000000_epsg3035.tif'));
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('eudem_subset_N2000000E4000000_epsg3035.tif');
  await page.evaluate(() => window.berann.whenReady());
  await page.evaluate(async () => {
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const X = t[0] + t[1] * d.width * 0.5, Y = t[3] + t[5] * d.height * 0.5;
    await window.berann.setHandles([{ id: 'h1', kind: 'vertical', from: [X, Y, 500], to: [X, Y, 650] }]);
  });
  await expect.poll(() => page.evaluate(() => window.berannProjects!.session.meta?.dem.source)).toBe('file');
  await command(page, 'File', 'Copy link');
  const link = await page.getByRole('textbox', { name: 'Share link' }).inputValue();
  const before = await shown(page);
  await ctxA.close();

  const ctxB = await launchProfile(newProfileDir());
  const pageB = ctxB.pages()[0] ?? await ctxB.newPage();
  await pageB.goto(link);
  const ask = pageB.getByRole('dialog', { name: 'Choose the linked DEM' });
  await expect(ask).toBeVisible({ timeout: 120_000 });
  await expect(ask.getByRole('button', { name: 'Choose eudem_subset_N2000000E4000000_epsg3035.tif' })).toBeVisible();
  await ask.getByLabel('Linked DEM file').setInputFiles(testData('etopo1_ice_1deg.tif'));
  await expect(ask.getByRole('alert')).toContainText('is not the linked DEM');
  await ask.getByLabel('Linked DEM file').setInputFiles(testData('eudem_subset_N2000000E4000000_epsg3035.tif'));
  await expect(pageB.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 120_000 });
  await pageB.evaluate(() => window.berann.whenReady());
  const after = await shown(pageB);
  expect(after.handles).toEqual(before.handles);
  expect(await pageB.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('eudem_subset_N2000000E4000000_epsg3035.tif');
  await ctxB.close();
});
