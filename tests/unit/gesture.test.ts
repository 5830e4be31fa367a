/**
 * The gesture reducer (src/ui/gesture.ts): what a press, a move and a release on the terrain mean, without the DOM —
 * click-add, selecting, dragging one handle or a group, box select, Escape, and the Alt-drag that turns a selection.
 */
import { describe, expect, it } from 'vitest';
import { CLICK_SLOP_PX, idsInBox, reduceGesture, SHOWING_ORIGINAL, type Gesture, type GestureContext, type GestureEffect, type GestureEvent } from '../../src/ui/gesture';
import { readoutText } from '../../src/ui/gesture-readout';
import { turnDegrees } from '../../src/ui/gesture-rotate';

const HANDLES = [
  { id: 'h1', kind: 'point' as const },
  { id: 'h2', kind: 'point' as const },
  { id: 'h3', kind: 'vertical' as const },
  { id: 'h4', kind: 'radial' as const },
];
const ctx = (over: Partial<GestureContext> = {}): GestureContext => ({
  hasDem: true, tool: 'navigate', selection: [], showOriginal: false, handles: HANDLES, ...over,
});
const down = (over: Partial<Extract<GestureEvent, { type: 'down' }>> = {}): GestureEvent => ({
  type: 'down', pointerId: 1, x: 100, y: 100, button: 0, shift: false, alt: false, handle: null, ...over,
});
const move = (x: number, y: number, buttons = 1, pointerId = 1): GestureEvent => ({ type: 'move', pointerId, x, y, buttons });
const up = (x: number, y: number, pointerId = 1): GestureEvent => ({ type: 'up', pointerId, x, y });

/** Runs events in order against one context; returns the last gesture and every effect, in order. */
function play(events: GestureEvent[], c: GestureContext = ctx(), start: Gesture = null): { gesture: Gesture; effects: GestureEffect[] } {
  let g = start;
  const effects: GestureEffect[] = [];
  for (const e of events) {
    const step = reduceGesture(g, e, c);
    g = step.gesture;
    effects.push(...step.effects);
  }
  return { gesture: g, effects };
}
const types = (fx: GestureEffect[]) => fx.map((f) => f.type);

describe('a click on the terrain', () => {
  it('with an add tool adds a handle where it was released, and leaves the pointer to the view', () => {
    const { gesture, effects } = play([down(), move(102, 101), up(102, 101)], ctx({ tool: 'radial' }));
    expect(gesture).toBeNull();
    expect(effects).toEqual([{ type: 'addHandle', x: 102, y: 101 }]);
  });

  it('that moves more than the slop is an orbit: nothing is added', () => {
    const { effects } = play([down(), move(100 + CLICK_SLOP_PX + 1, 100), up(110, 100)], ctx({ tool: 'point' }));
    expect(effects).toEqual([]);
  });

  it('with Navigate clears the selection; Shift-click keeps it', () => {
    expect(play([down(), up(100, 100)], ctx({ selection: ['h1'] })).effects).toEqual([{ type: 'select', ids: [] }]);
    expect(play([down({ shift: true }), up(100, 100)], ctx({ selection: ['h1'] })).effects).toEqual([]);
  });

  it('does nothing without a DEM, with another button, or when the pointer is cancelled', () => {
    expect(play([down(), up(100, 100)], ctx({ hasDem: false, tool: 'point' })).effects).toEqual([]);
    expect(play([down({ button: 2 }), up(100, 100)], ctx({ tool: 'point' })).effects).toEqual([]);
    expect(play([down(), { type: 'cancel', pointerId: 1 }], ctx({ tool: 'point' })).effects).toEqual([]);
  });

  it('while the original is shown adds nothing and says why (but a plain navigate press says nothing)', () => {
    expect(play([down(), up(100, 100)], ctx({ tool: 'point', showOriginal: true })).effects).toEqual([{ type: 'status', text: SHOWING_ORIGINAL }]);
    expect(play([down({ handle: 'h1' })], ctx({ showOriginal: true })).effects).toEqual([{ type: 'status', text: SHOWING_ORIGINAL }]);
    expect(play([down()], ctx({ showOriginal: true })).effects).toEqual([]);
  });
});

