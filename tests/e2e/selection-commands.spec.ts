/**
 * Rotate selection… and Move selection…: typed transforms of the selected handles (the paper's Teton rotation as a
 * typed 55°), one undo step each; invalid numbers are marked and apply nothing.
 */
import { test, expect, type Page } from '@playwright/test';
import { getHandles, menuCommand, useSharedAppPage, waitReady } from './app-helpers';
import { rotateTargets, moveTargets } from '../../src/core/handle-transform';
import type { Handle } from '../../src/core/handle';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

async function ring(): Promise<Handle[]> {
  await page.evaluate(() => {
    const b = window.berann, dem = b.store.getState().dem!, t = dem.georef.transform;
    const hs = [0, 1, 2, 3, 4, 5].map((i) => {
      const a = (2 * Math.PI * i) / 6, c = dem.width * (0.5 + 0.15 * Math.cos(a)), r = dem.height * (0.5 + 0.15 * Math.sin(a));
      const z = dem.elevations[Math.round(r) * dem.width + Math.round(c)];
      const X = t[0] + c * t[1] + r * t[2], Y = t[3] + c * t[4] + r * t[5];
      return { id: `h${i + 1}`, kind: 'point' as const, from: [X, Y, z] as [number, number, number], to: [X, Y, z] as [number, number, number] };
    });
    b.store.dispatch({ type: 'setHandles', handles: hs });
    b.store.dispatch({ type: 'select', ids: hs.map((h) => h.id) });
  });
  await waitReady(page);
  return getHandles(page);
}

const ms = () => page.evaluate(() => window.berann.modelSpace()!);

test('Rotate selection… turns the targets by a typed 55° about the centre; Undo takes it back', async () => {
  const before = await ring();
  const rotate = menuCommand(page, 'Edit', 'Rotate selection…');
  await expect(rotate.button).toBeEnabled();
  await rotate.click();
  const dialog = page.getByRole('dialog', { name: 'Rotate selection' });
  await expect(dialog).toBeVisible();
  await dialog.getByLabel('Angle (°):').fill('55');
  await expect(dialog.getByLabel('Pivot:')).toHaveValue('centre');
  await dialog.getByRole('button', { name: 'Rotate' }).click();
  await expect(dialog).toHaveCount(0);
  await waitReady(page);
  const after = await getHandles(page);
  const want = rotateTargets(before, new Set(before.map((h) => h.id)), 55, { kind: 'centre' }, await ms());
  for (const m of want) {
    const h = after.find((x) => x.id === m.id)!;
    for (let k = 0; k < 3; k++) expect(Math.abs(h.to[k] - m.to[k])).toBeLessThan(1e-9);
  }
  expect(after.map((h) => h.from)).toEqual(before.map((h) => h.from));
  await expect(page.locator('#status')).toContainText('Rotated 6 handles by 55° about the centre of the selection');
  await page.keyboard.press('Control+z');
  await waitReady(page);
  expect((await getHandles(page)).map((h) => h.to)).toEqual(before.map((h) => h.to));
});

test('Move selection… (G) shifts by typed metres; an invalid number is marked and applies nothing; Escape cancels', async () => {
  const before = await getHandles(page);
  await page.locator('body').press('g');
  const dialog = page.getByRole('dialog', { name: 'Move selection' });
  await expect(dialog).toBeVisible();
  await dialog.getByLabel('East (m):').fill('1e9');
  await dialog.getByRole('button', { name: 'Move' }).click();
  await expect(dialog.getByLabel('East (m):')).toHaveAttribute('aria-invalid', 'true');
  await expect(dialog.getByRole('alert')).toContainText('East (m) must be a number');
  expect(await getHandles(page)).toEqual(before);
  await dialog.getByLabel('East (m):').fill('500');
  await dialog.getByLabel('Up (m):').fill('-20');
  await dialog.getByLabel('Up (m):').press('Enter');
  await expect(dialog).toHaveCount(0);
  await waitReady(page);
  const want = moveTargets(before, new Set(before.map((h) => h.id)), [500, 0, -20], await ms());
  const after = await getHandles(page);
  for (const m of want) expect(after.find((h) => h.id === m.id)!.to).toEqual(m.to);

  await page.locator('body').press('g');
  await expect(dialog).toBeVisible();
  await page.keyboard.press('Escape');
  await expect(dialog).toHaveCount(0);
  expect(await getHandles(page)).toEqual(after);
  expect(await page.evaluate(() => window.berann.store.getState().selection.length)).toBe(6); // Esc closed only the dialog
});
