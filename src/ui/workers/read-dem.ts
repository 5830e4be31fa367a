/// <reference lib="webworker" />
/** Reads a DEM off the main thread, so the page stays responsive while a big GeoTIFF is decoded. */
import { DemError, type Dem } from '../../core/dem';
import { readDem, readGeoTiffUrl } from '../../core/readers/index';
import type { ReadRequest, WorkerReply } from './protocol';

const post = (m: WorkerReply<Dem>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = async (ev: MessageEvent<ReadRequest>) => {
  const req = ev.data;
  const onProgress = (fraction: number) => post({ type: 'progress', fraction });
  try {
    const dem = req.kind === 'bytes'
      ? await readDem(new Uint8Array(req.bytes), { name: req.name, prj: req.prj, onProgress })
      : await readGeoTiffUrl(req.url, { name: req.name, onProgress });
    // Voids stay NaN here: the page fills them per pyramid level as the "Fill voids" choice says (loading.ts), as
    // the exports do, so it keeps the DEM as read.
    post({ type: 'done', result: dem }, [dem.elevations.buffer as ArrayBuffer]);
  } catch (e) {
    const userError = e instanceof DemError;
    post({ type: 'error', message: userError ? e.message : `${req.name} could not be read: ${(e as Error)?.message ?? e}`, userError });
  }
};
