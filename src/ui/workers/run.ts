/** Runs one request in a fresh worker and settles with its answer; the worker is ended either way. */
import { DemError } from '../../core/dem';
import type { WorkerReply } from './protocol';

/** The work was stopped by the user (its worker terminated); not a failure to report. */
export class WorkCancelled extends Error {
  constructor() {
    super('Cancelled.');
    this.name = 'WorkCancelled';
  }
}

export function runWorker<T>(
  worker: Worker,
  request: unknown,
  transfer: Transferable[],
  onProgress?: (fraction: number, label?: string) => void,
  signal?: AbortSignal,
): Promise<T> {
  return new Promise<T>((resolve, reject) => {
    const end = () => {
      worker.terminate();
      signal?.removeEventListener('abort', cancel);
    };
    // Terminating is the only way to stop a decode that never yields (a single huge block, a hostile file).
    const cancel = () => { end(); reject(new WorkCancelled()); };
    if (signal?.aborted) { cancel(); return; }
    signal?.addEventListener('abort', cancel);
    worker.onmessage = (ev: MessageEvent<WorkerReply<T>>) => {
      const m = ev.data;
      if (m.type === 'progress') { onProgress?.(m.fraction, m.label); return; }
      end();
      if (m.type === 'done') resolve(m.result);
      else reject(m.userError ? new DemError(m.message) : new Error(m.message));
    };
    worker.onerror = (ev) => {
      // Handled here: without preventDefault the browser also reports it as an uncaught error of the page.
      ev.preventDefault();
      end();
      reject(new Error(ev.message || 'The background worker failed to start.'));
    };
    worker.postMessage(request, transfer);
  });
}
