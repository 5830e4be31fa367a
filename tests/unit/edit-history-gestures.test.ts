// The undo history's steps follow the gestures' own end signals (issue #12): a handle drag is committed on the store's
// `dragging: false`, a camera gesture on the view's gestureend; no timer orders the commit after the pointer event.
import { afterEach, describe, expect, it, vi } from 'vitest';
import type { Handle } from '../../src/core/handle';
import type { TerrainViewEvents } from '../../src/render/contract';
import { Evented } from '../../src/render/evented';
import { connectEditHistory } from '../../src/ui/projects/edit-history';
import { createStore } from '../../src/ui/store';

const h1: Handle = { id: 'h1', kind: 'point', from: [0, 0, 100], to: [0, 0, 100] };

afterEach(() => { vi.restoreAllMocks(); });

function start() {
  const store = createStore();
  const view = new Evented<TerrainViewEvents>();
  const timeouts = vi.spyOn(globalThis, 'setTimeout');
  const edits = connectEditHistory(store, view);
  store.dispatch({ type: 'addHandle', handle: h1 });
  return { store, view, edits, timeouts };
}

const move = (x: number) => ({ type: 'moveHandles' as const, moves: [{ id: 'h1', to: [x, 0, 100] as [number, number, number] }] });

describe('edit history gestures', () => {
  it('makes a handle drag one step, committed by dragging: false with the last move in it', () => {
    const { store, edits, timeouts } = start();
    expect(edits.history.undoCount).toBe(1); // the handle added
    store.dispatch({ type: 'dragging', value: true });
    for (let x = 1; x <= 5; x++) store.dispatch(move(x * 10));
    expect(edits.history.inGesture).toBe(true);
    store.dispatch({ type: 'dragging', value: false });
    expect(edits.history.inGesture).toBe(false);
    expect(edits.history.undoCount).toBe(2);
    expect(timeouts).not.toHaveBeenCalled();
    edits.undo();
    expect(store.getState().handles[0].to).toEqual([0, 0, 100]);
    edits.redo();
    expect(store.getState().handles[0].to).toEqual([50, 0, 100]);
  });

  it('makes what a camera gesture does one step, committed on gestureend', () => {
    const { store, view, edits } = start();
    const onChange = vi.fn();
    edits.onChange(onChange);
    view.emit('gesturestart', { viewport: 'perspective' });
    store.dispatch({ type: 'addHandle', handle: { ...h1, id: 'h2' } });
    store.dispatch(move(7));
    expect(edits.history.inGesture).toBe(true);
    view.emit('gestureend', { viewport: 'perspective' });
    expect(edits.history.inGesture).toBe(false);
    expect(edits.history.undoCount).toBe(2);
    edits.undo();
    expect(store.getState().handles.map((h) => h.id)).toEqual(['h1']);
    expect(store.getState().handles[0].to).toEqual([0, 0, 100]);
    // An orbit that edits nothing records no step and reports no change.
    onChange.mockClear();
    view.emit('gesturestart', { viewport: 'map' });
    view.emit('gestureend', { viewport: 'map' });
    expect(onChange).not.toHaveBeenCalled();
    expect(edits.history.undoCount).toBe(1);
  });

  it('ends a slider burst when a gesture starts, so the two are separate steps', () => {
    const { store, view, edits } = start();
    store.dispatch({ type: 'setParams', params: { exponent: 3 } });
    view.emit('gesturestart', { viewport: 'perspective' });
    expect(edits.history.undoCount).toBe(2);
    view.emit('gestureend', { viewport: 'perspective' });
    store.dispatch({ type: 'dragging', value: true });
    store.dispatch(move(10));
    store.dispatch({ type: 'dragging', value: false });
    expect(edits.history.undoCount).toBe(3);
  });
});
