/**
 * The deformation of one window of rows of a grid too big to hold whole, on worker threads (the bundled
 * dist/cli/deform-worker.mjs, as deformGridParallel), or on this thread where there is no worker bundle.
 *
 * The handles are global and the cells local: a window is a band of full-width rows, deformed exactly as those rows
 * of the whole grid would be. The kernel sets its normalising length from the grid's size (kernel.ts, `scaleOf`),
 * so the band is handed over as a grid of the WHOLE grid's width and height whose elevations hold only the band's
 * rows, with rows [0, n) asked for: nothing reads beyond them, and every band weighs alike.
 */
import { Worker } from 'node:worker_threads';
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { deformRowsInto, type Displacement, type GridPoints } from '../core/deformation';
import { deformWorkerPath, type DeformJob, type DeformReply } from '../node/parallel-deform';

export interface BandGrid {
  /** The whole grid's size, for the kernel's normalising length. */
  width: number;
  height: number;
  /** The whole grid's model-space transform. */
  transform: GridPoints['transform'];
}

let nextId = 1;

/** Deforms bands of rows; reuses its workers and shared buffers from window to window. */
export class BandDeformer {
  private readonly path: string | null;
  private readonly workers: Worker[] = [];
  /** Two sets of shared buffers, so that one window can be deformed while the previous one is written. */
  private buffers: Array<{ el: SharedArrayBuffer; dx: SharedArrayBuffer; dy: SharedArrayBuffer; dz: SharedArrayBuffer } | null> = [null, null];
  private calls = 0;

  constructor(private readonly grid: BandGrid, private readonly cps: readonly ControlPoint[], private readonly params: DeformationParams,
    private readonly threads: number) {
    this.path = threads > 1 && cps.length > 0 ? deformWorkerPath() : null;
  }

  /** Rows [row0, row0 + n) of the grid, whose elevations are `z` (n × width values): their displacement. With
   *  params.preventFolds, `steps` is the fold-free step count K. The arrays returned are reused by the call after
   *  next (two calls alternate between two sets), so one result can be used while the next is computed. */
  async deform(row0: number, z: Float32Array, steps?: number): Promise<Displacement> {
    const W = this.grid.width, n = z.length / W;
    // The band's own origin: row0 rows down the whole grid's transform, as the kernel offsets its row chunks.
    const t = this.grid.transform;
    const transform: GridPoints['transform'] = [t[0] + row0 * t[2], t[1], t[2], t[3] + row0 * t[5], t[4], t[5]];
    const threads = this.path ? Math.max(1, Math.min(this.threads, Math.floor(n / 8))) : 1;
    if (threads <= 1 || !this.path) {
      const out: Displacement = { width: W, height: n, dx: new Float32Array(z.length), dy: new Float32Array(z.length), dz: new Float32Array(z.length) };
      const g: GridPoints = { width: W, height: this.grid.height, transform, elevations: z };
      deformRowsInto(g, this.cps, this.params, out, 0, n, steps);
      return out;
    }
    const bytes = 4 * z.length, slot = this.calls++ % 2;
    let set = this.buffers[slot];
    if (!set || set.el.byteLength !== bytes) {
      set = { el: new SharedArrayBuffer(bytes), dx: new SharedArrayBuffer(bytes), dy: new SharedArrayBuffer(bytes), dz: new SharedArrayBuffer(bytes) };
      this.buffers[slot] = set;
    }
    const { el, dx, dy, dz } = set;
    new Float32Array(el).set(z);
    while (this.workers.length < threads) {
      const w = new Worker(this.path);
      w.unref();
      this.workers.push(w);
    }
    // More bands than threads, handed out as threads finish (the reference fix-ups are uneven).
    const rows = Math.ceil(n / (threads * 4));
    const queue: [number, number][] = [];
    for (let r = 0; r < n; r += rows) queue.push([r, Math.min(n, r + rows)]);
    const base = { width: W, height: this.grid.height, transform, elevations: el, dx, dy, dz, cps: [...this.cps], params: this.params, steps };
    await Promise.all(this.workers.slice(0, threads).map(async (w) => {
      for (let band = queue.shift(); band; band = queue.shift()) await run(w, { ...base, id: nextId++, row0: band[0], row1: band[1] });
    }));
    return { width: W, height: n, dx: new Float32Array(dx), dy: new Float32Array(dy), dz: new Float32Array(dz) };
  }

  /** Ends the workers (an idle pool does not keep the process alive anyway: they are unref'd). */
  close(): void {
    for (const w of this.workers) void w.terminate();
    this.workers.length = 0;
  }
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
