/**
 * The "Prevent folds" checkbox (Parameters panel): it sets deformation.preventFolds in the project state, is saved
 * with the project (IndexedDB) and survives a reload, and Undo/Redo restore it like any other parameter.
 */
import { test, expect, type Page } from '@playwright/test';
import { flush, launchProfile, newProfileDir, openProjectsApp } from './projects-helpers';
import { menuCommand } from './app-helpers';

/** The setting as the store holds it, as the open project would be saved, and as it is stored in IndexedDB. */
const setting = (page: Page) => page.evaluate(async () => {
  const api = window.berannProjects!;
  const id = api.session.meta?.id;
  const stored = id ? await api.storage.getProject(id) : undefined;
  return {
    store: window.berann.store.getState().params.preventFolds === true,
    project: api.session.buildProject().deformation.preventFolds === true,
    stored: stored?.project.deformation.preventFolds === true,
  };
});

test('Prevent folds: the checkbox sets the project state, survives a reload and undoes', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  const box = page.getByRole('checkbox', { name: 'Prevent folds' });
  const undo = menuCommand(page, 'Edit', 'Undo');
  const redo = menuCommand(page, 'Edit', 'Redo');
  await expect(box).not.toBeChecked();
  await expect(box).toHaveAttribute('title', /does not fold \(where two handles swap places some folds can remain\); slower/);
  await flush(page);
  expect(await setting(page)).toEqual({ store: false, project: false, stored: false });

  await box.check();
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  expect(await setting(page)).toEqual({ store: true, project: true, stored: true });

  await undo.click();
  await expect(box).not.toBeChecked();
  expect((await setting(page)).store).toBe(false);
  await redo.click();
  await expect(box).toBeChecked();
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  expect(await setting(page)).toEqual({ store: true, project: true, stored: true });

  await page.reload();
  await openProjectsApp(page);
  await expect(box).toBeChecked();
  expect(await setting(page)).toEqual({ store: true, project: true, stored: true });

  // The undo history came back with the project: Undo turns it off again, and that is saved too.
  await expect(undo.button).toBeEnabled();
  await undo.click();
  await expect(box).not.toBeChecked();
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  expect(await setting(page)).toEqual({ store: false, project: false, stored: false });
  await ctx.close();
});

test('Prevent folds on the GPU: two handles dragged past each other fold far less, and the readout names the steps', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  // Two handles a fifth of the DEM apart, each dragged past the other's start, with two counterweights beside them.
  await page.evaluate(async () => {
    const d = window.berann.store.getState().fullDem!, t = d.georef.transform;
    const at = (fx: number, fy: number): [number, number, number] => [t[0] + t[1] * d.width * fx, t[3] + t[5] * d.height * fy, 1500];
    await window.berann.setHandles([
      { id: 'a', kind: 'point', from: at(0.4, 0.5), to: at(0.62, 0.45) },
      { id: 'b', kind: 'point', from: at(0.6, 0.5), to: at(0.38, 0.55) },
      { id: 'c', kind: 'point', from: at(0.5, 0.25), to: at(0.5, 0.25) },
      { id: 'd', kind: 'point', from: at(0.5, 0.75), to: at(0.5, 0.75) },
    ]);
    await window.berann.whenReady();
  });
  const folded = page.locator('#folded-area');
  const plain = await page.evaluate(() => window.berann.view.foldOver());
  expect(plain.area).toBeGreaterThan(0);
  expect(plain.steps).toBeNull();
  await expect(folded).not.toContainText('fold-free');

  await page.getByRole('checkbox', { name: 'Prevent folds' }).check();
  await page.evaluate(() => window.berann.whenReady());
  const free = await page.evaluate(() => window.berann.view.foldOver());
  expect(free.steps).toBeGreaterThan(1);
  expect(free.area).toBeLessThan(0.2 * plain.area);
  await expect(folded).toContainText(`${free.steps} fold-free steps`);
  // The glyphs were placed with the GPU's step count.
  expect(await page.evaluate(() => window.berann.store.getState().foldOver?.steps)).toBe(free.steps);
  await ctx.close();
});

