import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import {
  applyBending, applyBendingRowsInto, axisVector, bendingFrame, directionFromView, bendingTable, bendJacobian, bendPoint, BENDING_PRESETS, compileBending, DEFAULT_BENDING,
  DEFAULT_TABLE_SAMPLES, evalAngle, angleCurve, slopesOf, bendingUniforms, type BendingUniforms, unbendDirection, unbendPoint, type Bending, type BendingFrame,
} from '../../src/core/bending';
import type { Vec3 } from '../../src/core/handle';
import type { GridPoints } from '../../src/core/deformation/reference';

/** A smooth terrain on a regular (optionally rotated) grid: 1500 m plus hills up to ±300 m. */
function syntheticGrid(width = 61, height = 81, spacing = 250, rotation = 0): GridPoints {
  const c = Math.cos(rotation), s = Math.sin(rotation);
  const x0 = (-(width - 1) / 2) * spacing, y0 = ((height - 1) / 2) * spacing;
  const transform: GridPoints['transform'] = [x0 * c + y0 * s, spacing * c, spacing * s, -x0 * s + y0 * c, -spacing * s, -spacing * c];
  const elevations = new Float32Array(width * height);
  for (let row = 0; row < height; row++) {
    for (let col = 0; col < width; col++) {
      const x = transform[0] + col * transform[1] + row * transform[2], y = transform[3] + col * transform[4] + row * transform[5];
      elevations[row * width + col] = terrain(x, y);
    }
  }
  return { width, height, transform, elevations };
}

function terrain(x: number, y: number): number {
  return 1500 + 300 * Math.sin(x / 700) * Math.cos(y / 900);
}

/** Model-space point at along s, across t (from the centre line), height h above the base. */
function pointAt(f: BendingFrame, s: number, t: number, h: number): Vec3 {
  const tm = (f.tMin + f.tMax) / 2;
  return [f.axis[0] * (s + f.sMin) + f.across[0] * (t + tm), f.axis[1] * (s + f.sMin) + f.across[1] * (t + tm), f.base + h];
}

const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
const cross = (a: Vec3, b: Vec3): Vec3 => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const angleBetween = (a: Vec3, b: Vec3): number => Math.atan2(norm(cross(a, b)), dot(a, b));

const DEG_TEST = Math.PI / 180;
const grid = syntheticGrid(61, 81, 250, 0.3);
const frameFor = (direction: number): BendingFrame => bendingFrame(grid, { axis: { direction } });

const bending = (direction: number, curve: Bending['curve'], fg = 1, bg = 1, radius: number | null = null): Bending =>
  ({ axis: { direction }, curve, exaggeration: { foreground: fg, background: bg }, horizon: { radius } });

/** A bending with a sharp knee, to make continuity failures visible. */
function sharp(f: BendingFrame): Bending {
  const L = f.length;
  return bending(f.direction, [{ distance: 0.2 * L, angle: 0 }, { distance: 0.45 * L, angle: -12 }, { distance: 0.5 * L, angle: -35 }, { distance: 0.9 * L, angle: 20 }], 0.8, 2.5, 2 * L);
}

const curveArb = (L: number) => fc
  .array(fc.tuple(fc.double({ min: 0.02, max: 1, noNaN: true }), fc.double({ min: -89, max: 89, noNaN: true })), { minLength: 1, maxLength: 8 })
  .map((steps) => {
    const total = steps.reduce((a, [g]) => a + g, 0);
    let d = 0;
    return steps.map(([g, angle]) => { const distance = (d / total) * L * 1.1; d += g; return { distance, angle }; });
  });

