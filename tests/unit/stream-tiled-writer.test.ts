import { describe, it, expect } from 'vitest';
import { deflateSync } from 'node:zlib';
// helpers first: it prepares geotiff.js for Vitest's worker threads.
import { readGeoTiff, UTM30 } from './export/helpers';
import { MemorySink, needsBigTiff, TiledGeoTiffWriter } from '../../src/core/export/tiled-writer';
import { EXPORT_NODATA } from '../../src/core/export/nodata';

/** Writes `bands` (w × h each) in tiles of `ts`, tile row by tile row as a streamed export does. */
function writeTiled(w: number, h: number, bands: Float32Array[], ts: number, bigTiff: boolean | 'auto' = 'auto', deflate = true) {
  const sink = new MemorySink();
  const writer = new TiledGeoTiffWriter({
    width: w, height: h, bands: bands.length, georef: UTM30, tileSize: ts, bigTiff, compression: deflate ? 'deflate' : 'none',
    description: bands.map((_, b) => `band ${b}`), unit: 'metre',
  }, sink);
  for (let tr = 0; tr < writer.tilesDown; tr++) {
    for (let b = 0; b < bands.length; b++) {
      for (let tc = 0; tc < writer.tilesAcross; tc++) writer.writeTile(b, tr, tc, bands[b].subarray(tr * ts * w), tr * ts);
    }
  }
  writer.finish();
  return { bytes: sink.bytes(), writer };
}

async function readBack(bytes: Uint8Array) {
  const img = await (await readGeoTiff(bytes)).getImage();
  const bands = (await img.readRasters({ interleave: false })) as unknown as Float32Array[];
  return { img, bands: Array.from({ length: img.getSamplesPerPixel() }, (_, b) => bands[b]) };
}

const w = 53, h = 37; // partial tiles on both edges
const band = (k: number) => Float32Array.from({ length: w * h }, (_, i) => Math.sin(i * 0.37 + k) * 1000 + k);

