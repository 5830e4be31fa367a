/**
 * Shared helpers for the app's Playwright tests: opening the app, waiting for it to settle, reading the terrain view
 * as pixels and comparing images.
 */
import { expect, test, type Page, type Locator } from '@playwright/test';
import { decode } from 'fast-png';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import type { Handle, Vec3 } from '../../src/core/handle';
import { toControlPoints } from '../../src/core/handle';
import { displacementAt } from '../../src/core/deformation/reference';

export const SHARED_DATA = fileURLToPath(new URL('../../../shared/data/', import.meta.url));
export const testData = (name: string) => path.join(SHARED_DATA, 'test', name);
export const REPO_ROOT = fileURLToPath(new URL('../../', import.meta.url));

/** Loads the page and waits for the built-in sample to be shown. */
export async function openApp(page: Page): Promise<void> {
  await page.goto('/');
  await waitReady(page);
}

/** For a serial spec whose tests share one page on the sample: opens it before the first test, closes it after the
 *  last, and hands it to the spec through `set`. */
export function useSharedAppPage(set: (page: Page) => void): void {
  let page: Page | null = null;
  test.beforeAll(async ({ browser }) => {
    page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    set(page);
    await openApp(page);
  });
  test.afterAll(async () => { await page?.close(); });
}

export async function waitReady(page: Page): Promise<void> {
  await expect(page.locator('body')).toHaveAttribute('data-state', 'ready', { timeout: 150_000 });
  await page.evaluate(() => window.berann.whenReady());
}

export interface Pixels { width: number; height: number; data: Uint8Array | Uint8ClampedArray | Uint16Array; channels: number }

export async function shot(target: Page | Locator): Promise<Pixels> {
  const png = await target.screenshot({ animations: 'disabled' });
  const img = decode(png);
  return { width: img.width, height: img.height, data: img.data, channels: img.channels };
}

export function viewport(page: Page): Locator {
  return page.locator('#viewport');
}

/** Variance of the luminance over a region (x0…x1 as fractions of the width): a blank or flat image has ~0. */
export function lumaVariance(p: Pixels, x0 = 0, x1 = 1): number {
  const c0 = Math.floor(p.width * x0), c1 = Math.floor(p.width * x1);
  let n = 0, s = 0, s2 = 0;
  for (let y = 0; y < p.height; y += 2) {
    for (let x = c0; x < c1; x += 2) {
      const i = (y * p.width + x) * p.channels;
      const l = 0.299 * p.data[i] + 0.587 * p.data[i + 1] + 0.114 * p.data[i + 2];
      s += l; s2 += l * l; n++;
    }
  }
  const m = s / n;
  return s2 / n - m * m;
}

/** Fraction of pixels whose colour differs by more than `tol` (0–255, any channel) between two same-size images. */
export function diffFraction(a: Pixels, b: Pixels, tol = 24, region?: { x0: number; x1: number; shiftB?: number }): number {
  expect(a.width).toBe(b.width);
  expect(a.height).toBe(b.height);
  const c0 = Math.floor(a.width * (region?.x0 ?? 0)), c1 = Math.floor(a.width * (region?.x1 ?? 1));
  const shift = Math.floor(a.width * (region?.shiftB ?? 0));
  let n = 0, d = 0;
  for (let y = 0; y < a.height; y++) {
    for (let x = c0; x < c1; x++) {
      const i = (y * a.width + x) * a.channels;
      const j = (y * b.width + x + shift) * b.channels;
      n++;
      if (Math.abs(a.data[i] - b.data[j]) > tol || Math.abs(a.data[i + 1] - b.data[j + 1]) > tol || Math.abs(a.data[i + 2] - b.data[j + 2]) > tol) d++;
    }
  }
  return d / n;
}

export async function getHandles(page: Page): Promise<Handle[]> {
  return page.evaluate(() => window.berann.getHandles());
}

/** A handle's target (or origin) in model space. */
export async function toModel(page: Page, v: Vec3): Promise<Vec3> {
  return page.evaluate((v) => {
    const ms = window.berann.modelSpace()!;
    return [(v[0] - ms.origin[0]) * ms.scale[0], (v[1] - ms.origin[1]) * ms.scale[1], v[2]] as [number, number, number];
  }, v);
}