describe('dragging a handle', () => {
  it('selects it, takes the pointer, follows it once it moves and applies the last position on release', () => {
    const { gesture, effects } = play([down({ handle: 'h1' }), move(101, 100), move(110, 95), move(120, 90), up(121, 90)]);
    expect(gesture).toBeNull();
    expect(effects).toEqual([
      { type: 'select', ids: ['h1'] }, { type: 'grab' }, { type: 'consume' },
      { type: 'follow', x: 101, y: 100 }, { type: 'consume' }, // 1 px: not a drag yet
      { type: 'dragStarted' }, { type: 'follow', x: 110, y: 95 }, { type: 'consume' },
      { type: 'follow', x: 120, y: 90 }, { type: 'consume' },
      { type: 'applyDrag', x: 121, y: 90 }, { type: 'dragEnded' }, { type: 'release', pointerId: 1 }, { type: 'consume' },
    ]);
  });

  it('moves in the horizontal plane; with Shift, or a vertical handle, up and down', () => {
    expect(play([down({ handle: 'h1' })]).gesture).toMatchObject({ kind: 'handles', mode: 'horizontal', grabbed: 'h1' });
    expect(play([down({ handle: 'h1', shift: true })]).gesture).toMatchObject({ mode: 'vertical' });
    expect(play([down({ handle: 'h3' })]).gesture).toMatchObject({ mode: 'vertical' });
  });

  it('grabbing a selected handle drags the whole selection; grabbing another selects it alone', () => {
    const group = play([down({ handle: 'h2' })], ctx({ selection: ['h1', 'h2', 'h4'] }));
    expect(group.gesture).toMatchObject({ ids: ['h1', 'h2', 'h4'], grabbed: 'h2' });
    expect(group.effects[0]).toEqual({ type: 'select', ids: ['h1', 'h2', 'h4'] });
    const other = play([down({ handle: 'h3' })], ctx({ selection: ['h1', 'h2'] }));
    expect(other.gesture).toMatchObject({ ids: ['h3'] });
  });

  it('Shift-press adds a handle to the selection; Shift-click on a selected one takes it out', () => {
    expect(play([down({ handle: 'h2', shift: true })], ctx({ selection: ['h1'] })).effects[0]).toEqual({ type: 'select', ids: ['h1', 'h2'] });
    const { effects } = play([down({ handle: 'h2', shift: true }), up(100, 100)], ctx({ selection: ['h1', 'h2'] }));
    expect(effects).toContainEqual({ type: 'select', ids: ['h1'] });
    expect(types(effects)).not.toContain('applyDrag');
  });

  it('a press and release without moving is a click: nothing is moved, and no drag is signalled', () => {
    const { effects } = play([down({ handle: 'h1' }), up(100, 100)]);
    expect(types(effects)).toEqual(['select', 'grab', 'consume', 'release', 'consume']);
  });

  it('ignores another pointer, and a cancelled pointer ends the drag where it was without applying', () => {
    const start = play([down({ handle: 'h1' }), move(130, 100)]);
    expect(reduceGesture(start.gesture, move(10, 10, 1, 2), ctx()).effects).toEqual([]);
    expect(reduceGesture(start.gesture, up(10, 10, 2), ctx()).gesture).toBe(start.gesture);
    const { effects } = reduceGesture(start.gesture, { type: 'cancel', pointerId: 1 }, ctx());
    expect(types(effects)).toEqual(['dragEnded', 'release', 'consume']);
  });

  it('Escape puts the dragged handles back and lets go of the pointer', () => {
    const { gesture, effects } = play([down({ handle: 'h1' }), move(130, 100), { type: 'escape' }]);
    expect(gesture).toBeNull();
    expect(effects.slice(-4)).toEqual([{ type: 'restore' }, { type: 'dragEnded' }, { type: 'showBox', box: null }, { type: 'release', pointerId: 1 }]);
    // Escape with no gesture is the app's (clear the tool and selection), not the reducer's.
    expect(reduceGesture(null, { type: 'escape' }, ctx()).effects).toEqual([]);
  });
});

