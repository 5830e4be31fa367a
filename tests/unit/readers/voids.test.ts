import './worker-shim';
import { describe, expect, it } from 'vitest';
import { readDem } from '../../../src/core/readers';
import { borderVoids, fillVoids, filledLevel } from '../../../src/core/voids';
import { pyramidLevel } from '../../../src/core/pyramid';
import type { Dem } from '../../../src/core/dem';
import { bytesOf, nanCount } from './data';

/** Connected void regions (4-neighbour), each with the valid cells in a window around it. A test of the filling's
 *  range, not of which voids are filled (that is 8-connected, see borderVoids). */
function voidRegions(z: Float32Array, w: number, h: number) {
  const label = new Int32Array(w * h).fill(-1);
  const regions: { cells: number[]; r0: number; r1: number; c0: number; c1: number }[] = [];
  for (let s = 0; s < w * h; s++) {
    if (z[s] === z[s] || label[s] >= 0) continue;
    const cells: number[] = [];
    const stack = [s];
    label[s] = regions.length;
    let r0 = h, r1 = 0, c0 = w, c1 = 0;
    while (stack.length) {
      const i = stack.pop()!;
      cells.push(i);
      const r = Math.floor(i / w), c = i % w;
      r0 = Math.min(r0, r); r1 = Math.max(r1, r); c0 = Math.min(c0, c); c1 = Math.max(c1, c);
      for (const j of [c > 0 ? i - 1 : -1, c < w - 1 ? i + 1 : -1, r > 0 ? i - w : -1, r < h - 1 ? i + w : -1]) {
        if (j >= 0 && label[j] < 0 && z[j] !== z[j]) {
          label[j] = regions.length;
          stack.push(j);
        }
      }
    }
    regions.push({ cells, r0, r1, c0, c1 });
  }
  return regions;
}

