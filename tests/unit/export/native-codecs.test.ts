/**
 * Native Deflate (src/node/codecs.ts) and the GeoTIFF writer's injectable compressor: the CLI writes with node:zlib,
 * strips in parallel, and reads Deflate GeoTIFFs with node:zlib; the values are those of the JavaScript codecs.
 */
import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { deflateSync } from 'node:zlib';
// helpers first: it prepares geotiff.js for Vitest's worker threads before the readers load it.
import { DATA, readGeoTiff, syntheticDem, UTM30 } from './helpers';
import { getDecoder } from 'geotiff';
import { writeGeoTiff, writeGeoTiffAsync } from '../../../src/core/export/geotiff-writer';
import { fflateDeflate, type Deflate } from '../../../src/core/export/compressor';
import { exportBytes, exportBytesAsync } from '../../../src/core/pipeline';
import { modelSpaceFor } from '../../../src/core/model-space';
import { readDem } from '../../../src/core/readers/index';
import { DemError, type Dem } from '../../../src/core/dem';
import { blockBytes, inflateBlock, inflateBlockAsync, nodeDeflate, nodeDeflateAsync, registerNodeDecoders } from '../../../src/node/codecs';

// 300 columns: 218 rows per 256 KiB strip, so 1000 rows are 5 strips a band, the last one short.
const W = 300, H = 1000;
const band = (k: number) => Float32Array.from({ length: W * H }, (_, i) => (i % 97 === k ? NaN : Math.sin(i * 0.013 + k) * 800 + 1200 + (i % W) * 0.1));
const OPTS = { width: W, height: H, bands: [band(0), band(1), band(2)], georef: UTM30, nodata: -3.4028234663852886e38, description: ['a', 'b', 'c'] };
const STRIPS = 15;

/** Bit for bit (NaN included); toEqual is far too slow on millions of cells. */
const bits = (a: Float32Array) => Buffer.from(a.buffer, a.byteOffset, a.byteLength);
const sameBands = (a: Float32Array[], b: Float32Array[]) => a.length === b.length && a.every((x, i) => bits(x).equals(bits(b[i])));

async function bandsOf(bytes: Uint8Array): Promise<Float32Array[]> {
  const img = await (await readGeoTiff(bytes)).getImage();
  const r = (await img.readRasters({ interleave: false })) as unknown as Float32Array[];
  return Array.from({ length: img.getSamplesPerPixel() }, (_, b) => r[b]);
}

describe('the GeoTIFF writer\'s compressor', () => {
  it('compresses every strip with the injected Deflate at the asked level; fflate by default', async () => {
    const calls: number[] = [];
    const spy: Deflate = (data, level) => { calls.push(level); return fflateDeflate(data, level); };
    const spied = writeGeoTiff({ ...OPTS, level: 4, deflate: spy });
    expect(calls).toEqual(new Array(STRIPS).fill(4));
    expect(Buffer.from(spied).equals(Buffer.from(writeGeoTiff({ ...OPTS, level: 4 })))).toBe(true);
  });

  it('with node:zlib writes other bytes that decode to the same values', async () => {
    const js = writeGeoTiff(OPTS), native = writeGeoTiff({ ...OPTS, deflate: nodeDeflate });
    expect(Buffer.from(native).equals(Buffer.from(js))).toBe(false);
    const [a, b] = [await bandsOf(js), await bandsOf(native)];
    expect(sameBands(a, b)).toBe(true);
    // NaN written as the declared nodata, as with fflate.
    expect(b[0][0]).toBe(Math.fround(OPTS.nodata));
  });

  it('compresses strips concurrently, finishing in any order, into the same file as one at a time', async () => {
    let inFlight = 0, most = 0, k = 0;
    // Each strip finishes after a pseudo-random delay; its input must not change while it is compressed.
    const slow = (concurrency: number) => writeGeoTiffAsync(OPTS, async (data, level) => {
      const copy = data.slice();
      most = Math.max(most, ++inFlight);
      await new Promise((r) => setTimeout(r, (k++ * 7) % 5));
      expect(Buffer.from(data).equals(Buffer.from(copy))).toBe(true);
      inFlight--;
      return nodeDeflate(data, level);
    }, concurrency);
    const sequential = writeGeoTiff({ ...OPTS, deflate: nodeDeflate });
    for (const c of [1, 4, 64]) {
      most = 0;
      expect(Buffer.from(await slow(c)).equals(Buffer.from(sequential)), `concurrency ${c}`).toBe(true);
      expect(most).toBe(Math.min(c, STRIPS));
    }
    // node:zlib on the threadpool gives the same streams as on this thread.
    expect(Buffer.from(await writeGeoTiffAsync(OPTS, nodeDeflateAsync)).equals(Buffer.from(sequential))).toBe(true);
  });

  it('exportBytesAsync (the CLI\'s) is exportBytes with the same compressor, byte for byte, for both GeoTIFF formats', async () => {
    const dem: Dem = syntheticDem(W, 400, (c, r) => 1000 + 3 * c - 2 * r + (c * r) % 17);
    const n = dem.width * dem.height;
    const displacement = { width: dem.width, height: dem.height, dx: new Float32Array(n).fill(12.5), dy: new Float32Array(n).map((_, i) => i % 50), dz: new Float32Array(n).fill(-3) };
    const input = { dem, displacement, modelSpace: modelSpaceFor(dem) };
    for (const format of ['displacement', 'dem'] as const) {
      const sync = exportBytes(format, input, nodeDeflate);
      expect(Buffer.from(await exportBytesAsync(format, input, nodeDeflateAsync)).equals(Buffer.from(sync)), format).toBe(true);
      expect(sameBands(await bandsOf(sync), await bandsOf(exportBytes(format, input))), format).toBe(true);
    }
  });
});

