/**
 * The picking surface (src/render/deformed-surface.ts) in Node: its block walk finds the same first hit as testing
 * every triangle, on a folded, holed, deformed synthetic grid, and the pre-image is the barycentric combination of
 * the original vertices.
 */
import { test, expect } from '@playwright/test';
import { DeformedSurface, type SurfaceGrid } from '../../src/render/deformed-surface';
import type { Vec3 } from '../../src/core/handle';

function grid(width: number, height: number): { g: SurfaceGrid; disp: Float32Array } {
  const elevations = new Float32Array(width * height);
  const disp = new Float32Array(width * height * 4);
  for (let r = 0; r < height; r++) {
    for (let c = 0; c < width; c++) {
      const i = r * width + c;
      elevations[i] = 300 * Math.sin(c / 9) * Math.cos(r / 7) + 2 * c;
      if ((c - 40) ** 2 + (r - 30) ** 2 < 25) elevations[i] = NaN; // a hole
      // A bump that folds: a horizontal push that overtakes itself near column 60.
      disp[i * 4] = 25 * Math.exp(-(((c - 60) / 4) ** 2));
      disp[i * 4 + 1] = -8 * Math.sin(r / 5);
      disp[i * 4 + 2] = 150 * Math.exp(-(((c - 20) ** 2 + (r - 50) ** 2) / 60));
      disp[i * 4 + 3] = 1;
    }
  }
  // North-up, 10 m cells, origin at the centre.
  return { g: { width, height, transform: [-width * 5, 10, 0, height * 5, 0, -10], elevations }, disp };
}

/** First hit by testing every triangle (the mesh's triangulation), for comparison. */
function bruteForce(s: DeformedSurface, o: Vec3, d: Vec3): number | null {
  const { width, height } = s.grid;
  const P = s.positions;
  let best: number | null = null;
  const tri = (i0: number, i1: number, i2: number) => {
    const a = [P[i0 * 3], P[i0 * 3 + 1], P[i0 * 3 + 2]], b = [P[i1 * 3], P[i1 * 3 + 1], P[i1 * 3 + 2]], c = [P[i2 * 3], P[i2 * 3 + 1], P[i2 * 3 + 2]];
    if ([...a, ...b, ...c].some((x) => x !== x)) return;
    const e1 = b.map((x, k) => x - a[k]), e2 = c.map((x, k) => x - a[k]);
    const p = [d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]];
    const det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (det === 0) return;
    const sv = o.map((x, k) => x - a[k]);
    const u = (sv[0] * p[0] + sv[1] * p[1] + sv[2] * p[2]) / det;
    const q = [sv[1] * e1[2] - sv[2] * e1[1], sv[2] * e1[0] - sv[0] * e1[2], sv[0] * e1[1] - sv[1] * e1[0]];
    const v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    const t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 0 && (best === null || t < best)) best = t;
  };
  for (let r = 0; r < height - 1; r++) {
    for (let c = 0; c < width - 1; c++) {
      const A = r * width + c;
      tri(A, A + 1, A + width);
      tri(A + 1, A + width + 1, A + width);
    }
  }
  return best;
}

test('the block walk finds the first hit that testing every triangle finds', () => {
  const { g, disp } = grid(97, 83);
  const s = new DeformedSurface(g, disp);
  let seed = 7;
  const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };
  let hits = 0;
  for (let k = 0; k < 120; k++) {
    // Oblique rays from above, aimed at random points of the grid's extent.
    const target: Vec3 = [(rnd() - 0.5) * 970, (rnd() - 0.5) * 830, 0];
    const o: Vec3 = [target[0] + (rnd() - 0.5) * 3000, target[1] + (rnd() - 0.5) * 3000, 1500 + rnd() * 1500];
    const d: Vec3 = [target[0] - o[0], target[1] - o[1], target[2] - o[2]];
    const expected = bruteForce(s, o, d);
    const hit = s.raycast(o, d);
    expect(hit === null, `ray ${k}`).toBe(expected === null);
    if (hit && expected !== null) {
      hits++;
      expect(Math.abs(hit.t - expected), `ray ${k}`).toBeLessThan(1e-9 * Math.max(1, expected));
    }
  }
  expect(hits).toBeGreaterThan(60);
});

test('the pre-image is the same barycentric combination of the original vertices', () => {
  const { g, disp } = grid(97, 83);
  const s = new DeformedSurface(g, disp);
  // Straight down onto the middle of cell (20, 50) moved up by the bump: the hit's grid position maps back to it.
  const a = g.transform;
  const c = 20.3, r = 50.6;
  const i = Math.floor(r) * g.width + Math.floor(c);
  const above: Vec3 = [a[0] + c * a[1] + disp[i * 4], a[3] + r * a[5] + disp[i * 4 + 1], 5000];
  const hit = s.raycast(above, [0, 0, -1])!;
  expect(hit).not.toBeNull();
  // The pre-image lies on the undeformed grid at the hit's fractional (col, row), with the interpolated elevation.
  expect(hit.preimage[0]).toBeCloseTo(a[0] + hit.grid[0] * a[1], 6);
  expect(hit.preimage[1]).toBeCloseTo(a[3] + hit.grid[1] * a[5], 6);
  expect(Math.abs(hit.grid[0] - c)).toBeLessThan(1);
  expect(Math.abs(hit.grid[1] - r)).toBeLessThan(1);
  // The bump lifts the point well above its pre-image.
  expect(hit.point[2] - hit.preimage[2]).toBeGreaterThan(100);
  // A ray into the hole, straight down, passes through.
  const hole = s.raycast([a[0] + 40 * a[1], a[3] + 30 * a[5], 5000], [0, 0, -1]);
  expect(hole).toBeNull();
});