function checkFill(dem: Dem) {
  const { width: w, height: h } = dem;
  const before = dem.elevations.slice();
  const voids = nanCount(before);
  const regions = voidRegions(before, w, h);
  const filled = fillVoids(dem, 'all');
  expect(filled).toBe(voids);
  expect(nanCount(dem.elevations)).toBe(0);
  // Valid cells are untouched.
  let changed = 0;
  for (let i = 0; i < before.length; i++) if (before[i] === before[i] && dem.elevations[i] !== before[i]) changed++;
  expect(changed).toBe(0);
  // Each region's fill lies within the range of the valid cells around it (a margin of the region's own size).
  let worst = 0;
  for (const g of regions) {
    const m = Math.max(g.r1 - g.r0, g.c1 - g.c0) + 2;
    let lo = Infinity, hi = -Infinity;
    for (let r = Math.max(0, g.r0 - m); r <= Math.min(h - 1, g.r1 + m); r++) {
      for (let c = Math.max(0, g.c0 - m); c <= Math.min(w - 1, g.c1 + m); c++) {
        const v = before[r * w + c];
        if (v === v) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
    }
    for (const i of g.cells) {
      const v = dem.elevations[i];
      worst = Math.max(worst, lo - v, v - hi);
    }
  }
  expect(worst).toBeLessThanOrEqual(1e-3);
  expect(dem.notices.join()).toContain(`${voids.toLocaleString('en-US')} cells without data`);
  return { regions: regions.length };
}

describe('fillVoids(dem, \'all\')', () => {
  it('fills the 9% voids of the Everest tile smoothly', async () => {
    const dem = await readDem(bytesOf('test/everest_srtm3_lzw.tif'), { name: 'everest.tif' });
    const { regions } = checkFill(dem);
    expect(regions).toBeGreaterThan(10);
  });

  it('fills the Rainier summit voids', async () => {
    const dem = await readDem(bytesOf('test/rainier_srtm3_deflate.tif'), { name: 'rainier.tif' });
    checkFill(dem);
  });

  it('fills a hole in a plane exactly and a hole in a bowl smoothly', () => {
    const w = 64, h = 48;
    const plane = new Float32Array(w * h);
    for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) plane[r * w + c] = 100 + 2 * c - 3 * r;
    const dem: Dem = {
      name: 'plane', width: w, height: h, elevations: plane.slice(), nodata: null, dtype: 'float32', notices: [],
      georef: { transform: [0, 1, 0, h, 0, -1], epsg: null, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' },
    };
    for (let r = 10; r < 30; r++) for (let c = 20; c < 45; c++) dem.elevations[r * w + c] = NaN;
    expect(fillVoids(dem)).toBe(20 * 25); // enclosed by data: the default fills it
    // A harmonic function (a plane) is reproduced by the relaxation to within a few metres over a 25-cell hole.
    let maxErr = 0;
    for (let i = 0; i < w * h; i++) maxErr = Math.max(maxErr, Math.abs(dem.elevations[i] - plane[i]));
    expect(maxErr).toBeLessThan(3);
    // Smooth: no step between neighbouring filled cells much larger than the plane's own slope.
    let maxStep = 0;
    for (let r = 10; r < 30; r++) for (let c = 20; c < 44; c++) maxStep = Math.max(maxStep, Math.abs(dem.elevations[r * w + c + 1] - dem.elevations[r * w + c]));
    expect(maxStep).toBeLessThan(4);
  });

  it('does nothing on a DEM without voids or without any valid cell', () => {
    const mk = (v: number): Dem => ({
      name: 'x', width: 3, height: 3, elevations: new Float32Array(9).fill(v), nodata: null, dtype: 'float32', notices: [],
      georef: { transform: [0, 1, 0, 3, 0, -1], epsg: null, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' },
    });
    const full = mk(5);
    expect(fillVoids(full)).toBe(0);
    expect(full.notices).toEqual([]);
    const empty = mk(NaN);
    expect(fillVoids(empty)).toBe(0);
  });
});

/** A w × h plane with holes; `holes` lists [r0, r1, c0, c1) blocks set to NaN. */
function planeWithHoles(w: number, h: number, holes: Array<[number, number, number, number]>): Dem {
  const z = new Float32Array(w * h);
  for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) z[r * w + c] = 100 + 2 * c - 3 * r;
  for (const [r0, r1, c0, c1] of holes) for (let r = r0; r < r1; r++) for (let c = c0; c < c1; c++) z[r * w + c] = NaN;
  return {
    name: 'plane', width: w, height: h, elevations: z, nodata: null, dtype: 'float32', notices: [],
    georef: { transform: [0, 1, 0, h, 0, -1], epsg: null, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' },
  };
}

describe('fillVoids: interior voids only (the default)', () => {
  it('fills the voids enclosed by data and leaves those that reach the border NaN', () => {
    const w = 40, h = 30;
    // An interior hole, a collar strip along the east edge, and a hole that touches the collar only at a corner
    // (8-connected to it, so it reaches the border too).
    const dem = planeWithHoles(w, h, [[5, 10, 5, 12], [0, h, 35, w], [12, 15, 31, 34], [15, 16, 34, 35]]);
    const before = dem.elevations.slice();
    const edge = borderVoids(before, w, h);
    expect(fillVoids(dem)).toBe(5 * 7);
    for (let i = 0; i < w * h; i++) {
      const r = Math.floor(i / w), c = i % w;
      if (before[i] === before[i]) expect(dem.elevations[i]).toBe(before[i]);
      else if (r >= 5 && r < 10 && c >= 5 && c < 12) { expect(edge[i]).toBe(0); expect(Number.isNaN(dem.elevations[i])).toBe(false); }
      else { expect(edge[i]).toBe(1); expect(Number.isNaN(dem.elevations[i])).toBe(true); }
    }
    // A plane is harmonic: the interior fill reproduces it, the collar's NaN not leaking into the averages.
    for (let r = 5; r < 10; r++) for (let c = 5; c < 12; c++) expect(Math.abs(dem.elevations[r * w + c] - (100 + 2 * c - 3 * r))).toBeLessThan(3);
    expect(dem.notices).toEqual([
      '35 cells without data (2.9%) were filled by smooth interpolation from their surroundings.',
      `${nanCount(before) - 35} cells without data (${((100 * (nanCount(before) - 35)) / (w * h)).toFixed(1)}%) reach the DEM's edge and were left empty.`,
    ]);
  });

  it('with \'all\' fills the border voids too', () => {
    const dem = planeWithHoles(40, 30, [[5, 10, 5, 12], [0, 30, 35, 40]]);
    const voids = nanCount(dem.elevations);
    expect(fillVoids(dem, 'all')).toBe(voids);
    expect(nanCount(dem.elevations)).toBe(0);
    expect(dem.notices).toHaveLength(1);
  });

  it('leaves a DEM whose voids all reach the border as it is, saying so', () => {
    const dem = planeWithHoles(20, 20, [[0, 3, 0, 20]]);
    const before = dem.elevations.slice();
    expect(fillVoids(dem)).toBe(0);
    expect(Array.from(dem.elevations)).toEqual(Array.from(before));
    expect(dem.notices).toEqual(["60 cells without data (15.0%) reach the DEM's edge and were left empty."]);
  });

  it('on real SRTM voids: Everest\'s interior voids are filled, the ones at its edges stay empty', async () => {
    const dem = await readDem(bytesOf('test/everest_srtm3_lzw.tif'), { name: 'everest.tif' });
    const { width: w, height: h } = dem;
    const before = dem.elevations.slice();
    const edge = borderVoids(before, w, h);
    let nEdge = 0;
    for (let i = 0; i < edge.length; i++) nEdge += edge[i];
    const voids = nanCount(before);
    expect(nEdge).toBeGreaterThan(1000);
    expect(nEdge).toBeLessThan(voids);
    expect(fillVoids(dem)).toBe(voids - nEdge);
    expect(nanCount(dem.elevations)).toBe(nEdge);
    for (let i = 0; i < w * h; i++) if (edge[i]) expect(Number.isNaN(dem.elevations[i])).toBe(true);
    // Every NaN left is 8-connected to the border: a flood fill over what is left reaches all of it.
    const left = borderVoids(dem.elevations, w, h);
    let nLeft = 0;
    for (let i = 0; i < left.length; i++) nLeft += left[i];
    expect(nLeft).toBe(nEdge);
  });

  it('filledLevel prepares a pyramid level on a copy, the DEM and its cached levels untouched', () => {
    const dem = planeWithHoles(64, 48, [[10, 20, 10, 20], [0, 48, 0, 6]]);
    const raw = pyramidLevel(dem, 1);
    const rawCopy = raw.elevations.slice();
    const a = filledLevel(dem, 1);
    expect(a.filled).toBe(25);
    expect(nanCount(a.dem.elevations)).toBe(nanCount(rawCopy) - 25);
    expect(Array.from(pyramidLevel(dem, 1).elevations)).toEqual(Array.from(rawCopy));
    const b = filledLevel(dem, 1, 'all');
    expect(nanCount(b.dem.elevations)).toBe(0);
    expect(dem.notices).toEqual([]);
    // A level without voids is returned as it is.
    const solid = planeWithHoles(8, 8, []);
    expect(filledLevel(solid, 0).dem).toBe(solid);
  });
});
