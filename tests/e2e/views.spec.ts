/**
 * Saved views (the Views panel) and honest opening, in a real persistent Chromium profile: Save view keeps the
 * camera under a name, Go brings it back after the camera moved, typed numbers apply only when valid, Rename and
 * Delete are edits that Undo takes back; a reload restores the views and the overlay toggles, and it shows the
 * saved project's DEM directly: the built-in sample never appears first, and the page reads "ready" only once the
 * project's handles are shown.
 */
import { test, expect, type Page } from '@playwright/test';
import { testData } from './app-helpers';
import { flush, launchProfile, moveCamera, newProfileDir, openProjectsApp } from './projects-helpers';

const EUDEM = 'eudem_subset_N2000000E4000000_epsg3035.tif';

/** Installed before the page's scripts: records every DEM the store shows (each demLoaded), in order, and what is shown when the
 *  page first reads data-state="ready" (the app's own listener, subscribed first, has set it by then). */
function recordOpening(): void {
  const w = window as unknown as { berann?: unknown; __shown: string[]; __firstReady: { dem: string | null; handles: number } | null };
  w.__shown = [];
  w.__firstReady = null;
  let api: unknown;
  Object.defineProperty(window, 'berann', {
    configurable: true,
    get: () => api,
    set(v: { store: { subscribe(l: (s: { fullDem: { name: string } | null; handles: unknown[] }, prev: unknown, a: { type: string; fullDem: { name: string } }) => void): void } }) {
      api = v;
      v.store.subscribe((s, _prev, a) => {
        const name = s.fullDem?.name ?? null;
        if (a.type === 'demLoaded') w.__shown.push(a.fullDem.name);
        if (w.__firstReady === null && document.body.dataset.state === 'ready') w.__firstReady = { dem: name, handles: s.handles.length };
      });
    },
  });
}

const camera = (page: Page) => page.evaluate(() => {
  const c = window.berann.view.getCamera();
  return { position: [...c.position], target: [...c.target], fov: c.fov };
});

function expectCamera(a: { position: number[]; target: number[]; fov: number }, b: { position: number[]; target: number[]; fov: number }): void {
  for (let i = 0; i < 3; i++) {
    expect(a.position[i]).toBeCloseTo(b.position[i], 1);
    expect(a.target[i]).toBeCloseTo(b.target[i], 1);
  }
  expect(a.fov).toBeCloseTo(b.fov, 3);
}

const undoKey = async (page: Page, key: string) => {
  await page.evaluate(() => (document.activeElement as HTMLElement | null)?.blur());
  await page.keyboard.press(key);
};

