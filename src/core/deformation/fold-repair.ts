/**
 * The fold repair of Prevent folds (docs/deformation.md §7, on the mesh). The K steps of fold-free.ts cannot
 * fold the continuum, but the mesh samples the flow at its vertices, and where a twist is tighter than the mesh (next
 * to an IDW handle when a group turns) a triangle whose vertices the flow carries through a line flips however small
 * the steps are. Where the steps' result still folds, it is repaired patch by patch:
 * 1. Untangling: each vertex of a folded triangle goes to the place inside its ring of six neighbours where the least
 *    of its six triangles' areas is largest, sweep after sweep (the classic optimisation-based mesh untangling). Only
 *    the vertices of folded triangles move, each within its ring.
 * 2. Where untangling fails, the region is evaluated as a guarded mesh (mesh-guard.ts): the vertices follow the steps'
 *    positions as far as the guard lets them, which never lets a triangle fall below GUARD_MIN_AREA of its area. With
 *    a ring held on the steps' result this can still fail at the ring, so the region grows, up to the whole grid, which
 *    has no ring and cannot fold: every triangle starts positive and no guarded move flips one.
 * The repair depends only on the grid, the handles, K and the folded blocks (it evaluates the steps itself, in
 * float64), so the GPU, which counts its folds per block, and the core apply the same patches.
 */
import type { ControlPoint } from '../handle';
import type { DeformationParams } from './params';
import type { Displacement, GridPoints } from './reference';
import { fastFoldFreeHorizontal, fastFoldFreePlan, foldFreePlan } from './fold-free';
import { GUARD_CATCH_UP, guardMove } from './mesh-guard';
import { FOLD_BLOCK } from './step-search';
import { detectFoldOver } from '../foldover';

/** The largest sub-move of a guarded vertex, in cells: small moves leave the guard little to hold back. */
export const SUB_MOVE = 0.5;
/**
 * The most work one repair does, in vertex visits (a region's vertices times its steps and guarded moves, and
 * UNTANGLE_VISIT times its untangling sweeps), about 2 s here at worst. It counts work, not time, so that the preview
 * and the export stop at the same place. Where the steps fold a large area (two handles swapped exactly, no
 * counterweights, at a fine pyramid level) a region can exceed it: its folds then stay, and are reported, rather than
 * the app or the CLI stalling for a minute.
 */
export const REPAIR_BUDGET = 16e6;
/** What a vertex's untangling sweep costs in visits: its linear programme over 20 triples, measured ≈ 4× a step or
 *  a guarded move of a vertex. */
export const UNTANGLE_VISIT = 4;

/** What is left of REPAIR_BUDGET, shared by the rounds of one repair. */
export interface RepairBudget { left: number }

/** Guarded moves in all at most (more where K is larger), which bounds the cost of the last resort. */
const MAX_MOVES = 64;
/** The margin around the folded blocks, in cells. */
export const REPAIR_MARGIN = FOLD_BLOCK;

/** dx, dy of the vertices [col0, col0 + width) × [row0, row0 + height) of the grid. */
export interface FoldRepair {
  col0: number;
  row0: number;
  width: number;
  height: number;
  dx: Float32Array;
  dy: Float32Array;
}

/** Vertex box [c0, c1] × [r0, r1], inclusive. */
type Box = [number, number, number, number];

function grow(b: Box, by: number, W: number, H: number): Box {
  return [Math.max(0, b[0] - by), Math.max(0, b[1] - by), Math.min(W - 1, b[2] + by), Math.min(H - 1, b[3] + by)];
}

/** Boxes that overlap or touch, merged into their bounding boxes, until none do. */
function merged(boxes: Box[]): Box[] {
  const out = boxes.map((b) => [...b] as Box);
  for (let again = true; again;) {
    again = false;
    for (let i = 0; i < out.length && !again; i++) {
      for (let j = i + 1; j < out.length; j++) {
        const a = out[i], b = out[j];
        if (a[0] > b[2] + 1 || b[0] > a[2] + 1 || a[1] > b[3] + 1 || b[1] > a[3] + 1) continue;
        out[i] = [Math.min(a[0], b[0]), Math.min(a[1], b[1]), Math.max(a[2], b[2]), Math.max(a[3], b[3])];
        out.splice(j, 1);
        again = true;
        break;
      }
    }
  }
  return out;
}

