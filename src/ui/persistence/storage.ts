/**
 * The browser's store of projects and DEMs (docs/storage.md): IndexedDB database "berann" through `idb`.
 *
 * Nothing is ever lost silently. openStorage() never throws: when the browser refuses IndexedDB it returns a
 * storage that keeps everything in memory, with `persistent = false` and a `warning` to show. A write that fails
 * later (quota, a closed database) switches to memory for the rest of the session, keeps the data that failed to
 * save, and reports through onWarning. DEMs are stored once, keyed by their SHA-256; projects refer to them.
 */
import type { IDBPDatabase } from 'idb';
import { ProjectError, parseProject, serializeProject, type Project } from '../../core/project';
import { sha256Hex } from '../../core/sha256';
import {
  IdbBackend, KEY_PATHS, MemoryBackend, OverlayBackend, STORE_NAMES, openIdb, type Backend, type WriteOp,
} from './backends';
import type { BerannSchema, ProjectRecord, TrashRecord } from './schema';

export const DB_NAME = 'berann';
/** Bump with a migration step in upgrade() whenever the stores or record shapes change. */
export const DB_VERSION = 1;
/** How long a deleted project can be restored with undeleteProject. */
export const DEFAULT_TRASH_MS = 30_000;
const DEFAULT_OPEN_TIMEOUT_MS = 5_000;
const LAST_PROJECT_KEY = 'lastProjectId';

export type Thumbnail = string | Blob;

export interface StoredDem {
  sha256: string;
  name: string;
  bytes: ArrayBuffer | Blob;
  /** Bytes. */
  size: number;
  /** ms since the epoch. */
  added: number;
}

/** What the projects dialog lists. */
/** A stored file's bytes as an ArrayBuffer (IndexedDB keeps them as a Blob or an ArrayBuffer, by browser), a copy the
 *  caller may transfer or change. */
export async function storedBytes(f: Pick<StoredDem, 'bytes'>): Promise<ArrayBuffer> {
  return f.bytes instanceof Blob ? f.bytes.arrayBuffer() : f.bytes.slice(0);
}

export interface ProjectSummary {
  id: string;
  name: string;
  /** A data URL or an image Blob; null when none was saved. */
  thumbnail: Thumbnail | null;
  /** Last save, ms since the epoch. */
  updated: number;
  demSha256: string;
  demName: string;
  /** Set when the stored record cannot be opened (why, in the user's words): the dialog offers only Delete. */
  damaged?: string;
}

export interface StoredProject extends ProjectSummary {
  project: Project;
  /** The History's JSON as saved (History.fromJSON validates it), or null. */
  history: unknown;
}

export interface SaveProjectInput {
  /** Omitted: a new project (a new id is returned). */
  id?: string;
  project: Project;
  /** Omitted: the history saved before is kept; null removes it. */
  history?: unknown;
  /** Omitted: the thumbnail saved before is kept. */
  thumbnail?: Thumbnail | null;
}

export interface StorageUsage {
  /** Bytes used by Berann's data. */
  bytes: number;
  /** Bytes the browser allows this site, when it says. */
  quota: number | null;
  /** 'browser': navigator.storage.estimate(); 'counted': the sum of the stored records' sizes. */
  source: 'browser' | 'counted';
}

export interface OpenStorageOptions {
  /** Default: the global `indexedDB`. */
  indexedDB?: IDBFactory | null;
  name?: string;
  onWarning?: (message: string) => void;
  trashMs?: number;
  /** How long to wait for a database another tab blocks before working in memory. */
  openTimeoutMs?: number;
  now?: () => number;
}

/** What a DEM record holds: usable, absent, or present but unusable (why). */
export type DemLookup = { kind: 'stored'; dem: StoredDem } | { kind: 'missing' } | { kind: 'damaged'; reason: string };

/** The reason part of a warning, from what the browser threw. */
export function describeStorageFailure(e: unknown): string {
  const name = typeof e === 'object' && e !== null && 'name' in e ? String((e as { name: unknown }).name) : '';
  switch (name) {
    case 'QuotaExceededError': return 'the storage space for this site is full';
    case 'SecurityError': return 'storage is not allowed here, as in private browsing';
    case 'InvalidStateError': return 'storage is unavailable, as in private browsing';
    case 'VersionError': return 'the saved projects were written by a newer Berann';
    case 'UnknownError': return "the browser's database failed";
    case 'AbortError': return 'the browser aborted the write';
    case 'DataCloneError': return 'the data could not be stored';
    default: {
      const msg = e instanceof Error ? e.message : String(e);
      return (msg || 'unknown error').slice(0, 200);
    }
  }
}

