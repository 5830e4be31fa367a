import { describe, expect, it } from 'vitest';
import { History, HistoryError, plainEquals } from '../../src/core/history';
import { parseProject, newProject, type Project } from '../../src/core/project';

interface State {
  handles: { id: string; to: [number, number, number] }[];
  params: { exponent: number };
}

const s0: State = { handles: [], params: { exponent: 2 } };
const add = (s: State, id: string, to: [number, number, number] = [0, 0, 0]): State => ({ ...s, handles: [...s.handles, { id, to }] });
const move = (s: State, id: string, to: [number, number, number]): State => ({ ...s, handles: s.handles.map((h) => (h.id === id ? { ...h, to } : h)) });

function parseState(v: unknown): State {
  const o = v as State;
  if (typeof o !== 'object' || o === null || !Array.isArray(o.handles) || typeof o.params?.exponent !== 'number') throw new Error('not a state');
  return o;
}

describe('History', () => {
  it('undoes and redoes a sequence of edits in order', () => {
    const h = new History(s0);
    expect(h.canUndo).toBe(false);
    expect(h.undo()).toBeNull();
    const s1 = add(s0, 'a');
    const s2 = add(s1, 'b');
    const s3 = { ...s2, params: { exponent: 3 } };
    h.push(s1, 'Add handle');
    h.push(s2, 'Add handle');
    h.push(s3, 'Change exponent');
    expect(h.present).toBe(s3);
    expect(h.undoLabel).toBe('Change exponent');
    expect(h.undo()).toBe(s2);
    expect(h.undo()).toBe(s1);
    expect(h.redoLabel).toBe('Add handle');
    expect(h.redo()).toBe(s2);
    expect(h.undo()).toBe(s1);
    expect(h.undo()).toBe(s0);
    expect(h.undo()).toBeNull();
    expect(h.present).toBe(s0);
    expect([h.canUndo, h.canRedo, h.redoCount]).toEqual([false, true, 3]);
    expect(h.redo()).toBe(s1);
    expect(h.redo()).toBe(s2);
    expect(h.redo()).toBe(s3);
    expect(h.redo()).toBeNull();
  });

  it('a new edit after undo clears the redo steps', () => {
    const h = new History(s0);
    const s1 = add(s0, 'a');
    h.push(s1, 'Add');
    h.push(add(s1, 'b'), 'Add');
    h.undo();
    const other = add(s1, 'c');
    h.push(other, 'Add');
    expect(h.canRedo).toBe(false);
    expect(h.redo()).toBeNull();
    expect(h.undo()).toBe(s1);
    expect(h.redo()).toBe(other);
  });

  it('records no step for an edit that changes nothing', () => {
    const h = new History(s0);
    h.push({ handles: [], params: { exponent: 2 } }, 'Nothing');
    expect(h.canUndo).toBe(false);
  });

  it('makes a drag one step, however many updates it has', () => {
    const s1 = add(s0, 'a');
    const h = new History(s1);
    h.begin('Move handle');
    for (let i = 1; i <= 50; i++) h.update(move(s1, 'a', [i, i, 0]));
    expect(h.present.handles[0].to).toEqual([50, 50, 0]);
    expect(h.canUndo).toBe(true);
    expect(h.undoLabel).toBe('Move handle');
    expect(h.commit()).toBe(true);
    expect(h.undoCount).toBe(1);
    expect(h.undo()).toBe(s1);
    expect(h.redo()!.handles[0].to).toEqual([50, 50, 0]);
  });

  it('records no step for a drag that returns to where it began, or a click without a move', () => {
    const s1 = add(s0, 'a', [1, 2, 3]);
    const h = new History(s1);
    h.begin('Move handle');
    h.update(move(s1, 'a', [5, 5, 5]));
    h.update(move(s1, 'a', [1, 2, 3]));
    expect(h.commit()).toBe(false);
    h.begin('Move handle');
    expect(h.commit()).toBe(false);
    expect(h.undoCount).toBe(0);
  });

  it('cancel abandons the gesture and returns its start', () => {
    const s1 = add(s0, 'a');
    const h = new History(s1);
    h.push(add(s1, 'b'), 'Add');
    const before = h.present;
    h.begin('Move');
    h.update(move(before, 'a', [9, 9, 9]));
    expect(h.cancel()).toBe(before);
    expect(h.present).toBe(before);
    expect(h.undoCount).toBe(1);
  });

  it('undo during a drag commits the drag and then reverts it; push during a drag ends it', () => {
    const s1 = add(s0, 'a');
    const h = new History(s1);
    h.begin('Move');
    h.update(move(s1, 'a', [1, 1, 1]));
    expect(h.undo()).toBe(s1);
    expect(h.redo()!.handles[0].to).toEqual([1, 1, 1]);
    h.begin('Move');
    h.update(move(h.present, 'a', [2, 2, 2]));
    const s3 = add(h.present, 'b');
    h.push(s3, 'Add');
    expect(h.inGesture).toBe(false);
    expect(h.undoCount).toBe(3);
    expect(h.undo()!.handles.map((x) => x.to)).toEqual([[2, 2, 2]]);
  });

  it('keeps at most cap steps, dropping the oldest', () => {
    const h = new History(s0, { cap: 5 });
    const states = [s0];
    for (let i = 0; i < 12; i++) {
      states.push(add(states[states.length - 1], `h${i}`));
      h.push(states[states.length - 1], `Add ${i}`);
    }
    expect(h.undoCount).toBe(5);
    const undone: State[] = [];
    for (let s = h.undo(); s; s = h.undo()) undone.push(s);
    expect(undone).toEqual(states.slice(7, 12).reverse());
    expect(h.present).toBe(states[7]);
    expect(h.undoLabel).toBeNull();
  });

  it('defaults to a cap of 200 steps', () => {
    const h = new History({ n: 0 });
    for (let i = 1; i <= 250; i++) h.push({ n: i }, 'Step');
    expect(h.undoCount).toBe(200);
  });

  it('round-trips through JSON text, redo steps and labels included', () => {
    const h = new History(s0);
    const s1 = add(s0, 'a', [1.5, -2.25, 1e-7]);
    h.push(s1, 'Add handle');
    h.push(move(s1, 'a', [3, 4, 5]), 'Move «handle» ✓');
    h.push({ ...h.present, params: { exponent: 4 } }, 'Exponent');
    h.undo();
    h.begin('Uncommitted drag');
    h.update(move(h.present, 'a', [99, 99, 99]));
    const text = JSON.stringify(h.toJSON());
    const back = History.fromJSON(JSON.parse(text), parseState);
    expect(back.present).toEqual(move(s1, 'a', [3, 4, 5]));
    expect([back.undoCount, back.redoCount, back.undoLabel, back.redoLabel]).toEqual([2, 1, 'Move «handle» ✓', 'Exponent']);
    expect(back.redo()).toEqual({ ...move(s1, 'a', [3, 4, 5]), params: { exponent: 4 } });
    back.undo();
    expect(back.undo()).toEqual(s1);
    expect(back.undo()).toEqual(s0);
  });

  it('fits in the project file as its history section', () => {
    const p = newProject({ name: 'd.tif', sha256: 'b'.repeat(64), source: 'file' }, 'With history');
    const h = new History<Project['deformation']>(p.deformation);
    h.push({ ...p.deformation, exponent: 3 }, 'Exponent');
    const saved = parseProject(JSON.parse(JSON.stringify({ ...p, history: h.toJSON() })));
    const back = History.fromJSON(saved.history, (v) => v as Project['deformation']);
    expect(back.present.exponent).toBe(3);
    expect(back.undo()!.exponent).toBe(2);
  });

  it('toJSON drops redo steps, then the oldest undo steps, to stay within a budget, keeping the present', () => {
    const h = new History({ pad: '' });
    for (let i = 1; i <= 20; i++) h.push({ pad: 'x'.repeat(1000) + i }, `Step ${i}`);
    h.undo();
    h.undo();
    const j = h.toJSON({ maxChars: 5500 });
    expect(JSON.stringify(j).length).toBeLessThanOrEqual(5500);
    expect(j.states[j.index]).toEqual({ pad: 'x'.repeat(1000) + 18 });
    expect(j.states.length).toBeGreaterThanOrEqual(3);
    expect(j.labels[0]).toBe('');
    const back = History.fromJSON(j, (v) => v as { pad: string });
    expect(back.present).toEqual({ pad: 'x'.repeat(1000) + 18 });
    // Redo steps go first: they matter less than undo steps.
    expect(back.redo()).toBeNull();
    expect(back.undo()).toEqual({ pad: 'x'.repeat(1000) + 17 });
    // The budget smaller than the present alone still keeps the present.
    const tiny = h.toJSON({ maxChars: 10 });
    expect(tiny.states).toEqual([{ pad: 'x'.repeat(1000) + 18 }]);
  });

  it('fromJSON applies the cap of the new history around the present', () => {
    const h = new History({ n: 0 });
    for (let i = 1; i <= 10; i++) h.push({ n: i }, `S${i}`);
    for (let i = 0; i < 3; i++) h.undo();
    const back = History.fromJSON(h.toJSON(), (v) => v as { n: number }, { cap: 4 });
    expect(back.present).toEqual({ n: 7 });
    expect(back.undoCount + back.redoCount).toBe(4);
    expect(back.redoCount).toBe(0);
    expect(back.undoCount).toBe(4);
  });

  it('refuses damaged or foreign history JSON with a plain message', () => {
    const good = (() => { const h = new History(s0); h.push(add(s0, 'a'), 'Add'); return h.toJSON(); })();
    const cases: unknown[] = [
      null, [], 'x', {},
      { ...good, format: 'other' },
      { ...good, version: '1' },
      { ...good, index: 2 },
      { ...good, index: -1 },
      { ...good, index: 0.5 },
      { ...good, labels: ['only one'] },
      { ...good, labels: ['', 7] },
      { ...good, states: [] },
      { ...good, states: [s0, { handles: 'no' }] },
    ];
    for (const c of cases) {
      expect(() => History.fromJSON(c, parseState)).toThrow(HistoryError);
      try { History.fromJSON(c, parseState); } catch (e) { expect((e as Error).message).toMatch(/^The saved undo history is damaged \(.+\); it is not restored\.$/); }
    }
    expect(() => History.fromJSON({ ...good, version: 2 } as unknown, parseState)).toThrow(/newer Berann/);
  });

  it('plainEquals compares plain data deeply', () => {
    expect(plainEquals({ a: [1, { b: 2 }], c: undefined }, { a: [1, { b: 2 }] })).toBe(true);
    expect(plainEquals({ a: [1, 2] }, { a: [1, 2, 3] })).toBe(false);
    expect(plainEquals({ a: 1 }, { b: 1 })).toBe(false);
    expect(plainEquals([1], { 0: 1 })).toBe(false);
    expect(plainEquals(null, {})).toBe(false);
    expect(plainEquals(0, -0)).toBe(false);
  });
});
