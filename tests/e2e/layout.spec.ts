/**
 * The calm layout (index.html, src/ui/menus.ts): File, Edit and Export menus, the tool palette and the views in one
 * toolbar row down to 1024 × 700, nothing cut off or overlapping, the terrain view keeping at least 70 % of the
 * height, menus that work from the keyboard, and popovers (Open URL, Copy link) that never move the terrain view.
 */
import { test, expect, type Page } from '@playwright/test';
import { MENU_OF, openApp, openMenu, type Menu } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
test.beforeAll(async ({ browser }) => {
  page = await browser.newPage({ viewport: { width: 1024, height: 700 } });
  await openApp(page);
  await page.evaluate(() => window.berannProjects?.started);
});
test.afterAll(async () => { await page?.close(); });

interface Box { what: string; x0: number; y0: number; x1: number; y1: number }

/** Every visible control, its box clipped by the scrolling containers it is in (the side panel). */
async function visibleControls(p: Page): Promise<Box[]> {
  return p.evaluate(() => {
    const out: Box[] = [];
    const els = document.querySelectorAll<HTMLElement>('button, select, input, textarea, progress, [role="status"]');
    for (const e of els) {
      if (e.getClientRects().length === 0 || getComputedStyle(e).visibility === 'hidden') continue;
      const r = e.getBoundingClientRect();
      let x0 = r.left, y0 = r.top, x1 = r.right, y1 = r.bottom;
      for (let a = e.parentElement; a; a = a.parentElement) {
        const o = getComputedStyle(a).overflow;
        if (o === 'visible') continue;
        const c = a.getBoundingClientRect();
        x0 = Math.max(x0, c.left); y0 = Math.max(y0, c.top); x1 = Math.min(x1, c.right); y1 = Math.min(y1, c.bottom);
      }
      if (x1 - x0 < 1 || y1 - y0 < 1) continue; // scrolled out of the panel
      const name = e.getAttribute('aria-label') ?? e.textContent?.trim().slice(0, 30) ?? '';
      out.push({ what: `${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''} "${name}"`, x0, y0, x1, y1 });
    }
    return out;
  }) as Promise<Box[]>;
}

function overlaps(boxes: Box[]): string[] {
  const found: string[] = [];
  for (let i = 0; i < boxes.length; i++) {
    for (let j = i + 1; j < boxes.length; j++) {
      const a = boxes[i], b = boxes[j];
      const w = Math.min(a.x1, b.x1) - Math.max(a.x0, b.x0), h = Math.min(a.y1, b.y1) - Math.max(a.y0, b.y0);
      if (w > 0.5 && h > 0.5) found.push(`${a.what} overlaps ${b.what}`);
    }
  }
  return found;
}

async function expectOneCalmRow(p: Page): Promise<void> {
  const size = p.viewportSize()!;
  const tb = await p.evaluate(() => {
    const t = document.querySelector('header.toolbar')!;
    const kids = [...t.children].filter((k) => k.getClientRects().length > 0).map((k) => {
      const r = k.getBoundingClientRect();
      return { top: r.top, bottom: r.bottom, right: r.right };
    });
    const r = t.getBoundingClientRect();
    return { top: r.top, height: r.height, scrollWidth: t.scrollWidth, clientWidth: t.clientWidth, kids };
  });
  // One row: every group of the toolbar starts on the same line, and nothing runs past its right edge.
  const firstTop = Math.min(...tb.kids.map((k) => k.top));
  for (const k of tb.kids) expect(k.top - firstTop, 'a toolbar group on a second row').toBeLessThan(8);
  expect(tb.height).toBeLessThan(48);
  expect(tb.scrollWidth).toBeLessThanOrEqual(tb.clientWidth);
  for (const k of tb.kids) expect(k.right).toBeLessThanOrEqual(size.width);
  // Nothing cut off: every control lies inside the window, and none overlaps another.
  const boxes = await visibleControls(p);
  expect(boxes.length).toBeGreaterThan(15);
  for (const b of boxes) {
    expect(b.x0, `${b.what} is cut off`).toBeGreaterThanOrEqual(0);
    expect(b.y0, `${b.what} is cut off`).toBeGreaterThanOrEqual(0);
    expect(b.x1, `${b.what} is cut off`).toBeLessThanOrEqual(size.width + 0.5);
    expect(b.y1, `${b.what} is cut off`).toBeLessThanOrEqual(size.height + 0.5);
  }
  expect(overlaps(boxes)).toEqual([]);
  // The terrain view keeps at least 70 % of the height.
  const vp = (await p.locator('#viewport').boundingBox())!;
  expect(vp.height).toBeGreaterThanOrEqual(0.7 * size.height);
}

test('at 1024 × 700 the toolbar is one row, nothing is cut off or overlaps, and the terrain view keeps ≥ 70 % of the height', async () => {
  await expectOneCalmRow(page);
  // And at the tests' usual 1280 × 800.
  await page.setViewportSize({ width: 1280, height: 800 });
  await expectOneCalmRow(page);
  await page.setViewportSize({ width: 1024, height: 700 });
});

