/**
 * Alt-drag on a selected handle turns the selection about its centre, with the angle live in the readout beside the
 * pointer (counter-clockwise seen from above, as "Rotate selection…" counts it); release keeps the turn as one undo
 * step, Escape puts it back.
 */
import { test, expect, type Page } from '@playwright/test';
import { getHandles, handleOnScreen, project, toModel, useSharedAppPage, waitReady } from './app-helpers';
import { rotateTargets } from '../../src/core/handle-transform';
import type { Handle } from '../../src/core/handle';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

/** Six point handles on a ring around the DEM's centre, all selected. */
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

/** Presses Alt on h1's glyph and moves the pointer a third of a turn (on screen) about the ring's centre. */
async function startTurn(before: Handle[]): Promise<void> {
  const qs = await Promise.all(before.map((h) => toModel(page, h.to)));
  const centre = qs.reduce((a, q) => [a[0] + q[0] / qs.length, a[1] + q[1] / qs.length, a[2] + q[2] / qs.length], [0, 0, 0]);
  const [px, py] = await project(page, centre as [number, number, number]);
  const [gx, gy] = await handleOnScreen(page, 'h1');
  const r = Math.hypot(gx - px, gy - py), a0 = Math.atan2(gy - py, gx - px);
  await page.keyboard.down('Alt');
  await page.mouse.move(gx, gy);
  await page.mouse.down();
  for (let i = 1; i <= 8; i++) {
    const a = a0 - (i / 8) * (Math.PI / 3);
    await page.mouse.move(px + r * Math.cos(a), py + r * Math.sin(a));
  }
  await waitReady(page);
}

/** The angle the readout shows, in degrees. */
async function shownAngle(): Promise<number> {
  const readout = page.locator('.drag-readout');
  await expect(readout).toBeVisible();
  const text = (await readout.textContent())!;
  const m = /^h1 \(6 handles\): (−?)([\d.]+)° about the centre$/.exec(text);
  expect(m, `readout "${text}"`).not.toBeNull();
  return (m![1] ? -1 : 1) * Number(m![2]);
}

test('Alt-drag on a selected handle turns the selection about its centre, the readout showing the angle; one Undo takes it back', async () => {
  const before = await ring();
  await startTurn(before);
  const deg = await shownAngle();
  expect(Math.abs(deg)).toBeGreaterThan(15);
  // The targets are the ring turned by the angle shown (to its 0.1°), as the typed "Rotate selection…" turns it.
  const ms = await page.evaluate(() => window.berann.modelSpace()!);
  const now = await getHandles(page);
  const near = rotateTargets(before, new Set(before.map((h) => h.id)), deg, { kind: 'centre' }, ms);
  const radius = Math.hypot((before[0].to[0] - before[3].to[0]) * ms.scale[0], (before[0].to[1] - before[3].to[1]) * ms.scale[1]) / 2;
  for (const m of near) {
    const h = now.find((x) => x.id === m.id)!;
    const off = Math.hypot((h.to[0] - m.to[0]) * ms.scale[0], (h.to[1] - m.to[1]) * ms.scale[1]);
    expect(off).toBeLessThan(radius * (0.06 * Math.PI) / 180);
    expect(h.to[2]).toBe(m.to[2]);
  }
  expect(now.map((h) => h.from)).toEqual(before.map((h) => h.from));

  await page.mouse.up();
  await page.keyboard.up('Alt');
  await waitReady(page);
  await expect(page.locator('.drag-readout')).toBeHidden();
  expect(await page.evaluate(() => window.berann.store.getState().selection.length)).toBe(6);
  expect((await getHandles(page)).map((h) => h.to)).not.toEqual(before.map((h) => h.to));
  await page.keyboard.press('Control+z');
  await waitReady(page);
  expect((await getHandles(page)).map((h) => h.to)).toEqual(before.map((h) => h.to));
});

test('Escape during the turn puts the handles back', async () => {
  const before = await ring();
  await startTurn(before);
  expect(Math.abs(await shownAngle())).toBeGreaterThan(15);
  await page.keyboard.press('Escape');
  await page.mouse.up();
  await page.keyboard.up('Alt');
  await waitReady(page);
  await expect(page.locator('.drag-readout')).toBeHidden();
  expect((await getHandles(page)).map((h) => h.to)).toEqual(before.map((h) => h.to));
});

test('Help lists the Alt-drag turn beside box select', async () => {
  await page.locator('body').press('?');
  const dialog = page.getByRole('dialog', { name: 'Keyboard shortcuts' });
  await expect(dialog).toBeVisible();
  await expect(dialog).toContainText('on a selected handle: turn the selection about its centre');
  await page.keyboard.press('Escape');
  await expect(dialog).toBeHidden();
});
