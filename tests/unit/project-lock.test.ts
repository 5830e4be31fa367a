// One tab per project (src/ui/projects/lock.ts), against a LockManager that behaves like the browser's for
// `ifAvailable` requests: a name is granted to one holder until the callback's promise settles.
import { describe, expect, it } from 'vitest';
import { ProjectLock } from '../../src/ui/projects/lock';

function fakeLocks(opts: { refuse?: boolean } = {}): LockManager & { held: Set<string> } {
  const held = new Set<string>();
  const request = async (name: string, _o: LockOptions, cb: (lock: Lock | null) => unknown) => {
    if (opts.refuse) throw new DOMException('no locks here', 'SecurityError');
    if (held.has(name)) return cb(null);
    held.add(name);
    try { return await cb({ name, mode: 'exclusive' } as Lock); } finally { held.delete(name); }
  };
  return { held, request, query: async () => ({}) } as unknown as LockManager & { held: Set<string> };
}

const settle = () => new Promise((r) => setTimeout(r, 0));

describe('ProjectLock', () => {
  it('grants a project to one tab at a time, and again once that tab lets go', async () => {
    const locks = fakeLocks();
    const a = new ProjectLock(locks), b = new ProjectLock(locks);
    expect(await a.take('p1')).toBe(true);
    expect(await a.take('p1')).toBe(true); // the tab's own project again
    expect(await b.take('p1')).toBe(false);
    expect(b.id).toBeNull();
    expect(await b.take('p2')).toBe(true);
    a.release();
    await settle();
    expect(locks.held.has('berann-project:p1')).toBe(false);
    expect(await b.take('p1')).toBe(true);
    await settle();
    // Taking another project lets go of the one held.
    expect(b.id).toBe('p1');
    expect(locks.held.has('berann-project:p2')).toBe(false);
  });

  it('a refused request changes nothing that is held', async () => {
    const locks = fakeLocks();
    const a = new ProjectLock(locks), b = new ProjectLock(locks);
    await a.take('p1');
    await b.take('p2');
    expect(await b.take('p1')).toBe(false);
    expect(b.id).toBe('p2');
    expect(locks.held.has('berann-project:p2')).toBe(true);
  });

  it('without Web Locks, or where the browser refuses them, every request succeeds (last write wins, as before)', async () => {
    const none = new ProjectLock(null), other = new ProjectLock(null);
    expect(await none.take('p1')).toBe(true);
    expect(await other.take('p1')).toBe(true);
    const refused = new ProjectLock(fakeLocks({ refuse: true }));
    expect(await refused.take('p1')).toBe(true);
    expect(refused.id).toBe('p1');
  });
});
