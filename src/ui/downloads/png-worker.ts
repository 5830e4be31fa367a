/// <reference lib="webworker" />
/** Encodes the stitched view as a PNG off the page's thread: at 4× the screen that takes seconds, during which the
 *  page would otherwise freeze (no progress bar, no Cancel). The page terminates the worker to cancel. */
import { encode } from 'fast-png';
import type { WorkerReply } from '../workers/protocol';
import type { RgbaImage } from './png';

const post = (m: WorkerReply<Uint8Array>, transfer: Transferable[] = []) => (self as unknown as DedicatedWorkerGlobalScope).postMessage(m, transfer);

self.onmessage = (ev: MessageEvent<RgbaImage>) => {
  const { width, height, data } = ev.data;
  try {
    const bytes = encode({ width, height, data, depth: 8, channels: 4 });
    post({ type: 'done', result: bytes }, [bytes.buffer as ArrayBuffer]);
  } catch (e) {
    post({ type: 'error', message: `Encoding the PNG failed: ${(e as Error)?.message ?? e}`, userError: false });
  }
};
