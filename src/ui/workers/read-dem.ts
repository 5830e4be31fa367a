/// <reference lib="webworker" />
/** Reads a DEM off the main thread, so the page stays responsive while a big GeoTIFF is decoded. */
import type { Dem } from '../../core/dem';
import { readDem, readGeoTiffUrl } from '../../core/readers/index';
import type { WorkerReadRequest } from './protocol';
import { serveWorker } from './reply';

serveWorker<WorkerReadRequest, Dem>({
  run: (req, progress) => req.kind === 'bytes'
    ? readDem(new Uint8Array(req.bytes), { name: req.name, prj: req.prj, onProgress: progress })
    : readGeoTiffUrl(req.url, { name: req.name, onProgress: progress }),
  // Voids stay NaN here: the page fills them per pyramid level as the "Fill voids" choice says (loading.ts), as
  // the exports do, so it keeps the DEM as read.
  transfer: (dem) => [dem.elevations.buffer as ArrayBuffer],
  failed: (req, reason) => `${req.name} could not be read: ${reason}`,
});
