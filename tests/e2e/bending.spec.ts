/**
 * Progressive bending in the app: the GPU's bent positions (shaders/bending.glsl, read back from Chromium/SwiftShader)
 * against the core's applyBending on the same grid with the same finest-level frame; the presets change the picture;
 * picking and dragging a handle on the bent terrain keep its glyph under the cursor; the curve graph edits.
 */
import { test, expect, type Page } from '@playwright/test';
import type { Dem } from '../../src/core/dem';
import type { Vec3 } from '../../src/core/handle';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { modelSpaceFor } from '../../src/core/model-space';
import { applyBending, bendingFrame, compileBending, type Bending } from '../../src/core/bending';
import { diffFraction, getHandles, toModel, shot, useSharedAppPage, viewport, viewportCentre, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

type Wire = Omit<Dem, 'elevations'> & { elevations: Array<number | null> };
const fromWire = (d: Wire): Dem => ({ ...d, elevations: Float32Array.from(d.elevations, (z) => (z === null ? NaN : z)) } as Dem);

/** The shown level and the finest level, copied into Node. */
async function dems(): Promise<{ dem: Dem; full: Dem }> {
  const w = await page.evaluate(() => {
    const s = window.berann.store.getState();
    const wire = (d: typeof s.dem) => ({ ...d!, elevations: Array.from(d!.elevations, (z) => (z === z ? z : null)) });
    return { dem: wire(s.dem), full: wire(s.fullDem) };
  });
  return { dem: fromWire(w.dem as Wire), full: fromWire(w.full as Wire) };
}

async function preset(name: 'Flat' | 'Berann' | 'Horizonless'): Promise<Bending> {
  await page.getByRole('button', { name, exact: true }).click();
  await waitReady(page);
  return page.evaluate(() => window.berann.store.getState().bending);
}

async function glyphAt(id: string): Promise<[number, number]> {
  const h = (await getHandles(page)).find((x) => x.id === id)!;
  const q = await toModel(page, h.to);
  const xy = await page.evaluate((q) => window.berann.view.project(q as Vec3, 'perspective'), q);
  expect(xy, `handle ${id} is on screen`).not.toBeNull();
  return xy!;
}

test('GPU bent positions equal the core applyBending (Berann and Horizonless, with a local deformation)', async () => {
  const [cx, cy] = await viewportCentre(page);
  // A local deformation first, so the bending acts on a deformed terrain (the order the issue asks for).
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await page.mouse.click(cx, cy);
  await waitReady(page);
  await page.evaluate(() => {
    // 300 m east, 200 m south, 400 m up, in the DEM's CRS units.
    const hs = window.berann.getHandles(), ms = window.berann.modelSpace()!;
    return window.berann.setHandles(hs.map((h) => ({ ...h, to: [h.to[0] + 300 / ms.scale[0], h.to[1] - 200 / ms.scale[1], h.to[2] + 400] as [number, number, number] })));
  });
  await page.getByRole('button', { name: 'Navigate', exact: true }).click();
  const { dem, full } = await dems();
  const grid = gridPointsFor(dem);
  for (const name of ['Berann', 'Horizonless'] as const) {
    const b = await preset(name);
    expect(b.curve.length, `${name} has a curve`).toBeGreaterThan(1);
    const gpu = await page.evaluate(() => {
      const v = window.berann.view;
      const d = v.readDisplacement()!, p = v.readBentPositions()!;
      const w = (a: Float32Array) => Array.from(a, (x) => (x === x ? x : null));
      return { width: p.width, height: p.height, local: w(d.data), bent: w(p.data) };
    });
    expect(gpu.width).toBe(grid.width);
    expect(gpu.height).toBe(grid.height);
    const n = grid.width * grid.height;
    const d = { width: grid.width, height: grid.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
    const stride = gpu.local.length / n; // 3 or 4 floats per vertex
    for (let i = 0; i < n; i++) {
      d.dx[i] = gpu.local[i * stride] ?? NaN; d.dy[i] = gpu.local[i * stride + 1] ?? NaN; d.dz[i] = gpu.local[i * stride + 2] ?? NaN;
    }
    // The frame of the FINEST level, in the shown level's model space, as the app computes it.
    const frame = bendingFrame(gridPointsFor(full, modelSpaceFor(dem)), b);
    const total = applyBending(grid, d, b, compileBending(frame, b));
    const a = grid.transform;
    let maxErr = 0, maxBend = 0, maxLocal = 0, nodata = 0;
    for (let r = 0; r < grid.height; r++) {
      for (let c = 0; c < grid.width; c++) {
        const i = r * grid.width + c;
        const flat = [a[0] + c * a[1] + r * a[2], a[3] + c * a[4] + r * a[5], grid.elevations[i]];
        for (let k = 0; k < 3; k++) {
          const tk = [total.dx, total.dy, total.dz][k][i], g = gpu.bent[i * 3 + k];
          if (tk !== tk || g === null) { if ((tk !== tk) !== (g === null)) nodata++; continue; }
          const ref = flat[k] + tk;
          maxErr = Math.max(maxErr, Math.abs(g - ref));
          maxBend = Math.max(maxBend, Math.abs(tk - [d.dx, d.dy, d.dz][k][i]));
          maxLocal = Math.max(maxLocal, Math.abs([d.dx, d.dy, d.dz][k][i]));
        }
      }
    }
    expect(nodata, `${name}: nodata agrees`).toBe(0);
    expect(maxLocal, `${name}: the terrain is locally deformed`).toBeGreaterThan(100);
    expect(maxBend, `${name}: the bending moves the terrain`).toBeGreaterThan(200);
    // A few centimetres: float32 positions of a ~25 km terrain are good to a few millimetres.
    expect(maxErr, `${name}: max |GPU − core| (bending moves up to ${maxBend.toFixed(0)} m)`).toBeLessThanOrEqual(0.05);
    console.log(`${name}: max |GPU − core| = ${(maxErr * 1000).toFixed(1)} mm, max bending ${maxBend.toFixed(0)} m, ${grid.width}×${grid.height}`);
  }
});

test('each preset changes the view', async () => {
  const shots = [];
  for (const name of ['Flat', 'Berann', 'Horizonless'] as const) {
    await preset(name);
    shots.push(await shot(viewport(page)));
  }
  const [flat, berann, horizonless] = shots;
  expect(diffFraction(flat, berann), 'Flat vs Berann').toBeGreaterThan(0.05);
  expect(diffFraction(flat, horizonless), 'Flat vs Horizonless').toBeGreaterThan(0.05);
  expect(diffFraction(berann, horizonless), 'Berann vs Horizonless').toBeGreaterThan(0.05);
  // Flat again is the unbent view.
  await preset('Flat');
  expect(diffFraction(flat, await shot(viewport(page)), 24), 'Flat restores the view').toBeLessThan(0.002);
});

test('on the bent terrain a new handle lands under the cursor and a dragged handle follows it', async () => {
  await preset('Berann');
  await page.evaluate(() => window.berann.setHandles([]));
  const box = (await viewport(page).boundingBox())!;
  const start: [number, number] = [box.x + box.width * 0.45, box.y + box.height * 0.5];
  await page.getByRole('button', { name: 'Add point handle' }).click();
  await page.mouse.click(start[0], start[1]);
  await waitReady(page);
  await page.getByRole('button', { name: 'Navigate', exact: true }).click();
  const [h] = await getHandles(page);
  const placed = await glyphAt(h.id);
  expect(Math.hypot(placed[0] - start[0], placed[1] - start[1]), 'the new handle is drawn where it was clicked').toBeLessThan(3);

  await page.mouse.move(placed[0], placed[1]);
  await page.mouse.down();
  let worst = 0;
  // Points below the horizon: above it the bent terrain (and the plane through the handle) falls out of sight.
  const path: Array<[number, number]> = [[60, -20], [140, 50], [40, 120], [-90, 80], [-160, 10]];
  for (const [dx, dy] of path) {
    const x = placed[0] + dx, y = placed[1] + dy;
    expect(await page.evaluate(([x, y]) => window.berann.view.pick(x, y) !== null, [x, y]), `terrain under (${dx}, ${dy})`).toBe(true);
    await page.mouse.move(x, y, { steps: 6 });
    await waitReady(page);
    await expect.poll(async () => { const g = await glyphAt(h.id); return Math.hypot(g[0] - x, g[1] - y); }, { timeout: 10_000 }).toBeLessThan(4);
    const g = await glyphAt(h.id);
    worst = Math.max(worst, Math.hypot(g[0] - x, g[1] - y));
    // And the glyph the GPU draws (the selected handle, yellow) is there: yellow pixels within 8 px of the cursor.
    const px = await shot(viewport(page));
    const yellowAround = (cx: number, cy: number) => {
      let n = 0;
      for (let yy = Math.round(cy - box.y) - 8; yy <= Math.round(cy - box.y) + 8; yy++) {
        for (let xx = Math.round(cx - box.x) - 8; xx <= Math.round(cx - box.x) + 8; xx++) {
          const i = (yy * px.width + xx) * px.channels;
          if (px.data[i] > 170 && px.data[i + 1] > 150 && px.data[i + 2] < 90) n++;
        }
      }
      return n;
    };
    const near = yellowAround(x, y), aside = yellowAround(x - 40, y);
    expect(near, `the handle's glyph is drawn under the cursor at (${dx}, ${dy}); ${aside} such pixels 40 px aside`).toBeGreaterThan(10 + 3 * aside);
  }
  await page.mouse.up();
  await waitReady(page);
  console.log(`dragged handle: at most ${worst.toFixed(2)} px from the cursor`);
  // The handle really moved in the flat frame (its target, not only its glyph).
  const [after] = await getHandles(page);
  const q0 = await toModel(page, h.to), q1 = await toModel(page, after.to);
  expect(Math.hypot(q1[0] - q0[0], q1[1] - q0[1]), 'metres moved').toBeGreaterThan(100);
  expect(Math.abs(after.to[2] - h.to[2]), 'a horizontal drag keeps the height').toBeLessThan(0.01);
});

test('the curve graph adds, moves and removes control points', async () => {
  await preset('Flat');
  const graph = page.getByRole('img', { name: 'Bending curve' });
  await graph.scrollIntoViewIfNeeded();
  const b = (await graph.boundingBox())!;
  await graph.click({ position: { x: b.width * 0.5, y: b.height * 0.3 } });
  await waitReady(page);
  let s = await page.evaluate(() => window.berann.store.getState().bending);
  expect(s.curve).toHaveLength(1);
  expect(s.curve[0].angle).toBeGreaterThan(5);
  const before = await shot(viewport(page));
  // Drag it down: the angle turns negative and the view bends.
  const dot = graph.locator('circle.point');
  const d = (await dot.boundingBox())!;
  await page.mouse.move(d.x + d.width / 2, d.y + d.height / 2);
  await page.mouse.down();
  await page.mouse.move(d.x + d.width / 2 + 20, b.y + b.height * 0.8, { steps: 5 });
  await page.mouse.up();
  await waitReady(page);
  s = await page.evaluate(() => window.berann.store.getState().bending);
  expect(s.curve).toHaveLength(1);
  expect(s.curve[0].angle).toBeLessThan(-5);
  expect(diffFraction(before, await shot(viewport(page)))).toBeGreaterThan(0.02);
  // Dragged off the graph and let go: removed.
  const d2 = (await dot.boundingBox())!;
  await page.mouse.move(d2.x + d2.width / 2, d2.y + d2.height / 2);
  await page.mouse.down();
  await page.mouse.move(d2.x, b.y + b.height + 80, { steps: 5 });
  await page.mouse.up();
  s = await page.evaluate(() => window.berann.store.getState().bending);
  expect(s.curve).toHaveLength(0);
});

test('dragging the axis arrow in the map view turns the axis, and the bent view with it', async () => {
  await preset('Berann');
  const before = await page.evaluate(() => window.berann.store.getState().bending);
  await page.getByRole('button', { name: 'Side by side' }).click();
  await waitReady(page);
  const head = page.getByTestId('bending-axis-head');
  await expect(head).toBeVisible();
  const h = (await head.boundingBox())!;
  const hx = h.x + h.width / 2, hy = h.y + h.height / 2;
  // The arrow starts at the DEM centre; move the head a quarter turn clockwise around it.
  const c = await page.evaluate(() => {
    const s = window.berann.store.getState();
    return s.bending.axis.direction;
  });
  expect(c).toBe(before.axis.direction);
  const centre = await page.evaluate(([hx, hy]) => {
    const line = document.querySelector('.bending-axis-line')!;
    return [Number(line.getAttribute('x1')), Number(line.getAttribute('y1')), hx, hy];
  }, [hx, hy]);
  const [x0, y0] = centre;
  const vx = hx - x0, vy = hy - y0;
  const shotBefore = await shot(viewport(page));
  await page.mouse.move(hx, hy);
  await page.mouse.down();
  await page.mouse.move(x0 - vy, y0 + vx, { steps: 8 }); // the vector turned 90° clockwise on screen
  await page.mouse.up();
  await waitReady(page);
  const after = await page.evaluate(() => window.berann.store.getState().bending);
  const turned = ((after.axis.direction - before.axis.direction) % 360 + 360) % 360;
  expect(Math.abs(turned - 90), `turned by ${turned}°`).toBeLessThan(3);
  // The curve keeps its shape on the new extent; its distances still end at the new extent's length.
  expect(after.curve).toHaveLength(before.curve.length);
  expect(diffFraction(shotBefore, await shot(viewport(page)))).toBeGreaterThan(0.05);
  await expect(page.getByLabel('Axis direction (°)')).toHaveValue(String(after.axis.direction));
  await page.getByRole('button', { name: 'Perspective' }).click();
});

test('strip panorama: a cylindrical PNG whose centre column is the perspective view\'s', async () => {
  await preset('Berann');
  await page.getByRole('button', { name: 'Perspective' }).click();
  await waitReady(page);
  const view = await shot(viewport(page));
  const [download] = await Promise.all([
    page.waitForEvent('download'),
    page.getByRole('button', { name: 'Download strip panorama' }).click(),
  ]);
  expect(download.suggestedFilename()).toBe('strip-panorama-120deg.png');
  const { decode } = await import('fast-png');
  const { readFile } = await import('node:fs/promises');
  const png = decode(await readFile((await download.path())!));
  const fov = await page.evaluate(() => window.berann.store.getState().fov);
  // As tall as the view; as wide as 120° needs for square pixels at the centre.
  expect(png.height).toBe(view.height);
  expect(Math.abs(png.width - (120 * Math.PI / 180) * (view.height / 2) / Math.tan((fov * Math.PI) / 360))).toBeLessThanOrEqual(1);
  expect(png.width).toBeGreaterThan(view.width);
  // The centre column of the strip is the view's centre column (the strip turns about the camera).
  let diff = 0;
  const cs = Math.floor(png.width / 2), cv = Math.floor(view.width / 2);
  for (let r = 0; r < png.height; r++) {
    for (let k = 0; k < 3; k++) diff += Math.abs(png.data[(r * png.width + cs) * png.channels + k] - view.data[(r * view.width + cv) * view.channels + k]);
  }
  const mean = diff / (png.height * 3);
  console.log(`strip ${png.width}×${png.height}: centre column differs from the view's by ${mean.toFixed(2)} on average (0–255)`);
  expect(mean).toBeLessThan(3);
});
