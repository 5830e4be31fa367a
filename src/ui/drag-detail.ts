/**
 * The level of detail while a handle is dragged (the paper's use of the Gaussian pyramid: edit on a coarser level,
 * refine when done). Without a GPU (SwiftShader, a VM, a remote desktop) a frame costs about 4 µs per mesh vertex, so
 * the level shown can take 600 ms from a pointer move to the screen. While a handle is dragged the view draws and
 * deforms a coarser pyramid level instead, chosen so that one drag step stays within DRAG_STEP_BUDGET_MS; on release
 * it goes back to the level shown. The choice starts from a vertex budget and then follows the steps' measured times.
 * Pure (no DOM): view-sync.ts feeds it the times.
 */

/** A drag step (pointer move → the frame on screen) should take at most this long. */
export const DRAG_STEP_BUDGET_MS = 150;
/** The first guess without a GPU: a drag step drawing this many vertices takes about 100 ms on SwiftShader on two
 *  cores (measured: 38k vertices 200–280 ms, 9.5k about 50 ms, pointer move to painted frame). */
export const SOFTWARE_DRAG_VERTICES = 30_000;
/** Never coarser than this many vertices: below it the shape being dragged is no longer recognisable. */
export const MIN_DRAG_VERTICES = 2_000;
/** Steps timed before the level is changed in the middle of a drag. */
const STEPS_PER_DECISION = 3;

/** Vertices of pyramid level `level` of a width × height DEM (each level halves both sides, src/core/pyramid.ts). */
export function levelVertices(width: number, height: number, level: number): number {
  let w = width, h = height;
  for (let l = 0; l < level; l++) { w = Math.floor(w / 2); h = Math.floor(h / 2); }
  return w * h;
}

const median = (a: readonly number[]) => { const s = [...a].sort((x, y) => x - y); return s[s.length >> 1]; };

export class DragDetail {
  /** Largest vertex count a drag may draw; Infinity: the level shown (a GPU keeps up). */
  private budget: number;
  private steps: number[] = [];
  private allSteps: number[] = [];

  constructor(software: boolean) {
    this.budget = software ? SOFTWARE_DRAG_VERTICES : Infinity;
  }

  /** The pyramid level to drag on: the finest level at or above `shown` within the budget (and not coarser than
   *  MIN_DRAG_VERTICES allows, nor than the coarsest level). */
  level(width: number, height: number, shown: number, levelCount: number): number {
    let l = shown;
    while (l + 1 < levelCount && levelVertices(width, height, l) > this.budget
      && levelVertices(width, height, l + 1) >= MIN_DRAG_VERTICES) l++;
    return l;
  }

  /** Records one drag step drawn with `vertices` vertices; true when the level should change now (too slow). */
  record(ms: number, vertices: number): boolean {
    this.steps.push(ms);
    this.allSteps.push(ms);
    if (this.steps.length < STEPS_PER_DECISION) return false;
    const m = median(this.steps);
    this.steps = [];
    if (m <= DRAG_STEP_BUDGET_MS || vertices / 4 < MIN_DRAG_VERTICES) return false;
    // Frame time grows with the vertices: a quarter of them (one level coarser) per halving of the excess.
    this.budget = Math.min(this.budget, vertices / 4);
    return true;
  }

  /** The drag ended: when its steps were far within budget, the next drag may draw more detail. */
  end(vertices: number): void {
    if (this.allSteps.length >= STEPS_PER_DECISION && median(this.allSteps) < DRAG_STEP_BUDGET_MS / 5 && Number.isFinite(this.budget)) {
      this.budget = Math.max(this.budget, vertices * 4);
    }
    this.steps = [];
    this.allSteps = [];
  }
}
