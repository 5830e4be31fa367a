/** The fold-free step search (src/core/deformation/step-search.ts): the local check before doubling K. */
import { describe, it, expect } from 'vitest';
import { deformRowsInto, emptyDisplacement, foldFreeGrid, type Displacement, type GridPoints } from '../../src/core/deformation';
import { foldFreeStepCount, nextStepCount } from '../../src/core/deformation/fold-free';
import { FOLD_BLOCK, foldedBlocks, foldedCellsInBlocks } from '../../src/core/deformation/step-search';
import { detectFoldOver } from '../../src/core/foldover';
import type { DeformationParams } from '../../src/core/deformation/params';
import type { ControlPoint } from '../../src/core/handle';
import { grid, rotation } from './fold-fixtures';

const IDW3: DeformationParams = { method: 'idw', exponent: 3, alpha: 1, influenceRadius: null, preventFolds: true };
const MLS: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null, preventFolds: true };

const withSteps = (g: GridPoints, cps: readonly ControlPoint[], prm: DeformationParams, K: number): Displacement => {
  const out = emptyDisplacement(g.width, g.height);
  deformRowsInto(g, cps, prm, out, 0, g.height, K);
  return out;
};

/** The search as it was before: from foldFreeStepCount's estimate, every doubling evaluated on the whole grid. */
function unchecked(g: GridPoints, cps: readonly ControlPoint[], prm: DeformationParams) {
  let best = 0, bestFolds = Infinity, evaluations = 0, passes = 0;
  for (let K = foldFreeStepCount(cps, prm); K > 0;) {
    const folds = detectFoldOver(g, withSteps(g, cps, prm, K)).foldedCells;
    evaluations++; passes += K;
    const next = nextStepCount(K, folds, bestFolds);
    if (folds < bestFolds) { best = K; bestFolds = folds; }
    K = next;
  }
  return { steps: best, folds: bestFolds, evaluations, passes };
}

describe('fold-free step search', () => {
  const g = grid(97, 97, 40);

  it('counts the folded cells of chosen blocks as the whole grid does', () => {
    const cps = rotation(120), K = foldFreeStepCount(cps, IDW3);
    const fold = detectFoldOver(g, withSteps(g, cps, IDW3, K));
    expect(fold.foldedCells).toBeGreaterThan(0);
    const blocks = foldedBlocks(fold.flags, g.width, g.height);
    const cw = g.width - 1, bw = Math.ceil(cw / FOLD_BLOCK);
    // Every folded cell lies in a listed block, and nothing else is listed.
    let inBlocks = 0;
    fold.flags.forEach((f, i) => {
      const c = i % cw, r = (i - c) / cw;
      if (f) { expect(blocks).toContain(Math.floor(r / FOLD_BLOCK) * bw + Math.floor(c / FOLD_BLOCK)); inBlocks++; }
    });
    expect(inBlocks).toBe(fold.foldedCells);
    // The blocks alone, evaluated point by point, fold the same cells (float64 here, the kernel there: a sliver may
    // tip either way, so allow one cell in a hundred).
    const local = foldedCellsInBlocks(g, blocks, cps, IDW3, K);
    expect(Math.abs(local - fold.foldedCells)).toBeLessThanOrEqual(Math.max(1, fold.foldedCells / 100));
    // One block more, with no fold in it, adds nothing.
    const empty = [...Array(bw * bw).keys()].find((b) => !blocks.includes(b))!;
    expect(foldedCellsInBlocks(g, [...blocks, empty], cps, IDW3, K)).toBe(local);
  });

  // The search as it was, from the estimate, removes every fold here: so must the search from a quarter of it, in at
  // most half the passes.
  for (const [deg, r, prm] of [[55, 900, IDW3], [55, 900, MLS], [55, 900, { ...MLS, influenceRadius: 2500 }], [70, 600, IDW3],
    [70, 600, { ...IDW3, influenceRadius: 2500 }], [90, 900, MLS], [90, 900, { ...MLS, influenceRadius: 2500 }]] as const) {
    it(`${deg}° ${prm.method} R=${prm.influenceRadius}, ring of ${r} m: no fold, in at most half the passes of a search from the estimate`, async () => {
      const cps = rotation(deg, r), before = unchecked(g, cps, prm);
      expect(before.folds).toBe(0);
      let passes = 0;
      const d = await foldFreeGrid(g, cps, prm, (K) => { passes += K; return withSteps(g, cps, prm, K); });
      expect(detectFoldOver(g, d).foldedCells).toBe(0);
      expect(passes).toBeLessThanOrEqual(before.passes / 2);
    });
  }

  // Where the mesh cannot follow the twist, folds remain whatever K: the search ends about where the one from the
  // estimate did (then the fold repair removes them, tests/unit/fold-repair.test.ts).
  for (const [deg, r, prm] of [[90, 900, IDW3], [120, 900, IDW3], [120, 900, MLS], [100, 700, { ...MLS, influenceRadius: 2500 }],
    [130, 1100, MLS]] as const) {
    it(`${deg}° ${prm.method} R=${prm.influenceRadius}, ring of ${r} m: steps that fold within 10% of a search from the estimate, in fewer passes, then repaired`, async () => {
      const cps = rotation(deg, r), before = unchecked(g, cps, prm);
      let passes = 0, searched = Infinity;
      const d = await foldFreeGrid(g, cps, prm, (K) => {
        passes += K;
        const out = withSteps(g, cps, prm, K);
        searched = Math.min(searched, detectFoldOver(g, out).foldedCells);
        return out;
      });
      expect(searched).toBeGreaterThan(0);
      expect(searched).toBeLessThanOrEqual(1.1 * before.folds + 2);
      expect(passes).toBeLessThan(before.passes);
      expect(d.repaired).toBe(true);
      expect(detectFoldOver(g, d).foldedCells).toBe(0);
    });
  }
});