/** The boxes of the folded blocks (indices over ⌈(W − 1)/FOLD_BLOCK⌉ block columns), each with the margin, merged. */
export function repairBoxes(blocks: readonly number[], W: number, H: number): Box[] {
  const bw = Math.ceil(Math.max(W - 1, 0) / FOLD_BLOCK);
  return merged(blocks.map((b) => {
    const bc = b % bw, br = (b - bc) / bw;
    return grow([bc * FOLD_BLOCK, br * FOLD_BLOCK, (bc + 1) * FOLD_BLOCK, (br + 1) * FOLD_BLOCK], REPAIR_MARGIN, W, H);
  }));
}

/** A box of the grid as a grid of its own, with the vertices of its rim that the grid continues beyond. */
interface Region {
  box: Box;
  w: number;
  h: number;
  t: GridPoints['transform'];
  z: Float32Array;
  /** 1: a vertex of the rim inside the grid (it keeps the steps' result, so that the patch joins the grid). */
  rim: Uint8Array;
}

function region(grid: GridPoints, box: Box): Region {
  const { width: W, height: H, transform: a } = grid;
  const [c0, r0, c1, r1] = box, w = c1 - c0 + 1, h = r1 - r0 + 1, n = w * h;
  const t: GridPoints['transform'] = [a[0] + c0 * a[1] + r0 * a[2], a[1], a[2], a[3] + c0 * a[4] + r0 * a[5], a[4], a[5]];
  const z = new Float32Array(n), rim = new Uint8Array(n);
  for (let r = 0; r < h; r++) {
    for (let c = 0; c < w; c++) {
      const i = r * w + c;
      z[i] = grid.elevations[(r0 + r) * W + c0 + c];
      rim[i] = Number((c === 0 && c0 > 0) || (c === w - 1 && c1 < W - 1) || (r === 0 && r0 > 0) || (r === h - 1 && r1 < H - 1));
    }
  }
  return { box, w, h, t, z, rim };
}

/** The steps' horizontal displacement of a region's vertices, in float64; `each(k)` after step k. */
function stepsOver(g: Region, cps: readonly ControlPoint[], params: DeformationParams, K: number,
  ax: Float64Array, ay: Float64Array, each?: (k: number, most: number) => void): void {
  const plan = foldFreePlan(cps, params, K), d = new Float64Array(2), { w, t, z } = g;
  ax.fill(0); ay.fill(0);
  for (let k = 0; k < K; k++) {
    const one = fastFoldFreePlan({ steps: [plan.steps[k]], radials: k === K - 1 ? plan.radials : [] }, params);
    let most = 0;
    for (let i = 0; i < z.length; i++) {
      if (z[i] !== z[i]) continue;
      const col = i % w, row = (i - col) / w;
      fastFoldFreeHorizontal(t[0] + col * t[1] + row * t[2] + ax[i], t[3] + col * t[4] + row * t[5] + ay[i], z[i], one, params, d);
      ax[i] += d[0]; ay[i] += d[1];
      most = Math.max(most, Math.hypot(d[0], d[1]));
    }
    each?.(k, most);
  }
}

/** Marks (1) the vertices of the triangles at or below GUARD_MIN_AREA; their number. */
function thinVertices(g: Region, gx: Float64Array, gy: Float64Array, out: Uint8Array): number {
  const n = g.z.length, zero = new Float64Array(n), lambda = new Float64Array(n);
  // guardMove with no move gives λ = 0 exactly at the vertices of such triangles.
  guardMove(g.w, g.h, g.t, g.z, gx, gy, zero, zero, lambda);
  let bad = 0;
  for (let i = 0; i < n; i++) { out[i] = Number(lambda[i] === 0); bad += out[i]; }
  return bad;
}

/**
 * The position of vertex i (region offsets) that maximises the least signed area of its six triangles, its neighbours
 * held (each area is linear in the vertex's position: the maximum of the least of six linear functions, a linear
 * programme in (x, y, t) whose optimum has three areas equal; all 20 triples are tried). Null where the vertex has
 * not all six neighbours or no triple gives a bounded optimum.
 */
