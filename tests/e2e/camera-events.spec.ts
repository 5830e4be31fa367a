/**
 * The view says what happened to its camera (issue #12): an orbit with the mouse emits gesturestart, camerachange
 * (cause "gesture") and gestureend, setCamera one camerachange (cause "api"); the project saves the view from those
 * events, and the page starts no timer that polls the camera.
 */
import { test, expect } from '@playwright/test';
import { drag, viewportCentre } from './app-helpers';
import { flush, launchProfile, newProfileDir, openProjectsApp } from './projects-helpers';

test('an orbit emits gesture and camera events, the view is saved from them, and the camera is not polled', async () => {
  const ctx = await launchProfile(newProfileDir());
  const page = ctx.pages()[0] ?? await ctx.newPage();
  // Before the page's scripts: the session used to notice camera moves by reading the camera every 500 ms.
  await page.addInitScript(() => {
    const w = window as unknown as { __intervals: number };
    w.__intervals = 0;
    const start = window.setInterval.bind(window);
    window.setInterval = ((...args: Parameters<typeof setInterval>) => { w.__intervals++; return start(...args); }) as typeof setInterval;
  });
  await openProjectsApp(page);
  await flush(page);

  await page.evaluate(() => {
    const w = window as unknown as { __events: string[] };
    const view = window.berann.view;
    w.__events = [];
    view.on('gesturestart', (e) => w.__events.push(`start:${e.viewport}`));
    view.on('camerachange', (e) => w.__events.push(`change:${e.cause}`));
    view.on('gestureend', (e) => w.__events.push(`end:${e.viewport}`));
  });
  const events = () => page.evaluate(() => (window as unknown as { __events: string[] }).__events);

  expect(await page.evaluate(() => (window as unknown as { __intervals: number }).__intervals)).toBe(0);

  const before = await page.evaluate(() => window.berann.view.getCamera());
  const [cx, cy] = await viewportCentre(page);
  await drag(page, [cx, cy], [cx + 160, cy + 30], { steps: 8 });
  const e = await events();
  expect(e[0]).toBe('start:perspective');
  expect(e.at(-1)).toBe('end:perspective');
  expect(e.filter((x) => x === 'change:gesture').length).toBeGreaterThan(1);

  await flush(page);
  const saved = await page.evaluate(async () => {
    const p = window.berannProjects!;
    const id = p.session.meta!.id!;
    return { camera: (await p.storage.getProject(id))!.project.view!.camera as { position: number[] }, shown: window.berann.view.getCamera() };
  });
  expect(Math.hypot(...saved.shown.position.map((v, i) => v - before.position[i]))).toBeGreaterThan(1);
  for (let i = 0; i < 3; i++) expect(saved.camera.position[i]).toBeCloseTo(saved.shown.position[i], 3);
  // An orbit edits nothing: it is no undo step.
  await expect(page.getByRole('button', { name: 'Undo', includeHidden: true })).toBeDisabled();

  // Set by the page (a saved view, Go to fold): one camerachange, from the API.
  await page.evaluate(() => { (window as unknown as { __events: string[] }).__events.length = 0; });
  await page.evaluate(() => {
    const c = window.berann.view.getCamera();
    window.berann.view.setCamera({ target: [c.target[0] + 100, c.target[1], c.target[2]], fov: c.fov + 5 });
  });
  expect(await events()).toEqual(['change:api']);
  await flush(page);
  const target = await page.evaluate(async () => {
    const p = window.berannProjects!;
    return { saved: ((await p.storage.getProject(p.session.meta!.id!))!.project.view!.camera as { target: number[] }).target, shown: window.berann.view.getCamera().target };
  });
  for (let i = 0; i < 3; i++) expect(target.saved[i]).toBeCloseTo(target.shown[i], 3);
  await ctx.close();
});
