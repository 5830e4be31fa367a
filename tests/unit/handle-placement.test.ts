import { describe, expect, it } from 'vitest';
import type { ControlPoint, HandleKind, Vec3 } from '../../src/core/handle';
import { DEFAULT_PARAMS, type DeformationParams } from '../../src/core/deformation/params';
import { displacementAt, radialField } from '../../src/core/deformation/reference';
import { deformedControlPoints, deformedPoint, placeControlPoint, preimageOf } from '../../src/core/handle-placement';

const cp = (kind: HandleKind, p: Vec3, q: Vec3, radius = 0, strength = 0): ControlPoint => ({ kind, p, q, radius, strength });
const dist = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** A seeded generator, so a failure can be replayed. */
function rng(seed: number): () => number {
  let s = seed >>> 0;
  return () => { s = (s * 1664525 + 1013904223) >>> 0; return s / 2 ** 32; };
}

// A moved point handle, an unmoved counterweight, a radial handle whose disc covers part of the scene, a raised
// vertical handle: every kind and every term of the deformation.
const scene: ControlPoint[] = [
  cp('point', [0, 0, 1200], [1500, 300, 1250]),
  cp('point', [-6000, 2000, 900], [-6000, 2000, 900]),
  cp('radial', [3500, -2500, 1000], [3500, -2500, 1000], 4000, 0.6),
  cp('vertical', [-2000, -3000, 800], [-2000, -3000, 1300]),
];

const configs: Array<[string, DeformationParams]> = [
  ['IDW', { ...DEFAULT_PARAMS }],
  ['IDW with an influence radius', { ...DEFAULT_PARAMS, influenceRadius: 9000 }],
  ['MLS', { ...DEFAULT_PARAMS, method: 'mls' }],
  ['MLS with an influence radius', { ...DEFAULT_PARAMS, method: 'mls', influenceRadius: 9000 }],
  ['IDW, t = 3', { ...DEFAULT_PARAMS, exponent: 3 }],
];

/** Terrain points spread over the scene (some inside the radial disc), as undeformed (x, y, elevation). */
function terrainPoints(n: number, seed: number): Vec3[] {
  const r = rng(seed);
  return Array.from({ length: n }, () => [(r() - 0.5) * 16000, (r() - 0.5) * 16000, 600 + r() * 1200] as Vec3);
}

describe('deformedControlPoints', () => {
  it('is q for point handles outside every radial disc, and p + d(p) in general', () => {
    const at = deformedControlPoints(scene, DEFAULT_PARAMS);
    expect(at[0]).toEqual(scene[0].q);
    expect(at[1]).toEqual(scene[1].q);
    // The radial handle's centre: its own field vanishes there.
    const d2 = displacementAt(scene[2].p, scene, DEFAULT_PARAMS);
    expect(at[2]).toEqual([scene[2].p[0] + d2[0], scene[2].p[1] + d2[1], scene[2].p[2] + d2[2]]);
    // The vertical handle: at its q's height, but moved sideways with the others' horizontal displacement.
    expect(at[3][2]).toBe(scene[3].q[2]);
    expect(Math.hypot(at[3][0] - scene[3].q[0], at[3][1] - scene[3].q[1])).toBeGreaterThan(100);
  });

  it('adds the radial push to a point handle inside the disc', () => {
    const inside = cp('point', [4500, -2000, 1000], [4600, -2000, 1000]);
    const cps = [...scene, inside];
    const [rx, ry] = radialField(inside.p, scene[2]);
    expect(Math.hypot(rx, ry)).toBeGreaterThan(100);
    const at = deformedControlPoints(cps, DEFAULT_PARAMS)[4];
    expect(dist(at, [inside.q[0] + rx, inside.q[1] + ry, inside.q[2]])).toBeLessThan(1e-9);
  });
});

describe('preimageOf', () => {
  it('is the identity without handles', () => {
    expect(preimageOf([1, 2, 3], [], DEFAULT_PARAMS)).toEqual({ p: [1, 2, 3], miss: 0 });
  });

  for (const [name, params] of configs) {
    it(`inverts the deformation (${name})`, () => {
      for (const v of terrainPoints(40, 7)) {
        const x = deformedPoint(v, scene, params);
        // From x itself (no pick to start from) and from a start near the answer.
        for (const start of [x, [v[0] + 3, v[1] - 2, v[2] + 1] as Vec3]) {
          const { p, miss } = preimageOf(x, scene, params, start);
          expect(dist(deformedPoint(p, scene, params), x), `${name}: image of the pre-image of ${x}`).toBeLessThan(1e-6);
          expect(miss).toBeCloseTo(dist(deformedPoint(p, scene, params), x), 12);
          expect(dist(p, v), `${name}: the pre-image of ${x}`).toBeLessThan(1e-3);
        }
      }
    });
  }
});

