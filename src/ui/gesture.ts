/**
 * What a pointer gesture on the terrain means, decided apart from the DOM and the 3D view so that it can be tested
 * alone: a reducer from the gesture so far and one event (pointer down, move, up or cancel, Escape) to the next
 * gesture and the effects the binder (interaction.ts) applies — select, add a handle, follow the pointer with the
 * dragged handles, show the box, hand navigation back. Where the handles and the box land on the terrain is the
 * binder's business: it measures (raycasts, projects) and the store changes; this module only decides.
 */
import type { Handle } from '../core/handle';
import type { Tool } from './store';

/** A press that moves less than this is a click; more, and it becomes the view's orbit or pan. */
export const CLICK_SLOP_PX = 5;

/** How a drag moves the handles: in the horizontal plane, up and down, or turning the selection about its centre. */
export type DragMode = 'horizontal' | 'vertical' | 'rotate';

export interface HandleGesture {
  kind: 'handles';
  pointerId: number;
  /** The handles this drag moves: the selection once the press has updated it. */
  ids: readonly string[];
  grabbed: string;
  mode: DragMode;
  startX: number;
  startY: number;
  /** The pointer has moved since the press: this is a drag, not a click on the handle. */
  moved: boolean;
  /** Shift-press on a selected handle: released without moving, it leaves the selection. */
  deselectOnClick: boolean;
}
export interface BoxGesture { kind: 'box'; pointerId: number; x0: number; y0: number; x1: number; y1: number; additive: boolean }
/** A press on empty terrain that may still become a click (add a handle, clear the selection) or the view's orbit. */
export interface ClickGesture { kind: 'click'; pointerId: number; x0: number; y0: number; shift: boolean }
export type Gesture = HandleGesture | BoxGesture | ClickGesture | null;

export type GestureEvent =
  | { type: 'down'; pointerId: number; x: number; y: number; button: number; shift: boolean; alt: boolean; /** The handle under the pointer. */ handle: string | null }
  | { type: 'move'; pointerId: number; x: number; y: number; /** Buttons held (0: hovering). */ buttons: number }
  | { type: 'up'; pointerId: number; x: number; y: number }
  | { type: 'cancel'; pointerId: number }
  | { type: 'escape' };

/** What the reducer reads of the app's state. */
export interface GestureContext {
  hasDem: boolean;
  tool: Tool;
  selection: readonly string[];
  showOriginal: boolean;
  handles: ReadonlyArray<Pick<Handle, 'id' | 'kind'>>;
}

export type GestureEffect =
  | { type: 'select'; ids: string[] }
  | { type: 'status'; text: string }
  /** Light up the glyph under the pointer (no button held). */
  | { type: 'hover'; x: number; y: number }
  /** The gesture takes the pointer: navigation off, pointer captured; for a handle drag, measure where it starts. */
  | { type: 'grab' }
  /** The pointer moved the handles for the first time (the store's `dragging`). */
  | { type: 'dragStarted' }
  /** Move the dragged handles to the pointer at the next animation frame. */
  | { type: 'follow'; x: number; y: number }
  /** Move them to the pointer now (the release), dropping any pending frame. */
  | { type: 'applyDrag'; x: number; y: number }
  /** Put the dragged handles back where the drag began. */
  | { type: 'restore' }
  | { type: 'dragEnded' }
  | { type: 'showBox'; box: BoxGesture | null }
  /** Select the handles whose glyphs are inside the box (added to the selection when additive). */
  | { type: 'selectInBox'; box: BoxGesture; additive: boolean }
  | { type: 'addHandle'; x: number; y: number }
  /** Hand the pointer back: navigation on, capture released, readout hidden. */
  | { type: 'release'; pointerId: number }
  /** The event is the gesture's: keep it from the view's navigation. */
  | { type: 'consume' };

export interface GestureStep { gesture: Gesture; effects: GestureEffect[] }

export const isAddTool = (tool: Tool): tool is 'point' | 'vertical' | 'radial' => tool === 'point' || tool === 'vertical' || tool === 'radial';

export const SHOWING_ORIGINAL = 'Showing the original terrain: turn off Show original (O) to place or move handles.';

/** Alt-drag turns the selection only when at least two of its handles can turn (vertical ones cannot). */
function canTurn(ids: readonly string[], ctx: GestureContext): boolean {
  const kinds = new Map(ctx.handles.map((h) => [h.id, h.kind]));
  return ids.filter((id) => { const k = kinds.get(id); return k !== undefined && k !== 'vertical'; }).length >= 2;
}

