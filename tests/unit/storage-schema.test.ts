import { describe, expect, expectTypeOf, it } from 'vitest';
import { MemoryBackend, OverlayBackend } from '../../src/ui/persistence/backends';
import type { MetaRecord, ProjectRecord, TrashRecord } from '../../src/ui/persistence/schema';
import type { StoredDem } from '../../src/ui/persistence/storage';

const project: ProjectRecord = { id: 'p1', name: 'Teton', thumbnail: null, updated: 1, demSha256: 'ab', demName: 'teton.tif', project: '{}', history: null };

describe('the typed store schema', () => {
  it('types every read by its store (npm test type-checks this file)', () => {
    const b = new MemoryBackend();
    expectTypeOf(b.get('projects', 'p1')).resolves.toEqualTypeOf<ProjectRecord | undefined>();
    expectTypeOf(b.get('dems', 'ab')).resolves.toEqualTypeOf<StoredDem | undefined>();
    expectTypeOf(b.getAll('trash')).resolves.toEqualTypeOf<TrashRecord[]>();
    expectTypeOf(b.get('meta', 'k')).resolves.toEqualTypeOf<MetaRecord | undefined>();
    // A record of another store's shape is refused at compile time.
    // @ts-expect-error a project record does not go into the DEM store
    void b.write([{ store: 'dems', put: project }]);
  });

  it("keys each store's records by its key path, in memory and over a read-only database", async () => {
    const below = new MemoryBackend();
    await below.write([{ store: 'projects', put: project }, { store: 'meta', put: { key: 'lastProjectId', value: 'p1' } }]);
    const over = new OverlayBackend(new MemoryBackend(), below);
    await over.write([{ store: 'trash', put: { id: 'p1', deletedAt: 5, record: project } }, { store: 'projects', del: 'p1' }]);
    expect(await over.get('projects', 'p1')).toBeUndefined();
    expect((await over.get('trash', 'p1'))?.record.name).toBe('Teton');
    expect((await over.getAll('meta')).map((m) => m.value)).toEqual(['p1']);
    expect(await below.get('projects', 'p1')).toEqual(project);
  });
});
