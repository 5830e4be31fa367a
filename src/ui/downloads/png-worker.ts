/// <reference lib="webworker" />
/** Encodes the stitched view as a PNG off the page's thread: at 4× the screen that takes seconds, during which the
 *  page would otherwise freeze (no progress bar, no Cancel). The page terminates the worker to cancel. */
import type { WorkerReply } from '../workers/protocol';
import { encodePng, type RgbaImage } from './png-file';

/** The picture and the resolution its PNG states. */
export interface PngJob extends RgbaImage { dpi: number }

const post = (m: WorkerReply<Uint8Array>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = (ev: MessageEvent<PngJob>) => {
  const { width, height, data, dpi } = ev.data;
  try {
    const bytes = encodePng({ width, height, data }, dpi);
    post({ type: 'done', result: bytes }, [bytes.buffer as ArrayBuffer]);
  } catch (e) {
    post({ type: 'error', message: `Encoding the PNG failed: ${(e as Error)?.message ?? e}`, userError: false });
  }
};
