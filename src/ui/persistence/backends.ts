/**
 * Where records physically live: IndexedDB, memory, or memory in front of a read-only IndexedDB (after a write
 * failed). The storage API above (storage.ts) only sees this interface, so switching to memory in the middle of a
 * session keeps every record readable and never loses the write that failed.
 */
import { wrap, type IDBPDatabase } from 'idb';

export const STORE_NAMES = ['dems', 'projects', 'trash', 'meta'] as const;
export type StoreName = (typeof STORE_NAMES)[number];

/** Key path of each store: records carry their own key. */
export const KEY_PATHS: Record<StoreName, string> = { dems: 'sha256', projects: 'id', trash: 'id', meta: 'key' };

export type WriteOp = { store: StoreName; put: Record<string, unknown> } | { store: StoreName; del: string };

export interface Backend {
  get(store: StoreName, key: string): Promise<unknown>;
  getAll(store: StoreName): Promise<unknown[]>;
  /** Applies the operations atomically (IndexedDB: one transaction). */
  write(ops: readonly WriteOp[]): Promise<void>;
  close(): void;
}

const keyOf = (store: StoreName, record: Record<string, unknown>) => String(record[KEY_PATHS[store]]);

export class MemoryBackend implements Backend {
  private readonly stores = new Map<StoreName, Map<string, unknown>>(STORE_NAMES.map((s) => [s, new Map()]));

  async get(store: StoreName, key: string): Promise<unknown> {
    return this.stores.get(store)!.get(key);
  }
  async getAll(store: StoreName): Promise<unknown[]> {
    return [...this.stores.get(store)!.values()];
  }
  async write(ops: readonly WriteOp[]): Promise<void> {
    for (const op of ops) {
      const m = this.stores.get(op.store)!;
      if ('put' in op) m.set(keyOf(op.store, op.put), op.put);
      else m.delete(op.del);
    }
  }
  has(store: StoreName, key: string): boolean {
    return this.stores.get(store)!.has(key);
  }
  close(): void {}
}

export class IdbBackend implements Backend {
  constructor(readonly db: IDBPDatabase) {}

  get(store: StoreName, key: string): Promise<unknown> {
    return this.db.get(store, key);
  }
  getAll(store: StoreName): Promise<unknown[]> {
    return this.db.getAll(store);
  }
  async write(ops: readonly WriteOp[]): Promise<void> {
    const stores = [...new Set(ops.map((o) => o.store))];
    if (stores.length === 0) return;
    const tx = this.db.transaction(stores, 'readwrite');
    const requests: Promise<unknown>[] = [];
    try {
      for (const op of ops) {
        const s = tx.objectStore(op.store);
        requests.push('put' in op ? s.put(op.put) : s.delete(op.del));
      }
    } catch (e) {
      // A request that throws synchronously (DataCloneError, a quota check) leaves the transaction open: abort it
      // so the earlier requests of this write are rolled back too.
      for (const r of requests) r.catch(() => {});
      tx.done.catch(() => {});
      try { tx.abort(); } catch { /* already finished */ }
      throw e;
    }
    // Every request rejects when the transaction aborts; observe them all, report the transaction's error.
    for (const r of requests) r.catch(() => {});
    await tx.done;
  }
  close(): void {
    this.db.close();
  }
}

/**
 * Memory in front of IndexedDB after a failed write: new writes go to memory only; reads prefer memory, then fall
 * back to what IndexedDB still holds (its read errors count as "not there"). Deletions are remembered so a record
 * deleted in memory does not reappear from IndexedDB.
 */
export class OverlayBackend implements Backend {
  private readonly deleted = new Set<string>();
  constructor(private readonly memory: MemoryBackend, private readonly below: Backend) {}

  async get(store: StoreName, key: string): Promise<unknown> {
    if (this.deleted.has(`${store}\u0000${key}`)) return undefined;
    if (this.memory.has(store, key)) return this.memory.get(store, key);
    try {
      return await this.below.get(store, key);
    } catch {
      return undefined;
    }
  }
  async getAll(store: StoreName): Promise<unknown[]> {
    let below: unknown[] = [];
    try {
      below = await this.below.getAll(store);
    } catch { /* unreadable now: memory is all there is */ }
    const kept = below.filter((r) => {
      const key = keyOf(store, r as Record<string, unknown>);
      return !this.deleted.has(`${store}\u0000${key}`) && !this.memory.has(store, key);
    });
    return [...kept, ...(await this.memory.getAll(store))];
  }
  async write(ops: readonly WriteOp[]): Promise<void> {
    for (const op of ops) {
      const key = 'put' in op ? keyOf(op.store, op.put) : op.del;
      if ('put' in op) this.deleted.delete(`${op.store}\u0000${key}`);
      else this.deleted.add(`${op.store}\u0000${key}`);
    }
    await this.memory.write(ops);
  }
  close(): void {
    this.below.close();
  }
}

export interface OpenIdbOptions {
  factory: IDBFactory;
  name: string;
  version: number;
  upgrade: (db: IDBPDatabase, oldVersion: number) => void;
  /** Another tab holds an older version open and does not let go. */
  onBlocked: () => void;
  /** A newer version wants the database (another tab was updated): we must close it. */
  onVersionChange: () => void;
  /** The browser closed the database (storage cleared, disk error). */
  onTerminated: () => void;
}

/** idb's openDB, but on a given IDBFactory (so tests and a missing `indexedDB` global are handled alike). */
export function openIdb(o: OpenIdbOptions): Promise<IDBPDatabase> {
  const request = o.factory.open(o.name, o.version);
  request.addEventListener('upgradeneeded', (event) => {
    o.upgrade(wrap(request.result), event.oldVersion);
  });
  request.addEventListener('blocked', () => o.onBlocked());
  const opened = wrap(request) as Promise<IDBPDatabase>;
  opened.then((db) => {
    db.addEventListener('close', () => o.onTerminated());
    db.addEventListener('versionchange', () => o.onVersionChange());
  }, () => {});
  return opened;
}