const KEEP = 'work is kept in memory only for this tab — download the project to keep it.';
export const openFailureMessage = (reason: string) => `Your browser refused storage (${reason}); ${KEEP}`;
export const writeFailureMessage = (reason: string) => `Saving in the browser failed (${reason}); ${KEEP}`;
export const readFailureMessage = (reason: string) => `Reading the saved projects failed (${reason}); ${KEEP}`;

function newId(): string {
  const c = globalThis.crypto;
  if (c && typeof c.randomUUID === 'function') return c.randomUUID();
  return `p-${Date.now().toString(36)}-${Math.random().toString(36).slice(2, 10)}`;
}

function sizeOf(v: unknown): number {
  if (v === null || v === undefined) return 0;
  if (typeof v === 'string') return v.length * 2;
  if (v instanceof ArrayBuffer) return v.byteLength;
  if (typeof Blob !== 'undefined' && v instanceof Blob) return v.size;
  try {
    return JSON.stringify(v)?.length ?? 0;
  } catch {
    return 0; // a damaged record with a cycle in it
  }
}

function summary(r: ProjectRecord): ProjectSummary {
  return { id: r.id, name: r.name, thumbnail: r.thumbnail, updated: r.updated, demSha256: r.demSha256, demName: r.demName };
}

const isRecord = (v: unknown): v is Record<string, unknown> => typeof v === 'object' && v !== null && !Array.isArray(v);
const isBlob = (v: unknown): v is Blob => typeof Blob !== 'undefined' && v instanceof Blob;

/** A stored project record as read back, checked field by field: records can be damaged on disk, written by
 *  another program or an older Berann. The project text is the truth; name, DEM and date are copies of it for the
 *  list, so a missing copy is taken from the project rather than counted as damage. */
interface CheckedProject {
  summary: ProjectSummary;
  project?: Project;
}

function checkProjectRecord(raw: unknown, key: string): CheckedProject {
  const r = isRecord(raw) ? raw : {};
  const storedName = typeof r.name === 'string' && r.name.trim() ? r.name : undefined;
  let project: Project | undefined;
  let damaged: string | undefined;
  if (!isRecord(raw)) damaged = `Saved project ${key} is damaged (its record is not readable)`;
  else if (typeof r.project !== 'string') damaged = `Saved project "${storedName ?? key}" is damaged (its project text is missing)`;
  else {
    try {
      project = parseProject(r.project, `Saved project "${storedName ?? key}"`);
    } catch (e) {
      damaged = e instanceof Error ? e.message : String(e);
    }
  }
  const thumbnail = (typeof r.thumbnail === 'string' && r.thumbnail.startsWith('data:image/')) || isBlob(r.thumbnail) ? r.thumbnail : null;
  const summary: ProjectSummary = {
    id: typeof r.id === 'string' ? r.id : key,
    name: storedName ?? project?.name ?? project?.dem.name ?? 'Unnamed project',
    thumbnail,
    // 0: the date is unknown (listed last).
    updated: typeof r.updated === 'number' && Number.isFinite(r.updated) ? r.updated : 0,
    demSha256: project?.dem.sha256 ?? (typeof r.demSha256 === 'string' ? r.demSha256 : ''),
    demName: project?.dem.name ?? (typeof r.demName === 'string' ? r.demName : ''),
  };
  if (damaged) summary.damaged = damaged;
  return { summary, project };
}

function checkDemRecord(raw: unknown, sha256: string): DemLookup {
  if (raw === undefined) return { kind: 'missing' };
  if (!isRecord(raw)) return { kind: 'damaged', reason: 'its record is not readable' };
  const bytes = raw.bytes;
  if (!(bytes instanceof ArrayBuffer) && !isBlob(bytes)) return { kind: 'damaged', reason: 'its bytes are missing' };
  const size = bytes instanceof ArrayBuffer ? bytes.byteLength : bytes.size;
  if (typeof raw.size === 'number' && raw.size !== size) return { kind: 'damaged', reason: `${size} of its ${raw.size} bytes are left` };
  return {
    kind: 'stored',
    dem: {
      sha256, bytes, size,
      name: typeof raw.name === 'string' ? raw.name : '',
      added: typeof raw.added === 'number' && Number.isFinite(raw.added) ? raw.added : 0,
    },
  };
}

