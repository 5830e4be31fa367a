/**
 * Undo/redo for the cartographer's edits (handles and deformation parameters), on top of core's History. The store
 * stays the one source of truth: this module watches its actions, records a snapshot after each edit, and on undo
 * dispatches the snapshot back. A gesture is one step: a handle drag from the store's `dragging: true` to its
 * `dragging: false` (dispatched after the drag's last move), and whatever a camera gesture does (a click that adds a
 * handle) from the view's gesturestart to its gestureend. A burst of parameter changes (a slider) is one step too.
 */
import { History, HistoryError, type HistoryJSON } from '../../core/history';
import { handleSchema, viewsSchema, type SavedView } from '../../core/project';
import type { Handle } from '../../core/handle';
import type { DeformationParams } from '../../core/deformation/params';
import type { Action, AppState, Store } from '../store';
import type { TerrainView } from '../../render/contract';
import { bendingSchema, DEFAULT_BENDING, type Bending } from '../../core/bending';

export interface EditState {
  handles: Handle[];
  params: DeformationParams;
  /** The bending (src/ui/bending); histories saved before it existed read as unbent. */
  bending: Bending;
  /** The saved views (the Views panel); histories saved before they existed read as none. */
  views: SavedView[];
}

/** Quiet time after which a burst of parameter changes becomes one step. */
const PARAM_BURST_MS = 600;

const LABELS: Partial<Record<Action['type'], string>> = {
  addHandle: 'Add handle',
  moveHandles: 'Move handles',
  editHandle: 'Edit handle',
  deleteHandles: 'Delete handles',
  resetHandles: 'Reset handles',
  setHandles: 'Replace handles',
  setParams: 'Change parameters',
  setBending: 'Change bending',
  setViews: 'Change saved views',
};

export function editStateOf(s: AppState): EditState {
  return { handles: s.handles.map((h) => ({ ...h, from: [...h.from], to: [...h.to] })), params: { ...s.params }, bending: s.bending, views: s.views.map(copyView) };
}

const copyView = (v: SavedView): SavedView => ({ name: v.name, position: [...v.position], target: [...v.target], fov: v.fov });

/** Validates one saved state (untrusted: it comes from storage or a project file). */
export function parseEditState(v: unknown): EditState {
  if (typeof v !== 'object' || v === null) throw new Error('expected an object');
  const o = v as Record<string, unknown>;
  if (!Array.isArray(o.handles)) throw new Error('"handles" must be an array');
  const handles = o.handles.map((h) => handleSchema.parse(h) as Handle);
  const p = o.params as Record<string, unknown> | undefined;
  if (!p || (p.method !== 'idw' && p.method !== 'mls') || typeof p.exponent !== 'number' || typeof p.alpha !== 'number'
    || !(p.influenceRadius === null || typeof p.influenceRadius === 'number')) throw new Error('"params" is not a set of deformation parameters');
  const bending = o.bending === undefined ? DEFAULT_BENDING : bendingSchema.parse(o.bending) as Bending;
  if (p.preventFolds !== undefined && typeof p.preventFolds !== 'boolean') throw new Error('"params.preventFolds" must be true or false');
  // Histories saved before "Prevent folds" existed have no preventFolds: they read as off.
  const params: DeformationParams = { method: p.method, exponent: p.exponent, alpha: p.alpha, influenceRadius: p.influenceRadius as number | null, preventFolds: p.preventFolds === true };
  const views = o.views === undefined ? [] : viewsSchema.parse(o.views) as SavedView[];
  return { handles, params, bending, views };
}

export interface EditHistory {
  readonly history: History<EditState>;
  undo(): void;
  redo(): void;
  /** Starts over from the store's present state (another project or DEM was opened). */
  reset(): void;
  /** Restores a saved history; falls back to a fresh one (and returns the reason) when it is unusable or does not
   *  end at the store's present state. */
  restore(json: unknown): string | null;
  toJSON(): HistoryJSON<EditState>;
  /** Runs `f` without recording what it dispatches (restoring a project). */
  quietly<T>(f: () => T): T;
  /** Called after every change of the undo/redo availability. */
  onChange(listener: () => void): void;
}

