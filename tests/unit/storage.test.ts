import 'fake-indexeddb/auto';
import { IDBFactory, IDBObjectStore } from 'fake-indexeddb';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { wrap, type IDBPDatabase } from 'idb';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { newProject, withHandles, ProjectError, type Project } from '../../src/core/project';
import { History } from '../../src/core/history';
import { sha256Hex } from '../../src/core/sha256';
import { openStorage, type ProjectStorage } from '../../src/ui/persistence/storage';

const fujiPath = fileURLToPath(new URL('../../../shared/data/samples/fuji_srtm1_cog.tif', import.meta.url));
const fuji = (() => { const b = readFileSync(fujiPath); return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength) as ArrayBuffer; })();

const opened: ProjectStorage[] = [];
async function open(factory: IDBFactory, extra: Parameters<typeof openStorage>[0] = {}): Promise<ProjectStorage> {
  const s = await openStorage({ indexedDB: factory, ...extra });
  opened.push(s);
  return s;
}
afterEach(() => {
  vi.restoreAllMocks();
  while (opened.length) opened.pop()!.close();
});

function project(sha256: string, name: string, nHandles = 2, demName = 'fuji_srtm1_cog.tif'): Project {
  const p = newProject({ name: demName, sha256, source: 'file' }, name);
  return withHandles(p, Array.from({ length: nHandles }, (_, i) => ({ id: `h${i}`, kind: 'point' as const, from: [138.7 + i * 0.01, 35.36, 3000], to: [138.7 + i * 0.01, 35.36, 3500 + i] })));
}

/** Raw access to the same database, to see what really reached IndexedDB. */
async function raw(factory: IDBFactory): Promise<IDBPDatabase> {
  return (await wrap(factory.open('berann'))) as IDBPDatabase;
}

const bytes = (n: number, seed: number) => Uint8Array.from({ length: n }, (_, i) => (i * 31 + seed) & 255).buffer;