/** The stored files (DEM, draped image, .prj) a project or trash record refers to, by SHA-256. Read from the
 *  project text without validating it, so that a damaged record still keeps its files until it is deleted. */
function filesOf(record: unknown): string[] {
  if (!isRecord(record)) return [];
  const out: string[] = [];
  if (typeof record.demSha256 === 'string') out.push(record.demSha256);
  if (typeof record.project === 'string') {
    try {
      const p = JSON.parse(record.project) as Record<string, Record<string, unknown> | undefined> | null;
      for (const sha of [p?.dem?.sha256, p?.texture?.sha256, p?.view?.demPrjSha256]) if (typeof sha === 'string') out.push(sha);
    } catch { /* not JSON: only demSha256 is known */ }
  }
  return out;
}

/** What to say when a saved project's local-file DEM cannot be read from this browser. Opening the file with
 *  "Open DEM" stores it again (putDem replaces a damaged copy); the project then opens from the Projects dialog. */
export function demUnavailableMessage(projectName: string, demName: string, lookup: DemLookup): string {
  const what = lookup.kind === 'damaged'
    ? `the copy of its DEM ${demName} stored in this browser is damaged (${lookup.reason})`
    : `its DEM ${demName} is not stored in this browser`;
  return `Saved project "${projectName}" cannot open: ${what}. Open ${demName} with "Open DEM", then open the project from the Projects dialog.`;
}

function upgrade(db: IDBPDatabase<BerannSchema>, oldVersion: number): void {
  // One step per version, applied in order, so a database of any older version reaches this one.
  if (oldVersion < 1) {
    for (const s of STORE_NAMES) db.createObjectStore(s, { keyPath: KEY_PATHS[s] });
  }
}

export class ProjectStorage {
  /** True while data goes to IndexedDB and survives the tab. */
  persistent: boolean;
  /** The latest warning, or null. Show it as text (it is never HTML). */
  warning: string | null = null;
  /** Called with each new warning. */
  onWarning: ((message: string) => void) | null;

  private backend: Backend;
  private readonly trashMs: number;
  private readonly now: () => number;
  /** DEMs stored in this session: kept even when no saved project refers to them yet. */
  private readonly pinned = new Set<string>();
  private purgeTimer: ReturnType<typeof setTimeout> | null = null;
  private purgeDue = Infinity;
  private closed = false;

  /** Use openStorage(). */
  constructor(backend: Backend, persistent: boolean, options: OpenStorageOptions) {
    this.backend = backend;
    this.persistent = persistent;
    this.onWarning = options.onWarning ?? null;
    this.trashMs = options.trashMs ?? DEFAULT_TRASH_MS;
    this.now = options.now ?? Date.now;
  }

  /** Tells the user; with `toMemory`, first switches to memory for the rest of the session. Only the first switch
   *  is reported: after it nothing more goes to IndexedDB, so later failures have nothing new to say. */
  warn(message: string, toMemory: boolean): void {
    if (toMemory) {
      if (!this.persistent) return;
      this.persistent = false;
      this.backend = new OverlayBackend(new MemoryBackend(), this.backend);
    }
    this.warning = message;
    this.onWarning?.(message);
  }

  private async write(ops: WriteOp[]): Promise<void> {
    try {
      await this.backend.write(ops);
    } catch (e) {
      this.warn(writeFailureMessage(describeStorageFailure(e)), true);
      await this.backend.write(ops);
    }
  }

  private async read<T>(f: (b: Backend) => Promise<T>): Promise<T> {
    try {
      return await f(this.backend);
    } catch (e) {
      this.warn(readFailureMessage(describeStorageFailure(e)), true);
      return f(this.backend);
    }
  }

  // ---- DEMs

