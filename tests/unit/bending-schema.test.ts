import { describe, expect, it } from 'vitest';
import {
  bendingProblems, bendingSchema, BENDING_PRESETS, DEFAULT_BENDING, MAX_CURVE_POINTS, type Bending,
} from '../../src/core/bending';

const valid = (): Bending => ({
  axis: { direction: 350 },
  curve: [{ distance: 0, angle: 0 }, { distance: 12000, angle: -10 }, { distance: 30000, angle: -35 }],
  exaggeration: { foreground: 1, background: 1.8 },
  horizon: { radius: 120000 },
});

const withChange = (edit: (b: any) => void): unknown => { const b: any = structuredClone(valid()); edit(b); return b; };

describe('bending section schema', () => {
  it('accepts the default, every preset and a hand-written section, unchanged', () => {
    expect(bendingSchema.parse(DEFAULT_BENDING)).toEqual(DEFAULT_BENDING);
    for (const p of Object.values(BENDING_PRESETS)) {
      const b = p({ direction: 200, length: 40000 });
      expect(bendingSchema.parse(b)).toEqual(b);
    }
    expect(bendingSchema.parse(valid())).toEqual(valid());
    expect(bendingProblems(valid())).toEqual([]);
  });

  it('the default is flat and unbent', () => {
    expect(DEFAULT_BENDING.curve).toEqual([]);
    expect(DEFAULT_BENDING.exaggeration).toEqual({ foreground: 1, background: 1 });
    expect(DEFAULT_BENDING.horizon.radius).toBeNull();
  });

  const cases: [string, (b: any) => void, string][] = [
    ['angle beyond 89°', (b) => { b.curve[1].angle = 90; }, 'bending.curve[1].angle'],
    ['angle below −89°', (b) => { b.curve[2].angle = -89.5; }, 'bending.curve[2].angle'],
    ['distances not increasing', (b) => { b.curve[2].distance = 12000; }, 'bending.curve[2].distance'],
    ['negative distance', (b) => { b.curve[0].distance = -1; }, 'bending.curve[0].distance'],
    ['too many points', (b) => { b.curve = Array.from({ length: MAX_CURVE_POINTS + 1 }, (_, i) => ({ distance: i, angle: 0 })); }, 'bending.curve'],
    ['exaggeration too small', (b) => { b.exaggeration.foreground = 0.05; }, 'bending.exaggeration.foreground'],
    ['exaggeration too large', (b) => { b.exaggeration.background = 25; }, 'bending.exaggeration.background'],
    ['zero radius', (b) => { b.horizon.radius = 0; }, 'bending.horizon.radius'],
    ['negative radius', (b) => { b.horizon.radius = -5; }, 'bending.horizon.radius'],
    ['infinite radius', (b) => { b.horizon.radius = Infinity; }, 'bending.horizon.radius'],
    ['NaN angle', (b) => { b.curve[0].angle = NaN; }, 'bending.curve[0].angle'],
    ['direction of 360°', (b) => { b.axis.direction = 360; }, 'bending.axis.direction'],
    ['unknown field', (b) => { b.curve[0].weight = 2; }, 'bending.curve[0]'],
    ['missing horizon', (b) => { delete b.horizon; }, 'bending.horizon'],
    ['string factor', (b) => { b.exaggeration.foreground = '2'; }, 'bending.exaggeration.foreground'],
  ];

  for (const [what, edit, field] of cases) {
    it(`rejects ${what}, naming ${field}`, () => {
      const problems = bendingProblems(withChange(edit));
      expect(problems.length).toBeGreaterThan(0);
      expect(problems.some((p) => p.startsWith(`${field}:`))).toBe(true);
    });
  }

  it('says what is wrong in a plain sentence', () => {
    expect(bendingProblems(withChange((b) => { b.curve[1].angle = 95; }))).toEqual(['bending.curve[1].angle: must be an angle from −89° to 89°']);
    expect(bendingProblems(withChange((b) => { b.curve[2].distance = 3; })))
      .toEqual(['bending.curve[2].distance: must be greater than the distance of the point before it (12000)']);
  });

  it('accepts exactly 32 points and 89°', () => {
    expect(bendingProblems(withChange((b) => {
      b.curve = Array.from({ length: MAX_CURVE_POINTS }, (_, i) => ({ distance: i * 10, angle: i % 2 ? 89 : -89 }));
    }))).toEqual([]);
  });
});
