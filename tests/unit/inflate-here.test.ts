// inflateBlocksHere (src/node/codecs.ts): the CLI's in-memory export inflates its DEM's blocks on its own thread while
// its workers and the kernel's compilation take the other cores (issue #11); otherwise blocks go to libuv's
// threadpool. Either way the DEM read is the same, cell for cell.
import './readers/worker-shim';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { readFileSync } from 'node:fs';

const zlibCalls = vi.hoisted(() => ({ inflate: 0, inflateSync: 0 }));
vi.mock('node:zlib', async (importOriginal) => {
  const z = await importOriginal<typeof import('node:zlib')>();
  return {
    ...z,
    inflate: (...a: Parameters<typeof z.inflate>) => { zlibCalls.inflate++; return z.inflate(...a); },
    inflateSync: (...a: Parameters<typeof z.inflateSync>) => { zlibCalls.inflateSync++; return z.inflateSync(...a); },
  };
});

const { inflateBlocksHere, registerNodeDecoders } = await import('../../src/node/codecs');
const { readDem } = await import('../../src/core/readers');

// Int16 Deflate tiles (predictor 2), real data.
const RAINIER = new Uint8Array(readFileSync(new URL('../../../shared/data/test/rainier_srtm3_deflate.tif', import.meta.url)));

async function readCounting(here: boolean): Promise<{ z: Float32Array; calls: typeof zlibCalls }> {
  zlibCalls.inflate = 0; zlibCalls.inflateSync = 0;
  inflateBlocksHere(here);
  const dem = await readDem(RAINIER, { name: 'rainier.tif' });
  return { z: dem.elevations, calls: { ...zlibCalls } };
}

afterEach(() => inflateBlocksHere(false));

describe('inflateBlocksHere', () => {
  it('inflates every block on this thread when on, on the threadpool when off, with the same elevations', async () => {
    registerNodeDecoders();
    const pool = await readCounting(false);
    expect(pool.calls.inflate).toBeGreaterThan(1);
    expect(pool.calls.inflateSync).toBe(0);
    const here = await readCounting(true);
    expect(here.calls.inflate).toBe(0);
    expect(here.calls.inflateSync).toBe(pool.calls.inflate);
    expect(Buffer.from(here.z.buffer).equals(Buffer.from(pool.z.buffer))).toBe(true);
  });
});
