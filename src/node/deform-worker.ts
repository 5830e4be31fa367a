/** Worker entry for deformGridParallel (bundled to dist/cli/deform-worker.mjs): evaluates one band of rows. */
import { parentPort } from 'node:worker_threads';
import { deformRowsInto } from '../core/deformation/index';
import type { DeformJob, DeformReply } from './parallel-deform';

parentPort?.on('message', (job: DeformJob) => {
  let reply: DeformReply = { id: job.id };
  try {
    const grid = { width: job.width, height: job.height, transform: job.transform, elevations: new Float32Array(job.elevations) };
    const out = { width: job.width, height: job.height, dx: new Float32Array(job.dx), dy: new Float32Array(job.dy), dz: new Float32Array(job.dz) };
    deformRowsInto(grid, job.cps, job.params, out, job.row0, job.row1, job.steps);
  } catch (e) {
    reply = { id: job.id, error: e instanceof Error ? e.message : String(e) };
  }
  parentPort?.postMessage(reply);
});
