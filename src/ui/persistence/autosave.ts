/**
 * Saves the latest snapshot shortly after changes stop, and at least once a second while they go on, so no edit is
 * more than a second from being stored; a burst of changes (a drag) is one write. Writes never overlap: a change
 * that arrives during a write is saved after it.
 */

export const DEFAULT_DEBOUNCE_MS = 300;
export const DEFAULT_MAX_WAIT_MS = 1000;

export interface AutosaverOptions<T> {
  /** Quiet time after the last change before saving (default 300 ms). */
  debounceMs?: number;
  /** Longest a change waits while changes keep coming (default 1000 ms). */
  maxWaitMs?: number;
  onSaved?: (snapshot: T) => void;
  /** A save that threw; the snapshot is kept and written by the next schedule() or flush(). */
  onError?: (error: unknown, snapshot: T) => void;
}

export class Autosaver<T> {
  private latest: { snapshot: T } | null = null;
  private debounceTimer: ReturnType<typeof setTimeout> | null = null;
  private maxTimer: ReturnType<typeof setTimeout> | null = null;
  private chain: Promise<void> = Promise.resolve();
  private writing = 0;
  private disposed = false;
  private readonly debounceMs: number;
  private readonly maxWaitMs: number;

  constructor(private readonly save: (snapshot: T) => Promise<unknown>, private readonly options: AutosaverOptions<T> = {}) {
    this.debounceMs = options.debounceMs ?? DEFAULT_DEBOUNCE_MS;
    this.maxWaitMs = Math.max(this.debounceMs, options.maxWaitMs ?? DEFAULT_MAX_WAIT_MS);
  }

  /** Whether a change is not stored yet (waiting or being written): e.g. for a "Saving…" indicator or a
   *  beforeunload prompt. */
  get pending(): boolean {
    return this.latest !== null || this.writing > 0;
  }

  /** Records the state to save; only the latest one of a burst is written. */
  schedule(snapshot: T): void {
    if (this.disposed) return;
    this.latest = { snapshot };
    if (this.debounceTimer !== null) clearTimeout(this.debounceTimer);
    this.debounceTimer = setTimeout(() => void this.fire(), this.debounceMs);
    // The max-wait clock starts at the first change not yet saved and is not pushed back by later ones.
    if (this.maxTimer === null) this.maxTimer = setTimeout(() => void this.fire(), this.maxWaitMs);
  }

  /** Saves what is pending now and resolves when everything scheduled so far is written. Call it on `pagehide`
   *  and when the page becomes hidden (see flushOnHide), and before opening another project. */
  flush(): Promise<void> {
    return this.fire();
  }

  /** Stops the timers without saving (the owner flushes first if it wants the last change). */
  dispose(): void {
    this.disposed = true;
    this.clearTimers();
  }

  private clearTimers(): void {
    if (this.debounceTimer !== null) clearTimeout(this.debounceTimer);
    if (this.maxTimer !== null) clearTimeout(this.maxTimer);
    this.debounceTimer = this.maxTimer = null;
  }

  private fire(): Promise<void> {
    this.clearTimers();
    if (this.latest !== null) this.chain = this.chain.then(() => this.writeLatest());
    return this.chain;
  }

  private async writeLatest(): Promise<void> {
    const item = this.latest;
    if (item === null) return;
    this.latest = null;
    this.writing++;
    try {
      await this.save(item.snapshot);
      this.options.onSaved?.(item.snapshot);
    } catch (e) {
      // Keep it unless a newer one arrived meanwhile, so nothing is dropped; tell the owner.
      if (this.latest === null) this.latest = item;
      this.options.onError?.(e, item.snapshot);
    } finally {
      this.writing--;
    }
  }
}

interface HideTargets {
  window: Pick<EventTarget, 'addEventListener' | 'removeEventListener'>;
  document: Pick<EventTarget, 'addEventListener' | 'removeEventListener'> & { visibilityState: string };
}

/** Flushes the autosaver when the page is hidden or unloaded (tab closed, app switched on a phone), the moments a
 *  browser may kill the page without further notice. Returns a function that removes the listeners. */
export function flushOnHide(saver: Pick<Autosaver<unknown>, 'flush'>, targets?: HideTargets): () => void {
  const t = targets ?? { window: globalThis as unknown as HideTargets['window'], document: (globalThis as unknown as { document: HideTargets['document'] }).document };
  const onPageHide = () => void saver.flush();
  const onVisibility = () => { if (t.document.visibilityState === 'hidden') void saver.flush(); };
  t.window.addEventListener('pagehide', onPageHide);
  t.document.addEventListener('visibilitychange', onVisibility);
  return () => {
    t.window.removeEventListener('pagehide', onPageHide);
    t.document.removeEventListener('visibilitychange', onVisibility);
  };
}
