/**
 * Fields that say no (docs/app.md, "Number fields"): a refused value is marked (aria-invalid, a message in the
 * field's description), nothing is applied until the value is valid and committed, leaving the field or Escape shows
 * the value in force again, disabled fields look disabled, the handles panel cannot make a handle the project schema
 * refuses, and a handle moved far outside the DEM is reported in the status line.
 */
import { test, expect, type Page, type Locator } from '@playwright/test';
import { getHandles, useSharedAppPage, waitReady } from './app-helpers';
import { handleSchema } from '../../src/core/project/schema';
import type { Handle } from '../../src/core/handle';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

const state = <T>(f: string) => page.evaluate((f) => {
  const s = window.berann.store.getState() as unknown as Record<string, unknown>;
  return f.split('.').reduce<unknown>((o, k) => (o as Record<string, unknown>)[k], s);
}, f) as Promise<T>;

/** Leaves the field as a user does: focus moves on to the next control. */
async function leave(field: Locator) {
  await field.focus();
  await page.keyboard.press('Tab');
}

async function expectRefused(field: Locator, description: RegExp) {
  await expect(field).toHaveAttribute('aria-invalid', 'true');
  await expect(field).toHaveAccessibleDescription(description);
}

test('an out-of-range value is marked, applies nothing, and the value in force comes back on leaving the field', async () => {
  const exaggeration = page.getByLabel('Vertical exaggeration');
  const before = await state<number>('exaggeration');
  await exaggeration.fill('50');
  await exaggeration.press('Enter');
  await expectRefused(exaggeration, /Vertical exaggeration must be from 0\.1 to 20/);
  // The message is next to the field, visible, not only in the accessibility tree.
  await expect(page.locator('.field').filter({ has: exaggeration }).locator('.field-error')).toBeVisible();
  expect(await state<number>('exaggeration')).toBe(before);

  await leave(exaggeration);
  await expect(exaggeration).toHaveValue(String(before));
  await expect(exaggeration).not.toHaveAttribute('aria-invalid', 'true');
  await expect(exaggeration).toHaveAccessibleDescription(new RegExp(`It stays ${before}`));

  // A valid value is applied when it is committed.
  await exaggeration.fill('2');
  await exaggeration.press('Enter');
  await waitReady(page);
  expect(await state<number>('exaggeration')).toBe(2);
  await expect(exaggeration).not.toHaveAttribute('aria-invalid', 'true');
});

test('exponent 0 and −5 are refused; Escape puts the value in force back', async () => {
  const exponent = page.getByLabel('Exponent t');
  const before = await state<number>('params.exponent');
  for (const bad of ['0', '-5']) {
    await exponent.fill(bad);
    await exponent.press('Enter');
    await expectRefused(exponent, /Exponent t must be from 1 to 10/);
    expect(await state<number>('params.exponent')).toBe(before);
    await exponent.press('Escape');
    await expect(exponent).toHaveValue(String(before));
    await expect(exponent).not.toHaveAttribute('aria-invalid', 'true');
  }
});

test('typing "1e9" applies none of its keystrokes', async () => {
  const exaggeration = page.getByLabel('Vertical exaggeration');
  expect(await state<number>('exaggeration')).toBe(2);
  await exaggeration.fill('');
  for (const key of ['1', 'e', '9']) {
    await page.keyboard.type(key);
    expect(await state<number>('exaggeration'), `after typing ${key}`).toBe(2);
  }
  await expectRefused(exaggeration, /must be from 0\.1 to 20/);
  await exaggeration.press('Enter');
  expect(await state<number>('exaggeration')).toBe(2);
  await leave(exaggeration);
  await expect(exaggeration).toHaveValue('2');
});

test('a cleared field asks for a value and shows the value in force again when left', async () => {
  const fov = page.getByLabel('Field of view', { exact: true });
  const before = await state<number>('fov');
  await fov.fill('');
  await expectRefused(fov, /Field of view needs a value from 5° to 120°/);
  await leave(fov);
  await expect(fov).toHaveValue(String(before));
  expect(await state<number>('fov')).toBe(before);
});

test('a disabled field looks disabled', async () => {
  await page.getByLabel('Method').selectOption('idw');
  await waitReady(page);
  const alpha = page.getByLabel('Alpha α');
  const exponent = page.getByLabel('Exponent t');
  await expect(alpha).toBeDisabled();
  const look = (l: Locator) => l.evaluate((el) => ({
    opacity: Number(getComputedStyle(el).opacity),
    label: getComputedStyle(document.querySelector(`label[for="${el.id}"]`)!).color,
  }));
  const off = await look(alpha), on = await look(exponent);
  expect(off.opacity).toBeLessThan(0.7);
  expect(on.opacity).toBe(1);
  expect(off.label).not.toBe(on.label);
  await page.getByLabel('Method').selectOption('mls');
  await waitReady(page);
  expect((await look(alpha)).opacity).toBe(1);
});

