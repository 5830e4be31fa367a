/**
 * The database "berann" as idb's DBSchema: each store's key and the record Berann writes there, so reads and
 * writes are typed by store instead of cast. The types say what this version writes; a record read back can still
 * be damaged (another program, an older Berann, a disk error), which is why storage.ts checks every one before use.
 */
import type { DBSchema } from 'idb';
import type { ProjectSummary, StoredDem } from './storage';

/** A saved project: its JSON text (serializeProject), so what is read back is re-validated, and copies for the list. */
export interface ProjectRecord extends ProjectSummary {
  project: string;
  /** The History's JSON, or null. */
  history: unknown;
}

/** A deleted project until it is purged: its record as it was, damaged or not. */
export interface TrashRecord {
  id: string;
  deletedAt: number;
  record: ProjectRecord;
}

export interface MetaRecord {
  key: string;
  value: unknown;
}

export interface BerannSchema extends DBSchema {
  /** Stored files (DEMs, draped images, .prj), once each, by SHA-256. */
  dems: { key: string; value: StoredDem };
  projects: { key: string; value: ProjectRecord };
  trash: { key: string; value: TrashRecord };
  meta: { key: string; value: MetaRecord };
}

export type StoreName = 'dems' | 'projects' | 'trash' | 'meta';
export type StoreRecord<S extends StoreName> = BerannSchema[S]['value'];
