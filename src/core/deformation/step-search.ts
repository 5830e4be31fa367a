/**
 * The search for the fold-free step count K on a grid (docs/deformation.md §7), shared by the core's grid evaluators,
 * the GPU and the CLI's streamed export (FoldFreeSearch: from a quarter of foldFreeStepCount's bound, doubled; see
 * there). Doubling K costs 2K passes over the whole grid, and where
 * the mesh cannot follow a tight twist it removes nothing; so before each doubling the doubled steps are evaluated
 * only on the blocks of cells that fold now (a few hundred points), and the search stops when they fold no fewer
 * cells there than the best result so far: the folded cells of those blocks are a lower bound of the whole grid's.
 */
import type { ControlPoint } from '../handle';
import type { DeformationParams } from './params';
import type { Displacement, GridPoints } from './reference';
import { FOLD_FREE_MAX_STEPS, fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan, foldFreeStepCount, nextStepCount } from './fold-free';
import { detectFoldOver } from '../foldover';

/** Cells per side of a block of the fold count: the GPU sums its fold flags per block of this size. */
export const FOLD_BLOCK = 16;

/** Adds to `into` the blocks (FOLD_BLOCK² cells, row-major over ⌈(width−1)/FOLD_BLOCK⌉ columns of the whole grid)
 *  holding a folded cell of `flags`: the (width − 1) × rows cell flags of detectFoldOver for cell rows row0 on. */
export function addFoldedBlocks(into: Set<number>, flags: Uint8Array, width: number, rows: number, row0 = 0): void {
  const cw = Math.max(width - 1, 0), bw = Math.ceil(cw / FOLD_BLOCK);
  for (let r = 0; r < rows; r++) {
    const o = r * cw, br = Math.floor((row0 + r) / FOLD_BLOCK) * bw;
    for (let c = 0; c < cw; c++) if (flags[o + c]) into.add(br + Math.floor(c / FOLD_BLOCK));
  }
}

/** The blocks holding a folded cell of a whole grid's flags (detectFoldOver), in order. */
export function foldedBlocks(flags: Uint8Array, width: number, height: number): number[] {
  const seen = new Set<number>();
  addFoldedBlocks(seen, flags, width, Math.max(height - 1, 0));
  return [...seen].sort((x, y) => x - y);
}

/**
 * Folded cells, after `steps` fold-free steps, within the given blocks (indices over ⌈(W−1)/FOLD_BLOCK⌉ block columns),
 * evaluated point by point in float64 (fastFoldFreeHorizontal) on each block's vertices alone.
 */
export function foldedCellsInBlocks(grid: GridPoints, blocks: readonly number[], cps: readonly ControlPoint[],
  params: DeformationParams, steps: number): number {
  const { width: W, height: H, transform: a } = grid;
  const bw = Math.ceil(Math.max(W - 1, 0) / FOLD_BLOCK);
  const plan = fastFoldFreePlan(foldFreePlan(cps, params, steps), params);
  const out = new Float64Array(2);
  let folded = 0;
  for (const b of blocks) {
    const bc = b % bw, br = (b - bc) / bw;
    const c0 = bc * FOLD_BLOCK, r0 = br * FOLD_BLOCK;
    const w = Math.min(W - 1, c0 + FOLD_BLOCK) - c0 + 1, h = Math.min(H - 1, r0 + FOLD_BLOCK) - r0 + 1;
    if (w < 2 || h < 2) continue;
    const n = w * h, z = new Float32Array(n);
    const d: Displacement = { width: w, height: h, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
    for (let r = 0; r < h; r++) {
      for (let c = 0; c < w; c++) {
        const i = r * w + c, col = c0 + c, row = r0 + r, zi = grid.elevations[row * W + col];
        z[i] = zi;
        if (zi !== zi) continue;
        fastFoldFreeHorizontal(a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], zi, plan, params, out);
        d.dx[i] = out[0]; d.dy[i] = out[1];
      }
    }
    const sub: GridPoints = { width: w, height: h, elevations: z,
      transform: [a[0] + c0 * a[1] + r0 * a[2], a[1], a[2], a[3] + c0 * a[4] + r0 * a[5], a[4], a[5]] };
    folded += detectFoldOver(sub, d).foldedCells;
  }
  return folded;
}

