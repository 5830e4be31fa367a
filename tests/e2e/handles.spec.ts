/**
 * Handles through the pointer: adding, dragging (horizontally and, with Shift, vertically), group dragging, box
 * select and deleting; each must change the picture and leave the expected handle data.
 */
import { test, expect, type Page } from '@playwright/test';
import { command, diffFraction, drag, getHandles, handleOnScreen, toModel, shot, useSharedAppPage, viewport, viewportCentre, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

/** Displacement (dx, dy, dz) the view shows at the grid vertex nearest to a fractional grid position. */
async function displacementAt(grid: [number, number]): Promise<[number, number, number]> {
  return page.evaluate((g) => {
    const d = window.berann.view.readDisplacement()!;
    const c = Math.round(g[0]), r = Math.round(g[1]);
    const stride = d.data.length / (d.width * d.height); // 3 or 4 floats per vertex
    const i = (r * d.width + c) * stride;
    return [d.data[i], d.data[i + 1], d.data[i + 2]] as [number, number, number];
  }, grid);
}

async function pickAt(x: number, y: number) {
  const hit = await page.evaluate(([x, y]) => window.berann.view.pick(x, y), [x, y]);
  expect(hit, `the terrain is under (${x}, ${y})`).not.toBeNull();
  return hit!;
}

async function click(x: number, y: number) {
  await page.mouse.click(x, y);
  await waitReady(page);
}

test('adding a point handle places it on the terrain under the pointer', async () => {
  const [cx, cy] = await viewportCentre(page);
  const before = await shot(viewport(page));
  const hit = await pickAt(cx, cy);
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await expect(page.getByRole('button', { name: 'Add point handle' })).toHaveAttribute('aria-pressed', 'true');
  await click(cx, cy);
  const hs = await getHandles(page);
  expect(hs).toHaveLength(1);
  expect(hs[0].kind).toBe('point');
  const to = await toModel(page, hs[0].to);
  for (let k = 0; k < 3; k++) expect(Math.abs(to[k] - hit.point[k])).toBeLessThan(1);
  // Undeformed terrain: the handle's origin is where it points.
  const from = await toModel(page, hs[0].from);
  for (let k = 0; k < 3; k++) expect(Math.abs(from[k] - to[k])).toBeLessThan(1);
  // The handle's glyph (a few hundred pixels) appears.
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.0002);
  await expect(page.getByLabel('h1 to x')).toBeVisible();
});

test('dragging a handle moves its target in the horizontal plane through it', async () => {
  const before = await shot(viewport(page));
  const start = await handleOnScreen(page, 'h1');
  const end: [number, number] = [start[0] + 90, start[1] - 40];
  const h0 = (await getHandles(page))[0];
  const q0 = await toModel(page, h0.to);
  // Where the pointer ray meets the plane at the handle's height, at the start and end of the drag.
  const [a, b] = await page.evaluate(([s, e, z]) => [
    window.berann.view.rayToHorizontalPlane(s[0], s[1], z),
    window.berann.view.rayToHorizontalPlane(e[0], e[1], z),
  ], [start, end, q0[2]] as const);
  await drag(page, start, end);
  await waitReady(page);
  const h1 = (await getHandles(page))[0];
  expect(h1.from).toEqual(h0.from);
  const q1 = await toModel(page, h1.to);
  const expected = [b![0] - a![0], b![1] - a![1]];
  const moved = [q1[0] - q0[0], q1[1] - q0[1]];
  const len = Math.hypot(expected[0], expected[1]);
  expect(len).toBeGreaterThan(100);
  expect(Math.hypot(moved[0] - expected[0], moved[1] - expected[1])).toBeLessThan(0.05 * len);
  expect(Math.abs(q1[2] - q0[2])).toBeLessThan(1e-3);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.01);
  await expect(page.getByLabel('h1 to x')).toHaveValue(String(h1.to[0].toFixed(6)));
});

