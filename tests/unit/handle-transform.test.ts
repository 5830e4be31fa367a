import { describe, it, expect } from 'vitest';
import { dragReadout, moveTargets, pivotPoint, rotateTargets } from '../../src/core/handle-transform';
import { toControlPoint, type Handle } from '../../src/core/handle';
import type { ModelSpace } from '../../src/core/model-space';

// Geographic at 35.4° N, as the Fuji sample: a degree of longitude is 0.82 of a degree of latitude on the ground.
const GEO: ModelSpace = { kind: 'geographic-local', origin: [138.7, 35.4], scale: [90_800, 110_950] };
const M = (x: number, y: number, z = 1000): [number, number, number] => [x / GEO.scale[0] + GEO.origin[0], y / GEO.scale[1] + GEO.origin[1], z];
const point = (id: string, x: number, y: number): Handle => ({ id, kind: 'point', from: M(x, y), to: M(x, y) });
const q = (h: Handle) => toControlPoint(h, GEO).q;
const apply = (hs: Handle[], moves: Array<{ id: string; to: [number, number, number] }>) =>
  hs.map((h) => { const m = moves.find((x) => x.id === h.id); return m ? { ...h, to: m.to } : h; });

describe('typed transforms of a selection (Rotate selection…, Move selection…)', () => {
  const square = [point('a', 1000, 0), point('b', 0, 1000), point('c', -1000, 0), point('d', 0, -1000)];
  const all = new Set(['a', 'b', 'c', 'd']);

  it('rotates the targets about the selection centre by the typed angle, counter-clockwise from above, in metres on the ground', () => {
    const out = apply(square, rotateTargets(square, all, 90, { kind: 'centre' }, GEO));
    // a (east) goes north, b (north) goes west: the same square, each corner one step round.
    const want: Record<string, [number, number]> = { a: [0, 1000], b: [-1000, 0], c: [0, -1000], d: [1000, 0] };
    for (const h of out) {
      const [x, y] = q(h);
      expect(Math.abs(x - want[h.id][0]) + Math.abs(y - want[h.id][1])).toBeLessThan(1e-6);
      expect(q(h)[2]).toBe(1000);
    }
  });

  it('the paper\'s Teton turn: 55° keeps every distance between the targets (it is a rigid turn on the ground)', () => {
    const hs = [point('a', 300, 200), point('b', -4000, 1500), point('c', 2500, -3000)];
    const ids = new Set(['a', 'b', 'c']);
    const out = apply(hs, rotateTargets(hs, ids, 55, { kind: 'centre' }, GEO));
    const d = (u: Handle, v: Handle) => Math.hypot(q(u)[0] - q(v)[0], q(u)[1] - q(v)[1]);
    expect(Math.abs(d(out[0], out[1]) - d(hs[0], hs[1]))).toBeLessThan(1e-6);
    expect(Math.abs(d(out[1], out[2]) - d(hs[1], hs[2]))).toBeLessThan(1e-6);
    const [cx, cy] = pivotPoint(hs, ids, { kind: 'centre' }, GEO)!;
    const ang = (h: Handle) => Math.atan2(q(h)[1] - cy, q(h)[0] - cx);
    const turn = ((ang(out[0]) - ang(hs[0])) * 180) / Math.PI;
    expect(Math.abs(((turn + 540) % 360) - 180 - 55)).toBeLessThan(1e-9);
  });

  it('about one of the handles: that handle stays, and only the selection turns', () => {
    const out = apply(square, rotateTargets(square, new Set(['a', 'b']), 180, { kind: 'handle', id: 'a' }, GEO));
    expect(q(out[0])[0]).toBeCloseTo(1000, 6);
    expect(q(out[0])[1]).toBeCloseTo(0, 6);
    expect(q(out[1])[0]).toBeCloseTo(2000, 6); // b mirrored through a
    expect(q(out[1])[1]).toBeCloseTo(-1000, 6);
    expect(out[2]).toEqual(square[2]);
  });

  it('leaves vertical handles out of a turn and moves them only up or down', () => {
    const v: Handle = { id: 'v', kind: 'vertical', from: M(500, 500), to: M(500, 500, 1200) };
    const hs = [...square, v];
    const ids = new Set(['a', 'v']);
    expect(rotateTargets(hs, ids, 30, { kind: 'centre' }, GEO).map((m) => m.id)).toEqual(['a']);
    const moved = apply(hs, moveTargets(hs, ids, [250, -100, 40], GEO));
    expect(q(moved[0])[0]).toBeCloseTo(1250, 6);
    expect(q(moved[0])[1]).toBeCloseTo(-100, 6);
    expect(q(moved[0])[2]).toBe(1040);
    expect(moved[4].to[0]).toBe(v.from[0]);
    expect(moved[4].to[1]).toBe(v.from[1]);
    expect(moved[4].to[2]).toBe(1240);
    expect(moveTargets(hs, ids, [NaN, 0, 0], GEO)).toEqual([]);
    expect(rotateTargets(hs, new Set(['v']), 30, { kind: 'centre' }, GEO)).toEqual([]); // nothing turns
  });

  it('reads a drag out as horizontal distance and Δz', () => {
    expect(dragReadout([0, 0, 100], [300, 400, 50])).toEqual({ distance: 500, dz: -50 });
  });
});