describe('placeControlPoint', () => {
  for (const [name, params] of configs) {
    it(`a new handle of any kind leaves the clicked point where it was (${name})`, () => {
      for (const [i, v] of terrainPoints(25, 11).entries()) {
        const x = deformedPoint(v, scene, params);
        for (const kind of ['point', 'vertical', 'radial'] as const) {
          const placed = placeControlPoint({ kind, radius: 2000, strength: 0.3 }, x, scene, params, v)!;
          expect(placed.fallback).toBe(false);
          expect(placed.miss).toBeLessThan(1e-6);
          const c = placed.handle;
          const all = [...scene, c];
          const label = `${name}, ${kind} handle at point ${i}`;
          expect(dist(c.p, v), `${label}: p is the pre-image`).toBeLessThan(1e-3);
          expect(dist(deformedPoint(c.p, all, params), x), `${label}: the terrain at p stays at x`).toBeLessThan(1e-6);
          // And that is where its glyph goes.
          expect(dist(deformedControlPoints(all, params)[all.length - 1], x), `${label}: glyph`).toBeLessThan(1e-6);
          if (kind === 'vertical') { expect(c.q[0]).toBe(c.p[0]); expect(c.q[1]).toBe(c.p[1]); }
          if (kind === 'radial') { expect(c.radius).toBe(2000); expect(c.strength).toBe(0.3); } else expect(c.radius).toBe(0);
        }
      }
    });
  }

  it('inside a radial disc, q leaves room for the radial push (q − p = x − p − ρ(p))', () => {
    const v: Vec3 = [4500, -2000, 1000];
    const x = deformedPoint(v, scene, DEFAULT_PARAMS);
    const c = placeControlPoint({ kind: 'point' }, x, scene, DEFAULT_PARAMS, v)!.handle;
    const [rx, ry] = radialField(c.p, scene[2]);
    expect(Math.hypot(rx, ry)).toBeGreaterThan(100);
    expect(Math.abs(c.q[0] - (x[0] - rx))).toBeLessThan(1e-6);
    expect(Math.abs(c.q[1] - (x[1] - ry))).toBeLessThan(1e-6);
    expect(Math.abs(c.q[2] - x[2])).toBeLessThan(1e-6);
  });

  it('a vertical handle on terrain moved sideways gets the pre-image, not the clicked x, y', () => {
    const v: Vec3 = [400, 200, 1100];
    const x = deformedPoint(v, scene, DEFAULT_PARAMS);
    expect(Math.hypot(x[0] - v[0], x[1] - v[1])).toBeGreaterThan(1000);
    const c = placeControlPoint({ kind: 'vertical' }, x, scene, DEFAULT_PARAMS, x)!.handle;
    expect(dist(c.p, v)).toBeLessThan(1e-3);
    expect(c.q[0]).toBe(c.p[0]);
    expect(c.q[1]).toBe(c.p[1]);
    expect(Math.abs(c.q[2] - x[2])).toBeLessThan(1e-6);
  });

  it('without handles, p = q = the clicked point', () => {
    const c = placeControlPoint({ kind: 'point' }, [10, 20, 30], [], DEFAULT_PARAMS)!.handle;
    expect(c.p).toEqual([10, 20, 30]);
    expect(c.q).toEqual([10, 20, 30]);
  });

  it('with fold prevention (the radial pushes act where the steps took the point), still through displacementAt', () => {
    const params: DeformationParams = { ...DEFAULT_PARAMS, preventFolds: true };
    const strong = scene.map((c) => (c.kind === 'radial' ? { ...c, strength: 0.9 } : c));
    const r = rng(3);
    // Points inside the strong radial disc, and some anywhere.
    const inside = Array.from({ length: 6 }, () => {
      const a = r() * 2 * Math.PI, d = (0.2 + 0.6 * r()) * 4000;
      return [3500 + d * Math.cos(a), -2500 + d * Math.sin(a), 1000] as Vec3;
    });
    for (const [i, v] of [...inside, ...terrainPoints(4, 5)].entries()) {
      const x = deformedPoint(v, strong, params);
      for (const kind of ['point', 'vertical', 'radial'] as const) {
        const c = placeControlPoint({ kind, radius: 1500, strength: 0.3 }, x, strong, params, v)!.handle;
        expect(dist(deformedPoint(c.p, [...strong, c], params), x), `${kind} handle at point ${i}`).toBeLessThan(1e-6);
      }
    }
  });
});

