/// <reference lib="webworker" />
/** Exports in the background with the CLI's own pipeline (deformForProject + exportBytes), so the files are the
 *  same as `berann export` writes for the same DEM, project and level. The page terminates it to cancel. */
import '../../core/project/zod-config'; // first: the worker parses projects under the app's CSP
import type { Dem } from '../../core/dem';
import { readDem } from '../../core/readers/index';
import { deformForProject, displacementFor, exportBytes, projectExtras } from '../../core/pipeline';
import { fillVoidsOf } from '../../core/project';
import { serveWorker } from '../workers/reply';
import type { DownloadRequest } from './protocol';

const nameOf = (source: DownloadRequest['source']) => 'dem' in source ? source.dem.name : source.name;

serveWorker<DownloadRequest, Uint8Array>({
  async run({ format, source, project, level, texture, generator }, progress) {
    progress(0.02, 'Reading the DEM');
    // The DEM as read, voids unfilled (the file again, or the page's copy of it): the pipeline fills them at the
    // exported level as the project's dem.fillVoids says, as the CLI does and as the app prepared its preview.
    const dem: Dem = 'dem' in source ? source.dem : await readDem(new Uint8Array(source.bytes), { name: nameOf(source) });
    progress(0.1, 'Deforming the terrain');
    const d = await deformForProject(dem, project, { level, fillVoids: fillVoidsOf(project) });
    progress(0.6, 'Writing the file');
    return exportBytes(format, {
      // The GLB and the deformed DEM are bent as the project's bending says; the displacement GeoTIFF stays local.
      dem: d.dem, displacement: displacementFor(format, d), modelSpace: d.modelSpace, texture,
      extras: projectExtras(project, { level, generator }),
    });
  },
  transfer: (bytes) => [bytes.buffer as ArrayBuffer],
  failed: ({ source }, reason) => `The export of ${nameOf(source)} failed: ${reason}`,
});