export function connectEditHistory(store: Store, view: Pick<TerrainView, 'on'>): EditHistory {
  let history = new History<EditState>(editStateOf(store.getState()));
  let quiet = 0;
  /** A handle drag or a camera gesture is under way: its edits become one step, committed when it ends. */
  let pointerGesture = false;
  let paramTimer: ReturnType<typeof setTimeout> | null = null;
  const listeners: Array<() => void> = [];
  const changed = () => { for (const l of listeners) l(); };

  const apply = (s: EditState | null) => {
    if (!s) return;
    quiet++;
    try {
      // preventFolds is spelt out: a snapshot taken before it was ever set has no such key, and merging it would
      // keep the present setting instead of restoring "off".
      store.dispatch({ type: 'setParams', params: { ...s.params, preventFolds: s.params.preventFolds === true } });
      store.dispatch({ type: 'setHandles', handles: s.handles.map((h) => ({ ...h, from: [...h.from], to: [...h.to] })) });
      if (s.bending !== store.getState().bending) store.dispatch({ type: 'setBending', bending: s.bending });
      if (JSON.stringify(s.views) !== JSON.stringify(store.getState().views)) store.dispatch({ type: 'setViews', views: s.views.map(copyView) });
    } finally {
      quiet--;
    }
    changed();
  };
  const endParamBurst = () => {
    if (paramTimer === null) return;
    clearTimeout(paramTimer);
    paramTimer = null;
    history.commit();
  };

  const startGesture = () => { endParamBurst(); pointerGesture = true; };
  const endGesture = () => {
    if (!pointerGesture) return;
    pointerGesture = false;
    // An orbit that edited nothing has no step open: nothing to report (or save).
    const open = history.inGesture;
    history.commit();
    if (open) changed();
  };

  store.subscribe((s, prev, a) => {
    if (a.type === 'demLoaded') { endParamBurst(); pointerGesture = false; history.reset(editStateOf(s)); changed(); return; }
    // The interaction dispatches dragging: false after the drag's last move (or Esc's move back), so the step is
    // complete when it is committed here.
    if (a.type === 'dragging') { if (a.value) startGesture(); else endGesture(); return; }
    if (quiet > 0 || (s.handles === prev.handles && s.params === prev.params && s.bending === prev.bending && s.views === prev.views)) return;
    const label = LABELS[a.type] ?? 'Edit';
    if (pointerGesture) {
      if (!history.inGesture) history.begin(label);
      history.update(editStateOf(s));
    } else if (a.type === 'setParams' || a.type === 'setBending') { // a slider, the curve graph, the axis arrow
      if (paramTimer === null) history.begin(label);
      else clearTimeout(paramTimer);
      history.update(editStateOf(s));
      paramTimer = setTimeout(() => { paramTimer = null; history.commit(); changed(); }, PARAM_BURST_MS);
    } else {
      endParamBurst();
      history.push(editStateOf(s), label);
    }
    changed();
  });

  // The view's controls end their gesture after the interaction has handled the same pointerup (a click that adds a
  // handle), so the step holds it.
  view.on('gesturestart', startGesture);
  view.on('gestureend', endGesture);

  return {
    get history() { return history; },
    undo: () => { endParamBurst(); apply(history.undo()); },
    redo: () => { endParamBurst(); apply(history.redo()); },
    reset: () => { endParamBurst(); history.reset(editStateOf(store.getState())); changed(); },
    restore(json) {
      endParamBurst();
      const present = editStateOf(store.getState());
      let reason: string | null = null;
      try {
        const h = History.fromJSON(json, parseEditState);
        if (!sameState(h.present, present)) throw new HistoryError('The saved undo history does not end at the saved project; it is not restored.');
        history = h;
      } catch (e) {
        reason = e instanceof Error ? e.message : String(e);
        history = new History<EditState>(present);
      }
      changed();
      return reason;
    },
    toJSON: () => history.toJSON(),
    quietly(f) {
      quiet++;
      try { return f(); } finally { quiet--; }
    },
    onChange: (l) => { listeners.push(l); },
  };
}

function sameState(a: EditState, b: EditState): boolean {
  return JSON.stringify(normal(a)) === JSON.stringify(normal(b));
}

function normal(s: EditState): unknown {
  return {
    params: [s.params.method, s.params.exponent, s.params.alpha, s.params.influenceRadius, s.params.preventFolds === true],
    handles: s.handles.map((h) => [h.id, h.kind, h.from, h.to, h.radius ?? null, h.strength ?? null]),
    bending: [s.bending.axis.direction, s.bending.curve.map((p) => [p.distance, p.angle]), s.bending.exaggeration.foreground,
      s.bending.exaggeration.background, s.bending.horizon.radius],
    views: s.views.map((v) => [v.name, v.position, v.target, v.fov]),
  };
}
