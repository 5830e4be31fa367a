/** Runs one request in a fresh worker and settles with its answer; the worker is ended either way. */
import { DemError } from '../../core/dem';
import type { WorkerReply } from './protocol';

export function runWorker<T>(
  worker: Worker,
  request: unknown,
  transfer: Transferable[],
  onProgress?: (fraction: number, label?: string) => void,
): Promise<T> {
  return new Promise<T>((resolve, reject) => {
    worker.onmessage = (ev: MessageEvent<WorkerReply<T>>) => {
      const m = ev.data;
      if (m.type === 'progress') { onProgress?.(m.fraction, m.label); return; }
      worker.terminate();
      if (m.type === 'done') resolve(m.result);
      else reject(m.userError ? new DemError(m.message) : new Error(m.message));
    };
    worker.onerror = (ev) => {
      worker.terminate();
      reject(new Error(ev.message || 'The background worker failed to start.'));
    };
    worker.postMessage(request, transfer);
  });
}
