/// <reference lib="webworker" />
/** Exports in the background with the CLI's own pipeline (deformForProject + exportBytes), so the files are the
 *  same as `berann export` writes for the same DEM, project and level. The page terminates it to cancel. */
import { DemError } from '../../core/dem';
import { deformForProject, exportBytes, projectExtras } from '../../core/pipeline';
import type { WorkerReply } from '../workers/protocol';
import type { DownloadRequest } from './protocol';

const post = (m: WorkerReply<Uint8Array>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = async (ev: MessageEvent<DownloadRequest>) => {
  const { format, dem, project, level, texture, generator } = ev.data;
  try {
    post({ type: 'progress', fraction: 0.05, label: 'Deforming the terrain' });
    const d = await deformForProject(dem, project, { level });
    post({ type: 'progress', fraction: 0.6, label: 'Writing the file' });
    const bytes = exportBytes(format, {
      dem: d.dem, displacement: d.displacement, modelSpace: d.modelSpace, texture,
      extras: projectExtras(project, { level, generator }),
    });
    post({ type: 'done', result: bytes }, [bytes.buffer as ArrayBuffer]);
  } catch (e) {
    const userError = e instanceof DemError;
    post({ type: 'error', message: userError ? e.message : `The export of ${dem.name} failed: ${(e as Error)?.message ?? e}`, userError });
  }
};