/** Above this share of the grid's blocks, the local check would cost about as much as the pass it saves. */
export const LOCAL_CHECK_MAX_SHARE = 0.25;

/** The search starts at this fraction of foldFreeStepCount's estimate (see FoldFreeSearch). */
const START_FRACTION = 1 / 4;

/** A doubling the search proposes: evaluate `next` steps, unless the local check (confirm) says it cannot pay. */
export interface StepProposal { next: number }

/**
 * The step count search, for any evaluator (the core's grid functions, the GPU, the CLI's streamed export): it says
 * which K to evaluate, the evaluator counts the folded cells, and, before a doubling, the folded cells of the doubled
 * steps on the blocks that fold now (foldedCellsInBlocks, or null where the evaluator cannot tell).
 *
 * foldFreeStepCount's estimate bounds every step's displacement gradient in the continuum, and is loose: on the
 * paper's 55° turn, 2 steps leave no folded cell where it asks for 7 (MLS), and 3 reach the 3 cells that no count
 * removes where it asks for 11 (IDW t = 3). So the search starts at a quarter of it and doubles:
 * - below the estimate, while the doubled steps fold fewer cells than the best so far on the blocks that fold;
 * - from the estimate on, while the last doubling removed more than 20% of the folded cells (nextStepCount) and the
 *   doubled steps fold fewer cells on those blocks than the best so far (else the doubled result could be neither
 *   kept nor lead further).
 * The mesh check decides what is kept: the K with the fewest folded cells.
 */
export class FoldFreeSearch {
  readonly estimate: number;
  readonly first: number;
  best = 0;
  bestFolds = Infinity;

  constructor(cps: readonly ControlPoint[], params: DeformationParams) {
    this.estimate = foldFreeStepCount(cps, params);
    this.first = Math.max(1, Math.ceil(this.estimate * START_FRACTION));
  }

  /** Records that K steps left `folds` folded cells; the doubling to check next, or null to stop. */
  record(K: number, folds: number): StepProposal | null {
    const before = this.bestFolds;
    if (folds < this.bestFolds) { this.best = K; this.bestFolds = folds; }
    if (folds === 0 || K >= FOLD_FREE_MAX_STEPS) return null;
    if (K >= this.estimate && nextStepCount(K, folds, before) === 0) return null;
    return { next: Math.min(FOLD_FREE_MAX_STEPS, 2 * K) };
  }

  /** The K to evaluate next (0: stop), given the doubled steps' folded cells on the blocks that fold now. */
  confirm(p: StepProposal, localFolds: number | null): number {
    return localFolds === null || localFolds < this.bestFolds ? p.next : 0;
  }
}

/** The blocks to check locally, or null when they are too many for the check to pay. */
export function blocksToCheck(blocks: readonly number[], width: number, height: number): readonly number[] | null {
  const bw = Math.ceil(Math.max(width - 1, 0) / FOLD_BLOCK), bh = Math.ceil(Math.max(height - 1, 0) / FOLD_BLOCK);
  return blocks.length > LOCAL_CHECK_MAX_SHARE * bw * bh ? null : blocks;
}

/** The search as the core's grid evaluators run it: `next` records a result and says which K to evaluate next. */
export function stepSearch(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams) {
  const search = new FoldFreeSearch(cps, params);
  let best: Displacement | null = null, bestBlocks: number[] = [];
  return {
    first: search.first,
    /** Records the result of K steps; the next K to try, or 0 to stop. */
    next(K: number, d: Displacement): number {
      const fold = detectFoldOver(grid, d);
      const folded = foldedBlocks(fold.flags, grid.width, grid.height);
      if (fold.foldedCells < search.bestFolds) { best = { ...d, steps: K }; bestBlocks = folded; }
      const p = search.record(K, fold.foldedCells);
      if (!p) return 0;
      const blocks = blocksToCheck(folded, grid.width, grid.height);
      return search.confirm(p, blocks && foldedCellsInBlocks(grid, blocks, cps, params, p.next));
    },
    best: (): Displacement => best!,
    /** The blocks where the best result folds (none: it folds no cell). */
    bestBlocks: (): readonly number[] => bestBlocks,
  };
}
