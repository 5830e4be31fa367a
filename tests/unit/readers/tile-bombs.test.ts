/** Tile bombs and other files that would keep the reader busy for minutes: refused at once, in one sentence. */
import './worker-shim';
import { describe, expect, it } from 'vitest';
import { deflateSync } from 'node:zlib';
import { readDem } from '../../../src/core/readers';
import { DemError } from '../../../src/core/dem';
import { tiledTiff } from './tiff-builder';

async function refusal(bytes: Uint8Array, name: string): Promise<{ message: string; ms: number }> {
  const t0 = performance.now();
  const err = await readDem(bytes, { name }).then(() => null, (e: unknown) => e);
  const ms = performance.now() - t0;
  expect(err, `${name} should be refused`).toBeInstanceOf(DemError);
  return { message: (err as DemError).message, ms };
}

describe('tile bombs', () => {
  it('refuses the 33 KB bomb (20,000² cells, 25 Deflate tiles all pointing at one tile) at once, but reads sparse tiles', async () => {
    const tile = deflateSync(new Uint8Array(4000 * 4000 * 2), { level: 9 }); // one 4000² int16 tile of zeros
    const bomb = tiledTiff({
      width: 20_000, height: 20_000, tileWidth: 4000, tileHeight: 4000, bitsPerSample: 16, compression: 8,
      blobs: [tile], tiles: new Array(25).fill(0),
    });
    expect(bomb.length).toBeLessThan(40_000);
    const { message, ms } = await refusal(bomb, 'bomb.tif');
    expect(message).toMatch(/^bomb\.tif is corrupt or deliberately malformed: its data blocks 1 and 2 point at the same bytes of the file/);
    // Was 22 s of decoding; the bound only guards against a hang, the refusal above is the check.
    expect(ms).toBeLessThan(1000);

    // GDAL's sparse files write empty tiles as offset 0 with no bytes, many times over: those are not shared data.
    const values = new Int16Array(16).map((_, i) => 100 + i);
    const sparse = tiledTiff({
      width: 8, height: 8, tileWidth: 4, tileHeight: 4, bitsPerSample: 16, compression: 8,
      blobs: [deflateSync(new Uint8Array(values.buffer)), deflateSync(new Uint8Array(values.buffer))], tiles: [0, -1, -1, 1],
    });
    const dem = await readDem(sparse, { name: 'sparse.tif' });
    expect([dem.width, dem.height]).toEqual([8, 8]);
    expect(dem.elevations[0]).toBe(100);
    expect(dem.elevations[4]).toBe(0); // a sparse tile reads as 0 when no nodata value is declared
    expect(dem.elevations[8 * 7 + 7]).toBe(115);
  });

  it('refuses blocks that overlap without starting at the same byte', async () => {
    const tile = deflateSync(new Uint8Array(64 * 64 * 2));
    const b = tiledTiff({
      width: 128, height: 64, tileWidth: 64, tileHeight: 64, bitsPerSample: 16, compression: 8,
      blobs: [tile], tiles: [0, 0],
    });
    // Move the second tile's offset one byte into the first one.
    const dv = new DataView(b.buffer);
    const offsetsAt = 8 + 2 + 12 * 12 + 4;
    dv.setUint32(offsetsAt + 4, dv.getUint32(offsetsAt, true) + 1, true);
    dv.setUint32(offsetsAt + 4 * 2 + 4, tile.length - 1, true);
    const { message } = await refusal(b, 'overlap.tif');
    expect(message).toMatch(/^overlap\.tif .*data blocks 1 and 2 point at the same bytes/);
  });

  it('bounds the decoding work: 40,000² cells in 100 distinct Deflate tiles (1.6 MB) is refused before decoding', async () => {
    const tile = deflateSync(new Uint8Array(4000 * 4000), { level: 9 });
    const tiles = Array.from({ length: 100 }, (_, i) => i);
    const b = tiledTiff({
      width: 40_000, height: 40_000, tileWidth: 4000, tileHeight: 4000, bitsPerSample: 8, sampleFormat: 1, compression: 8,
      blobs: tiles.map(() => tile), tiles,
    });
    expect(b.length).toBeLessThan(2_000_000);
    const { message, ms } = await refusal(b, 'huge.tif');
    expect(message).toMatch(/^huge\.tif: reading it at 4,096 × 4,096 cells would decode 1,600,000,000 cells, more than Berann's limit of 1,073,741,824; add overviews/);
    expect(ms).toBeLessThan(1000); // was over a minute of inflating
  });
});

describe('web pages given as a DEM', () => {
  it('says that an HTML file is a web page, not a DEM', async () => {
    const page = new TextEncoder().encode('\ufeff\n<!DOCTYPE html>\n<html lang="en"><head><title>Download</title></head><body>Click here</body></html>');
    const { message } = await refusal(page, 'srtm_38_03.tif');
    expect(message).toBe('srtm_38_03.tif is a web page (HTML), not a DEM; it was probably saved from a download page. Download the DEM file itself.');
  });
});
