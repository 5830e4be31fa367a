/**
 * Damaged browser storage (docs/storage.md, "Damaged records"): every record is checked when it is read, so a bad
 * project record is listed as damaged (and can be deleted) without hiding the others, a DEM record without `size`
 * or without its bytes neither shows "NaN B" nor is taken for a DEM, and start-up says what is wrong.
 */
import 'fake-indexeddb/auto';
import { IDBFactory } from 'fake-indexeddb';
import { wrap, type IDBPDatabase } from 'idb';
import { afterEach, describe, expect, it } from 'vitest';
import { newProject, serializeProject, withHandles, ProjectError, type Project } from '../../src/core/project';
import { chooseStartup } from '../../src/ui/persistence/startup';
import { openStorage, type ProjectStorage } from '../../src/ui/persistence/storage';

const opened: ProjectStorage[] = [];
afterEach(() => { while (opened.length) opened.pop()!.close(); });

async function fresh(factory: IDBFactory, now?: () => number): Promise<ProjectStorage> {
  const s = await openStorage({ indexedDB: factory, now });
  opened.push(s);
  return s;
}

function project(name: string, sha256: string): Project {
  return withHandles(newProject({ name: 'dem.tif', sha256, source: 'file' }, name), [{ id: 'h', kind: 'point', from: [1, 2, 3], to: [1, 2, 30] }]);
}

/** Writes records straight into the database, as another program or a damaged disk might have left them. */
async function plant(factory: IDBFactory, store: string, ...records: unknown[]): Promise<void> {
  const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
  for (const r of records) await db.put(store, r);
  db.close();
}

describe('damaged project records', () => {
  it('are listed as damaged, never crash the list, never hide the good ones', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const sha = await s.putDem('dem.tif', new Uint8Array([1, 2, 3]).buffer);
    const good = await s.saveProject({ project: project('Good', sha) });
    const text = serializeProject(project('No copies', sha));
    await plant(factory, 'projects',
      { id: 'no-name-no-date', project: text },                               // the list's copies are missing
      { id: 'no-text', name: 'Lost text', updated: 5 },                         // the project itself is missing
      { id: 'bad-text', name: 'Bad text', updated: 6, project: '{"format":"berann-project","version":1,"handles":7}' },
      { id: 'not-json', name: 'Not JSON', updated: 7, project: '{' },
      { id: 'odd-fields', name: 42, updated: 'yesterday', thumbnail: 'javascript:alert(1)', project: 12 });

    const list = await s.listProjects();
    expect(list.map((p) => p.id).sort()).toEqual(['bad-text', 'no-name-no-date', 'no-text', 'not-json', 'odd-fields', good.id].sort());
    const byId = new Map(list.map((p) => [p.id, p]));
    expect(byId.get(good.id)!.damaged).toBeUndefined();
    // Copies missing from the record are taken from its project, which is intact: it opens.
    expect(byId.get('no-name-no-date')).toMatchObject({ name: 'No copies', updated: 0, demSha256: sha, demName: 'dem.tif' });
    expect(byId.get('no-name-no-date')!.damaged).toBeUndefined();
    expect((await s.getProject('no-name-no-date'))!.project.name).toBe('No copies');
    expect(byId.get('no-text')!.damaged).toBe('Saved project "Lost text" is damaged (its project text is missing)');
    expect(byId.get('bad-text')!.damaged).toMatch(/^Saved project "Bad text": dem: missing/);
    expect(byId.get('not-json')!.damaged).toMatch(/^Saved project "Not JSON": not valid JSON/);
    expect(byId.get('odd-fields')).toMatchObject({ name: 'Unnamed project', updated: 0, thumbnail: null });
    expect(byId.get('odd-fields')!.damaged).toMatch(/damaged/);
    for (const p of list) expect(typeof p.name === 'string' && Number.isFinite(p.updated)).toBe(true);
    // Newest first; an unknown date last.
    expect(list[0].id).toBe(good.id);
    expect(list.at(-1)!.updated).toBe(0);
  });

  it('cannot be opened, renamed or copied (a ProjectError naming them), but can be deleted and restored', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    await plant(factory, 'projects', { id: 'x', name: 'Broken', updated: 1 });
    for (const f of [() => s.getProject('x'), () => s.renameProject('x', 'New'), () => s.duplicateProject('x')]) {
      await expect(f()).rejects.toThrow(ProjectError);
      await expect(f()).rejects.toThrow('Saved project "Broken" is damaged');
    }
    expect(await s.deleteProject('x')).toBe(true);
    expect(await s.listProjects()).toEqual([]);
    expect(await s.undeleteProject('x')).toBe(true);
    expect((await s.listProjects())[0].damaged).toBeTruthy();
  });

  it('a damaged trash entry neither stops the purge nor the next start', async () => {
    const factory = new IDBFactory();
    (await fresh(factory)).close(); // creates the database
    await plant(factory, 'trash', { id: 'no-date', record: null }, { id: 'no-record', deletedAt: 0 });
    const s = await fresh(factory);
    expect(s.persistent).toBe(true);
    expect(await s.undeleteProject('no-date')).toBe(false);
    expect(await s.purgeTrash()).toBe(0); // both went at the start
    const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
    expect(await db.getAllKeys('trash')).toEqual([]);
    db.close();
  });
});

