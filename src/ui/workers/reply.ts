/// <reference lib="webworker" />
/**
 * The worker's side of the protocol runWorker (run.ts) speaks: each worker says what it does with a request, and
 * this posts its progress, its answer (transferring what it names) or its failure, the same way for all of them.
 */
import { DemError } from '../../core/dem';
import type { WorkerReply } from './protocol';

export interface WorkerJob<Req, Res> {
  /** The work; `progress` reports a fraction (0..1) and, optionally, what is being done. */
  run(request: Req, progress: (fraction: number, label?: string) => void): Res | Promise<Res>;
  /** The buffers of the answer to hand over rather than copy (an elevation grid, a file's bytes). */
  transfer?(result: Res): Transferable[];
  /** The sentence for an unexpected failure (not a DemError, whose message is already in the user's words). */
  failed(request: Req, reason: string): string;
}

/** What a worker posts through: its global scope, or a stand-in in a test. */
export interface ReplyTarget {
  postMessage(message: unknown, transfer: Transferable[]): void;
  onmessage: ((ev: MessageEvent) => unknown) | null;
}

export function serveWorker<Req, Res>(job: WorkerJob<Req, Res>, target: ReplyTarget = self as unknown as DedicatedWorkerGlobalScope): void {
  const post = (m: WorkerReply<Res>, transfer: Transferable[] = []) => target.postMessage(m, transfer);
  target.onmessage = async (ev: MessageEvent<Req>) => {
    const req = ev.data;
    try {
      const result = await job.run(req, (fraction, label) => post(label === undefined ? { type: 'progress', fraction } : { type: 'progress', fraction, label }));
      post({ type: 'done', result }, job.transfer?.(result) ?? []);
    } catch (e) {
      const userError = e instanceof DemError;
      post({ type: 'error', message: userError ? e.message : job.failed(req, String((e as Error)?.message ?? e)), userError });
    }
  };
}
