/** The mesh guard (mesh-guard.ts) and the fold repair of Prevent folds (fold-repair.ts). */
import { describe, it, expect } from 'vitest';
import fc from 'fast-check';
import { deformGrid, deformRowsInto, emptyDisplacement, type Displacement, type GridPoints } from '../../src/core/deformation';
import { GUARD_MIN_AREA, guardMove, triangleBound } from '../../src/core/deformation/mesh-guard';
import { REPAIR_MARGIN, foldRepairs } from '../../src/core/deformation/fold-repair';
import { FOLD_BLOCK, foldedBlocks } from '../../src/core/deformation/step-search';
import { detectFoldOver } from '../../src/core/foldover';
import type { DeformationParams } from '../../src/core/deformation/params';
import { grid, rotation } from './fold-fixtures';

const IDW3: DeformationParams = { method: 'idw', exponent: 3, alpha: 1, influenceRadius: null, preventFolds: true };
const MLS: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null, preventFolds: true };

const cross = (ax: number, ay: number, bx: number, by: number) => ax * by - ay * bx;

describe('mesh guard', () => {
  const v = fc.double({ min: -3, max: 3, noNaN: true });
  const vec = fc.tuple(v, v);

  it('property: any share of the bound for each vertex keeps the triangle above the least area, and the bound is tight', () => {
    fc.assert(fc.property(vec, vec, vec, vec, vec, fc.tuple(fc.double({ min: 0, max: 1, noNaN: true }), fc.double({ min: 0, max: 1, noNaN: true }),
      fc.double({ min: 0, max: 1, noNaN: true })), ([e1x, e1y], [e2x, e2y], ua, ub, uc, [la, lb, lc]) => {
      const A = cross(e1x, e1y, e2x, e2y);
      if (Math.abs(A) < 0.05) return;
      const o = Math.sign(A), floor = 0.01 * Math.abs(A);
      const s = triangleBound(e1x, e1y, e2x, e2y, ua[0], ua[1], ub[0], ub[1], uc[0], uc[1], o, floor);
      expect(s).toBeGreaterThanOrEqual(0);
      expect(s).toBeLessThanOrEqual(1);
      // The vertices moved by λ·s·u, each its own λ: the area stays at or above the floor.
      const area = (a: number, b: number, c: number) => o * cross(e1x + b * ub[0] - a * ua[0], e1y + b * ub[1] - a * ua[1],
        e2x + c * uc[0] - a * ua[0], e2y + c * uc[1] - a * ua[1]);
      expect(area(la * s, lb * s, lc * s)).toBeGreaterThanOrEqual(floor * (1 - 1e-9) - 1e-12);
      // Tight: a little more than s, one of the eight corners goes below it.
      if (s < 1) {
        const t = Math.min(1, s * 1.01 + 1e-9);
        let least = Infinity;
        for (let m = 0; m < 8; m++) least = Math.min(least, area(m & 1 ? t : 0, m & 2 ? t : 0, m & 4 ? t : 0));
        expect(least).toBeLessThan(floor);
      }
    }), { numRuns: 2000, seed: 7 });
  });

  it('property: on a grid, no move guarded by guardMove takes a triangle below the least area', () => {
    fc.assert(fc.property(fc.array(fc.double({ min: -60, max: 60, noNaN: true }), { minLength: 2 * 64, maxLength: 2 * 64 }),
      fc.integer({ min: 1, max: 4 }), (moves, rounds) => {
        const W = 8, H = 8, t = [0, 10, 0, 0, 0, -10], z = new Float32Array(W * H).fill(0);
        const ax = new Float64Array(W * H), ay = new Float64Array(W * H), lambda = new Float64Array(W * H);
        for (let k = 0; k < rounds; k++) {
          const ux = moves.slice(0, 64).map((m, i) => m * Math.cos(i + k)), uy = moves.slice(64).map((m, i) => m * Math.sin(i - k));
          guardMove(W, H, t, z, ax, ay, ux, uy, lambda);
          for (let i = 0; i < W * H; i++) { ax[i] += lambda[i] * ux[i]; ay[i] += lambda[i] * uy[i]; }
        }
        const d: Displacement = { width: W, height: H, dx: Float32Array.from(ax), dy: Float32Array.from(ay), dz: new Float32Array(W * H) };
        expect(detectFoldOver({ width: W, height: H, elevations: z, transform: t as GridPoints['transform'] }, d).foldedCells).toBe(0);
      }), { numRuns: 300, seed: 11 });
  });

  it('leaves λ = 1 where the move squeezes no triangle, and 0 at a triangle already at the least area', () => {
    const W = 3, H = 3, t = [0, 10, 0, 0, 0, -10], z = new Float32Array(9);
    const lambda = new Float64Array(9), zero = new Float64Array(9);
    // A small translation (a fifth of a cell: no vertex moving alone by it squeezes a triangle below the floor).
    const shift = new Float64Array(9).fill(2);
    guardMove(W, H, t, z, zero, zero, shift, shift, lambda);
    expect([...lambda]).toEqual(new Array(9).fill(1));
    // Vertex (1, 1) moved almost onto vertex (2, 0): the triangles they share are degenerate.
    const ax = new Float64Array(9), ay = new Float64Array(9);
    ax[4] = 10; ay[4] = 10 * (1 - GUARD_MIN_AREA / 4);
    guardMove(W, H, t, z, ax, ay, zero, zero, lambda);
    expect(lambda[4]).toBe(0);
  });
});