test('a handle added on deformed terrain sits at the picked point and does not make the terrain jump', async () => {
  const h1 = (await getHandles(page))[0];
  const [hx, hy] = await handleOnScreen(page, 'h1');
  // Near the dragged handle, where the terrain is displaced.
  const x = hx - 60, y = hy + 30;
  const hit = await pickAt(x, y);
  const dBefore = await displacementAt(hit.grid);
  expect(Math.hypot(dBefore[0], dBefore[1])).toBeGreaterThan(10);
  await click(x, y);
  const hs = await getHandles(page);
  expect(hs).toHaveLength(2);
  expect(hs[0]).toEqual(h1);
  const to = await toModel(page, hs[1].to);
  for (let k = 0; k < 3; k++) expect(Math.abs(to[k] - hit.point[k])).toBeLessThan(1);
  const from = await toModel(page, hs[1].from);
  for (let k = 0; k < 3; k++) expect(Math.abs(from[k] - hit.preimage[k])).toBeLessThan(1);
  const dAfter = await displacementAt(hit.grid);
  const mag = Math.hypot(...dBefore);
  expect(Math.hypot(dAfter[0] - dBefore[0], dAfter[1] - dBefore[1], dAfter[2] - dBefore[2])).toBeLessThan(0.1 * mag + 2);
});

test('Shift-drag moves a handle vertically', async () => {
  await page.getByRole('button', { name: 'Navigate' }).click();
  const before = await shot(viewport(page));
  const h0 = (await getHandles(page)).find((h) => h.id === 'h2')!;
  const start = await handleOnScreen(page, 'h2');
  await drag(page, start, [start[0], start[1] - 60], { shift: true });
  await waitReady(page);
  const h1 = (await getHandles(page)).find((h) => h.id === 'h2')!;
  expect(h1.to[2] - h0.to[2]).toBeGreaterThan(50);
  expect(Math.abs(h1.to[0] - h0.to[0])).toBeLessThan(1e-9);
  expect(Math.abs(h1.to[1] - h0.to[1])).toBeLessThan(1e-9);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.002);
});

test('box select picks several handles and dragging one moves the group', async () => {
  const [cx, cy] = await viewportCentre(page);
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await click(cx + 150, cy + 120);
  expect(await getHandles(page)).toHaveLength(3);
  await page.getByRole('button', { name: 'Navigate' }).click();
  const p1 = await handleOnScreen(page, 'h1');
  const p2 = await handleOnScreen(page, 'h2');
  const p3 = await handleOnScreen(page, 'h3');
  // An Alt-drag box around h1 and h2 only.
  const x0 = Math.min(p1[0], p2[0]) - 12, x1 = Math.max(p1[0], p2[0]) + 12;
  const y0 = Math.min(p1[1], p2[1]) - 12, y1 = Math.max(p1[1], p2[1]) + 12;
  expect(p3[0] < x0 || p3[0] > x1 || p3[1] < y0 || p3[1] > y1).toBe(true);
  await drag(page, [x0, y0], [x1, y1], { alt: true });
  expect((await page.evaluate(() => window.berann.store.getState().selection)).slice().sort()).toEqual(['h1', 'h2']);

  const before = await shot(viewport(page));
  const hs0 = await getHandles(page);
  await drag(page, p1, [p1[0] - 70, p1[1] + 50]);
  await waitReady(page);
  const hs1 = await getHandles(page);
  const delta = async (i: number) => {
    const a = await toModel(page, hs0[i].to), b = await toModel(page, hs1[i].to);
    return [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  };
  const d1 = await delta(0), d2 = await delta(1), d3 = await delta(2);
  expect(Math.hypot(d1[0], d1[1])).toBeGreaterThan(100);
  for (let k = 0; k < 3; k++) expect(Math.abs(d2[k] - d1[k])).toBeLessThan(1e-3 + 1e-6 * Math.abs(d1[k]));
  expect(d3).toEqual([0, 0, 0]);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.01);
});

