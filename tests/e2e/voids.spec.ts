/**
 * Issue #9, item 5, in the app: a UTM DEM with a nodata collar (SRTM3 reprojected to UTM 32N, shared test data,
 * with a wedge along its north and east edges and an interior hole set to nodata here) is shown with its interior
 * hole filled and its collar NOT drawn; ticking "Fill voids at the edges too" fills and draws the collar, keeps the
 * camera, is saved in the project (dem.fillVoids, restored on reload) and the download follows it.
 */
import { test, expect, type Page } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { decode } from 'fast-png';
import { openApp, testData, waitReady } from './app-helpers';
import { flush, openProjectsApp } from './projects-helpers';
import { readDem } from '../../src/core/readers';
import { writeGeoTiff } from '../../src/core/export/geotiff-writer';
import { EXPORT_NODATA } from '../../src/core/export/nodata';
import type { Dem } from '../../src/core/dem';

/** The scene's clear colour (src/render/index.ts), what the canvas shows where no terrain is drawn. */
const BACKGROUND = [0xdd, 0xe6, 0xee];
const W = 400, H = 320;
/** The wedge: col/W − row/H > 0.5; the interior hole: rows 200–229, cols 80–129. */
const inWedge = (c: number, r: number) => c / W - r / H > 0.5;
const HOLE = { r0: 200, r1: 230, c0: 80, c1: 130 };

async function collarTiff(): Promise<Buffer> {
  const full = await readDem(new Uint8Array(readFileSync(testData('srtm3_N00E010_utm32n.tif'))), { name: 'x.tif' });
  const c0 = 400, r0 = 400; // a window well inside the tile
  const z = new Float32Array(W * H);
  for (let r = 0; r < H; r++) for (let c = 0; c < W; c++) {
    const hole = r >= HOLE.r0 && r < HOLE.r1 && c >= HOLE.c0 && c < HOLE.c1;
    z[r * W + c] = inWedge(c, r) || hole ? NaN : full.elevations[(r0 + r) * full.width + c0 + c];
  }
  const t = full.georef.transform;
  const georef: Dem['georef'] = { ...full.georef, transform: [t[0] + c0 * t[1], t[1], 0, t[3] + r0 * t[5], 0, t[5]] };
  return Buffer.from(writeGeoTiff({ width: W, height: H, bands: [z], georef, nodata: EXPORT_NODATA }));
}

interface Shot { width: number; height: number; data: ArrayLike<number>; channels: number; x: number; y: number }

async function shot(page: Page): Promise<Shot> {
  await page.evaluate(() => window.berann.view.renderNow());
  const canvas = page.locator('#viewport canvas');
  const box = (await canvas.boundingBox())!;
  const png = decode(await canvas.screenshot());
  return { width: png.width, height: png.height, data: png.data, channels: png.channels, x: box.x, y: box.y };
}

const isBackground = (s: Shot, [x, y]: [number, number]) => {
  const o = (Math.round(y - s.y) * s.width + Math.round(x - s.x)) * s.channels;
  return [0, 1, 2].every((k) => Math.abs(s.data[o + k] - BACKGROUND[k]) <= 4);
};

/** Screen positions (map view) of the centres of the given grid cells, as the undeformed terrain shows them. */
async function onScreen(page: Page, cells: Array<[number, number]>): Promise<Array<[number, number]>> {
  return page.evaluate((cells) => {
    const s = window.berann.store.getState();
    const dem = s.fullDem!;
    const t = dem.georef.transform, ms = window.berann.modelSpace()!;
    return cells.map(([c, r]) => {
      const X = t[0] + (c + 0.5) * t[1], Y = t[3] + (r + 0.5) * t[5];
      const p: [number, number, number] = [(X - ms.origin[0]) * ms.scale[0], (Y - ms.origin[1]) * ms.scale[1], 300];
      return window.berann.view.project(p, 'map')!;
    });
  }, cells);
}