describe('bending frame', () => {
  it('takes the default axis from the viewing direction projected onto the ground', () => {
    expect(directionFromView([0, 1, -1])).toBeCloseTo(0, 12);
    expect(directionFromView([1, 0, -0.2])).toBeCloseTo(90, 12);
    expect(directionFromView([0, -3, -1])).toBeCloseTo(180, 12);
    expect(directionFromView([-1, 1, -5])).toBeCloseTo(315, 12);
    expect(directionFromView([0, 0, -1])).toBeNull();
    expect(directionFromView([0, 0, 0])).toBeNull();
    const d = directionFromView([0.3, 0.8, -0.5])!;
    const a = axisVector(d);
    expect(a[0] / a[1]).toBeCloseTo(0.3 / 0.8, 12);
  });

  it('puts s = 0 at the foreground edge and measures the extent along the axis', () => {
    const f = frameFor(0);
    // The grid is rotated by 0.3 rad: its extent along north is the projection of both sides.
    const W = 60 * 250, H = 80 * 250;
    expect(f.length).toBeCloseTo(W * Math.sin(0.3) + H * Math.cos(0.3), 6);
    expect(f.axis[0]).toBeCloseTo(0, 15);
    expect(f.across).toEqual([f.axis[1], -f.axis[0]]);
    const e = frameFor(90);
    expect(e.axis[0]).toBeCloseTo(1, 15);
    expect(e.across[1]).toBeCloseTo(-1, 15);
    let zmin = Infinity;
    for (const z of grid.elevations) zmin = Math.min(zmin, z);
    expect(f.base).toBe(zmin);
  });
});

describe('table compilation', () => {
  it('refuses a frame computed for another axis, and too few samples', () => {
    const f = frameFor(10);
    expect(() => compileBending(f, bending(11, [], 1, 2))).toThrow(/computed for an axis of 10°, not 11°/);
    expect(() => compileBending(f, bending(11, [{ distance: 0, angle: -3 }]))).toThrow(/not 11°/);
    expect(() => compileBending(f, bending(10, []), 1)).toThrow(/at least 2 samples/);
    expect(compileBending(f, DEFAULT_BENDING).identity).toBe(true);
  });
});

describe('zero bending', () => {
  const f = frameFor(37);
  const points: Vec3[] = [pointAt(f, 0, 0, 0), pointAt(f, 0.3 * f.length, 2000, 812.5), pointAt(f, 1.2 * f.length, -9000, -40), [12.5, -3.25, 4000]];

  it('is the identity exactly, for the default and for all-zero angles', () => {
    for (const b of [DEFAULT_BENDING, bending(37, [{ distance: 0, angle: 0 }, { distance: 5000, angle: 0 }])]) {
      for (const v of points) {
        expect(bendPoint(f, b, v)).toEqual(v);
        expect(unbendPoint(f, b, v)).toEqual(v);
      }
    }
  });

  it('is the identity within 1e-9 m also through the general formula', () => {
    const tb = { ...compileBending(f, bending(37, [{ distance: 100, angle: 0 }, { distance: 9000, angle: 0 }])), identity: false };
    for (const v of points) {
      const w = bendPoint(f, tb, v);
      for (let k = 0; k < 3; k++) expect(Math.abs(w[k] - v[k])).toBeLessThanOrEqual(1e-9);
    }
  });

  it('applyBending returns the local displacement unchanged', () => {
    const n = grid.width * grid.height;
    const d = { width: grid.width, height: grid.height, dx: new Float32Array(n).fill(1.5), dy: new Float32Array(n).fill(-2), dz: new Float32Array(n).fill(3) };
    const out = applyBending(grid, d, DEFAULT_BENDING);
    expect(out.dx).toEqual(d.dx); expect(out.dy).toEqual(d.dy); expect(out.dz).toEqual(d.dz);
    const none = applyBending(grid, null, bending(0, [], 1, 1, null));
    expect(none.dz.every((x) => x === 0)).toBe(true);
  });
});

