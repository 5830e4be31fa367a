import './readers/worker-shim';
/** The fast path (deformGrid: WASM SIMD kernel, float32) against the float64 reference, on a real DEM. */
import { describe, it, expect, beforeAll } from 'vitest';
import { readFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { readDem } from '../../src/core/readers';
import type { Dem } from '../../src/core/dem';
import { modelSpaceFor } from '../../src/core/model-space';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { deformGrid, deformGridReference, kernelAvailable, type Displacement, type GridPoints } from '../../src/core/deformation/index';
import { deformGridParallel } from '../../src/node/parallel-deform';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ControlPoint, HandleKind } from '../../src/core/handle';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const FUJI = fileURLToPath(new URL('../../../shared/data/samples/fuji_srtm1_cog.tif', import.meta.url));

/** A 203 × 157 crop (widths that are not multiples of the kernel's blocks) of the Fuji DEM, with its own georef. */
function crop(dem: Dem, c0: number, r0: number, w: number, h: number): Dem {
  const el = new Float32Array(w * h);
  for (let r = 0; r < h; r++) el.set(dem.elevations.subarray((r0 + r) * dem.width + c0, (r0 + r) * dem.width + c0 + w), r * w);
  const t = dem.georef.transform;
  return { ...dem, width: w, height: h, elevations: el,
    georef: { ...dem.georef, transform: [t[0] + c0 * t[1] + r0 * t[2], t[1], t[2], t[3] + c0 * t[4] + r0 * t[5], t[4], t[5]] } };
}

function rng(seed: number) {
  let s = seed;
  return () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
}

/** Random handles on the terrain: positions inside the grid, elevations from the DEM, drags up to ±300 m. */
function randomHandles(g: GridPoints, n: number, seed: number, kinds: HandleKind[]): ControlPoint[] {
  const rnd = rng(seed), a = g.transform, out: ControlPoint[] = [];
  for (let i = 0; i < n; i++) {
    const col = rnd() * (g.width - 1), row = rnd() * (g.height - 1);
    const z = g.elevations[Math.round(row) * g.width + Math.round(col)];
    const p: [number, number, number] = [a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], z === z ? z : 500];
    const kind = kinds[i % kinds.length];
    const moved = i % 4 !== 0; // every fourth one a counterweight
    const q: [number, number, number] = [...p];
    if (moved) {
      if (kind !== 'vertical') { q[0] += (rnd() - 0.5) * 600; q[1] += (rnd() - 0.5) * 600; }
      q[2] += (rnd() - 0.5) * 600;
    }
    out.push({ kind, p, q, radius: kind === 'radial' ? 300 + rnd() * 1500 : 0, strength: kind === 'radial' ? (rnd() - 0.5) * 1.8 : 0 });
  }
  return out;
}

function compare(fast: Displacement, ref: Displacement): { maxDiff: number; maxDisp: number; nanMismatch: number } {
  let maxDiff = 0, maxDisp = 0, nanMismatch = 0;
  for (const k of ['dx', 'dy', 'dz'] as const) {
    for (let i = 0; i < ref[k].length; i++) {
      const a = fast[k][i], b = ref[k][i];
      if ((a !== a) !== (b !== b)) { nanMismatch++; continue; }
      if (b !== b) continue;
      maxDiff = Math.max(maxDiff, Math.abs(a - b));
      maxDisp = Math.max(maxDisp, Math.abs(b));
    }
  }
  return { maxDiff, maxDisp, nanMismatch };
}

let dem: Dem;
let grid: GridPoints;

beforeAll(async () => {
  const full = await readDem(new Uint8Array(readFileSync(FUJI)), { name: 'fuji_srtm1_cog.tif' });
  // Around the summit (NaN handling has its own test below).
  dem = crop(full, 700, 600, 203, 157);
  grid = gridPointsFor(dem, modelSpaceFor(dem));
});

