import 'fake-indexeddb/auto';
import { IDBFactory } from 'fake-indexeddb';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { newProject, withHandles, type Project } from '../../src/core/project';
import { Autosaver, flushOnHide } from '../../src/ui/persistence/autosave';
import { openStorage } from '../../src/ui/persistence/storage';

afterEach(() => {
  vi.useRealTimers();
});

/** A save that records when each write started and what it wrote. */
function recorder(delayMs = 0) {
  const writes: { at: number; snapshot: number }[] = [];
  let active = 0;
  let overlapped = false;
  const save = async (snapshot: number) => {
    if (active > 0) overlapped = true;
    active++;
    writes.push({ at: Date.now(), snapshot });
    if (delayMs) await new Promise((r) => setTimeout(r, delayMs));
    active--;
  };
  return { writes, save, overlapped: () => overlapped };
}

describe('Autosaver', () => {
  it('saves 300 ms after the last change of a burst, once, with the latest state', async () => {
    vi.useFakeTimers({ now: 0 });
    const r = recorder();
    const a = new Autosaver(r.save);
    for (let i = 1; i <= 10; i++) {
      a.schedule(i);
      await vi.advanceTimersByTimeAsync(20);
    }
    // Last change at t = 180 ms; now t = 200 ms.
    expect(a.pending).toBe(true);
    await vi.advanceTimersByTimeAsync(279);
    expect(r.writes).toEqual([]);
    await vi.advanceTimersByTimeAsync(1);
    expect(r.writes).toEqual([{ at: 480, snapshot: 10 }]);
    expect(a.pending).toBe(false);
  });

  it('saves at least once a second while changes keep coming (a long drag)', async () => {
    vi.useFakeTimers({ now: 0 });
    const r = recorder();
    const a = new Autosaver(r.save);
    const changedAt: number[] = [];
    for (let i = 1; i <= 35; i++) {
      changedAt.push(Date.now());
      a.schedule(i);
      await vi.advanceTimersByTimeAsync(100);
    }
    await vi.advanceTimersByTimeAsync(2000);
    expect(r.writes.map((w) => w.at)).toEqual([1000, 2000, 3000, 3700]);
    // Every change is written within a second of being made.
    for (let i = 0; i < changedAt.length; i++) {
      const w = r.writes.find((x) => x.snapshot >= i + 1)!;
      expect(w.at - changedAt[i]).toBeLessThanOrEqual(1000);
    }
    expect(r.writes[r.writes.length - 1].snapshot).toBe(35);
  });

  it('never writes twice at once: a change during a slow write is saved after it', async () => {
    vi.useFakeTimers({ now: 0 });
    const r = recorder(700);
    const a = new Autosaver(r.save);
    a.schedule(1);
    await vi.advanceTimersByTimeAsync(400); // write of 1 runs 300–1000
    a.schedule(2);
    await vi.advanceTimersByTimeAsync(400); // its debounce fires at 700, during the write
    a.schedule(3);
    await vi.advanceTimersByTimeAsync(3000);
    expect(r.overlapped()).toBe(false);
    expect(r.writes.map((w) => w.snapshot)).toEqual([1, 3]);
    expect(r.writes[1].at).toBe(1000);
  });

  it('flush writes at once and resolves when all is stored', async () => {
    vi.useFakeTimers({ now: 0 });
    const r = recorder(50);
    const a = new Autosaver(r.save);
    a.schedule(1);
    const done = a.flush();
    // The write starts in a microtask, i.e. still inside the pagehide handler's turn.
    await Promise.resolve();
    expect(r.writes).toEqual([{ at: 0, snapshot: 1 }]);
    let resolved = false;
    void done.then(() => { resolved = true; });
    await vi.advanceTimersByTimeAsync(49);
    expect(resolved).toBe(false);
    await vi.advanceTimersByTimeAsync(1);
    expect(resolved).toBe(true);
    await a.flush();
    expect(r.writes).toHaveLength(1);
    await vi.advanceTimersByTimeAsync(5000);
    expect(r.writes).toHaveLength(1);
  });

  it('keeps a snapshot whose save failed and writes it with the next flush', async () => {
    const errors: unknown[] = [];
    let fail = true;
    const saved: number[] = [];
    const a = new Autosaver(async (s: number) => { if (fail) throw new Error('disk'); saved.push(s); }, { onError: (e) => errors.push(e) });
    a.schedule(1);
    await a.flush();
    expect(errors).toHaveLength(1);
    expect(a.pending).toBe(true);
    fail = false;
    await a.flush();
    expect(saved).toEqual([1]);
    expect(a.pending).toBe(false);
  });

  it('flushOnHide flushes on pagehide and when the page becomes hidden', async () => {
    const win = new EventTarget();
    const doc = Object.assign(new EventTarget(), { visibilityState: 'visible' });
    const flush = vi.fn(async () => {});
    const detach = flushOnHide({ flush }, { window: win, document: doc });
    doc.dispatchEvent(new Event('visibilitychange'));
    expect(flush).toHaveBeenCalledTimes(0);
    doc.visibilityState = 'hidden';
    doc.dispatchEvent(new Event('visibilitychange'));
    win.dispatchEvent(new Event('pagehide'));
    expect(flush).toHaveBeenCalledTimes(2);
    detach();
    win.dispatchEvent(new Event('pagehide'));
    expect(flush).toHaveBeenCalledTimes(2);
  });

  it('with IndexedDB: every change of a burst is stored within a second, in one write', async () => {
    const factory = new IDBFactory();
    const storage = await openStorage({ indexedDB: factory });
    const base = newProject({ name: 'd.tif', sha256: '1'.repeat(64), source: 'file' }, 'Drag');
    const first = await storage.saveProject({ project: base });
    let writes = 0;
    const a = new Autosaver(async (p: Project) => { writes++; await storage.saveProject({ id: first.id, project: p }); });
    const t0 = performance.now();
    let last = base;
    for (let i = 0; i < 20; i++) {
      last = withHandles(base, [{ id: 'h', kind: 'point', from: [0, 0, 0], to: [i, i, 0] }]);
      a.schedule(last);
    }
    while (a.pending && performance.now() - t0 < 5000) await new Promise((r) => setTimeout(r, 10));
    const elapsed = performance.now() - t0;
    expect(writes).toBe(1);
    expect(elapsed).toBeLessThan(1000);
    storage.close();
    const reopened = await openStorage({ indexedDB: factory });
    expect((await reopened.getProject(first.id))!.project).toEqual(last);
    reopened.close();
  });
});
