/** params.preventFolds (src/core/deformation/fold-free.ts, docs/deformation.md §7): no folded cell, handles on target. */
import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { deformGrid, deformGridReference, deformRowsInto, displacementAt, emptyDisplacement, type Displacement, type GridPoints } from '../../src/core/deformation';
import { applyRepairs, foldRepairs } from '../../src/core/deformation/fold-repair';
import { foldedBlocks } from '../../src/core/deformation/step-search';
import { DETOUR_CLEARANCE, detours, foldFreeStepCount, FOLD_FREE_MAX_STEPS } from '../../src/core/deformation/fold-free';
import { detectFoldOver } from '../../src/core/foldover';
import { deformationField } from '../../src/core/deformation/field';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ControlPoint, Vec3 } from '../../src/core/handle';
import { grid, point, rotation } from './fold-fixtures';

/** Largest distance of a handle's deformed position from its target (vertical handles: in z only, since the other
 *  handles move the terrain under them sideways by design). */
function worstResidual(cps: readonly ControlPoint[], prm: DeformationParams, steps?: number): number {
  let worst = 0;
  for (const c of cps) {
    const d = displacementAt(c.p, cps, prm, steps);
    const h = c.kind === 'vertical' ? 0 : Math.hypot(c.p[0] + d[0] - c.q[0], c.p[1] + d[1] - c.q[1]);
    worst = Math.max(worst, Math.hypot(h, c.p[2] + d[2] - c.q[2]));
  }
  return worst;
}

const IDW3: DeformationParams = { method: 'idw', exponent: 3, alpha: 1, influenceRadius: null };
const MLS: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null };

/** The reference with fast's step count, and where fast was repaired, the fold repair of the reference's own folded
 *  blocks (fold-repair.ts evaluates its patches in float64 itself: they must not depend on the kernel's result). */
function repairedReference(g: GridPoints, cps: readonly ControlPoint[], prm: DeformationParams, fast: Displacement): Displacement {
  const ref = deformGridReference(g, cps, prm, fast.steps);
  if (fast.repaired) applyRepairs(ref, foldRepairs(g, cps, prm, fast.steps!, foldedBlocks(detectFoldOver(g, ref).flags, g.width, g.height)));
  return ref;
}

