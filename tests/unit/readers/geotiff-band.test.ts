// The first band of a GeoTIFF read block by block (src/core/readers/geotiff-band.ts, issue #11): the same metres,
// cell for cell, as geotiff.js's readRasters converted by toMetres, for every layout, without readRasters' per-cell
// copy where the blocks can be viewed as they are.
import './worker-shim';
import { describe, expect, it, vi } from 'vitest';
import { deflateSync } from 'node:zlib';
import { fromArrayBuffer, writeArrayBuffer, type GeoTIFFImage } from 'geotiff';
import { readFirstBand, toMetres, type BandLayout } from '../../../src/core/readers/geotiff-band';
import { readDem } from '../../../src/core/readers';
import { writeGeoTiff } from '../../../src/core/export/geotiff-writer';
import { tiledTiff } from './tiff-builder';

async function open(bytes: Uint8Array): Promise<GeoTIFFImage> {
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  return (await fromArrayBuffer(ab)).getImage(0);
}

function layoutOf(image: GeoTIFFImage): BandLayout {
  const bits = image.getBitsPerSample(0), fmt = image.getSampleFormat(0);
  const kind = fmt === 1 ? 'uint' : fmt === 2 ? 'int' : 'float';
  const planar = Number(image.getFileDirectory().getValue('PlanarConfiguration') ?? 1);
  return {
    width: image.getWidth(), height: image.getHeight(), dtype: `${kind}${bits}`, bytesPerSample: bits / 8,
    samplesPerBlockCell: planar === 2 ? 1 : image.getSamplesPerPixel(),
  };
}

/** readFirstBand against readRasters + toMetres, bit for bit (NaN and −0 included), for a few nodata and scales. */
async function expectSameAsReadRasters(bytes: Uint8Array, nodatas: (number | null)[]): Promise<Float32Array> {
  const image = await open(bytes);
  const raw = (await image.readRasters({ samples: [0] }))[0] as Float32Array;
  let first: Float32Array | null = null;
  for (const nd of nodatas) {
    for (const scale of [1, 0.3048]) {
      const want = toMetres(raw.slice(), nd, scale);
      const got = await readFirstBand(await open(bytes), layoutOf(image), nd, scale);
      expect(got.length).toBe(want.length);
      const diff = Array.from(got).findIndex((v, i) => !Object.is(v, want[i]));
      expect(diff, `first differing cell (nodata ${nd}, scale ${scale})`).toBe(-1);
      first ??= got;
    }
  }
  return first!;
}

/** A tiled TIFF of `w` × `h` cells in `tw` × `th` tiles (partial tiles at the right and bottom edges), each tile
 *  holding `value(col, row)` of its cells in the array type `T`, Deflate or uncompressed. */
function tiles<T extends Int16Array | Uint8Array | Int32Array | Float32Array | Uint16Array>(
  Ctor: new (n: number) => T, bits: number, sampleFormat: number, w: number, h: number, tw: number, th: number,
  value: (c: number, r: number) => number, compression = 8,
): Uint8Array {
  const blobs: Uint8Array[] = [];
  for (let ty = 0; ty * th < h; ty++) {
    for (let tx = 0; tx * tw < w; tx++) {
      const t = new Ctor(tw * th);
      for (let r = 0; r < th; r++) for (let c = 0; c < tw; c++) t[r * tw + c] = value(tx * tw + c, ty * th + r);
      const raw = new Uint8Array(t.buffer);
      blobs.push(compression === 8 ? deflateSync(raw) : raw);
    }
  }
  return tiledTiff({ width: w, height: h, tileWidth: tw, tileHeight: th, bitsPerSample: bits, sampleFormat, compression, blobs, tiles: blobs.map((_, i) => i) });
}

describe('readFirstBand', () => {
  it('gives readRasters\' values for tiles of each integer and float type, with partial edge tiles', async () => {
    const f = (c: number, r: number) => ((c * 31 + r * 17) % 251) - 60;
    const z = await expectSameAsReadRasters(tiles(Int16Array, 16, 2, 37, 29, 16, 8, f), [null, -60, 3]);
    expect(z[36 + 28 * 37]).toBe(f(36, 28));
    await expectSameAsReadRasters(tiles(Uint8Array, 8, 1, 21, 19, 16, 16, (c, r) => (c * 7 + r) & 255, 1), [null, 0]);
    await expectSameAsReadRasters(tiles(Uint16Array, 16, 1, 20, 20, 16, 16, (c, r) => c * 1000 + r), [null, 1000]);
    await expectSameAsReadRasters(tiles(Int32Array, 32, 2, 33, 17, 16, 16, (c, r) => (c - 10) * 100_000 + r), [null, 100_000]);
    await expectSameAsReadRasters(tiles(Float32Array, 32, 3, 18, 35, 16, 16, (c, r) => (c === r ? NaN : c * 0.1 - r * 1e5)), [null, Math.fround(-99_999.9)]);
  });

  it('gives readRasters\' values for strips (a short last strip) of separate bands, Deflate with the float predictor', async () => {
    // 65 rows of 1000 cells per strip (the writer's 256 KiB), so the third strip holds one row.
    const W = 1000, H = 131;
    const bands = [0, 1, 2].map((b) => new Float32Array(W * H).map((_, i) => (i % 11 === b ? NaN : i * 0.25 - b * 1e4)));
    const bytes = writeGeoTiff({
      width: W, height: H, bands, nodata: -9999,
      georef: { transform: [0, 1, 0, H, 0, -1], epsg: 32632, geographic: false, unit: 'metre', wkt: null, rasterType: 'PixelIsArea' },
    });
    expect((await open(bytes)).getTileHeight()).toBeLessThan(H);
    const z = await expectSameAsReadRasters(bytes, [null, -9999]);
    expect(z[W * H - 2]).toBe(bands[0][W * H - 2]); // in the one-row strip
  });

  it('views the decoded blocks directly: readRasters is only asked (for its decoder) on an empty window', async () => {
    const bytes = tiles(Int16Array, 16, 2, 40, 40, 16, 16, (c, r) => c - r);
    const image = await open(bytes);
    const spy = vi.spyOn(image, 'readRasters');
    await readFirstBand(image, layoutOf(image), null, 1);
    expect(spy.mock.calls.map((c) => c[0]?.window)).toEqual([[0, 0, 0, 0]]);
  });

  it('leaves a big-endian file to readRasters, with the same result', async () => {
    const values = new Int16Array(37 * 23).map((_, i) => ((i * 37) % 3000) - 100);
    const bytes = new Uint8Array(writeArrayBuffer(values, { width: 37, height: 23, BitsPerSample: [16], SampleFormat: [2] }) as ArrayBuffer);
    const image = await open(bytes);
    expect(image.littleEndian).toBe(false);
    const spy = vi.spyOn(image, 'readRasters');
    await readFirstBand(image, layoutOf(image), -100, 1);
    expect(spy.mock.calls.some((c) => c[0]?.window === undefined)).toBe(true);
    await expectSameAsReadRasters(bytes, [null, -100]);
  });

  it('still says a file is truncated when a block decodes to fewer cells than its size', async () => {
    const full = new Uint8Array(new Int16Array(16 * 16).fill(7).buffer);
    const bytes = tiledTiff({
      width: 16, height: 16, tileWidth: 16, tileHeight: 16, bitsPerSample: 16, compression: 8,
      blobs: [deflateSync(full.subarray(0, 100))], tiles: [0],
    });
    await expect(readDem(bytes, { name: 'short.tif' })).rejects.toThrow(/^short\.tif is truncated or corrupt/);
  });
});
