/** Messages between the page and its workers. A Dem crosses by structured clone; its elevations are transferred. */
import type { Dem } from '../../core/dem';
import type { Handle } from '../../core/handle';
import type { DeformationParams } from '../../core/deformation/params';

export type ReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string }
  | { kind: 'url'; name: string; url: string };

export interface ExportRequest {
  dem: Dem;
  handles: Handle[];
  params: DeformationParams;
  /** The draped image, if any. */
  texture?: { bytes: Uint8Array; mimeType: 'image/png' | 'image/jpeg' };
  extras?: Record<string, unknown>;
}

export type WorkerReply<T> =
  | { type: 'progress'; fraction: number; label?: string }
  | { type: 'done'; result: T }
  | { type: 'error'; message: string; userError: boolean };