/** Screen position (client pixels) of a model-space point in the perspective view. */
export async function project(page: Page, p: Vec3, vp: 'perspective' | 'map' = 'perspective'): Promise<[number, number]> {
  const xy = await page.evaluate(([p, vp]) => window.berann.view.project(p as [number, number, number], vp as 'perspective' | 'map'), [p, vp] as const);
  expect(xy, `point ${p} projects onto the screen`).not.toBeNull();
  return xy!;
}

/** Centre of the terrain view, in client pixels. */
export async function viewportCentre(page: Page): Promise<[number, number]> {
  const box = (await viewport(page).boundingBox())!;
  return [box.x + box.width / 2, box.y + box.height / 2];
}

/** Where a handle's glyph belongs, model space: the deformed terrain at the handle, p + d(p) with every handle and
 *  the page's parameters, by the core (q for a point handle alone; not inside a radial disc, nor for a vertical
 *  handle on terrain that other handles move sideways). */
export async function handleOnTerrain(page: Page, id: string): Promise<Vec3> {
  const { handles, ms, params } = await page.evaluate(() => ({
    handles: window.berann.getHandles(), ms: window.berann.modelSpace()!, params: window.berann.store.getState().params,
  }));
  const cps = toControlPoints(handles, ms);
  const i = handles.findIndex((h) => h.id === id);
  expect(i, `handle ${id} exists`).toBeGreaterThanOrEqual(0);
  const p = cps[i].p, d = displacementAt(p, cps, params);
  return [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
}

/** Where a handle's glyph is drawn on screen (handleOnTerrain, projected). */
export async function handleOnScreen(page: Page, id: string): Promise<[number, number]> {
  return project(page, await handleOnTerrain(page, id));
}

/** Drags with the mouse in steps, so the app sees pointer moves like a hand would make. */
export async function drag(page: Page, from: [number, number], to: [number, number], opts: { shift?: boolean; alt?: boolean; steps?: number } = {}): Promise<void> {
  if (opts.shift) await page.keyboard.down('Shift');
  if (opts.alt) await page.keyboard.down('Alt');
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  await page.mouse.move(to[0], to[1], { steps: opts.steps ?? 8 });
  await page.mouse.up();
  if (opts.alt) await page.keyboard.up('Alt');
  if (opts.shift) await page.keyboard.up('Shift');
}

/** The toolbar's menus (index.html, src/ui/menus.ts): their commands are buttons inside a popup. */
export type Menu = 'File' | 'Edit' | 'Export';

/** Opens a toolbar menu unless it is open already; returns its popup. */
export async function openMenu(page: Page, menu: Menu): Promise<Locator> {
  const opener = page.getByRole('button', { name: menu, exact: true });
  if ((await opener.getAttribute('aria-expanded')) !== 'true') await opener.click();
  const popup = page.getByRole('group', { name: menu, exact: true });
  await expect(popup).toBeVisible();
  return popup;
}

/**
 * A command in a menu, by its name: `button` finds it even while its menu is closed (for toBeDisabled and the
 * like), `click()` opens the menu first, as a user would.
 */
export function menuCommand(page: Page, menu: Menu, name: string): { button: Locator; click(): Promise<void> } {
  const button = page.getByRole('button', { name, exact: true, includeHidden: true });
  return { button, click: async () => { await openMenu(page, menu); await button.click(); } };
}

/** Runs a menu command: `command(page, 'File', 'Open URL')`. */
export async function command(page: Page, menu: Menu, name: string): Promise<void> {
  await menuCommand(page, menu, name).click();
}

/** The menu each command lives in, for helpers that take a command's name alone (downloads). */
export const MENU_OF: Record<string, Menu> = {
  'Open DEM': 'File', 'Open URL': 'File', 'Import project': 'File', Projects: 'File', 'Download project': 'File',
  'Copy link': 'File', 'Drape image': 'File', 'Remove image': 'File',
  Undo: 'Edit', Redo: 'Edit', 'Delete handle': 'Edit', 'Reset handle': 'Edit', 'Rotate selection…': 'Edit',
  'Move selection…': 'Edit',
  'Download glTF': 'Export', 'Download displacement GeoTIFF': 'Export', 'Download deformed DEM': 'Export',
  'Download PNG': 'Export',
};