describe('Prevent folds', () => {
  const g = grid(97, 97, 40); // 3.84 km square

  // Plain IDW/MLS fold every one of these. At 55° the steps leave no fold at all; at 90° and 120° IDW (t = 3) and MLS
  // at 120° the steps squeeze a few cells between the turning ring and the fixed counterweights into slivers that flip,
  // which the 40 m mesh cannot resolve however many steps are taken (docs/deformation.md §7): the fold repair
  // untangles them, moving only the vertices of a small patch around each.
  const repairedHere = new Set(['idw 90', 'idw 120', 'mls 120']);
  for (const deg of [55, 90, 120]) {
    for (const base of [IDW3, MLS, { ...IDW3, influenceRadius: 2500 }, { ...MLS, influenceRadius: 2500 }]) {
      const repair = repairedHere.has(`${base.method} ${deg}`) && base.influenceRadius === null;
      it(`rotating a ring of six handles by ${deg}°, ${base.method} t=${base.exponent} R=${base.influenceRadius}: no fold${repair ? ' (repaired)' : ''}, handles on target`, () => {
        const cps = rotation(deg);
        const plain = detectFoldOver(g, deformGrid(g, cps, base)).foldedCells;
        expect(plain).toBeGreaterThan(50);
        const prm = { ...base, preventFolds: true };
        const d = deformGrid(g, cps, prm);
        expect(detectFoldOver(g, d).foldedCells).toBe(0);
        if (repair) expect(d.repaired).toBe(true);
        expect(d.steps).toBeGreaterThanOrEqual(1);
        expect(worstResidual(cps, prm, d.steps)).toBeLessThan(1e-3);
      });
    }
  }

  it('property: random handles and turns, every method: no fold at all, every handle within 1 mm of its target', () => {
    const totals = { plain: 0, repaired: 0, runs: 0 };
    const small = grid(41, 41, 50); // 2 km square
    // Handles in distinct cells of a 5 × 5 lattice of 400 m (jittered ±100 m, so at least 200 m apart); the moved ones
    // turn together about a random pivot by up to ±150° (plus up to 200 m each), which folds plain IDW/MLS often.
    const h = fc.record({
      cell: fc.integer({ min: 0, max: 24 }),
      jx: fc.double({ min: -100, max: 100, noNaN: true }), jy: fc.double({ min: -100, max: 100, noNaN: true }),
      nx: fc.double({ min: -200, max: 200, noNaN: true }), ny: fc.double({ min: -200, max: 200, noNaN: true }),
      dz: fc.double({ min: -200, max: 200, noNaN: true }), moved: fc.integer({ min: 0, max: 3 }).map((k) => k > 0),
      vertical: fc.integer({ min: 0, max: 4 }).map((k) => k === 0),
    });
    const turn = fc.record({
      deg: fc.double({ min: -150, max: 150, noNaN: true }),
      cx: fc.double({ min: -600, max: 600, noNaN: true }), cy: fc.double({ min: -600, max: 600, noNaN: true }),
    });
    const configuration = fc.tuple(fc.uniqueArray(h, { minLength: 2, maxLength: 6, selector: (c) => c.cell }), turn)
      .map(([hs, { deg, cx, cy }]) => hs.map(({ cell, jx, jy, nx, ny, dz, moved, vertical }): ControlPoint => {
        const x = ((cell % 5) - 2) * 400 + jx, y = (Math.floor(cell / 5) - 2) * 400 + jy;
        const p: Vec3 = [x, y, 1000];
        if (vertical) return { kind: 'vertical', p, q: [x, y, 1000 + dz], radius: 0, strength: 0 };
        const t = (deg * Math.PI) / 180, ex = x - cx, ey = y - cy;
        const q: Vec3 = [cx + Math.cos(t) * ex - Math.sin(t) * ey + nx, cy + Math.sin(t) * ex + Math.cos(t) * ey + ny, 1000 + dz];
        return point(p, moved ? q : p);
      }));
    const params = fc.record({
      method: fc.constantFrom('idw' as const, 'mls' as const), exponent: fc.constantFrom(1.5, 2, 3),
      alpha: fc.constantFrom(0.75, 1, 1.5), influenceRadius: fc.constantFrom(null, 800, 2000),
    });
    fc.assert(fc.property(configuration, params, (cps, base: DeformationParams) => {
      // Distinct targets, and paths that do not meet (the guarantee's condition; meeting paths take the most steps).
      const hs = cps.filter((c) => c.kind !== 'vertical');
      for (let i = 0; i < hs.length; i++) for (let j = i + 1; j < hs.length; j++) {
        if (Math.hypot(hs[i].q[0] - hs[j].q[0], hs[i].q[1] - hs[j].q[1]) < 100) return;
      }
      if (foldFreeStepCount(cps, { ...base, preventFolds: true }) >= FOLD_FREE_MAX_STEPS) return;
      const prm = { ...base, preventFolds: true };
      const d = deformGrid(small, cps, prm);
      const plain = detectFoldOver(small, deformGrid(small, cps, base)).foldedCells;
      expect(detectFoldOver(small, d).foldedCells).toBe(0);
      totals.plain += plain; totals.runs++;
      if (d.repaired) totals.repaired++;
      expect(worstResidual(cps, prm, d.steps)).toBeLessThan(1e-3);
    }), { numRuns: 200, seed: 61 });
    // Measured: 6322 folded cells plain; the steps alone left 1665 (twists at the handles finer than the 50 m mesh), and
    // the fold repair removed those (docs/deformation.md §7).
    expect(totals.plain).toBeGreaterThan(1000);
    expect(totals.repaired).toBeGreaterThan(0);
  });

  it('the fast path equals the reference with the option on (same step count)', () => {
    const small = grid(33, 29, 60);
    // With a moved radial handle (its field follows it to its target; no other handle in its disc) and a vertical one.
    const cps = [...rotation(90, 500),
      { kind: 'radial' as const, p: [0, 0, 1000] as Vec3, q: [40, -30, 1000] as Vec3, radius: 300, strength: 0.6 },
      { kind: 'vertical' as const, p: [100, -200, 1000] as Vec3, q: [100, -200, 1100] as Vec3, radius: 0, strength: 0 }];
    for (const base of [IDW3, MLS, { ...MLS, influenceRadius: 1500 }]) {
      const prm = { ...base, preventFolds: true };
      const fast = deformGrid(small, cps, prm);
      const ref = repairedReference(small, cps, prm, fast);
      expect(detectFoldOver(small, fast).foldedCells).toBe(0);
      let worst = 0;
      for (let i = 0; i < ref.dx.length; i++) {
        worst = Math.max(worst, Math.abs(fast.dx[i] - ref.dx[i]), Math.abs(fast.dy[i] - ref.dy[i]), Math.abs(fast.dz[i] - ref.dz[i]));
      }
      expect(worst).toBeLessThan(1e-3);
      expect(worstResidual(cps, prm, fast.steps)).toBeLessThan(1e-3); // the radial handle too: its own field is 0 at q
    }
  });

  it('in bands of rows (as deformGridParallel hands them out) equals the whole grid, sub-bands of the kernel path included', () => {
    const big = grid(300, 260, 30); // 78,000 points: more than one of foldFreeRowsInto's sub-bands
    big.elevations[1234] = NaN;
    const cps = [...rotation(70, 1500),
      { kind: 'radial' as const, p: [0, 0, 1000] as Vec3, q: [60, -40, 1000] as Vec3, radius: 500, strength: 0.5 }];
    for (const base of [{ ...IDW3, exponent: 2.5 }, { ...MLS, alpha: 1.5 }, { ...MLS, alpha: 6, influenceRadius: 2500 }]) {
      const prm = { ...base, preventFolds: true };
      const whole = deformGrid(big, cps, prm);
      const banded = emptyDisplacement(big.width, big.height);
      for (let r = 0; r < big.height; r += 37) deformRowsInto(big, cps, prm, banded, r, Math.min(big.height, r + 37), whole.steps);
      for (let i = 0; i < whole.dx.length; i++) {
        if (Number.isNaN(whole.dx[i])) { expect(Number.isNaN(banded.dx[i])).toBe(true); continue; }
        expect(Math.abs(whole.dx[i] - banded.dx[i]) + Math.abs(whole.dy[i] - banded.dy[i]) + Math.abs(whole.dz[i] - banded.dz[i])).toBeLessThan(1e-6);
      }
    }
  });

  it('a rotated grid (no kernel: the float64 JS steps) equals the reference too', () => {
    const small = grid(25, 23, 60);
    const t = small.transform, c = Math.cos(0.3), s = Math.sin(0.3);
    small.transform = [t[0], c * t[1], -s * t[5], t[3], s * t[1], c * t[5]];
    const cps = rotation(90, 450);
    for (const base of [IDW3, { ...MLS, influenceRadius: 1500 }]) {
      const prm = { ...base, preventFolds: true };
      const fast = deformGrid(small, cps, prm), ref = repairedReference(small, cps, prm, fast);
      expect(detectFoldOver(small, fast).foldedCells).toBe(0);
      let worst = 0;
      for (let i = 0; i < ref.dx.length; i++) worst = Math.max(worst, Math.abs(fast.dx[i] - ref.dx[i]), Math.abs(fast.dy[i] - ref.dy[i]));
      expect(worst).toBeLessThan(1e-3);
    }
  });

  it('needs one step where nothing can fold, and is then the plain deformation (no radial handles)', () => {
    const small = grid(21, 21, 100);
    const cps = [point([0, 0, 1000], [30, 10, 1050]), point([800, 0, 1000], [800, 0, 1000])];
    for (const base of [IDW3, MLS]) {
      expect(foldFreeStepCount(cps, base)).toBe(1);
      const a = deformGrid(small, cps, { ...base, preventFolds: true }), b = deformGrid(small, cps, base);
      for (let i = 0; i < a.dx.length; i++) expect(Math.abs(a.dx[i] - b.dx[i]) + Math.abs(a.dy[i] - b.dy[i])).toBeLessThan(1e-3);
    }
  });

  it('keeps the vertical component and NaN cells of the plain deformation', () => {
    const small = grid(21, 21, 100);
    small.elevations[5] = NaN;
    const cps = rotation(90, 600);
    const a = deformGrid(small, cps, { ...MLS, preventFolds: true }), b = deformGrid(small, cps, MLS);
    expect(Number.isNaN(a.dx[5]) && Number.isNaN(a.dy[5]) && Number.isNaN(a.dz[5])).toBe(true);
    for (let i = 0; i < a.dz.length; i++) if (i !== 5) expect(a.dz[i]).toBe(b.dz[i]);
  });

  it('counts steps from the handles: more for larger relative drags; paths that would meet bow apart instead', () => {
    expect(foldFreeStepCount(rotation(55), IDW3)).toBeLessThan(foldFreeStepCount(rotation(120), IDW3));
    // An exact swap: straight, the paths meet half way (the bound would be infinite); with their detours the handles
    // stay DETOUR_CLEARANCE of their relative drag apart, and the bound is finite.
    const swap = [point([-100, 0, 0], [100, 0, 0]), point([100, 0, 0], [-100, 0, 0])];
    const n = detours(swap);
    expect(Math.hypot(n[0] - n[2], n[1] - n[3])).toBeCloseTo(DETOUR_CLEARANCE * 400, 6);
    expect(n[0]).toBeCloseTo(0, 9); // across the drags, not along them
    expect(foldFreeStepCount(swap, IDW3)).toBeLessThan(FOLD_FREE_MAX_STEPS);
    // Both land on their targets (the plain deformation of the swap cannot fold-free; the steps along the detours do).
    expect(worstResidual(swap, IDW3, foldFreeStepCount(swap, IDW3))).toBeLessThan(1e-3);
    // Paths that pass well apart keep straight.
    expect([...detours(rotation(120))].every((x) => x === 0)).toBe(true);
    expect(foldFreeStepCount([point([0, 0, 0], [0, 0, 0])], IDW3)).toBe(1);
  });
});

describe('deformationField', () => {
  it('equals displacementAt point by point, plain and fold-free, with every kind of handle', () => {
    const cps: ControlPoint[] = [...rotation(70, 600),
      { kind: 'radial', p: [0, 0, 1000], q: [30, -20, 1000], radius: 300, strength: 0.5 },
      { kind: 'vertical', p: [100, -250, 1000], q: [100, -250, 1200], radius: 0, strength: 0 }];
    for (const base of [IDW3, MLS, { ...MLS, influenceRadius: 1500 }]) {
      for (const prm of [base, { ...base, preventFolds: true }]) {
        const f = deformationField(cps, prm, 9);
        for (const v of [[10, 20, 1000], [-700, 300, 1100], [590, 120, 950], [0, 0, 1000]] as Vec3[]) {
          const a = f(v), b = displacementAt(v, cps, prm, 9);
          for (let k = 0; k < 3; k++) expect(Math.abs(a[k] - b[k])).toBeLessThan(1e-9);
        }
      }
    }
  });
});