describe('native inflate of GeoTIFF blocks', () => {
  const pattern = Uint8Array.from({ length: 1 << 20 }, (_, i) => (i * 31 + (i >> 9)) & 0xff);

  it('never inflates a block beyond its cells: a stream that holds more gives the block\'s first bytes', async () => {
    const big = new Uint8Array(64 << 20);
    big.set(pattern);
    const z = deflateSync(big); // 64 MiB in well under 1 MiB
    expect(z.length).toBeLessThan(1 << 20);
    for (const out of [inflateBlock(z, pattern.length), await inflateBlockAsync(z, pattern.length)]) {
      expect(out.length).toBe(pattern.length);
      expect(Buffer.from(out).equals(Buffer.from(pattern))).toBe(true);
    }
    // A block of int16 256² tiles holds 128 KiB; of a float32 strip of 64 rows × 300, 75 KiB.
    expect(blockBytes({ tileWidth: 256, tileHeight: 256, bitsPerSample: [16], planarConfiguration: 1 })).toBe(128 << 10);
    expect(blockBytes({ tileWidth: 300, tileHeight: 64, bitsPerSample: [32, 32, 32], planarConfiguration: 2 })).toBe(300 * 64 * 4);
    expect(blockBytes({ tileWidth: 300, tileHeight: 64, bitsPerSample: [32, 32, 32], planarConfiguration: 1 })).toBe(300 * 64 * 12);
  });

  it('refuses a corrupt or cut-short stream, as geotiff.js\'s own inflate does', async () => {
    const z = deflateSync(pattern);
    const bad = Buffer.from(z); bad[bad.length - 1] ^= 1; // Adler-32
    expect(() => inflateBlock(bad, pattern.length)).toThrow(/data check/);
    expect(() => inflateBlock(z.subarray(0, z.length >> 1), pattern.length)).toThrow(/unexpected end/);
    await expect(inflateBlockAsync(Buffer.from([0x78, 0x01, 0xff, 0xff]), 100)).rejects.toThrow();
  });
});