describe('applyBending', () => {
  it('applyBendingRowsInto in parts, in place, equals applyBending', () => {
    const f = frameFor(0);
    const b = sharp(f);
    const tb = compileBending(f, b);
    const n = grid.width * grid.height;
    const d = { width: grid.width, height: grid.height, dx: new Float32Array(n).map((_, i) => (i % 13) - 6), dy: new Float32Array(n).fill(4), dz: new Float32Array(n).map((_, i) => i % 7) };
    d.dz[5] = NaN;
    const whole = applyBending(grid, d, b, tb);
    const inPlace = { width: d.width, height: d.height, dx: d.dx.slice(), dy: d.dy.slice(), dz: d.dz.slice() };
    applyBendingRowsInto(grid, inPlace, tb, inPlace, 0, 30);
    applyBendingRowsInto(grid, inPlace, tb, inPlace, 30, grid.height);
    expect(inPlace.dx).toEqual(whole.dx); expect(inPlace.dy).toEqual(whole.dy); expect(inPlace.dz).toEqual(whole.dz);
    expect(Number.isNaN(whole.dx[5])).toBe(true);
    expect(whole.dz.some((x, i) => x !== d.dz[i])).toBe(true);
  });
});

/** Length of the bent base along the centre line from s = 0 to s = L, by a fine polyline. */
function baseLength(f: BendingFrame, b: Bending, t = 0, segments = 100_000): number {
  const tb = compileBending(f, b);
  let len = 0, prev = bendPoint(f, tb, pointAt(f, 0, t, 0));
  for (let k = 1; k <= segments; k++) {
    const p = bendPoint(f, tb, pointAt(f, (f.length * k) / segments, t, 0));
    len += norm(sub(p, prev));
    prev = p;
  }
  return len;
}

describe('arc length along the axis', () => {
  it('is preserved on the base for the presets, within 1e-6 relative', () => {
    const f = frameFor(20);
    for (const name of ['berann', 'horizonless'] as const) {
      const L = baseLength(f, BENDING_PRESETS[name](f));
      expect(Math.abs(L - f.length) / f.length).toBeLessThan(1e-6);
    }
  });

  it('is preserved for arbitrary curves and off the centre line when there is no horizon curvature', () => {
    const f = frameFor(200);
    fc.assert(fc.property(curveArb(f.length), fc.double({ min: -8000, max: 8000, noNaN: true }), (curve, t) => {
      const L = baseLength(f, bending(200, curve, 1, 3), t, 20_000);
      expect(Math.abs(L - f.length) / f.length).toBeLessThan(1e-6);
    }), { numRuns: 25 });
  });

  it('does not depend on the exaggeration, which only scales heights', () => {
    const f = frameFor(0);
    const b = sharp(f);
    const tb = compileBending(f, b);
    const ref = compileBending(f, { ...b, exaggeration: { foreground: 1, background: 1 } });
    for (let k = 0; k <= 50; k++) {
      const v = pointAt(f, (k / 50) * f.length, 0, 0);
      const a = bendPoint(f, tb, v), c = bendPoint(f, ref, v);
      expect(norm(sub(a, c))).toBeLessThan(1e-9);
    }
  });
});

