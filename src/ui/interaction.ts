/**
 * Pointer work on the terrain: placing handles with the add tools, selecting (click, Shift-click, box) and dragging
 * one handle or a group, horizontally in the plane through the grabbed handle, vertically with Shift (a vertical
 * handle always moves vertically), or, with Alt, turning the selection about its centre. While a handle or box is
 * dragged the view's navigation is off.
 *
 * What a gesture means is gesture.ts's (a pure reducer); this is the binder that feeds it the DOM's pointer events
 * and applies its effects with the view (picking, raycasting, projecting) and the store.
 */
import type { Handle, HandleKind, Vec3 } from '../core/handle';
import { toControlPoint, toControlPoints, modelToHandleCoords } from '../core/handle';
import { placeControlPoint } from '../core/handle-placement';
import { dragReadout, pivotPoint, rotateTargets } from '../core/handle-transform';
import { modelExtent } from '../core/extent';
import { gridToModelTransform, modelSpaceFor, type ModelSpace } from '../core/model-space';
import type { TerrainView, ViewportId } from '../render/contract';
import type { Store } from './store';
import { nextHandleId } from './store';
import { handlePositions } from './view-sync';
import { setHoveredHandle } from './hover';
import { idsInBox, isAddTool, reduceGesture, type BoxGesture, type DragMode, type Gesture, type GestureContext, type GestureEffect, type GestureEvent } from './gesture';
import { createReadout, readoutText } from './gesture-readout';
import { turnDegrees } from './gesture-rotate';

/** A radial handle starts with a tenth of the DEM's extent as its radius and a gentle push. */
export const RADIAL_DEFAULT_STRENGTH = 0.3;

export function demExtentMetres(store: Store): number {
  const dem = store.getState().dem;
  return dem ? modelExtent(dem).longer : 0;
}

/**
 * A new handle at a picked point of the deformed surface (model space), so that adding it leaves the terrain at
 * that point where it is: from = the point's pre-image under the current deformation (solved with the core, starting
 * from the pick's pre-image on the mesh), to = the target that brings the pre-image back to the point once the new
 * handle takes part (placeControlPoint). That target is the point itself, except inside a radial handle's disc, where
 * the radial push is added on top of the handle's own displacement (to = point − push). The terrain around the new
 * handle can still change: it takes part in the weighting (docs/app.md).
 *
 * Where the solver does not get there (folded terrain) or its pre-image is more than a cell from the mesh's, the
 * handle is the picked mesh point dragged to the clicked point (`fallback`). Null on nodata (no finite point).
 */
export function handleAtPick(store: Store, kind: HandleKind, preimage: Vec3, point: Vec3): { handle: Handle; fallback: boolean } | null {
  const s = store.getState();
  const ms = modelSpaceFor(s.dem!);
  const radius = kind === 'radial' ? Math.round(demExtentMetres(store) / 10) : undefined;
  const strength = kind === 'radial' ? RADIAL_DEFAULT_STRENGTH : undefined;
  // About a cell of the level shown: how far the true pre-image can be from the picked triangle's.
  const a = gridToModelTransform(s.dem!, ms);
  const cell = Math.max(Math.hypot(a[1], a[4]), Math.hypot(a[2], a[5]));
  const placed = placeControlPoint({ kind, radius, strength }, point, toControlPoints(s.handles, ms), s.params, preimage, 1.5 * cell);
  if (!placed) return null;
  const cp = placed.handle;
  const from = modelToHandleCoords(ms, cp.p);
  let to = modelToHandleCoords(ms, cp.q);
  if (kind === 'vertical') to = [from[0], from[1], to[2]];
  const h: Handle = { id: nextHandleId(s.handles), kind, from, to };
  if (kind === 'radial') { h.radius = radius; h.strength = strength; }
  return { handle: h, fallback: placed.fallback };
}