describe('damaged DEM records', () => {
  it('a DEM without `size` counts its bytes (no "NaN B")', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    await s.saveProject({ project: project('P', 'a'.repeat(64)) }); // creates the database
    await plant(factory, 'dems', { sha256: 'a'.repeat(64), name: 'dem.tif', bytes: new Uint8Array(1000).buffer, added: 1 });
    const u = await s.usage();
    expect(Number.isFinite(u.bytes)).toBe(true);
    expect(u.bytes).toBeGreaterThanOrEqual(1000);
    expect((await s.getDem('a'.repeat(64)))!.size).toBe(1000);
  });

  it('a DEM without its bytes is not taken for a DEM, and storing the file again repairs it', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const bytes = new Uint8Array([9, 8, 7, 6]).buffer;
    const sha = await s.putDem('dem.tif', bytes);
    await plant(factory, 'dems', { sha256: sha, name: 'dem.tif', size: 4, added: 1 });
    expect(await s.getDem(sha)).toBeUndefined();
    expect(await s.lookupDem(sha)).toEqual({ kind: 'damaged', reason: 'its bytes are missing' });
    await plant(factory, 'dems', { sha256: sha, name: 'dem.tif', size: 400, bytes: new Uint8Array(4).buffer, added: 1 });
    expect(await s.lookupDem(sha)).toEqual({ kind: 'damaged', reason: '4 of its 400 bytes are left' });
    expect(await s.usage()).toMatchObject({ bytes: expect.any(Number) });
    await s.putDem('dem.tif', bytes);
    expect(new Uint8Array((await s.getDem(sha))!.bytes as ArrayBuffer)).toEqual(new Uint8Array(bytes));
  });
});

describe('start-up messages', () => {
  it('a saved project whose DEM copy is damaged or gone says so and how to reopen it', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const sha = await s.putDem('dem.tif', new Uint8Array([1, 2]).buffer);
    const saved = await s.saveProject({ project: project('Valley', sha) });
    await s.setLastProjectId(saved.id);
    await plant(factory, 'dems', { sha256: sha, name: 'dem.tif', size: 2, added: 1 });
    const damaged = await chooseStartup(s, '');
    expect(damaged.choice.kind).toBe('none');
    expect(damaged.message).toBe('Saved project "Valley" cannot open: the copy of its DEM dem.tif stored in this browser is damaged (its bytes are missing). Open dem.tif with "Open DEM", then open the project from the Projects dialog.');
    const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
    await db.delete('dems', sha);
    db.close();
    const gone = await chooseStartup(s, '');
    expect(gone.choice.kind).toBe('none');
    expect(gone.message).toBe('Saved project "Valley" cannot open: its DEM dem.tif is not stored in this browser. Open dem.tif with "Open DEM", then open the project from the Projects dialog.');
  });

  it('a project from a newer Berann: one full stop, not "version 1.."', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const saved = await s.saveProject({ project: project('Future', 'b'.repeat(64)) });
    await s.setLastProjectId(saved.id);
    const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
    await db.put('projects', { ...(await db.get('projects', saved.id)), project: JSON.stringify({ format: 'berann-project', version: 99 }) });
    db.close();
    const r = await chooseStartup(s, '');
    expect(r.message).toMatch(/this version reads version 1\. It is kept as it is; open another project from the projects dialog\.$/);
    expect(r.message).not.toContain('..');
  });
});