describe('exaggeration and horizon curvature', () => {
  it('exaggeration is linear from the foreground to the background factor, clamped beyond', () => {
    const f = frameFor(123);
    const b = bending(123, [], 0.5, 3);
    for (const u of [-0.3, 0, 0.1, 0.5, 0.77, 1, 1.4]) {
      const v = pointAt(f, u * f.length, 1234, 800);
      const w = bendPoint(f, b, v);
      const e = 0.5 + 2.5 * Math.min(Math.max(u, 0), 1);
      expect(w[0]).toBeCloseTo(v[0], 9); expect(w[1]).toBeCloseTo(v[1], 9);
      expect(w[2] - f.base).toBeCloseTo(800 * e, 8);
    }
  });

  it('on a bent base, heights stand on the base normal, scaled by e(s)', () => {
    const f = frameFor(300);
    const b = sharp(f);
    const tb = compileBending(f, b);
    for (const u of [0.1, 0.3, 0.47, 0.5, 0.62, 0.95]) {
      const s = u * f.length;
      const foot = bendPoint(f, tb, pointAt(f, s, 0, 0));
      const top = bendPoint(f, tb, pointAt(f, s, 0, 500));
      const tangent = sub(bendPoint(f, tb, pointAt(f, s + 0.01, 0, 0)), bendPoint(f, tb, pointAt(f, s - 0.01, 0, 0)));
      const e = 0.8 + 1.7 * u;
      expect(norm(sub(top, foot))).toBeCloseTo(500 * e, 6);
      expect(Math.abs(dot(sub(top, foot), tangent)) / norm(tangent) / (500 * e)).toBeLessThan(1e-6);
    }
  });

  it('horizon curvature lowers the sides by c(s)·t²/(2R), c growing linearly from 0 at the foreground', () => {
    const f = frameFor(45);
    const R = 50_000;
    const b = bending(45, [], 1, 1, R);
    for (const [u, t] of [[0, 8000], [0.25, 8000], [0.5, -3000], [1, 5000], [1.5, 5000]]) {
      const v = pointAt(f, u * f.length, t, 300);
      const w = bendPoint(f, b, v);
      expect(w[2] - v[2]).toBeCloseTo(-Math.min(u, 1) * t * t / (2 * R), 8);
      expect(w[0]).toBeCloseTo(v[0], 9);
    }
  });
});

/** Unit normal of the bent terrain surface z = terrain(x, y) at (x, y), by central differences. */
function bentNormal(f: BendingFrame, b: Bending | ReturnType<typeof compileBending>, x: number, y: number, eps = 1e-3): Vec3 {
  const P = (px: number, py: number) => bendPoint(f, b, [px, py, terrain(px, py)]);
  const n = cross(sub(P(x + eps, y), P(x - eps, y)), sub(P(x, y + eps), P(x, y - eps)));
  const l = norm(n);
  return [n[0] / l, n[1] / l, n[2] / l];
}

/** Angle between the normals just before and just after along-coordinate s (on a line across the extent). */
function normalJump(f: BendingFrame, b: Bending | ReturnType<typeof compileBending>, s: number, t: number, delta: number): number {
  const a = pointAt(f, s - delta, t, 0), c = pointAt(f, s + delta, t, 0);
  return angleBetween(bentNormal(f, b, a[0], a[1]), bentNormal(f, b, c[0], c[1]));
}

describe('continuity of the bent surface normals', () => {
  const f = frameFor(15);
  const b = sharp(f);
  const tb = compileBending(f, b);

  it('the test detects a crease (sanity check of the measure)', () => {
    const crease = (x: number, y: number): Vec3 => [x, y, 2 * Math.abs(x - 100) + y * 0.1];
    const n = (x: number): Vec3 => {
      const e = 1e-3;
      return cross(sub(crease(x + e, 0), crease(x - e, 0)), sub(crease(x, e), crease(x, -e)));
    };
    expect(angleBetween(n(100 - 0.01), n(100 + 0.01))).toBeGreaterThan(1);
  });

  it('normals are continuous across the curve control points', () => {
    for (const p of b.curve) {
      for (const t of [0, 3500, -6000]) {
        const j1 = normalJump(f, tb, p.distance, t, 0.1), j2 = normalJump(f, tb, p.distance, t, 0.01);
        expect(j2).toBeLessThan(2e-4);
        expect(j2).toBeLessThan(j1 / 5 + 1e-6); // shrinks with the gap: no jump
      }
    }
  });

  it('normals are continuous across table sample boundaries', () => {
    const step = tb.step;
    for (const k of [1, 17, 300, 511, 512, 700, DEFAULT_TABLE_SAMPLES - 2]) {
      const j1 = normalJump(f, tb, k * step, 1800, 0.1), j2 = normalJump(f, tb, k * step, 1800, 0.01);
      expect(j2).toBeLessThan(2e-4);
      expect(j2).toBeLessThan(j1 / 5 + 1e-6);
    }
  });

  it('the table carries θ and θ′ of the curve at its samples', () => {
    const c = angleCurve(b.curve);
    for (const k of [0, 100, 400, 1023]) {
      const [th, dth] = evalAngle(c, k * tb.step);
      expect(tb.rows[k * 4 + 2]).toBeCloseTo(th, 14);
      expect(tb.rows[k * 4 + 3]).toBeCloseTo(dth, 14);
    }
    expect(tb.rows[0]).toBe(0); expect(tb.rows[1]).toBe(0);
  });
});

