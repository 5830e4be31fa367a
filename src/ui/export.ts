/** "Download glTF": the deformed terrain as GLB, written in a worker, handed to the browser as a download. */
import { DemError } from '../core/dem';
import { track, type Store } from './store';
import type { ExportRequest } from './workers/protocol';
import { runWorker } from './workers/run';
import { encodedDrape } from './drape';

export function glbName(demName: string): string {
  const base = demName.replace(/\.[^.]+$/, '') || 'terrain';
  return `${base}.glb`;
}

export function triggerDownload(bytes: Uint8Array, name: string, type: string): void {
  const url = URL.createObjectURL(new Blob([bytes as BlobPart], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  a.hidden = true;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}

export async function downloadGltf(store: Store): Promise<void> {
  const s = store.getState();
  if (!s.dem || !s.fullDem) return;
  const dem = s.exportResolution === 'full' ? s.fullDem : s.dem;
  const label = `Exporting ${glbName(dem.name)} (${dem.width} × ${dem.height})`;
  await track(store, async () => {
    store.dispatch({ type: 'progress', progress: { label, fraction: 0 } });
    store.dispatch({ type: 'status', text: `${label}…` });
    try {
      const req: ExportRequest = {
        dem: { ...dem, elevations: dem.elevations.slice() },
        handles: s.handles.map((h) => ({ ...h })),
        params: { ...s.params },
        texture: s.drape ? await encodedDrape(s.drape) : undefined,
        extras: { generator: 'Berann', level: s.exportResolution === 'full' ? 0 : s.level, handles: s.handles.length },
      };
      const worker = new Worker(new URL('./workers/export-glb.ts', import.meta.url), { type: 'module' });
      const glb = await runWorker<Uint8Array>(worker, req, [req.dem.elevations.buffer as ArrayBuffer], (fraction, l) =>
        store.dispatch({ type: 'progress', progress: { label: l ? `${label}: ${l.toLowerCase()}` : label, fraction } }));
      triggerDownload(glb, glbName(dem.name), 'model/gltf-binary');
      store.dispatch({ type: 'status', text: `Exported ${glbName(dem.name)} (${(glb.byteLength / 1e6).toFixed(1)} MB).` });
    } catch (e) {
      store.dispatch({ type: 'error', message: e instanceof DemError ? e.message : `The glTF export failed: ${(e as Error).message}` });
    } finally {
      store.dispatch({ type: 'progress', progress: null });
    }
  });
}
