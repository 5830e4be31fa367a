/// <reference lib="webworker" />
/** Encodes the stitched view as a PNG off the page's thread: at 4× the screen that takes seconds, during which the
 *  page would otherwise freeze (no progress bar, no Cancel). The page terminates the worker to cancel. */
import { serveWorker } from '../workers/reply';
import { encodePng, type RgbaImage } from './png-file';

/** The picture and the resolution its PNG states. */
export interface PngJob extends RgbaImage { dpi: number }

serveWorker<PngJob, Uint8Array>({
  run: ({ width, height, data, dpi }) => encodePng({ width, height, data }, dpi),
  transfer: (bytes) => [bytes.buffer as ArrayBuffer],
  failed: (_job, reason) => `Encoding the PNG failed: ${reason}`,
});
