/**
 * deformGrid on all cores, for Node (the CLI): bands of rows shared by this thread and node:worker_threads, outputs
 * in SharedArrayBuffers. The worker is the bundled dist/cli/deform-worker.mjs next to the bundle that contains this
 * module; where there is none (running from sources, e.g. under vitest) it all runs on this thread. Node only, hence
 * outside src/core.
 *
 * This thread takes bands too, so n threads are this one and n − 1 workers: on two cores one worker, whose start-up
 * (tens of milliseconds: a Node environment and the bundle) the CLI overlaps with reading the DEM (startDeformWorkers).
 * Bands are handed out as threads ask, so a worker still starting, or a grid too small to wait for it, simply leaves
 * more bands to this thread.
 */
import { availableParallelism } from 'node:os';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { Worker } from 'node:worker_threads';
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { deformGrid, deformRowsInto, foldFreeGrid, preloadKernel, type Displacement, type GridPoints } from '../core/deformation/index';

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

/** The kernel's compilation, once started (preloadKernel is not shared between calls made while it runs). */
let kernelReady: Promise<boolean> | null = null;
const compileKernel = () => (kernelReady ??= preloadKernel());

/** Starts compiling the kernel and the workers that `threads` threads need (threads − 1) now, without waiting for
 *  them, so that both overlap whatever this thread does before deforming (the CLI: reading the DEM). No workers
 *  without a worker bundle. */
export function startDeformWorkers(threads: number): void {
  void compileKernel();
  const path = deformWorkerPath();
  if (path && threads > 1) workers(threads - 1, path);
}

function workers(n: number, path: string): Worker[] {
  while (pool.length < n) {
    const w = new Worker(path);
    w.unref(); // an idle pool must not keep the process alive
    pool.push(w);
  }
  return pool.slice(0, n);
}

/** Jobs in flight per worker: a worker keeps the process alive while it has one (it is unref'd when idle). */
const inFlight = new Map<Worker, number>();

function run(w: Worker, job: DeformJob): Promise<void> {
  const busy = (d: number) => {
    const k = (inFlight.get(w) ?? 0) + d;
    inFlight.set(w, k);
    if (k === 0) w.unref(); else if (d > 0 && k === 1) w.ref();
  };
  return new Promise<void>((resolve, reject) => {
    const onMessage = (m: DeformReply) => {
      if (m.id !== job.id) return;
      w.off('message', onMessage); w.off('error', onError);
      if (m.error) reject(new Error(m.error)); else resolve();
    };
    const onError = (e: Error) => { w.off('message', onMessage); reject(e); };
    w.on('message', onMessage); w.once('error', onError);
    busy(1);
    w.postMessage(job);
  }).finally(() => busy(-1));
}

let nextId = 1;

/** The displacement of every grid point, on `threads` threads (rows split in bands). Same values as deformGrid. */
export async function deformGridParallel(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  threads = availableParallelism()): Promise<Displacement> {
  const path = deformWorkerPath();
  const n = Math.max(1, Math.min(threads, Math.floor(grid.height / 8)));
  // The compilation startDeformWorkers began (or one begun now), rather than a second, synchronous one.
  await compileKernel();
  if (!path || n <= 1 || cps.length === 0) return deformGrid(grid, cps, params);
  if (params.preventFolds) return foldFreeGrid(grid, cps, params, (steps) => inBands(path, n, grid, cps, params, steps));
  return inBands(path, n, grid, cps, params);
}

/** Jobs posted ahead to each worker, so that it has the next band while this thread is busy with its own. */
const AHEAD = 2;

const yieldToMessages = () => new Promise<void>((resolve) => setImmediate(resolve));

async function inBands(path: string, n: number, grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams,
  steps?: number): Promise<Displacement> {
  const N = grid.width * grid.height;
  const sab = () => new SharedArrayBuffer(4 * N);
  const el = sab();
  const elevations = new Float32Array(el);
  elevations.set(grid.elevations);
  const dx = sab(), dy = sab(), dz = sab();
  const out: Displacement = { width: grid.width, height: grid.height, dx: new Float32Array(dx), dy: new Float32Array(dy), dz: new Float32Array(dz) };
  // Many more bands than threads, handed out as threads ask: rows near handles cost the same as others, but the
  // reference fix-ups (coincidence, ill-conditioned MLS lanes) are uneven, and this thread also answers the workers.
  const rows = Math.max(1, Math.ceil(grid.height / (n * 8)));
  const queue: [number, number][] = [];
  for (let r = 0; r < grid.height; r += rows) queue.push([r, Math.min(grid.height, r + rows)]);
  const base = { width: grid.width, height: grid.height, transform: grid.transform, elevations: el, dx, dy, dz, cps: [...cps], params, steps };
  const onWorker = async (w: Worker) => {
    for (let band = queue.shift(); band; band = queue.shift()) await run(w, { ...base, id: nextId++, row0: band[0], row1: band[1] });
  };
  const lanes = workers(n - 1, path).flatMap((w) => Array.from({ length: AHEAD }, () => onWorker(w)));
  const shared: GridPoints = { ...grid, elevations };
  for (let band = queue.shift(); band; band = queue.shift()) {
    deformRowsInto(shared, cps, params, out, band[0], band[1], steps);
    // Lets the workers' replies in, so that they get their next bands while this thread works on its own.
    await yieldToMessages();
  }
  await Promise.all(lanes);
  return out;
}
