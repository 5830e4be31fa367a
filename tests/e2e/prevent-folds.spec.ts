/**
 * The "Prevent folds" checkbox (Parameters panel): it sets deformation.preventFolds in the project state, is saved
 * with the project (IndexedDB) and survives a reload, and Undo/Redo restore it like any other parameter.
 */
import { test, expect, type Page } from '@playwright/test';
import { flush, launchProfile, newProfileDir, openProjectsApp } from './projects-helpers';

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
  const undo = page.getByRole('button', { name: 'Undo', exact: true });
  const redo = page.getByRole('button', { name: 'Redo', exact: true });
  await expect(box).not.toBeChecked();
  await expect(box).toHaveAttribute('title', /folds far less .*can miss its target\); slower/);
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
  await expect(undo).toBeEnabled();
  await undo.click();
  await expect(box).not.toBeChecked();
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  expect(await setting(page)).toEqual({ store: false, project: false, stored: false });
  await ctx.close();
});
