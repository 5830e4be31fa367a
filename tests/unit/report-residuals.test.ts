// The export report's handle residuals (src/cli/report.ts handleResiduals): measured at p and on a ring of 1 m
// around it, with the step count the grid was evaluated with, vertical handles by their vertical miss only, radial
// pushes as designed; and the warning line for handles that miss by more than a cell.
import { describe, expect, it } from 'vitest';
import type { ControlPoint, HandleKind, Vec3 } from '../../src/core/handle';
import { DEFAULT_PARAMS, type DeformationParams } from '../../src/core/deformation/params';
import { displacementAt, radialField } from '../../src/core/deformation/reference';
import { analyseDeformation, cellSize, formatDistance, handleResiduals, missWarning, RESIDUAL_RING_M } from '../../src/cli/report';
import type { ModelSpace } from '../../src/core/model-space';

const cp = (kind: HandleKind, p: Vec3, q: Vec3, radius = 0, strength = 0): ControlPoint => ({ kind, p, q, radius, strength });
const ids = (cps: readonly ControlPoint[]) => cps.map((c, i) => ({ id: String.fromCharCode(97 + i), kind: c.kind }));
const FOLD_FREE: DeformationParams = { ...DEFAULT_PARAMS, preventFolds: true };

/** Two handles 5.4 km apart, each dragged onto the other's place (the CLI test's crossing fixture, in model space). */
const swap = [cp('point', [-2700, 0, 2000], [2700, 0, 2000]), cp('point', [2700, 0, 2000], [-2700, 0, 2000])];

describe('handleResiduals', () => {
  it('the plain deformation: about 0 for point handles (p and the ring)', () => {
    for (const r of handleResiduals(ids(swap), swap, DEFAULT_PARAMS)) {
      expect(r.residual).toBeLessThan(1e-3);
      expect(r.vertical).toBeLessThan(1e-9);
    }
  });

  it('Prevent folds on an exact swap: the paths bow apart (detours), and both handles land, at p and on the ring', () => {
    const res = handleResiduals(ids(swap), swap, FOLD_FREE);
    for (const r of res) expect(r.residual).toBeLessThan(1e-3);
    expect(missWarning(res, 30, true)).toBeNull();
  });

  it('uses the step count it is given (the grid\'s Displacement.steps)', () => {
    // A 55° turn of a ring of handles: with K = 1 the plain deformation, which the residuals measure too.
    const ring = Array.from({ length: 6 }, (_, i) => {
      const a = (i * Math.PI) / 3, b = a + (55 * Math.PI) / 180;
      return cp('point', [900 * Math.cos(a), 900 * Math.sin(a), 1000], [900 * Math.cos(b), 900 * Math.sin(b), 1000]);
    });
    const one = handleResiduals(ids(ring), ring, FOLD_FREE, 1), three = handleResiduals(ids(ring), ring, FOLD_FREE, 3);
    for (const r of [...one, ...three]) expect(r.residual).toBeLessThan(1e-2);
    // analyseDeformation passes d.steps.
    const grid = { width: 2, height: 2, transform: [0, 30, 0, 0, 0, -30] as [number, number, number, number, number, number], elevations: new Float32Array(4).fill(2000) };
    const disp = (steps?: number) => ({ width: 2, height: 2, dx: new Float32Array(4), dy: new Float32Array(4), dz: new Float32Array(4), ...(steps ? { steps } : {}) });
    const ms = { origin: [0, 0], scale: [1, 1] } as unknown as ModelSpace;
    expect(analyseDeformation(grid, disp(1), ms, ids(ring), ring, FOLD_FREE).residuals).toEqual(one);
    expect(analyseDeformation(grid, disp(3), ms, ids(ring), ring, FOLD_FREE).residuals).toEqual(three);
    expect(one).not.toEqual(three);
    expect(analyseDeformation(grid, disp(), ms, ids(ring), ring, FOLD_FREE, { residuals: false }).residuals).toBeNull();
  });

  it('a vertical handle: only its vertical miss counts, not its sideways drift with the others', () => {
    const cps = [cp('point', [0, 0, 1000], [1500, 0, 1000]), cp('vertical', [800, 300, 900], [800, 300, 1200])];
    for (const params of [DEFAULT_PARAMS, FOLD_FREE]) {
      const d = displacementAt(cps[1].p, cps, params);
      expect(Math.hypot(d[0], d[1])).toBeGreaterThan(300);
      const [, v] = handleResiduals(ids(cps), cps, params);
      expect(v.horizontal).toBe(0);
      expect(v.residual).toBe(v.vertical);
      expect(v.vertical).toBeLessThan(1e-3);
    }
  });

  it('radial fields as designed are no miss: a point handle inside a disc, and the radial handle itself', () => {
    const radial = cp('radial', [0, 0, 1000], [0, 0, 1000], 4000, 0.6);
    const inside = cp('point', [1500, 500, 1000], [1700, 500, 1000]);
    const far = cp('point', [-9000, 3000, 1000], [-9000, 3000, 1000]);
    const cps = [radial, inside, far];
    // The push at the point handle is hundreds of metres: the old measure called it a miss.
    expect(Math.hypot(...radialField(inside.p, radial))).toBeGreaterThan(500);
    for (const params of [DEFAULT_PARAMS, FOLD_FREE]) {
      for (const r of handleResiduals(ids(cps), cps, params)) expect(r.residual, `${r.id}, ${params.preventFolds}`).toBeLessThan(0.01);
    }
    // MLS turns the terrain around a handle a little (its local rotation): on the 1 m ring that shows as centimetres.
    for (const r of handleResiduals(ids(cps), cps, { ...DEFAULT_PARAMS, method: 'mls' })) expect(r.residual, r.id).toBeLessThan(0.1);
    expect(RESIDUAL_RING_M).toBe(1);
  });
});

describe('missWarning', () => {
  const r = (id: string, residual: number) => ({ id, kind: 'point' as const, residual, horizontal: residual, vertical: 0 });
  it('names the handles beyond a cell and the largest miss, or says nothing', () => {
    expect(missWarning([r('a', 0.001), r('b', 29)], 30, true)).toBeNull();
    expect(missWarning([r('a', 0.001), r('b', 5480)], 30, true)).toBe("handle b ends 5.5 km from its target: its path meets another handle's (Prevent folds cannot keep them apart)");
    expect(missWarning([r('a', 31), r('b', 5480)], 30, false)).toBe('handles a, b end up to 5.5 km from their targets: other handles start right next to them and are dragged elsewhere');
    expect(missWarning(Array.from({ length: 10 }, (_, i) => r(`h${i}`, 100)), 30, true)).toMatch(/^handles h0, h1, h2, h3, h4, h5, h6, h7 and 2 more end up to 100 m /);
    expect(formatDistance(5455.7)).toBe('5.5 km');
    expect(formatDistance(850.4)).toBe('850 m');
    expect(formatDistance(3.24)).toBe('3.2 m');
    expect(cellSize([0, 30, 0, 0, 0, -25])).toBe(30);
  });
});
