/**
 * The deformation for export and the CLI: the fast path of docs/deformation.md. Browser-safe (no Node APIs); the
 * multi-threaded Node variant is src/node/parallel-deform.ts.
 */
import type { ControlPoint } from '../handle';
import { deformGridReference, radialField, type Displacement, type GridPoints } from './reference';
import type { DeformationParams } from './params';
import { kernelRows, kernelSupports } from './kernel';
import { detours, fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan, foldFreeStepCount, type FoldFreePlan } from './fold-free';
import { foldedBlocks, stepSearch } from './step-search';
import { detectFoldOver } from '../foldover';
import { REPAIR_BUDGET, applyRepairs, foldRepairs } from './fold-repair';

export type { Displacement, GridPoints } from './reference';
export { displacementAt, deformGridReference } from './reference';
export { preloadKernel, kernelAvailable } from './kernel';

export function emptyDisplacement(width: number, height: number, make: (n: number) => Float32Array = (n) => new Float32Array(n)): Displacement {
  const n = width * height;
  return { width, height, dx: make(n), dy: make(n), dz: make(n) };
}

/**
 * Rows [row0, row1) of the displacement into `out`. The kernel (WASM SIMD, float32) where it can run, with the
 * horizontal part of MLS above KERNEL_MAX_MLS_ALPHA redone in float64; otherwise — no WASM SIMD, a browser main thread
 * before preloadKernel(), or a rotated grid — the float64 reference. With params.preventFolds, the fold-free
 * composition with `steps` steps (foldFreeStepCount's when absent).
 */
export function deformRowsInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number, steps?: number): void {
  if (params.preventFolds && cps.length > 0) { foldFreeRowsInto(g, cps, params, out, row0, row1, steps); return; }
  const W = g.width;
  if (cps.length === 0) {
    for (let i = row0 * W; i < row1 * W; i++) {
      const v = g.elevations[i] === g.elevations[i] ? 0 : NaN;
      out.dx[i] = v; out.dy[i] = v; out.dz[i] = v;
    }
    return;
  }
  if (kernelSupports(g)) {
    kernelRows(g, cps, params, out, row0, row1);
    if (params.method === 'mls' && params.alpha > KERNEL_MAX_MLS_ALPHA) mlsHorizontalInto(g, cps, params, out, row0, row1);
    return;
  }
  const t = g.transform;
  const part: GridPoints = {
    width: W, height: row1 - row0, elevations: g.elevations.subarray(row0 * W, row1 * W),
    transform: [t[0] + row0 * t[2], t[1], t[2], t[3] + row0 * t[5], t[4], t[5]],
  };
  const d = deformGridReference(part, cps, params);
  out.dx.set(d.dx, row0 * W); out.dy.set(d.dy, row0 * W); out.dz.set(d.dz, row0 * W);
}

/** Above this α the float32 kernel's rigid-MLS sums lose too much to cancellation (errors of metres at α = 5, far from
 *  the handles; ≤ 3 mm up to α = 4, tests/unit/deformation-kernel.test.ts), so the horizontal part is redone in
 *  float64 (the kernel's dz, IDW, stays). */
export const KERNEL_MAX_MLS_ALPHA = 4;

/** The horizontal rigid-MLS displacement of rows [row0, row1) in float64 (the one-step plan of fold-free.ts, with the
 *  radial fields of the plain definition: centred at p, evaluated at the grid point). */
function mlsHorizontalInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number): void {
  const plan = { ...foldFreePlan(cps, params, 1), radials: [] };
  horizontalRowsInto(g, plan, params, out, row0, row1, cps.filter((c) => c.kind === 'radial'));
}

/** dx, dy of rows [row0, row1) point by point in float64 (fastFoldFreeHorizontal of `plan`), plus the fields of
 *  `radialsAtV` evaluated at the grid point itself; NaN cells are left as they are. */