  /** Stores a DEM's bytes once, under their SHA-256 (computed here); returns the SHA-256. Storing the same bytes
   *  again writes nothing. The bytes are kept by reference: do not modify them afterwards. */
  async putDem(name: string, bytes: ArrayBuffer | Blob): Promise<string> {
    const buf = bytes instanceof ArrayBuffer ? bytes : await bytes.arrayBuffer();
    const sha256 = await sha256Hex(buf);
    this.pinned.add(sha256);
    const existing = checkDemRecord(await this.read((b) => b.get('dems', sha256)), sha256);
    // A damaged copy is replaced: storing the file again is how the user repairs it.
    if (existing.kind === 'stored') return sha256;
    const size = bytes instanceof ArrayBuffer ? bytes.byteLength : bytes.size;
    const record: StoredDem = { sha256, name, bytes, size, added: this.now() };
    await this.write([{ store: 'dems', put: record }]);
    return sha256;
  }

  /** A stored DEM (or draped image, or .prj); undefined when it is not stored or its record is damaged (lookupDem
   *  tells which). `size` is always the bytes' own length. */
  async getDem(sha256: string): Promise<StoredDem | undefined> {
    const found = await this.lookupDem(sha256);
    return found.kind === 'stored' ? found.dem : undefined;
  }

  async lookupDem(sha256: string): Promise<DemLookup> {
    return checkDemRecord(await this.read((b) => b.get('dems', sha256)), sha256);
  }

  // ---- projects

  /** Saves (creates or replaces) a project with its history and thumbnail; returns its summary. The project is
   *  validated first (a ProjectError for an invalid one). */
  async saveProject(input: SaveProjectInput): Promise<ProjectSummary> {
    const text = serializeProject(input.project);
    const id = input.id ?? newId();
    const previous = input.id ? await this.read((b) => b.get('projects', id)) : undefined;
    const p = input.project;
    const record: ProjectRecord = {
      id,
      name: p.name || p.dem.name,
      thumbnail: input.thumbnail !== undefined ? input.thumbnail : previous?.thumbnail ?? null,
      updated: this.now(),
      demSha256: p.dem.sha256,
      demName: p.dem.name,
      project: text,
      history: input.history !== undefined ? input.history : previous?.history ?? null,
    };
    await this.write([{ store: 'projects', put: record }]);
    return summary(record);
  }

  /** A saved project; undefined when there is none with this id. Throws ProjectError when the stored record is
   *  damaged or its project no longer validates (the message names it). */
  async getProject(id: string): Promise<StoredProject | undefined> {
    const r = await this.read((b) => b.get('projects', id));
    if (r === undefined) return undefined;
    const { summary: s, project } = checkProjectRecord(r, id);
    if (!project) throw new ProjectError(s.damaged!);
    return { ...s, project, history: r.history ?? null };
  }

  /** Saved projects, newest first. Each record is checked: a damaged one is listed with `damaged` set (it can
   *  only be deleted) and never hides the others. */
  async listProjects(): Promise<ProjectSummary[]> {
    const all = await this.read((b) => b.getAll('projects'));
    return all.map((r, i) => checkProjectRecord(r, `#${i + 1}`).summary)
      .sort((a, b) => b.updated - a.updated || a.name.localeCompare(b.name));
  }

  /** The stored record as a checked project; ProjectError when it is damaged. */
  private async editable(id: string): Promise<{ record: ProjectRecord; project: Project } | undefined> {
    const r = await this.read((b) => b.get('projects', id));
    if (r === undefined) return undefined;
    const { summary: s, project } = checkProjectRecord(r, id);
    if (!project) throw new ProjectError(s.damaged!);
    return { record: { ...r, ...s }, project };
  }

  /** Renames a project (its record and the project's own name). Returns false when there is no such project.
   *  Renaming the open project: change the app's project name too, or its next autosave writes the old one back. */
  async renameProject(id: string, name: string): Promise<boolean> {
    const found = await this.editable(id);
    if (!found) return false;
    const r = found.record;
    const clean = name.trim().slice(0, 200);
    const { name: _old, ...project } = found.project;
    // An empty name removes it: the project is then listed under its DEM's name.
    const renamed: Project = clean ? { ...project, name: clean } : project;
    const record: ProjectRecord = { ...r, name: clean || project.dem.name, project: serializeProject(renamed), updated: this.now() };
    await this.write([{ store: 'projects', put: record }]);
    return true;
  }

