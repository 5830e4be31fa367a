/**
 * Continuity of the deformation across every influence-radius boundary (docs/deformation.md, "Rigid MLS with an
 * influence radius"). The field must not jump where a handle leaves reach: across a reach boundary the change of
 * the displacement over a short step h may be no larger than the gradient on either side allows.
 */
import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { displacementAt } from '../../src/core/deformation/reference';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ControlPoint, Vec3 } from '../../src/core/handle';

const dist = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** Random 2–8 point handles in a 12 km square, at one elevation (so the 3D and 2D reach boundaries coincide), most
 *  dragged up to 1 km, some unmoved (counterweights). */
const handles = fc.array(fc.record({
  x: fc.double({ min: -6000, max: 6000, noNaN: true }), y: fc.double({ min: -6000, max: 6000, noNaN: true }),
  dx: fc.double({ min: -1000, max: 1000, noNaN: true }), dy: fc.double({ min: -1000, max: 1000, noNaN: true }),
  dz: fc.double({ min: -300, max: 300, noNaN: true }), moved: fc.boolean(),
}), { minLength: 2, maxLength: 8 }).map((hs) => hs.map(({ x, y, dx, dy, dz, moved }): ControlPoint => ({
  kind: 'point', p: [x, y, 1000], q: moved ? [x + dx, y + dy, 1000 + dz] : [x, y, 1000], radius: 0, strength: 0,
})));

const params = fc.record({
  method: fc.constantFrom('idw' as const, 'mls' as const),
  exponent: fc.constantFrom(1.5, 2, 3),
  alpha: fc.constantFrom(0.75, 1, 1.5, 3),
  influenceRadius: fc.double({ min: 800, max: 6000, noNaN: true }),
});

describe('the deformation is continuous across reach boundaries', () => {
  it('property: 2–8 handles, random reaches: no jump across any handle\'s boundary', () => {
    fc.assert(fc.property(handles, params, fc.double({ min: 0, max: 2 * Math.PI, noNaN: true }), fc.nat(7),
      (cps, prm: DeformationParams, phi, pick) => {
        const c = cps[pick % cps.length];
        const R = prm.influenceRadius!;
        const h = 1e-3;
        const ux = Math.cos(phi), uy = Math.sin(phi);
        // Points at distances R − 3h/2 … R + 3h/2 from the handle along one ray: the middle step crosses the boundary.
        const at = (s: number): Vec3 => [c.p[0] + (R + s * h) * ux, c.p[1] + (R + s * h) * uy, 1000];
        // Skip rays that pass within 1 m of another handle's boundary or of a handle (two boundaries in one step).
        const mid = at(0);
        if (cps.some((o) => o !== c && (Math.abs(dist(mid, o.p) - R) < 1 || dist(mid, o.p) < 1))) return;
        const d = [-1.5, -0.5, 0.5, 1.5].map((s) => displacementAt(at(s), cps, prm));
        const step = (i: number) => dist(d[i], d[i + 1]);
        const across = step(1), beside = Math.max(step(0), step(2));
        // A continuous field changes by about its gradient × h on each of three neighbouring steps; a tear changes by
        // metres across the boundary alone. (1e-9 m: float64 rounding of displacements of ~1 km.)
        expect(across, `jump across the reach of handle at (${c.p[0].toFixed(0)}, ${c.p[1].toFixed(0)}), R = ${R.toFixed(0)}`)
          .toBeLessThanOrEqual(4 * beside + 1e-9);
      }), { numRuns: 1500, seed: 20261217 });
  });

  it('the issue\'s case: two handles 3.6 km apart, reach 3 km, one dragged 600 m: Lipschitz < 1 on a 30 m grid', () => {
    const cps: ControlPoint[] = [
      { kind: 'point', p: [0, 0, 1000], q: [0, 600, 1000], radius: 0, strength: 0 },
      { kind: 'point', p: [3600, 0, 1000], q: [3600, 0, 1000], radius: 0, strength: 0 },
    ];
    for (const method of ['mls', 'idw'] as const) {
      const prm: DeformationParams = { method, exponent: 2, alpha: 1, influenceRadius: 3000 };
      let L = 0;
      // A 30 m grid over the strip between the handles and beyond either reach.
      for (let y = -3300; y <= 3300; y += 30) {
        let prev: Vec3 | null = null;
        for (let x = -3300; x <= 6900; x += 30) {
          const d = displacementAt([x, y, 1000], cps, prm);
          if (prev) L = Math.max(L, dist(d, prev) / 30);
          prev = d;
        }
      }
      expect(L, method).toBeLessThan(1);
    }
  });
});

describe('rigid MLS at the highest α the UI allows', () => {
  it('a rigid turn of the handles moves a point 50 m from one of them rigidly at α = 10 (no cancellation noise)', () => {
    // Far from the model-space origin, so that float64 rounds the handles' centroids (at 0 it would not).
    const ox = -12881.633, oy = 8690.808, t = (20 * Math.PI) / 180, cx = ox + 1200, cy = oy - 800;
    const turn = (x: number, y: number): Vec3 =>
      [cx + Math.cos(t) * (x - cx) - Math.sin(t) * (y - cy), cy + Math.sin(t) * (x - cx) + Math.cos(t) * (y - cy), 1000];
    const cps: ControlPoint[] = [[0, 0], [5000, 1000], [-2000, 4500]].map(([x, y]) => ({ kind: 'point', p: [ox + x, oy + y, 1000], q: turn(ox + x, oy + y), radius: 0, strength: 0 }));
    // From 7 m to 1.4 km from the nearest handle: where the others' weights fall to the last bits of the strongest's.
    for (const [x, y] of [[7, 3], [50, 0], [400, -300], [700, 500], [-900, 1100], [1000, 0], [4100, 1300], [-1500, 3800]]) {
      const v: Vec3 = [ox + x, oy + y, 1000];
      const d = displacementAt(v, cps, { method: 'mls', exponent: 2, alpha: 10, influenceRadius: null });
      const r = turn(v[0], v[1]);
      expect(Math.hypot(v[0] + d[0] - r[0], v[1] + d[1] - r[1])).toBeLessThan(1e-6);
    }
  });
});
