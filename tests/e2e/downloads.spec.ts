/**
 * Downloads: the displacement and deformed-DEM GeoTIFFs read back with geotiff.js, the project file, the PNG of the
 * view, the GLB (Khronos validator, 0 errors) whose positions equal `berann export` for the saved project at the same
 * level; an export runs in a worker while the view keeps drawing frames, and "Cancel" stops it.
 */
import { test, expect } from '@playwright/test';
import { fromArrayBuffer } from 'geotiff';
import { decode } from 'fast-png';
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { REPO_ROOT, openMenu, waitReady } from './app-helpers';
import { centreHandles, download, flush, glbPositions, openProjectsApp } from './projects-helpers';

const LIFT = 800;

test('downloads: GeoTIFFs, project, PNG, and a GLB equal to the CLI', async ({ page }) => {
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, LIFT));
  await flush(page);
  const level = await page.evaluate(() => window.berann.store.getState().level);
  const dem = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return { width: d.width, height: d.height }; });

  const disp = await download(page, 'Download displacement GeoTIFF');
  expect(path.basename(disp.file)).toBe('fuji-displacement.tif');
  const dImg = await (await fromArrayBuffer(new Uint8Array(disp.bytes).buffer)).getImage();
  expect([dImg.getWidth(), dImg.getHeight(), dImg.getSamplesPerPixel()]).toEqual([dem.width, dem.height, 3]);
  const [, , dz] = (await dImg.readRasters()) as unknown as Float32Array[];
  let maxDz = -Infinity;
  for (const v of dz) maxDz = Math.max(maxDz, v);
  expect(maxDz).toBeGreaterThan(LIFT * 0.5);
  expect(maxDz).toBeLessThan(LIFT * 1.01);

  const deformed = await download(page, 'Download deformed DEM');
  const eImg = await (await fromArrayBuffer(new Uint8Array(deformed.bytes).buffer)).getImage();
  expect([eImg.getWidth(), eImg.getHeight()]).toEqual([dem.width, dem.height]);
  expect(eImg.getBoundingBox().every(Number.isFinite)).toBe(true);

  const proj = await download(page, 'Download project');
  const saved = JSON.parse(proj.bytes.toString('utf8'));
  expect(saved.format).toBe('berann-project');
  expect(saved.dem).toMatchObject({ name: 'fuji.tif', source: 'sample:fuji' });
  expect(saved.handles.map((h: { id: string }) => h.id)).toEqual(['h1', 'h2']);
  expect(saved.view.level).toBe(level);
  // "Import project" opens it again.
  await page.evaluate(() => window.berann.setHandles([]));
  await page.getByLabel('Project file').setInputFiles(proj.file);
  await expect.poll(() => page.evaluate(() => window.berann.getHandles().map((h) => h.id))).toEqual(['h1', 'h2']);
  await page.evaluate(() => window.berann.whenReady());

  const png = await download(page, 'Download PNG');
  const img = decode(png.bytes);
  const canvas = await page.locator('#viewport canvas').evaluate((c: HTMLCanvasElement) => [c.width, c.height]);
  expect([img.width, img.height]).toEqual(canvas);
  let min = 255, max = 0;
  for (let i = 0; i < img.data.length; i += 4 * 97) { min = Math.min(min, img.data[i]); max = Math.max(max, img.data[i]); }
  expect(max - min).toBeGreaterThan(30); // a picture of terrain, not a blank buffer
  await openMenu(page, 'Export');
  await page.getByLabel('PNG size').selectOption('2');
  const png2 = decode((await download(page, 'Download PNG')).bytes);
  expect([png2.width, png2.height]).toEqual([canvas[0] * 2, canvas[1] * 2]);
  // The same picture, twice as large: compare the luminance of a 2× downsampled copy (coarse blocks).
  let diff = 0, n = 0;
  for (let y = 8; y < img.height - 8; y += 16) for (let x = 8; x < img.width - 8; x += 16) {
    const a = img.data[(y * img.width + x) * 4 + 1], b = png2.data[(2 * y * png2.width + 2 * x) * 4 + 1];
    diff += Math.abs(a - b); n++;
  }
  expect(diff / n).toBeLessThan(25);
  // The view on screen is back at its own size.
  expect(await page.locator('#viewport canvas').evaluate((c: HTMLCanvasElement) => [c.width, c.height])).toEqual(canvas);

  // The app's GLB and the pipeline worker's GLB both have the CLI's positions for this project and level.
  const glb = await download(page, 'Download glTF');
  const validator = createRequire(import.meta.url)('gltf-validator') as { validateBytes(b: Uint8Array, o?: object): Promise<{ issues: { numErrors: number } }> };
  expect((await validator.validateBytes(new Uint8Array(glb.bytes))).issues.numErrors).toBe(0);
  const workerGlb = await page.evaluate(async () => Array.from((await window.berannDownloads!.exportFile('glb'))!));
  const cliOut = path.join(path.dirname(proj.file), 'cli.glb');
  // No --fill-voids: the project says how voids are filled (here the default, interior only), as in the app.
  execFileSync(process.execPath, ['bin/berann.js', 'export', 'public/samples/fuji.tif', '--project', proj.file, '--level', String(level), '--out', cliOut, '--quiet'], { cwd: REPO_ROOT });
  const cli = glbPositions(new Uint8Array(readFileSync(cliOut)));
  // The sample's nodata collar (voids along its edges) is a hole, not invented terrain.
  const vertices = cli.reduce((n, p) => n + p.length, 0) / 3;
  expect(vertices).toBeLessThan(dem.width * dem.height);
  expect(vertices).toBeGreaterThan(0.9 * dem.width * dem.height);
  for (const [which, bytes] of [['Download glTF', new Uint8Array(glb.bytes)], ['pipeline worker', new Uint8Array(workerGlb)]] as const) {
    const mine = glbPositions(bytes);
    expect(mine.length, which).toBe(cli.length);
    for (let k = 0; k < cli.length; k++) expect(Buffer.from(mine[k].buffer).equals(Buffer.from(cli[k].buffer)), `${which}: primitive ${k} positions`).toBe(true);
  }
});