  /** A copy under a new id, named "<name> (copy)" unless a name is given; undefined when there is no such project. */
  async duplicateProject(id: string, name?: string): Promise<ProjectSummary | undefined> {
    const found = await this.editable(id);
    if (!found) return undefined;
    const { record: r, project } = found;
    const copyName = (name ?? `${r.name} (copy)`).slice(0, 200);
    const copy: ProjectRecord = { ...r, id: newId(), name: copyName, project: serializeProject({ ...project, name: copyName }), updated: this.now() };
    await this.write([{ store: 'projects', put: copy }]);
    return summary(copy);
  }

  /** Moves a project to the trash, from where undeleteProject restores it for `trashMs` (30 s by default), until
   *  it is purged (then, or at the next start). Returns false when there is no such project. */
  async deleteProject(id: string): Promise<boolean> {
    // Not checked: a damaged record can be deleted (and undeleted) as it is.
    const r = await this.read((b) => b.get('projects', id));
    if (r === undefined) return false;
    const t: TrashRecord = { id, deletedAt: this.now(), record: r };
    await this.write([{ store: 'trash', put: t }, { store: 'projects', del: id }]);
    this.schedulePurge(t.deletedAt + this.trashMs);
    return true;
  }

  /** Restores a deleted project that was not purged yet. Returns false when it is gone. */
  async undeleteProject(id: string): Promise<boolean> {
    const t = await this.read((b) => b.get('trash', id));
    if (!isRecord(t) || !isRecord(t.record)) return false;
    await this.write([{ store: 'projects', put: t.record }, { store: 'trash', del: id }]);
    return true;
  }

  /** Deletes for good the trashed projects older than trashMs, and the DEMs no project refers to any more; then
   *  schedules the next purge for what is left in the trash. Runs by itself after a delete and at open. */
  async purgeTrash(): Promise<number> {
    const now = this.now();
    const trash: TrashRecord[] = (await this.read((b) => b.getAll('trash'))).filter(isRecord);
    // An entry without a valid date cannot be restored on time either: it goes now.
    const expired = trash.filter((t) => !(typeof t.deletedAt === 'number' && now - t.deletedAt < this.trashMs));
    const left = trash.filter((t) => !expired.includes(t));
    if (expired.length > 0) {
      const projects = await this.read((b) => b.getAll('projects'));
      // Every stored file a remaining project refers to stays: its DEM, draped image and .prj.
      const inUse = new Set([...projects.flatMap(filesOf), ...left.flatMap((t) => filesOf(t.record)), ...this.pinned]);
      const ops: WriteOp[] = expired.filter((t) => typeof t.id === 'string').map((t) => ({ store: 'trash', del: t.id }));
      for (const sha of new Set(expired.flatMap((t) => filesOf(t.record)))) if (!inUse.has(sha)) ops.push({ store: 'dems', del: sha });
      await this.write(ops);
    }
    if (left.length > 0) this.schedulePurge(Math.min(...left.map((t) => t.deletedAt + this.trashMs)));
    return expired.length;
  }

  /** One timer, for the earliest trash entry due. */
  private schedulePurge(due: number): void {
    if (this.closed || (this.purgeTimer !== null && this.purgeDue <= due)) return;
    if (this.purgeTimer !== null) clearTimeout(this.purgeTimer);
    this.purgeDue = due;
    this.purgeTimer = setTimeout(() => {
      this.purgeTimer = null;
      if (!this.closed) this.purgeTrash().catch(() => {});
    }, Math.max(0, due - this.now()));
  }

  // ---- the last open project

  async setLastProjectId(id: string | null): Promise<void> {
    await this.write([id === null ? { store: 'meta', del: LAST_PROJECT_KEY } : { store: 'meta', put: { key: LAST_PROJECT_KEY, value: id } }]);
  }

  /** The project open last, if it still exists. */
  async getLastProjectId(): Promise<string | null> {
    const m = await this.read((b) => b.get('meta', LAST_PROJECT_KEY));
    if (!m || typeof m.value !== 'string') return null;
    const id = m.value;
    const exists = await this.read((b) => b.get('projects', id));
    return exists ? id : null;
  }

  // ---- space