function bestPlace(g: Region, i: number, gx: Float64Array, gy: Float64Array, o: number): [number, number, number] | null {
  const { w, h, t, z } = g, col = i % w, row = (i - col) / w;
  if (col === 0 || row === 0 || col === w - 1 || row === h - 1) return null;
  // The ring in order round the vertex, as positions relative to its undeformed place.
  const nx: number[] = [], ny: number[] = [];
  for (const [dc, dr] of RING_ORDER) {
    const j = (row + dr) * w + col + dc;
    if (z[j] !== z[j]) return null;
    nx.push(dc * t[1] + dr * t[2] + gx[j]); ny.push(dc * t[4] + dr * t[5] + gy[j]);
  }
  // Triangle (p, n_k, n_k+1): area = o·((n_k − p) × (n_k+1 − p)) = α_k + β_k · p.
  const al: number[] = [], bx: number[] = [], by: number[] = [];
  for (let k = 0; k < 6; k++) {
    const ax = nx[k], ay = ny[k], cx = nx[(k + 1) % 6], cy = ny[(k + 1) % 6];
    al.push(o * (ax * cy - ay * cx)); bx.push(o * (ay - cy)); by.push(o * (cx - ax));
  }
  const least = (x: number, y: number) => { let m = Infinity; for (let k = 0; k < 6; k++) m = Math.min(m, al[k] + bx[k] * x + by[k] * y); return m; };
  let best: [number, number, number] | null = null;
  for (let a = 0; a < 6; a++) for (let b = a + 1; b < 6; b++) for (let c = b + 1; c < 6; c++) {
    // (β_a − β_b)·p = α_b − α_a, (β_a − β_c)·p = α_c − α_a.
    const m11 = bx[a] - bx[b], m12 = by[a] - by[b], m21 = bx[a] - bx[c], m22 = by[a] - by[c];
    const det = m11 * m22 - m12 * m21;
    if (Math.abs(det) < 1e-12 * (Math.abs(m11 * m22) + Math.abs(m12 * m21) + 1e-300)) continue;
    const r1 = al[b] - al[a], r2 = al[c] - al[a];
    const x = (r1 * m22 - m12 * r2) / det, y = (m11 * r2 - r1 * m21) / det;
    const v = least(x, y);
    if (v === v && (!best || v > best[2])) best = [x, y, v];
  }
  return best;
}

/** A vertex's six neighbours in the terrain mesh (column, row steps; its cells' diagonals run from (c, r+1) to
 *  (c+1, r)), in order round it, so that consecutive neighbours make its six triangles. */
const RING_ORDER = [[1, 0], [0, 1], [-1, 1], [-1, 0], [0, -1], [1, -1]] as const;

/** Sweeps of the untangling at most. */
const UNTANGLE_SWEEPS = 120;

/**
 * Step 1 of the repair on a region holding the steps' result (gx, gy): each vertex of a triangle that is folded (or
 * thinner than GUARD_MIN_AREA), or has been in a sweep before, goes to where the least area of its six triangles is
 * largest (bestPlace), sweep after sweep. A move only ever raises the least area of the vertex's own triangles, and
 * keeps the vertex inside its ring of neighbours, so the repair stays where the folds are. Some tangles need the
 * neighbours to give way as well: where UNTANGLE_SWEEPS sweeps do not untangle the region, it starts again from the
 * steps' result for half as many, in which a sweep that leaves no fewer thin vertices than the one before also frees
 * the moving vertices' rings, and the result that folds fewer cells is kept. `ok` when nothing folds in the region;
 * `sweeps` it took.
 */
function untangle(g: Region, gx: Float64Array, gy: Float64Array, maxSweeps: number): { ok: boolean; sweeps: number } {
  const sx = Float64Array.from(gx), sy = Float64Array.from(gy);
  const first = Math.min(maxSweeps, UNTANGLE_SWEEPS);
  const a = sweepUntangle(g, gx, gy, first, false);
  const second = Math.min(maxSweeps - a.sweeps, UNTANGLE_SWEEPS / 2);
  // Thin triangles may remain that do not fold: then the first result stands.
  const foldedA = a.ok ? 0 : foldedIn(g, gx, gy);
  if (foldedA === 0 || second < 1) return { ok: foldedA === 0, sweeps: a.sweeps };
  const ax = Float64Array.from(gx), ay = Float64Array.from(gy);
  gx.set(sx); gy.set(sy);
  const b = sweepUntangle(g, gx, gy, second, true);
  const foldedB = b.ok ? 0 : foldedIn(g, gx, gy);
  if (foldedB >= foldedA) { gx.set(ax); gy.set(ay); }
  return { ok: Math.min(foldedA, foldedB) === 0, sweeps: a.sweeps + b.sweeps };
}

/** The folded cells of a region at offsets (gx, gy), as detectFoldOver counts them on the patch. */
function foldedIn(g: Region, gx: Float64Array, gy: Float64Array): number {
  const n = g.z.length;
  return detectFoldOver({ width: g.w, height: g.h, elevations: g.z, transform: g.t },
    { width: g.w, height: g.h, dx: Float32Array.from(gx), dy: Float32Array.from(gy), dz: new Float32Array(n) }).foldedCells;
}

