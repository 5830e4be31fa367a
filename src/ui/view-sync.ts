/**
 * Keeps the TerrainView in step with the store: the view is only ever told what the state says. Deformation updates
 * are coalesced to one per animation frame (a drag dispatches many moves) and counted as pending work; so are the
 * glyphs, whose positions (p + d(p) of every handle) are recomputed at most once per frame, not per store change.
 */
import type { HandleGlyph, TerrainView } from '../render/contract';
import { toControlPoint, type Vec3 } from '../core/handle';
import { deformedControlPoints } from '../core/handle-placement';
import { modelSpaceFor } from '../core/model-space';
import type { AppState, Store } from './store';
import type { Dem } from '../core/dem';
import { filledLevel } from '../core/voids';
import { DragDetail, levelVertices } from './drag-detail';
import { hoveredHandle, onHoveredHandle } from './hover';

let positionsMemo: { handles: AppState['handles']; params: AppState['params']; dem: AppState['dem']; steps: number | undefined; at: Map<string, Vec3> } | null = null;

/** With Prevent folds, the step count of the deformation on screen (the GPU may have doubled the estimate). */
const shownSteps = (s: AppState) => (s.params.preventFolds ? s.foldOver?.steps ?? undefined : undefined);

/**
 * Where each handle is on the deformed terrain (model space, flat frame): the deformed position p + d(p) of its
 * origin, with every handle and the state's parameters, by the core's displacementAt (the deformation the GPU
 * draws; the fold-free plan is built once for all of them: deformedControlPoints). Glyphs are drawn, picked,
 * box-selected and dragged there. Cached for the last handles/params/DEM.
 */
export function handlePositions(s: AppState): Map<string, Vec3> {
  if (!s.dem) return new Map();
  const m = positionsMemo, steps = shownSteps(s);
  if (m && m.handles === s.handles && m.params === s.params && m.dem === s.dem && m.steps === steps) return m.at;
  const ms = modelSpaceFor(s.dem);
  const cps = s.handles.map((h) => toControlPoint(h, ms));
  const at = deformedControlPoints(cps, s.params, steps);
  positionsMemo = { handles: s.handles, params: s.params, dem: s.dem, steps, at: new Map(s.handles.map((h, i) => [h.id, at[i]])) };
  return positionsMemo.at;
}

export function handleGlyphs(s: AppState): HandleGlyph[] {
  if (!s.dem) return [];
  const ms = modelSpaceFor(s.dem);
  const selected = new Set(s.selection);
  const hover = hoveredHandle();
  const at = handlePositions(s);
  return s.handles.map((h) => {
    const cp = toControlPoint(h, ms);
    return { id: h.id, kind: h.kind, p: cp.p, q: cp.q, at: at.get(h.id)!, radius: cp.radius, strength: cp.strength, selected: selected.has(h.id), hovered: h.id === hover };
  });
}

export interface ViewSync {
  /** Resolves once the deformation shown matches the state. */
  settled(): Promise<void>;
}