test('the handles panel refuses what the project schema refuses', async () => {
  const dem = await page.evaluate(() => {
    const d = window.berann.store.getState().dem!;
    return { t: d.georef.transform, w: d.width, h: d.height };
  });
  const X = dem.t[0] + dem.t[1] * dem.w / 2, Y = dem.t[3] + dem.t[5] * dem.h / 2;
  const h1: Handle = { id: 'h1', kind: 'radial', from: [X, Y, 1500], to: [X, Y, 1500], radius: 3000, strength: 0.3 };
  await page.evaluate((hs) => window.berann.setHandles(hs), [h1]);
  await waitReady(page);
  const start = await getHandles(page);

  const cases: Array<[string, string, RegExp]> = [
    ['h1 radius', '0', /h1 radius must be more than 0\.001 m and less than 100,000,000 m/],
    ['h1 radius', '100000000', /less than 100,000,000 m/],
    ['h1 to x', '100000000', /h1 to x must be more than −100,000,000 and less than 100,000,000/],
    ['h1 from y', '-1e8', /less than 100,000,000/],
    ['h1 to z', '100001', /h1 to z must be from −100,000 m to 100,000 m/],
    ['h1 strength', '5', /h1 strength must be from −0\.9 to 0\.9/],
  ];
  for (const [name, bad, why] of cases) {
    const input = page.getByLabel(name, { exact: true });
    const shown = await input.inputValue();
    await input.fill(bad);
    await input.press('Enter');
    await expectRefused(input, why);
    expect(await getHandles(page), `${name} = ${bad}`).toEqual(start);
    await leave(input);
    await expect(input).toHaveValue(shown);
  }
  for (const hd of await getHandles(page)) expect(handleSchema.safeParse(hd).success).toBe(true);

  // A valid edit still applies.
  await page.getByLabel('h1 radius', { exact: true }).fill('4500');
  await page.getByLabel('h1 radius', { exact: true }).press('Enter');
  await waitReady(page);
  expect((await getHandles(page))[0].radius).toBe(4500);
});

test('a handle moved far outside the DEM is reported in the status line', async () => {
  const status = page.locator('#status');
  const dem = await page.evaluate(() => {
    const d = window.berann.store.getState().dem!;
    return { t: d.georef.transform, w: d.width };
  });
  const widthX = dem.t[1] * dem.w;
  const toX = page.getByLabel('h1 to x', { exact: true });
  // Just beyond the edge: no warning.
  const near = dem.t[0] + widthX * 1.2;
  await toX.fill(String(near));
  await toX.press('Enter');
  await waitReady(page);
  expect((await getHandles(page))[0].to[0]).toBeCloseTo(near, 6);
  await expect(status).not.toContainText('far outside');
  // Two widths beyond the east edge: the handle is valid (the schema allows it) but the status line says where it is.
  const far = dem.t[0] + widthX * 3.5;
  await toX.fill(String(far));
  await toX.press('Enter');
  await waitReady(page);
  expect((await getHandles(page))[0].to[0]).toBeCloseTo(far, 6);
  await expect(status).toContainText(/Handle h1 is far outside the DEM: [\d.,]+ km beyond its edge/);
});

test('the Bending panel\'s fields say no as the Parameters panel\'s do; an empty horizon means none', async () => {
  const fg = page.getByLabel('Foreground exaggeration');
  const before = await state<number>('bending.exaggeration.foreground');
  const bendingBefore = await state<unknown>('bending');
  await fg.fill('50');
  // Not applied while typing, nor when committed.
  expect(await state<unknown>('bending')).toEqual(bendingBefore);
  await fg.press('Enter');
  await expectRefused(fg, /Foreground exaggeration must be from 0\.1 to 20/);
  await expect(page.locator('.field').filter({ has: fg }).locator('.field-error')).toBeVisible();
  expect(await state<unknown>('bending')).toEqual(bendingBefore);
  await leave(fg);
  await expect(fg).toHaveValue(String(before));
  await expect(fg).not.toHaveAttribute('aria-invalid', 'true');
  await expect(fg).toHaveAccessibleDescription(new RegExp(`It stays ${before}`));

  const axis = page.getByLabel('Axis direction (°)');
  await axis.fill('400');
  await axis.press('Enter');
  await expectRefused(axis, /Axis direction must be at least 0° and less than 360°/);
  expect(await state<unknown>('bending')).toEqual(bendingBefore);
  await axis.press('Escape');
  await expect(axis).not.toHaveAttribute('aria-invalid', 'true');

  const horizon = page.getByLabel('Horizon radius (km)');
  await horizon.fill('-3');
  await horizon.press('Enter');
  await expectRefused(horizon, /Horizon radius must be more than 0\.000001 km/);
  expect(await state<number | null>('bending.horizon.radius')).toBeNull();
  await horizon.fill('50');
  await horizon.press('Enter');
  await expect.poll(() => state<number | null>('bending.horizon.radius')).toBe(50_000);
  // Cleared: no horizon, not a missing value.
  await horizon.fill('');
  await horizon.press('Enter');
  await expect(horizon).not.toHaveAttribute('aria-invalid', 'true');
  await expect.poll(() => state<number | null>('bending.horizon.radius')).toBeNull();
  await leave(horizon);
  await expect(horizon).toHaveValue('');

  // A valid value applies when committed.
  await fg.fill('2');
  await fg.press('Enter');
  await expect.poll(() => state<number>('bending.exaggeration.foreground')).toBe(2);
});