function sweepUntangle(g: Region, gx: Float64Array, gy: Float64Array, maxSweeps: number, grow: boolean): { ok: boolean; sweeps: number } {
  const { w, h, t, rim } = g, n = g.z.length, thin = new Uint8Array(n), moving = new Uint8Array(n);
  // RING_ORDER runs from the column step to the row step: positive areas have the sign of (column × row).
  const o = Math.sign(t[1] * t[5] - t[4] * t[2]);
  let last = Infinity;
  for (let sweep = 0; sweep < maxSweeps; sweep++) {
    const bad = thinVertices(g, gx, gy, thin);
    if (bad === 0) return { ok: true, sweeps: sweep + 1 };
    for (let i = 0; i < n; i++) if (thin[i]) moving[i] = 1;
    if (grow && bad >= last) {
      const grown = moving.slice();
      for (let i = 0; i < n; i++) {
        if (!moving[i]) continue;
        const col = i % w, row = (i - col) / w;
        for (const [dc, dr] of RING_ORDER) {
          const c = col + dc, r = row + dr;
          if (c >= 0 && r >= 0 && c < w && r < h) grown[r * w + c] = 1;
        }
      }
      moving.set(grown);
    }
    last = bad;
    for (let i = 0; i < n; i++) {
      if (!moving[i] || rim[i]) continue;
      const p = bestPlace(g, i, gx, gy, o);
      if (!p) continue;
      const col = i % w, row = (i - col) / w;
      if (p[2] > bestPlaceValue(g, i, col, row, gx, gy, o)) { gx[i] = p[0]; gy[i] = p[1]; }
    }
  }
  return { ok: thinVertices(g, gx, gy, thin) === 0, sweeps: maxSweeps + 1 };
}

/** The least signed area of vertex i's six triangles where it is now. */
function bestPlaceValue(g: Region, i: number, col: number, row: number, gx: Float64Array, gy: Float64Array, o: number): number {
  const { w, t } = g;
  let m = Infinity;
  for (let k = 0; k < 6; k++) {
    const [ac, ar] = RING_ORDER[k], [bc, br] = RING_ORDER[(k + 1) % 6];
    const ja = (row + ar) * w + col + ac, jb = (row + br) * w + col + bc;
    const ax = ac * t[1] + ar * t[2] + gx[ja] - gx[i], ay = ac * t[4] + ar * t[5] + gy[ja] - gy[i];
    const bx = bc * t[1] + br * t[2] + gx[jb] - gx[i], by = bc * t[4] + br * t[5] + gy[jb] - gy[i];
    m = Math.min(m, o * (ax * by - ay * bx));
  }
  return m;
}

/** Step 2: the guarded mesh over a region; its vertices follow the steps (sub-moves of at most SUB_MOVE of a cell),
 *  the rim at once, the others as far as guardMove lets them, then GUARD_CATCH_UP moves towards the result. */
function guardedSteps(g: Region, cps: readonly ControlPoint[], params: DeformationParams, K: number,
  gx: Float64Array, gy: Float64Array): void {
  const { w, h, t, z, rim } = g, n = w * h;
  const ax = new Float64Array(n), ay = new Float64Array(n), px = new Float64Array(n), py = new Float64Array(n);
  const ux = new Float64Array(n), uy = new Float64Array(n), lambda = new Float64Array(n);
  const cell = Math.min(Math.hypot(t[1], t[4]), Math.hypot(t[2], t[5]));
  gx.fill(0); gy.fill(0);
  const moveTowards = (s: number) => {
    for (let i = 0; i < n; i++) {
      const tx = px[i] + s * (ax[i] - px[i]), ty = py[i] + s * (ay[i] - py[i]);
      if (rim[i]) { gx[i] = tx; gy[i] = ty; ux[i] = 0; uy[i] = 0; } else { ux[i] = tx - gx[i]; uy[i] = ty - gy[i]; }
    }
    guardMove(w, h, t, z, gx, gy, ux, uy, lambda);
    for (let i = 0; i < n; i++) {
      // λ = 1: exactly the target.
      if (rim[i] || (ux[i] === 0 && uy[i] === 0)) continue;
      if (lambda[i] === 1) { gx[i] += ux[i]; gy[i] += uy[i]; } else { gx[i] += lambda[i] * ux[i]; gy[i] += lambda[i] * uy[i]; }
    }
  };
  let prevX = new Float64Array(n), prevY = new Float64Array(n);
  stepsOver(g, cps, params, K, ax, ay, (_k, most) => {
    px.set(prevX); py.set(prevY);
    const m = Math.max(1, Math.min(Math.floor(MAX_MOVES / K), Math.ceil(most / (SUB_MOVE * cell))));
    for (let j = 1; j <= m; j++) moveTowards(j / m);
    prevX = Float64Array.from(ax); prevY = Float64Array.from(ay);
  });
  px.set(ax); py.set(ay);
  for (let c = 0; c < GUARD_CATCH_UP; c++) moveTowards(1);
}