describe('when Newton does not get there (folded scenes, nodata)', () => {
  /** Six handles dragged up to 4.5 km each way across a 12 km square (one radial): much of the terrain folds, so a
   *  clicked point can have several pre-images and Newton from the clicked point often ends on none of them. */
  function foldedScene(r: () => number): ControlPoint[] {
    return Array.from({ length: 6 }, (_, k) => {
      const p: Vec3 = [(r() - 0.5) * 12000, (r() - 0.5) * 12000, 800 + r() * 800];
      if (k === 5) return cp('radial', p, p, 3000, 0.6);
      return cp('point', p, [p[0] + (r() - 0.5) * 9000, p[1] + (r() - 0.5) * 9000, p[2] + (r() - 0.5) * 300]);
    });
  }

  for (const [name, params] of [configs[0], configs[3]]) {
    it(`preimageOf says how far its answer misses (${name})`, () => {
      const r = rng(5);
      let missed = 0;
      for (let i = 0; i < 200; i++) {
        const scene6 = foldedScene(r);
        const v: Vec3 = [(r() - 0.5) * 16000, (r() - 0.5) * 16000, 600 + r() * 1200];
        const x = deformedPoint(v, scene6, params);
        const { p, miss } = preimageOf(x, scene6, params, x);
        const actual = dist(deformedPoint(p, scene6, params), x);
        expect(Math.abs(miss - actual), `case ${i}`).toBeLessThan(1e-9 + 1e-12 * actual);
        if (miss > 1e-3) missed++;
      }
      // The seeded scenes do contain such cases (else this test would show nothing).
      expect(missed).toBeGreaterThan(0);
    });

    it(`a new handle is exact or falls back to the picked point dragged to the click, never a silent miss (${name})`, () => {
      const r = rng(5);
      let fallbacks = 0;
      for (let i = 0; i < 200; i++) {
        const scene6 = foldedScene(r);
        const v: Vec3 = [(r() - 0.5) * 16000, (r() - 0.5) * 16000, 600 + r() * 1200];
        const x = deformedPoint(v, scene6, params);
        // The pick's pre-image on the mesh: within a cell (here 30 m) of the true one.
        const start: Vec3 = [v[0] + 12, v[1] - 9, v[2] + 2];
        for (const [s, maxShift] of [[x, Infinity], [start, 45]] as const) {
          const placed = placeControlPoint({ kind: 'point' }, x, scene6, params, s, maxShift)!;
          const c = placed.handle;
          expect(c.p.every(Number.isFinite) && c.q.every(Number.isFinite)).toBe(true);
          const actual = dist(deformedPoint(c.p, [...scene6, c], params), x);
          expect(Math.abs(placed.miss - actual)).toBeLessThan(1e-9 + 1e-12 * actual);
          if (placed.fallback) {
            fallbacks++;
            expect(c.p).toEqual(s);
            expect(c.q).toEqual(x);
          } else {
            expect(actual, `case ${i}`).toBeLessThan(1e-6);
            expect(dist(c.p, s)).toBeLessThanOrEqual(maxShift);
          }
        }
      }
      expect(fallbacks).toBeGreaterThan(0);
    });
  }

  it('no handle on nodata: a point or start that is not finite gives null, never NaN', () => {
    for (const params of [DEFAULT_PARAMS, { ...DEFAULT_PARAMS, preventFolds: true }]) {
      expect(placeControlPoint({ kind: 'point' }, [0, 0, NaN], scene, params)).toBeNull();
      expect(placeControlPoint({ kind: 'vertical' }, [100, 0, 900], scene, params, [100, 0, NaN])).toBeNull();
      expect(placeControlPoint({ kind: 'radial', radius: 100, strength: 0.3 }, [NaN, 0, 900], [], params)).toBeNull();
      const pre = preimageOf([0, 0, NaN], scene, params);
      expect(pre.miss).toBe(Infinity);
    }
  });

  it('a start whose image is not finite (NaN elevation) does not turn into a NaN pre-image', () => {
    const { p, miss } = preimageOf([0, 0, 1000], scene, DEFAULT_PARAMS, [0, 0, NaN]);
    expect(miss).toBe(Infinity);
    expect(p.slice(0, 2)).toEqual([0, 0]);
  });
});

describe('many handles with Prevent folds', () => {
  it('deformedControlPoints builds the fold-free plan once: 500 handles in well under the 12.8 s it took per point', () => {
    const r = rng(500);
    const cps: ControlPoint[] = Array.from({ length: 500 }, (_, i) => {
      const p: Vec3 = [(r() - 0.5) * 40000, (r() - 0.5) * 40000, 500 + r() * 1000];
      const kind: HandleKind = i % 10 === 0 ? 'vertical' : i % 7 === 0 ? 'radial' : 'point';
      const q: Vec3 = kind === 'vertical' ? [p[0], p[1], p[2] + 100] : [p[0] + (r() - 0.5) * 600, p[1] + (r() - 0.5) * 600, p[2]];
      return cp(kind, p, q, kind === 'radial' ? 1000 : 0, kind === 'radial' ? 0.3 : 0);
    });
    const params: DeformationParams = { ...DEFAULT_PARAMS, preventFolds: true };
    const t = performance.now();
    const at = deformedControlPoints(cps, params);
    expect(performance.now() - t).toBeLessThan(3000);
    // The same positions as displacementAt per point (checked on a few: that is the slow way).
    for (const i of [0, 7, 123, 499]) {
      const d = displacementAt(cps[i].p, cps, params);
      expect(dist(at[i], [cps[i].p[0] + d[0], cps[i].p[1] + d[1], cps[i].p[2] + d[2]])).toBeLessThan(1e-9);
    }
  });
});