  /** Space used: the browser's estimate for the site when it gives one and data is persistent, else a sum. */
  async usage(): Promise<StorageUsage> {
    const est = (globalThis as { navigator?: { storage?: { estimate?: () => Promise<{ usage?: number; quota?: number }> } } }).navigator?.storage?.estimate;
    if (this.persistent && est) {
      try {
        const e = await est.call((globalThis as unknown as { navigator: { storage: unknown } }).navigator.storage);
        if (typeof e.usage === 'number') return { bytes: e.usage, quota: typeof e.quota === 'number' ? e.quota : null, source: 'browser' };
      } catch { /* fall through to counting */ }
    }
    let bytes = 0;
    // Sizes of what is there, not the records' own `size` (which a damaged record may lack).
    for (const d of await this.read((b) => b.getAll('dems'))) if (isRecord(d)) bytes += sizeOf(d.bytes);
    for (const store of ['projects', 'trash'] as const) {
      for (const r of await this.read((b) => b.getAll(store))) {
        const p = isRecord(r) && store === 'trash' ? r.record : r;
        if (isRecord(p)) bytes += sizeOf(p.project) + sizeOf(p.history) + sizeOf(p.thumbnail);
      }
    }
    return { bytes, quota: null, source: 'counted' };
  }

  /** Asks the browser not to evict the data under storage pressure (call it from a user gesture, e.g. the first
   *  save). Resolves to whether the data is now protected. */
  async requestPersistence(): Promise<boolean> {
    const s = (globalThis as { navigator?: { storage?: { persist?: () => Promise<boolean> } } }).navigator?.storage;
    if (!this.persistent || !s?.persist) return false;
    try {
      return await s.persist();
    } catch {
      return false;
    }
  }

  /** Stops timers and closes the database. */
  close(): void {
    this.closed = true;
    if (this.purgeTimer !== null) clearTimeout(this.purgeTimer);
    this.purgeTimer = null;
    this.backend.close();
  }
}

/** Kept for the name the issue uses. */
export type Storage = ProjectStorage;

/**
 * Opens the browser's project storage. Never throws: when IndexedDB is missing, refused (private browsing), blocked
 * by another tab or of a newer version, the result keeps everything in memory, with `persistent` false and a
 * `warning` (also passed to onWarning).
 */
export async function openStorage(options: OpenStorageOptions = {}): Promise<ProjectStorage> {
  const memory = (reason: string) => {
    const s = new ProjectStorage(new MemoryBackend(), false, options);
    s.warning = openFailureMessage(reason);
    s.onWarning?.(s.warning);
    return s;
  };
  const factory = options.indexedDB === undefined ? (globalThis as { indexedDB?: IDBFactory }).indexedDB : options.indexedDB;
  if (!factory) return memory('IndexedDB is not available');

  let storage: ProjectStorage | null = null;
  let db: IDBPDatabase<BerannSchema>;
  try {
    let blocked = false;
    const opening = openIdb({
      factory,
      name: options.name ?? DB_NAME,
      version: DB_VERSION,
      upgrade,
      onBlocked: () => { blocked = true; },
      onVersionChange: () => {
        // Let the newer tab upgrade; this one carries on in memory.
        db.close();
        storage?.warn(writeFailureMessage('a newer Berann opened in another tab; reload this tab to save again'), true);
      },
      onTerminated: () => storage?.warn(writeFailureMessage('the browser closed the database'), true),
    });
    let timer: ReturnType<typeof setTimeout> | undefined;
    const timeout = new Promise<'timeout'>((resolve) => { timer = setTimeout(() => resolve('timeout'), options.openTimeoutMs ?? DEFAULT_OPEN_TIMEOUT_MS); });
    const result = await Promise.race([opening, timeout]);
    clearTimeout(timer);
    if (result === 'timeout') {
      // If it opens later after all, let it go: this session already works in memory.
      opening.then((late) => late.close(), () => {});
      return memory(blocked ? 'another Berann tab holds the saved projects open; close it and reload' : 'the database did not open in time');
    }
    db = result;
  } catch (e) {
    return memory(describeStorageFailure(e));
  }
  storage = new ProjectStorage(new IdbBackend(db), true, options);
  try {
    await storage.purgeTrash();
  } catch { /* a failed purge is retried at the next start */ }
  return storage;
}
