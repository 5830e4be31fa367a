/**
 * The app's state, kept apart from rendering (as MapLibre keeps its style apart from its painter). Everything the
 * cartographer edits is changed through discrete actions, so that undo/redo can later be a stack of them; transient
 * things (pending work, progress, status) live here too so the page can show them, but are not edits.
 */
import type { Dem } from '../core/dem';
import type { Handle, HandleKind, Vec3 } from '../core/handle';
import { DEFAULT_PARAMS, type DeformationParams } from '../core/deformation/params';
import type { Overlays, SecondPane, ViewMode } from '../render/contract';
import { DEFAULT_BENDING, type Bending } from '../core/bending';
import type { SavedView } from '../core/project';
import type { DemOrigin } from './workers/protocol';

export type Tool = 'navigate' | 'select' | HandleKind;

export type { Overlays } from '../render/contract';

export interface Drape {
  name: string;
  image: ImageBitmap | HTMLCanvasElement;
  /** The file's own bytes when it is a PNG or JPEG, so the export embeds it unchanged. */
  encoded?: EncodedImage;
}

export interface EncodedImage {
  bytes: Uint8Array;
  mimeType: 'image/png' | 'image/jpeg';
}

export interface Progress {
  label: string;
  /** 0…1, or null when the amount of work is unknown. */
  fraction: number | null;
}

export interface AppState {
  /** The DEM as read (finest level), voids unfilled. */
  fullDem: Dem | null;
  /** The pyramid level shown and deformed interactively, voids filled as `fillVoids` says (src/ui/loading.ts). */
  dem: Dem | null;
  /** "Fill voids at the edges too": false fills only the voids enclosed by data (the default), true every one.
   *  Part of the project (dem.fillVoids); the exports fill as it says. */
  fillVoids: boolean;
  level: number;
  levelCount: number;
  handles: readonly Handle[];
  selection: readonly string[];
  params: DeformationParams;
  exaggeration: number;
  fov: number;
  viewMode: ViewMode;
  overlays: Overlays;
  drape: Drape | null;
  tool: Tool;
  /** The shown deformation's folds (m², fraction of the DEM; view.foldOver()); with Prevent folds, the number of steps
   *  it took and whether the fold repair untangled cells. */
  foldOver: { area: number; fraction: number; steps?: number | null; repaired?: boolean } | null;
  /** Pieces of work in flight (loading, deformation updates, exports): the page is "busy" while this is > 0. */
  pending: number;
  progress: Progress | null;
  status: string;
  error: string | null;
  helpOpen: boolean;
  exportResolution: 'level' | 'full';
  /** Progressive bending, fg/bg exaggeration and horizon curvature (src/ui/bending/); DEFAULT_BENDING: unbent. */
  bending: Bending;
  /** A handle is being dragged (it has moved since the pointer went down): the view may show a coarser level. */
  dragging: boolean;
  /** "Show original": the view shows the terrain as it was before the deformation (for comparing; not an edit). */
  showOriginal: boolean;
  /** The right half of Side by side: the map view, or the original terrain from the same camera. */
  secondPane: SecondPane;
  /** Saved views (the Views panel, the project's `views` section): an edit, undone like the handles. */
  views: readonly SavedView[];
}

export type Action =
  /** `origin`: where the DEM came from, as the read was asked for (loading.ts); the project session records it.
   *  Absent for a DEM of unknown origin, which cannot be reopened and is not saved. Not kept in the state. */
  | { type: 'demLoaded'; fullDem: Dem; dem: Dem; level: number; levelCount: number; origin?: DemOrigin }
  | { type: 'levelChanged'; dem: Dem; level: number }
  | { type: 'setFillVoids'; value: boolean; dem: Dem }
  | { type: 'addHandle'; handle: Handle }
  | { type: 'moveHandles'; moves: ReadonlyArray<{ id: string; to: Vec3 }> }
  | { type: 'editHandle'; id: string; patch: Partial<Omit<Handle, 'id' | 'kind'>> }
  | { type: 'deleteHandles'; ids: readonly string[] }
  | { type: 'resetHandles'; ids: readonly string[] }
  | { type: 'setHandles'; handles: readonly Handle[] }
  | { type: 'select'; ids: readonly string[] }
  | { type: 'dragging'; value: boolean }
  | { type: 'setShowOriginal'; value: boolean }
  | { type: 'setSecondPane'; pane: SecondPane }
  | { type: 'setParams'; params: Partial<DeformationParams> }
  | { type: 'setExaggeration'; value: number }
  | { type: 'setFov'; value: number }
  | { type: 'setViewMode'; mode: ViewMode }
  | { type: 'setOverlays'; overlays: Partial<Overlays> }
  | { type: 'setDrape'; drape: Drape | null }
  | { type: 'setTool'; tool: Tool }
  | { type: 'foldOver'; value: { area: number; fraction: number; steps?: number | null; repaired?: boolean } | null }
  | { type: 'workStarted' }
  | { type: 'workEnded' }
  | { type: 'progress'; progress: Progress | null }
  | { type: 'status'; text: string }
  | { type: 'error'; message: string | null }
  | { type: 'help'; open: boolean }
  | { type: 'setExportResolution'; value: 'level' | 'full' }
  | { type: 'setBending'; bending: Bending }
  | { type: 'setViews'; views: readonly SavedView[] };

