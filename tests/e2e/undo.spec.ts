/**
 * Undo/redo: handles added and dragged with the mouse, a parameter change and a delete are one step each; Ctrl+Z,
 * Ctrl+Shift+Z, Ctrl+Y and the "Undo"/"Redo" buttons walk the steps; the history survives a reload.
 */
import { test, expect, type Page } from '@playwright/test';
import { drag, handleOnScreen, menuCommand, viewportCentre } from './app-helpers';
import { flush, launchProfile, newProfileDir, openProjectsApp } from './projects-helpers';

const state = (page: Page) => page.evaluate(() => ({
  handles: window.berann.getHandles().map((h) => ({ id: h.id, to: h.to })),
  exponent: window.berann.store.getState().params.exponent,
}));

test('undo and redo walk every edit, a drag is one step, and the history survives a reload', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  const undo = menuCommand(page, 'Edit', 'Undo');
  const redo = menuCommand(page, 'Edit', 'Redo');
  await expect(undo.button).toBeDisabled();
  await expect(redo.button).toBeDisabled();
  const s0 = await state(page);
  const defaultExponent = s0.exponent;

  await page.getByRole('button', { name: 'Add vertical handle' }).click();
  const [cx, cy] = await viewportCentre(page);
  await page.mouse.click(cx, cy);
  await expect.poll(async () => (await state(page)).handles.length).toBe(1);
  await page.getByRole('button', { name: 'Navigate' }).click();
  await page.evaluate(() => window.berann.whenReady());
  const s1 = await state(page);
  await expect(undo.button).toBeEnabled();

  // A drag of several pointer moves.
  const at = await handleOnScreen(page, s1.handles[0].id);
  await drag(page, at, [at[0], at[1] - 90], { steps: 10 });
  await page.evaluate(() => window.berann.whenReady());
  const s2 = await state(page);
  expect(s2.handles[0].to[2]).toBeGreaterThan(s1.handles[0].to[2] + 1);

  await page.evaluate(() => window.berann.store.dispatch({ type: 'setParams', params: { exponent: 3.5 } }));
  const s3 = await state(page);
  expect(s3.exponent).toBe(3.5);

  await page.locator('body').press('Control+z');
  expect(await state(page)).toEqual(s2);
  await page.locator('body').press('Control+z');
  expect(await state(page)).toEqual(s1); // the whole drag at once
  await page.locator('body').press('Control+z');
  expect(await state(page)).toEqual(s0);
  await expect(undo.button).toBeDisabled();
  await expect(redo.button).toBeEnabled();

  await page.locator('body').press('Control+Shift+z');
  expect(await state(page)).toEqual(s1);
  await page.locator('body').press('Control+y');
  expect(await state(page)).toEqual(s2);
  await redo.click();
  expect(await state(page)).toEqual(s3);
  await expect(redo.button).toBeDisabled();

  // Delete is a step too.
  await page.evaluate((id) => window.berann.store.dispatch({ type: 'deleteHandles', ids: [id] }), s1.handles[0].id);
  expect((await state(page)).handles).toHaveLength(0);
  await undo.click();
  expect(await state(page)).toEqual(s3);
  // Undo the parameter change, so there is something to redo after the reload.
  await undo.click();
  expect(await state(page)).toEqual(s2);
  await flush(page);

  await page.reload();
  await openProjectsApp(page);
  expect(await state(page)).toEqual(s2);
  await expect(undo.button).toBeEnabled();
  await expect(redo.button).toBeEnabled();
  await redo.click();
  expect((await state(page)).exponent).toBe(3.5);
  await undo.click();
  await undo.click();
  expect(await state(page)).toEqual(s1);
  await undo.click();
  expect(await state(page)).toEqual({ ...s0, exponent: defaultExponent });
  await expect(undo.button).toBeDisabled();

  // A group move: two selected handles dragged together are one step.
  await page.evaluate(async () => {
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const at = (f: number): [number, number, number] => [t[0] + t[1] * d.width * f, t[3] + t[5] * d.height * 0.5, 1500];
    await window.berann.setHandles([
      { id: 'g1', kind: 'vertical', from: at(0.4), to: at(0.4) },
      { id: 'g2', kind: 'vertical', from: at(0.6), to: at(0.6) },
    ]);
    window.berann.store.dispatch({ type: 'select', ids: ['g1', 'g2'] });
  });
  const g0 = await state(page);
  const g = await handleOnScreen(page, 'g1');
  await drag(page, g, [g[0], g[1] - 60], { steps: 6 });
  await page.evaluate(() => window.berann.whenReady());
  const g1 = await state(page);
  expect(g1.handles[0].to[2]).toBeGreaterThan(g0.handles[0].to[2] + 1);
  expect(g1.handles[1].to[2]).toBeGreaterThan(g0.handles[1].to[2] + 1);
  await undo.click();
  expect(await state(page)).toEqual(g0);
  await ctx.close();
});