describe('Jacobian and inverse', () => {
  const f = frameFor(250);

  it('the Jacobian matches finite differences of bendPoint', () => {
    const b = sharp(f);
    for (const [u, t, h] of [[0.1, 100, 50], [0.48, -4000, 700], [0.7, 6000, 300], [0.99, 0, 1000]]) {
      const v = pointAt(f, u * f.length, t, h);
      const J = bendJacobian(f, b, v);
      for (let c = 0; c < 3; c++) {
        const e: Vec3 = [0, 0, 0]; e[c] = 1e-3;
        const fd = sub(bendPoint(f, b, [v[0] + e[0], v[1] + e[1], v[2] + e[2]]), bendPoint(f, b, [v[0] - e[0], v[1] - e[1], v[2] - e[2]]));
        for (let r = 0; r < 3; r++) expect(J[r * 3 + c]).toBeCloseTo(fd[r] / 2e-3, 5);
      }
    }
  });

  it('unbend(bend(v)) = v for presets and random curves, inside and just beyond the extent', () => {
    const L = f.length;
    const cases = fc.record({
      curve: curveArb(L),
      u: fc.double({ min: -0.2, max: 1.2, noNaN: true }),
      t: fc.double({ min: -15000, max: 15000, noNaN: true }),
      h: fc.double({ min: 0, max: 3000, noNaN: true }),
      fg: fc.double({ min: 0.1, max: 20, noNaN: true }),
      bg: fc.double({ min: 0.1, max: 20, noNaN: true }),
      radius: fc.option(fc.double({ min: 1000, max: 1e6, noNaN: true })),
    });
    fc.assert(fc.property(cases, ({ curve, u, t, h, fg, bg, radius }) => {
      const b = bending(250, curve, fg, bg, radius);
      const tb = compileBending(f, b);
      const v = pointAt(f, u * L, t, h);
      const s = u * L;
      const e = fg + (bg - fg) * Math.min(Math.max(u, 0), 1);
      const H = h * e - (radius === null ? 0 : (Math.min(Math.max(u, 0), 1) * t * t) / (2 * radius));
      let kmax = 0;
      for (let k = 0; k < tb.samples; k++) kmax = Math.max(kmax, Math.abs(tb.rows[k * 4 + 3]));
      fc.pre(kmax * Math.abs(H) < 0.9); // the documented assumption: no point beyond the base's centre of curvature
      const back = unbendPoint(f, tb, bendPoint(f, tb, v));
      const scale = 1e-9 * (L + Math.abs(t) + Math.abs(H) + Math.abs(s)) * Math.max(1, 1 / e);
      for (let k = 0; k < 3; k++) expect(Math.abs(back[k] - v[k])).toBeLessThan(scale);
    }), { numRuns: 300 });
    for (const name of ['berann', 'horizonless'] as const) {
      const b = BENDING_PRESETS[name](f);
      for (const [u, t, h] of [[0, 0, 0], [0.5, 5000, 2500], [1, -9000, 1200], [1.1, 2000, 30]]) {
        const v = pointAt(f, u * L, t, h);
        const back = unbendPoint(f, b, bendPoint(f, b, v));
        for (let k = 0; k < 3; k++) expect(back[k]).toBeCloseTo(v[k], 6);
      }
    }
  });

  it('unbendDirection maps a small bent motion back to the flat motion that causes it', () => {
    const b = BENDING_PRESETS.berann(f);
    const v = pointAt(f, 0.8 * f.length, 3000, 900);
    const w = bendPoint(f, b, v);
    for (const dv of [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.3, -0.7, 0.2]] as Vec3[]) {
      const dw = sub(bendPoint(f, b, [v[0] + dv[0], v[1] + dv[1], v[2] + dv[2]]), w);
      const back = unbendDirection(f, b, w, dw);
      for (let k = 0; k < 3; k++) expect(back[k]).toBeCloseTo(dv[k], 4);
    }
  });
});

