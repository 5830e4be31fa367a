/**
 * The Content-Security-Policy (docs/hosting.md): the server sends it with the page and the workers' scripts, and a
 * whole session under it — start, add a handle, drag it, open the Projects dialog (thumbnails), every download —
 * triggers no `securitypolicyviolation`, neither in the page nor in a worker (zod runs jitless, the WASM kernels
 * compile under 'wasm-unsafe-eval'). The recorder is shown to work: an image from another host, and a
 * worker's request to a plain-http host, are refused and caught.
 */
import { test, expect, type Page, type Worker } from '@playwright/test';
import { command, drag, handleOnScreen, getHandles, viewportCentre, waitReady } from './app-helpers';
import { download } from './projects-helpers';

declare global {
  interface Window { cspViolations?: string[] }
}

const EXPECTED_DIRECTIVES: Record<string, string[]> = {
  'default-src': ["'self'"],
  'script-src': ["'self'", "'wasm-unsafe-eval'"],
  'object-src': ["'none'"],
  'base-uri': ["'none'"],
  'frame-ancestors': ["'none'"],
  'img-src': ["'self'", 'data:', 'blob:'],
  'connect-src': ["'self'", 'https:'],
};

function directives(policy: string): Map<string, string[]> {
  return new Map(policy.split(';').map((d) => d.trim().split(/\s+/)).filter((d) => d[0]).map(([k, ...v]) => [k, v]));
}

function expectStrictPolicy(headers: Record<string, string>, what: string): void {
  const csp = headers['content-security-policy'];
  expect(csp, `${what} is sent with a Content-Security-Policy header`).toBeTruthy();
  const d = directives(csp);
  for (const [k, v] of Object.entries(EXPECTED_DIRECTIVES)) expect(d.get(k), `${what}: ${k}`).toEqual(v);
  for (const [k, v] of d) {
    expect(v, `${what}: ${k} allows no inline code`).not.toContain("'unsafe-inline'");
    expect(v, `${what}: ${k} allows no eval`).not.toContain("'unsafe-eval'");
  }
  expect(headers['x-content-type-options']).toBe('nosniff');
  expect(headers['referrer-policy']).toBe('no-referrer');
}

/** Collects every violation the page or one of its workers reports, as "where: directive blocked-URI". */
function recordViolations(page: Page): string[] {
  const seen: string[] = [];
  // Chromium also logs each refusal on the console; catch those too, in case an event is missed.
  const fromConsole = (where: string) => (m: { text(): string }) => {
    if (/Content.Security.Policy|CSP violation/i.test(m.text())) seen.push(`${where}: ${m.text()}`);
  };
  page.on('console', fromConsole('page'));
  page.on('worker', (w: Worker) => {
    w.on('console', fromConsole(`worker ${w.url()}`));
    void w.evaluate(() => {
      self.addEventListener('securitypolicyviolation', (e) => console.error(`CSP violation: ${e.violatedDirective} ${e.blockedURI}`));
    }).catch(() => { /* the worker ended first */ });
  });
  return seen;
}

test('a whole session under the Content-Security-Policy raises no violation', async ({ page }) => {
  test.setTimeout(360_000);
  await page.addInitScript(() => {
    window.cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => {
      window.cspViolations!.push(`${e.violatedDirective} ${e.blockedURI} ${e.sourceFile}:${e.lineNumber}`);
    });
  });
  const fromConsole = recordViolations(page);
  const workerUrls = new Set<string>();
  page.on('worker', (w) => workerUrls.add(w.url()));

  const response = await page.goto('/');
  expectStrictPolicy(await response!.allHeaders(), 'the page');
  await expect(page.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 150_000 });
  await waitReady(page);

  // Add a point handle on the terrain, then drag it.
  await page.getByRole('button', { name: 'Add point handle' }).click();
  const [cx, cy] = await viewportCentre(page);
  await page.mouse.click(cx, cy);
  await waitReady(page);
  const [h] = await getHandles(page);
  expect(h, 'a handle was added').toBeTruthy();
  await page.getByRole('button', { name: 'Navigate' }).click();
  const at = await handleOnScreen(page, h.id);
  await drag(page, at, [at[0] + 60, at[1] - 30]);
  await waitReady(page);
  expect((await getHandles(page))[0].to).not.toEqual(h.to);
  await page.evaluate(() => window.berannProjects!.flush());

  // The Projects dialog shows the saved project's thumbnail (a data: or blob: image).
  await command(page, 'File', 'Projects');
  await expect(page.getByRole('dialog', { name: 'Projects' }).locator('img').first()).toBeVisible();
  await page.getByRole('button', { name: 'Close', exact: true }).click();

  for (const name of ['Download glTF', 'Download displacement GeoTIFF', 'Download deformed DEM', 'Download project', 'Download PNG', 'Download strip panorama']) {
    const d = await download(page, name);
    expect(d.bytes.length, `${name} gave a file`).toBeGreaterThan(0);
    await page.evaluate(() => window.berann.whenReady());
  }

  // A worker's policy is the one its own script is served with.
  expect(workerUrls.size, 'the reading and the downloads ran in workers').toBeGreaterThan(1);
  for (const url of workerUrls) expectStrictPolicy((await page.request.get(url)).headers(), `the worker ${url}`);
  // Late reports (a worker's console) arrive asynchronously.
  await page.waitForTimeout(500);
  const inPage = (await page.evaluate(() => window.cspViolations!)).map((v) => `page event: ${v}`);
  expect([...inPage, ...fromConsole]).toEqual([]);

  // The recorder does catch a violation: an image from a host the policy does not name is refused and reported.
  await page.evaluate(() => { const img = new Image(); img.src = 'http://192.0.2.1/tile.png'; document.body.append(img); });
  await expect.poll(() => page.evaluate(() => window.cspViolations!.join('\n'))).toContain('img-src http://192.0.2.1/tile.png');
  // …and so does the workers' recorder: a worker of the build, asked to read from a plain-http host, is refused.
  const script = [...workerUrls].find((u) => u.includes('png-worker')) ?? [...workerUrls][0];
  const [probe] = await Promise.all([
    page.waitForEvent('worker'),
    page.evaluate((u) => { (window as unknown as { probe: unknown }).probe = new window.Worker(u, { type: 'module' }); }, script),
  ]);
  await probe.evaluate(() => fetch('http://192.0.2.1/dem.tif').then(() => 'fetched', () => 'refused'));
  await expect.poll(() => fromConsole.join('\n')).toContain('connect-src');
});
