import 'fake-indexeddb/auto';
import { IDBFactory } from 'fake-indexeddb';
import { wrap, type IDBPDatabase } from 'idb';
import { afterEach, describe, expect, it } from 'vitest';
import { newProject, withHandles, type Project } from '../../src/core/project';
import { encodeProjectLink } from '../../src/core/project/link';
import { chooseStartup, looksLikeProjectLink } from '../../src/ui/persistence/startup';
import { openStorage, type ProjectStorage } from '../../src/ui/persistence/storage';

const opened: ProjectStorage[] = [];
afterEach(() => { while (opened.length) opened.pop()!.close(); });

async function fresh(factory = new IDBFactory()) {
  const s = await openStorage({ indexedDB: factory });
  opened.push(s);
  return s;
}

function project(name: string, sha256: string, source = 'file'): Project {
  return withHandles(newProject({ name: 'dem.tif', sha256, source }, name), [{ id: 'h', kind: 'point', from: [1, 2, 3], to: [1, 2, 30] }]);
}

async function snapshot(factory: IDBFactory): Promise<unknown> {
  const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
  const out = { projects: await db.getAll('projects'), meta: await db.getAll('meta'), dems: await db.getAllKeys('dems') };
  db.close();
  return out;
}

describe('chooseStartup', () => {
  it('reopens the last project with its stored DEM when there is no link', async () => {
    const s = await fresh();
    const sha = await s.putDem('dem.tif', new Uint8Array([1, 2, 3]).buffer);
    const saved = await s.saveProject({ project: project('Last', sha) });
    await s.saveProject({ project: project('Other', sha) });
    await s.setLastProjectId(saved.id);
    const r = await chooseStartup(s, '');
    expect(r.message).toBeNull();
    expect(r.choice.kind).toBe('last');
    if (r.choice.kind !== 'last') return;
    expect(r.choice.stored.project.name).toBe('Last');
    expect(r.choice.dem!.sha256).toBe(sha);
    expect((await chooseStartup(s, '#help')).choice.kind).toBe('last');
  });

  it('opens a link, finding its local-file DEM in storage when this browser has it', async () => {
    const s = await fresh();
    const sha = await s.putDem('dem.tif', new Uint8Array([4, 5, 6]).buffer);
    const linked = project('Shared', sha);
    const r = await chooseStartup(s, `#p=${encodeProjectLink(linked)}`);
    expect(r.choice).toMatchObject({ kind: 'link', project: linked, dem: { kind: 'file', sha256: sha } });
    if (r.choice.kind === 'link') expect(r.choice.storedDem!.sha256).toBe(sha);
    const other = await chooseStartup(s, `#p=${encodeProjectLink(project('Sample', '0'.repeat(64), 'sample:fuji'))}`);
    expect(other.choice).toMatchObject({ kind: 'link', dem: { kind: 'sample', id: 'fuji' }, storedDem: undefined });
  });

  it('a damaged link gives a message, falls back to the last project and changes nothing stored', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const sha = await s.putDem('dem.tif', new Uint8Array([7, 8]).buffer);
    const saved = await s.saveProject({ project: project('Mine', sha) });
    await s.setLastProjectId(saved.id);
    const before = await snapshot(factory);
    const link = encodeProjectLink(project('Shared', '2'.repeat(64)));
    for (const hash of [`#p=${link.slice(0, -6)}`, `#p=${'A'.repeat(200_000)}`, '#p=hello', `#p=b9.${link.slice(3)}`]) {
      const r = await chooseStartup(s, hash);
      expect(r.choice.kind).toBe('last');
      expect(r.message).toMatch(/^This link (is damaged|is too large|is not a Berann project link|was made by a newer Berann).* Your saved projects are unchanged\.$/);
    }
    expect(await snapshot(factory)).toEqual(before);
  });

  it('reports a saved project that no longer reads, without touching it', async () => {
    const factory = new IDBFactory();
    const s = await fresh(factory);
    const saved = await s.saveProject({ project: project('Broken', '3'.repeat(64)) });
    await s.setLastProjectId(saved.id);
    const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
    await db.put('projects', { ...(await db.get('projects', saved.id)), project: '{"format":"berann-project","version":1,"handles":7}' });
    db.close();
    const before = await snapshot(factory);
    const r = await chooseStartup(s, '');
    expect(r.choice.kind).toBe('none');
    expect(r.message).toMatch(/^Saved project "Broken": .+\. It is kept as it is; open another project from the projects dialog\.$/);
    expect(await snapshot(factory)).toEqual(before);
  });

  it('starts empty in a fresh browser', async () => {
    expect(await chooseStartup(await fresh(), '')).toEqual({ choice: { kind: 'none' }, message: null });
  });

  it('tells Berann links from other fragments', () => {
    expect(looksLikeProjectLink('#p=b1.xyz')).toBe(true);
    expect(looksLikeProjectLink('#v=1&p=b1.xyz')).toBe(true);
    expect(looksLikeProjectLink('b1.xyz')).toBe(true);
    expect(looksLikeProjectLink('#help')).toBe(false);
    expect(looksLikeProjectLink('')).toBe(false);
    expect(looksLikeProjectLink('#top=1')).toBe(false);
  });
});
