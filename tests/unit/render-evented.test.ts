// The view's typed emitter (src/render/evented.ts): what TerrainView's on/off stand on (issue #12).
import { afterEach, describe, expect, it, vi } from 'vitest';
import { Evented } from '../../src/render/evented';

interface Events { camerachange: { cause: 'gesture' | 'api' }; gestureend: { viewport: string } }

afterEach(() => { vi.useRealTimers(); });

describe('Evented', () => {
  it('calls the listeners of one type, in the order they were added, with the event', () => {
    const e = new Evented<Events>();
    const heard: string[] = [];
    e.on('camerachange', (ev) => heard.push(`a:${ev.cause}`));
    e.on('camerachange', (ev) => heard.push(`b:${ev.cause}`));
    e.on('gestureend', (ev) => heard.push(`end:${ev.viewport}`));
    e.emit('camerachange', { cause: 'api' });
    expect(heard).toEqual(['a:api', 'b:api']);
    e.emit('gestureend', { viewport: 'map' });
    expect(heard).toEqual(['a:api', 'b:api', 'end:map']);
  });

  it('stops calling a listener after its unsubscribe or off, and after clear', () => {
    const e = new Evented<Events>();
    const a = vi.fn(), b = vi.fn(), c = vi.fn();
    const unsubscribe = e.on('camerachange', a);
    e.on('camerachange', b);
    e.on('gestureend', c);
    unsubscribe();
    e.off('camerachange', b);
    e.emit('camerachange', { cause: 'gesture' });
    expect(a).not.toHaveBeenCalled();
    expect(b).not.toHaveBeenCalled();
    e.clear();
    e.emit('gestureend', { viewport: 'perspective' });
    expect(c).not.toHaveBeenCalled();
  });

  it('lets a listener unsubscribe itself while the event is emitted, without skipping the next one', () => {
    const e = new Evented<Events>();
    const heard: string[] = [];
    const off = e.on('camerachange', () => { heard.push('once'); off(); });
    e.on('camerachange', () => heard.push('always'));
    e.emit('camerachange', { cause: 'api' });
    e.emit('camerachange', { cause: 'api' });
    expect(heard).toEqual(['once', 'always', 'always']);
  });

  it('a listener that throws does not keep the others from hearing the event; the error is rethrown later', () => {
    vi.useFakeTimers();
    const e = new Evented<Events>();
    const after = vi.fn();
    e.on('camerachange', () => { throw new Error('listener failed'); });
    e.on('camerachange', after);
    expect(() => e.emit('camerachange', { cause: 'api' })).not.toThrow();
    expect(after).toHaveBeenCalledOnce();
    expect(() => vi.runAllTimers()).toThrow('listener failed');
  });
});
