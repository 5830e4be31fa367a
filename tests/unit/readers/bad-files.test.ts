import './worker-shim';
import { describe, expect, it } from 'vitest';
import { writeArrayBuffer } from 'geotiff';
import { encode } from 'fast-png';
import { readDem } from '../../../src/core/readers';
import { DemError } from '../../../src/core/dem';
import { bytesOf } from './data';

/** Reads and expects one DemError whose message names the file and matches `problem`, with nothing raw in it. */
async function refuses(bytes: Uint8Array | ArrayBuffer, name: string, problem: RegExp, extra: object = {}): Promise<string> {
  let err: unknown = null;
  try {
    await readDem(bytes, { name, ...extra });
  } catch (e) {
    err = e;
  }
  expect(err, `${name} should be refused`).toBeInstanceOf(DemError);
  const msg = (err as DemError).message;
  expect(msg).toContain(name);
  expect(msg).toMatch(problem);
  expect(msg).not.toMatch(/RangeError|TypeError|out of bounds|\n\s+at /);
  return msg;
}

/** A deterministic byte stream (xorshift), so a failure can be replayed. */
function randomBytes(n: number, seed: number): Uint8Array {
  const b = new Uint8Array(n);
  let s = seed >>> 0 || 1;
  for (let i = 0; i < n; i++) {
    s ^= s << 13; s >>>= 0; s ^= s >>> 17; s ^= s << 5; s >>>= 0;
    b[i] = s & 255;
  }
  return b;
}

/** Overwrites one tag of the first IFD of a classic TIFF with a LONG value. */
function patchTag(tif: ArrayBuffer, tag: number, value: number): Uint8Array {
  const b = new Uint8Array(tif.slice(0));
  const dv = new DataView(b.buffer);
  const le = b[0] === 0x49;
  const ifd = dv.getUint32(4, le);
  const n = dv.getUint16(ifd, le);
  for (let e = 0; e < n; e++) {
    const p = ifd + 2 + e * 12;
    if (dv.getUint16(p, le) === tag) {
      dv.setUint16(p + 2, 4, le);
      dv.setUint32(p + 4, 1, le);
      dv.setUint32(p + 8, value, le);
      return b;
    }
  }
  throw new Error(`tag ${tag} not in the test TIFF`);
}

function nextIfdOffsetPos(b: Uint8Array): number {
  const dv = new DataView(b.buffer);
  const le = b[0] === 0x49;
  const ifd = dv.getUint32(4, le);
  return ifd + 2 + dv.getUint16(ifd, le) * 12;
}

const small = () =>
  writeArrayBuffer(new Uint16Array(20).map((_, i) => 100 + i), {
    width: 5, height: 4, ModelPixelScale: [1, 1, 0], ModelTiepoint: [0, 0, 0, 10, 50, 0], GeographicTypeGeoKey: 4326, GTModelTypeGeoKey: 2,
  } as never);