describe('deformGrid (fast path) against the reference on a real DEM crop', () => {
  it('runs the WASM kernel here (Node has WASM SIMD)', () => {
    expect(kernelAvailable()).toBe(true);
  });

  const ALL: HandleKind[] = ['point', 'point', 'vertical', 'radial', 'point'];
  const cases: [string, DeformationParams, HandleKind[]][] = [];
  for (const method of ['idw', 'mls'] as const) {
    for (const [exponent, alpha] of [[2, 1], [1.5, 0.75], [3, 1.5]]) {
      for (const influenceRadius of [null, 2500]) cases.push([`${method} t=${exponent} α=${alpha} R=${influenceRadius}`, { method, exponent, alpha, influenceRadius }, ALL]);
    }
  }
  // t = 2, α = 1, no radius: the kernel's two-pass MLS path, with and without vertical handles.
  cases.push(['mls t=2 α=1 R=null, point and radial handles only', { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null }, ['point', 'radial', 'point']]);
  cases.push(['idw t=2 R=null, point handles only', { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }, ['point']]);
  it.each(cases)('%s: max |fast − reference| ≤ 1e-3 m and ≤ 1e-3 × max displacement', (_name, params, kinds) => {
    const cps = randomHandles(grid, 40, 7 + params.exponent * 10 + (params.influenceRadius ? 1 : 0) + kinds.length, kinds);
    const ref = deformGridReference(grid, cps, params);
    const fast = deformGrid(grid, cps, params);
    const { maxDiff, maxDisp, nanMismatch } = compare(fast, ref);
    expect(nanMismatch).toBe(0);
    expect(maxDisp).toBeGreaterThan(50);
    expect(maxDiff).toBeLessThanOrEqual(1e-3);
    expect(maxDiff).toBeLessThanOrEqual(1e-3 * maxDisp);
  });

  // More horizontal handles than the wrapper precomputes origin tables for (256): the kernel recomputes the moments
  // about each block's origin instead.
  it.each(['idw', 'mls'] as const)('%s with 340 handles, 272 of them horizontal (MLS without origin tables) matches the reference', (method) => {
    const params: DeformationParams = { method, exponent: 2, alpha: 1, influenceRadius: null };
    const cps = randomHandles(grid, 340, 41, ALL);
    const { maxDiff, maxDisp, nanMismatch } = compare(deformGrid(grid, cps, params), deformGridReference(grid, cps, params));
    expect(nanMismatch).toBe(0);
    expect(maxDisp).toBeGreaterThan(50);
    expect(maxDiff).toBeLessThanOrEqual(1e-3);
  });

  it('gives exactly q − p at a grid point that coincides with a handle, and NaN where the elevation is NaN', () => {
    const el = new Float32Array(grid.elevations);
    el[5 * grid.width + 9] = NaN; el[100 * grid.width + 202] = NaN;
    const g: GridPoints = { ...grid, elevations: el };
    const a = g.transform, col = 50, row = 40, i = row * g.width + col;
    const p: [number, number, number] = [a[0] + col * a[1], a[3] + row * a[5], el[i]];
    const cps: ControlPoint[] = [{ kind: 'point', p, q: [p[0] + 123.25, p[1] - 77.5, p[2] + 40.125], radius: 0, strength: 0 },
      ...randomHandles(g, 10, 99, ['point'])];
    for (const method of ['idw', 'mls'] as const) {
      const d = deformGrid(g, cps, { method, exponent: 2, alpha: 1, influenceRadius: null });
      expect([d.dx[i], d.dy[i], d.dz[i]]).toEqual([Math.fround(123.25), Math.fround(-77.5), Math.fround(40.125)]);
      for (const j of [5 * g.width + 9, 100 * g.width + 202]) {
        expect(Number.isNaN(d.dx[j]) && Number.isNaN(d.dy[j]) && Number.isNaN(d.dz[j])).toBe(true);
      }
      expect(compare(d, deformGridReference(g, cps, { method, exponent: 2, alpha: 1, influenceRadius: null })).maxDiff).toBeLessThan(1e-3);
    }
  });

  it('is zero with no handles (NaN stays NaN), and falls back to the reference for a rotated grid', () => {
    const none = deformGrid(grid, [], { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null });
    expect(none.dx.every((v) => v === 0) && none.dz.every((v) => v === 0)).toBe(true);
    const small: GridPoints = { width: 20, height: 15, elevations: grid.elevations.subarray(0, 300), transform: [-300, 28, 5, 200, 3, -30] };
    const cps = randomHandles(small, 6, 3, ['point', 'radial']);
    const p: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null };
    expect(compare(deformGrid(small, cps, p), deformGridReference(small, cps, p)).maxDiff).toBe(0);
  });
});

describe('deformGridParallel', () => {
  it('matches deformGrid (here, under vitest, without a bundled worker it runs on this thread)', async () => {
    const cps = randomHandles(grid, 20, 5, ['point', 'vertical', 'radial']);
    const p: DeformationParams = { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null };
    const a = await deformGridParallel(grid, cps, p, 2), b = deformGrid(grid, cps, p);
    expect(compare(a, b).maxDiff).toBe(0);
  });
});

describe('the committed kernel', () => {
  it('is what wasm/deform.ts compiles to (npm run build:wasm regenerates it)', () => {
    const out = execFileSync(process.execPath, ['scripts/build-wasm.mjs', '--check'], { cwd: repo, encoding: 'utf8' });
    expect(out).toMatch(/up to date/);
  }, 180_000);
});

describe('the fast path where float32 sums overflow or cancel (high α)', () => {
  it('MLS with α of 4–10, with and without a radius of hundreds of km: finite, and equal to the reference (were NaN, or metres off)', () => {
    const w = 120, h = 100, cell = 200;
    const g: GridPoints = { width: w, height: h, elevations: new Float32Array(w * h).fill(1000),
      transform: [-((w - 1) / 2) * cell, cell, 0, ((h - 1) / 2) * cell, 0, -cell] };
    let s = 7;
    const rnd = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
    const cps: ControlPoint[] = [];
    for (let i = 0; i < 12; i++) {
      const x = (rnd() - 0.5) * 20000, y = (rnd() - 0.5) * 16000;
      cps.push({ kind: 'point', p: [x, y, 1000], q: [x + (rnd() - 0.5) * 2000, y + (rnd() - 0.5) * 2000, 1000], radius: 0, strength: 0 });
    }
    for (const [alpha, R] of [[4, null], [5, null], [5, 1e6], [10, 1e5], [10, 1e6]] as const) {
      const params = { method: 'mls' as const, exponent: 2, alpha, influenceRadius: R };
      const d = deformGrid(g, cps, params), ref = deformGridReference(g, cps, params);
      let worst = 0;
      for (let i = 0; i < d.dx.length; i++) {
        expect(Number.isFinite(d.dx[i]) && Number.isFinite(d.dy[i])).toBe(true);
        worst = Math.max(worst, Math.abs(d.dx[i] - ref.dx[i]), Math.abs(d.dy[i] - ref.dy[i]));
      }
      expect(worst, `α ${alpha}, R ${R}`).toBeLessThan(1e-2);
    }
  });
});
