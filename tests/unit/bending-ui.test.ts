// The curve editor's edits (src/ui/bending/model.ts): points stay in strictly increasing distance order and within
// the schema's limits, so every edit the graph makes is a valid bending section.
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { bendingProblems, DEFAULT_BENDING, MAX_BENDING_ANGLE, type BendingCurvePoint } from '../../src/core/bending';
import { addCurvePoint, moveCurvePoint, removeCurvePoint, withCurve, cameraDirection, roundDirection } from '../../src/ui/bending/model';

const L = 30_000;
const valid = (curve: BendingCurvePoint[]) => bendingProblems(withCurve(DEFAULT_BENDING, curve));

describe('curve editor edits', () => {
  it('adds points in distance order and refuses one on top of another', () => {
    let c: BendingCurvePoint[] = [];
    for (const d of [20_000, 5_000, 12_000]) c = addCurvePoint(c, { distance: d, angle: -d / 1000 }, L)!.curve;
    expect(c.map((p) => p.distance)).toEqual([5_000, 12_000, 20_000]);
    expect(addCurvePoint(c, { distance: 12_000.5, angle: 3 }, L)).toBeNull();
    expect(addCurvePoint(c, { distance: 8_000, angle: 3 }, L)!.index).toBe(1);
    // Clamped to the foreground edge first, then checked against the point already there.
    expect(addCurvePoint([{ distance: 0, angle: 0 }], { distance: -3, angle: 1 }, L)).toBeNull();
  });

  it('any sequence of adds, moves and removes leaves a valid section', () => {
    const op = fc.oneof(
      fc.record({ k: fc.constant('add' as const), d: fc.double({ min: -1000, max: 2 * L, noNaN: true }), a: fc.double({ min: -120, max: 120, noNaN: true }) }),
      fc.record({ k: fc.constant('move' as const), i: fc.nat(40), d: fc.double({ min: -1000, max: 2 * L, noNaN: true }), a: fc.double({ min: -120, max: 120, noNaN: true }) }),
      fc.record({ k: fc.constant('remove' as const), i: fc.nat(40) }),
    );
    fc.assert(fc.property(fc.array(op, { maxLength: 30 }), (ops) => {
      let c: BendingCurvePoint[] = [];
      for (const o of ops) {
        if (o.k === 'add') { if (c.length < 32) c = addCurvePoint(c, { distance: o.d, angle: o.a }, L)?.curve ?? c; }
        else if (c.length === 0) continue;
        else if (o.k === 'move') c = moveCurvePoint(c, o.i % c.length, { distance: o.d, angle: o.a }, L);
        else c = removeCurvePoint(c, o.i % c.length);
      }
      expect(valid(c)).toEqual([]);
      expect(c.every((p) => Math.abs(p.angle) <= MAX_BENDING_ANGLE)).toBe(true);
    }), { numRuns: 500 });
  });

  it('a moved point stays between its neighbours', () => {
    const c = [{ distance: 0, angle: 0 }, { distance: 10_000, angle: -5 }, { distance: 20_000, angle: -10 }];
    const m = moveCurvePoint(c, 1, { distance: 25_000, angle: -7 }, L);
    expect(m[1].distance).toBeLessThan(20_000);
    expect(m[1].distance).toBeGreaterThan(19_000);
    expect(m[1].angle).toBe(-7);
  });
});

describe('axis direction', () => {
  it('follows the camera projected onto the ground, clockwise from north', () => {
    const cam = (dx: number, dy: number) => ({ position: [0, 0, 1000] as [number, number, number], target: [dx, dy, 0] as [number, number, number], fov: 40, mapCentre: [0, 0] as [number, number], mapHeight: 1 });
    expect(cameraDirection(cam(0, 100))).toBe(0);
    expect(cameraDirection(cam(100, 0))).toBe(90);
    expect(cameraDirection(cam(-100, 0))).toBe(270);
    expect(cameraDirection(cam(0, 0))).toBe(0); // straight down: no ground direction
    expect(roundDirection(-10)).toBe(350);
    expect(roundDirection(359.99)).toBe(0);
  });
});