describe('presets', () => {
  const f = frameFor(60);
  const profile = (b: Bending): number[] => {
    const tb = compileBending(f, b), up: number[] = [];
    for (let k = 0; k <= 200; k++) up.push(bendPoint(f, tb, pointAt(f, (k / 200) * f.length, 0, 0))[2] - f.base);
    return up;
  };
  const secondDifferences = (z: number[]): number[] => z.slice(1, -1).map((m, i) => z[i] - 2 * m + z[i + 2]);

  it('Berann is convex: the base falls away ever faster toward a horizon, with heights exaggerated behind', () => {
    const b = BENDING_PRESETS.berann(f);
    const z = profile(b), d2 = secondDifferences(z);
    expect(d2.every((x) => x <= 1e-9)).toBe(true);
    expect(d2.filter((x) => x < -1e-3).length).toBeGreaterThan(100);
    expect(z[200]).toBeLessThan(-0.05 * f.length);
    expect(b.exaggeration.background).toBeGreaterThan(b.exaggeration.foreground);
    expect(b.horizon.radius).not.toBeNull();
  });

  it('Horizonless is concave: the base rises toward the background', () => {
    const z = profile(BENDING_PRESETS.horizonless(f)), d2 = secondDifferences(z);
    expect(d2.every((x) => x >= -1e-9)).toBe(true);
    expect(d2.filter((x) => x > 1e-3).length).toBeGreaterThan(100);
    expect(z[200]).toBeGreaterThan(0.05 * f.length);
  });

  it('Flat is the identity and keeps the axis', () => {
    const b = BENDING_PRESETS.flat(f);
    expect(b.axis.direction).toBe(60);
    const v = pointAt(f, 1000, 2000, 300);
    expect(bendPoint(f, b, v)).toEqual(v);
  });

  it('scale with the extent', () => {
    const a = BENDING_PRESETS.berann({ direction: 0, length: 1000 }), c = BENDING_PRESETS.berann({ direction: 0, length: 4000 });
    expect(c.curve.map((p) => p.distance)).toEqual(a.curve.map((p) => p.distance * 4));
    expect(c.curve.map((p) => p.angle)).toEqual(a.curve.map((p) => p.angle));
  });
});

describe('GPU table', () => {
  it('float32 rows reproduce the float64 evaluation within a centimetre on a 25 km extent', () => {
    const f = frameFor(10);
    const b = sharp(f);
    const t32 = bendingTable(f, b, 1024);
    expect(t32.length).toBe(1024 * 4);
    const tb = compileBending(f, b, 1024);
    const tb32 = { ...tb, rows: Float64Array.from(t32), slopes: slopesOf(t32, 1024) };
    for (let k = 0; k <= 100; k++) {
      const v = pointAt(f, (k / 100) * f.length, 4000, 1200);
      expect(norm(sub(bendPoint(f, tb32, v), bendPoint(f, tb, v)))).toBeLessThan(0.01);
    }
  });
});