describe('box select', () => {
  it('with Select and move, or Alt on empty terrain, draws a box and selects what is inside on release', () => {
    for (const c of [ctx({ tool: 'select' }), ctx()]) {
      const alt = c.tool !== 'select';
      const { gesture, effects } = play([down({ alt }), move(150, 160), up(150, 160)], c);
      expect(gesture).toBeNull();
      const box = { kind: 'box', pointerId: 1, x0: 100, y0: 100, x1: 150, y1: 160, additive: false };
      expect(effects).toEqual([
        { type: 'grab' }, { type: 'consume' },
        { type: 'showBox', box }, { type: 'consume' },
        { type: 'showBox', box: null }, { type: 'selectInBox', box, additive: false }, { type: 'release', pointerId: 1 }, { type: 'consume' },
      ]);
    }
  });

  it('with Shift adds to the selection; Escape hides the box and selects nothing', () => {
    const { effects } = play([down({ alt: true, shift: true }), move(120, 120), up(120, 120)]);
    expect(effects).toContainEqual(expect.objectContaining({ type: 'selectInBox', additive: true }));
    const esc = play([down({ alt: true }), move(120, 120), { type: 'escape' }]);
    expect(types(esc.effects)).not.toContain('selectInBox');
    expect(esc.effects.slice(-2)).toEqual([{ type: 'showBox', box: null }, { type: 'release', pointerId: 1 }]);
  });

  it('idsInBox takes a glyph inside in any viewport, whichever corner the box was drawn from', () => {
    const box = { kind: 'box' as const, pointerId: 1, x0: 200, y0: 200, x1: 100, y1: 100, additive: false };
    expect(idsInBox(box, [
      { id: 'in', screen: [[150, 150]] },
      { id: 'out', screen: [[250, 150], null] },
      { id: 'second-pane', screen: [null, [100, 200]] },
      { id: 'off-screen', screen: [null] },
    ])).toEqual(['in', 'second-pane']);
  });
});

describe('hovering', () => {
  it('lights up the glyph under the pointer only while no button is held and no gesture runs', () => {
    expect(reduceGesture(null, move(5, 6, 0), ctx()).effects).toEqual([{ type: 'hover', x: 5, y: 6 }]);
    expect(reduceGesture(null, move(5, 6, 1), ctx()).effects).toEqual([]);
    const g = play([down({ handle: 'h1' })]).gesture;
    expect(types(reduceGesture(g, move(5, 6, 0), ctx()).effects)).not.toContain('hover');
  });
});

describe('Alt-drag on a handle turns the selection', () => {
  it('about its centre when at least two of its handles can turn', () => {
    expect(play([down({ handle: 'h1', alt: true })], ctx({ selection: ['h1', 'h2'] })).gesture).toMatchObject({ mode: 'rotate', ids: ['h1', 'h2'] });
    expect(play([down({ handle: 'h4', alt: true, shift: true })], ctx({ selection: ['h1'] })).gesture).toMatchObject({ mode: 'rotate', ids: ['h1', 'h4'] });
  });

  it('and is a plain move when there is nothing to turn (one handle, or the others vertical)', () => {
    expect(play([down({ handle: 'h1', alt: true })]).gesture).toMatchObject({ mode: 'horizontal', ids: ['h1'] });
    expect(play([down({ handle: 'h1', alt: true })], ctx({ selection: ['h1', 'h3'] })).gesture).toMatchObject({ mode: 'horizontal' });
  });

  it('turnDegrees counts counter-clockwise seen from above and keeps counting past half a turn', () => {
    expect(turnDegrees([0, 0], [1, 0], [0, 1])).toBeCloseTo(90, 9);
    expect(turnDegrees([10, 10], [11, 10], [10, 9])).toBeCloseTo(-90, 9);
    // From 170° on, the pointer at −170° (raw) is 190°.
    const a = (deg: number): [number, number] => [Math.cos((deg * Math.PI) / 180), Math.sin((deg * Math.PI) / 180)];
    expect(turnDegrees([0, 0], [1, 0], a(-170), 170)).toBeCloseTo(190, 9);
    expect(turnDegrees([0, 0], [1, 0], a(10), 350)).toBeCloseTo(370, 9);
    expect(turnDegrees([0, 0], [0, 0], [1, 1])).toBeNull();
  });

  it('the readout names the angle about the centre; a move names distance or Δz', () => {
    const base = { grabbed: 'h1', count: 3, distance: 0, dz: 0, degrees: 0 };
    expect(readoutText({ ...base, mode: 'rotate', degrees: 55.04 })).toBe('h1 (3 handles): 55.0° about the centre');
    expect(readoutText({ ...base, mode: 'rotate', degrees: -12.345 })).toBe('h1 (3 handles): −12.3° about the centre');
    expect(readoutText({ ...base, mode: 'rotate', degrees: -0.01 })).toBe('h1 (3 handles): 0.0° about the centre');
    expect(readoutText({ ...base, count: 1, mode: 'horizontal', distance: 1234.4 })).toBe('h1: 1,234 m');
    expect(readoutText({ ...base, count: 1, mode: 'vertical', dz: -56 })).toBe('h1: Δz −56 m');
    expect(readoutText({ ...base, count: 1, mode: 'horizontal', distance: 12_345 })).toBe('h1: 12.3 km');
  });
});
