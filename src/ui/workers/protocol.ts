/** Messages between the page and its workers. A Dem crosses by structured clone; its elevations are transferred. */
import type { Dem } from '../../core/dem';

/**
 * Where a DEM being read comes from, recorded where the read is started (loading.ts), so that the project made on it
 * can reopen it. It rides with the store's demLoaded action to the project session; it never goes to the worker.
 */
export interface DemOrigin {
  /** As the project records it (dem.source): "file", "sample:<id>" or an https:// address. */
  source: string;
  /** The file's own bytes, when the page has them (a local file, the sample): hashed and stored without reading the
   *  file again. Kept apart from the bytes the worker is given. */
  bytes?: ArrayBuffer;
  /** The .prj that came with an ESRI grid. */
  prj?: string;
  /** The address a remote DEM is read from, by range requests: the page never holds it whole, so the project
   *  identifies it by this (for a plain-http address, `source` is "file" and this is the only place it is named). */
  url?: string;
}

export type ReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string; origin?: DemOrigin }
  | { kind: 'url'; name: string; url: string; origin?: DemOrigin };

/** What the reading worker is sent: the request without its origin. */
export type WorkerReadRequest =
  | { kind: 'bytes'; name: string; bytes: ArrayBuffer; prj?: string }
  | { kind: 'url'; name: string; url: string };

export type WorkerReply<T> =
  | { type: 'progress'; fraction: number; label?: string }
  | { type: 'done'; result: T }
  | { type: 'error'; message: string; userError: boolean };