describe('TiledGeoTiffWriter', () => {
  for (const deflate of [true, false]) {
    it(`writes tiles geotiff.js reads back exactly, partial edge tiles included (${deflate ? 'deflate' : 'none'})`, async () => {
      const bands = [band(0), band(1), band(2)];
      const { bytes, writer } = writeTiled(w, h, bands, 16, 'auto', deflate);
      expect(writer.bigTiff).toBe(false);
      expect([bytes[0], bytes[1], bytes[2], bytes[3]]).toEqual([0x49, 0x49, 42, 0]);
      const { img, bands: back } = await readBack(bytes);
      expect([img.getWidth(), img.getHeight(), img.getSamplesPerPixel(), img.getTileWidth(), img.getTileHeight()]).toEqual([w, h, 3, 16, 16]);
      expect(img.getFileDirectory().getValue('Compression')).toBe(deflate ? 8 : 1);
      if (deflate) expect(await img.getFileDirectory().loadValue('Predictor')).toBe(3);
      for (let b = 0; b < 3; b++) expect(back[b]).toEqual(bands[b]);
      expect(img.getBoundingBox()).toEqual([500000, 4100000 - 30 * h, 500000 + 30 * w, 4100000]);
      // No NaN written: no nodata declared.
      expect(await img.getGDALNoData()).toBeNull();
      expect(await img.getGDALMetadata(1)).toMatchObject({ DESCRIPTION: 'band 1', UNITTYPE: 'metre' });
    });
  }

  it('writes NaN as −FLT_MAX and declares it as nodata only then', async () => {
    const z = band(0);
    z[5] = NaN; z[w * h - 1] = NaN;
    const { bytes, writer } = writeTiled(w, h, [z], 32);
    expect(writer.hasNoData).toBe(true);
    const { img, bands: [back] } = await readBack(bytes);
    expect(await img.getGDALNoData()).toBe(EXPORT_NODATA);
    expect(back[5]).toBe(Math.fround(EXPORT_NODATA));
    expect(back[w * h - 1]).toBe(Math.fround(EXPORT_NODATA));
    expect(back[6]).toBe(z[6]);
  });

  it('forced BigTIFF: a BigTIFF header and IFD (LONG8 offsets) that geotiff.js reads to the same values', async () => {
    const bands = [band(0), band(1)];
    const { bytes, writer } = writeTiled(w, h, bands, 16, true);
    expect(writer.bigTiff).toBe(true);
    const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    // "II", 43, 8-byte offsets, 0, then the 8-byte offset of the first IFD, which lies after the tiles.
    expect([bytes[0], bytes[1], v.getUint16(2, true), v.getUint16(4, true), v.getUint16(6, true)]).toEqual([0x49, 0x49, 43, 8, 0]);
    const ifd = Number(v.getBigUint64(8, true));
    expect(ifd % 8).toBe(0);
    expect(ifd).toBeGreaterThan(16);
    const entries = Number(v.getBigUint64(ifd, true));
    const types = new Map<number, number>();
    for (let k = 0; k < entries; k++) types.set(v.getUint16(ifd + 8 + 20 * k, true), v.getUint16(ifd + 8 + 20 * k + 2, true));
    expect(types.get(324)).toBe(16); // TileOffsets: LONG8
    expect(types.get(325)).toBe(16); // TileByteCounts: LONG8
    // The next-IFD offset after the entries is 0: one image.
    expect(v.getBigUint64(ifd + 8 + 20 * entries, true)).toBe(0n);
    const { img, bands: back } = await readBack(bytes);
    expect([img.getWidth(), img.getHeight()]).toEqual([w, h]);
    for (let b = 0; b < 2; b++) expect(back[b]).toEqual(bands[b]);
    // The same tiles as the classic file: only the header and IFD differ.
    const classic = writeTiled(w, h, bands, 16, false).bytes;
    expect(bytes.length).toBeGreaterThan(classic.length);
  });

  it('takes BigTIFF exactly when the file could pass 4 GiB, and refuses a classic TIFF then', () => {
    expect(needsBigTiff(16_384, 16_384, 1, 512)).toBe(false); // 1 GiB of floats
    expect(needsBigTiff(16_528, 17_408, 3, 512)).toBe(false); // the 288M-cell DEM, 3 bands: 3.3 GiB at most
    expect(needsBigTiff(32_768, 32_768, 1, 512)).toBe(true); // 4 GiB of floats
    expect(needsBigTiff(16_528, 17_408, 4, 512)).toBe(true);
    expect(() => new TiledGeoTiffWriter({ width: 32_768, height: 32_768, bands: 1, georef: UTM30, bigTiff: false }, new MemorySink()))
      .toThrow(/could pass 4 GiB, more than a classic TIFF can hold/);
    const auto = new TiledGeoTiffWriter({ width: 32_768, height: 32_768, bands: 1, georef: UTM30 }, new MemorySink());
    expect(auto.bigTiff).toBe(true);
  });

  it('takes an injected Deflate (node:zlib) and gives the same values', async () => {
    const bands = [band(4)];
    const sink = new MemorySink();
    const writer = new TiledGeoTiffWriter({ width: w, height: h, bands: 1, georef: UTM30, tileSize: 16, deflate: (d, level) => deflateSync(d, { level }) }, sink);
    for (let tr = 0; tr < writer.tilesDown; tr++) for (let tc = 0; tc < writer.tilesAcross; tc++) writer.writeTile(0, tr, tc, bands[0], 0);
    writer.finish();
    const { bands: back } = await readBack(sink.bytes());
    expect(back[0]).toEqual(bands[0]);
  });

  it('refuses tiles that are not a multiple of 16 and an incomplete file', () => {
    expect(() => new TiledGeoTiffWriter({ width: 10, height: 10, bands: 1, georef: UTM30, tileSize: 24 }, new MemorySink())).toThrow(/multiple of 16/);
    const writer = new TiledGeoTiffWriter({ width: 40, height: 10, bands: 1, georef: UTM30, tileSize: 16 }, new MemorySink());
    writer.writeTile(0, 0, 0, new Float32Array(400), 0);
    expect(() => writer.finish()).toThrow(/never written/);
  });
});
