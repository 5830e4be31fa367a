/// <reference lib="webworker" />
/** Reads a DEM off the main thread, so the page stays responsive while a big GeoTIFF is decoded. */
import { readDem } from '../../core/readers/index';
import type { WorkerReadRequest, WorkerReadResult } from './protocol';
import { readRemoteDem } from './read-remote';
import { serveWorker } from './reply';

serveWorker<WorkerReadRequest, WorkerReadResult>({
  run: async (req, progress) => req.kind === 'bytes'
    ? { dem: await readDem(new Uint8Array(req.bytes), { name: req.name, prj: req.prj, onProgress: progress }) }
    // A small remote file comes back with its bytes, fetched once (read-remote.ts).
    : readRemoteDem(req.url, req.name, progress),
  // Voids stay NaN here: the page fills them per pyramid level as the "Fill voids" choice says (loading.ts), as
  // the exports do, so it keeps the DEM as read.
  transfer: (r) => [...new Set([r.dem.elevations.buffer as ArrayBuffer, ...(r.bytes ? [r.bytes] : [])])],
  failed: (req, reason) => `${req.name} could not be read: ${reason}`,
});
