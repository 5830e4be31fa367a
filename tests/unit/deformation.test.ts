/** Properties of the reference definition (src/core/deformation/reference.ts, docs/deformation.md). */
import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { displacementAt, radialField } from '../../src/core/deformation/reference';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ControlPoint, HandleKind, Vec3 } from '../../src/core/handle';

const IDW: DeformationParams = { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null };
const MLS: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null };

const coord = fc.double({ min: -5000, max: 5000, noNaN: true });
const elev = fc.double({ min: 0, max: 3000, noNaN: true });
const drag = fc.double({ min: -500, max: 500, noNaN: true });
const vec3 = fc.tuple(coord, coord, elev) as fc.Arbitrary<Vec3>;

/** A handle; `moved` = false gives a counterweight (q = p). Vertical handles keep q's x, y = p's (as toControlPoint). */
const handle = (kinds: HandleKind[] = ['point', 'vertical', 'radial']): fc.Arbitrary<ControlPoint> =>
  fc.record({ kind: fc.constantFrom(...kinds), p: vec3, d: fc.tuple(drag, drag, drag), moved: fc.boolean(),
    radius: fc.double({ min: 200, max: 3000, noNaN: true }), strength: fc.double({ min: -0.9, max: 0.9, noNaN: true }) })
    .map(({ kind, p, d, moved, radius, strength }) => {
      const q: Vec3 = moved ? [p[0] + (kind === 'vertical' ? 0 : d[0]), p[1] + (kind === 'vertical' ? 0 : d[1]), p[2] + d[2]] : [...p];
      return { kind, p, q, radius: kind === 'radial' ? radius : 0, strength: kind === 'radial' ? strength : 0 };
    });

/** 2 to n handles in distinct cells of a 1 km lattice (jittered by ±300 m), so at least 400 m apart horizontally. */
const spreadHandles = (n: number, kinds?: HandleKind[]) =>
  fc.uniqueArray(fc.tuple(fc.integer({ min: 0, max: 99 }), handle(kinds), fc.double({ min: -300, max: 300, noNaN: true }), fc.double({ min: -300, max: 300, noNaN: true })),
    { minLength: 2, maxLength: n, selector: (t) => t[0] })
    .map((cells) => cells.map(([cell, c, jx, jy]) => {
      const x = ((cell % 10) - 4.5) * 1000 + jx, y = (Math.floor(cell / 10) - 4.5) * 1000 + jy;
      const ox = x - c.p[0], oy = y - c.p[1];
      return { ...c, p: [x, y, c.p[2]] as Vec3, q: [c.q[0] + ox, c.q[1] + oy, c.q[2]] as Vec3 };
    }));

const params = fc.record({
  method: fc.constantFrom('idw' as const, 'mls' as const),
  exponent: fc.constantFrom(1, 1.5, 2, 3),
  alpha: fc.constantFrom(0.75, 1, 1.5),
  influenceRadius: fc.constantFrom(null, 1500, 6000),
});

const norm = (d: Vec3) => Math.hypot(d[0], d[1], d[2]);

describe('reference deformation: interpolation', () => {
  it('v = pᵢ ⇒ v′ = qᵢ, IDW and MLS, with counterweights and every kind', () => {
    fc.assert(fc.property(spreadHandles(8), params, (cps, prm) => {
      for (const c of cps) {
        const d = displacementAt(c.p, cps, prm);
        expect(d[2]).toBe(c.q[2] - c.p[2]);
        // Radial fields add to the interpolated drag (a radial handle's own field is zero at its centre).
        let rx = 0, ry = 0;
        for (const r of cps) if (r.kind === 'radial') { const f = radialField(c.p, r); rx += f[0]; ry += f[1]; }
        if (c.kind !== 'vertical') {
          expect(d[0]).toBe(c.q[0] - c.p[0] + rx);
          expect(d[1]).toBe(c.q[1] - c.p[1] + ry);
        }
      }
    }), { numRuns: 200 });
  });

  it('interpolates through the weights too: 1 mm from a point handle the displacement is its drag', () => {
    fc.assert(fc.property(spreadHandles(8, ['point']), fc.constantFrom('idw' as const, 'mls' as const), (cps, method) => {
      const prm = { ...IDW, method };
      for (const c of cps) {
        const d = displacementAt([c.p[0] + 1e-3, c.p[1], c.p[2]], cps, prm);
        const tol = 1e-3 * Math.max(1, norm([c.q[0] - c.p[0], c.q[1] - c.p[1], c.q[2] - c.p[2]])) + 2e-3;
        expect(Math.abs(d[0] - (c.q[0] - c.p[0]))).toBeLessThan(tol);
        expect(Math.abs(d[1] - (c.q[1] - c.p[1]))).toBeLessThan(tol);
        expect(Math.abs(d[2] - (c.q[2] - c.p[2]))).toBeLessThan(tol);
      }
    }), { numRuns: 100 });
  });
});