export function connectView(store: Store, view: TerrainView): ViewSync {
  const drag = dragPreview(store, view, () => scheduleDeformation());
  let scheduled = false;
  let running = false;
  let dirty = false;
  let waiters: Array<() => void> = [];
  let glyphFrame = 0;
  let glyphWaiters: Array<() => void> = [];

  // Whether the deformation shown is a drag step's that still folds: Prevent folds left its repair to the release.
  let unrepaired = false;
  const applyDeformation = async () => {
    const s = store.getState();
    if (!s.dem) return;
    const ms = modelSpaceFor(s.dem);
    const cps = s.handles.map((h) => toControlPoint(h, ms));
    const t0 = performance.now();
    // The release repairs what the drag's steps left folded, which can hold this thread for a second or two: the
    // progress bar says so first (two frames, so that it is painted before the repair starts).
    const repairing = unrepaired && !s.dragging && s.params.preventFolds === true && s.progress === null;
    if (repairing) {
      store.dispatch({ type: 'progress', progress: { label: 'Untangling folded cells', fraction: null } });
      await new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => r())));
    }
    try {
      // A drag step leaves Prevent folds' fold repair to the release (setDeformation's `moving`).
      await view.setDeformation(cps, s.params, { moving: s.dragging });
    } finally {
      if (repairing) store.dispatch({ type: 'progress', progress: null });
    }
    if (s.dragging) drag.timeStep(t0);
    const f = view.foldOver();
    unrepaired = s.dragging && s.params.preventFolds === true && f.area > 0;
    store.dispatch({ type: 'foldOver', value: cps.length > 0 ? f : null });
  };

  const loop = async () => {
    running = true;
    try {
      do {
        dirty = false;
        await applyDeformation();
      } while (dirty);
    } catch (e) {
      store.dispatch({ type: 'error', message: `The deformation could not be shown: ${(e as Error).message}` });
    } finally {
      running = false;
      scheduled = false;
      store.dispatch({ type: 'workEnded' });
      const w = waiters; waiters = [];
      for (const f of w) f();
    }
  };

  const scheduleDeformation = () => {
    if (scheduled) { if (running) dirty = true; return; }
    scheduled = true;
    store.dispatch({ type: 'workStarted' });
    requestAnimationFrame(() => void loop());
  };

  // The glyphs follow the state once per animation frame, like the deformation (and the view's own redraws): a drag
  // or a slider dispatches many changes per frame, and each new set of positions costs a full evaluation.
  const scheduleGlyphs = () => {
    if (glyphFrame) return;
    glyphFrame = requestAnimationFrame(() => {
      glyphFrame = 0;
      try {
        view.setHandles(handleGlyphs(store.getState()));
      } finally {
        const w = glyphWaiters; glyphWaiters = [];
        for (const f of w) f();
      }
    });
  };

  onHoveredHandle(() => scheduleGlyphs());
  store.subscribe((s, prev) => {
    if (s.dem !== prev.dem && s.dem) {
      // Another level of the same DEM keeps the camera; a new DEM gets the view's default framing.
      const keep = s.fullDem === prev.fullDem ? view.getCamera() : null;
      view.setTerrain(s.dem);
      drag.reset();
      if (keep) view.setCamera(keep);
      scheduleDeformation();
    }
    if (s.dragging !== prev.dragging) drag.toggle(s.dragging);
    if (s.handles !== prev.handles || s.params !== prev.params) scheduleDeformation();
    // The glyphs sit on the deformed terrain, so they move with the parameters too.
    if (s.handles !== prev.handles || s.selection !== prev.selection || s.dem !== prev.dem || s.params !== prev.params
      || shownSteps(s) !== shownSteps(prev)) scheduleGlyphs();
    if (s.exaggeration !== prev.exaggeration) view.setExaggeration(s.exaggeration);
    if (s.fov !== prev.fov) view.setFov(s.fov);
    if (s.viewMode !== prev.viewMode) view.setViewMode(s.viewMode);
    if (s.showOriginal !== prev.showOriginal) view.setShowOriginal(s.showOriginal);
    if (s.secondPane !== prev.secondPane) view.setSecondPane(s.secondPane);
    if (s.overlays !== prev.overlays) view.setOverlays(s.overlays);
    if (s.drape !== prev.drape) view.setTexture(s.drape ? s.drape.image : null);
  });

  const s0 = store.getState();
  view.setExaggeration(s0.exaggeration);
  view.setFov(s0.fov);
  view.setViewMode(s0.viewMode);
  view.setOverlays(s0.overlays);

  return {
    settled: async () => {
      // The deformation first: its step count can move the glyphs again.
      if (scheduled) await new Promise<void>((r) => waiters.push(r));
      if (glyphFrame) await new Promise<void>((r) => glyphWaiters.push(r));
    },
  };
}

/**
 * While a handle is dragged, the view draws a coarser pyramid level of the DEM (drag-detail.ts chooses which, from
 * the vertex budget and the steps' measured times); on release it goes back to the level shown, deformed with the
 * handles where the drag left them. Each drag step is timed from the start of its deformation update to the second
 * animation frame after it, by when the frame with the update has been drawn (a software renderer delays the frame
 * after a costly one).
 */
function dragPreview(store: Store, view: TerrainView, redeform: () => void) {
  const detail = new DragDetail(view.softwareRendering === true);
  let level: number | null = null; // the level the drag is drawn on; null: no drag
  let cache: { full: Dem; fill: boolean; level: number; dem: Dem } | null = null;
  const levelDem = (s: AppState, l: number): Dem => {
    if (l === s.level) return s.dem!;
    if (!cache || cache.full !== s.fullDem || cache.fill !== s.fillVoids || cache.level !== l) {
      cache = { full: s.fullDem!, fill: s.fillVoids, level: l, dem: filledLevel(s.fullDem!, l, s.fillVoids ? 'all' : 'interior').dem };
    }
    return cache.dem;
  };
  const vertices = (s: AppState, l: number) => levelVertices(s.fullDem!.width, s.fullDem!.height, l);
  const choose = () => {
    const s = store.getState();
    if (!s.fullDem || !s.dem) return;
    const l = detail.level(s.fullDem.width, s.fullDem.height, s.level, s.levelCount);
    if (l === level) return;
    level = l;
    view.setDragPreview(l === s.level ? null : levelDem(s, l));
    redeform();
  };
  return {
    toggle(on: boolean) {
      const s = store.getState();
      if (on) { level = s.level; choose(); return; }
      if (level === null) return;
      if (s.fullDem) detail.end(vertices(s, level));
      level = null;
      view.setDragPreview(null);
      redeform(); // the detail is deformed with the handles where the drag left them, then shown
    },
    timeStep(t0: number) {
      const l = level;
      requestAnimationFrame(() => requestAnimationFrame(() => {
        const s = store.getState();
        if (l === null || l !== level || !s.dragging || !s.fullDem) return;
        if (detail.record(performance.now() - t0, vertices(s, l))) choose();
      }));
    },
    reset() { level = null; cache = null; },
  };
}