describe('project storage (IndexedDB)', () => {
  it('reopens the last project exactly: project, history, thumbnail and DEM', async () => {
    const factory = new IDBFactory();
    const s1 = await open(factory);
    expect(s1.persistent).toBe(true);
    expect(s1.warning).toBeNull();
    const sha = await s1.putDem('fuji_srtm1_cog.tif', fuji);
    const p = { ...project(sha, 'Fuji «south» 富士'), view: { camera: { position: [1.5, 2, 3] as [number, number, number], target: [0, 0, 0] as [number, number, number], fov: 35, mapCentre: [0, 0] as [number, number], mapHeight: 500 }, fov: 35 }, texture: { kind: 'hillshade' } };
    const h = new History(p.handles);
    h.push(withHandles(p, []).handles, 'Delete handles');
    h.undo();
    const saved = await s1.saveProject({ project: p, history: h.toJSON(), thumbnail: 'data:image/png;base64,iVBORw0KGgo=' });
    await s1.setLastProjectId(saved.id);
    s1.close();

    const s2 = await open(factory);
    const id = await s2.getLastProjectId();
    expect(id).toBe(saved.id);
    const back = await s2.getProject(id!);
    expect(back!.project).toEqual(p);
    expect(back!.thumbnail).toBe('data:image/png;base64,iVBORw0KGgo=');
    expect([back!.name, back!.demName, back!.demSha256]).toEqual(['Fuji «south» 富士', 'fuji_srtm1_cog.tif', sha]);
    const restored = History.fromJSON(back!.history, (v) => v as Project['handles']);
    expect(restored.present).toEqual(p.handles);
    expect(restored.redo()).toEqual([]);
    const dem = await s2.getDem(back!.demSha256);
    expect(dem!.size).toBe(fuji.byteLength);
    // Buffer.equals: vitest's deep equality walks a 2 MB array element by element.
    expect(Buffer.from(dem!.bytes as ArrayBuffer).equals(Buffer.from(fuji))).toBe(true);
    expect(await sha256Hex(dem!.bytes as ArrayBuffer)).toBe(createHash('sha256').update(Buffer.from(fuji)).digest('hex'));
  });

  it('stores a DEM once for two projects that use it', async () => {
    const factory = new IDBFactory();
    const s = await open(factory);
    const demPuts = vi.spyOn(IDBObjectStore.prototype, 'put');
    const a = await s.putDem('fuji.tif', fuji);
    const b = await s.putDem('copy of fuji.tif', fuji.slice(0));
    expect(b).toBe(a);
    await s.saveProject({ project: project(a, 'One') });
    await s.saveProject({ project: project(a, 'Two') });
    expect(demPuts.mock.contexts.filter((c) => (c as IDBObjectStore).name === 'dems')).toHaveLength(1);
    const db = await raw(factory);
    expect(await db.count('dems')).toBe(1);
    expect(await db.count('projects')).toBe(2);
    db.close();
  });

  it('lists newest first, renames, duplicates, deletes and undeletes', async () => {
    let t = 1000;
    const s = await open(new IDBFactory(), { now: () => t });
    const sha = await s.putDem('d.tif', bytes(100, 1));
    const a = await s.saveProject({ project: project(sha, 'Alpha'), thumbnail: 'data:image/png;base64,AA==' });
    t = 2000;
    const b = await s.saveProject({ project: project(sha, 'Beta') });
    expect((await s.listProjects()).map((x) => x.name)).toEqual(['Beta', 'Alpha']);
    expect((await s.listProjects())[1]).toEqual({ id: a.id, name: 'Alpha', thumbnail: 'data:image/png;base64,AA==', updated: 1000, demSha256: sha, demName: 'fuji_srtm1_cog.tif' });

    t = 3000;
    expect(await s.renameProject(a.id, '  <b>Gamma</b>  ')).toBe(true);
    const renamed = await s.getProject(a.id);
    expect(renamed!.name).toBe('<b>Gamma</b>');
    expect(renamed!.project.name).toBe('<b>Gamma</b>');
    expect(renamed!.thumbnail).toBe('data:image/png;base64,AA==');
    expect(await s.renameProject('nope', 'x')).toBe(false);

    t = 4000;
    const copy = await s.duplicateProject(b.id);
    expect(copy!.id).not.toBe(b.id);
    expect(copy!.name).toBe('Beta (copy)');
    expect((await s.getProject(copy!.id))!.project.handles).toEqual((await s.getProject(b.id))!.project.handles);
    expect((await s.listProjects()).map((x) => x.name)).toEqual(['Beta (copy)', '<b>Gamma</b>', 'Beta']);

    // Saving again keeps the thumbnail and history unless new ones are given, and moves the project to the top.
    t = 5000;
    await s.saveProject({ id: a.id, project: renamed!.project, history: { format: 'berann-history', mark: 1 } });
    await s.saveProject({ id: a.id, project: { ...renamed!.project, handles: [] } });
    const list = await s.listProjects();
    expect(list[0]).toMatchObject({ id: a.id, thumbnail: 'data:image/png;base64,AA==', updated: 5000 });
    expect((await s.getProject(a.id))!.history).toEqual({ format: 'berann-history', mark: 1 });
    await s.saveProject({ id: a.id, project: renamed!.project, history: null, thumbnail: null });
    expect(await s.getProject(a.id)).toMatchObject({ history: null, thumbnail: null });

    await s.setLastProjectId(b.id);
    expect(await s.deleteProject(b.id)).toBe(true);
    expect((await s.listProjects()).map((x) => x.id)).not.toContain(b.id);
    expect(await s.getProject(b.id)).toBeUndefined();
    expect(await s.getLastProjectId()).toBeNull();
    expect(await s.undeleteProject(b.id)).toBe(true);
    expect((await s.listProjects()).map((x) => x.id)).toContain(b.id);
    expect(await s.getLastProjectId()).toBe(b.id);
    expect(await s.undeleteProject(b.id)).toBe(false);
    expect(await s.deleteProject('nope')).toBe(false);
  });

  it('purges the trash after the delay, and the DEMs no project uses any more', async () => {
    const factory = new IDBFactory();
    const s0 = await open(factory);
    const shaA = await s0.putDem('a.tif', bytes(1000, 1));
    const shaB = await s0.putDem('b.tif', bytes(1000, 2));
    const onlyA = await s0.saveProject({ project: project(shaA, 'Only A') });
    const b1 = await s0.saveProject({ project: project(shaB, 'B one') });
    await s0.saveProject({ project: project(shaB, 'B two') });
    s0.close();

    // A new session: the DEMs are not in use in it, so they may be collected.
    const s = await open(factory, { trashMs: 60 });
    await s.deleteProject(onlyA.id);
    await s.deleteProject(b1.id);
    expect(await s.getDem(shaA)).toBeDefined();
    await new Promise((r) => setTimeout(r, 250));
    expect(await s.undeleteProject(onlyA.id)).toBe(false);
    expect(await s.getDem(shaA)).toBeUndefined();
    expect(await s.getDem(shaB)).toBeDefined();
    expect((await s.listProjects()).map((x) => x.name)).toEqual(['B two']);
  });

  it('keeps a DEM stored in this session even when no saved project refers to it yet', async () => {
    const s = await open(new IDBFactory(), { trashMs: 0 });
    const sha = await s.putDem('a.tif', bytes(10, 3));
    const p = await s.saveProject({ project: project(sha, 'P') });
    await s.deleteProject(p.id);
    await s.purgeTrash();
    expect(await s.getDem(sha)).toBeDefined();
  });

  it('purges an expired trash at the next start', async () => {
    const factory = new IDBFactory();
    let t = 0;
    const s1 = await open(factory, { now: () => t });
    const p = await s1.saveProject({ project: project('c'.repeat(64), 'Doomed') });
    const keep = await s1.saveProject({ project: project('c'.repeat(64), 'Kept') });
    await s1.deleteProject(p.id);
    s1.close();
    t = 10_000;
    const s2 = await open(factory, { now: () => t });
    expect(await s2.undeleteProject(p.id)).toBe(true);
    await s2.deleteProject(p.id);
    s2.close();
    t = 45_000;
    const s3 = await open(factory, { now: () => t });
    expect(await s3.undeleteProject(p.id)).toBe(false);
    expect((await s3.listProjects()).map((x) => x.id)).toEqual([keep.id]);
  });

  it('purges trash left by an earlier session when each entry is due', async () => {
    vi.useFakeTimers({ toFake: ['setTimeout', 'clearTimeout', 'Date'], now: 0 });
    // fake-indexeddb runs on setImmediate, which stays real: let its work finish.
    const settle = async () => { for (let i = 0; i < 200; i++) await new Promise((r) => setImmediate(r)); };
    try {
      const factory = new IDBFactory();
      const s1 = await open(factory);
      const a = await s1.saveProject({ project: project('7'.repeat(64), 'A') });
      const b = await s1.saveProject({ project: project('7'.repeat(64), 'B') });
      await s1.deleteProject(a.id);
      vi.setSystemTime(10_000);
      await s1.deleteProject(b.id);
      s1.close();
      vi.setSystemTime(20_000);
      const s2 = await open(factory);
      const db = await raw(factory);
      expect(await db.count('trash')).toBe(2);
      await vi.advanceTimersByTimeAsync(10_001);
      await settle();
      expect(await db.getAllKeys('trash')).toEqual([b.id]);
      await vi.advanceTimersByTimeAsync(10_000);
      await settle();
      expect(await db.count('trash')).toBe(0);
      expect(await s2.undeleteProject(b.id)).toBe(false);
      db.close();
    } finally {
      vi.useRealTimers();
    }
  });

  it('reports a stored project that no longer validates by name', async () => {
    const factory = new IDBFactory();
    const s = await open(factory);
    const p = await s.saveProject({ project: project('d'.repeat(64), 'Old one') });
    const db = await raw(factory);
    const rec = await db.get('projects', p.id);
    await db.put('projects', { ...rec, project: '{"format":"berann-project","version":1}' });
    db.close();
    await expect(s.getProject(p.id)).rejects.toThrow(ProjectError);
    await expect(s.getProject(p.id)).rejects.toThrow(/^Saved project "Old one": dem: missing/);
  });

  it('a quota error switches to memory, warns once and keeps every project readable', async () => {
    const factory = new IDBFactory();
    const warnings: string[] = [];
    const s = await open(factory, { onWarning: (m) => warnings.push(m) });
    const sha = await s.putDem('d.tif', bytes(500, 4));
    const before = await s.saveProject({ project: project(sha, 'Saved before') });

    const realPut = IDBObjectStore.prototype.put;
    vi.spyOn(IDBObjectStore.prototype, 'put').mockImplementation(function (this: IDBObjectStore, ...args: Parameters<IDBObjectStore['put']>) {
      if (this.name === 'projects') throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
      return realPut.apply(this, args);
    });
    const changed = withHandles(project(sha, 'Saved before'), []);
    await s.saveProject({ id: before.id, project: changed });
    const fresh = await s.saveProject({ project: project(sha, 'Made after') });

    expect(s.persistent).toBe(false);
    expect(warnings).toEqual([expect.stringMatching(/^Saving in the browser failed \(the storage space for this site is full\); work is kept in memory only for this tab — download the project to keep it\.$/)]);
    expect(s.warning).toBe(warnings[0]);
    expect((await s.getProject(before.id))!.project.handles).toEqual([]);
    expect((await s.getProject(fresh.id))!.name).toBe('Made after');
    expect((await s.listProjects()).map((x) => x.name).sort()).toEqual(['Made after', 'Saved before']);
    expect(await s.getDem(sha)).toBeDefined();

    // Deleting in memory hides the IndexedDB copy too, and undelete brings it back.
    await s.deleteProject(before.id);
    expect((await s.listProjects()).map((x) => x.name)).toEqual(['Made after']);
    await s.undeleteProject(before.id);
    expect((await s.getProject(before.id))!.project.handles).toEqual([]);
    expect(warnings).toHaveLength(1);

    // IndexedDB still holds the last state it accepted; nothing after the failure was half-written there.
    vi.restoreAllMocks();
    const db = await raw(factory);
    expect(await db.count('projects')).toBe(1);
    expect((await db.get('projects', before.id)).name).toBe('Saved before');
    db.close();
  });

  it('a transaction the browser aborts also switches to memory without losing the write', async () => {
    const warnings: string[] = [];
    const s = await open(new IDBFactory(), { onWarning: (m) => warnings.push(m) });
    const realPut = IDBObjectStore.prototype.put;
    vi.spyOn(IDBObjectStore.prototype, 'put').mockImplementation(function (this: IDBObjectStore, ...args: Parameters<IDBObjectStore['put']>) {
      const req = realPut.apply(this, args);
      this.transaction.abort();
      return req;
    });
    const p = await s.saveProject({ project: project('e'.repeat(64), 'Aborted') });
    expect(s.persistent).toBe(false);
    expect(warnings[0]).toMatch(/^Saving in the browser failed \(/);
    expect((await s.getProject(p.id))!.name).toBe('Aborted');
  });

  it('never throws when IndexedDB is missing, refused or newer, and works in memory', async () => {
    const cases: [Parameters<typeof openStorage>[0], RegExp][] = [
      [{ indexedDB: null }, /IndexedDB is not available/],
      [{ indexedDB: { open: () => { throw new DOMException('denied', 'SecurityError'); } } as unknown as IDBFactory }, /private browsing/],
    ];
    const newer = new IDBFactory();
    ((await wrap(newer.open('berann', 7))) as IDBPDatabase).close();
    cases.push([{ indexedDB: newer }, /written by a newer Berann/]);

    for (const [options, reason] of cases) {
      const warnings: string[] = [];
      const s = await openStorage({ ...options, onWarning: (m) => warnings.push(m) });
      opened.push(s);
      expect(s.persistent).toBe(false);
      expect(s.warning).toMatch(/^Your browser refused storage \(.+\); work is kept in memory only for this tab — download the project to keep it\.$/);
      expect(s.warning).toMatch(reason);
      expect(warnings).toEqual([s.warning]);
      const sha = await s.putDem('m.tif', bytes(64, 5));
      const p = await s.saveProject({ project: project(sha, 'In memory') });
      await s.setLastProjectId(p.id);
      expect((await s.getProject((await s.getLastProjectId())!))!.name).toBe('In memory');
      expect((await s.usage()).bytes).toBeGreaterThanOrEqual(64);
    }
  });

  it('works in memory when another tab blocks the database, instead of waiting for ever', async () => {
    const real = new IDBFactory();
    const holder = (await wrap(real.open('held', 1))) as IDBPDatabase; // an old tab that ignores versionchange
    // A factory whose open asks for a newer version of a database that tab holds: the request stays blocked.
    const factory = { open: () => real.open('held', 2) } as unknown as IDBFactory;
    const t0 = performance.now();
    const s = await open(factory, { openTimeoutMs: 100 });
    expect(performance.now() - t0).toBeLessThan(2000);
    expect(s.persistent).toBe(false);
    expect(s.warning).toMatch(/another Berann tab holds the saved projects open; close it and reload/);
    const p = await s.saveProject({ project: project('9'.repeat(64), 'Blocked') });
    expect((await s.getProject(p.id))!.name).toBe('Blocked');
    holder.close();
  });

  it('steps aside for a newer Berann in another tab and carries on in memory', async () => {
    const factory = new IDBFactory();
    const warnings: string[] = [];
    const s = await open(factory, { onWarning: (m) => warnings.push(m) });
    const before = await s.saveProject({ project: project('8'.repeat(64), 'Before') });
    const newer = (await wrap(factory.open('berann', 2))) as IDBPDatabase; // would be blocked if we held on
    expect(s.persistent).toBe(false);
    expect(warnings).toEqual([expect.stringMatching(/a newer Berann opened in another tab; reload this tab to save again/)]);
    const after = await s.saveProject({ project: project('8'.repeat(64), 'After') });
    expect((await s.getProject(after.id))!.name).toBe('After');
    expect(await newer.get('projects', before.id)).toBeDefined();
    expect(await newer.get('projects', after.id)).toBeUndefined();
    newer.close();
  });

  it('reports usage: the browser estimate when there is one, else a count of what is stored', async () => {
    const s = await open(new IDBFactory());
    const u0 = await s.usage();
    expect(u0.source).toBe('counted');
    await s.putDem('a.tif', bytes(12345, 6));
    const u1 = await s.usage();
    expect(u1.bytes - u0.bytes).toBe(12345);
    await s.saveProject({ project: project('f'.repeat(64), 'P', 10) });
    expect((await s.usage()).bytes).toBeGreaterThan(u1.bytes + 1000);

    vi.stubGlobal('navigator', { storage: { estimate: async () => ({ usage: 777, quota: 10_000 }) } });
    try {
      expect(await s.usage()).toEqual({ bytes: 777, quota: 10_000, source: 'browser' });
    } finally {
      vi.unstubAllGlobals();
    }
  });
});