test('saved views: Save view, Go, typed numbers, Rename, Delete and Undo; a reload restores views and overlays and never shows the sample first', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  // A project on a DEM of one's own, with a handle, so that the sample showing first would be visible.
  await page.locator('#open-dem-input').setInputFiles(testData(EUDEM));
  await expect.poll(() => page.evaluate(() => window.berannProjects!.session.meta?.dem.name)).toBe(EUDEM);
  await page.evaluate(async () => {
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const X = t[0] + t[1] * d.width * 0.5, Y = t[3] + t[5] * d.height * 0.5;
    await window.berann.setHandles([{ id: 'h1', kind: 'vertical', from: [X, Y, 500], to: [X, Y, 700] }]);
  });

  const views = page.getByRole('region', { name: 'Views' });
  await expect(views).toContainText('No saved views');
  await views.getByRole('button', { name: 'Save view' }).click();
  await views.getByRole('textbox', { name: 'View name' }).fill('North face');
  await views.getByRole('button', { name: 'Save', exact: true }).click();
  const north = views.getByRole('listitem', { name: 'North face' });
  await expect(north).toBeVisible();
  const saved = await camera(page);
  await expect(north.getByRole('spinbutton', { name: 'North face position x' })).toHaveValue(String(Math.round(saved.position[0] * 100) / 100));

  // A name already taken is refused in place.
  await views.getByRole('button', { name: 'Save view' }).click();
  await views.getByRole('textbox', { name: 'View name' }).fill('North face');
  await views.getByRole('button', { name: 'Save', exact: true }).click();
  await expect(views.getByRole('textbox', { name: 'View name' })).toHaveAttribute('aria-invalid', 'true');
  await expect(views.getByRole('alert')).toContainText('already a view called "North face"');
  await views.getByRole('button', { name: 'Cancel' }).click();
  await expect(views.getByRole('listitem')).toHaveCount(1);

  // Go brings the camera back after it moved.
  await moveCamera(page);
  expect((await camera(page)).position[0]).not.toBeCloseTo(saved.position[0], 0);
  await north.getByRole('button', { name: 'Go' }).click();
  expectCamera(await camera(page), saved);

  // A typed field of view applies (and is shown); one out of range is marked and applies nothing.
  const fov = north.getByRole('spinbutton', { name: 'North face field of view' });
  await fov.fill('55');
  await fov.press('Enter');
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().views[0]?.fov)).toBe(55);
  expect((await camera(page)).fov).toBeCloseTo(55, 3);
  expect(await page.evaluate(() => window.berann.store.getState().fov)).toBe(55);
  await fov.fill('500');
  await fov.press('Enter');
  await expect(fov).toHaveAttribute('aria-invalid', 'true');
  expect(await page.evaluate(() => window.berann.store.getState().views[0]?.fov)).toBe(55);
  await fov.blur();
  await expect(fov).toHaveValue('55');
  await expect(fov).toHaveAttribute('aria-invalid', 'false');

  // Rename, then Undo and Redo it; Delete, then Undo it.
  await north.getByRole('button', { name: 'Rename' }).click();
  await views.getByRole('textbox', { name: 'View name' }).fill('Summit');
  await views.getByRole('button', { name: 'Save name' }).click();
  await expect(views.getByRole('listitem', { name: 'Summit' })).toBeVisible();
  await undoKey(page, 'Control+z');
  await expect(views.getByRole('listitem', { name: 'North face' })).toBeVisible();
  await undoKey(page, 'Control+Shift+z');
  const summit = views.getByRole('listitem', { name: 'Summit' });
  await expect(summit).toBeVisible();
  await summit.getByRole('button', { name: 'Delete' }).click();
  await expect(views.getByRole('listitem')).toHaveCount(0);
  await undoKey(page, 'Control+z');
  await expect(summit).toBeVisible();

  // A second view from elsewhere, and overlay toggles, to be restored by the reload.
  await moveCamera(page);
  await views.getByRole('button', { name: 'Save view' }).click();
  await views.getByRole('textbox', { name: 'View name' }).fill('Elsewhere');
  await views.getByRole('textbox', { name: 'View name' }).press('Enter');
  await expect(views.getByRole('listitem', { name: 'Elsewhere' })).toBeVisible();
  const elsewhere = await camera(page);
  await page.getByRole('checkbox', { name: 'Displacement arrows' }).check();
  await page.getByRole('checkbox', { name: 'Original contours' }).check();
  const summitView = await page.evaluate(() => window.berann.store.getState().views.find((v) => v.name === 'Summit')!);
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);

  await page.addInitScript(recordOpening);
  await page.reload();
  await openProjectsApp(page);
  const opening = await page.evaluate(() => {
    const w = window as unknown as { __shown: string[]; __firstReady: unknown };
    return { shown: w.__shown, firstReady: w.__firstReady };
  });
  expect(opening.shown).toEqual([EUDEM]);
  expect(opening.firstReady).toEqual({ dem: EUDEM, handles: 1 });

  await expect(views.getByRole('listitem')).toHaveCount(2);
  await expect(views.getByRole('listitem').nth(0)).toHaveAccessibleName('Summit');
  await expect(views.getByRole('listitem').nth(1)).toHaveAccessibleName('Elsewhere');
  await expect(page.getByRole('checkbox', { name: 'Displacement arrows' })).toBeChecked();
  await expect(page.getByRole('checkbox', { name: 'Original contours' })).toBeChecked();
  await expect(page.getByRole('checkbox', { name: 'Fold-over' })).not.toBeChecked();
  expect(await page.evaluate(() => window.berann.store.getState().overlays)).toEqual({ vectors: true, foldOver: false, originalContours: true });
  expectCamera(await camera(page), elsewhere);
  await views.getByRole('listitem', { name: 'Summit' }).getByRole('button', { name: 'Go' }).click();
  expectCamera(await camera(page), summitView);
  // The views are an edit restored with the undo history: Undo takes back the last one made.
  await undoKey(page, 'Control+z');
  await expect(page.getByRole('checkbox', { name: 'Original contours' })).toBeChecked();
  await expect(views.getByRole('listitem')).toHaveCount(1);
  await ctx.close();
});

test('a link opens its project directly, with its views and overlays: the sample does not show first', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  await openProjectsApp(page);
  // A DEM of one's own, stored in this browser, so that the link opens without asking for the file.
  await page.locator('#open-dem-input').setInputFiles(testData(EUDEM));
  await expect.poll(() => page.evaluate(() => window.berannProjects!.session.meta?.dem.name)).toBe(EUDEM);
  await page.evaluate(() => window.berann.whenReady());
  await flush(page);
  const project = await page.evaluate(() => {
    const p = window.berannProjects!.session.buildProject();
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const X = t[0] + t[1] * d.width * 0.5, Y = t[3] + t[5] * d.height * 0.5;
    const c = window.berann.view.getCamera();
    return {
      ...p,
      history: undefined,
      handles: [{ id: 'h1', kind: 'point' as const, from: [X, Y, 500] as [number, number, number], to: [X, Y, 800] as [number, number, number] }],
      view: { ...p.view, overlays: { foldOver: true } },
      views: [{ name: 'From the lake', position: [c.position[0] * 0.5, c.position[1] * 0.5, c.position[2]] as [number, number, number], target: [...c.target] as [number, number, number], fov: 30 }],
    };
  });
  const { encodeProjectLink } = await import('../../src/core/project/link');
  const { parseProject } = await import('../../src/core/project');
  const { history: _none, ...linked } = project;
  const url = `/#p=${encodeProjectLink(parseProject(linked))}`;

  const next = await ctx.newPage();
  await next.addInitScript(recordOpening);
  await next.goto(url);
  await expect(next.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 150_000 });
  await next.evaluate(() => window.berann.whenReady());
  const opening = await next.evaluate(() => {
    const w = window as unknown as { __shown: string[]; __firstReady: unknown };
    return { shown: w.__shown, firstReady: w.__firstReady };
  });
  expect(opening.shown).toEqual([EUDEM]);
  expect(opening.firstReady).toEqual({ dem: EUDEM, handles: 1 });
  const views = next.getByRole('region', { name: 'Views' });
  await expect(views.getByRole('listitem', { name: 'From the lake' })).toBeVisible();
  await expect(next.getByRole('checkbox', { name: 'Fold-over' })).toBeChecked();
  await expect(next.getByRole('checkbox', { name: 'Displacement arrows' })).not.toBeChecked();
  await views.getByRole('button', { name: 'Go' }).click();
  expectCamera(await camera(next), { position: project.views[0].position, target: project.views[0].target, fov: 30 });
  await ctx.close();
});