/** bendSinCosm1 of docs/bending.md: Taylor polynomials for (sin x, cos x − 1). */
function sinCosm1(x: number): [number, number] {
  const x2 = x * x;
  const s = x * (1 + x2 * (-1 / 6 + x2 * (1 / 120 + x2 * (-1 / 5040 + x2 * (1 / 362880 + x2 * (-1 / 39916800))))));
  const cm1 = x2 * (-0.5 + x2 * (1 / 24 + x2 * (-1 / 720 + x2 * (1 / 40320 + x2 * (-1 / 3628800 + x2 * (1 / 479001600))))));
  return [s, cm1];
}

/** The GLSL `bend()` of docs/bending.md, transliterated: float32 table rows and uniforms, no trigonometry. */
function documentedBend(U: BendingUniforms, T: Float32Array, v: Vec3): Vec3 {
  if (U.enabled === 0) return v;
  const row = (k: number) => [T[4 * k], T[4 * k + 1], T[4 * k + 2], T[4 * k + 3]];
  const s = v[0] * U.axis[0] + v[1] * U.axis[1] - U.sMin;
  const t = v[0] * U.across[0] + v[1] * U.across[1] - U.tMid;
  const h = v[2] - U.base;
  let B: [number, number, number];
  if (s <= 0 || s >= U.length) {
    const r = row(s <= 0 ? 0 : U.samples - 1), ds = s <= 0 ? s : s - U.length, sc = sinCosm1(r[2]);
    B = [r[0] + sc[1] * ds, r[1] + sc[0] * ds, r[2]];
  } else {
    const x = s / U.step, k = Math.min(Math.floor(x), U.samples - 2), u = x - k, hh = U.step;
    const a = row(k), b = row(k + 1), sa = sinCosm1(a[2]), sb = sinCosm1(b[2]);
    const ma = [sa[1], sa[0]], mb = [sb[1], sb[0]];
    const u2 = u * u, u3 = u2 * u;
    const h00 = 2 * u3 - 3 * u2 + 1, h10 = (u3 - 2 * u2 + u) * hh, h01 = -2 * u3 + 3 * u2, h11 = (u3 - u2) * hh;
    B = [h00 * a[0] + h10 * ma[0] + h01 * b[0] + h11 * mb[0], h00 * a[1] + h10 * ma[1] + h01 * b[1] + h11 * mb[1],
      h00 * a[2] + h10 * a[3] + h01 * b[2] + h11 * b[3]];
  }
  const u = Math.min(Math.max(s / U.length, 0), 1);
  const e = U.exaggerationForeground * (1 - u) + U.exaggerationBackground * u; // GLSL mix()
  const H = h * e - u * t * t * U.horizonK;
  const sc = sinCosm1(B[2]);
  const dAlong = B[0] - sc[0] * H, dUp = B[1] + sc[1] * H + (H - h);
  return [v[0] + U.axis[0] * dAlong, v[1] + U.axis[1] * dAlong, v[2] + dUp];
}

describe('the documented GLSL construction', () => {
  it('reproduces bendPoint from bendingUniforms and the float32 table within a centimetre', () => {
    const f = frameFor(75);
    for (const b of [sharp(f), BENDING_PRESETS.berann(f), BENDING_PRESETS.horizonless(f), DEFAULT_BENDING]) {
      const tb = compileBending(f, b);
      const U = bendingUniforms(tb), T = bendingTable(f, b);
      for (let k = 0; k <= 60; k++) {
        const v = pointAt(f, (k / 50 - 0.1) * f.length, (k % 7) * 2000 - 6000, (k % 5) * 400);
        expect(norm(sub(documentedBend(U, T, v), bendPoint(f, tb, v)))).toBeLessThan(0.01);
      }
    }
  });

  it('its sin/cos polynomials are float32-exact on ±89°', () => {
    for (let k = 0; k <= 1000; k++) {
      const x = (k / 500 - 1) * 89 * DEG_TEST;
      const [sn, cm1] = sinCosm1(x);
      expect(Math.abs(sn - Math.sin(x))).toBeLessThan(1e-7);
      expect(Math.abs(cm1 - (Math.cos(x) - 1))).toBeLessThan(1e-8);
    }
  });
});