test('the collar of a UTM DEM is not drawn; "Fill voids at the edges too" fills it, and the project and downloads follow', async ({ page }) => {
  test.setTimeout(240_000);
  await openApp(page);
  await page.locator('#open-dem-input').setInputFiles({ name: 'collar_utm32n.tif', mimeType: 'image/tiff', buffer: await collarTiff() });
  await expect.poll(() => page.evaluate(() => window.berann.store.getState().fullDem?.name)).toBe('collar_utm32n.tif');
  await waitReady(page);
  await page.getByRole('button', { name: 'Map view' }).click();
  await waitReady(page);

  const box = page.getByLabel('Fill voids at the edges too');
  await expect(box).toBeVisible();
  await expect(box).not.toBeChecked();
  await expect(box).toHaveAttribute('title', /reach the DEM's edge.*left empty/);
  await expect(page.locator('#status')).toContainText('1,500 cells without data (1.2%) were filled by smooth interpolation');
  await expect(page.locator('#status')).toContainText("reach the DEM's edge and were left empty");
  await expect(page.locator('#edge-voids')).toContainText('reach the edge at this level; they are left empty');

  // The state: level 0 (128 k cells) with NaN exactly in the wedge, the hole filled.
  const state = await page.evaluate(() => {
    const s = window.berann.store.getState();
    const z = s.dem!.elevations;
    return { level: s.level, width: s.dem!.width, nan: Array.from(z, (v) => (v === v ? 0 : 1)) };
  });
  expect(state.level).toBe(0);
  let wrong = 0;
  for (let i = 0; i < W * H; i++) if ((state.nan[i] === 1) !== inWedge(i % W, Math.floor(i / W))) wrong++;
  expect(wrong).toBe(0);

  // Sample cells: deep in the wedge, deep in the data, inside the (filled) hole.
  const wedgeCells: Array<[number, number]> = [], dataCells: Array<[number, number]> = [];
  for (let k = 0; k < 12; k++) {
    wedgeCells.push([Math.round(W * (0.8 + 0.015 * k)), Math.round(H * (0.04 + 0.01 * k))]);
    dataCells.push([Math.round(W * (0.1 + 0.03 * k)), Math.round(H * (0.5 + 0.03 * k))]);
  }
  const holeCells: Array<[number, number]> = [[HOLE.c0 + 10, HOLE.r0 + 10], [HOLE.c0 + 25, HOLE.r0 + 15], [HOLE.c0 + 40, HOLE.r0 + 20]];
  const camera = await page.evaluate(() => window.berann.view.getCamera());
  const wedgeXY = await onScreen(page, wedgeCells), dataXY = await onScreen(page, dataCells), holeXY = await onScreen(page, holeCells);

  const off = await shot(page);
  expect(wedgeXY.filter((p) => isBackground(off, p)).length).toBe(wedgeXY.length); // the collar is not drawn
  expect(dataXY.filter((p) => isBackground(off, p)).length).toBe(0);
  expect(holeXY.filter((p) => isBackground(off, p)).length).toBe(0); // interior voids are filled and drawn

  await box.check();
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().fillVoids)).toBe(true);
  expect(await page.evaluate(() => window.berann.store.getState().dem!.elevations.some((z) => z !== z))).toBe(false);
  expect(await page.evaluate(() => window.berann.view.getCamera())).toEqual(camera);
  await expect(page.locator('#edge-voids')).toContainText('they are filled');
  const on = await shot(page);
  expect(wedgeXY.filter((p) => isBackground(on, p)).length).toBe(0); // now drawn
  expect(dataXY.filter((p) => isBackground(on, p)).length).toBe(0);

  // Saved in the project, and the download follows: no hole in the GLB now.
  const project = await page.evaluate(() => window.berannProjects!.session.buildProject());
  expect(project.dem.fillVoids).toBe(true);
  const count = async () => page.evaluate(async () => {
    const bytes = (await window.berannDownloads!.exportFile('glb'))!;
    const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + dv.getUint32(12, true))));
    return gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION].count as number;
  });
  expect(await count()).toBe(W * H);

  // A reload reopens the project as it was: the box ticked, the collar filled and drawn.
  await flush(page);
  await openProjectsApp(page);
  expect(await page.evaluate(() => window.berann.store.getState().fullDem!.name)).toBe('collar_utm32n.tif');
  await expect(box).toBeChecked();
  expect(await page.evaluate(() => window.berann.store.getState().dem!.elevations.some((z) => z !== z))).toBe(false);
  expect(await page.evaluate(() => window.berann.store.getState().viewMode)).toBe('map');
  await page.evaluate((c) => window.berann.view.setCamera(c), camera);
  await waitReady(page);
  const reopened = await shot(page);
  expect(wedgeXY.filter((p) => isBackground(reopened, p)).length).toBe(0);

  // Off again: the collar is a hole once more, on screen and in the GLB.
  await box.uncheck();
  await waitReady(page);
  const again = await shot(page);
  expect(wedgeXY.filter((p) => isBackground(again, p)).length).toBe(wedgeXY.length);
  const wedge = state.nan.reduce((s: number, v) => s + v, 0);
  expect(await count()).toBe(W * H - wedge);
  expect((await page.evaluate(() => window.berannProjects!.session.buildProject())).dem.fillVoids).toBeUndefined();
});