test('Shift-click adds to the selection; Delete removes the selected handles', async () => {
  await page.keyboard.press('Escape');
  expect(await page.evaluate(() => window.berann.store.getState().selection)).toEqual([]);
  const p1 = await handleOnScreen(page, 'h1');
  const p3 = await handleOnScreen(page, 'h3');
  await page.mouse.click(p1[0], p1[1]);
  await page.keyboard.down('Shift');
  await page.mouse.click(p3[0], p3[1]);
  await page.keyboard.up('Shift');
  expect((await page.evaluate(() => window.berann.store.getState().selection)).slice().sort()).toEqual(['h1', 'h3']);
  const before = await shot(viewport(page));
  await page.keyboard.press('Delete');
  await waitReady(page);
  expect((await getHandles(page)).map((h) => h.id)).toEqual(['h2']);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.01);
  await expect(page.getByLabel('h1 to x')).toHaveCount(0);
});

test('"Delete handle" and "Reset handle" act on the selection; the panel edits a handle', async () => {
  const h2 = (await getHandles(page))[0];
  await page.getByRole('button', { name: 'Select h2' }).click();
  const before = await shot(viewport(page));
  await command(page, 'Edit', 'Reset handle');
  await waitReady(page);
  const reset = (await getHandles(page))[0];
  expect(reset.to).toEqual(reset.from);
  expect(reset.to).not.toEqual(h2.to);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.002);

  const z = reset.from[2] + 800;
  await page.getByLabel('h2 to z').fill(String(z));
  await page.getByLabel('h2 to z').press('Enter');
  await waitReady(page);
  expect((await getHandles(page))[0].to[2]).toBeCloseTo(z, 3);

  await command(page, 'Edit', 'Delete handle');
  await waitReady(page);
  expect(await getHandles(page)).toEqual([]);
});

test('vertical and radial handles are added with their kinds and defaults', async () => {
  const [cx, cy] = await viewportCentre(page);
  await page.keyboard.press('v');
  await expect(page.getByRole('button', { name: 'Add vertical handle' })).toHaveAttribute('aria-pressed', 'true');
  await click(cx - 100, cy);
  await page.keyboard.press('r');
  await click(cx + 100, cy);
  const hs = await getHandles(page);
  expect(hs.map((h) => h.kind)).toEqual(['vertical', 'radial']);
  expect(hs[0].to[0]).toBe(hs[0].from[0]);
  expect(hs[1].strength).toBeCloseTo(0.3);
  // A tenth of Fuji's extent (about 43 km east–west).
  expect(hs[1].radius).toBeGreaterThan(3000);
  expect(hs[1].radius).toBeLessThan(6000);
  await expect(page.getByLabel('h2 strength')).toHaveValue('0.3');
  const before = await shot(viewport(page));
  // Dragging a vertical handle's cone moves it vertically without Shift.
  await page.keyboard.press('Escape');
  const p = await handleOnScreen(page, 'h1');
  await drag(page, p, [p[0] + 5, p[1] - 50]);
  await waitReady(page);
  const v = (await getHandles(page))[0];
  expect(v.to[2] - hs[0].to[2]).toBeGreaterThan(50);
  expect(v.to[0]).toBe(v.from[0]);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.002);
});

test('Esc during a drag puts the handles back where the drag began', async () => {
  const h0 = (await getHandles(page)).find((h) => h.id === 'h2')!;
  const p = await handleOnScreen(page, 'h2');
  await page.mouse.move(p[0], p[1]);
  await page.mouse.down();
  await page.mouse.move(p[0] + 80, p[1] + 20, { steps: 5 });
  await waitReady(page);
  expect((await getHandles(page)).find((h) => h.id === 'h2')!.to).not.toEqual(h0.to);
  await page.keyboard.press('Escape');
  await page.mouse.move(p[0] + 120, p[1] + 40, { steps: 2 });
  await page.mouse.up();
  await waitReady(page);
  expect((await getHandles(page)).find((h) => h.id === 'h2')).toEqual(h0);
});
