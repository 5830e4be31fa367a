import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { History } from '../../src/core/history';

type Cmd =
  | { op: 'push'; v: number }
  | { op: 'drag'; vs: number[] }
  | { op: 'undo' }
  | { op: 'redo' }
  | { op: 'save' };

const cmd: fc.Arbitrary<Cmd> = fc.oneof(
  fc.record({ op: fc.constant('push' as const), v: fc.integer({ min: 0, max: 5 }) }),
  fc.record({ op: fc.constant('drag' as const), vs: fc.array(fc.integer({ min: 0, max: 5 }), { maxLength: 6 }) }),
  fc.constant({ op: 'undo' as const }),
  fc.constant({ op: 'redo' as const }),
  fc.constant({ op: 'save' as const }),
);

describe('History (properties)', () => {
  it('behaves like a list with a cursor, whatever the sequence, across saves', () => {
    fc.assert(fc.property(fc.array(cmd, { maxLength: 60 }), fc.integer({ min: 1, max: 8 }), (cmds, cap) => {
      // The model: states[0..] with a cursor; the oldest dropped beyond cap steps.
      let states = [{ v: -1 }];
      let i = 0;
      const record = (s: { v: number }) => {
        if (s.v === states[i].v) return;
        states = [...states.slice(0, i + 1), s];
        i++;
        if (states.length - 1 > cap) { states = states.slice(states.length - 1 - cap); i = states.length - 1; }
      };
      let h = new History<{ v: number }>({ v: -1 }, { cap });
      for (const c of cmds) {
        if (c.op === 'push') { h.push({ v: c.v }, 'push'); record({ v: c.v }); }
        else if (c.op === 'drag') {
          h.begin('drag');
          for (const v of c.vs) h.update({ v });
          h.commit();
          if (c.vs.length) record({ v: c.vs[c.vs.length - 1] });
        } else if (c.op === 'undo') { const r = h.undo(); if (i > 0) { i--; expect(r).toEqual(states[i]); } else expect(r).toBeNull(); }
        else if (c.op === 'redo') { const r = h.redo(); if (i < states.length - 1) { i++; expect(r).toEqual(states[i]); } else expect(r).toBeNull(); }
        else h = History.fromJSON(JSON.parse(JSON.stringify(h.toJSON())), (x) => x as { v: number }, { cap });
        expect(h.present).toEqual(states[i]);
        expect([h.undoCount, h.redoCount]).toEqual([i, states.length - 1 - i]);
      }
    }), { numRuns: 300 });
  });
});