describe('bad files are refused with one clear sentence', () => {
  it('refuses truncated real files of every format', async () => {
    const cases: [string, string][] = [
      ['samples/fuji_srtm1_cog.tif', 'fuji.tif'],
      ['samples/frontrange_srtmgl3.tif', 'frontrange.tif'],
      ['test/everest_srtm3_lzw.tif', 'everest.tif'],
      ['test/srtm3_N00E010_utm32n.tif', 'utm.tif'],
      ['test/eudem_subset_N2000000E4000000_epsg3035.tif', 'eudem.tif'],
    ];
    for (const [rel, name] of cases) {
      const full = bytesOf(rel);
      for (const keep of [0.5, 0.9]) await refuses(full.subarray(0, Math.floor(full.length * keep)), name, /truncated/);
      await refuses(full.subarray(0, 7), name, /too short|truncated/);
      await refuses(full.subarray(0, 300), name, /truncated|corrupt/);
    }
    const hgt = bytesOf('test/N46W122.hgt');
    await refuses(hgt.subarray(0, hgt.length - 2), 'N46W122.hgt', /2,884,800 bytes.*truncated or not an \.hgt/);
    const asc = bytesOf('test/frontrange_srtmgl3.asc');
    await refuses(asc.subarray(0, asc.length >> 1), 'frontrange.asc', /truncated|header is wrong/);
    await refuses(asc.subarray(0, asc.length - 40), 'frontrange.asc', /truncated: it has .* values where its header declares 574,564/);
    const png = bytesOf('test/fuji_srtm1_terrarium_10_906_404.png');
    for (const keep of [0.5, 0.999]) await refuses(png.subarray(0, Math.floor(png.length * keep)), 'fuji_terrarium_10_906_404.png', /truncated|corrupt/);
    await refuses(png.subarray(0, 30), 'fuji_terrarium_10_906_404.png', /truncated|corrupt/);
  });

  it('refuses random bytes, a text file and an empty file as not a DEM', async () => {
    await refuses(randomBytes(5000, 42), 'noise.bin', /does not recognise as a DEM/);
    await refuses(new TextEncoder().encode('Dear diary,\nthe mountains were lovely.\n'), 'notes.txt', /text file .*does not recognise as a DEM.*GeoTIFF/);
    await refuses(new Uint8Array(0), 'empty.tif', /is empty/);
    // Random bytes behind each signature.
    for (const head of [[0x49, 0x49, 42, 0], [0x4d, 0x4d, 0, 42], [0x49, 0x49, 43, 0]]) {
      for (let seed = 1; seed <= 5; seed++) {
        const b = randomBytes(4096, seed);
        b.set(head);
        await refuses(b, 'noise.tif', /truncated|corrupt|declares|not/);
      }
    }
    const p = randomBytes(2000, 7);
    p.set([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
    await refuses(p, 'noise_terrarium_1_0_0.png', /corrupt|declares|truncated/);
  });

  it('refuses a TIFF declaring 10⁹ × 10⁹ cells without allocating them', async () => {
    const tif = patchTag(small(), 256, 1e9);
    const huge = patchTag(tif.buffer as ArrayBuffer, 257, 1e9);
    await refuses(huge, 'huge.tif', /declares a raster of 1,000,000,000 × 1,000,000,000 cells/);
  });

  it('refuses uncompressed cells beyond the file length, an endless IFD chain and impossible tiles', async () => {
    await refuses(patchTag(patchTag(small(), 256, 50000).buffer as ArrayBuffer, 257, 40000), 'big.tif', /uncompressed cells .* but the file has only/);
    const loop = new Uint8Array(small());
    const le = loop[0] === 0x49;
  new DataView(loop.buffer).setUint32(nextIfdOffsetPos(loop), new DataView(loop.buffer).getUint32(4, le), le);
    await refuses(loop, 'loop.tif', /loops back on itself/);
    await refuses(patchTag(small(), 278, 0), 'strips.tif', /corrupt: it declares 0 rows per strip/);
    // A Deflate "bomb": one 30000 × 30000 uint16 strip would decode to 1.8 GB.
    const bomb = patchTag(patchTag(patchTag(small(), 256, 30000).buffer as ArrayBuffer, 257, 30000).buffer as ArrayBuffer, 259, 8);
    await refuses(patchTag(bomb.buffer as ArrayBuffer, 278, 30000), 'bomb.tif', /blocks of 30,000 × 30,000 cells, too large to decode/);
  });

  it('refuses a compression or sample format geotiff.js cannot decode, and an RGB image', async () => {
    await refuses(patchTag(small(), 259, 34712), 'j2k.tif', /JPEG 2000 compression, which Berann cannot decode/);
    await refuses(patchTag(small(), 259, 12345), 'odd.tif', /compression method 12345/);
    const complex = patchTag(writeArrayBuffer(new Float32Array(20), { width: 5, height: 4 } as never), 339, 6);
    await refuses(complex, 'complex.tif', /stores complex numbers/);
    const rgb = writeArrayBuffer([[[1, 2], [3, 4]], [[5, 6], [7, 8]], [[9, 10], [11, 12]]], { width: 2, height: 2 } as never);
    await refuses(rgb, 'photo.tif', /looks like an image \(RGB colours\), not elevations/);
  });

  it('refuses files without a single valid elevation', async () => {
    const asc = 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\nNODATA_value -9999\n-9999 -9999 -9999\n-9999 -9999 -9999\n';
    await refuses(new TextEncoder().encode(asc), 'empty.asc', /holds no valid elevation: every cell is nodata \(nodata -9999\)/);
    const tif = writeArrayBuffer(new Uint16Array(20).fill(7), { width: 5, height: 4, GDAL_NODATA: '7' } as never);
    await refuses(tif, 'allnodata.tif', /no valid elevation/);
    const hgt = new Uint8Array(1201 * 1201 * 2);
    for (let i = 0; i < hgt.length; i += 2) hgt[i] = 0x80; // −32768 everywhere
    await refuses(hgt, 'N10E010.hgt', /no valid elevation/);
  });

  it('refuses an .hgt whose name does not place it, and a PNG without encoding or position', async () => {
    await refuses(new Uint8Array(1201 * 1201 * 2), 'tile.hgt', /must give the south-west corner like N46W122\.hgt/);
    await refuses(new Uint8Array(1000), 'N46W122.hgt', /has 1,000 bytes/);
    const png = bytesOf('test/fuji_srtm1_terrarium_10_906_404.png');
    await refuses(png, 'tile.png', /cannot tell whether it is a Terrarium or a Mapbox Terrain-RGB/);
    await refuses(png, 'fuji_terrarium.png', /without a position; give its z\/x\/y/);
    await refuses(png, 'fuji_terrarium_3_9_1.png', /tile 3\/9\/1 does not exist/);
    const grey = encode({ width: 2, height: 2, data: new Uint8Array(4), channels: 1, depth: 8 });
    await refuses(grey, 'grey_terrarium_1_0_0.png', /greyscale PNG/);
  });

  it('refuses malformed ESRI ASCII grids', async () => {
    const enc = (s: string) => new TextEncoder().encode(s);
    await refuses(enc('ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 x4\n'), 'bad.asc', /"x4" on line 7 is not a number/);
    await refuses(enc('ncols 2\nnrows 2\nxllcorner 0\ncellsize 1\n1 2\n3 4\n'), 'nolly.asc', /lacks yllcorner or yllcenter/);
    await refuses(enc('ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2\n3 4\n'), 'neg.asc', /cell size of -1 × -1/);
    await refuses(enc('ncols 99999\nnrows 99999\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n'), 'lies.asc', /declares 99,999 × 99,999 = 9,999,800,001 values, but its .* bytes of data can hold at most/);
    await refuses(enc('ncols 2e9\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n'), 'wide.asc', /declares a raster of 2,000,000,000 × 2 cells/);
    await refuses(enc('ncols 2\nnrows 2\nfoo 3\n'), 'foo.asc', /not an ESRI ASCII grid: its header has "foo"/);
  });

  it('never lets a raw exception out of a corrupted real file, and never hangs', async () => {
    const files: [string, string][] = [
      ['test/eudem_subset_N2000000E4000000_epsg3035.tif', 'eudem.tif'],
      ['samples/frontrange_srtmgl3.tif', 'frontrange.tif'],
      ['test/frontrange_srtmgl3_terrainrgb_11_423_773.png', 'fr_terrainrgb_11_423_773.png'],
    ];
    let refused = 0;
    for (const [rel, name] of files) {
      const orig = bytesOf(rel);
      for (let seed = 1; seed <= 12; seed++) {
        const b = orig.slice();
        const noise = randomBytes(16, seed * 7919);
        // Corrupt 8 bytes in the header region and 8 anywhere.
        for (let k = 0; k < 8; k++) b[8 + (noise[k] * 37 + seed * 13) % Math.min(2048, b.length - 8)] ^= noise[k] | 1;
        for (let k = 8; k < 16; k++) b[Math.floor(((noise[k] + 1) / 257) * b.length)] ^= noise[k] | 1;
        try {
          await readDem(b, { name });
        } catch (e) {
          expect(e).toBeInstanceOf(DemError);
          expect((e as Error).message).toContain(name);
          expect((e as Error).message).not.toMatch(/RangeError|out of bounds|\n\s+at /);
          refused++;
        }
      }
    }
    expect(refused).toBeGreaterThan(0);
  });
});