describe('reference deformation: identity, counterweights, vertical handles', () => {
  it('is the identity when no handle moves (and no radial field acts)', () => {
    fc.assert(fc.property(fc.array(handle(['point', 'vertical']), { minLength: 1, maxLength: 10 }), vec3, params, (hs, v, prm) => {
      const cps = hs.map((c) => ({ ...c, q: [...c.p] as Vec3 }));
      const d = displacementAt(v, cps, prm);
      expect(norm(d)).toBeLessThan(1e-7);
    }), { numRuns: 200 });
  });

  it('an unmoved point handle added near a grid point reduces its displacement (IDW and MLS)', () => {
    fc.assert(fc.property(spreadHandles(6, ['point']), vec3, fc.constantFrom(IDW, MLS, { ...IDW, exponent: 3 }), (cps, v, prm) => {
      const before = displacementAt(v, cps, prm);
      fc.pre(norm(before) > 1e-3 && cps.every((c) => Math.hypot(c.p[0] - v[0], c.p[1] - v[1]) > 20));
      const counter: ControlPoint = { kind: 'point', p: [v[0] + 3, v[1] - 4, v[2]], q: [v[0] + 3, v[1] - 4, v[2]], radius: 0, strength: 0 };
      const after = displacementAt(v, [...cps, counter], prm);
      expect(norm(after)).toBeLessThan(norm(before));
      if (prm.method === 'idw') {
        // IDW: exactly the same direction, scaled by Σw / (Σw + w_new).
        const s = norm(after) / norm(before);
        for (let k = 0; k < 3; k++) expect(after[k]).toBeCloseTo(before[k] * s, 6);
      }
    }), { numRuns: 200 });
  });

  it('vertical handles leave x and y unchanged', () => {
    fc.assert(fc.property(fc.array(handle(['point', 'radial']), { minLength: 0, maxLength: 6 }), fc.array(handle(['vertical']), { minLength: 1, maxLength: 4 }), vec3, params,
      (others, verticals, v, prm) => {
        const onlyVertical = displacementAt(v, verticals, prm);
        expect(onlyVertical[0]).toBe(0);
        expect(onlyVertical[1]).toBe(0);
        const a = displacementAt(v, others, prm), b = displacementAt(v, [...others, ...verticals], prm);
        expect(b[0]).toBe(a[0]);
        expect(b[1]).toBe(a[1]);
      }), { numRuns: 200 });
  });
});

describe('reference deformation: influence radius', () => {
  it('leaves points beyond every radius fixed, exactly', () => {
    fc.assert(fc.property(fc.array(handle(), { minLength: 1, maxLength: 8 }), vec3, params, fc.double({ min: 100, max: 4000, noNaN: true }), (cps, v, prm, R) => {
      // Horizontal distances: MLS weighs by them, so "beyond" must hold in the plane.
      fc.pre(cps.every((c) => Math.hypot(c.p[0] - v[0], c.p[1] - v[1]) > R && (c.kind !== 'radial' || Math.hypot(c.p[0] - v[0], c.p[1] - v[1]) > c.radius)));
      expect(displacementAt(v, cps, { ...prm, influenceRadius: R })).toEqual([0, 0, 0]);
    }), { numRuns: 200 });
  });

  it('is continuous across the radius (displacement → 0 as a point approaches it from inside)', () => {
    fc.assert(fc.property(handle(['point']), fc.double({ min: 0, max: 2 * Math.PI, noNaN: true }), fc.constantFrom('idw' as const, 'mls' as const), fc.constantFrom(1.5, 2, 3), (c, ang, method, e) => {
      const R = 2000;
      const prm: DeformationParams = { method, exponent: e, alpha: e / 2, influenceRadius: R };
      const at = (dist: number) => displacementAt([c.p[0] + dist * Math.cos(ang), c.p[1] + dist * Math.sin(ang), c.p[2]], [c], prm);
      const drag = norm([c.q[0] - c.p[0], c.q[1] - c.p[1], c.q[2] - c.p[2]]);
      const inside = [R * (1 - 1e-2), R * (1 - 1e-4), R * (1 - 1e-6)].map((dist) => norm(at(dist)));
      expect(inside[1]).toBeLessThanOrEqual(inside[0] + 1e-12);
      expect(inside[2]).toBeLessThanOrEqual(drag * 1e-6 + 1e-12);
      expect(at(R * (1 + 1e-6))).toEqual([0, 0, 0]);
    }), { numRuns: 100 });
  });
});