export const INITIAL_STATE: AppState = {
  fullDem: null,
  dem: null,
  fillVoids: false,
  level: 0,
  levelCount: 1,
  handles: [],
  selection: [],
  params: { ...DEFAULT_PARAMS },
  exaggeration: 1.5,
  fov: 40,
  viewMode: 'perspective',
  overlays: { vectors: false, foldOver: false, originalContours: false },
  drape: null,
  tool: 'navigate',
  foldOver: null,
  pending: 0,
  progress: null,
  status: '',
  error: null,
  helpOpen: false,
  exportResolution: 'level',
  bending: DEFAULT_BENDING,
  dragging: false,
  showOriginal: false,
  secondPane: 'map',
  views: [],
};

/** The next free handle id, "h1", "h2", …; ids are never reused while the handle list is in memory. */
export function nextHandleId(handles: readonly Handle[]): string {
  let max = 0;
  for (const h of handles) {
    const m = /^h(\d+)$/.exec(h.id);
    if (m) max = Math.max(max, Number(m[1]));
  }
  return `h${max + 1}`;
}

export function reduce(s: AppState, a: Action): AppState {
  switch (a.type) {
    case 'demLoaded':
      // A new terrain starts a new piece of work: the old handles meant places on the old terrain, and the old
      // bending's distances were measured along the old terrain's extent. It is shown with the default void filling
      // (interior voids only), which loadDem prepared it with.
      return { ...s, fullDem: a.fullDem, dem: a.dem, level: a.level, levelCount: a.levelCount, handles: [], selection: [], drape: null, foldOver: null, error: null, bending: DEFAULT_BENDING, fillVoids: false, views: [] };
    case 'levelChanged':
      return { ...s, dem: a.dem, level: a.level };
    case 'setFillVoids':
      return { ...s, fillVoids: a.value, dem: a.dem };
    case 'addHandle':
      return { ...s, handles: [...s.handles, a.handle], selection: [a.handle.id] };
    case 'moveHandles': {
      const to = new Map(a.moves.map((m) => [m.id, m.to]));
      return { ...s, handles: s.handles.map((h) => (to.has(h.id) ? { ...h, to: to.get(h.id)! } : h)) };
    }
    case 'editHandle':
      return { ...s, handles: s.handles.map((h) => (h.id === a.id ? { ...h, ...a.patch } : h)) };
    case 'deleteHandles': {
      const gone = new Set(a.ids);
      return { ...s, handles: s.handles.filter((h) => !gone.has(h.id)), selection: s.selection.filter((id) => !gone.has(id)) };
    }
    case 'resetHandles': {
      const ids = new Set(a.ids);
      return { ...s, handles: s.handles.map((h) => (ids.has(h.id) ? { ...h, to: [...h.from] as Vec3 } : h)) };
    }
    case 'setHandles': {
      const ids = new Set(a.handles.map((h) => h.id));
      return { ...s, handles: [...a.handles], selection: s.selection.filter((id) => ids.has(id)) };
    }
    case 'select':
      return { ...s, selection: [...new Set(a.ids)] };
    case 'setSecondPane':
      return a.pane === s.secondPane ? s : { ...s, secondPane: a.pane };
    case 'setShowOriginal':
      return a.value === s.showOriginal ? s : { ...s, showOriginal: a.value };
    case 'dragging':
      return a.value === s.dragging ? s : { ...s, dragging: a.value };
    case 'setParams':
      return { ...s, params: { ...s.params, ...a.params } };
    case 'setExaggeration':
      return { ...s, exaggeration: a.value };
    case 'setFov':
      return { ...s, fov: a.value };
    case 'setViewMode':
      return { ...s, viewMode: a.mode };
    case 'setOverlays':
      return { ...s, overlays: { ...s.overlays, ...a.overlays } };
    case 'setDrape':
      return { ...s, drape: a.drape };
    case 'setTool':
      return { ...s, tool: a.tool };
    case 'foldOver':
      return { ...s, foldOver: a.value };
    case 'workStarted':
      return { ...s, pending: s.pending + 1 };
    case 'workEnded':
      return { ...s, pending: Math.max(0, s.pending - 1) };
    case 'progress':
      return { ...s, progress: a.progress };
    case 'status':
      return { ...s, status: a.text };
    case 'error':
      return { ...s, error: a.message };
    case 'help':
      return { ...s, helpOpen: a.open };
    case 'setExportResolution':
      return { ...s, exportResolution: a.value };
    case 'setBending':
      return { ...s, bending: a.bending };
    case 'setViews':
      return { ...s, views: a.views };
  }
}

export type Listener = (state: AppState, prev: AppState, action: Action) => void;

export interface Store {
  getState(): AppState;
  dispatch(action: Action): void;
  /** Calls the listener after every action; returns the unsubscribe function. */
  subscribe(listener: Listener): () => void;
}

export function createStore(initial: AppState = INITIAL_STATE): Store {
  let state = initial;
  const listeners = new Set<Listener>();
  return {
    getState: () => state,
    dispatch(action) {
      const prev = state;
      state = reduce(state, action);
      if (state === prev) return;
      for (const l of [...listeners]) l(state, prev, action);
    },
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
  };
}

/** Runs `work` counted as pending, so that the page reads "busy" until it settles. */
export async function track<T>(store: Store, work: () => Promise<T>): Promise<T> {
  store.dispatch({ type: 'workStarted' });
  try {
    return await work();
  } finally {
    store.dispatch({ type: 'workEnded' });
  }
}
