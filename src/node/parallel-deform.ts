/**
 * deformGrid on all cores, for Node (the CLI): bands of rows on node:worker_threads, outputs in SharedArrayBuffers.
 * The worker is the bundled dist/cli/deform-worker.mjs next to the bundle that contains this module; where there is
 * none (running from sources, e.g. under vitest) it runs on this thread. Node only, hence outside src/core.
 */
import { availableParallelism } from 'node:os';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { deformGrid, foldFreeGrid, type Displacement, type GridPoints } from '../core/deformation/index';

export interface DeformJob {
  id: number;
  width: number;
  height: number;
  transform: GridPoints['transform'];
  elevations: SharedArrayBuffer;
  dx: SharedArrayBuffer;
  dy: SharedArrayBuffer;
  dz: SharedArrayBuffer;
  cps: readonly ControlPoint[];
  params: DeformationParams;
  row0: number;
  row1: number;
  /** With params.preventFolds: the step count K (foldFreeGrid's). */
  steps?: number;
}

export type DeformReply = { id: number; error?: string };

/** Where the worker bundle sits (beside the bundle that contains this code), or null when there is none. The name
 *  is build-cli.mjs's entry point 'deform-worker' (src/node/deform-worker.ts). */
export function deformWorkerPath(): string | null {
  try {
    const p = fileURLToPath(new URL('./deform-worker.mjs', import.meta.url));
    return existsSync(p) ? p : null;
  } catch {
    return null;
  }
}

const pool: Worker[] = [];

function workers(n: number, path: string): Worker[] {
  while (pool.length < n) {
    const w = new Worker(path);
    w.unref(); // an idle pool must not keep the process alive
    pool.push(w);
  }
  return pool.slice(0, n);
}

function run(w: Worker, job: DeformJob): Promise<void> {
  return new Promise<void>((resolve, reject) => {
    const onMessage = (m: DeformReply) => {
      if (m.id !== job.id) return;
      w.off('message', onMessage); w.off('error', onError);
      if (m.error) reject(new Error(m.error)); else resolve();
    };
    const onError = (e: Error) => { w.off('message', onMessage); reject(e); };
    w.on('message', onMessage); w.once('error', onError);
    w.ref();
    w.postMessage(job);
  }).finally(() => w.unref());
}

let nextId = 1;

/** The displacement of every grid point, on `threads` threads (rows split in bands). Same values as deformGrid. */
export async function deformGridParallel(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  threads = availableParallelism()): Promise<Displacement> {
  const path = deformWorkerPath();
  const n = Math.max(1, Math.min(threads, Math.floor(grid.height / 8)));
  if (!path || n <= 1 || cps.length === 0) return deformGrid(grid, cps, params);
  if (params.preventFolds) return foldFreeGrid(grid, cps, params, (steps) => inBands(path, n, grid, cps, params, steps));
  return inBands(path, n, grid, cps, params);
}

async function inBands(path: string, n: number, grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  steps?: number): Promise<Displacement> {
  const N = grid.width * grid.height;
  const sab = () => new SharedArrayBuffer(4 * N);
  const el = sab();
  new Float32Array(el).set(grid.elevations);
  const dx = sab(), dy = sab(), dz = sab();
  // More bands than threads, handed out as threads finish: rows near handles cost the same as others, but the
  // reference fix-ups (coincidence, ill-conditioned MLS lanes) are uneven.
  const bands = n * 4;
  const rows = Math.ceil(grid.height / bands);
  const queue: [number, number][] = [];
  for (let r = 0; r < grid.height; r += rows) queue.push([r, Math.min(grid.height, r + rows)]);
  const base = { width: grid.width, height: grid.height, transform: grid.transform, elevations: el, dx, dy, dz, cps: [...cps], params, steps };
  await Promise.all(workers(n, path).map(async (w) => {
    for (let band = queue.shift(); band; band = queue.shift()) {
      await run(w, { ...base, id: nextId++, row0: band[0], row1: band[1] });
    }
  }));
  return { width: grid.width, height: grid.height, dx: new Float32Array(dx), dy: new Float32Array(dy), dz: new Float32Array(dz) };
}