/** What the binder measured when a handle drag began, to follow the pointer from there. */
interface DragStart {
  ids: readonly string[];
  grabbed: string;
  mode: DragMode;
  startX: number;
  startY: number;
  lastX: number;
  lastY: number;
  /** The handles as they were at the press (what a turn turns from). */
  handles: readonly Handle[];
  /** Model-space q of every dragged handle at the start. */
  startQ: Map<string, Vec3>;
  /** The handles' stored targets at the start, to put them back exactly if the drag is cancelled. */
  startTo: Map<string, Vec3>;
  /** Height of the plane the pointer is followed in: the grabbed glyph's. */
  height: number;
  anchor: Vec3 | null;
  /** Screen direction of +z at the grabbed handle and metres per pixel along it (vertical drags). */
  upDir: [number, number];
  metresPerPx: number;
  /** What a turn turns about (model space, horizontal): the centre of the selection's targets. */
  pivot: [number, number] | null;
  /** The turn so far, followed frame by frame past ±180°. */
  degrees: number;
}

/** Wires the pointer on the terrain view `el` (and Escape) to handle placement, selection and dragging. */
export function connectInteraction(store: Store, view: TerrainView, el: HTMLElement, boxEl: HTMLElement): { dispose(): void } {
  let g: Gesture = null;
  let drag: DragStart | null = null;
  let frame = 0;
  const readout = createReadout(el);

  const modelSpace = (): ModelSpace | null => { const d = store.getState().dem; return d ? modelSpaceFor(d) : null; };
  const byId = (id: string) => store.getState().handles.find((h) => h.id === id);
  /** Where a handle's glyph is: the deformed terrain at the handle (view-sync's handlePositions). */
  const glyphAt = (id: string): Vec3 | undefined => handlePositions(store.getState()).get(id);
  const viewports = (): ViewportId[] => (store.getState().viewMode === 'split' ? ['perspective', 'map'] : store.getState().viewMode === 'map' ? ['map'] : ['perspective']);

  /** The viewport under the pointer is the one that projects the grabbed handle (its glyph at q) nearest to it. */
  const verticalScale = (q: Vec3, x: number, y: number): { dir: [number, number]; mpp: number } => {
    let best: { dir: [number, number]; mpp: number; d: number } | null = null;
    for (const vp of viewports()) {
      const a = view.project(q, vp);
      const b = view.project([q[0], q[1], q[2] + 100], vp);
      if (!a || !b) continue;
      const len = Math.hypot(b[0] - a[0], b[1] - a[1]);
      const d = Math.hypot(a[0] - x, a[1] - y);
      if (len < 2) continue; // looking straight down: no vertical direction on screen
      if (!best || d < best.d) best = { dir: [(b[0] - a[0]) / len, (b[1] - a[1]) / len], mpp: 100 / len, d };
    }
    if (best) return { dir: best.dir, mpp: best.mpp };
    // Map view: screen up means up, at the map's scale.
    return { dir: [0, -1], mpp: view.getCamera().mapHeight / Math.max(1, el.clientHeight) };
  };

  const measureDrag = (d: Extract<Gesture, { kind: 'handles' }>): DragStart | null => {
    const ms = modelSpace();
    const h = byId(d.grabbed);
    if (!ms || !h) return null;
    const handles = store.getState().handles;
    // Where the grabbed glyph is drawn: the drag moves q, and the glyph on the terrain moves with it.
    const q = glyphAt(d.grabbed) ?? toControlPoint(h, ms).q;
    const vs = verticalScale(q, d.startX, d.startY);
    return {
      ids: d.ids, grabbed: d.grabbed, mode: d.mode, startX: d.startX, startY: d.startY, lastX: d.startX, lastY: d.startY,
      handles,
      startQ: new Map(d.ids.map((i) => [i, toControlPoint(byId(i)!, ms).q])),
      startTo: new Map(d.ids.map((i) => [i, [...byId(i)!.to] as Vec3])),
      height: q[2], anchor: view.rayToHorizontalPlane(d.startX, d.startY, q[2]),
      upDir: vs.dir, metresPerPx: vs.mpp,
      pivot: d.mode === 'rotate' ? pivotPoint(handles, new Set(d.ids), { kind: 'centre' }, ms) : null,
      degrees: 0,
    };
  };

  /** Turns the selection by the pointer's angle about its centre; false where there is nothing to measure yet. */
  const applyTurn = (d: DragStart, ms: ModelSpace): boolean => {
    const hit = view.rayToHorizontalPlane(d.lastX, d.lastY, d.height);
    if (!hit || !d.anchor || !d.pivot) return false;
    const deg = turnDegrees(d.pivot, [d.anchor[0], d.anchor[1]], [hit[0], hit[1]], d.degrees);
    if (deg === null) return false;
    d.degrees = deg;
    const moves = rotateTargets(d.handles, new Set(d.ids), deg, { kind: 'centre' }, ms);
    if (moves.length) store.dispatch({ type: 'moveHandles', moves });
    return true;
  };

  const applyDrag = (d: DragStart) => {
    const ms = modelSpace();
    if (!ms) return;
    let dx = 0, dy = 0, dz = 0;
    if (d.mode === 'rotate') {
      if (!applyTurn(d, ms)) return;
    } else {
      if (d.mode === 'vertical') {
        dz = ((d.lastX - d.startX) * d.upDir[0] + (d.lastY - d.startY) * d.upDir[1]) * d.metresPerPx;
      } else {
        const hit = view.rayToHorizontalPlane(d.lastX, d.lastY, d.height);
        if (!hit || !d.anchor) return;
        dx = hit[0] - d.anchor[0];
        dy = hit[1] - d.anchor[1];
      }
      const moves: Array<{ id: string; to: Vec3 }> = [];
      for (const id of d.ids) {
        const h = byId(id);
        const q0 = d.startQ.get(id);
        if (!h || !q0) continue;
        const horizontal = h.kind !== 'vertical';
        const q: Vec3 = [q0[0] + (horizontal ? dx : 0), q0[1] + (horizontal ? dy : 0), q0[2] + dz];
        const to = modelToHandleCoords(ms, q);
        moves.push({ id, to: h.kind === 'vertical' ? [h.from[0], h.from[1], to[2]] : to });
      }
      if (moves.length) store.dispatch({ type: 'moveHandles', moves });
    }
    const q0 = d.startQ.get(d.grabbed);
    if (!q0) return;
    const { distance, dz: up } = dragReadout(q0, [q0[0] + dx, q0[1] + dy, q0[2] + dz]);
    readout.show(readoutText({ grabbed: d.grabbed, count: d.ids.length, mode: d.mode, distance, dz: up, degrees: d.degrees }), d.lastX, d.lastY);
  };

  const cancelFrame = () => { if (frame) { cancelAnimationFrame(frame); frame = 0; } };
  const scheduleDrag = () => {
    if (frame) return;
    frame = requestAnimationFrame(() => {
      frame = 0;
      if (drag) applyDrag(drag);
    });
  };

  const showBox = (b: BoxGesture | null) => {
    if (!b) { boxEl.hidden = true; return; }
    const r = el.getBoundingClientRect();
    boxEl.hidden = false;
    boxEl.style.left = `${Math.min(b.x0, b.x1) - r.left}px`;
    boxEl.style.top = `${Math.min(b.y0, b.y1) - r.top}px`;
    boxEl.style.width = `${Math.abs(b.x1 - b.x0)}px`;
    boxEl.style.height = `${Math.abs(b.y1 - b.y0)}px`;
  };

  const handlesInBox = (b: BoxGesture): string[] => {
    const ms = modelSpace();
    if (!ms) return [];
    const vps = viewports();
    return idsInBox(b, store.getState().handles.map((h) => {
      const q = glyphAt(h.id) ?? toControlPoint(h, ms).q;
      return { id: h.id, screen: vps.map((vp) => view.project(q, vp)) };
    }));
  };

  const addAt = (x: number, y: number) => {
    const tool = store.getState().tool;
    if (!isAddTool(tool)) return;
    const hit = view.pick(x, y);
    if (!hit) { store.dispatch({ type: 'status', text: 'Click on the terrain to place a handle.' }); return; }
    const placed = handleAtPick(store, tool, hit.preimage, hit.point);
    if (!placed) { store.dispatch({ type: 'status', text: 'There is no terrain data there: click on the terrain to place a handle.' }); return; }
    const h = placed.handle;
    store.dispatch({ type: 'addHandle', handle: h });
    store.dispatch({
      type: 'status',
      text: placed.fallback
        ? `Added ${tool} handle ${h.id}. The terrain is folded there, so the handle starts at the picked point and the clicked point may move a little.`
        : `Added ${tool} handle ${h.id}.`,
    });
  };

  const apply = (fx: GestureEffect, e: Event) => {
    switch (fx.type) {
      case 'select': store.dispatch({ type: 'select', ids: fx.ids }); break;
      case 'status': store.dispatch({ type: 'status', text: fx.text }); break;
      // Hovering (no button down): the glyph under the pointer and its row in the Handles panel light up.
      case 'hover': setHoveredHandle(store.getState().dem ? view.pickHandle(fx.x, fx.y) : null); break;
      case 'grab':
        if (!g) break;
        if (g.kind === 'handles') { drag = measureDrag(g); view.prepareDrag(); }
        view.setNavigationEnabled(false);
        el.setPointerCapture(g.pointerId);
        el.classList.toggle('dragging', g.kind === 'handles');
        e.preventDefault();
        break;
      case 'dragStarted': store.dispatch({ type: 'dragging', value: true }); break;
      case 'follow':
        if (drag) { drag.lastX = fx.x; drag.lastY = fx.y; scheduleDrag(); }
        break;
      case 'applyDrag':
        cancelFrame();
        if (drag) { drag.lastX = fx.x; drag.lastY = fx.y; applyDrag(drag); }
        break;
      case 'restore':
        cancelFrame();
        if (drag) store.dispatch({ type: 'moveHandles', moves: [...drag.startTo].map(([id, to]) => ({ id, to })) });
        break;
      case 'dragEnded': store.dispatch({ type: 'dragging', value: false }); break;
      case 'showBox': showBox(fx.box); break;
      case 'selectInBox': {
        const inside = handlesInBox(fx.box);
        store.dispatch({ type: 'select', ids: fx.additive ? [...store.getState().selection, ...inside] : inside });
        break;
      }
      case 'addHandle': addAt(fx.x, fx.y); break;
      case 'release':
        cancelFrame();
        drag = null;
        el.classList.remove('dragging');
        readout.hide();
        if (el.hasPointerCapture(fx.pointerId)) el.releasePointerCapture(fx.pointerId);
        view.setNavigationEnabled(true);
        break;
      case 'consume': e.stopPropagation(); break;
    }
  };

  const context = (): GestureContext => {
    const s = store.getState();
    return { hasDem: !!s.dem, tool: s.tool, selection: s.selection, showOriginal: s.showOriginal, handles: s.handles };
  };
  const run = (ev: GestureEvent, e: Event) => {
    const step = reduceGesture(g, ev, context());
    g = step.gesture;
    for (const fx of step.effects) apply(fx, e);
  };

  // Capture phase: the gesture sees the pointer before the view's navigation does, and can keep it.
  const onDown = (e: PointerEvent) => {
    const s = store.getState();
    const handle = e.button === 0 && s.dem ? view.pickHandle(e.clientX, e.clientY) : null;
    run({ type: 'down', pointerId: e.pointerId, x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey, alt: e.altKey, handle }, e);
  };
  const onMove = (e: PointerEvent) => run({ type: 'move', pointerId: e.pointerId, x: e.clientX, y: e.clientY, buttons: e.buttons }, e);
  const onUp = (e: PointerEvent) => run({ type: 'up', pointerId: e.pointerId, x: e.clientX, y: e.clientY }, e);
  const onCancel = (e: PointerEvent) => run({ type: 'cancel', pointerId: e.pointerId }, e);
  const onKey = (e: KeyboardEvent) => { if (e.key === 'Escape') run({ type: 'escape' }, e); };
  const onLeave = () => setHoveredHandle(null);
  // One signal removes every listener at dispose().
  const listeners = new AbortController(), capture = { capture: true, signal: listeners.signal };
  el.addEventListener('pointerdown', onDown, capture);
  el.addEventListener('pointermove', onMove, capture);
  el.addEventListener('pointerup', onUp, capture);
  el.addEventListener('pointercancel', onCancel, capture);
  document.addEventListener('keydown', onKey, capture);
  el.addEventListener('pointerleave', onLeave, { signal: listeners.signal });
  const unsubscribe = store.subscribe((s, prev) => {
    if (s.tool !== prev.tool) el.classList.toggle('tool-add', isAddTool(s.tool));
  });

  return {
    dispose() {
      listeners.abort();
      unsubscribe();
      cancelFrame();
      // A gesture in progress lets go of the view, without moving anything further.
      if (g && g.kind !== 'click') view.setNavigationEnabled(true);
      g = null;
      drag = null;
      showBox(null);
      el.classList.remove('dragging');
      readout.dispose();
    },
  };
}