test('every command keeps its name: tools and views as buttons, the rest as buttons in the File, Edit and Export menus', async () => {
  for (const name of ['Navigate', 'Select and move', 'Add point handle', 'Add vertical handle', 'Add radial handle',
    'Perspective', 'Map view', 'Side by side', 'Show original', 'Help']) {
    await expect(page.getByRole('button', { name, exact: true }), name).toBeVisible();
  }
  const menus: Menu[] = ['File', 'Edit', 'Export'];
  const before = (await page.locator('#viewport').boundingBox())!;
  for (const menu of menus) {
    const popup = await openMenu(page, menu);
    await expect(page.getByRole('button', { name: menu, exact: true })).toHaveAttribute('aria-expanded', 'true');
    for (const [name, m] of Object.entries(MENU_OF)) {
      if (m === menu) await expect(popup.getByRole('button', { name, exact: true }), `${name} in ${menu}`).toBeVisible();
    }
    if (menu === 'Export') await expect(popup.getByLabel('Export resolution')).toBeVisible();
    // An open menu lies inside the window, and floats over the terrain view instead of resizing it.
    const box = (await popup.boundingBox())!;
    expect(box.y + box.height).toBeLessThanOrEqual(700);
    expect(box.x + box.width).toBeLessThanOrEqual(1024);
    expect(await page.locator('#viewport').boundingBox()).toEqual(before);
    // Only one menu is open at a time.
    for (const other of menus) {
      if (other !== menu) await expect(page.getByRole('group', { name: other, exact: true })).toBeHidden();
    }
  }
  // A click outside closes it.
  await page.getByRole('heading', { name: 'Parameters' }).click();
  await expect(page.getByRole('group', { name: 'Export', exact: true })).toBeHidden();
  await expect(page.getByRole('button', { name: 'Export', exact: true })).toHaveAttribute('aria-expanded', 'false');
});

test('the menus work from the keyboard: Enter, Space and ArrowDown open, the arrows move, Escape closes and gives focus back', async () => {
  const file = page.getByRole('button', { name: 'File', exact: true });
  const popup = page.getByRole('group', { name: 'File', exact: true });
  const focused = () => page.evaluate(() => document.activeElement?.textContent?.trim() ?? '');
  await file.focus();
  await page.keyboard.press('ArrowDown');
  await expect(popup).toBeVisible();
  expect(await focused()).toBe('Open DEM');
  await page.keyboard.press('ArrowDown');
  expect(await focused()).toBe('Open URL');
  await page.keyboard.press('Home');
  await page.keyboard.press('ArrowUp'); // wraps round to the last command that can run
  const last = await focused();
  expect(last).not.toBe('Open DEM');
  expect(await popup.locator('button:not([disabled])').last().textContent()).toBe(last);
  await page.keyboard.press('Escape');
  await expect(popup).toBeHidden();
  await expect(file).toBeFocused();
  await page.keyboard.press('Enter');
  await expect(popup).toBeVisible();
  expect(await focused()).toBe('Open DEM');
  await page.keyboard.press('Escape');
  await expect(file).toBeFocused();
  await page.keyboard.press(' ');
  await expect(popup).toBeVisible();
  expect(await focused()).toBe('Open DEM');
  // Escape in a menu closes the menu only: the page's own Escape (clear the selection) does not run.
  await page.evaluate(async () => {
    const b = window.berann, dem = b.store.getState().dem!, t = dem.georef.transform;
    const at: [number, number, number] = [t[0] + t[1] * dem.width / 2, t[3] + t[5] * dem.height / 2, 0];
    await b.setHandles([{ id: 'h1', kind: 'point', from: at, to: at }]);
    b.store.dispatch({ type: 'select', ids: ['h1'] });
  });
  const edit = page.getByRole('button', { name: 'Edit', exact: true });
  await edit.focus();
  await page.keyboard.press('ArrowDown');
  await expect(page.getByRole('group', { name: 'Edit', exact: true })).toBeVisible();
  await page.keyboard.press('Escape');
  await expect(edit).toBeFocused();
  expect(await page.evaluate(() => window.berann.store.getState().selection)).toEqual(['h1']);
  await page.evaluate(() => window.berann.setHandles([]));
});

test('Open URL and Copy link open popovers over the terrain view, which does not move; Escape closes them', async () => {
  const vp = page.locator('#viewport');
  const before = (await vp.boundingBox())!;
  await openMenu(page, 'File');
  await page.getByRole('button', { name: 'Open URL', exact: true }).click();
  const url = page.getByLabel('DEM URL');
  await expect(url).toBeVisible();
  await expect(url).toBeFocused();
  expect(await vp.boundingBox()).toEqual(before);
  const form = (await page.locator('#url-form').boundingBox())!;
  expect(form.y).toBeGreaterThanOrEqual(before.y - 1); // it lies over the view, not above it
  expect(overlaps(await visibleControls(page))).toEqual([]);
  await url.press('Escape');
  await expect(url).toBeHidden();
  await expect(page.getByRole('button', { name: 'File', exact: true })).toBeFocused();

  await openMenu(page, 'File');
  await page.getByRole('button', { name: 'Copy link', exact: true }).click();
  const link = page.getByRole('textbox', { name: 'Share link' });
  await expect(link).toBeVisible();
  expect(await link.inputValue()).toMatch(/#/);
  expect(await vp.boundingBox()).toEqual(before);
  const box = (await link.boundingBox())!;
  expect(box.y).toBeGreaterThanOrEqual(before.y - 1);
  expect(box.x + box.width).toBeLessThanOrEqual(1024);
  await link.press('Escape');
  await expect(link).toBeHidden();
  expect(await vp.boundingBox()).toEqual(before);
});
