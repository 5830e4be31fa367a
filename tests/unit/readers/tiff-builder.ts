/** Hand-built tiled GeoTIFFs whose block table says whatever a test needs (shared bytes, sparse blocks, lies). */

export interface TiledTiff {
  width: number;
  height: number;
  tileWidth: number;
  tileHeight: number;
  /** 8, 16 or 32; SampleFormat 2 (signed integers) unless `sampleFormat`. */
  bitsPerSample: number;
  sampleFormat?: number;
  /** TIFF Compression tag: 1 none, 8 Deflate, … */
  compression: number;
  /** The compressed (or raw) data segments written after the directory. */
  blobs: Uint8Array[];
  /** For each tile, row by row: the index of its blob, or -1 for a sparse tile (offset 0, 0 bytes). */
  tiles: number[];
  /** Replaces the byte count of these tiles (by index) with a declared value. */
  declaredCounts?: Record<number, number>;
}

/** A little-endian classic TIFF: 8-byte header, one directory, the offset and count tables, then the blobs. */
export function tiledTiff(t: TiledTiff): Uint8Array {
  const n = t.tiles.length;
  const entries: Array<[tag: number, type: number, values: number[]]> = [
    [256, 4, [t.width]], [257, 4, [t.height]], [258, 3, [t.bitsPerSample]], [259, 3, [t.compression]], [262, 3, [1]],
    [277, 3, [1]], [284, 3, [1]], [322, 4, [t.tileWidth]], [323, 4, [t.tileHeight]], [324, 4, []], [325, 4, []],
    [339, 3, [t.sampleFormat ?? 2]],
  ];
  const ifdSize = 2 + entries.length * 12 + 4;
  const tablesAt = 8 + ifdSize;
  const offsetsAt = tablesAt, countsAt = tablesAt + 4 * n;
  let at = countsAt + 4 * n;
  const blobAt = t.blobs.map((b) => { const o = at; at += b.length; return o; });
  const out = new Uint8Array(at);
  const dv = new DataView(out.buffer);
  out.set([0x49, 0x49, 42, 0]);
  dv.setUint32(4, 8, true);
  dv.setUint16(8, entries.length, true);
  entries.forEach(([tag, type, values], i) => {
    const p = 10 + i * 12;
    dv.setUint16(p, tag, true);
    dv.setUint16(p + 2, type, true);
    if (tag === 324 || tag === 325) {
      dv.setUint32(p + 4, n, true);
      if (n === 1) {
        const k = t.tiles[0];
        dv.setUint32(p + 8, tag === 324 ? (k < 0 ? 0 : blobAt[k]) : (t.declaredCounts?.[0] ?? (k < 0 ? 0 : t.blobs[k].length)), true);
      } else dv.setUint32(p + 8, tag === 324 ? offsetsAt : countsAt, true);
      return;
    }
    dv.setUint32(p + 4, 1, true);
    if (type === 3) dv.setUint16(p + 8, values[0], true);
    else dv.setUint32(p + 8, values[0], true);
  });
  if (n > 1) {
    t.tiles.forEach((k, i) => {
      dv.setUint32(offsetsAt + 4 * i, k < 0 ? 0 : blobAt[k], true);
      dv.setUint32(countsAt + 4 * i, t.declaredCounts?.[i] ?? (k < 0 ? 0 : t.blobs[k].length), true);
    });
  }
  t.blobs.forEach((b, k) => out.set(b, blobAt[k]));
  return out;
}
