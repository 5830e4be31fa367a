/**
 * The bending as part of the project: it survives a reload (autosave), travels in a copied link to a fresh profile,
 * and a bending edit is one undo step; another DEM starts unbent.
 */
import { test, expect, type Page } from '@playwright/test';
import { readFile } from 'node:fs/promises';
import { flush, launchProfile, newProfileDir, openProjectsApp } from './projects-helpers';
import { command, menuCommand } from './app-helpers';

const bending = (page: Page) => page.evaluate(() => window.berann.store.getState().bending);
/** How far the GPU bends the terrain: the largest |bent z − flat z| over the grid (0 when unbent). */
const bentBy = (page: Page) => page.evaluate(() => {
  const v = window.berann.view, p = v.readBentPositions()!, s = window.berann.store.getState();
  const d = v.readDisplacement()!, stride = d.data.length / (d.width * d.height);
  let m = 0;
  for (let i = 0; i < p.width * p.height; i++) {
    const z = s.dem!.elevations[i] + (d.data[i * stride + 2] || 0);
    if (p.data[i * 3 + 2] === p.data[i * 3 + 2] && z === z) m = Math.max(m, Math.abs(p.data[i * 3 + 2] - z));
  }
  return m;
});

test('the bending is saved with the project, reopens after a reload, travels in a link, and undoes as one step', async () => {
  const ctx = await launchProfile(newProfileDir());
  await ctx.grantPermissions(['clipboard-read', 'clipboard-write']);
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  const b0 = await bending(page);
  expect(await bentBy(page)).toBe(0);

  await page.getByRole('button', { name: 'Berann', exact: true }).click();
  await page.evaluate(() => window.berann.whenReady());
  const berann = await bending(page);
  expect(berann.curve.length).toBeGreaterThan(1);
  expect(await bentBy(page)).toBeGreaterThan(1000);

  // Undo takes the whole preset back; redo brings it again.
  const undo = menuCommand(page, 'Edit', 'Undo');
  const redo = menuCommand(page, 'Edit', 'Redo');
  await expect(undo.button).toBeEnabled();
  await undo.click();
  expect(await bending(page)).toEqual(b0);
  await page.evaluate(() => window.berann.whenReady());
  expect(await bentBy(page)).toBe(0);
  await redo.click();
  expect(await bending(page)).toEqual(berann);

  // Autosave and reload.
  await flush(page);
  await page.reload();
  await openProjectsApp(page);
  expect(await bending(page)).toEqual(berann);
  expect(await bentBy(page)).toBeGreaterThan(1000);

  // A link opens it in a fresh profile.
  await command(page, 'File', 'Copy link');
  const field = page.getByRole('textbox', { name: 'Share link' });
  await expect(field).toHaveValue(/#p=/);
  const link = await field.inputValue();
  const ctxB = await launchProfile(newProfileDir());
  const pageB = ctxB.pages()[0] ?? await ctxB.newPage();
  await openProjectsApp(pageB, link);
  expect(await bending(pageB)).toEqual(berann);
  expect(await bentBy(pageB)).toBeGreaterThan(1000);
  await ctxB.close();
  await ctx.close();
});

/** The lowest and highest glTF y (up) over the POSITION accessors of a downloaded GLB. */
async function glbHeights(page: Page): Promise<[number, number]> {
  const [download] = await Promise.all([page.waitForEvent('download'), command(page, 'Export', 'Download glTF')]);
  const bytes = await readFile((await download.path())!);
  const jsonLength = bytes.readUInt32LE(12);
  const gltf = JSON.parse(bytes.subarray(20, 20 + jsonLength).toString('utf8'));
  let lo = Infinity, hi = -Infinity;
  for (const m of gltf.meshes) for (const p of m.primitives) {
    const a = gltf.accessors[p.attributes.POSITION];
    lo = Math.min(lo, a.min[1]); hi = Math.max(hi, a.max[1]);
  }
  return [lo, hi];
}

test('"Download glTF" exports the bent terrain', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  const [flatLo, flatHi] = await glbHeights(page);
  await page.getByRole('button', { name: 'Berann', exact: true }).click();
  await page.evaluate(() => window.berann.whenReady());
  const [bentLo] = await glbHeights(page);
  // Berann bends the background down by about 0.175 of the extent's length (kilometres here).
  expect(flatLo - bentLo, `lowest point: flat ${flatLo.toFixed(0)}, bent ${bentLo.toFixed(0)} (relief ${(flatHi - flatLo).toFixed(0)})`).toBeGreaterThan(1000);
  await ctx.close();
});

test('another DEM starts unbent, and reopening the bent project brings its bending back', async ({ page }) => {
  await openProjectsApp(page);
  await page.getByRole('button', { name: 'Berann', exact: true }).click();
  await page.evaluate(() => window.berann.whenReady());
  expect(await bentBy(page)).toBeGreaterThan(1000);
  await flush(page);
  const bentId = await page.evaluate(() => window.berannProjects!.session.meta!.id);
  const berann = await bending(page);

  const bytes = [...await readFile(new URL('../../../shared/data/test/eudem_subset_N2000000E4000000_epsg3035.tif', import.meta.url))];
  await page.evaluate((b) => window.berann.loadDemBytes(new Uint8Array(b), 'eudem.tif'), bytes);
  await page.evaluate(() => window.berann.whenReady());
  await expect(page.locator('#status[role=status]')).toContainText('eudem.tif');
  expect((await bending(page)).curve).toEqual([]);
  expect(await bentBy(page)).toBe(0);

  // As the Projects dialog's "Open" does.
  await page.evaluate(async (id) => {
    const stored = (await window.berannProjects!.storage.getProject(id!))!;
    await window.berannProjects!.session.open(stored.project, { id: stored.id, history: stored.project.history ?? stored.history });
  }, bentId);
  await page.evaluate(() => window.berann.whenReady());
  expect(await bending(page)).toEqual(berann);
  expect(await bentBy(page)).toBeGreaterThan(1000);
});