describe('reference deformation: MLS is rigid when the handles move rigidly', () => {
  it('every grid point moves by the handles\' rotation + translation (to 1e-9)', () => {
    fc.assert(fc.property(fc.array(vec3, { minLength: 2, maxLength: 10 }), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
      fc.tuple(drag, drag, drag), fc.array(vec3, { minLength: 1, maxLength: 10 }), fc.constantFrom(0.75, 1, 1.5),
      (ps, theta, t, vs, alpha) => {
        fc.pre(ps.some((p) => Math.hypot(p[0] - ps[0][0], p[1] - ps[0][1]) > 10));
        const cos = Math.cos(theta), sin = Math.sin(theta);
        const rigid = (x: number, y: number): [number, number] => [cos * x - sin * y + t[0], sin * x + cos * y + t[1]];
        const cps: ControlPoint[] = ps.map((p) => { const [x, y] = rigid(p[0], p[1]); return { kind: 'point', p, q: [x, y, p[2] + t[2]], radius: 0, strength: 0 }; });
        for (const v of vs) {
          // Within √COINCIDENCE_EPS2 of a handle the point lands on that handle's q instead (by definition).
          if (ps.some((p) => Math.hypot(p[0] - v[0], p[1] - v[1]) < 1e-3)) continue;
          const d = displacementAt(v, cps, { ...MLS, alpha });
          const [x, y] = rigid(v[0], v[1]);
          expect(Math.abs(d[0] - (x - v[0]))).toBeLessThan(1e-9 * Math.max(1, Math.hypot(v[0], v[1])));
          expect(Math.abs(d[1] - (y - v[1]))).toBeLessThan(1e-9 * Math.max(1, Math.hypot(v[0], v[1])));
          expect(d[2]).toBeCloseTo(t[2], 9); // IDW of a constant vertical drag
        }
      }), { numRuns: 200 });
  });
});

describe('reference deformation: radial handles', () => {
  const radialAt = (k: number, r: number): ControlPoint => ({ kind: 'radial', p: [100, -200, 1500], q: [100, -200, 1500], radius: r, strength: k });
  const strength = fc.double({ min: -0.9, max: 0.9, noNaN: true });

  it('is zero beyond the radius and C¹ at it', () => {
    fc.assert(fc.property(strength, fc.double({ min: 50, max: 5000, noNaN: true }), fc.double({ min: 0, max: 2 * Math.PI, noNaN: true }), (k, r, ang) => {
      const c = radialAt(k, r);
      const at = (dist: number) => radialField([c.p[0] + dist * Math.cos(ang), c.p[1] + dist * Math.sin(ang), 0], c);
      expect(at(r * (1 + 1e-9))).toEqual([0, 0]);
      expect(at(r * 1.5)).toEqual([0, 0]);
      // |ρ| = d·|k|·(1 − u²)² ≈ 4|k|·r·h² at u = 1 − h: the field and its slope vanish at the radius.
      for (const h of [1e-2, 1e-3]) {
        const m = Math.hypot(...at(r * (1 - h)));
        expect(m).toBeLessThanOrEqual(4.1 * Math.abs(k) * r * h * h + 1e-12);
      }
    }), { numRuns: 200 });
  });

  it('has a positive Jacobian determinant everywhere for |k| ≤ 0.9 (fold-free)', () => {
    fc.assert(fc.property(strength, fc.double({ min: 100, max: 3000, noNaN: true }), fc.double({ min: 0, max: 1.2, noNaN: true }), fc.double({ min: 0, max: 2 * Math.PI, noNaN: true }), (k, r, u, ang) => {
      const c = radialAt(k, r);
      const cps = [c, { kind: 'point' as const, p: [5000, 5000, 1000] as Vec3, q: [5000, 5000, 1000] as Vec3, radius: 0, strength: 0 }];
      const map = (x: number, y: number) => { const d = displacementAt([x, y, 1500], cps, IDW); return [x + d[0], y + d[1]]; };
      const x = c.p[0] + u * r * Math.cos(ang), y = c.p[1] + u * r * Math.sin(ang);
      const h = r * 1e-5;
      const [ax, ay] = map(x + h, y), [bx, by] = map(x - h, y), [cx, cy] = map(x, y + h), [dx, dy] = map(x, y - h);
      const det = ((ax - bx) * (cy - dy) - (ay - by) * (cx - dx)) / (4 * h * h);
      // Analytic: det = g′(d)·g(d)/d = (1 + k(1 − s)(1 − 5s))·(1 + k(1 − s)²), s = u² (1 beyond the radius).
      const s = Math.min(u * u, 1);
      const expected = (1 + k * (1 - s) * (1 - 5 * s)) * (1 + k * (1 - s) ** 2);
      expect(det).toBeGreaterThan(0);
      expect(det).toBeCloseTo(expected, 4);
    }), { numRuns: 300 });
  });

  it('folds beyond the proven range (k = 1.4): the bound is tight, not vacuous', () => {
    const c = radialAt(1.4, 1000);
    const s = 0.6; // where (1 − s)(1 − 5s) is smallest
    const g1 = 1 + 1.4 * (1 - s) * (1 - 5 * s);
    expect(g1).toBeLessThan(0);
    const x = c.p[0] + Math.sqrt(s) * 1000, y = c.p[1], h = 0.01;
    const fx = (xx: number) => xx + radialField([xx, y, 0], c)[0];
    expect((fx(x + h) - fx(x - h)) / (2 * h)).toBeLessThan(0);
  });
});
