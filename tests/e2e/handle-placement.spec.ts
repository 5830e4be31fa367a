/**
 * Glyphs and new handles on the surface (issue #9, item 3). Every glyph must sit where the deformed terrain is at its
 * handle — p + d(p) with the full deformation, the one the GPU draws — and a handle added at a clicked surface point X
 * must leave the terrain at that point at X. Checked against the GPU (pick on the drawn surface, the displacement
 * texture) and against the core (displacementAt), in the cases that used to fail: a point handle added inside a
 * radial handle's disc (it got the radial push twice), a handle that a radial disc added later pushes aside, and a
 * vertical handle on terrain that a moved point handle has displaced sideways (its cone floated at (p.x, p.y, q.z)).
 */
import { test, expect, type Page } from '@playwright/test';
import type { Handle, Vec3 } from '../../src/core/handle';
import { toControlPoints } from '../../src/core/handle';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ModelSpace } from '../../src/core/model-space';
import { drag, getHandles, handleOnTerrain, project, shot, toModel, useSharedAppPage, viewport, viewportCentre, waitReady } from './app-helpers';

test.describe.configure({ mode: 'serial' });

let page: Page;
useSharedAppPage((p) => { page = p; });

const dist = (a: readonly number[], b: readonly number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

interface Hit { point: Vec3; preimage: Vec3; grid: [number, number] }

async function pickAt(x: number, y: number): Promise<Hit> {
  const hit = await page.evaluate(([x, y]) => window.berann.view.pick(x, y), [x, y]);
  expect(hit, `the terrain is under (${x}, ${y})`).not.toBeNull();
  return hit!;
}

async function coreState(): Promise<{ handles: Handle[]; ms: ModelSpace; params: DeformationParams }> {
  return page.evaluate(() => ({
    handles: window.berann.getHandles(),
    ms: window.berann.modelSpace()!,
    params: window.berann.store.getState().params,
  }));
}

/** Handle `id`'s origin p and the core's deformed position of it (where its glyph must be). */
async function onTerrain(id: string): Promise<{ p: Vec3; at: Vec3 }> {
  const { handles, ms } = await coreState();
  const p = toControlPoints(handles, ms)[handles.findIndex((h) => h.id === id)].p;
  return { p, at: await handleOnTerrain(page, id) };
}

/** Where the GPU draws the undeformed mesh point at fractional grid `g` with undeformed position `pre`: pre plus the
 *  displacement texture interpolated over the same triangle the picking surface uses ((c,r)(c+1,r)(c,r+1) and
 *  (c+1,r)(c+1,r+1)(c,r+1)). */
async function gpuTerrainAt(pre: Vec3, g: [number, number]): Promise<Vec3> {
  const d = await page.evaluate((g) => {
    const t = window.berann.view.readDisplacement()!;
    const c = Math.min(Math.floor(g[0]), t.width - 2), r = Math.min(Math.floor(g[1]), t.height - 2);
    const fc = g[0] - c, fr = g[1] - r;
    const corners: Array<[number, number, number]> = fc + fr <= 1
      ? [[0, 0, 1 - fc - fr], [1, 0, fc], [0, 1, fr]]
      : [[1, 0, 1 - fr], [1, 1, fc + fr - 1], [0, 1, 1 - fc]];
    const out = [0, 0, 0];
    for (const [dc, dr, w] of corners) {
      const i = ((r + dr) * t.width + c + dc) * 3;
      for (let k = 0; k < 3; k++) out[k] += w * t.data[i + k];
    }
    return out as [number, number, number];
  }, g);
  return [pre[0] + d[0], pre[1] + d[1], pre[2] + d[2]];
}

/** Yellow (selected-glyph) pixels within `half` px of a client point: their count and centroid (client px). */
async function yellowAround(points: Array<[number, number]>, half = 16): Promise<Array<{ n: number; x: number; y: number }>> {
  const box = (await viewport(page).boundingBox())!;
  const px = await shot(viewport(page));
  return points.map(([cx, cy]) => {
    let n = 0, sx = 0, sy = 0;
    for (let yy = Math.round(cy - box.y) - half; yy <= Math.round(cy - box.y) + half; yy++) {
      for (let xx = Math.round(cx - box.x) - half; xx <= Math.round(cx - box.x) + half; xx++) {
        if (xx < 0 || yy < 0 || xx >= px.width || yy >= px.height) continue;
        const i = (yy * px.width + xx) * px.channels;
        if (px.data[i] > 170 && px.data[i + 1] > 150 && px.data[i + 2] < 90) { n++; sx += xx; sy += yy; }
      }
    }
    return { n, x: n ? box.x + sx / n + 0.5 : NaN, y: n ? box.y + sy / n + 0.5 : NaN };
  });
}

/**
 * The glyph of handle `id` is drawn on the terrain: at the core's p + d(p), which the GPU surface passes through
 * (a pick at its screen position lands there), and clicking there grabs it. A selected glyph's yellow pixels are
 * centred there (a sphere) or stand on it (a cone, whose base is the point).
 */
async function expectGlyphOnTerrain(id: string, tolerance = 2): Promise<Vec3> {
  const { at } = await onTerrain(id);
  const s = await project(page, at);
  const hit = await pickAt(s[0], s[1]);
  expect(dist(hit.point, at), `the terrain drawn under ${id}'s glyph is at its deformed position`).toBeLessThan(tolerance);
  expect(await page.evaluate(([x, y]) => window.berann.view.pickHandle(x, y), s), `a click on ${id}'s glyph grabs it`).toBe(id);
  expect(await page.evaluate(() => window.berann.store.getState().selection), `${id} is selected`).toEqual([id]);
  const cone = (await getHandles(page)).find((h) => h.id === id)!.kind === 'vertical';
  const [near, aside] = await yellowAround([s, [s[0] - 60, s[1]]]);
  expect(near.n, `${id}'s glyph is drawn at its deformed position (${aside.n} yellow pixels 60 px aside)`).toBeGreaterThan(20 + 3 * aside.n);
  expect(Math.abs(near.x - s[0]), `${id}'s glyph is centred on its deformed position (x)`).toBeLessThan(3);
  const up = s[1] - near.y; // a cone stands on the point: its pixels' centroid is a third of its height above
  if (cone) { expect(up).toBeGreaterThan(-2); expect(up).toBeLessThan(14); } else expect(Math.abs(up), `${id}'s glyph is centred on its deformed position (y)`).toBeLessThan(3);
  return at;
}

async function addWithTool(tool: 'Add point handle' | 'Add vertical handle' | 'Add radial handle', x: number, y: number): Promise<Handle> {
  await page.getByRole('button', { name: tool }).click();
  const n = (await getHandles(page)).length;
  await page.mouse.click(x, y);
  await waitReady(page);
  const hs = await getHandles(page);
  expect(hs).toHaveLength(n + 1);
  await page.getByRole('button', { name: 'Navigate', exact: true }).click();
  return hs[n];
}

test('a point handle added inside a radial disc keeps the clicked point where it was and its glyph on the terrain', async () => {
  const [cx, cy] = await viewportCentre(page);
  const radial = await addWithTool('Add radial handle', cx, cy);
  const c = (await onTerrain(radial.id)).p;

  // Inside the disc, where the radial field pushes the terrain by a good hundred metres.
  const x = cx + 45, y = cy + 25;
  const hit = await pickAt(x, y);
  const u = Math.hypot(hit.preimage[0] - c[0], hit.preimage[1] - c[1]) / radial.radius!;
  expect(u, 'the clicked point is well inside the radial disc').toBeGreaterThan(0.2);
  expect(u).toBeLessThan(0.8);
  expect(dist(hit.point, hit.preimage), 'the radial handle has pushed the clicked point').toBeGreaterThan(50);

  const h = await addWithTool('Add point handle', x, y);
  // The terrain at the clicked surface point is still at X, as the GPU draws it ...
  const after = await gpuTerrainAt(hit.preimage, hit.grid);
  expect(dist(after, hit.point), 'the GPU terrain at the clicked point has not moved').toBeLessThan(1);
  // ... and the new handle sits there: its deformed position (the core's p + d(p)) is X.
  const { p, at } = await onTerrain(h.id);
  expect(dist(at, hit.point), "the new handle's deformed position is the clicked point").toBeLessThan(1);
  expect(dist(p, hit.preimage), "the new handle's origin is the clicked point's pre-image").toBeLessThan(1);
  // Its target is not X: the radial field adds its push to the handle's own displacement.
  expect(dist(await toModel(page, h.to), hit.point), 'the target leaves room for the radial push').toBeGreaterThan(10);
  await expectGlyphOnTerrain(h.id);
  // A click on the glyph where it was placed selects it (the add tool is off).
  await page.mouse.click(x, y);
  await waitReady(page);
  expect(await page.evaluate(() => window.berann.store.getState().selection)).toEqual([h.id]);
});

test('a handle that a radial disc added later pushes aside keeps its glyph on the terrain', async () => {
  await page.evaluate(() => window.berann.setHandles([]));
  const [cx, cy] = await viewportCentre(page);
  const h = await addWithTool('Add point handle', cx + 45, cy + 25);
  const before = await onTerrain(h.id);
  // A strong radial handle whose disc holds the point handle where its push is greatest (u = 1/√5).
  const centre = await pickAt(cx, cy);
  const { ms } = await coreState();
  const radius = Math.hypot(before.p[0] - centre.point[0], before.p[1] - centre.point[1]) * Math.sqrt(5);
  const c = [centre.point[0] / ms.scale[0] + ms.origin[0], centre.point[1] / ms.scale[1] + ms.origin[1], centre.point[2]];
  await page.evaluate(([hs, c, radius]) => window.berann.setHandles([...hs, {
    id: 'h9', kind: 'radial', from: c, to: c, radius, strength: 0.9,
  }] as Handle[]), [await getHandles(page), c, radius] as const);
  // The radial handle pushes the point handle's terrain aside (the push is the point of a radial handle) ...
  const { at } = await onTerrain(h.id);
  expect(dist(at, before.at), "the radial field moves the point handle's terrain").toBeGreaterThan(300);
  const q = await toModel(page, h.to), sq = await project(page, q), sat = await project(page, at);
  expect(Math.hypot(sq[0] - sat[0], sq[1] - sat[1]), 'pixels between q and the pushed terrain').toBeGreaterThan(15);
  // ... and the glyph goes with the terrain instead of staying at q.
  await page.getByRole('button', { name: `Select ${h.id}` }).click();
  await waitReady(page);
  await expectGlyphOnTerrain(h.id);
});

test('a vertical handle on terrain moved sideways is drawn, picked and dragged where the terrain is', async () => {
  const [cx, cy] = await viewportCentre(page);
  // A point handle dragged 2.5 km east moves the terrain around it sideways.
  // (An unmoved one farther west keeps the rest of the terrain in place.)
  await page.evaluate(() => window.berann.setHandles([]));
  const base = await pickAt(cx, cy), anchor = await pickAt(cx - 250, cy);
  const ms = (await coreState()).ms;
  const crs = (v: Vec3): Vec3 => [v[0] / ms.scale[0] + ms.origin[0], v[1] / ms.scale[1] + ms.origin[1], v[2]];
  await page.evaluate((hs) => window.berann.setHandles(hs), [
    { id: 'h1', kind: 'point' as const, from: crs(base.point), to: crs([base.point[0] + 2500, base.point[1], base.point[2]]) },
    { id: 'h2', kind: 'point' as const, from: crs(anchor.point), to: crs(anchor.point) },
  ]);
  // Beside it, on the displaced terrain.
  const s0 = await project(page, [base.point[0] + 2500, base.point[1], base.point[2]]);
  const x = s0[0] + 30, y = s0[1] + 20;
  const hit = await pickAt(x, y);
  expect(Math.hypot(hit.point[0] - hit.preimage[0], hit.point[1] - hit.preimage[1]), 'the clicked point is moved sideways').toBeGreaterThan(500);

  const v = await addWithTool('Add vertical handle', x, y);
  expect(v.kind).toBe('vertical');
  expect(v.to[0]).toBe(v.from[0]);
  expect(v.to[1]).toBe(v.from[1]);
  const after = await gpuTerrainAt(hit.preimage, hit.grid);
  expect(dist(after, hit.point), 'the GPU terrain at the clicked point has not moved').toBeLessThan(1);
  const { at } = await onTerrain(v.id);
  expect(dist(at, hit.point), "the vertical handle's deformed position is the clicked point").toBeLessThan(1);
  await expectGlyphOnTerrain(v.id);

  // Dragging the cone where it is drawn moves the handle up (a vertical handle moves vertically without Shift).
  const s = await project(page, at);
  await drag(page, s, [s[0], s[1] - 12]);
  await waitReady(page);
  const moved = (await getHandles(page)).find((h) => h.id === v.id)!;
  expect(moved.to[2] - v.to[2], 'the drag grabbed the cone').toBeGreaterThan(100);
  expect(moved.to[0]).toBe(v.from[0]);
  // After the drag the cone is still on the (now raised) terrain. The raised handle makes a peak whose top lies
  // between grid vertices: the mesh the GPU draws cuts it off by a small share of the raise (the pick ray, at the
  // view's slant, meets the mesh a little farther on), hence the tolerance.
  const raise = moved.to[2] - v.to[2];
  console.log(`raised by ${raise.toFixed(0)} m`);
  await expectGlyphOnTerrain(v.id, 2 + 0.005 * raise);
});