/** The repaired region as a patch; its thin triangles (0 when repaired). */
function repairRegion(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, K: number, box: Box,
  guarded: boolean, maxSweeps: number): { patch: FoldRepair; folds: number; sweeps: number } {
  const g = region(grid, box), n = g.w * g.h;
  const gx = new Float64Array(n), gy = new Float64Array(n);
  let sweeps = 0;
  if (guarded) guardedSteps(g, cps, params, K, gx, gy);
  else { stepsOver(g, cps, params, K, gx, gy); sweeps = untangle(g, gx, gy, maxSweeps).sweeps; }
  const patch: FoldRepair = { col0: box[0], row0: box[1], width: g.w, height: g.h, dx: new Float32Array(n), dy: new Float32Array(n) };
  for (let i = 0; i < n; i++) {
    const valid = g.z[i] === g.z[i];
    patch.dx[i] = valid ? gx[i] : NaN; patch.dy[i] = valid ? gy[i] : NaN;
  }
  const folds = detectFoldOver({ width: g.w, height: g.h, elevations: g.z, transform: g.t },
    { width: g.w, height: g.h, dx: patch.dx, dy: patch.dy, dz: new Float32Array(n) }).foldedCells;
  return { patch, folds, sweeps };
}

/**
 * The patches that remove every folded cell of the K-step result, given its folded blocks (indices over
 * ⌈(W − 1)/FOLD_BLOCK⌉ block columns): each box of folded blocks, with REPAIR_MARGIN, repaired by the harmonic fill
 * where it can, else as a guarded mesh, grown (its margin doubled, merged with the others) while that still folds. The
 * whole grid, the last resort, has no ring to hold and cannot fold. All within `budget` (REPAIR_BUDGET).
 */
export function foldRepairs(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, K: number,
  blocks: readonly number[], budget: RepairBudget = { left: REPAIR_BUDGET }): FoldRepair[] {
  const { width: W, height: H } = grid;
  const done: FoldRepair[] = [];
  /** The repair of a box, or null when it would cost more than is left of the budget (its folds then stay). The
   *  untangling sweeps while the budget lasts, and is charged the sweeps it took. */
  const attempt = (box: Box, guarded: boolean) => {
    const n = (box[2] - box[0] + 1) * (box[3] - box[1] + 1);
    const sweeps = guarded ? 0 : Math.min(1.5 * UNTANGLE_SWEEPS, Math.floor((budget.left / n - K) / UNTANGLE_VISIT));
    if (guarded ? n * (K + 2 * MAX_MOVES) > budget.left : sweeps < 1) return null;
    const r = repairRegion(grid, cps, params, K, box, guarded, sweeps);
    budget.left -= n * (K + (guarded ? 2 * MAX_MOVES : UNTANGLE_VISIT * r.sweeps));
    return r;
  };
  let pending: Box[] = [], margin = REPAIR_MARGIN;
  for (const box of repairBoxes(blocks, W, H)) {
    const r = attempt(box, false);
    if (r?.folds === 0) done.push(r.patch); else if (r) pending.push(box);
  }
  while (pending.length > 0) {
    const failed: Box[] = [];
    for (const box of pending) {
      const whole = box[0] === 0 && box[1] === 0 && box[2] === W - 1 && box[3] === H - 1;
      const r = attempt(box, true);
      if (!r) continue;
      if (r.folds === 0 || whole) done.push(r.patch);
      else failed.push(grow(box, (margin *= 2), W, H));
    }
    pending = merged(failed);
  }
  // A grown box may cover patches repaired before it: the later (larger) patch is applied last and wins.
  return done;
}

/** Writes the patches' dx, dy into the displacement (a grid's, width × height). */
export function applyRepairs(d: Displacement, repairs: readonly FoldRepair[]): void {
  for (const p of repairs) {
    for (let r = 0; r < p.height; r++) {
      const o = (p.row0 + r) * d.width + p.col0;
      d.dx.set(p.dx.subarray(r * p.width, (r + 1) * p.width), o);
      d.dy.set(p.dy.subarray(r * p.width, (r + 1) * p.width), o);
    }
  }
}
