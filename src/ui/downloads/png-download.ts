/**
 * "Download PNG": the view rendered at the chosen size (in tiles where it must be), encoded in a worker, handed over
 * as a file. The encoding is what can be cancelled; the tiles are quick and need the view.
 */
import type { TerrainView } from '../../render/contract';
import { runWorker } from '../workers/run';
import { captureView, type RgbaImage } from './png';
import type { PngOptionsControls } from './png-options';
import type { PngJob } from './png-worker';
import type { DownloadSlot, ProgressLine } from './run-export';

export interface PngDeps {
  slot: DownloadSlot;
  view: TerrainView;
  container: HTMLElement;
  options: Pick<PngOptionsControls, 'read'>;
  fileName: string;
  progress: ProgressLine;
  deliver(bytes: Uint8Array, fileName: string, type: string): void;
  status(text: string): void;
  alert(text: string): void;
  /** Tests set a small tile side to force tiling at sizes the GPU could draw in one piece. */
  tileSide?: number;
}

export async function runPngDownload(deps: PngDeps): Promise<void> {
  if (deps.slot.busy) return;
  const choice = deps.options.read();
  if ('problem' in choice) { deps.alert(choice.problem); return; }
  const { fileName, progress, slot } = deps;
  slot.take(() => undefined);
  progress.start(`Rendering ${fileName}`, false);
  // The encoding (seconds at 4×) runs in a worker, so the page stays responsive and the export can be cancelled.
  const encodeInWorker = (img: RgbaImage, dpi: number) => new Promise<Uint8Array | null>((resolve, reject) => {
    const worker = new Worker(new URL('./png-worker.ts', import.meta.url), { type: 'module' });
    slot.stopWith(() => { worker.terminate(); resolve(null); });
    progress.cancellable(true);
    const job: PngJob = { ...img, dpi };
    runWorker<Uint8Array>(worker, job, [img.data.buffer as ArrayBuffer]).then(resolve, reject);
  });
  try {
    const blob = await captureView(deps.view, deps.container, choice.size, choice.dpi, {
      tileSide: deps.tileSide,
      includeHandles: choice.includeHandles,
      onProgress: (fraction, l) => progress.update(fraction, `Rendering ${fileName}: ${l}`),
    }, encodeInWorker);
    if (blob) deps.deliver(new Uint8Array(await blob.arrayBuffer()), fileName, 'image/png');
    else deps.status('Cancelled the PNG.');
  } catch (e) {
    deps.alert((e as Error).message);
  } finally {
    progress.end();
    slot.free();
  }
}
