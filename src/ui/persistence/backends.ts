/**
 * Where records physically live: IndexedDB, memory, or memory in front of a read-only IndexedDB (after a write
 * failed). The storage API above (storage.ts) only sees this interface, so switching to memory in the middle of a
 * session keeps every record readable and never loses the write that failed.
 */
import { wrap, type IDBPDatabase } from 'idb';
import type { BerannSchema, StoreName, StoreRecord } from './schema';

export type { StoreName } from './schema';
export const STORE_NAMES: readonly StoreName[] = ['dems', 'projects', 'trash', 'meta'];

/** Key path of each store: records carry their own key. */
export const KEY_PATHS: { [S in StoreName]: keyof StoreRecord<S> & string } = { dems: 'sha256', projects: 'id', trash: 'id', meta: 'key' };

/** A put or a delete in one store; the record's type is the store's. */
export type StoreOp<S extends StoreName> = { store: S; put: StoreRecord<S> } | { store: S; del: string };
export type WriteOp = { [S in StoreName]: StoreOp<S> }[StoreName];

export interface Backend {
  get<S extends StoreName>(store: S, key: string): Promise<StoreRecord<S> | undefined>;
  getAll<S extends StoreName>(store: S): Promise<StoreRecord<S>[]>;
  /** Applies the operations atomically (IndexedDB: one transaction). */
  write(ops: readonly WriteOp[]): Promise<void>;
  close(): void;
}

/** The key a record is stored under (KEY_PATHS, which IndexedDB reads itself). */
function keyOf<S extends StoreName>(store: S, record: StoreRecord<S>): string {
  return String(record[KEY_PATHS[store]]);
}

/** The key an operation writes or deletes. */
function opKey<S extends StoreName>(op: StoreOp<S>): string {
  return 'put' in op ? keyOf(op.store, op.put) : op.del;
}

type Tables = { [S in StoreName]: Map<string, StoreRecord<S>> };

export class MemoryBackend implements Backend {
  private readonly stores: Tables = { dems: new Map(), projects: new Map(), trash: new Map(), meta: new Map() };

  async get<S extends StoreName>(store: S, key: string): Promise<StoreRecord<S> | undefined> {
    return this.table(store).get(key);
  }
  async getAll<S extends StoreName>(store: S): Promise<StoreRecord<S>[]> {
    return [...this.table(store).values()];
  }
  async write(ops: readonly WriteOp[]): Promise<void> {
    for (const op of ops) this.apply(op);
  }
  has(store: StoreName, key: string): boolean {
    return this.table(store).has(key);
  }
  private table<S extends StoreName>(store: S): Map<string, StoreRecord<S>> {
    return this.stores[store];
  }
  private apply<S extends StoreName>(op: StoreOp<S>): void {
    const m = this.table(op.store);
    if ('put' in op) m.set(keyOf(op.store, op.put), op.put);
    else m.delete(op.del);
  }
  close(): void {}
}

export class IdbBackend implements Backend {
  constructor(readonly db: IDBPDatabase<BerannSchema>) {}

  get<S extends StoreName>(store: S, key: string): Promise<StoreRecord<S> | undefined> {
    return this.db.get(store, key);
  }
  getAll<S extends StoreName>(store: S): Promise<StoreRecord<S>[]> {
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

  async get<S extends StoreName>(store: S, key: string): Promise<StoreRecord<S> | undefined> {
    if (this.deleted.has(`${store}\u0000${key}`)) return undefined;
    if (this.memory.has(store, key)) return this.memory.get(store, key);
    try {
      return await this.below.get(store, key);
    } catch {
      return undefined;
    }
  }
  async getAll<S extends StoreName>(store: S): Promise<StoreRecord<S>[]> {
    let below: StoreRecord<S>[] = [];
    try {
      below = await this.below.getAll(store);
    } catch { /* unreadable now: memory is all there is */ }
    const kept = below.filter((r) => {
      const key = keyOf(store, r);
      return !this.deleted.has(`${store}\u0000${key}`) && !this.memory.has(store, key);
    });
    return [...kept, ...(await this.memory.getAll(store))];
  }
  async write(ops: readonly WriteOp[]): Promise<void> {
    for (const op of ops) {
      const key = opKey(op);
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
  upgrade: (db: IDBPDatabase<BerannSchema>, oldVersion: number) => void;
  /** Another tab holds an older version open and does not let go. */
  onBlocked: () => void;
  /** A newer version wants the database (another tab was updated): we must close it. */
  onVersionChange: () => void;
  /** The browser closed the database (storage cleared, disk error). */
  onTerminated: () => void;
}

/** The database as its schema types it: idb's wrap, unlike openDB (which opens on the global indexedDB only), takes
 *  no schema, so this is the one place the schema is asserted. */
const withSchema = (db: IDBPDatabase): IDBPDatabase<BerannSchema> => db as unknown as IDBPDatabase<BerannSchema>;

/** idb's openDB, but on a given IDBFactory (so tests and a missing `indexedDB` global are handled alike). */
export function openIdb(o: OpenIdbOptions): Promise<IDBPDatabase<BerannSchema>> {
  const request = o.factory.open(o.name, o.version);
  request.addEventListener('upgradeneeded', (event) => {
    o.upgrade(withSchema(wrap(request.result)), event.oldVersion);
  });
  request.addEventListener('blocked', () => o.onBlocked());
  // The request succeeds with the database (undefined is only for a request that has no result yet).
  const opened = wrap(request).then((db) => withSchema(db!));
  opened.then((db) => {
    db.addEventListener('close', () => o.onTerminated());
    db.addEventListener('versionchange', () => o.onVersionChange());
  }, () => {});
  return opened;
}
