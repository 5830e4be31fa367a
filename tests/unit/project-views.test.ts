// Saved views (the `views` section) and the overlay toggles of the view section: what the schema accepts and refuses,
// and that both survive a project file and a link unchanged (docs/project-format.md).
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { z } from 'zod';
import { newProject, parseProject, serializeProject, type Project, type SavedView } from '../../src/core/project';
import { MAX_VIEWS } from '../../src/core/project/schema';
import { decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';

const SHA = 'b'.repeat(64);
const VIEWS: SavedView[] = [
  { name: 'Summit from the south', position: [1200.5, -8400.25, 5200], target: [0, 0, 3000], fov: 35 },
  { name: 'Lake Kawaguchi', position: [-3000, 9000.125, 1800], target: [-2500, 8000, 900], fov: 60 },
];

function project(extra: Partial<Project> = {}): Project {
  return { ...newProject({ name: 'fuji.tif', sha256: SHA, source: 'sample:fuji' }, 'Fuji'), ...extra };
}

const refusal = (v: unknown): string => {
  try {
    parseProject(v, 'p.json');
  } catch (e) {
    return (e as Error).message;
  }
  throw new Error('expected the project to be refused');
};

describe('the views section', () => {
  it('is optional: a project without it reads and writes without one', () => {
    const p = parseProject(JSON.parse(serializeProject(project())));
    expect(p.views).toBeUndefined();
    expect(serializeProject(p)).not.toContain('"views"');
  });

  it('round-trips through a project file, in order, beside the view section', () => {
    const p = project({ view: { fov: 40, overlays: { vectors: true, foldOver: false, originalContours: true } }, views: VIEWS });
    const text = serializeProject(p);
    const back = parseProject(text, 'p.json');
    expect(back.views).toEqual(VIEWS);
    expect(back.view?.overlays).toEqual({ vectors: true, foldOver: false, originalContours: true });
    // Written after `view` and before `history`, each triple on one line.
    expect(Object.keys(JSON.parse(text))).toEqual(['format', 'version', 'name', 'dem', 'deformation', 'handles', 'view', 'views']);
    expect(text).toContain('"position": [1200.5, -8400.25, 5200]');
    expect(serializeProject(back)).toBe(text);
  });

  it('is carried by a link, with the overlay toggles', () => {
    const p = project({ view: { overlays: { foldOver: true } }, views: VIEWS });
    const back = decodeProjectLink(encodeProjectLink(p));
    expect(back.views).toEqual(VIEWS);
    expect(back.view?.overlays).toEqual({ foldOver: true });
  });

  it('refuses what is not a view, in the user\'s words', () => {
    const base = JSON.parse(serializeProject(project({ views: VIEWS })));
    const withViews = (views: unknown) => ({ ...base, views });
    expect(refusal(withViews([{ ...VIEWS[0], fov: 200 }]))).toBe('p.json: views[0].fov: must be an angle in degrees from 5 to 120');
    expect(refusal(withViews([{ ...VIEWS[0], fov: 2 }]))).toContain('views[0].fov');
    expect(refusal(withViews([{ ...VIEWS[0], position: [0, 0, 1e12] }]))).toContain('views[0].position[2]: must be a model-space coordinate in metres');
    expect(refusal(withViews([{ ...VIEWS[0], name: '' }]))).toContain('views[0].name');
    expect(refusal(withViews([{ ...VIEWS[0], name: 'a\u001b[2Jb' }]))).toContain('views[0].name: must not contain control characters');
    expect(refusal(withViews([VIEWS[0], { ...VIEWS[1], name: VIEWS[0].name }]))).toBe(`p.json: views[1].name: duplicate view name "${VIEWS[0].name}" (also used by views[0])`);
    expect(refusal(withViews([{ ...VIEWS[0], zoom: 2 }]))).toContain('views[0]: unknown field "zoom"');
    expect(refusal(withViews({ a: VIEWS[0] }))).toContain('views');
    const many = Array.from({ length: MAX_VIEWS + 1 }, (_, i) => ({ ...VIEWS[0], name: `v${i}` }));
    expect(refusal(withViews(many))).toContain('views');
    expect(() => parseProject(withViews(many.slice(0, MAX_VIEWS)))).not.toThrow();
  });

  it('refuses overlay toggles that are not true or false, and unknown overlays', () => {
    const base = JSON.parse(serializeProject(project()));
    expect(refusal({ ...base, view: { overlays: { vectors: 'yes' } } })).toContain('view.overlays.vectors');
    expect(refusal({ ...base, view: { overlays: { hillshade: true } } })).toContain('view.overlays: unknown field "hillshade"');
  });

  it('is in the committed JSON Schema, which refuses the same structural mistakes', () => {
    const path = fileURLToPath(new URL('../../schema/project.schema.json', import.meta.url));
    const fromJson = z.fromJSONSchema(JSON.parse(readFileSync(path, 'utf8')));
    const base = JSON.parse(serializeProject(project({ view: { overlays: { vectors: true } }, views: VIEWS })));
    expect(fromJson.safeParse(base).success).toBe(true);
    expect(fromJson.safeParse({ ...base, views: [{ ...VIEWS[0], fov: 0 }] }).success).toBe(false);
    expect(fromJson.safeParse({ ...base, views: [{ name: 'x', position: [0, 0, 0], target: [0, 0, 0] }] }).success).toBe(false);
    expect(fromJson.safeParse({ ...base, view: { overlays: { vectors: 1 } } }).success).toBe(false);
  });
});

describe('saved views in the undo history', () => {
  const state = { handles: [], params: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }, bending: undefined };

  it('are part of each saved state, and a history saved before them reads as none', async () => {
    const { parseEditState } = await import('../../src/ui/projects/edit-history');
    expect(parseEditState({ ...state, views: VIEWS }).views).toEqual(VIEWS);
    expect(parseEditState(state).views).toEqual([]);
  });

  it('refuses a saved state whose views the project format would refuse', async () => {
    const { parseEditState } = await import('../../src/ui/projects/edit-history');
    expect(() => parseEditState({ ...state, views: [VIEWS[0], { ...VIEWS[1], name: VIEWS[0].name }] })).toThrow(/duplicate view name/);
    expect(() => parseEditState({ ...state, views: [{ ...VIEWS[0], fov: 0 }] })).toThrow();
  });
});