test('Prevent folds while dragging: the steps are shown as the handles move, and the release untangles them behind a progress bar', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  await page.getByRole('checkbox', { name: 'Prevent folds' }).check();
  // Two handles 5.4 km apart swapped exactly, IDW t = 2, no counterweight (the CLI test's crossing project): the
  // steps leave a crease of slivers that only the fold repair removes (docs/deformation.md §7).
  const during = await page.evaluate(async () => {
    const b = window.berann, s = b.store.getState();
    const labels: string[] = [];
    (window as unknown as { progressLabels: string[] }).progressLabels = labels;
    b.store.subscribe((st) => { if (st.progress && labels.at(-1) !== st.progress.label) labels.push(st.progress.label); });
    b.store.dispatch({ type: 'setParams', params: { ...s.params, method: 'idw', exponent: 2 } } as never);
    b.store.dispatch({ type: 'dragging', value: true } as never);
    await b.setHandles([
      { id: 'a', kind: 'point', from: [138.70, 35.36, 2000], to: [138.76, 35.36, 2000] },
      { id: 'b', kind: 'point', from: [138.76, 35.36, 2000], to: [138.70, 35.36, 2000] },
    ]);
    await b.whenReady();
    return { folds: b.view.foldOver(), labels: [...labels] };
  });
  expect(during.folds.area, 'the steps fold while the handles move').toBeGreaterThan(0);
  expect(during.folds.repaired).not.toBe(true);
  expect(during.labels).toEqual([]);
  const after = await page.evaluate(async () => {
    const b = window.berann;
    b.store.dispatch({ type: 'dragging', value: false } as never);
    await b.whenReady();
    return { folds: b.view.foldOver(), labels: (window as unknown as { progressLabels: string[] }).progressLabels, progress: b.store.getState().progress };
  });
  expect(after.labels).toEqual(['Untangling folded cells']);
  expect(after.progress).toBeNull();
  expect(after.folds.area).toBe(0);
  expect(after.folds.repaired).toBe(true);
  await expect(page.locator('#folded-area')).toContainText('slivers untangled');
  await ctx.close();
});

test('Prevent folds on the GPU: a ring of handles turned by 90° folds nothing, and the readout says the slivers were untangled', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  // Six handles on a ring of 22 cells of the level shown, turned by 90°, six unmoved counterweights outside (the
  // rotation of tests/unit/fold-fixtures.ts), IDW t = 3: the steps alone leave slivers that flip on this mesh (70
  // cells, in the core), which the fold repair untangles.
  await page.evaluate(async () => {
    const b = window.berann, s = b.store.getState(), d = s.fullDem!, t = d.georef.transform, shown = s.dem!;
    const cell = (Math.abs(t[1]) * d.width) / shown.width;
    const cx = t[0] + (t[1] * d.width) / 2, cy = t[3] + (t[5] * d.height) / 2, r = 22 * cell, turn = Math.PI / 2;
    const at = (a: number, rr: number): [number, number, number] => [cx + rr * Math.cos(a), cy + rr * Math.sin(a), 1500];
    const handles = [];
    for (let i = 0; i < 6; i++) {
      const a = (i * Math.PI) / 3 + 0.2;
      handles.push({ id: `h${i}`, kind: 'point' as const, from: at(a, r), to: at(a + turn, r) });
      handles.push({ id: `c${i}`, kind: 'point' as const, from: at(a + 0.5, 2.2 * r), to: at(a + 0.5, 2.2 * r) });
    }
    b.store.dispatch({ type: 'setParams', params: { ...s.params, method: 'idw', exponent: 3 } } as never);
    await b.setHandles(handles);
    await b.whenReady();
  });
  const plain = await page.evaluate(() => window.berann.view.foldOver());
  expect(plain.area).toBeGreaterThan(0);
  await page.getByRole('checkbox', { name: 'Prevent folds' }).check();
  await page.evaluate(() => window.berann.whenReady());
  const free = await page.evaluate(() => window.berann.view.foldOver());
  expect(free.area).toBe(0);
  expect(free.repaired).toBe(true);
  await expect(page.locator('#folded-area')).toContainText(`${free.steps} fold-free steps, slivers untangled`);
  await ctx.close();
});
