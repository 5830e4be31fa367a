/**
 * Helpers for the projects, links, undo and downloads specs: a real persistent Chromium profile, and the app's
 * projects API (window.berannProjects, src/ui/projects) for reading what is shown.
 */
import { chromium, expect, type BrowserContext, type Page } from '@playwright/test';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { CHROMIUM_ARGS } from '../../playwright.config';
import type { Handle } from '../../src/core/handle';
import { MENU_OF, openMenu, waitReady } from './app-helpers';

export const BASE_URL = `http://127.0.0.1:${Number(process.env.BERANN_TEST_PORT || 4199)}/`;

export function newProfileDir(): string {
  return mkdtempSync(path.join(tmpdir(), 'berann-profile-'));
}

/** A browser with a real user-data directory, so IndexedDB survives closing it. */
export async function launchProfile(dir: string): Promise<BrowserContext> {
  return chromium.launchPersistentContext(dir, {
    executablePath: process.env.BERANN_CHROMIUM || '/usr/bin/chromium',
    args: CHROMIUM_ARGS,
    viewport: { width: 1100, height: 700 },
    acceptDownloads: true,
    baseURL: BASE_URL,
  });
}

/** Opens the app (or a link) and waits until the project it reopens is shown. */
export async function openProjectsApp(page: Page, url = '/'): Promise<void> {
  await page.goto(url);
  await expect(page.locator('body')).toHaveAttribute('data-projects', 'ready', { timeout: 150_000 });
  await waitReady(page);
}

export async function flush(page: Page): Promise<void> {
  await page.evaluate(() => window.berannProjects!.flush());
}

/** A vertical handle at the DEM's centre raised by `lift` metres, and one point handle held in place nearby. */
export async function centreHandles(page: Page, lift: number): Promise<Handle[]> {
  return page.evaluate((lift) => {
    const d = window.berann.store.getState().fullDem!;
    const t = d.georef.transform;
    const X = t[0] + t[1] * d.width * 0.5, Y = t[3] + t[5] * d.height * 0.5;
    const X2 = t[0] + t[1] * d.width * 0.3, Y2 = t[3] + t[5] * d.height * 0.3;
    return [
      { id: 'h1', kind: 'vertical' as const, from: [X, Y, 2000] as [number, number, number], to: [X, Y, 2000 + lift] as [number, number, number] },
      { id: 'h2', kind: 'point' as const, from: [X2, Y2, 1000] as [number, number, number], to: [X2, Y2, 1000] as [number, number, number] },
    ];
  }, lift);
}

export interface Shown {
  handles: Handle[];
  params: unknown;
  camera: { position: number[]; target: number[] };
  exaggeration: number;
}

export async function shown(page: Page): Promise<Shown> {
  return page.evaluate(() => {
    const s = window.berann.store.getState();
    const c = window.berann.view.getCamera();
    return { handles: window.berann.getHandles(), params: s.params, camera: { position: [...c.position], target: [...c.target] }, exaggeration: s.exaggeration };
  });
}

export function expectSameState(a: Shown, b: Shown): void {
  expect(a.handles).toEqual(b.handles);
  expect(a.params).toEqual(b.params);
  expect(a.exaggeration).toBe(b.exaggeration);
  for (let i = 0; i < 3; i++) {
    expect(a.camera.position[i]).toBeCloseTo(b.camera.position[i], 3);
    expect(a.camera.target[i]).toBeCloseTo(b.camera.target[i], 3);
  }
}

/** Moves the camera somewhere it would not start: closer and from another side. */
export async function moveCamera(page: Page): Promise<void> {
  await page.evaluate(() => {
    const c = window.berann.view.getCamera();
    const p = c.position, t = c.target;
    window.berann.view.setCamera({ position: [t[0] + (p[1] - t[1]) * 0.7, t[1] - (p[0] - t[0]) * 0.7, t[2] + (p[2] - t[2]) * 0.8] });
  });
  await page.evaluate(() => window.berann.whenReady());
}

export async function download(page: Page, name: string): Promise<{ file: string; bytes: Buffer }> {
  // A download in a toolbar menu is clicked with its menu open; one in a panel (strip panorama) directly.
  const menu = MENU_OF[name];
  if (menu) await openMenu(page, menu);
  const [d] = await Promise.all([page.waitForEvent('download', { timeout: 120_000 }), page.getByRole('button', { name, exact: true }).click()]);
  const file = path.join(mkdtempSync(path.join(tmpdir(), 'berann-dl-')), d.suggestedFilename());
  await d.saveAs(file);
  return { file, bytes: readFileSync(file) };
}

/** Every POSITION of a GLB, in primitive order. */
export function glbPositions(input: Uint8Array): Float32Array[] {
  const bytes = new Uint8Array(input); // a copy: a Node Buffer may share its memory with others
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const jsonLen = dv.getUint32(12, true);
  const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLen)));
  const binStart = 20 + jsonLen + 8;
  const out: Float32Array[] = [];
  for (const m of gltf.meshes) for (const p of m.primitives) {
    const a = gltf.accessors[p.attributes.POSITION];
    const bv = gltf.bufferViews[a.bufferView];
    const start = binStart + (bv.byteOffset ?? 0) + (a.byteOffset ?? 0);
    out.push(new Float32Array(bytes.slice(start, start + a.count * 12).buffer));
  }
  return out;
}
