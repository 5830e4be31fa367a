/**
 * Pointer work on the terrain: placing handles with the add tools, selecting (click, Shift-click, box) and dragging
 * one handle or a group, horizontally in the plane through the grabbed handle or vertically with Shift (a vertical
 * handle always moves vertically). While a handle or box is dragged the view's navigation is off.
 */
import type { Handle, HandleKind, Vec3 } from '../core/handle';
import { toControlPoint, toControlPoints, modelToHandleCoords } from '../core/handle';
import { placeControlPoint } from '../core/handle-placement';
import { dragReadout } from '../core/handle-transform';
import { modelExtent } from '../core/extent';
import { gridToModelTransform, modelSpaceFor, type ModelSpace } from '../core/model-space';
import type { TerrainView, ViewportId } from '../render/contract';
import type { Store } from './store';
import { nextHandleId } from './store';
import { handlePositions } from './view-sync';
import { setHoveredHandle } from './hover';

/** A radial handle starts with a tenth of the DEM's extent as its radius and a gentle push. */
export const RADIAL_DEFAULT_STRENGTH = 0.3;
const CLICK_SLOP_PX = 5;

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

interface HandleDrag {
  kind: 'handles';
  pointerId: number;
  ids: string[];
  grabbed: string;
  vertical: boolean;
  startX: number;
  startY: number;
  /** Model-space q of every dragged handle at the start. */
  startQ: Map<string, Vec3>;
  /** The handles' stored targets at the start, to put them back exactly if the drag is cancelled. */
  startTo: Map<string, Vec3>;
  height: number;
  anchor: Vec3 | null;
  /** Screen direction of +z at the grabbed handle and metres per pixel along it (vertical drags). */
  upDir: [number, number];
  metresPerPx: number;
  moved: boolean;
  deselectOnClick: boolean;
  lastX: number;
  lastY: number;
}
interface BoxDrag { kind: 'box'; pointerId: number; x0: number; y0: number; x1: number; y1: number; additive: boolean }
interface Click { kind: 'click'; pointerId: number; x0: number; y0: number; shift: boolean }
type Gesture = HandleDrag | BoxDrag | Click | null;

