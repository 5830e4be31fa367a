/** Messages between the page and its workers. A Dem crosses by structured clone; its elevations are transferred. */
import type { Dem } from '../../core/dem';

export type ReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string }
  | { kind: 'url'; name: string; url: string };

export type WorkerReply<T> =
  | { type: 'progress'; fraction: number; label?: string }
  | { type: 'done'; result: T }
  | { type: 'error'; message: string; userError: boolean };
