/**
 * One export of the open project (glTF, displacement GeoTIFF, deformed DEM) in a Web Worker with the CLI's
 * pipeline, apart from the toolbar that starts it: what it needs from the page (the request, a worker, a progress
 * line, a way to hand over the file) comes in as `ExportDeps`, so that it can be run and tested without a page.
 */
import type { ExportFormat } from '../../core/pipeline';
import { runWorker, WorkCancelled } from '../workers/run';
import type { DownloadRequest } from './protocol';

export const FORMATS: Record<ExportFormat, { suffix: string; type: string; what: string }> = {
  glb: { suffix: '.glb', type: 'model/gltf-binary', what: 'glTF' },
  displacement: { suffix: '-displacement.tif', type: 'image/tiff', what: 'displacement GeoTIFF' },
  dem: { suffix: '-deformed.tif', type: 'image/tiff', what: 'deformed DEM' },
};

export const baseName = (name: string) => name.replace(/\.[^.]+$/, '') || 'terrain';

/**
 * One download at a time (an export or the PNG): who runs now and how to stop it. `onChange` hears every take and
 * free, so that the buttons can be disabled meanwhile.
 */
export class DownloadSlot {
  private stop: (() => void) | null = null;
  constructor(private readonly onChange: () => void = () => undefined) {}
  get busy(): boolean { return this.stop !== null; }
  /** Takes the slot with a way to stop the work; false when another download runs. */
  take(stop: () => void): boolean {
    if (this.stop) return false;
    this.stop = stop;
    this.onChange();
    return true;
  }
  /** The work changed how it can be stopped (the PNG: from rendering to encoding in a worker). */
  stopWith(stop: () => void): void { if (this.stop) this.stop = stop; }
  cancel(): void { this.stop?.(); }
  free(): void { this.stop = null; this.onChange(); }
}

/** The progress line of a download: a label, a fraction, and whether Cancel is offered. */
export interface ProgressLine {
  start(label: string, cancellable?: boolean): void;
  update(fraction: number, label?: string): void;
  cancellable(on: boolean): void;
  end(): void;
}

export interface ExportDeps {
  slot: DownloadSlot;
  /** The request for the open project and the file's name, or null when there is nothing to export yet. */
  prepare(format: ExportFormat): Promise<{ request: DownloadRequest; fileName: string } | null>;
  startWorker(): Worker;
  progress: ProgressLine;
  /** Hands the finished file to the user (a download). */
  deliver(bytes: Uint8Array, fileName: string, type: string): void;
  status(text: string): void;
  alert(text: string): void;
}

/** The buffer the request hands to the worker instead of copying: the DEM file's bytes, or the DEM's grid. */
const transferOf = (req: DownloadRequest): Transferable[] =>
  ['dem' in req.source ? (req.source.dem.elevations.buffer as ArrayBuffer) : req.source.bytes];

/**
 * Runs one export and hands over its file; resolves with the file's bytes, or null when cancelled, when another
 * download runs, or when there is nothing to export. A failure is said in the warning line, not thrown.
 */
export async function runExport(format: ExportFormat, deps: ExportDeps): Promise<Uint8Array | null> {
  const f = FORMATS[format];
  const stop = new AbortController();
  if (!deps.slot.take(() => stop.abort())) return null;
  let shown = false;
  try {
    const job = await deps.prepare(format);
    if (!job) return null;
    let bytes: Uint8Array | null = null;
    if (!stop.signal.aborted) {
      deps.progress.start(`Exporting ${job.fileName}`);
      shown = true;
      try {
        bytes = await runWorker<Uint8Array>(deps.startWorker(), job.request, transferOf(job.request), (fraction, l) => {
          deps.progress.update(fraction, l ? `Exporting ${job.fileName}: ${l.toLowerCase()}` : undefined);
        }, stop.signal);
      } catch (e) {
        if (!(e instanceof WorkCancelled)) throw e;
      }
    }
    if (bytes) {
      deps.deliver(bytes, job.fileName, f.type);
      deps.status(`Exported ${job.fileName} (${(bytes.byteLength / 1e6).toFixed(1)} MB).`);
    } else {
      deps.status(`Cancelled the ${f.what} export.`);
    }
    return bytes;
  } catch (e) {
    deps.alert(`The ${f.what} export failed: ${(e as Error).message}`);
    return null;
  } finally {
    if (shown) deps.progress.end();
    deps.slot.free();
  }
}