test('an export runs while the view keeps rendering, and Cancel stops it', async ({ page }) => {
  await openProjectsApp(page);
  // Many handles at full resolution: an export of several seconds.
  await page.evaluate(async () => {
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const hs = [];
    for (let i = 0; i < 1000; i++) {
      const X = t[0] + t[1] * d.width * (0.05 + 0.9 * ((i * 37) % 1000) / 1000), Y = t[3] + t[5] * d.height * (0.05 + 0.9 * i / 1000);
      hs.push({ id: `h${i + 1}`, kind: 'point' as const, from: [X, Y, 1000] as [number, number, number], to: [X, Y, 1000 + (i % 7) * 10] as [number, number, number] });
    }
    await window.berann.setHandles(hs);
  });
  // Non-integer exponents take the kernel's general (exp/log) path, several times slower than t = 2: the export then
  // lasts long enough, on any machine, for Cancel to arrive while it runs.
  await page.getByLabel('Method').selectOption('mls');
  await page.getByLabel('Alpha α').fill('1.37');
  await page.getByLabel('Alpha α').press('Enter');
  await page.getByLabel('Exponent t').fill('2.63');
  await page.getByLabel('Exponent t').press('Enter');
  await waitReady(page);
  await openMenu(page, 'Export');
  await page.getByLabel('Export resolution').selectOption('full');
  let downloaded = false;
  page.on('download', () => { downloaded = true; });
  await page.getByRole('button', { name: 'Download deformed DEM' }).click(); // the Export menu is open
  const bar = page.getByRole('progressbar', { name: /Exporting fuji-deformed\.tif/ });
  await expect(bar).toBeVisible();
  // The page keeps drawing while the worker deforms: animation frames tick and the view renders whole frames.
  const frames = await page.evaluate(async () => {
    for (let i = 0; i < 2; i++) {
      const c = window.berann.view.getCamera();
      window.berann.view.setCamera({ position: [c.position[0] + 50, c.position[1], c.position[2]] });
      await window.berann.view.renderNow();
    }
    let n = 0;
    const end = performance.now() + 500;
    await new Promise<void>((resolve) => {
      const tick = () => { n++; if (performance.now() < end) requestAnimationFrame(tick); else resolve(); };
      requestAnimationFrame(tick);
    });
    return n;
  });
  expect(frames).toBeGreaterThanOrEqual(2);
  await expect(bar).toBeVisible(); // still exporting
  await page.getByRole('button', { name: 'Cancel', exact: true }).click();
  await expect(bar).toBeHidden();
  await expect(page.getByRole('status')).toContainText('Cancelled the deformed DEM export');
  await page.waitForTimeout(1000);
  expect(downloaded).toBe(false);
});