export function connectInteraction(store: Store, view: TerrainView, el: HTMLElement, boxEl: HTMLElement): void {
  let g: Gesture = null;
  let frame = 0;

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

  const applyDrag = (d: HandleDrag) => {
    const ms = modelSpace();
    if (!ms) return;
    const moves: Array<{ id: string; to: Vec3 }> = [];
    let dx = 0, dy = 0, dz = 0;
    if (d.vertical) {
      dz = ((d.lastX - d.startX) * d.upDir[0] + (d.lastY - d.startY) * d.upDir[1]) * d.metresPerPx;
    } else {
      const hit = view.rayToHorizontalPlane(d.lastX, d.lastY, d.height);
      if (!hit || !d.anchor) return;
      dx = hit[0] - d.anchor[0];
      dy = hit[1] - d.anchor[1];
    }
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
    showReadout(d, dx, dy, dz);
  };

  // The live readout beside the pointer while a handle is dragged: how far this drag has taken the grabbed handle.
  const readout = document.createElement('div');
  readout.className = 'drag-readout';
  readout.setAttribute('role', 'status');
  readout.hidden = true;
  el.append(readout);
  const fmtM = (m: number) => (Math.abs(m) >= 10_000 ? `${(m / 1000).toFixed(1)} km` : `${Math.round(m).toLocaleString('en')} m`);
  const showReadout = (d: HandleDrag, dx: number, dy: number, dz: number) => {
    const q0 = d.startQ.get(d.grabbed);
    if (!q0) return;
    const { distance, dz: up } = dragReadout(q0, [q0[0] + dx, q0[1] + dy, q0[2] + dz]);
    const group = d.ids.length > 1 ? ` (${d.ids.length} handles)` : '';
    readout.textContent = d.vertical
      ? `${d.grabbed}${group}: Δz ${up >= 0 ? '+' : '−'}${fmtM(Math.abs(up))}`
      : `${d.grabbed}${group}: ${fmtM(distance)}`;
    const r = el.getBoundingClientRect();
    readout.style.left = `${d.lastX - r.left + 16}px`;
    readout.style.top = `${d.lastY - r.top + 16}px`;
    readout.hidden = false;
  };

  const scheduleDrag = () => {
    if (frame) return;
    frame = requestAnimationFrame(() => {
      frame = 0;
      if (g && g.kind === 'handles') applyDrag(g);
    });
  };

  const showBox = (b: BoxDrag | null) => {
    if (!b) { boxEl.hidden = true; return; }
    const r = el.getBoundingClientRect();
    boxEl.hidden = false;
    boxEl.style.left = `${Math.min(b.x0, b.x1) - r.left}px`;
    boxEl.style.top = `${Math.min(b.y0, b.y1) - r.top}px`;
    boxEl.style.width = `${Math.abs(b.x1 - b.x0)}px`;
    boxEl.style.height = `${Math.abs(b.y1 - b.y0)}px`;
  };

  const handlesInBox = (b: BoxDrag): string[] => {
    const ms = modelSpace();
    if (!ms) return [];
    const [xa, xb] = [Math.min(b.x0, b.x1), Math.max(b.x0, b.x1)];
    const [ya, yb] = [Math.min(b.y0, b.y1), Math.max(b.y0, b.y1)];
    return store.getState().handles.filter((h) => {
      const q = glyphAt(h.id) ?? toControlPoint(h, ms).q;
      return viewports().some((vp) => {
        const p = view.project(q, vp);
        return !!p && p[0] >= xa && p[0] <= xb && p[1] >= ya && p[1] <= yb;
      });
    }).map((h) => h.id);
  };

  const addAt = (x: number, y: number) => {
    const tool = store.getState().tool;
    if (tool !== 'point' && tool !== 'vertical' && tool !== 'radial') return;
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

  el.addEventListener('pointerdown', (e) => {
    if (e.button !== 0 || !store.getState().dem) return;
    const s = store.getState();
    if (s.showOriginal) {
      // The original is for looking: the handles drawn at their origins are not where dragging would take them.
      if (s.tool !== 'navigate' || view.pickHandle(e.clientX, e.clientY)) {
        store.dispatch({ type: 'status', text: 'Showing the original terrain: turn off Show original (O) to place or move handles.' });
      }
      return;
    }
    const id = view.pickHandle(e.clientX, e.clientY);
    if (id) {
      const ms = modelSpace()!;
      const selected = new Set(s.selection);
      let deselectOnClick = false;
      if (e.shiftKey) {
        if (selected.has(id)) deselectOnClick = true; else selected.add(id);
      } else if (!selected.has(id)) {
        selected.clear();
        selected.add(id);
      }
      store.dispatch({ type: 'select', ids: [...selected] });
      const h = byId(id)!;
      // Where the grabbed glyph is drawn: the drag moves q, and the glyph on the terrain moves with it.
      const q = glyphAt(id) ?? toControlPoint(h, ms).q;
      const vertical = e.shiftKey || h.kind === 'vertical';
      const vs = verticalScale(q, e.clientX, e.clientY);
      const ids = [...selected];
      g = {
        kind: 'handles', pointerId: e.pointerId, ids, grabbed: id, vertical,
        startX: e.clientX, startY: e.clientY, lastX: e.clientX, lastY: e.clientY,
        startQ: new Map(ids.map((i) => [i, toControlPoint(byId(i)!, ms).q])),
        startTo: new Map(ids.map((i) => [i, [...byId(i)!.to] as Vec3])),
        height: q[2], anchor: view.rayToHorizontalPlane(e.clientX, e.clientY, q[2]),
        upDir: vs.dir, metresPerPx: vs.mpp, moved: false, deselectOnClick,
      };
    } else if (s.tool === 'select' || e.altKey) {
      g = { kind: 'box', pointerId: e.pointerId, x0: e.clientX, y0: e.clientY, x1: e.clientX, y1: e.clientY, additive: e.shiftKey };
    } else {
      g = { kind: 'click', pointerId: e.pointerId, x0: e.clientX, y0: e.clientY, shift: e.shiftKey };
      return; // the view's navigation gets this pointer too
    }
    view.setNavigationEnabled(false);
    el.setPointerCapture(e.pointerId);
    el.classList.toggle('dragging', g.kind === 'handles');
    e.preventDefault();
    e.stopPropagation();
  }, { capture: true });

  el.addEventListener('pointermove', (e) => {
    // Hovering (no button down): the glyph under the pointer and its row in the Handles panel light up.
    if (!g && e.buttons === 0) setHoveredHandle(store.getState().dem ? view.pickHandle(e.clientX, e.clientY) : null);
    if (!g || e.pointerId !== g.pointerId) return;
    if (g.kind === 'handles') {
      g.lastX = e.clientX; g.lastY = e.clientY;
      if (!g.moved && Math.hypot(e.clientX - g.startX, e.clientY - g.startY) > 1) {
        g.moved = true;
        store.dispatch({ type: 'dragging', value: true });
      }
      scheduleDrag();
      e.stopPropagation();
    } else if (g.kind === 'box') {
      g.x1 = e.clientX; g.y1 = e.clientY;
      showBox(g);
      e.stopPropagation();
    } else if (Math.hypot(e.clientX - g.x0, e.clientY - g.y0) > CLICK_SLOP_PX) {
      g = null; // it became an orbit or pan
    }
  }, { capture: true });

  const end = (e: PointerEvent, cancelled: boolean) => {
    if (!g || e.pointerId !== g.pointerId) return;
    const done = g;
    g = null;
    if (done.kind === 'handles') {
      if (frame) { cancelAnimationFrame(frame); frame = 0; }
      if (!cancelled && done.moved) {
        done.lastX = e.clientX; done.lastY = e.clientY;
        applyDrag(done);
      }
      if (done.moved) store.dispatch({ type: 'dragging', value: false });
      else if (!done.moved && done.deselectOnClick) {
        store.dispatch({ type: 'select', ids: store.getState().selection.filter((i) => i !== done.grabbed) });
      }
    } else if (done.kind === 'box') {
      showBox(null);
      if (!cancelled) {
        const inside = handlesInBox(done);
        const ids = done.additive ? [...store.getState().selection, ...inside] : inside;
        store.dispatch({ type: 'select', ids });
      }
    } else {
      if (!cancelled) {
        const tool = store.getState().tool;
        if (tool === 'point' || tool === 'vertical' || tool === 'radial') addAt(e.clientX, e.clientY);
        else if (!done.shift) store.dispatch({ type: 'select', ids: [] });
      }
      return;
    }
    el.classList.remove('dragging');
    readout.hidden = true;
    if (el.hasPointerCapture(e.pointerId)) el.releasePointerCapture(e.pointerId);
    view.setNavigationEnabled(true);
    e.stopPropagation();
  };
  el.addEventListener('pointerup', (e) => end(e, false), { capture: true });
  el.addEventListener('pointercancel', (e) => end(e, true), { capture: true });

  // Esc during a drag puts the dragged handles back where the drag began (the app's Esc handler then also clears
  // the selection and the tool, as Esc does at any time).
  document.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape' || !g) return;
    const done = g;
    g = null;
    if (frame) { cancelAnimationFrame(frame); frame = 0; }
    if (done.kind === 'handles' && done.moved) {
      store.dispatch({ type: 'moveHandles', moves: [...done.startTo].map(([id, to]) => ({ id, to })) });
      store.dispatch({ type: 'dragging', value: false });
    }
    showBox(null);
    el.classList.remove('dragging');
    readout.hidden = true;
    if (el.hasPointerCapture(done.pointerId)) el.releasePointerCapture(done.pointerId);
    view.setNavigationEnabled(true);
  }, { capture: true });

  el.addEventListener('pointerleave', () => setHoveredHandle(null));

  store.subscribe((s, prev) => {
    if (s.tool !== prev.tool) el.classList.toggle('tool-add', s.tool === 'point' || s.tool === 'vertical' || s.tool === 'radial');
  });
}
