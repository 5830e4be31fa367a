/**
 * The draped image and the glTF download: a bright solid-colour PNG must colour the terrain and "Remove image" must
 * undo it; "Download glTF" must hand over a <name>.glb that the Khronos validator accepts without errors.
 */
import { test, expect, type Page } from '@playwright/test';
import { encode } from 'fast-png';
import { writeArrayBuffer } from 'geotiff';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { command, diffFraction, type Pixels, shot, useSharedAppPage, viewport, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

function magentaPng(): Buffer {
  const w = 64, h = 64, data = new Uint8Array(w * h * 3);
  for (let i = 0; i < w * h; i++) { data[i * 3] = 255; data[i * 3 + 1] = 0; data[i * 3 + 2] = 255; }
  return Buffer.from(encode({ width: w, height: h, data, channels: 3, depth: 8 }));
}

/** Fraction of pixels that are strongly magenta (red and blue high, green low). */
function magenta(p: Pixels): number {
  let n = 0, m = 0;
  for (let i = 0; i < p.width * p.height; i += 3) {
    const j = i * p.channels;
    n++;
    if (p.data[j] > 120 && p.data[j + 2] > 120 && p.data[j + 1] < 0.6 * Math.min(p.data[j], p.data[j + 2])) m++;
  }
  return m / n;
}

test('a draped PNG colours the terrain; "Remove image" restores it', async () => {
  const before = await shot(viewport(page));
  expect(magenta(before)).toBeLessThan(0.02);
  const png = magentaPng();
  const chooser = page.waitForEvent('filechooser');
  await command(page, 'File', 'Drape image');
  await (await chooser).setFiles({ name: 'magenta.png', mimeType: 'image/png', buffer: png });
  await expect(page.locator('#status[role=status]')).toContainText('Draped magenta.png');
  await waitReady(page);
  const draped = await shot(viewport(page));
  expect(magenta(draped)).toBeGreaterThan(0.15);
  await command(page, 'File', 'Remove image');
  await waitReady(page);
  const removed = await shot(viewport(page));
  expect(magenta(removed)).toBeLessThan(0.02);
  expect(diffFraction(before, removed)).toBeLessThan(0.01);
});

/** Fraction of pixels that are strongly green. */
function green(p: Pixels): number {
  let n = 0, m = 0;
  for (let i = 0; i < p.width * p.height; i += 3) {
    const j = i * p.channels;
    n++;
    if (p.data[j + 1] > 120 && p.data[j] < 0.5 * p.data[j + 1] && p.data[j + 2] < 0.5 * p.data[j + 1]) m++;
  }
  return m / n;
}

/** A solid green RGB GeoTIFF over the DEM's extent, shifted by `shift` degrees east. */
async function greenGeoTiff(shift: number): Promise<Buffer> {
  const g = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return { t: d.georef.transform, w: d.width, h: d.height }; });
  const w = 32, h = 32, data = new Uint8Array(w * h * 3);
  for (let i = 0; i < w * h; i++) data[i * 3 + 1] = 230;
  const x0 = g.t[0] + shift, y0 = g.t[3], x1 = g.t[0] + g.w * g.t[1] + shift, y1 = g.t[3] + g.h * g.t[5];
  return Buffer.from(writeArrayBuffer(data, {
    width: w, height: h, BitsPerSample: [8, 8, 8], PhotometricInterpretation: 2,
    ModelTiepoint: [0, 0, 0, x0, y0, 0], ModelPixelScale: [(x1 - x0) / w, (y0 - y1) / h, 0],
    // Without these the writer places the image over the whole globe.
    GeographicTypeGeoKey: 4326, GTModelTypeGeoKey: 2, GTRasterTypeGeoKey: 1,
  }));
}

test('an RGB GeoTIFF with the DEM\'s extent drapes; one elsewhere is refused', async () => {
  const before = await shot(viewport(page));
  expect(green(before)).toBeLessThan(0.02);
  await page.locator('#drape-input').setInputFiles({ name: 'elsewhere.tif', mimeType: 'image/tiff', buffer: await greenGeoTiff(1) });
  await expect(page.locator('#error[role=alert]')).toContainText('elsewhere.tif covers a different extent');
  await page.locator('#drape-input').setInputFiles({ name: 'landcover.tif', mimeType: 'image/tiff', buffer: await greenGeoTiff(0) });
  await expect(page.locator('#status[role=status]')).toContainText('Draped landcover.tif (32 × 32 pixels)');
  await waitReady(page);
  await expect(page.locator('#error[role=alert]')).toBeEmpty();
  expect(green(await shot(viewport(page)))).toBeGreaterThan(0.15);
  await command(page, 'File', 'Remove image');
  await waitReady(page);
});

test('"Download glTF" exports the deformed terrain as a valid GLB', async () => {
  await page.evaluate(async () => {
    const b = window.berann;
    const ms = b.modelSpace()!;
    const X = ms.origin[0], Y = ms.origin[1];
    await b.setHandles([{ id: 'h1', kind: 'point', from: [X, Y, 2000], to: [X + 0.02, Y, 2600] }]);
  });
  // With a draped image, which the GLB embeds.
  await page.locator('#drape-input').setInputFiles({ name: 'magenta.png', mimeType: 'image/png', buffer: magentaPng() });
  await expect(page.locator('#status[role=status]')).toContainText('Draped magenta.png');
  const download = page.waitForEvent('download');
  await command(page, 'Export', 'Download glTF');
  const d = await download;
  expect(d.suggestedFilename()).toBe('fuji.glb');
  const file = await d.path();
  await waitReady(page);
  await expect(page.locator('#status[role=status]')).toContainText('Exported fuji.glb');
  const bytes = new Uint8Array(readFileSync(file));
  expect(new TextDecoder().decode(bytes.subarray(0, 4))).toBe('glTF');
  const validator = createRequire(import.meta.url)('gltf-validator') as { validateBytes(b: Uint8Array, o?: object): Promise<{ issues: { numErrors: number; messages: unknown[] } }> };
  const report = await validator.validateBytes(bytes, { maxIssues: 20 });
  expect(report.issues.numErrors, JSON.stringify(report.issues.messages)).toBe(0);
  // The export's vertex count is the level shown: the JSON chunk's first POSITION accessor sums to it.
  const jsonLen = new DataView(bytes.buffer, bytes.byteOffset).getUint32(12, true);
  const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLen)));
  const dem = await page.evaluate(() => { const d = window.berann.store.getState().dem!; return d.width * d.height; });
  const positions = gltf.meshes.flatMap((m: { primitives: Array<{ attributes: { POSITION: number } }> }) => m.primitives.map((p) => gltf.accessors[p.attributes.POSITION].count));
  const total = positions.reduce((a: number, b: number) => a + b, 0);
  expect(total).toBeGreaterThan(0.9 * dem);
  expect(total).toBeLessThanOrEqual(dem * 1.1);
  expect(gltf.images).toHaveLength(1);
  expect(gltf.images[0].mimeType).toBe('image/png');
});