function horizontalRowsInto(g: GridPoints, plan: FoldFreePlan, params: DeformationParams, out: Displacement,
  row0: number, row1: number, radialsAtV: readonly ControlPoint[]): void {
  const fast = fastFoldFreePlan(plan, params);
  const W = g.width, a = g.transform, d = new Float64Array(2);
  for (let row = row0; row < row1; row++) {
    for (let col = 0; col < W; col++) {
      const i = row * W + col, z = g.elevations[i];
      if (z !== z) continue;
      const vx = a[0] + col * a[1] + row * a[2], vy = a[3] + col * a[4] + row * a[5];
      fastFoldFreeHorizontal(vx, vy, z, fast, params, d);
      let dx = d[0], dy = d[1];
      for (const c of radialsAtV) { const [rx, ry] = radialField([vx, vy, z], c); dx += rx; dy += ry; }
      out.dx[i] = dx; out.dy[i] = dy;
    }
  }
}

/** Points per sub-band of the fold-free steps: bounds their scratch memory (about 36 bytes a point). */
const FOLD_FREE_BAND_POINTS = 1 << 16;

/** Rows [row0, row1) of the fold-free composition (fold-free.ts) with K = steps: dz as usual, then the horizontal
 *  displacement: each step by the kernel evaluated where the earlier steps took the points (shifted evaluation),
 *  accumulated in float64, then the radial fields; without the kernel, point by point in float64 JS. */
function foldFreeRowsInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number, steps = foldFreeStepCount(cps, params)): void {
  const plainParams = { ...params, preventFolds: false };
  const plan = foldFreePlan(cps, params, steps);
  const W = g.width, a = g.transform;
  const kernelSteps = kernelSupports(g) && !(params.method === 'mls' && params.alpha > KERNEL_MAX_MLS_ALPHA);
  const points = cps.every((c) => c.kind === 'point');
  // The plain pass gives dz, and with point handles only (no vertical ones, which weigh in the plain field but not in
  // the steps, and no radial fields) step 0 too. dz is IDW whatever the method. IDW is linear in the drags, and step
  // 0 has the plain evaluation's handles and positions, so its field is the plain one over K (not where handles
  // take detours: step 0's increments are then not δ/K). MLS is not linear, so its plain pass is that of step 0's
  // handles, which start where the handles do, carrying the handles' whole vertical drags: its dx, dy are step 0 and
  // its dz the plain one. Otherwise MLS takes dz from an IDW pass, which costs less than its own.
  const mlsFirst = params.method === 'mls' && points && kernelSteps && plan.steps[0].length > 0;
  const plainCps = mlsFirst ? plan.steps[0].map((c, i): ControlPoint => ({ ...c, q: [c.q[0], c.q[1], cps[i].q[2]] })) : cps;
  deformRowsInto(g, plainCps, params.method === 'mls' && !mlsFirst ? { ...plainParams, method: 'idw' } : plainParams, out, row0, row1);
  if (!kernelSteps || plan.steps[0].length === 0) { horizontalRowsInto(g, plan, params, out, row0, row1, []); return; }
  // Sub-bands of about 64k points, each a grid of its own, so that the scratch arrays stay small whatever the grid
  // (each point's composition is independent of the others'); the kernel normalises lengths as for the whole grid.
  const rowsPer = Math.max(1, Math.floor(FOLD_FREE_BAND_POINTS / W)), cap = W * Math.min(rowsPer, row1 - row0);
  const K = plan.steps.length;
  const firstFromPlain = mlsFirst || (params.method === 'idw' && points && detours(cps).every((x) => x === 0));
  const firstDiv = mlsFirst ? 1 : K;
  const AX = new Float64Array(cap), AY = new Float64Array(cap);
  const SX = new Float32Array(cap), SY = new Float32Array(cap);
  const STEP = emptyDisplacement(W, Math.min(rowsPer, row1 - row0));
  for (let r0 = row0; r0 < row1; r0 += rowsPer) {
    const r1 = Math.min(row1, r0 + rowsPer), n = W * (r1 - r0);
    const part: GridPoints = { width: W, height: r1 - r0, elevations: g.elevations.subarray(r0 * W, r1 * W),
      transform: [a[0] + r0 * a[2], a[1], a[2], a[3] + r0 * a[5], a[4], a[5]] };
    const ax = AX.subarray(0, n), ay = AY.subarray(0, n);
    const shift = { dx: SX.subarray(0, n), dy: SY.subarray(0, n) };
    const step = { width: W, height: r1 - r0, dx: STEP.dx.subarray(0, n), dy: STEP.dy.subarray(0, n), dz: STEP.dz.subarray(0, n) };
    ax.fill(0); ay.fill(0); shift.dx.fill(0); shift.dy.fill(0);
    for (let k = 0; k < plan.steps.length; k++) {
      const cpsK = plan.steps[k];
      // (Arrays in locals: these loops run over every point once per step.)
      const sx = shift.dx, sy = shift.dy;
      if (k === 0 && firstFromPlain) {
        const px = out.dx, py = out.dy, o = r0 * W;
        for (let i = 0; i < n; i++) { const x = px[o + i] / firstDiv, y = py[o + i] / firstDiv; ax[i] = x; ay[i] = y; sx[i] = x; sy[i] = y; }
        continue;
      }
      kernelRows(part, cpsK, plainParams, step, 0, part.height, shift, g);
      const ux = step.dx, uy = step.dy;
      if (k + 1 < K) {
        for (let i = 0; i < n; i++) {
          const x = ax[i] + ux[i], y = ay[i] + uy[i];
          ax[i] = x; ay[i] = y; sx[i] = x; sy[i] = y;
        }
      } else {
        for (let i = 0; i < n; i++) { ax[i] += ux[i]; ay[i] += uy[i]; }
      }
    }
    const z = part.elevations, odx = out.dx, ody = out.dy, o = r0 * W;
    if (plan.radials.length === 0) {
      for (let i = 0; i < n; i++) if (z[i] === z[i]) { odx[o + i] = ax[i]; ody[o + i] = ay[i]; }
      continue;
    }
    for (let i = 0; i < n; i++) {
      const zi = z[i];
      if (zi !== zi) continue;
      const col = i % W, row = r0 + (i - col) / W;
      const vx = a[0] + col * a[1] + row * a[2], vy = a[3] + col * a[4] + row * a[5];
      let x = vx + ax[i], y = vy + ay[i];
      for (const c of plan.radials) { const [rx, ry] = radialField([x, y, zi], c); x += rx; y += ry; }
      odx[o + i] = x - vx; ody[o + i] = y - vy;
    }
  }
}