function press(g: Gesture, e: Extract<GestureEvent, { type: 'down' }>, ctx: GestureContext): GestureStep {
  // Other buttons are the view's (pan); they leave a gesture in progress alone.
  if (e.button !== 0 || !ctx.hasDem) return { gesture: g, effects: [] };
  if (ctx.showOriginal) {
    // The original is for looking: the handles drawn at their origins are not where dragging would take them.
    return { gesture: g, effects: ctx.tool !== 'navigate' || e.handle ? [{ type: 'status', text: SHOWING_ORIGINAL }] : [] };
  }
  if (e.handle) {
    const id = e.handle;
    const selected = new Set(ctx.selection);
    let deselectOnClick = false;
    if (e.shift) {
      if (selected.has(id)) deselectOnClick = true; else selected.add(id);
    } else if (!selected.has(id)) {
      selected.clear();
      selected.add(id);
    }
    const ids = [...selected];
    const kind = ctx.handles.find((h) => h.id === id)?.kind;
    const mode: DragMode = e.alt && canTurn(ids, ctx) ? 'rotate' : e.shift || kind === 'vertical' ? 'vertical' : 'horizontal';
    const g: HandleGesture = {
      kind: 'handles', pointerId: e.pointerId, ids, grabbed: id, mode,
      startX: e.x, startY: e.y, moved: false, deselectOnClick,
    };
    return { gesture: g, effects: [{ type: 'select', ids }, { type: 'grab' }, { type: 'consume' }] };
  }
  if (ctx.tool === 'select' || e.alt) {
    const g: BoxGesture = { kind: 'box', pointerId: e.pointerId, x0: e.x, y0: e.y, x1: e.x, y1: e.y, additive: e.shift };
    return { gesture: g, effects: [{ type: 'grab' }, { type: 'consume' }] };
  }
  // The view's navigation gets this pointer too: if it moves, it was an orbit or a pan.
  return { gesture: { kind: 'click', pointerId: e.pointerId, x0: e.x, y0: e.y, shift: e.shift }, effects: [] };
}

/** The end of a gesture: at the pointer `e` when released, null when cancelled. */
function release(g: NonNullable<Gesture>, e: { x: number; y: number } | null, ctx: GestureContext): GestureEffect[] {
  const cancelled = e === null;
  if (g.kind === 'click') {
    if (cancelled) return [];
    if (isAddTool(ctx.tool)) return [{ type: 'addHandle', x: e.x, y: e.y }];
    return g.shift ? [] : [{ type: 'select', ids: [] }];
  }
  const fx: GestureEffect[] = [];
  if (g.kind === 'handles') {
    if (!cancelled && g.moved) fx.push({ type: 'applyDrag', x: e.x, y: e.y });
    if (g.moved) fx.push({ type: 'dragEnded' });
    else if (g.deselectOnClick) fx.push({ type: 'select', ids: ctx.selection.filter((i) => i !== g.grabbed) });
  } else {
    fx.push({ type: 'showBox', box: null });
    if (!cancelled) fx.push({ type: 'selectInBox', box: g, additive: g.additive });
  }
  fx.push({ type: 'release', pointerId: g.pointerId }, { type: 'consume' });
  return fx;
}

export function reduceGesture(g: Gesture, e: GestureEvent, ctx: GestureContext): GestureStep {
  switch (e.type) {
    case 'down':
      // A second primary press while a gesture runs (another finger) starts over.
      return press(g, e, ctx);
    case 'move': {
      if (!g && e.buttons === 0) return { gesture: g, effects: [{ type: 'hover', x: e.x, y: e.y }] };
      if (!g || e.pointerId !== g.pointerId) return { gesture: g, effects: [] };
      if (g.kind === 'handles') {
        const moved = g.moved || Math.hypot(e.x - g.startX, e.y - g.startY) > 1;
        const next: HandleGesture = moved === g.moved ? g : { ...g, moved };
        return { gesture: next, effects: [...(moved && !g.moved ? [{ type: 'dragStarted' } as const] : []), { type: 'follow', x: e.x, y: e.y }, { type: 'consume' }] };
      }
      if (g.kind === 'box') {
        const next: BoxGesture = { ...g, x1: e.x, y1: e.y };
        return { gesture: next, effects: [{ type: 'showBox', box: next }, { type: 'consume' }] };
      }
      return { gesture: Math.hypot(e.x - g.x0, e.y - g.y0) > CLICK_SLOP_PX ? null : g, effects: [] };
    }
    case 'up': {
      if (!g || e.pointerId !== g.pointerId) return { gesture: g, effects: [] };
      return { gesture: null, effects: release(g, e, ctx) };
    }
    case 'cancel':
      if (!g || e.pointerId !== g.pointerId) return { gesture: g, effects: [] };
      return { gesture: null, effects: release(g, null, ctx) };
    case 'escape': {
      // Esc during a drag puts the dragged handles back where the drag began (the app's Esc handler then also
      // clears the selection and the tool, as Esc does at any time).
      if (!g) return { gesture: g, effects: [] };
      const fx: GestureEffect[] = g.kind === 'handles' && g.moved ? [{ type: 'restore' }, { type: 'dragEnded' }] : [];
      fx.push({ type: 'showBox', box: null }, { type: 'release', pointerId: g.pointerId });
      return { gesture: null, effects: fx };
    }
  }
}

/** The ids whose glyphs (screen points, in any viewport) lie inside the box. */
export function idsInBox(box: BoxGesture, glyphs: ReadonlyArray<{ id: string; screen: ReadonlyArray<readonly [number, number] | null> }>): string[] {
  const [xa, xb] = [Math.min(box.x0, box.x1), Math.max(box.x0, box.x1)];
  const [ya, yb] = [Math.min(box.y0, box.y1), Math.max(box.y0, box.y1)];
  return glyphs.filter((g) => g.screen.some((p) => !!p && p[0] >= xa && p[0] <= xb && p[1] >= ya && p[1] <= yb)).map((g) => g.id);
}
