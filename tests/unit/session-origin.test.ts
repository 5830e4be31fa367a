// ProjectSession learns what happened from events that carry their cause (issue #12): the DEM's origin from the
// store's demLoaded action (no wrapped loadDemBytes, no DOM listeners, no second fetch to hash the sample), the camera
// from the view's camerachange (no poll).
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { Dem, Georef } from '../../src/core/dem';
import type { Project } from '../../src/core/project';
import { sha256Hex } from '../../src/core/sha256';
import type { CameraState, TerrainView, TerrainViewEvents } from '../../src/render/contract';
import { Evented } from '../../src/render/evented';
import type { BerannApi } from '../../src/ui/app';
import { connectEditHistory } from '../../src/ui/projects/edit-history';
import { ProjectSession } from '../../src/ui/projects/session';
import type { ProjectStorage } from '../../src/ui/persistence/storage';
import { createStore } from '../../src/ui/store';

const utm: Georef = { transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };
const demNamed = (name: string): Dem => ({ name, width: 4, height: 4, elevations: new Float32Array(16).fill(1000), georef: utm, nodata: null, dtype: 'float32', notices: [] });

function fakeView() {
  const events = new Evented<TerrainViewEvents>();
  let camera: CameraState = { position: [0, -1000, 500], target: [0, 0, 0], fov: 40, mapCentre: [0, 0], mapHeight: 1000 };
  const getCamera = vi.fn(() => JSON.parse(JSON.stringify(camera)) as CameraState);
  const view = {
    on: events.on.bind(events), off: events.off.bind(events), getCamera,
    renderNow: async () => {},
  } as unknown as TerrainView;
  return { view, events, getCamera, move(c: Partial<CameraState>) { camera = { ...camera, ...c }; } };
}

function fakeStorage() {
  const dems = new Map<string, { name: string; bytes: ArrayBuffer }>();
  const saved: Project[] = [];
  const storage = {
    async putDem(name: string, bytes: ArrayBuffer) { const sha = await sha256Hex(bytes); dems.set(sha, { name, bytes }); return sha; },
    async getDem(sha: string) { return dems.get(sha) ?? null; },
    async saveProject(r: { id?: string; project: Project }) { saved.push(JSON.parse(JSON.stringify(r.project)) as Project); return { id: r.id ?? 'p1' }; },
    async setLastProjectId() {},
    warn() {},
  } as unknown as ProjectStorage;
  return { storage, dems, saved };
}

let fetches: string[] = [];
beforeEach(() => {
  fetches = [];
  vi.stubGlobal('addEventListener', () => {});
  vi.stubGlobal('document', { addEventListener() {}, querySelector: () => null });
  vi.stubGlobal('fetch', async (url: string) => { fetches.push(String(url)); throw new Error('no network in this test'); });
});
afterEach(() => { vi.unstubAllGlobals(); vi.restoreAllMocks(); vi.useRealTimers(); });

function start() {
  const store = createStore();
  const v = fakeView();
  const { storage, dems, saved } = fakeStorage();
  const edits = connectEditHistory(store, v.view);
  const api = { store, view: v.view } as unknown as BerannApi;
  const session = new ProjectSession(api, storage, edits);
  return { store, v, session, dems, saved };
}

describe('ProjectSession and the origin of a DEM', () => {
  it('makes a project on a local file from the demLoaded action: the bytes and .prj it carries are stored and hashed', async () => {
    const { store, session, dems, saved } = start();
    const bytes = new Uint8Array([1, 2, 3, 4, 5]).buffer;
    const dem = demNamed('grid.asc');
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1, origin: { source: 'file', bytes, prj: 'PROJCS["x"]' } });
    await session.flush();
    const sha = await sha256Hex(bytes);
    expect(session.meta?.dem).toEqual({ name: 'grid.asc', sha256: sha, source: 'file' });
    expect(dems.get(sha)?.name).toBe('grid.asc');
    expect(dems.get(session.meta!.prjSha256!)?.name).toBe('grid.asc.prj');
    expect(saved.at(-1)?.dem).toEqual({ name: 'grid.asc', sha256: sha, source: 'file' });
    expect(fetches).toEqual([]);
  });

  it('hashes the sample from the bytes its read carried, without fetching it again', async () => {
    const { store, session, dems } = start();
    const bytes = new Uint8Array([9, 8, 7]).buffer;
    const dem = demNamed('fuji.tif');
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1, origin: { source: 'sample:fuji', bytes } });
    await session.flush();
    expect(session.meta?.dem).toEqual({ name: 'fuji.tif', sha256: await sha256Hex(bytes), source: 'sample:fuji' });
    expect(fetches).toEqual([]);
    expect(dems.size).toBe(0); // the sample is not stored: it ships with the app
  });

  it('leaves a DEM of unknown origin unsaved', async () => {
    const { store, session, saved } = start();
    const dem = demNamed('fuji.tif');
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1 });
    await session.flush();
    expect(session.meta).toBeNull();
    expect(saved).toEqual([]);
    expect(fetches).toEqual([]);
  });

  it('saves the camera when the view says it moved, and never polls it', async () => {
    const interval = vi.spyOn(globalThis, 'setInterval');
    const { store, v, session, saved } = start();
    const dem = demNamed('a.tif');
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1, origin: { source: 'file', bytes: new Uint8Array([1]).buffer } });
    await session.flush();
    const writes = saved.length;
    v.getCamera.mockClear();
    // An orbit: many changes, then the end of the gesture.
    v.events.emit('gesturestart', { viewport: 'perspective' });
    for (let i = 1; i <= 20; i++) { v.move({ position: [i, -1000, 500] }); v.events.emit('camerachange', { cause: 'gesture' }); }
    v.events.emit('gestureend', { viewport: 'perspective' });
    await session.flush();
    expect(saved.length).toBe(writes + 1);
    expect(saved.at(-1)?.view?.camera).toMatchObject({ position: [20, -1000, 500] });
    // Each camerachange is not a snapshot: the orbit was read once, when it was saved.
    expect(v.getCamera.mock.calls.length).toBe(1);
    // Quiet: nothing reads the camera while it does not move.
    v.getCamera.mockClear();
    await new Promise((r) => setTimeout(r, 700));
    expect(v.getCamera).not.toHaveBeenCalled();
    expect(interval).not.toHaveBeenCalled();
  });

  it('saves a camera set by the page (a saved view, Go to fold) after a short wait, with no gesture', async () => {
    const { store, v, session, saved } = start();
    const dem = demNamed('a.tif');
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1, origin: { source: 'file', bytes: new Uint8Array([2]).buffer } });
    await session.flush();
    const writes = saved.length;
    v.move({ target: [5, 6, 7] });
    v.events.emit('camerachange', { cause: 'api' });
    await new Promise((r) => setTimeout(r, 700)); // the throttle, then the autosaver's debounce
    await session.saver.flush();
    expect(saved.length).toBe(writes + 1);
    expect(saved.at(-1)?.view?.camera).toMatchObject({ target: [5, 6, 7] });
  });
});
