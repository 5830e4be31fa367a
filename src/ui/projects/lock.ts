/**
 * One tab per saved project. Every tab autosaves the whole project, so two tabs on one project would overwrite each
 * other's work, the last write winning. A tab holds a Web Lock named after the project it has open; a second tab
 * that opens the same project finds the lock taken and works on a copy instead. Without Web Locks (old browsers), or
 * where the browser refuses them, every request succeeds, as before.
 */
export class ProjectLock {
  private held: { id: string; release: () => void } | null = null;

  constructor(private readonly locks: LockManager | null = globalThis.navigator?.locks ?? null) {}

  /** The project whose lock this tab holds, if any. */
  get id(): string | null { return this.held?.id ?? null; }

  /** Takes the lock of project `id`, letting go of any other; false (and nothing changes) when another tab has it. */
  async take(id: string): Promise<boolean> {
    if (this.held?.id === id) return true;
    if (!this.locks) { this.release(); this.held = { id, release: () => undefined }; return true; }
    const release = await new Promise<(() => void) | null>((resolve) => {
      void this.locks!.request(`berann-project:${id}`, { ifAvailable: true }, (lock) => {
        if (!lock) { resolve(null); return undefined; }
        // The lock is held until this promise settles.
        return new Promise<void>((done) => resolve(done));
      }).catch(() => resolve(() => undefined)); // refused (e.g. a sandboxed frame): as without Web Locks
    });
    if (!release) return false;
    this.release();
    this.held = { id, release };
    return true;
  }

  /** Lets go of the lock held (another project, or a new one not yet saved, is open). */
  release(): void {
    this.held?.release();
    this.held = null;
  }
}
