/** Messages between the page and its workers. A Dem crosses by structured clone; its elevations are transferred. */
import type { Dem } from '../../core/dem';

/**
 * Where a DEM being read comes from, recorded where the read is started (loading.ts), so that the project made on it
 * can reopen it. It rides with the store's demLoaded action to the project session; it never goes to the worker.
 */
export interface DemOrigin {
  /** As the project records it (dem.source): "file", "sample:<id>" or an https:// address. */
  source: string;
  /** The file's own bytes, when the page has them (a local file, the sample, a remote file small enough to be fetched
   *  whole, which the reading worker returns: loading.ts adds them): hashed and stored without reading the file
   *  again. Kept apart from the bytes the worker is given. */
  bytes?: ArrayBuffer;
  /** The .prj that came with an ESRI grid. */
  prj?: string;
  /** The address a remote DEM is read from (for a plain-http address, `source` is "file" and this is the only place
   *  it is named). Without `bytes`, it was read by range requests (over 64 MiB, or of unknown size): the page never
   *  holds it whole, and the project identifies it by this. */
  url?: string;
}

export type ReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string; origin?: DemOrigin }
  | { kind: 'url'; name: string; url: string; origin?: DemOrigin };

/** What the reading worker is sent: the request without its origin. */
export type WorkerReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string }
  | { kind: 'url'; name: string; url: string };

/** What the reading worker answers: the DEM as read and, for a remote file it fetched whole, the file's bytes. */
export interface WorkerReadResult {
  dem: Dem;
  bytes?: ArrayBuffer;
}

export type WorkerReply<T> =
  | { type: 'progress'; fraction: number; label?: string }
  | { type: 'done'; result: T }
  | { type: 'error'; message: string; userError: boolean };
