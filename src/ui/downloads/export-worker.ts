/// <reference lib="webworker" />
/** Exports in the background with the CLI's own pipeline (deformForProject + exportBytes), so the files are the
 *  same as `berann export` writes for the same DEM, project and level. The page terminates it to cancel. */
import '../../core/project/zod-config'; // first: the worker parses projects under the app's CSP
import { DemError, type Dem } from '../../core/dem';
import { readDem } from '../../core/readers/index';
import { deformForProject, displacementFor, exportBytes, projectExtras } from '../../core/pipeline';
import { fillVoidsOf } from '../../core/project';
import type { WorkerReply } from '../workers/protocol';
import type { DownloadRequest } from './protocol';

const post = (m: WorkerReply<Uint8Array>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = async (ev: MessageEvent<DownloadRequest>) => {
  const { format, source, project, level, texture, generator } = ev.data;
  const name = 'dem' in source ? source.dem.name : source.name;
  try {
    post({ type: 'progress', fraction: 0.02, label: 'Reading the DEM' });
    // The DEM as read, voids unfilled (the file again, or the page's copy of it): the pipeline fills them at the
    // exported level as the project's dem.fillVoids says, as the CLI does and as the app prepared its preview.
    const dem: Dem = 'dem' in source ? source.dem : await readDem(new Uint8Array(source.bytes), { name });
    post({ type: 'progress', fraction: 0.1, label: 'Deforming the terrain' });
    const d = await deformForProject(dem, project, { level, fillVoids: fillVoidsOf(project) });
    post({ type: 'progress', fraction: 0.6, label: 'Writing the file' });
    const bytes = exportBytes(format, {
      // The GLB and the deformed DEM are bent as the project's bending says; the displacement GeoTIFF stays local.
      dem: d.dem, displacement: displacementFor(format, d), modelSpace: d.modelSpace, texture,
      extras: projectExtras(project, { level, generator }),
    });
    post({ type: 'done', result: bytes }, [bytes.buffer as ArrayBuffer]);
  } catch (e) {
    const userError = e instanceof DemError;
    post({ type: 'error', message: userError ? e.message : `The export of ${name} failed: ${(e as Error)?.message ?? e}`, userError });
  }
};
