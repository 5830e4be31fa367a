/// <reference lib="webworker" />
/** Deforms the grid and writes the GLB off the main thread; the page only triggers the download. */
import { DemError } from '../../core/dem';
import { toControlPoints } from '../../core/handle';
import { modelSpaceFor } from '../../core/model-space';
import { gridPointsFor } from '../../core/deformation/grid';
import { deformGrid, preloadKernel } from '../../core/deformation/index';
import { exportGlb } from '../../core/export/glb';
import type { ExportRequest, WorkerReply } from './protocol';

const post = (m: WorkerReply<Uint8Array>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = async (ev: MessageEvent<ExportRequest>) => {
  const { dem, handles, params, texture, extras } = ev.data;
  try {
    post({ type: 'progress', fraction: 0.05, label: 'Deforming the terrain' });
    await preloadKernel();
    const modelSpace = modelSpaceFor(dem);
    const cps = toControlPoints(handles, modelSpace);
    const displacement = await deformGrid(gridPointsFor(dem, modelSpace), cps, params);
    post({ type: 'progress', fraction: 0.5, label: 'Writing the glTF' });
    const glb = exportGlb({
      dem, displacement, modelSpace, extras,
      texture,
      onProgress: (f: number) => post({ type: 'progress', fraction: 0.5 + 0.5 * f, label: 'Writing the glTF' }),
    });
    post({ type: 'done', result: glb }, [glb.buffer as ArrayBuffer]);
  } catch (e) {
    const userError = e instanceof DemError;
    post({ type: 'error', message: userError ? e.message : `The glTF export of ${dem.name} failed: ${(e as Error)?.message ?? e}`, userError });
  }
};