/**
 * The fold-free evaluation of a whole grid, with the step count FoldFreeSearch finds (step-search.ts: from a quarter
 * of foldFreeStepCount's bound, doubled while that still removes folded cells; a fold the mesh cannot resolve, where
 * the steps squeeze cells into slivers, stays however many steps are taken; docs/deformation.md §7). Returns the
 * result with the fewest folded cells, with its `steps`, and where that still folds, repaired (fold-repair.ts), so
 * that no cell folds. `evaluate(K)` fills the displacement with K steps.
 */
export async function foldFreeGrid(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  evaluate: (steps: number) => Displacement | Promise<Displacement>): Promise<Displacement> {
  const search = stepSearch(grid, cps, params);
  for (let K = search.first; K > 0; K = search.next(K, await evaluate(K)));
  return repaired(grid, cps, params, search.best(), search.bestBlocks());
}

/** The K-step result `d` with its folded blocks repaired (fold-repair.ts); `d` itself where none fold. The patches are
 *  float64 and the grid around them the kernel's float32: should a sliver at a patch's edge tip, its block is
 *  repaired in a second round. */
function repaired(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, d: Displacement,
  blocks: readonly number[]): Displacement {
  if (blocks.length === 0) return d;
  const budget = { left: REPAIR_BUDGET };
  let any = false;
  for (let round = 0, folded = blocks; round < 3 && folded.length > 0; round++) {
    const patches = foldRepairs(grid, cps, params, d.steps!, folded, budget);
    if (patches.length === 0) break;
    applyRepairs(d, patches);
    any = true;
    folded = foldedBlocks(detectFoldOver(grid, d).flags, grid.width, grid.height);
  }
  return any ? { ...d, repaired: true } : d;
}

/** The displacement of every grid point, single thread. Matches deformGridReference to float32 accuracy. With
 *  params.preventFolds, the fold-free composition with foldFreeGrid's step count (returned as `steps`). */
export function deformGrid(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams): Displacement {
  const once = (steps?: number) => {
    const out = emptyDisplacement(grid.width, grid.height);
    deformRowsInto(grid, cps, params, out, 0, grid.height, steps);
    return out;
  };
  if (!params.preventFolds || cps.length === 0) return once();
  const search = stepSearch(grid, cps, params); // foldFreeGrid, synchronously
  for (let K = search.first; K > 0; K = search.next(K, once(K)));
  return repaired(grid, cps, params, search.best(), search.bestBlocks());
}
