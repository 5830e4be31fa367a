import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { angleCurve, bendingAngle, evalAngle, type BendingCurvePoint } from '../../src/core/bending';

const DEG = Math.PI / 180;

/** 2–10 control points with strictly increasing distances and angles within ±89°. */
const curveArb = fc
  .array(fc.tuple(fc.double({ min: 1, max: 5000, noNaN: true }), fc.double({ min: -89, max: 89, noNaN: true })), { minLength: 2, maxLength: 10 })
  .map((steps) => {
    let d = 0;
    return steps.map(([gap, angle]): BendingCurvePoint => ({ distance: (d += gap) - steps[0][0], angle }));
  });

describe('bending angle curve', () => {
  it('passes through every control point', () => {
    fc.assert(fc.property(curveArb, (pts) => {
      for (const p of pts) expect(bendingAngle(pts, p.distance)).toBeCloseTo(p.angle, 9);
    }));
  });

  it('never overshoots the control points between them', () => {
    fc.assert(fc.property(curveArb, (pts) => {
      const c = angleCurve(pts);
      for (let i = 0; i + 1 < pts.length; i++) {
        const lo = Math.min(pts[i].angle, pts[i + 1].angle) * DEG - 1e-12, hi = Math.max(pts[i].angle, pts[i + 1].angle) * DEG + 1e-12;
        for (let k = 1; k < 32; k++) {
          const s = pts[i].distance + ((pts[i + 1].distance - pts[i].distance) * k) / 32;
          const th = evalAngle(c, s)[0];
          expect(th).toBeGreaterThanOrEqual(lo);
          expect(th).toBeLessThanOrEqual(hi);
        }
      }
    }));
  });

  it('is monotone where the control points are', () => {
    fc.assert(fc.property(curveArb, (pts) => {
      const sorted = [...pts.map((p) => p.angle)].sort((a, b) => b - a);
      const down = pts.map((p, i) => ({ distance: p.distance, angle: sorted[i] }));
      const c = angleCurve(down);
      let prev = Infinity;
      const L = down[down.length - 1].distance;
      for (let k = 0; k <= 500; k++) {
        const th = evalAngle(c, (L * k) / 500)[0];
        expect(th).toBeLessThanOrEqual(prev + 1e-12);
        prev = th;
      }
    }));
  });

  it('is constant beyond the first and last point', () => {
    const pts = [{ distance: 100, angle: 5 }, { distance: 900, angle: -20 }];
    expect(bendingAngle(pts, 0)).toBe(5);
    expect(bendingAngle(pts, -1e6)).toBe(5);
    expect(bendingAngle(pts, 1e6)).toBeCloseTo(-20, 12);
    expect(bendingAngle([], 123)).toBe(0);
    expect(bendingAngle([{ distance: 50, angle: -7 }], 0)).toBeCloseTo(-7, 12);
  });

  it('has a continuous derivative, also where the constant ends begin', () => {
    fc.assert(fc.property(curveArb, (pts) => {
      const c = angleCurve(pts);
      // Hermite pieces with tangents within 3× the secant have |θ″| ≤ 24·|secant|/h on each piece.
      let curv = 0;
      for (let i = 0; i + 1 < pts.length; i++) {
        const h = pts[i + 1].distance - pts[i].distance;
        curv = Math.max(curv, (24 * Math.abs((pts[i + 1].angle - pts[i].angle) * DEG / h)) / h);
      }
      const delta = 1e-7;
      for (const p of pts) {
        const left = evalAngle(c, p.distance - delta)[1], right = evalAngle(c, p.distance + delta)[1];
        expect(Math.abs(left - right)).toBeLessThanOrEqual(2 * delta * curv + 1e-12);
      }
    }));
  });

  it('its reported derivative is the derivative of its value', () => {
    const pts = [{ distance: 0, angle: 0 }, { distance: 300, angle: -4 }, { distance: 700, angle: -25 }, { distance: 1000, angle: 10 }];
    const c = angleCurve(pts);
    for (let s = 5; s < 1000; s += 37) {
      const fd = (evalAngle(c, s + 1e-4)[0] - evalAngle(c, s - 1e-4)[0]) / 2e-4;
      expect(evalAngle(c, s)[1]).toBeCloseTo(fd, 8);
    }
  });
});