describe('registerNodeDecoders', () => {
  // GDAL-written Deflate files with integer predictor 2, tiles and strips, and Berann's own float32 predictor 3.
  const files = ['samples/fuji_srtm1_cog.tif', 'samples/frontrange_srtmgl3.tif', 'test/rainier_srtm3_deflate.tif', 'test/eudem_subset_N2000000E4000000_epsg3035.tif'];
  const own = writeGeoTiff({ ...OPTS, bands: [OPTS.bands[0]] });
  // A strip that inflates to far more than its cells: the values are the first block's, with either decoder.
  const padded = writeGeoTiff({ ...OPTS, bands: [OPTS.bands[1]], deflate: (d, l) => nodeDeflate(Buffer.concat([d, new Uint8Array(4 << 20)]), l) });
  const broken = writeGeoTiff({ ...OPTS, bands: [OPTS.bands[2]], deflate: (d, l) => { const z = nodeDeflate(d, l); z[z.length >> 1] ^= 0x55; z[(z.length >> 1) + 1] ^= 0xaa; return z; } });
  const inputs = (): Array<[string, Uint8Array]> => [
    ...files.map((f): [string, Uint8Array] => [f.split('/')[1], new Uint8Array(readFileSync(DATA(f)))]), ['own.tif', own], ['padded.tif', padded],
  ];
  const params = { tileWidth: 16, tileHeight: 16, bitsPerSample: 16, planarConfiguration: 1, predictor: 1 };

  // Floating-point predictor blocks: float32 one plane, three interleaved float32 samples, float64 and float16, full
  // blocks and a last strip shorter than the others.
  const predicted = [
    { tileWidth: 37, tileHeight: 11, bitsPerSample: [32], planarConfiguration: 2, rows: 11 },
    { tileWidth: 37, tileHeight: 11, bitsPerSample: [32, 32, 32], planarConfiguration: 1, rows: 11 },
    { tileWidth: 29, tileHeight: 8, bitsPerSample: [64], planarConfiguration: 1, rows: 5 },
    { tileWidth: 29, tileHeight: 8, bitsPerSample: [16, 16], planarConfiguration: 1, rows: 8 },
  ];
  const block = (q: (typeof predicted)[number], seed: number) =>
    deflateSync(Uint8Array.from({ length: q.tileWidth * q.rows * q.bitsPerSample.reduce((a, b) => a + b, 0) / 8 }, (_, i) => (i * 2654435761 + seed) >>> 24));
  const decodeAll = async () => Promise.all(predicted.map(async (q, k) => {
    const d = await getDecoder(8, { ...q, predictor: 3 });
    return new Uint8Array(await d.decode(new Uint8Array(block(q, k)).buffer));
  }));

  it('reads every Deflate GeoTIFF to exactly the values geotiff.js\'s JavaScript inflate gives, with node:zlib', async () => {
    expect((await getDecoder(8, params)).constructor.name).not.toBe('NodeDeflateDecoder');
    const jsPredicted = await decodeAll();
    const js = new Map<string, Dem>();
    for (const [name, bytes] of inputs()) js.set(name, await readDem(bytes, { name }));
    const jsError = await readDem(broken, { name: 'broken.tif' }).catch((e: unknown) => e);
    registerNodeDecoders();
    for (const c of [8, 32946]) expect((await getDecoder(c, params)).constructor.name).toBe('NodeDeflateDecoder');
    const nativePredicted = await decodeAll();
    nativePredicted.forEach((b, k) => expect(Buffer.from(b).equals(Buffer.from(jsPredicted[k])), `predictor 3 case ${k}`).toBe(true));
    for (const [name, bytes] of inputs()) {
      const native = await readDem(bytes, { name });
      expect(bits(native.elevations).equals(bits(js.get(name)!.elevations)), name).toBe(true);
      expect([native.width, native.height, native.georef]).toEqual([js.get(name)!.width, js.get(name)!.height, js.get(name)!.georef]);
    }
    // A corrupt strip is a DemError naming the file, before and after.
    const nativeError = await readDem(broken, { name: 'broken.tif' }).catch((e: unknown) => e);
    for (const e of [jsError, nativeError]) {
      expect(e).toBeInstanceOf(DemError);
      expect((e as Error).message).toMatch(/^broken\.tif is corrupt/);
    }
  });

  it('leaves LZW to geotiff.js', async () => {
    registerNodeDecoders();
    expect((await getDecoder(5, params)).constructor.name).not.toBe('NodeDeflateDecoder');
    const lzw = await readDem(new Uint8Array(readFileSync(DATA('test/everest_srtm3_lzw.tif'))), { name: 'everest.tif' });
    expect(lzw.width).toBe(1201);
  });
});
