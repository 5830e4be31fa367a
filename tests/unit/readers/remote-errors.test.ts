/**
 * A remote DEM that cannot be fetched says why, one sentence per cause (issue #12, item 8): offline; a host that
 * answers but sends no CORS header (a no-cors probe gets an opaque answer); a host that does not answer. Fetch reports
 * all three as the same TypeError, so the page's fetch is played here by a stub.
 */
import { afterEach, describe, expect, it, vi } from 'vitest';
import { readGeoTiffUrl } from '../../../src/core/readers/index';

const g = globalThis as unknown as { document?: unknown; navigator?: { onLine?: boolean } };
const realNavigator = Object.getOwnPropertyDescriptor(globalThis, 'navigator');

afterEach(() => {
  vi.unstubAllGlobals();
  delete g.document;
  if (realNavigator) Object.defineProperty(globalThis, 'navigator', realNavigator);
});

/** fetch: every CORS request fails as browsers fail them; a no-cors one gets an opaque answer when `answers`. */
function stubFetch(answers: boolean) {
  const calls: string[] = [];
  vi.stubGlobal('fetch', async (_url: string, init: RequestInit = {}) => {
    calls.push(init.mode ?? 'cors');
    if (init.mode === 'no-cors' && answers) return new Response(null, { status: 200 });
    throw new TypeError('Failed to fetch');
  });
  return calls;
}

const read = () => readGeoTiffUrl('https://dem.example.org/cogs/dem.tif', { name: 'dem.tif' });

describe('why a remote DEM could not be fetched', () => {
  it('a host that answers without a CORS header: says so, and what to do', async () => {
    g.document = {}; // a page: the no-cors probe exists there
    const calls = stubFetch(true);
    await expect(read()).rejects.toThrow(/^dem\.example\.org answered, but does not let other web sites read dem\.tif \(it sends no CORS header\): download the file/);
    expect(calls).toContain('no-cors');
  });

  it('a host that does not answer at all', async () => {
    g.document = {};
    stubFetch(false);
    await expect(read()).rejects.toThrow(/^dem\.tif could not be fetched: dem\.example\.org did not answer\. Check the address and your connection\.$/);
  });

  it('offline: its own sentence, and no probe', async () => {
    Object.defineProperty(globalThis, 'navigator', { value: { onLine: false }, configurable: true });
    const calls = stubFetch(true);
    await expect(read()).rejects.toThrow(/^You are offline: dem\.tif on dem\.example\.org can be read once the connection is back\.$/);
    expect(calls).not.toContain('no-cors');
  });
});