/** The K-step result without the repair, and which vertices the repair moved (by more than 1 mm). */
function unrepaired(g: GridPoints, cps: Parameters<typeof deformGrid>[1], prm: DeformationParams, d: Displacement) {
  const plain = emptyDisplacement(g.width, g.height);
  deformRowsInto(g, cps, prm, plain, 0, g.height, d.steps);
  const moved: number[] = [];
  for (let i = 0; i < d.dx.length; i++) if (Math.hypot(d.dx[i] - plain.dx[i], d.dy[i] - plain.dy[i]) > 1e-3) moved.push(i);
  return { plain, moved };
}

describe('fold repair', () => {
  const g = grid(97, 97, 40);

  for (const [deg, r, prm, share] of [[90, 900, IDW3, 0.01], [120, 900, IDW3, 0.03], [120, 900, MLS, 0.05], [130, 1100, MLS, 0.1]] as const) {
    it(`${deg}° ${prm.method}, ring of ${r} m: the steps fold, the repair leaves no fold and moves under ${share * 100}% of the vertices, near the folds`, () => {
      const cps = rotation(deg, r);
      const d = deformGrid(g, cps, prm);
      const { plain, moved } = unrepaired(g, cps, prm, d);
      const before = detectFoldOver(g, plain);
      expect(before.foldedCells).toBeGreaterThan(0);
      expect(d.repaired).toBe(true);
      expect(detectFoldOver(g, d).foldedCells).toBe(0);
      expect(moved.length).toBeGreaterThan(0);
      expect(moved.length).toBeLessThan(share * g.width * g.height);
      // Every moved vertex lies within the repair's margin of a block that folded.
      const blocks = foldedBlocks(before.flags, g.width, g.height), bw = Math.ceil((g.width - 1) / FOLD_BLOCK);
      for (const i of moved) {
        const c = i % g.width, row = (i - c) / g.width;
        const near = blocks.some((b) => {
          const bc = b % bw, br = (b - bc) / bw;
          return c >= bc * FOLD_BLOCK - REPAIR_MARGIN && c <= (bc + 1) * FOLD_BLOCK + REPAIR_MARGIN
            && row >= br * FOLD_BLOCK - REPAIR_MARGIN && row <= (br + 1) * FOLD_BLOCK + REPAIR_MARGIN;
        });
        expect(near).toBe(true);
      }
    });
  }

  it('stays within its budget: a region that would cost more is left as it is (its folds reported)', () => {
    const cps = rotation(90, 900);
    const d = deformGrid(g, cps, IDW3);
    const { plain } = unrepaired(g, cps, IDW3, d);
    const blocks = foldedBlocks(detectFoldOver(g, plain).flags, g.width, g.height);
    const budget = { left: 1000 };
    expect(foldRepairs(g, cps, IDW3, d.steps!, blocks, budget)).toEqual([]);
    expect(budget.left).toBe(1000);
  });
});
