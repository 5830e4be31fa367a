/**
 * The storage leak (docs/storage.md, purges): when a deleted project is purged, its draped image and its ESRI
 * grid's .prj go with its DEM — each unless another project (or a project still in the trash) refers to it.
 */
import 'fake-indexeddb/auto';
import { IDBFactory } from 'fake-indexeddb';
import { wrap, type IDBPDatabase } from 'idb';
import { afterEach, describe, expect, it } from 'vitest';
import { newProject, type Project } from '../../src/core/project';
import { openStorage, type ProjectStorage } from '../../src/ui/persistence/storage';

const opened: ProjectStorage[] = [];
afterEach(() => { while (opened.length) opened.pop()!.close(); });

let clock = 1_000_000;
async function session(factory: IDBFactory): Promise<ProjectStorage> {
  const s = await openStorage({ indexedDB: factory, trashMs: 1000, now: () => clock });
  opened.push(s);
  return s;
}

async function storedKeys(factory: IDBFactory): Promise<string[]> {
  const db = (await wrap(factory.open('berann'))) as IDBPDatabase;
  const keys = (await db.getAllKeys('dems')) as string[];
  db.close();
  return keys.sort();
}

/** A project on an ESRI grid (its .prj stored beside it) with a draped image, as the app saves one. */
function gridProject(name: string, dem: string, prj: string, texture: string): Project {
  return { ...newProject({ name: 'grid.asc', sha256: dem, source: 'file' }, name), view: { demPrjSha256: prj }, texture: { name: 'ortho.png', sha256: texture, mimeType: 'image/png' } };
}

const bytes = (seed: number) => Uint8Array.from({ length: 64 }, (_, i) => (i * 7 + seed) & 255).buffer;

describe('purging a deleted project', () => {
  it('deletes its DEM, draped image and .prj', async () => {
    const factory = new IDBFactory();
    const s1 = await session(factory);
    const dem = await s1.putDem('grid.asc', bytes(1));
    const prj = await s1.putDem('grid.asc.prj', bytes(2));
    const tex = await s1.putDem('texture ortho.png', bytes(3));
    const p = await s1.saveProject({ project: gridProject('Grid', dem, prj, tex) });
    s1.close();

    // Another session: nothing is pinned as "stored in this session" any more.
    const s2 = await session(factory);
    expect(await storedKeys(factory)).toEqual([dem, prj, tex].sort());
    expect(await s2.deleteProject(p.id)).toBe(true);
    clock += 2000;
    expect(await s2.purgeTrash()).toBe(1);
    expect(await storedKeys(factory)).toEqual([]);
  });

  it('keeps the files another project or a trashed project still uses', async () => {
    const factory = new IDBFactory();
    const s1 = await session(factory);
    const dem = await s1.putDem('grid.asc', bytes(11));
    const prj = await s1.putDem('grid.asc.prj', bytes(12));
    const tex = await s1.putDem('texture ortho.png', bytes(13));
    const own = await s1.putDem('texture other.png', bytes(14));
    const a = await s1.saveProject({ project: gridProject('A', dem, prj, tex) });
    const b = await s1.saveProject({ project: gridProject('B', dem, prj, own) });
    const c = await s1.saveProject({ project: gridProject('C', dem, prj, tex) });
    s1.close();

    const s2 = await session(factory);
    await s2.deleteProject(a.id);
    clock += 500;
    await s2.deleteProject(c.id); // still restorable when A is purged
    clock += 700;
    expect(await s2.purgeTrash()).toBe(1); // A only
    expect(await storedKeys(factory)).toEqual([dem, prj, tex, own].sort());
    await s2.deleteProject(b.id);
    clock += 2000;
    expect(await s2.purgeTrash()).toBe(2);
    expect(await storedKeys(factory)).toEqual([]);
  });

  it('at the next start, too', async () => {
    const factory = new IDBFactory();
    const s1 = await session(factory);
    const dem = await s1.putDem('grid.asc', bytes(21));
    const prj = await s1.putDem('grid.asc.prj', bytes(22));
    const tex = await s1.putDem('texture ortho.png', bytes(23));
    const p = await s1.saveProject({ project: gridProject('Grid', dem, prj, tex) });
    await s1.deleteProject(p.id);
    s1.close(); // the tab closes before its purge timer fires
    clock += 5000;
    await session(factory);
    expect(await storedKeys(factory)).toEqual([]);
  });
});
