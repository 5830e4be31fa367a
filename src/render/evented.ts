/**
 * A small typed event emitter, as MapLibre's Evented and three.js's EventDispatcher are: the view tells the page what
 * happened to it (the camera moved, a gesture began or ended), so that nothing has to poll it or listen to its DOM.
 */
export type Listener<E> = (event: E) => void;

export class Evented<M extends object> {
  private readonly listeners = new Map<keyof M, Set<Listener<never>>>();

  /** Calls `fn` on each `type` event until the returned function (or off) is called. */
  on<K extends keyof M>(type: K, fn: Listener<M[K]>): () => void {
    let set = this.listeners.get(type);
    if (!set) this.listeners.set(type, (set = new Set()));
    set.add(fn as Listener<never>);
    return () => this.off(type, fn);
  }

  off<K extends keyof M>(type: K, fn: Listener<M[K]>): void {
    this.listeners.get(type)?.delete(fn as Listener<never>);
  }

  /** Calls the listeners in the order they were added; one that throws does not keep the others from hearing it. */
  emit<K extends keyof M>(type: K, event: M[K]): void {
    const set = this.listeners.get(type);
    if (!set) return;
    for (const fn of [...set]) {
      try {
        (fn as Listener<M[K]>)(event);
      } catch (e) {
        // Reported as an uncaught error would be, after the others have run.
        setTimeout(() => { throw e; }, 0);
      }
    }
  }

  /** Forgets every listener (the view is disposed). */
  clear(): void {
    this.listeners.clear();
  }
}
