// The glyph positions (p + d(p) of every handle, a full evaluation with Prevent folds) follow the store at most once
// per animation frame: a drag or a slider dispatches many changes per frame (review of issue #9, item 1).
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { Dem, Georef } from '../../src/core/dem';
import type { Handle } from '../../src/core/handle';
import type { HandleGlyph, TerrainView } from '../../src/render/contract';
import { createStore } from '../../src/ui/store';
import { connectView } from '../../src/ui/view-sync';
import * as placement from '../../src/core/handle-placement';

const utm: Georef = { transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea' };
const dem: Dem = { name: 'flat', width: 200, height: 200, elevations: new Float32Array(200 * 200).fill(1000), georef: utm, nodata: null, dtype: 'float32', notices: [] };

let frames: Array<() => void> = [];
const runFrame = () => { const f = frames; frames = []; for (const cb of f) cb(); };

beforeEach(() => {
  frames = [];
  vi.stubGlobal('requestAnimationFrame', (cb: () => void) => { frames.push(cb); return frames.length; });
});
afterEach(() => { vi.unstubAllGlobals(); vi.restoreAllMocks(); });

function fakeView(glyphs: HandleGlyph[][], steps: () => number | null = () => null): TerrainView {
  const noop = () => {};
  return new Proxy({
    setHandles: (g: readonly HandleGlyph[]) => { glyphs.push([...g]); },
    setDeformation: async () => {},
    foldOver: () => ({ area: 0, fraction: 0, steps: steps() }),
    getCamera: () => ({}),
  } as Record<string, unknown>, { get: (t, k: string) => (k in t ? t[k] : noop) }) as unknown as TerrainView;
}

describe('connectView', () => {
  it('recomputes the glyphs once per frame however many moves a drag dispatches, with Prevent folds', async () => {
    const store = createStore();
    const glyphs: HandleGlyph[][] = [];
    const sync = connectView(store, fakeView(glyphs));
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1 });
    store.dispatch({ type: 'setParams', params: { ...store.getState().params, preventFolds: true } } as never);
    const handles: Handle[] = Array.from({ length: 40 }, (_, i) => ({ id: `h${i}`, kind: 'point', from: [500300 + 130 * i, 4097000, 1000], to: [500300 + 130 * i, 4097100, 1000] }));
    store.dispatch({ type: 'setHandles', handles } as never);
    runFrame();
    await sync.settled();
    expect(glyphs.length).toBe(1);
    const spy = vi.spyOn(placement, 'deformedControlPoints');
    // One frame of a drag: 20 moves (and selection changes) before the browser draws.
    for (let k = 1; k <= 20; k++) {
      store.dispatch({ type: 'moveHandles', moves: [{ id: 'h3', to: [500300 + 390, 4097100 + 10 * k, 1000] }] });
      store.dispatch({ type: 'select', ids: k % 2 ? ['h3'] : [] });
    }
    expect(glyphs.length).toBe(1);
    const settled = sync.settled();
    runFrame();
    await settled;
    expect(glyphs.length).toBe(2);
    expect(spy).toHaveBeenCalledTimes(1);
    // And the glyphs shown are those of the last state.
    const g3 = glyphs[1].find((g) => g.id === 'h3')!;
    expect(g3.q[1]).toBeCloseTo(glyphs[0].find((g) => g.id === 'h3')!.q[1] + 200, 6);
    expect(glyphs[1].find((g) => g.id === 'h3')!.selected).toBe(false);
  });

  it('places the glyphs with the step count the GPU took, which can exceed the estimate (Prevent folds)', async () => {
    const store = createStore();
    let gpuSteps: number | null = 12;
    const glyphs: HandleGlyph[][] = [];
    const sync = connectView(store, fakeView(glyphs, () => gpuSteps));
    store.dispatch({ type: 'demLoaded', fullDem: dem, dem, level: 0, levelCount: 1 });
    store.dispatch({ type: 'setParams', params: { ...store.getState().params, preventFolds: true } } as never);
    const spy = vi.spyOn(placement, 'deformedControlPoints');
    store.dispatch({ type: 'setHandles', handles: [{ id: 'a', kind: 'point', from: [500300, 4097000, 1000], to: [500900, 4097000, 1000] },
      { id: 'b', kind: 'point', from: [501000, 4097000, 1000], to: [500400, 4097000, 1000] }] } as never);
    for (let k = 0; k < 4; k++) { runFrame(); await Promise.resolve(); }
    await sync.settled();
    runFrame();
    await sync.settled();
    expect(store.getState().foldOver?.steps).toBe(12);
    expect(spy.mock.calls.at(-1)?.[2]).toBe(12);
    // The next deformation took more steps: the glyphs follow.
    gpuSteps = 24;
    store.dispatch({ type: 'moveHandles', moves: [{ id: 'a', to: [500950, 4097000, 1000] }] });
    for (let k = 0; k < 4; k++) { runFrame(); await Promise.resolve(); }
    await sync.settled();
    runFrame();
    await sync.settled();
    expect(spy.mock.calls.at(-1)?.[2]).toBe(24);
  });
});
